"""Axisymmetric (r, z) hyperelasticity: the stored-energy densities W(u) of the film and the plate.

One physical idea: every solid model here is a stored-energy density W(u) integrated with the
axisymmetric measure 2 pi r dx (`fem.problem`); residuals and tangents are its UFL derivatives,
so small strain and finite strain are a parameter, not a fork. All models have the small-strain
limit given by (E, nu) (the paper's linear elastic film and plate, Appendix A1).

Kinematics:
- "small":       W = lam/2 tr(eps)^2 + mu eps:eps, eps_thth = u_r / r;
- "neo-hookean": compressible, W = mu/2 (I1 - 3) - mu ln J + lam/2 (ln J)^2;
- "hencky":      W = mu |ln U|^2 + lam/2 (tr ln U)^2 (logarithmic strain); the principal stretches
  of the (r, z) block come from the invariants of C with a series for the smooth function
  artanh(sqrt y)/sqrt y, so W stays differentiable at zero strain.
"""
from __future__ import annotations

import math

import ufl

KINEMATICS = ("small", "neo-hookean", "hencky")
TWO_PI = 2 * math.pi


def lame(youngs_modulus: float, poisson_ratio: float) -> tuple[float, float]:
    """(lambda, mu) of an isotropic solid."""
    mu = youngs_modulus / (2 * (1 + poisson_ratio))
    lam = youngs_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio))
    return lam, mu


def deformation_gradient(u, r):
    """3x3 F of an axisymmetric displacement (u_r, u_z) in coordinates (r, z, theta)."""
    g = ufl.grad(u)
    return ufl.as_matrix([[1 + g[0, 0], g[0, 1], 0], [g[1, 0], 1 + g[1, 1], 0], [0, 0, 1 + u[0] / r]])


def small_strain(u, r):
    g = ufl.grad(u)
    e01 = 0.5 * (g[0, 1] + g[1, 0])
    return ufl.as_matrix([[g[0, 0], e01, 0], [e01, g[1, 1], 0], [0, 0, u[0] / r]])


def artanh_ratio_series(y, terms=40):
    """artanh(sqrt y)/sqrt y = sum_k y^k/(2k+1), by Horner (smooth in y at y = 0)."""
    s = 1.0 / (2 * terms + 1)
    for k in range(terms - 1, -1, -1):
        s = 1.0 / (2 * k + 1) + y * s
    return s


def energy_density(u, r, lam, mu, kinematics: str):
    """Stored energy per unit reference volume [J/m^3]."""
    if kinematics == "small":
        eps = small_strain(u, r)
        return 0.5 * lam * ufl.tr(eps) ** 2 + mu * ufl.inner(eps, eps)
    F = deformation_gradient(u, r)
    if kinematics == "neo-hookean":
        J = ufl.det(F)
        C = F.T * F
        return 0.5 * mu * (ufl.tr(C) - 3) - mu * ufl.ln(J) + 0.5 * lam * ufl.ln(J) ** 2
    if kinematics == "hencky":
        g = ufl.grad(u)
        F2 = ufl.as_matrix([[1 + g[0, 0], g[0, 1]], [g[1, 0], 1 + g[1, 1]]])
        C2 = F2.T * F2
        tr2, det2 = ufl.tr(C2), ufl.det(C2)
        a = ufl.ln(det2)                              # ln c1 + ln c2
        y = (tr2**2 - 4 * det2) / tr2**2              # ((c1 - c2)/(c1 + c2))^2
        b2 = 4 * y * artanh_ratio_series(y) ** 2      # (ln c1 - ln c2)^2
        ln_cth = 2 * ufl.ln(1 + u[0] / r)
        sum_e2 = 0.25 * (0.5 * (a**2 + b2) + ln_cth**2)
        lnJ = 0.5 * (a + ln_cth)
        return mu * sum_e2 + 0.5 * lam * lnJ**2
    raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")

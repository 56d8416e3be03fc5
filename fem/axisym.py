"""Axisymmetric (r, z) elasticity and rigid-sphere penalty contact as UFL energies.

One physical idea: every model here is a stored-energy density W(u) integrated with
the axisymmetric measure 2 pi r dx, plus a penalty energy (k/2) <p>^2 on the top
surface, where p > 0 is the penetration of the film into the rigid sphere. The
residual and the Jacobian are UFL derivatives of that total energy, so small strain
and finite strain, paraboloid and exact-sphere gaps are parameters, not forks.

Kinematics (all with small-strain limit given by E, nu):
- "small":   W = lam/2 tr(eps)^2 + mu eps:eps, eps_thth = u_r / r;
- "neo-hookean": compressible, W = mu/2 (I1 - 3) - mu ln J + lam/2 (ln J)^2;
- "hencky":  W = mu |ln U|^2 + lam/2 (tr ln U)^2 (logarithmic strain), the
  principal stretches of the (r, z) block from the invariants of C with a
  series for the smooth function artanh(sqrt y)/sqrt y, so W stays differentiable
  at zero strain.
"""
from __future__ import annotations

import math

import ufl

KINEMATICS = ("small", "neo-hookean", "hencky")
GAPS = ("paraboloid", "sphere")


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


def penetration(u, r, depth, sphere_radius, gap: str, kinematics: str):
    """p > 0 where the top surface lies inside the sphere (apex at z = -depth, axis r = 0).

    Returns (p, dp/d depth). "paraboloid": p = u_z + depth - r^2/(2R) (the vertical
    gap of the Hertz/Conway analyses); "sphere": p = R - |x - c|, c = (0, R - depth).
    For finite strain the current radius r + u_r is used.
    """
    rc = r if kinematics == "small" else r + u[0]
    if gap == "paraboloid":
        return u[1] + depth - rc**2 / (2 * sphere_radius), 1.0
    if gap == "sphere":
        dz = u[1] - (sphere_radius - depth)
        dist = ufl.sqrt(rc**2 + dz**2)
        return sphere_radius - dist, -dz / dist
    raise ValueError(f"gap must be one of {GAPS}, got {gap!r}")


def positive_part(x):
    return ufl.conditional(ufl.gt(x, 0), x, 0)


TWO_PI = 2 * math.pi

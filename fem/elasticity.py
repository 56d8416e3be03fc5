"""Axisymmetric (r, z) elasticity: the stored-energy densities W(u) and the stresses of the film and the plate.

One physical idea: every hyperelastic model here is a stored-energy density W(u) integrated with the
axisymmetric measure 2 pi r dx (`fem.problem`); residuals and tangents are its UFL derivatives,
so small strain and finite strain are a parameter, not a fork. The one model that is not
hyperelastic ("abaqus-nlgeom") gives its first Piola-Kirchhoff stress P(F) instead, and its residual
is int P : grad_axisym(v) 2 pi r dx (`residual_density`). All models have the small-strain limit
given by (E, nu) (the paper's linear elastic film and plate, Appendix A1).

Kinematics:
- "small":       W = lam/2 tr(eps)^2 + mu eps:eps, eps_thth = u_r / r;
- "neo-hookean": compressible, W = mu/2 (I1 - 3) - mu ln J + lam/2 (ln J)^2;
- "hencky":      W = mu |ln U|^2 + lam/2 (tr ln U)^2 (logarithmic strain): Kirchhoff stress
  tau = D : ln V; the principal stretches of the (r, z) block come from the invariants of C with a
  series for the smooth function artanh(sqrt y)/sqrt y, so W stays differentiable at zero strain;
- "abaqus-nlgeom" (Abaqus-equivalent kinematics): Abaqus's linear elastic material under NLGEOM, whose CAUCHY
  stress is sigma = D : ln V for coaxial deformations without large rotation (the paper's Abaqus
  runs, Appendix A1). It is sigma = tau_hencky / J, so pointwise P = J P_hencky, P_hencky = dW_hencky/dF.
  Not hyperelastic (no stored energy; its tangent is not symmetric): `energy_density` refuses it;
- "neo-hookean-abaqus" (Abaqus-equivalent kinematics): the neo-Hookean in Abaqus's form (*HYPERELASTIC, NEO HOOKE),
  W = C10 (J^(-2/3) I1 - 3) + (J - 1)^2 / D1, C10 = mu/2, D1 = 2/K, K = lam + 2 mu/3 (isochoric and
  volumetric parts separate), beside our compressible neo-Hookean.
"""
from __future__ import annotations

import math

import ufl

KINEMATICS = ("small", "neo-hookean", "hencky", "abaqus-nlgeom", "neo-hookean-abaqus")
#: The models with a stored energy W(u) (the others give a stress: `first_piola_kirchhoff`).
HYPERELASTIC = ("small", "neo-hookean", "hencky", "neo-hookean-abaqus")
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


def pairwise_sum(terms: list):
    """The sum of `terms` as a balanced binary tree: depth log2(n) instead of n.

    UFL's derivative and form-processing passes recurse once per level of the expression tree (several Python
    frames each), so a left-leaning chain of n sums costs n levels of Python's recursion limit; a balanced tree
    costs log2(n)."""
    while len(terms) > 1:
        terms = [terms[i] + terms[i + 1] if i + 1 < len(terms) else terms[i] for i in range(0, len(terms), 2)]
    return terms[0]


def artanh_ratio_series(y, terms=40):
    """artanh(sqrt y)/sqrt y = sum_k y^k/(2k+1) (smooth in y at y = 0), summed pairwise (`pairwise_sum`).

    With y = ((c1 - c2)/(c1 + c2))^2 < 1 (c1, c2 the principal values of the (r, z) block of C), the truncation
    error is below y^terms / (1 - y) / (2 terms + 1)."""
    return pairwise_sum([1.0] + [y**k / (2 * k + 1) for k in range(1, terms)])


def axisym_gradient(v, r):
    """3x3 grad_axisym(v) = dF[v], the derivative of `deformation_gradient` in the direction v (F is affine in u)."""
    g = ufl.grad(v)
    return ufl.as_matrix([[g[0, 0], g[0, 1], 0], [g[1, 0], g[1, 1], 0], [0, 0, v[0] / r]])


def is_hyperelastic(kinematics: str) -> bool:
    """The model has a stored energy W (HYPERELASTIC); ValueError for an unknown name."""
    if kinematics not in KINEMATICS:
        raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")
    return kinematics in HYPERELASTIC


def hencky_energy(F, lam, mu):
    """W = mu |ln U|^2 + lam/2 (tr ln U)^2 of an axisymmetric F (the (r, z) block and F[2, 2], the hoop stretch)."""
    F2 = ufl.as_matrix([[F[0, 0], F[0, 1]], [F[1, 0], F[1, 1]]])
    C2 = F2.T * F2
    tr2, det2 = ufl.tr(C2), ufl.det(C2)
    a = ufl.ln(det2)                              # ln c1 + ln c2
    y = (tr2**2 - 4 * det2) / tr2**2              # ((c1 - c2)/(c1 + c2))^2
    b2 = 4 * y * artanh_ratio_series(y) ** 2      # (ln c1 - ln c2)^2
    ln_cth = 2 * ufl.ln(F[2, 2])
    sum_e2 = 0.25 * (0.5 * (a**2 + b2) + ln_cth**2)
    lnJ = 0.5 * (a + ln_cth)
    return mu * sum_e2 + 0.5 * lam * lnJ**2


def energy_of_deformation(F, lam, mu, kinematics: str):
    """W(F) [J/m^3] of the finite-strain hyperelastic models (axisymmetric F, `deformation_gradient`)."""
    if kinematics == "neo-hookean":
        J = ufl.det(F)
        C = F.T * F
        return 0.5 * mu * (ufl.tr(C) - 3) - mu * ufl.ln(J) + 0.5 * lam * ufl.ln(J) ** 2
    if kinematics == "hencky":
        return hencky_energy(F, lam, mu)
    if kinematics == "neo-hookean-abaqus":
        # Abaqus NEO HOOKE: C10 (I1bar - 3) + (J - 1)^2 / D1, I1bar = J^(-2/3) tr C; C10 = mu/2, 1/D1 = K/2
        J = ufl.det(F)
        C = F.T * F
        bulk = lam + 2 * mu / 3
        return 0.5 * mu * (J ** (-2.0 / 3.0) * ufl.tr(C) - 3) + 0.5 * bulk * (J - 1) ** 2
    if kinematics == "abaqus-nlgeom":
        raise ValueError("kinematics 'abaqus-nlgeom' (Cauchy stress = D : ln V) is not hyperelastic: it has "
                         "no stored energy W; use its stress (first_piola_kirchhoff) and residual (residual_density)")
    raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")


def energy_density(u, r, lam, mu, kinematics: str):
    """Stored energy per unit reference volume [J/m^3]; ValueError for a model without one ("abaqus-nlgeom")."""
    if kinematics == "small":
        eps = small_strain(u, r)
        return 0.5 * lam * ufl.tr(eps) ** 2 + mu * ufl.inner(eps, eps)
    return energy_of_deformation(deformation_gradient(u, r), lam, mu, kinematics)


def first_piola_kirchhoff(u, r, lam, mu, kinematics: str):
    """3x3 first Piola-Kirchhoff stress P [Pa] (components (r, z, theta)); "small": the linear stress sigma(eps).

    Hyperelastic models: P = dW/dF (ufl.diff on F as a ufl.variable). "abaqus-nlgeom": P = J dW_hencky/dF, i.e.
    Cauchy stress sigma = P F^T / J = tau_hencky / J = D : ln V."""
    if kinematics == "small":
        eps = small_strain(u, r)
        return lam * ufl.tr(eps) * ufl.Identity(3) + 2 * mu * eps
    F = ufl.variable(deformation_gradient(u, r))
    if kinematics == "abaqus-nlgeom":
        return ufl.det(F) * ufl.diff(hencky_energy(F, lam, mu), F)
    return ufl.diff(energy_of_deformation(F, lam, mu, kinematics), F)


def cauchy_stress(u, r, lam, mu, kinematics: str):
    """3x3 Cauchy stress sigma = P F^T / J [Pa] (small strain: sigma(eps))."""
    P = first_piola_kirchhoff(u, r, lam, mu, kinematics)
    if kinematics == "small":
        return P
    F = deformation_gradient(u, r)
    return P * F.T / ufl.det(F)


def residual_density(u, v, r, lam, mu, kinematics: str):
    """P(u) : grad_axisym(v) [J/m^3 per unit v]: the elastic residual density of any model; for a hyperelastic one
    it equals dW[v] (the Gateaux derivative of `energy_density`), the form `fem.problem` uses for those."""
    return ufl.inner(first_piola_kirchhoff(u, r, lam, mu, kinematics), axisym_gradient(v, r))

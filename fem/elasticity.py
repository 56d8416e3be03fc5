"""Axisymmetric (r, z) elasticity: the stored-energy densities W(u) and the stresses of the film and the plate.

One physical idea: every hyperelastic model here is a stored-energy density W(u) integrated with the
axisymmetric measure 2 pi r dx (`fem.problem`); residuals and tangents are its UFL derivatives,
so small strain and finite strain are a parameter, not a fork. The one model that is not
hyperelastic ("abaqus-nlgeom") gives its first Piola-Kirchhoff stress P(F) instead, and its residual
is int P : grad_axisym(v) 2 pi r dx (`residual_density`). All models have the small-strain limit
given by (E, nu) (the paper's linear elastic film and plate, Appendix A1).

Round-off: the finite-strain energies are written in the displacement gradient H = F - I (`displacement_gradient`),
with every term of order |H|^2: no O(1) quantity is subtracted (tr C - 3 = 2 tr H + H:H, J - 1 = tr H + I2(H) + det H,
x - ln(1 + x) and e^x - 1 - x by their series at small |x|, `log1p_remainder`, `expm1_remainder`). The textbook forms
in F (e.g. mu/2 (tr C - 3) - mu ln J) cancel terms of order mu |H| to leave mu |H|^2: their round-off, ~1e-16 mu per
unit volume (~1e-16/|H|^2 of W), integrated over a large glass plate at strains ~1e-6, exceeded a slow impact's
energy (measured, neo-Hookean impact of the validation set's design 29 at 4h0/50: energy defect 48 E(0), 0.0014 E(0)
in H). The stresses P = dW/dH are the same functions, their round-off now ~1e-16 of P instead of ~1e-16/|H|.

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
#: |x| below which `log1p_remainder` and `expm1_remainder` sum their Taylor series. There the truncation after
#: LOG1P_TERMS (EXPM1_TERMS) is below 2 |x|^(n-1)/(n+1) (2 |x|^(n-1)/(n+1)!) of the leading x^2/2, < 1e-16; above it
#: the direct formulas lose at most ~1e-16/(x^2/2) < 2e-12 relative.
SERIES_RADIUS = 1e-2
LOG1P_TERMS = 9
EXPM1_TERMS = 7


def lame(youngs_modulus: float, poisson_ratio: float) -> tuple[float, float]:
    """(lambda, mu) of an isotropic solid."""
    mu = youngs_modulus / (2 * (1 + poisson_ratio))
    lam = youngs_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio))
    return lam, mu


def deformation_gradient(u, r):
    """3x3 F of an axisymmetric displacement (u_r, u_z) in coordinates (r, z, theta)."""
    g = ufl.grad(u)
    return ufl.as_matrix([[1 + g[0, 0], g[0, 1], 0], [g[1, 0], 1 + g[1, 1], 0], [0, 0, 1 + u[0] / r]])


def displacement_gradient(u, r):
    """3x3 H = F - I of an axisymmetric displacement in (r, z, theta): grad u and the hoop strain u_r/r (the
    `axisym_gradient` of u; `deformation_gradient` is I + H), the argument of the finite-strain energies."""
    return axisym_gradient(u, r)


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


def log1p_remainder(x):
    """x - ln(1 + x) [-] without cancellation: sum_{k=2..LOG1P_TERMS} (-x)^k/k for |x| < SERIES_RADIUS (the Taylor
    series, truncation below SERIES_RADIUS's comment), x - ln(1 + x) directly otherwise; ln(1 + x) = x - this."""
    series = pairwise_sum([(-1) ** k * x**k / k for k in range(2, LOG1P_TERMS + 1)])
    return ufl.conditional(ufl.lt(abs(x), SERIES_RADIUS), series, x - ufl.ln(1 + x))


def expm1_remainder(x):
    """e^x - 1 - x [-] without cancellation: sum_{k=2..EXPM1_TERMS} x^k/k! for |x| < SERIES_RADIUS (the Taylor
    series), e^x - 1 - x directly otherwise."""
    series = pairwise_sum([x**k / math.factorial(k) for k in range(2, EXPM1_TERMS + 1)])
    return ufl.conditional(ufl.lt(abs(x), SERIES_RADIUS), series, ufl.exp(x) - 1 - x)


def strain_invariants(H):
    """(j, t, d) of the displacement gradient H, each summed from terms in H only (no O(1) term cancelled):
    j = J - 1 = det(I + H) - 1 = tr H + I2(H) + det H (the characteristic polynomial, I2 = ((tr H)^2 - tr H^2)/2),
    t = tr C - 3 = 2 tr H + H:H and d = tr C - 3 - 2 ln J = H:H - 2 I2(H) - 2 det H + 2 (j - ln(1 + j))."""
    tr_h, hh = ufl.tr(H), ufl.inner(H, H)
    i2 = 0.5 * (tr_h**2 - ufl.tr(H * H))
    det_h = ufl.det(H)
    j = tr_h + i2 + det_h
    return j, 2 * tr_h + hh, hh - 2 * i2 - 2 * det_h + 2 * log1p_remainder(j)


def axisym_gradient(v, r):
    """3x3 grad_axisym(v) = dF[v], the derivative of `deformation_gradient` in the direction v (F is affine in u)."""
    g = ufl.grad(v)
    return ufl.as_matrix([[g[0, 0], g[0, 1], 0], [g[1, 0], g[1, 1], 0], [0, 0, v[0] / r]])


def is_hyperelastic(kinematics: str) -> bool:
    """The model has a stored energy W (HYPERELASTIC); ValueError for an unknown name."""
    if kinematics not in KINEMATICS:
        raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")
    return kinematics in HYPERELASTIC


def hencky_energy(H, lam, mu):
    """W = mu |ln U|^2 + lam/2 (tr ln U)^2 of an axisymmetric displacement gradient H = F - I (the (r, z) block and
    the hoop strain H[2, 2]), from the principal values c1, c2 of the (r, z) block of C = I + G, G = H + H^T + H^T H:
    ln c1 + ln c2 = 2 ln det(I + H_rz), (c1 - c2)^2 = (G_rr - G_zz)^2 + 4 G_rz^2 (no O(1) term cancelled)."""
    H2 = ufl.as_matrix([[H[0, 0], H[0, 1]], [H[1, 0], H[1, 1]]])
    G = H2 + H2.T + H2.T * H2                     # C2 - I
    j2 = H[0, 0] + H[1, 1] + H[0, 0] * H[1, 1] - H[0, 1] * H[1, 0]     # det F2 - 1
    a = 2 * (j2 - log1p_remainder(j2))            # ln c1 + ln c2 = ln det C2
    y = ((G[0, 0] - G[1, 1]) ** 2 + 4 * G[0, 1] ** 2) / (2 + ufl.tr(G)) ** 2   # ((c1 - c2)/(c1 + c2))^2
    b2 = 4 * y * artanh_ratio_series(y) ** 2      # (ln c1 - ln c2)^2
    ln_cth = 2 * (H[2, 2] - log1p_remainder(H[2, 2]))
    sum_e2 = 0.25 * (0.5 * (a**2 + b2) + ln_cth**2)
    lnJ = 0.5 * (a + ln_cth)
    return mu * sum_e2 + 0.5 * lam * lnJ**2


def energy_of_deformation(H, lam, mu, kinematics: str):
    """W [J/m^3] of the finite-strain hyperelastic models as a function of the displacement gradient H = F - I
    (axisymmetric, `displacement_gradient`), in the terms of `strain_invariants` (module docstring: round-off)."""
    if kinematics == "hencky":
        return hencky_energy(H, lam, mu)
    j, t, d = strain_invariants(H)
    ln_j = j - log1p_remainder(j)                 # ln J = ln(1 + j)
    if kinematics == "neo-hookean":
        # mu/2 (tr C - 3) - mu ln J + lam/2 (ln J)^2 = mu/2 d + lam/2 (ln J)^2
        return 0.5 * mu * d + 0.5 * lam * ln_j**2
    if kinematics == "neo-hookean-abaqus":
        # Abaqus NEO HOOKE: C10 (I1bar - 3) + (J - 1)^2 / D1, I1bar = J^(-2/3) tr C; C10 = mu/2, 1/D1 = K/2.
        # With x = -2/3 ln J, J^(-2/3) = 1 + m, m = x + (e^x - 1 - x): I1bar - 3 = (1 + m)(3 + t) - 3
        # = 3 (e^x - 1 - x) + d + m t
        x = -2.0 / 3.0 * ln_j
        phi = expm1_remainder(x)
        bulk = lam + 2 * mu / 3
        return 0.5 * mu * (3 * phi + d + (x + phi) * t) + 0.5 * bulk * j**2
    if kinematics == "abaqus-nlgeom":
        raise ValueError("kinematics 'abaqus-nlgeom' (Cauchy stress = D : ln V) is not hyperelastic: it has "
                         "no stored energy W; use its stress (first_piola_kirchhoff) and residual (residual_density)")
    raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")


def energy_density(u, r, lam, mu, kinematics: str):
    """Stored energy per unit reference volume [J/m^3]; ValueError for a model without one ("abaqus-nlgeom")."""
    if kinematics == "small":
        eps = small_strain(u, r)
        return 0.5 * lam * ufl.tr(eps) ** 2 + mu * ufl.inner(eps, eps)
    return energy_of_deformation(displacement_gradient(u, r), lam, mu, kinematics)


def first_piola_kirchhoff(u, r, lam, mu, kinematics: str):
    """3x3 first Piola-Kirchhoff stress P [Pa] (components (r, z, theta)); "small": the linear stress sigma(eps).

    Hyperelastic models: P = dW/dF = dW/dH (ufl.diff on H = F - I as a ufl.variable). "abaqus-nlgeom":
    P = J dW_hencky/dF, i.e. Cauchy stress sigma = P F^T / J = tau_hencky / J = D : ln V."""
    if kinematics == "small":
        eps = small_strain(u, r)
        return lam * ufl.tr(eps) * ufl.Identity(3) + 2 * mu * eps
    H = ufl.variable(displacement_gradient(u, r))
    if kinematics == "abaqus-nlgeom":
        return ufl.det(deformation_gradient(u, r)) * ufl.diff(hencky_energy(H, lam, mu), H)
    return ufl.diff(energy_of_deformation(H, lam, mu, kinematics), H)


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

"""Axisymmetric (r, z) kinematics: the deformation and displacement gradients F and H = F - I, the small strain eps
and grad_axisym(v), and the cancellation-free series the finite-strain energies (`fem.film_models`) are written in.

Round-off: the finite-strain energies are written in the displacement gradient H = F - I (`displacement_gradient`),
with every term of order |H|^2: no O(1) quantity is subtracted (tr C - 3 = 2 tr H + H:H, J - 1 = tr H + I2(H) + det H,
x - ln(1 + x) and e^x - 1 - x by their series at small |x|, `log1p_remainder`, `expm1_remainder`). The textbook forms
in F (e.g. mu/2 (tr C - 3) - mu ln J) cancel terms of order mu |H| to leave mu |H|^2: their round-off, ~1e-16 mu per
unit volume (~1e-16/|H|^2 of W), integrated over a large glass plate at strains ~1e-6, exceeded a slow impact's
energy (measured, neo-Hookean impact of the validation set's design 29 at 4h0/50: energy defect 48 E(0), 0.0014 E(0)
in H). The stresses P = dW/dH are the same functions, their round-off now ~1e-16 of P instead of ~1e-16/|H|.
"""
from __future__ import annotations

import math

import ufl

#: |x| below which `log1p_remainder` and `expm1_remainder` sum their Taylor series. There the truncation after
#: LOG1P_TERMS (EXPM1_TERMS) is below 2 |x|^(n-1)/(n+1) (2 |x|^(n-1)/(n+1)!) of the leading x^2/2, < 1e-16; above it
#: the direct formulas lose at most ~1e-16/(x^2/2) < 2e-12 relative.
SERIES_RADIUS = 1e-2
LOG1P_TERMS = 9
EXPM1_TERMS = 7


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

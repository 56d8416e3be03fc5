"""Nonlinear least-squares refits of Eq. (63) (G1..G6) and Eq. (64) (g1..g10)."""
from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from analytic.contact import PAPER_G, gamma1_formula, gamma2_formula


def coefficient_of_determination(y, y_fit) -> float:
    """COD = 1 - SS_res / SS_tot."""
    y, y_fit = np.asarray(y), np.asarray(y_fit)
    return float(1 - np.sum((y - y_fit) ** 2) / np.sum((y - y.mean()) ** 2))


def fit_gamma1(modulus_ratio, radius_ratio, gamma, start=PAPER_G) -> dict:
    """G1..G6 of Eq. (63) by least squares from the paper's values (and a neutral start); the better wins."""
    x, y, g = map(np.asarray, (modulus_ratio, radius_ratio, gamma))
    best = None
    for x0 in (np.asarray(start, float), np.array([1.0, -1.0, -1.0, 1.0, -0.5, -0.5])):
        sol = least_squares(lambda c: gamma1_formula(x, y, c) - g, x0, method="lm", max_nfev=20000)
        if best is None or sol.cost < best.cost:
            best = sol
    fit = gamma1_formula(x, y, best.x)
    return dict(G=best.x.tolist(), cod=coefficient_of_determination(g, fit), rms=float(np.sqrt(np.mean((fit - g) ** 2))),
                max_abs_residual=float(np.max(np.abs(fit - g))), success=bool(best.success))


def fit_gamma2(nu1, nu2, gamma2) -> dict:
    """g1..g10 of Eq. (64) by least squares from the constant start g1 = 1, others 0."""
    n1, n2, g = map(np.asarray, (nu1, nu2, gamma2))
    x0 = np.zeros(10)
    x0[0] = 1.0
    sol = least_squares(lambda c: gamma2_formula(n1, n2, c) - g, x0, method="trf", max_nfev=50000,
                        x_scale="jac")
    fit = gamma2_formula(n1, n2, sol.x)
    return dict(g=sol.x.tolist(), cod=coefficient_of_determination(g, fit), rms=float(np.sqrt(np.mean((fit - g) ** 2))),
                max_abs_residual=float(np.max(np.abs(fit - g))), success=bool(sol.success),
                value_at_reference=float(gamma2_formula(0.21, 0.21, sol.x)))

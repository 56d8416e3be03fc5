"""Nonlinear least-squares refits of Eq. (63) (G1..G6) and Eq. (64) (g1..g10), with their conditioning.

Eq. (63) is ill-conditioned: its terms G2 x^G5 and G4 x^G5 y^G6 are thousands in size and cancel to about 1
(G6 is close to 0, so y^G6 is close to 1). The fits therefore report, next to the coefficients (kept at full
double precision), the condition number of the Jacobian, the coefficients' standard errors, the standard error of
the fitted gamma1 at each point (delta method), and how far gamma1 moves when the coefficients are rounded to
the five significant figures a report prints.

A Levenberg-Marquardt search (MINPACK, scipy's method "lm") tries steps it may reject; a trial exponent can be so
large that x^p overflows (an unidentified exponent: a bootstrap resample with only two distinct E2/E1). Such a trial
gets the residual OVERFLOW_RESIDUAL, large and finite, so that the search rejects it as it rejects any step that does
not decrease the residual norm (the same path as with the inf, without the RuntimeWarning or a NaN from inf - inf).
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from coatimpact.analytic.contact import PAPER_G, gamma1_formula, gamma1_wellposed, gamma2_formula


#: The residual of a trial point at which the model overflows (see the module docstring).
OVERFLOW_RESIDUAL = 1e100


def residual_of(model, data):
    """c -> model(c) - data, OVERFLOW_RESIDUAL where that is not finite (no overflow RuntimeWarning)."""
    def residual(c):
        with np.errstate(over="ignore", invalid="ignore"):
            r = np.asarray(model(c), float) - data
        return np.where(np.isfinite(r), r, OVERFLOW_RESIDUAL)
    return residual


def guarded_least_squares(model, data, x0, **options):
    """scipy.optimize.least_squares of model(c) - data from x0 (`options` passed on), a trial point where the model
    overflows rejected (residual_of); RuntimeError if the solution is such a point."""
    sol = least_squares(residual_of(model, data), x0, **options)
    if not np.all(np.abs(sol.fun) < OVERFLOW_RESIDUAL):
        raise RuntimeError(f"least squares ended where the model overflows (coefficients {sol.x.tolist()})")
    return sol


def positive_ratios(modulus_ratio, radius_ratio) -> tuple[np.ndarray, np.ndarray]:
    """E2/E1 and R/(2h1) as arrays; ValueError unless every one is > 0 (x^p and ln y need them positive)."""
    x, y = np.asarray(modulus_ratio, float), np.asarray(radius_ratio, float)
    if not (np.all(x > 0) and np.all(y > 0)):
        raise ValueError("modulus_ratio E2/E1 and radius_ratio R/(2h1) must be > 0")
    return x, y


def coefficient_of_determination(y, y_fit) -> float:
    """COD = 1 - SS_res / SS_tot."""
    y, y_fit = np.asarray(y), np.asarray(y_fit)
    return float(1 - np.sum((y - y_fit) ** 2) / np.sum((y - y.mean()) ** 2))


def round_significant(values, digits: int):
    """Each value rounded to `digits` significant figures."""
    return [float(f"{v:.{digits - 1}e}") for v in values]


def fit_statistics(sol, model, data) -> dict:
    """Conditioning and uncertainty of a least-squares solution `sol` of model(c) ~ data.

    cond: 2-norm condition number of the Jacobian d model / d c at the solution; the covariance is
    s^2 (J^T J)^-1 with s^2 = SS_res / (n - p), by SVD (pseudo-inverse) so that it exists when J is
    near rank-deficient; point_std is the standard error of the fitted value at each data point.
    """
    J = np.asarray(sol.jac, float)
    n, p = J.shape
    res = model(sol.x) - data
    dof = max(n - p, 1)
    s2 = float(np.sum(res**2) / dof)
    U, sv, Vt = np.linalg.svd(J, full_matrices=False)
    keep = sv > sv[0] * 1e-15
    cov = (Vt[keep].T / sv[keep] ** 2) @ Vt[keep] * s2
    point_var = np.einsum("ij,jk,ik->i", J, cov, J)
    return dict(cond=float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf"),
                coefficient_std=np.sqrt(np.maximum(np.diag(cov), 0)).tolist(),
                point_std=np.sqrt(np.maximum(point_var, 0)).tolist(), residual_std=float(np.sqrt(s2)))


def fit_gamma1(modulus_ratio, radius_ratio, gamma, start=PAPER_G) -> dict:
    """G1..G6 of Eq. (63) by least squares from the paper's values (and a neutral start); the better wins."""
    (x, y), g = positive_ratios(modulus_ratio, radius_ratio), np.asarray(gamma)
    if x.size < 6:
        raise ValueError(f"fit_gamma1 needs at least 6 points for the 6 coefficients of Eq. (63), got {x.size}")
    model = lambda c: gamma1_formula(x, y, c)  # noqa: E731
    best = None
    for x0 in (np.asarray(start, float), np.array([1.0, -1.0, -1.0, 1.0, -0.5, -0.5])):
        sol = guarded_least_squares(model, g, x0, method="lm", max_nfev=20000, xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if best is None or sol.cost < best.cost:
            best = sol
    fit = model(best.x)
    printed = model(np.array(round_significant(best.x, 5)))
    return dict(G=best.x.tolist(), cod=coefficient_of_determination(g, fit), rms=float(np.sqrt(np.mean((fit - g) ** 2))),
                max_abs_residual=float(np.max(np.abs(fit - g))), success=bool(best.success),
                rounding_5_significant=float(np.max(np.abs(printed / fit - 1))),
                **fit_statistics(best, model, g))


def fit_gamma1_wellposed(modulus_ratio, radius_ratio, gamma) -> dict:
    """(A, B, C, D, p) of `analytic.contact.gamma1_wellposed` by variable projection: for each exponent p the
    model is linear in A..D (ordinary least squares); p minimises the residual (bounded scalar search), then a
    joint least-squares polish gives the Jacobian for the statistics (its trial steps may try any exponent:
    guarded_least_squares)."""
    from scipy.optimize import minimize_scalar
    (x, y), g = positive_ratios(modulus_ratio, radius_ratio), np.asarray(gamma)
    if x.size < 5:
        raise ValueError(f"fit_gamma1_wellposed needs at least 5 points, got {x.size}")
    ly = np.log(y)

    def linear(p):
        X = np.c_[np.ones_like(x), x**p, ly, x**p * ly]
        c, *_ = np.linalg.lstsq(X, g, rcond=None)
        return c, float(np.sum((X @ c - g) ** 2))

    p = minimize_scalar(lambda q: linear(q)[1], bounds=(-3.0, 3.0), method="bounded",
                        options={"xatol": 1e-12}).x
    c0 = np.r_[linear(p)[0], p]
    model = lambda c: gamma1_wellposed(x, y, c)  # noqa: E731
    sol = guarded_least_squares(model, g, c0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    fit = model(sol.x)
    return dict(coefficients=sol.x.tolist(), cod=coefficient_of_determination(g, fit),
                rms=float(np.sqrt(np.mean((fit - g) ** 2))), max_abs_residual=float(np.max(np.abs(fit - g))),
                **fit_statistics(sol, model, g))


def bootstrap_gamma1(modulus_ratio, radius_ratio, gamma, at, n: int = 200, seed: int = 0) -> dict:
    """Bootstrap over the FEM points (resample with replacement, refit): the standard deviation of the fitted
    gamma1 at the points `at` = (x, y) arrays, for Eq. (63) and for the well-posed form."""
    (x, y), g = positive_ratios(modulus_ratio, radius_ratio), np.asarray(gamma)
    ax, ay = map(np.atleast_1d, at)
    rng = np.random.default_rng(seed)
    base63 = fit_gamma1(x, y, g)["G"]
    vals = {"eq63": [], "wellposed": []}
    for _ in range(n):
        i = rng.integers(0, x.size, x.size)
        if np.unique(np.c_[x[i], y[i]], axis=0).shape[0] < 6:
            continue
        sol = guarded_least_squares(lambda c: gamma1_formula(x[i], y[i], c), g[i], base63, method="lm",
                                    max_nfev=20000)
        vals["eq63"].append(gamma1_formula(ax, ay, sol.x))
        vals["wellposed"].append(gamma1_wellposed(ax, ay, fit_gamma1_wellposed(x[i], y[i], g[i])["coefficients"]))
    return {k: dict(std=np.std(np.array(v), axis=0, ddof=1).tolist(), samples=len(v)) for k, v in vals.items()}


def fit_gamma2(nu1, nu2, gamma2) -> dict:
    """g1..g10 of Eq. (64) by least squares from the constant start g1 = 1, others 0."""
    n1, n2, g = map(np.asarray, (nu1, nu2, gamma2))
    if n1.size < 10:
        raise ValueError(f"fit_gamma2 needs at least 10 points for the 10 coefficients of Eq. (64), got {n1.size}")
    model = lambda c: gamma2_formula(n1, n2, c)  # noqa: E731
    x0 = np.zeros(10)
    x0[0] = 1.0
    sol = least_squares(lambda c: model(c) - g, x0, method="trf", max_nfev=50000, x_scale="jac",
                        xtol=1e-15, ftol=1e-15, gtol=1e-15)
    fit = model(sol.x)
    return dict(g=sol.x.tolist(), cod=coefficient_of_determination(g, fit), rms=float(np.sqrt(np.mean((fit - g) ** 2))),
                max_abs_residual=float(np.max(np.abs(fit - g))), success=bool(sol.success),
                value_at_reference=float(gamma2_formula(0.21, 0.21, sol.x)), **fit_statistics(sol, model, g))


def approach_to_one(modulus_ratios, radius_ratios, values) -> dict:
    """Does |gamma1 - 1| decrease as E2/E1 and as R/(2h1) increase (Appendix A2's "gamma1 tends to 1")?

    `values[i, j]` is gamma1 at (modulus_ratios[i], radius_ratios[j]). Counts the grid steps along each axis
    in which |gamma1 - 1| grows; the claim holds when there are none.
    """
    dev = np.abs(np.asarray(values, float) - 1.0)
    up_m = int(np.sum(np.diff(dev, axis=0) > 1e-12))
    up_r = int(np.sum(np.diff(dev, axis=1) > 1e-12))
    n_m, n_r = dev.shape[1] * (dev.shape[0] - 1), dev.shape[0] * (dev.shape[1] - 1)
    v = np.asarray(values, float)
    text = (f"|gamma1 - 1| grows in {up_m} of {n_m} steps up in E2/E1 and {up_r} of {n_r} steps up in R/(2h1); "
            f"gamma1({modulus_ratios[0]:.3g}, {radius_ratios[0]:.3g}) = {v[0, 0]:.3f}, "
            f"({modulus_ratios[0]:.3g}, {radius_ratios[-1]:.3g}) = {v[0, -1]:.3f}, "
            f"({modulus_ratios[-1]:.3g}, {radius_ratios[0]:.3g}) = {v[-1, 0]:.3f}, "
            f"({modulus_ratios[-1]:.3g}, {radius_ratios[-1]:.3g}) = {v[-1, -1]:.3f}")
    return dict(holds=up_m == 0 and up_r == 0, steps_away_modulus=up_m, steps_away_radius=up_r, text=text)

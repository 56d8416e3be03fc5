"""The inverse problem: the film (its thickness 2h1 and/or its modulus E1) from measured impact quantities.

Section 3.6 of the paper remarks that the impact model "can pave the way for non-destructive evaluation of coating
thickness". Here that is a procedure. Given the known sphere, plate, film Poisson ratio and density and V0 (an
`analytic.case.CoatedPlateCase`, whose film_thickness / film_youngs_modulus are the starting values of the
unknowns) and measured impact quantities q_i (contact duration t_t, restitution e, maximum depth d_m, maximum force
F_m; each a `Measurement` with its standard uncertainty sd_i), the unknowns theta_j are those that minimise

    chi^2(x) = sum_i r_i(x)^2,   r_i = (q_i(theta) - q_i,measured) / sd_i,   x_j = ln theta_j              (I1)

(weighted least squares in log parameters, here with a diagonal covariance, generalised by Eq. I3 below;
scipy.optimize.least_squares, method dogbox: a rectangular trust region intersected with the bounds), with q_i(theta) the forward model (analytic.forward: the unified model, the contact law U1 on
the plate's own response, by default; unified-zener or the deep model of Eq. 15 on request) and x bounded to the
range where that model is valid (analytic.forward.parameter_bounds: R/(2h1) and E2/E1 in the ranges its contact law was fitted on,
analytic.unified.law_ranges, or Eq. 63's for the deep model, analytic.validity). The Jacobian J_ij = d q_i / d x_j
is a forward difference with the step JACOBIAN_STEP in ln theta (one forward solve per unknown per iteration; every
solve is cached).

Several impacts of the same sphere on the same plate (each Measurement at its own impact_velocity; a repeated
quantity at one velocity is a repeated measurement) are fitted jointly: one impact in the Hertz regime depends on E1
and hardly on 2h1, a deep one on E1/2h1, so two impacts tell the two apart where one cannot.

The covariance of the measured values is that of the noise plus that of the forward model's own error:

    C = diag(sd_i^2) + M,   M_ij = sigma_i sigma_j if rows i, j are the same quantity at the same velocity, else 0  (I3)

sigma_i the model's measured error at that impact (analytic.model_error, Eq. M1: the worst error of the validation
set's nearest points, relative for t_t, d_m, F_m, absolute for e), with the FEM's own code-to-code spread in
quadrature (Eq. M3: the error was measured against one FEM code, which another code does not reproduce exactly;
`fem_spread=False` leaves it out); the errors of different quantities and impacts are
taken as independent, the repeats of one impact as one error. (I1) is then solved for the whitened residuals
r = L^-1 (q(theta) - q_measured), C = L L^T (generalised least squares). With `model_error=False`, M = 0 and C is
the noise alone.

The interval is Gauss' linearised propagation of C through the forward model: the covariance of x at the solution
is

    C_x = (J^T C^-1 J)^(-1)                                                                                  (I2)

and the interval of theta_j at the confidence c is exp(x_j +- z sigma_j), sigma_j^2 = (C_x)_jj, z = Phi^(-1)((1+c)/2)
(the normal quantile). The share of (C_x)_jj from M (`model_shares`) says whether the model or the measurement sets
the interval. `identify(..., monte_carlo=N)` checks it: N sets of measurements drawn from N(q_measured, C),
each re-identified from the estimate, and the percentiles (1-c)/2, (1+c)/2 of the N estimates.

Refusals (`Undecidable`, a ValueError naming the quantity and the numbers): fewer measured quantities than unknowns;
a fit whose chi^2 is incompatible with C (no solution inside the model's valid range: the chi-square test
at the significance CHI2_SIGNIFICANCE); for two unknowns, a relative sensitivity matrix d ln q / d ln theta whose
condition number exceeds MAX_CONDITION (the quantities measured do not tell the unknowns apart); an unknown whose
variance comes for more than max_model_share (MAX_MODEL_SHARE) from the model's error (the model, not the
measurement, decides: more precise measurements would not help); an interval whose half-width exceeds
max_half_width (MAX_RELATIVE_HALF_WIDTH by default, a target the caller may tighten) of the estimate (the quantities
measured barely depend on the unknown, e.g. e as lambda -> 0, where the plate takes no energy and e -> 1 whatever the
film). A solution at which the model is extrapolated (d_m/(2h1) outside the depth range of its law), an interval
reaching beyond the valid range or a model error read outside the validated region is a warning of the result
(`Identification.warnings`), as analytic.validity warns of a prediction.

Pure numpy/scipy; imports nothing from fem/.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np
from scipy.linalg import solve_triangular
from scipy.optimize import least_squares
from scipy.stats import chi2, norm

from .case import CoatedPlateCase
from .errors import number_text, range_text
from .forward import SYMBOLS, UNKNOWNS, ForwardModel, forward_model, parameter_bounds
from .identification import Identification, Measurement, MonteCarlo, Undecidable

#: Forward-difference step of the Jacobian in ln(theta): truncation error ~ step/2 x (d2q/dx2)/(dq/dx) ~ 1e-4
#: relative; the solvers' noise over the step: ~ (ODE rtol 1e-10)/step = 1e-6 relative for the ODEs, and for the
#: time-stepped unified model (smooth in the parameters to ~1e-8 in d_m and F_m, 1e-7 in e, 3e-7 in t_t, relative:
#: measured as the residual of a quadratic fit over +-2e-3 in ln 2h1 at the Fig. 12 case) <= 0.05 % of the slope for
#: d_m and up to ~2 % for t_t: far below the intervals they give.
JACOBIAN_STEP = 1e-4
#: The largest interval half-width, (hi - lo)/2, accepted, as a fraction of the estimate.
MAX_RELATIVE_HALF_WIDTH = 0.5
#: The largest condition number kappa (2-norm) of the relative sensitivity matrix S = d ln q_i / d ln theta_j for two
#: unknowns. Its smallest singular value is |S|/kappa; with |S| of order 1 (the entries are <= ~1 for these
#: quantities), beyond kappa = 1e3 a 0.1 % error of a measured quantity moves ln(theta) by the order of 1 along the
#: combination of the unknowns the data do not see, whatever the sd.
MAX_CONDITION = 1e3
#: The chi-square test of the fit: refused when P(chi^2 >= observed) < this (with as many measurements as unknowns
#: the fit is exact inside the valid range; a residual is then left only on a bound: tested with one degree of freedom).
CHI2_SIGNIFICANCE = 1e-3
#: least_squares' xtol and ftol: the fit stops when a step changes ln(theta) by less than ~1e-8 |ln theta| (a relative
#: change of theta ~1e-7, far below any interval) or chi^2 by less than this fraction.
FIT_XTOL = 1e-8
#: least_squares' gtol: the fit also stops when the gradient of chi^2/2 in ln(theta) (residuals in units of their sd)
#: is below this; the step it leaves is ~ gtol sigma (sigma: the interval's sd of ln theta), negligible.
FIT_GTOL = 1e-6
#: The residual evaluations least_squares may use (each iteration one, plus one forward solve per unknown and impact
#: for the Jacobian): a decided one-impact fit from the centre of the valid range takes <= 12; a joint fit of 2h1 and
#: E1 to three deep impacts, where the data see mostly E1/2h1, took 30 to 60 from a start a factor 1.5 off.
MAX_EVALUATIONS = 60


# --- the problem -----------------------------------------------------------------------------------------------

def check_known(case: CoatedPlateCase, unknowns: tuple, ranges: dict, model: str) -> None:
    """Undecidable if a KNOWN film property puts the case outside the model's valid range (no solution inside it)."""
    known = [("film_poisson_ratio", "nu1", case.film_poisson_ratio, ranges["nu1"])]
    if "film_thickness" not in unknowns:
        known.append(("film_thickness", "R/(2h1)", case.radius_ratio, ranges["radius_ratio"]))
    if "film_youngs_modulus" not in unknowns:
        known.append(("film_youngs_modulus", "E2/E1", case.modulus_ratio, ranges["modulus_ratio"]))
    for name, ratio, value, (lo, hi) in known:
        if not lo <= value <= hi:
            raise Undecidable(name, f"the known {ratio} lies outside the {model} model's valid range, so no "
                              "solution lies inside it", {ratio: value, "valid range": (lo, hi)})


class _Evaluator:
    """The forward model at x = ln(theta) of the unknowns and an impact velocity, each solve cached (one
    identification's cache)."""

    def __init__(self, case: CoatedPlateCase, unknowns: tuple, model: ForwardModel):
        self.case, self.unknowns, self.model = case, unknowns, model
        self.solve = model.solver()
        self.cache = {}

    def case_at(self, x, velocity: float | None = None) -> CoatedPlateCase:
        changes = {u: float(math.exp(v)) for u, v in zip(self.unknowns, x)}
        if velocity is not None:
            changes["impact_velocity"] = float(velocity)
        return self.case.with_(**changes)

    def __call__(self, x, velocity: float) -> dict:
        key = (tuple(float(v) for v in x), float(velocity))
        if key not in self.cache:
            self.cache[key] = self.solve(self.case_at(key[0], velocity))
        return self.cache[key]


@dataclass(frozen=True)
class _Problem:
    """One generalised least-squares problem (I1): the evaluator, the measured rows (quantities, their impact
    velocities, values, the noise sd), the bounds of x = ln(theta), the forward model's valid ranges, the model's
    error covariance `model_covariance` (Eq. I3; zeros without it), the lower Cholesky factor `whitener` of the
    full covariance diag(sd^2) + model_covariance and the ModelError of each velocity."""
    evaluate: _Evaluator
    quantities: tuple
    velocities: tuple
    values: np.ndarray
    sd: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    ranges: dict
    model_covariance: np.ndarray
    whitener: np.ndarray
    model_errors: tuple = ()

    def model_values(self, x) -> np.ndarray:
        return np.array([self.evaluate(x, v)[q] for q, v in zip(self.quantities, self.velocities)], float)

    def whiten(self, a: np.ndarray) -> np.ndarray:
        """L^-1 a, L the whitener (C = L L^T)."""
        return solve_triangular(self.whitener, a, lower=True)

    def residuals(self, x, values=None) -> np.ndarray:
        """r = L^-1 (q(theta) - q_measured) (I1; with a diagonal C: r_i = (q_i(theta) - q_i,measured)/sd_i)."""
        return self.whiten(self.model_values(x) - (self.values if values is None else values))

    def jacobian(self, x) -> np.ndarray:
        """d q_i / d x_j by forward differences (backward at the upper bound), step JACOBIAN_STEP."""
        x = np.asarray(x, float)
        q0 = self.model_values(x)
        cols = []
        for j in range(len(x)):
            h = JACOBIAN_STEP if x[j] + JACOBIAN_STEP <= self.upper[j] else -JACOBIAN_STEP
            xj = x.copy()
            xj[j] += h
            cols.append((self.model_values(xj) - q0) / h)
        return np.stack(cols, axis=1)


def row_labels(quantities: tuple, velocities: tuple, single: bool) -> tuple:
    """The name of each measured row: its quantity when the data are one impact with each quantity once (`single`),
    else 'quantity at V0 m/s', with '#n' for the n-th repeat."""
    if single:
        return tuple(quantities)
    seen, out = {}, []
    for q, v in zip(quantities, velocities):
        n = seen[(q, v)] = seen.get((q, v), 0) + 1
        out.append(f"{q} at {v:.4g} m/s" + (f" #{n}" if n > 1 else ""))
    return tuple(out)


def _problem(case, measurements, unknowns, model: str, film_model: str | None = None) -> _Problem:
    fm = forward_model(model, film_model)
    ranges = fm.ranges()
    check_known(case, unknowns, ranges, model)
    bounds = np.log([parameter_bounds(case, u, ranges) for u in unknowns])
    sd = np.array([m.standard_uncertainty for m in measurements], float)
    velocities = tuple(float(m.impact_velocity if m.impact_velocity is not None else case.require_velocity())
                       for m in measurements)
    return _Problem(_Evaluator(case, unknowns, fm), tuple(m.quantity for m in measurements), velocities,
                    np.array([m.value for m in measurements], float), sd, bounds[:, 0], bounds[:, 1], ranges,
                    np.zeros((len(sd), len(sd))), np.diag(sd))


def with_model_error(problem: _Problem, x, options: "IdentifyOptions", model: str) -> _Problem:
    """The problem with the model's error at x (Eq. I3): for each impact velocity the ModelError of the case at x
    (analytic.model_error, the case's d_m/(2h1) of the forward model), sigma_i = its sd at the model's value, and
    model_covariance_ij = sigma_i sigma_j for rows of the same quantity and velocity (one error, measured twice),
    0 otherwise."""
    from .model_error import TABLE_SPREAD, model_error
    spread = TABLE_SPREAD if options.fem_spread else None
    errors, sigma = {}, np.zeros(len(problem.values))
    for i, (q, v) in enumerate(zip(problem.quantities, problem.velocities)):
        if v not in errors:
            case = problem.evaluate.case_at(x, v)
            depth = problem.evaluate(x, v)["max_depth"] / case.film_thickness
            errors[v] = model_error(case, model, options.error_table, depth_ratio=depth, exclude=options.exclude,
                                    spread=spread)
        sigma[i] = errors[v].sd(q, problem.evaluate(x, v)[q])
    same = np.array([[qa == qb and va == vb for qb, vb in zip(problem.quantities, problem.velocities)]
                     for qa, va in zip(problem.quantities, problem.velocities)], float)
    m = same * np.outer(sigma, sigma)
    chol = np.linalg.cholesky(np.diag(problem.sd ** 2) + m)
    return replace(problem, model_covariance=m, whitener=chol, model_errors=tuple(errors.items()))


def _fit(problem: _Problem, x0, values=None):
    """least_squares of (I1) from x0 (clipped into the bounds): (x, converged)."""
    x0 = np.clip(np.asarray(x0, float), problem.lower, problem.upper)
    res = least_squares(lambda x: problem.residuals(x, values), x0,
                        jac=lambda x: problem.whiten(problem.jacobian(x)),
                        bounds=(problem.lower, problem.upper), method="dogbox", xtol=FIT_XTOL, ftol=FIT_XTOL,
                        gtol=FIT_GTOL, max_nfev=MAX_EVALUATIONS)
    return res.x, res.status > 0


def _log_covariance(problem: _Problem, jac: np.ndarray) -> np.ndarray:
    """C_x = (J^T C^-1 J)^(-1) (I2), or Undecidable when J^T C^-1 J is singular."""
    jw = problem.whiten(jac)
    a = jw.T @ jw
    if not np.all(np.isfinite(a)) or np.linalg.matrix_rank(a) < a.shape[0]:
        raise Undecidable(", ".join(problem.evaluate.unknowns), "J^T W J is singular: the measured quantities do "
                          f"not depend on the unknowns independently ({', '.join(problem.quantities)})",
                          {"J^T W J": a.tolist()})
    return np.linalg.inv(a)


def model_shares(problem: _Problem, jac: np.ndarray, cx: np.ndarray) -> np.ndarray:
    """Per unknown, the share of the variance of ln(theta) that the model's error contributes: with the estimator's
    gain G = C_x J^T C^-1, (G M G^T)_jj / (C_x)_jj (M the model_covariance; 0 without it)."""
    c = problem.whitener @ problem.whitener.T
    g = cx @ jac.T @ np.linalg.inv(c)
    return np.diag(g @ problem.model_covariance @ g.T) / np.diag(cx)


# --- the result ------------------------------------------------------------------------------------------------

#: The largest share of an unknown's variance that the model's own error may contribute before `identify` refuses:
#: beyond it the model, not the measurement, sets the interval (its sd is then more than twice the noise's part), and
#: more precise measurements would not narrow it.
MAX_MODEL_SHARE = 0.8


@dataclass(frozen=True)
class IdentifyOptions:
    """How `identify` decides: the interval's `confidence`; `monte_carlo` samples (0: none) and their `seed`; the
    unified law's `film_model` ('<kinematics>/<gap>'; None: small/paraboloid); `model_error`: include the forward
    model's measured error in the covariance (Eq. I3), from `error_table` (None: the recommender's,
    analytic/data/validation_errors.json) without the points labelled in `exclude`, and with it, where `fem_spread`,
    the FEM's code-to-code spread in quadrature (analytic.model_error, Eq. M3); the refusals' bounds:
    `max_half_width` (of an interval, as a fraction of its estimate) and `max_model_share` (of an unknown's variance
    from the model's error)."""
    confidence: float = 0.95
    monte_carlo: int = 0
    seed: int = 0
    film_model: str | None = None
    model_error: bool = True
    error_table: dict | None = None
    exclude: tuple = ()
    max_half_width: float = MAX_RELATIVE_HALF_WIDTH
    max_model_share: float = MAX_MODEL_SHARE
    fem_spread: bool = True

    def __post_init__(self):
        if not (isinstance(self.confidence, float) and 0.0 < self.confidence < 1.0):
            raise ValueError(f"confidence must lie in the open interval (0, 1), got {self.confidence!r}")
        if not (isinstance(self.monte_carlo, int) and self.monte_carlo >= 0):
            raise ValueError(f"monte_carlo must be an integer >= 0 (the number of samples), got {self.monte_carlo!r}")
        for name in ("max_half_width", "max_model_share"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
                raise ValueError(f"{name} must be a number > 0, got {v!r}")


# --- the checks ------------------------------------------------------------------------------------------------

def _check_fit(problem: _Problem, x, r: np.ndarray, at_bound: tuple, labels: tuple) -> None:
    """The chi-square test (CHI2_SIGNIFICANCE): Undecidable when the residual is incompatible with the covariance."""
    n, p = len(problem.quantities), len(x)
    dof = max(n - p, 1)
    c2 = float(r @ r)
    limit = float(chi2.ppf(1.0 - CHI2_SIGNIFICANCE, dof))
    if c2 > limit:
        worst = labels[int(np.argmax(np.abs(r)))]
        where = f" (on the bound of {', '.join(at_bound)})" if at_bound else ""
        raise Undecidable(worst, "no solution inside the forward model's valid range is compatible with the "
                          f"measurements{where}: the chi-square test fails at significance {CHI2_SIGNIFICANCE:g}",
                          {"chi^2": c2, f"chi^2 limit ({dof} dof)": limit,
                           **{f"whitened residual of {k}": float(v) for k, v in zip(labels, r)},
                           **{SYMBOLS[u]: math.exp(v) for u, v in zip(problem.evaluate.unknowns, x)}})


def _check_condition(problem: _Problem, sens: np.ndarray, labels: tuple) -> float:
    """cond(d ln q / d ln theta); Undecidable above MAX_CONDITION (two or more unknowns)."""
    if sens.shape[1] < 2:
        return 1.0
    kappa = float(np.linalg.cond(sens))
    if not kappa <= MAX_CONDITION:
        raise Undecidable(", ".join(labels), "the measured quantities depend on "
                          f"{' and '.join(SYMBOLS[u] for u in problem.evaluate.unknowns)} in nearly the same way: the "
                          f"relative sensitivity matrix is ill-conditioned (bound {MAX_CONDITION:g})",
                          {"condition number": kappa, **_sensitivity_numbers(problem, sens, labels)})
    return kappa


def _sensitivity_numbers(problem: _Problem, sens: np.ndarray, labels: tuple) -> dict:
    return {f"d ln {label.replace(q, SYMBOLS[q], 1)}/d ln {SYMBOLS[u]}": float(sens[i, j])
            for i, (label, q) in enumerate(zip(labels, problem.quantities))
            for j, u in enumerate(problem.evaluate.unknowns)}


def _check_widths(problem: _Problem, estimates: dict, intervals: dict, sens: np.ndarray, labels: tuple,
                  max_half_width: float) -> None:
    """Undecidable when an interval's half-width exceeds `max_half_width` of its estimate."""
    for u in problem.evaluate.unknowns:
        lo, hi = intervals[u]
        w = 0.5 * (hi - lo) / estimates[u]
        if not w <= max_half_width:
            measured = ", ".join(dict.fromkeys(problem.quantities))
            verb = "depends" if len(problem.quantities) == 1 else "depend"
            raise Undecidable(u, f"the measured {measured} barely {verb} on {SYMBOLS[u]} ({u}) here, or not beyond "
                              f"the model's error: its interval's half-width exceeds {100 * max_half_width:g} % of the "
                              "estimate", {SYMBOLS[u]: estimates[u], "interval": (lo, hi), "half-width / estimate": w,
                                           **_sensitivity_numbers(problem, sens, labels)})


def _check_model_share(problem: _Problem, shares: np.ndarray, max_share: float) -> None:
    """Undecidable when the model's own error contributes more than `max_share` of an unknown's variance."""
    for u, share in zip(problem.evaluate.unknowns, shares):
        if share > max_share:
            raise Undecidable(u, f"the forward model's own error, not the measurement noise, sets the interval of "
                              f"{SYMBOLS[u]}: more precise measurements would not narrow it (bound "
                              f"{100 * max_share:g} % of its variance)",
                              {"share of the variance from the model's error": float(share),
                               "model error": "; ".join(me.text() for _, me in problem.model_errors)})


def validity_warnings(problem: _Problem, x, intervals: dict, model: str) -> tuple[str, ...]:
    """Where the forward model is extrapolated at the estimate (d_m/(2h1) outside the depth range of its law, at any
    impact), intervals that reach beyond the valid range of an unknown (as analytic.validity warns of a prediction),
    and a model error read outside the validated region."""
    out = []
    lo, hi = problem.ranges["depth_ratio"]
    for v in dict.fromkeys(problem.velocities):
        ratio = problem.evaluate(x, v)["max_depth"] / problem.evaluate.case_at(x).film_thickness
        if not lo <= ratio <= hi:
            out.append(f"{model} model: d_m/(2h1) = {number_text(ratio)} at the estimate (V0 = {v:.4g} m/s) is "
                       f"outside the depth range {range_text((lo, hi))} of its contact law: the model is extrapolated")
    for u, blo, bhi in zip(problem.evaluate.unknowns, np.exp(problem.lower), np.exp(problem.upper)):
        ilo, ihi = intervals[u]
        if ilo < blo or ihi > bhi:
            out.append(f"{SYMBOLS[u]}: the interval [{number_text(ilo)}, {number_text(ihi)}] reaches beyond the "
                       f"{model} model's valid range [{number_text(blo)}, {number_text(bhi)}]")
    for v, me in problem.model_errors:
        if me.extrapolated:
            out.append(f"model error at V0 = {v:.4g} m/s: {me.text()}")
    return tuple(out)


# --- identify --------------------------------------------------------------------------------------------------

def check_request(measurements, unknowns) -> tuple[tuple, tuple]:
    """(measurements, unknowns) as tuples, validated: Measurement objects, unknowns among UNKNOWNS (distinct, not
    empty); Undecidable with fewer distinct measured (quantity, velocity) pairs than unknowns (a repeat measures the
    same thing again)."""
    measurements, unknowns = tuple(measurements), tuple(unknowns)
    if not all(isinstance(m, Measurement) for m in measurements):
        raise ValueError("measurements must be Measurement objects (quantity, value, standard_uncertainty)")
    bad = [u for u in unknowns if u not in UNKNOWNS]
    if bad or not unknowns or len(set(unknowns)) != len(unknowns):
        raise ValueError(f"unknowns must be distinct names among {', '.join(UNKNOWNS)}, got {list(unknowns)}")
    distinct = list(dict.fromkeys((m.quantity, m.impact_velocity) for m in measurements))
    if len(distinct) < len(unknowns):
        names = ", ".join(q for q, _ in distinct)
        raise Undecidable(", ".join(unknowns), f"{len(distinct)} measured quantit"
                          f"{'y' if len(distinct) == 1 else 'ies'} ({names or 'none'}) cannot decide "
                          f"{len(unknowns)} unknowns: measure another quantity or impact, or give "
                          f"{' or '.join(SYMBOLS[u] for u in unknowns)} as known",
                          {"measured quantities": len(distinct), "unknowns": len(unknowns)})
    return measurements, unknowns


def method_text(problem: _Problem, model: str, confidence: float, solves: int) -> str:
    u = problem.evaluate.unknowns
    bounds = ", ".join(f"{SYMBOLS[k]} in [{number_text(math.exp(lo))}, {number_text(math.exp(hi))}]"
                       for k, lo, hi in zip(u, problem.lower, problem.upper))
    impacts = len(set(problem.velocities))
    spread = any(me.spread is not None for _, me in problem.model_errors)
    error = ("the forward model's measured error at each impact (analytic.model_error, Eq. M1"
             + (", with the FEM's code-to-code spread in quadrature, Eq. M3" if spread else "")
             + ") added to the measurement covariance (Eq. I3)" if problem.model_errors else "the measurement noise only")
    return (f"generalised least squares in {', '.join(f'ln {SYMBOLS[k]}' for k in u)} (scipy least_squares, dogbox "
            f"trust region) of {len(problem.quantities)} measured values of "
            f"{', '.join(SYMBOLS[q] for q in dict.fromkeys(problem.quantities))} at {impacts} impact velocit"
            f"{'y' if impacts == 1 else 'ies'}, forward model: {problem.evaluate.model.text}, bounded to its valid "
            f"range ({bounds}); covariance: {error}; Jacobian by forward differences in ln(theta), step "
            f"{JACOBIAN_STEP:g}; {100 * confidence:g} % interval by Gauss' linearised propagation, covariance "
            "(J^T C^-1 J)^-1 at the solution, interval exp(ln theta +- z sigma); "
            f"{solves} forward solves")


def _result(problem: _Problem, x, model: str, options: IdentifyOptions) -> Identification:
    """The Identification at the solution x, after the refusal checks (chi-square, conditioning, model share,
    width)."""
    u = problem.evaluate.unknowns
    single = len(set(problem.velocities)) == 1 and len(set(problem.quantities)) == len(problem.quantities)
    labels = row_labels(problem.quantities, problem.velocities, single)
    at_bound = tuple(k for k, v, lo, hi in zip(u, x, problem.lower, problem.upper) if v - lo < 1e-9 or hi - v < 1e-9)
    r = problem.residuals(x)
    _check_fit(problem, x, r, at_bound, labels)
    jac = problem.jacobian(x)
    sens = jac / problem.model_values(x)[:, None]
    kappa = _check_condition(problem, sens, labels)
    cx = _log_covariance(problem, jac)
    shares = model_shares(problem, jac, cx)
    _check_model_share(problem, shares, options.max_model_share)
    z = float(norm.ppf(0.5 + 0.5 * options.confidence))
    theta, sigma = np.exp(x), np.sqrt(np.diag(cx))
    estimates = {k: float(t) for k, t in zip(u, theta)}
    intervals = {k: (float(math.exp(v - z * s)), float(math.exp(v + z * s))) for k, v, s in zip(u, x, sigma)}
    _check_widths(problem, estimates, intervals, sens, labels, options.max_half_width)
    by_velocity = {v: dict(problem.evaluate(x, v)) for v in dict.fromkeys(problem.velocities)}
    solves = len(problem.evaluate.cache)
    return Identification(
        model=model, unknowns=u, quantities=problem.quantities, velocities=problem.velocities, labels=labels,
        estimates=estimates, intervals=intervals, confidence=options.confidence,
        covariance=cx * np.outer(theta, theta), log_covariance=cx, jacobian=jac, sensitivities=sens,
        forward=by_velocity[problem.velocities[0]], forward_by_velocity=by_velocity,
        residuals={k: float(v) for k, v in zip(labels, r)}, chi_square=float(r @ r),
        degrees_of_freedom=len(r) - len(u), condition_number=kappa, at_bound=at_bound,
        bounds={k: (float(math.exp(lo)), float(math.exp(hi))) for k, lo, hi in zip(u, problem.lower, problem.upper)},
        model_error=tuple(f"V0 = {v:.4g} m/s: {me.text()}" for v, me in problem.model_errors),
        model_share={k: float(s) for k, s in zip(u, shares)}, solves=solves,
        method=method_text(problem, model, options.confidence, solves),
        warnings=validity_warnings(problem, x, intervals, model))


def _options(options: IdentifyOptions | None, overrides: dict) -> IdentifyOptions:
    names = {f.name for f in fields(IdentifyOptions)}
    bad = sorted(set(overrides) - names)
    if bad:
        raise ValueError(f"identify: unknown option(s) {', '.join(bad)}; the options are {', '.join(sorted(names))}")
    return replace(options or IdentifyOptions(), **overrides)


def _solve(problem: _Problem, x0, model: str, options: IdentifyOptions):
    """Fit (I1) from x0; with the model's error, its covariance at the first solution and a second fit from there
    (the error depends on the case through Eqs. R1, R1'). (problem, x); Undecidable if a fit does not converge."""
    passes = 2 if options.model_error else 1
    x = np.asarray(x0, float)
    for k in range(passes):
        if options.model_error:
            problem = with_model_error(problem, np.clip(x, problem.lower, problem.upper), options, model)
        x, converged = _fit(problem, x)
        if not converged:
            u = problem.evaluate.unknowns
            raise Undecidable(", ".join(u), f"the least-squares fit did not converge in {MAX_EVALUATIONS} "
                              "evaluations", {SYMBOLS[n]: math.exp(v) for n, v in zip(u, x)})
    return problem, x


def identify(case: CoatedPlateCase, measurements, unknowns=("film_thickness",), model: str = "unified",
             options: IdentifyOptions | None = None, **overrides) -> Identification:
    """The unknown film properties (`unknowns`: film_thickness = 2h1 and/or film_youngs_modulus = E1) from the
    `measurements` (Measurement objects, of one or several impacts: each at its impact_velocity, else the case's) on
    `case` (the known sphere, plate, nu1, rho1; its values of the unknowns are the starting point), by generalised
    least squares in ln(theta) through the forward model `model` (FORWARD_MODELS), with the confidence interval of
    Gauss' linearised propagation (Eq. I2) of the measurement noise and, by default, of the model's own measured
    error (Eq. I3; the module's docstring). `options` (IdentifyOptions), or its fields as keywords (confidence,
    monte_carlo, seed, film_model, model_error, error_table, exclude, max_half_width, max_model_share, fem_spread).

    Raises ValueError for bad input (naming the parameter) and Undecidable (a ValueError) where the data cannot
    decide: fewer measured quantities than unknowns, no solution compatible with the measurements inside the model's
    valid range (chi-square), an ill-conditioned sensitivity matrix (MAX_CONDITION), an interval set by the model's
    error rather than the measurements (max_model_share) or wider than max_half_width of the estimate. A solution at
    which the model is extrapolated is a warning of the result (Identification.warnings)."""
    if not isinstance(case, CoatedPlateCase):
        raise ValueError(f"case must be a CoatedPlateCase, got {type(case).__name__}")
    options = _options(options, overrides)
    measurements, unknowns = check_request(measurements, unknowns)
    if any(m.impact_velocity is None for m in measurements) or not measurements:
        case.require_velocity()
    problem = _problem(case, measurements, unknowns, model, options.film_model)
    problem, x = _solve(problem, np.log([getattr(case, u) for u in unknowns]), model, options)
    result = _result(problem, x, model, options)
    if options.model_error and options.film_model not in (None, "small/paraboloid"):
        result = replace(result, warnings=result.warnings + (
            f"model error: measured for the small-strain law on the small-strain FEM; the law fitted in "
            f"{options.film_model} was not validated there",))
    if options.monte_carlo:
        mc = monte_carlo_check(problem, x, options.confidence, options.monte_carlo, options.seed)
        result = replace(result, monte_carlo=mc, method=result.method + (
            f"; Monte Carlo check: {mc.samples} samples of the measurements (N(measured, C), seed {mc.seed}) "
            f"re-identified, {100 * options.confidence:g} % percentile interval"))
    return result


def monte_carlo_check(problem: _Problem, x, confidence: float, samples: int, seed: int) -> MonteCarlo:
    """Draw `samples` measurement sets from N(measured, C) (C = L L^T the covariance of Eq. I3: the noise and the
    model's error, both as random), re-identify each (no refusal checks) from the Gauss-Newton step from the estimate x (the Jacobian at x: no new
    solve), and give the percentile interval of the estimates and each sample's linearised sigma of ln(theta)."""
    rng = np.random.default_rng(seed)
    draws = problem.values + rng.standard_normal((samples, len(problem.values))) @ problem.whitener.T
    step = np.linalg.pinv(problem.whiten(problem.jacobian(x)))
    xs, sds, failed = [], [], 0
    for values in draws:
        try:
            xk, ok = _fit(problem, x - step @ problem.residuals(x, values), values)
            jw = problem.whiten(problem.jacobian(xk))
            sk = np.sqrt(np.diag(np.linalg.inv(jw.T @ jw)))
        except (RuntimeError, np.linalg.LinAlgError):
            ok = False
        if not ok or not np.all(np.isfinite(sk)):
            failed += 1
            continue
        xs.append(xk)
        sds.append(sk)
    est = np.exp(np.array(xs, float).reshape(-1, len(x)))
    lo, hi = 50.0 * (1.0 - confidence), 50.0 * (1.0 + confidence)
    intervals = {u: ((float(np.percentile(est[:, j], lo)), float(np.percentile(est[:, j], hi))) if len(est) else
                     (math.nan, math.nan)) for j, u in enumerate(problem.evaluate.unknowns)}
    return MonteCarlo(samples=samples, seed=seed, estimates=est, log_sd=np.array(sds, float).reshape(-1, len(x)),
                      intervals=intervals, failed=failed)


def centred_start(case: CoatedPlateCase, unknowns, model: str = "unified",
                  film_model: str | None = None) -> CoatedPlateCase:
    """`case` with each unknown at the geometric centre of its valid range (a starting point that is not the answer)."""
    ranges = forward_model(model, film_model).ranges()
    return case.with_(**{u: math.sqrt(math.prod(parameter_bounds(case, u, ranges))) for u in unknowns})


__all__ = ["Measurement", "Identification", "IdentifyOptions", "MonteCarlo", "Undecidable", "identify",
           "centred_start", "check_known"]

"""The inverse problem: the film (its thickness 2h1 and/or its modulus E1) from measured impact quantities.

Section 3.6 of the paper remarks that the impact model "can pave the way for non-destructive evaluation of coating
thickness". Here that is a procedure. Given the known sphere, plate, film Poisson ratio and density and V0 (an
`analytic.case.CoatedPlateCase`, whose film_thickness / film_youngs_modulus are the starting values of the
unknowns) and measured impact quantities q_i (contact duration t_t, restitution e, maximum depth d_m, maximum force
F_m; each a `Measurement` with its standard uncertainty sd_i), the unknowns theta_j are those that minimise

    chi^2(x) = sum_i r_i(x)^2,   r_i = (q_i(theta) - q_i,measured) / sd_i,   x_j = ln theta_j              (I1)

(weighted least squares in log parameters; scipy.optimize.least_squares, method dogbox: a rectangular trust region
intersected with the bounds), with q_i(theta) the forward model (`forward`: the unified model, the contact law U1 on
the plate's own response, by default; unified-zener or the deep model of Eq. 15 on request) and x bounded to the
range where that model is valid (`parameter_bounds`: R/(2h1) and E2/E1 in the ranges its contact law was fitted on,
analytic.unified.law_ranges, or Eq. 63's for the deep model, analytic.validity). The Jacobian J_ij = d q_i / d x_j
is a forward difference with the step JACOBIAN_STEP in ln theta (one forward solve per unknown per iteration; every
solve is cached).

The interval is Gauss' linearised propagation of the measurement uncertainties through the forward model: the
covariance of x at the solution is

    C_x = (J^T W J)^(-1),   W = diag(1 / sd_i^2)                                                             (I2)

and the interval of theta_j at the confidence c is exp(x_j +- z sigma_j), sigma_j^2 = (C_x)_jj, z = Phi^(-1)((1+c)/2)
(the normal quantile). `identify(..., monte_carlo=N)` checks it: N sets of measurements drawn from N(q_measured, sd^2),
each re-identified from the estimate, and the percentiles (1-c)/2, (1+c)/2 of the N estimates.

Refusals (`Undecidable`, a ValueError naming the quantity and the numbers): fewer measurements than unknowns; a fit
whose chi^2 is incompatible with the uncertainties (no solution inside the model's valid range: the chi-square test
at the significance CHI2_SIGNIFICANCE); for two unknowns, a relative sensitivity matrix d ln q / d ln theta whose
condition number exceeds MAX_CONDITION (the quantities measured do not tell the unknowns apart); an interval whose
half-width exceeds MAX_RELATIVE_HALF_WIDTH of the estimate (the quantities measured barely depend on the unknown,
e.g. e as lambda -> 0, where the plate takes no energy and e -> 1 whatever the film). A solution at which the model
is extrapolated (d_m/(2h1) outside the depth range of its law) or an interval reaching beyond the valid range is a
warning of the result (`Identification.warnings`), as analytic.validity warns of a prediction.

Pure numpy/scipy; imports nothing from fem/.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import chi2, norm

from .case import CoatedPlateCase
from .errors import number_text, range_text

#: The measurable impact quantities (SI units: s, -, m, N), the keys of `forward`'s dict.
QUANTITIES = ("contact_duration", "restitution", "max_depth", "max_force")
#: Their symbols in the text of results and refusals.
SYMBOLS = {"contact_duration": "t_t", "restitution": "e", "max_depth": "d_m", "max_force": "F_m",
           "film_thickness": "2h1", "film_youngs_modulus": "E1"}
#: The unknowns that can be identified (fields of CoatedPlateCase).
UNKNOWNS = ("film_thickness", "film_youngs_modulus")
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
#: The residual evaluations least_squares may use (each iteration one, plus one forward solve per unknown for the
#: Jacobian; a decided fit from the centre of the valid range takes <= 12).
MAX_EVALUATIONS = 30


class Undecidable(ValueError):
    """The data cannot decide the unknown: `quantity` (the unknown or the measured quantity at fault), `reason` and
    the `numbers` behind it."""

    def __init__(self, quantity: str, reason: str, numbers: dict | None = None):
        self.quantity, self.reason, self.numbers = quantity, reason, dict(numbers or {})
        text = f"{quantity}: {reason}"
        if self.numbers:
            text += " (" + ", ".join(f"{k} = {_text(v)}" for k, v in self.numbers.items()) + ")"
        super().__init__(text)

    def as_dict(self) -> dict:
        return dict(type="Undecidable", quantity=self.quantity, reason=self.reason, numbers=_plain(self.numbers),
                    message=str(self))


def _text(v) -> str:
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_text(x) for x in v) + "]"
    return number_text(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def _plain(obj):
    """numpy arrays and scalars as lists and floats (for JSON)."""
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


@dataclass(frozen=True)
class Measurement:
    """One measured impact quantity: `quantity` (one of QUANTITIES), its `value` in SI units and its standard
    uncertainty `standard_uncertainty` (same units, > 0)."""
    quantity: str
    value: float
    standard_uncertainty: float

    def __post_init__(self):
        if self.quantity not in QUANTITIES:
            raise ValueError(f"quantity must be one of {', '.join(QUANTITIES)}, got {self.quantity!r}")
        for name in ("value", "standard_uncertainty"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} of the {self.quantity} measurement must be a finite number > 0, got {v!r}")
        if self.quantity == "restitution" and self.value > 1.0:
            raise ValueError(f"value of the restitution measurement must lie in (0, 1], got {self.value!r}")


# --- the forward model ----------------------------------------------------------------------------------------

def unified_values(u) -> dict:
    """The four QUANTITIES of an analytic.unified.UnifiedImpact (SI units)."""
    return dict(contact_duration=u.contact_duration_si, restitution=u.restitution, max_depth=u.max_depth_si,
                max_force=u.max_force_si)


def unified_solver(film_model: str | None = None) -> Callable[[CoatedPlateCase], dict]:
    """case -> the four quantities of the unified model (analytic.unified_plate.solve_unified_plate: the law U1 fitted
    in `film_model`, default small/paraboloid, on the FEM-tabulated plate, or Mindlin's where the table does not
    cover the case), the law file read once."""
    from .unified import load_law
    from .unified_plate import solve_unified_plate
    law = load_law()
    return lambda case: unified_values(solve_unified_plate(case, setting=film_model, law=law))


def unified_zener_solver(film_model: str | None = None) -> Callable[[CoatedPlateCase], dict]:
    """case -> the four quantities of the unified-zener model (analytic.unified.solve_unified: Zener's Eq. 4 with
    the law U1 fitted in `film_model`), the law file read once."""
    from .unified import load_law, solve_unified
    law = load_law()
    return lambda case: unified_values(solve_unified(case, setting=film_model, law=law))


def deep_solver() -> Callable[[CoatedPlateCase], dict]:
    """case -> the four quantities of the deep model (Eq. 2 in Zener's Eq. 4, the ODE of Eq. 15:
    analytic.model.model_row's *_ode values)."""
    from .model import model_row, regime_models

    def solve(case: CoatedPlateCase) -> dict:
        row = model_row(case, regime_models(case)["deep"], case.require_velocity())
        return {q: row[f"{q}_ode"] for q in QUANTITIES}
    return solve


def unified_ranges(film_model: str | None = None) -> dict:
    """modulus_ratio, radius_ratio, nu1, depth_ratio: the ranges the unified law (of `film_model`) was fitted on
    (law_ranges)."""
    from .unified import law_ranges
    return law_ranges(film_model)


def deep_ranges() -> dict:
    """Eq. (63)'s fitted E2/E1, R/(2h1) (Appendix A1), Eq. (64)'s nu1 and gamma's calibration depth
    d_m/(2h1) <= 0.4 (Appendix A2): analytic.validity's ranges of the deep model."""
    from .contact import MODULUS_RATIO_RANGE, RADIUS_RATIO_RANGE, gamma2_ranges, load_coefficients
    from .validity import GAMMA_DEPTH_RATIO
    data = load_coefficients()
    nu1 = gamma2_ranges(data)[0] if data is not None else (0.21, 0.21)
    return dict(modulus_ratio=MODULUS_RATIO_RANGE, radius_ratio=RADIUS_RATIO_RANGE, nu1=nu1,
                depth_ratio=(0.0, GAMMA_DEPTH_RATIO))


@dataclass(frozen=True)
class ForwardModel:
    """A forward model: `solver()` -> a function case -> the four QUANTITIES in SI units (its data read once),
    `ranges()` -> where it is valid (modulus_ratio E2/E1, radius_ratio R/(2h1), nu1, depth_ratio d_m/(2h1)), and
    its description."""
    solver: Callable[[], Callable[[CoatedPlateCase], dict]]
    ranges: Callable[[], dict]
    text: str


#: The forward models by name: another model is registered by adding one entry.
FORWARD_MODELS = {
    "unified": ForwardModel(unified_solver, unified_ranges,
                            "unified model (the contact law U1 on the FEM-tabulated plate, analytic.unified_plate)"),
    "unified-zener": ForwardModel(unified_zener_solver, unified_ranges,
                                  "unified-zener model (Zener's Eq. 4 with the contact law U1, analytic.unified)"),
    "deep": ForwardModel(deep_solver, deep_ranges, "deep model (Eq. 2 in Zener's Eq. 4: the ODE of Eq. 15)"),
}


def forward_model(model: str, film_model: str | None = None) -> ForwardModel:
    """FORWARD_MODELS[model]; with `film_model` ('<kinematics>/<gap>' of the unified law, e.g. 'neo-hookean/sphere'),
    the unified models with the law fitted in it (the deep model is the paper's: no film model)."""
    if model not in FORWARD_MODELS:
        raise ValueError(f"model must be one of {', '.join(FORWARD_MODELS)}, got {model!r}")
    fm = FORWARD_MODELS[model]
    if film_model is None:
        return fm
    if model == "deep":
        raise ValueError("film_model applies to the unified models; the deep model (Eq. 2) has none")
    from .model import check_film_model
    check_film_model(film_model)
    return ForwardModel(functools.partial(fm.solver, film_model), functools.partial(fm.ranges, film_model),
                        f"{fm.text}, law fitted in {film_model}")


def forward(case: CoatedPlateCase, model: str = "unified", film_model: str | None = None) -> dict:
    """contact_duration [s], restitution, max_depth [m], max_force [N] of `case` by the forward model `model`
    (FORWARD_MODELS; `film_model`: forward_model)."""
    return forward_model(model, film_model).solver()(case)


# --- the problem -----------------------------------------------------------------------------------------------

def parameter_bounds(case: CoatedPlateCase, unknown: str, ranges: dict) -> tuple[float, float]:
    """(lo, hi) of an unknown where the forward model is valid: 2h1 from R/(2h1) in ranges['radius_ratio'], E1 from
    E2/E1 in ranges['modulus_ratio']."""
    if unknown == "film_thickness":
        lo, hi = ranges["radius_ratio"]
        return case.sphere_radius / hi, case.sphere_radius / lo
    lo, hi = ranges["modulus_ratio"]
    return case.plate_youngs_modulus / hi, case.plate_youngs_modulus / lo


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
    """The forward model at x = ln(theta) of the unknowns, each solve cached (one identification's cache)."""

    def __init__(self, case: CoatedPlateCase, unknowns: tuple, model: ForwardModel):
        self.case, self.unknowns, self.model = case, unknowns, model
        self.solve = model.solver()
        self.cache = {}

    def case_at(self, x) -> CoatedPlateCase:
        return self.case.with_(**{u: float(math.exp(v)) for u, v in zip(self.unknowns, x)})

    def __call__(self, x) -> dict:
        key = tuple(float(v) for v in x)
        if key not in self.cache:
            self.cache[key] = self.solve(self.case_at(key))
        return self.cache[key]


@dataclass(frozen=True)
class _Problem:
    """One weighted least-squares problem (I1): the evaluator, the measured quantities, values and sd, the bounds
    of x = ln(theta) and the forward model's valid ranges."""
    evaluate: _Evaluator
    quantities: tuple
    values: np.ndarray
    sd: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    ranges: dict

    def model_values(self, x) -> np.ndarray:
        q = self.evaluate(x)
        return np.array([q[k] for k in self.quantities], float)

    def residuals(self, x, values=None) -> np.ndarray:
        """r_i = (q_i(theta) - q_i,measured)/sd_i (I1)."""
        return (self.model_values(x) - (self.values if values is None else values)) / self.sd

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


def _problem(case, measurements, unknowns, model: str, film_model: str | None = None) -> _Problem:
    fm = forward_model(model, film_model)
    ranges = fm.ranges()
    check_known(case, unknowns, ranges, model)
    bounds = np.log([parameter_bounds(case, u, ranges) for u in unknowns])
    return _Problem(_Evaluator(case, unknowns, fm), tuple(m.quantity for m in measurements),
                    np.array([m.value for m in measurements], float),
                    np.array([m.standard_uncertainty for m in measurements], float), bounds[:, 0], bounds[:, 1],
                    ranges)


def _fit(problem: _Problem, x0, values=None):
    """least_squares of (I1) from x0 (clipped into the bounds): (x, converged)."""
    x0 = np.clip(np.asarray(x0, float), problem.lower, problem.upper)
    res = least_squares(lambda x: problem.residuals(x, values), x0,
                        jac=lambda x: problem.jacobian(x) / problem.sd[:, None],
                        bounds=(problem.lower, problem.upper), method="dogbox", xtol=FIT_XTOL, ftol=FIT_XTOL,
                        gtol=FIT_GTOL, max_nfev=MAX_EVALUATIONS)
    return res.x, res.status > 0


def _log_covariance(problem: _Problem, jac: np.ndarray) -> np.ndarray:
    """C_x = (J^T W J)^(-1) (I2), or Undecidable when J^T W J is singular."""
    jw = jac / problem.sd[:, None]
    a = jw.T @ jw
    if not np.all(np.isfinite(a)) or np.linalg.matrix_rank(a) < a.shape[0]:
        raise Undecidable(", ".join(problem.evaluate.unknowns), "J^T W J is singular: the measured quantities do "
                          f"not depend on the unknowns independently ({', '.join(problem.quantities)})",
                          {"J^T W J": a.tolist()})
    return np.linalg.inv(a)


# --- the result ------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class MonteCarlo:
    """The Monte Carlo check of the linearised interval: `samples` sets of measurements drawn from
    N(measured, sd^2) (numpy default_rng(seed)), each re-identified from the estimate; `estimates` (ok samples x
    unknowns, SI), the linearised sigma of ln(theta) of each (`log_sd`), the percentile `intervals` and the
    number of re-identifications that `failed` (no convergence or a forward solve that failed)."""
    samples: int
    seed: int
    estimates: np.ndarray
    log_sd: np.ndarray
    intervals: dict
    failed: int

    def coverage(self, truth: dict, confidence: float) -> dict:
        """Per unknown, the fraction of the samples whose linearised interval holds truth[unknown] (when the
        measurements were drawn around the truth's forward values: the interval's coverage)."""
        z = norm.ppf(0.5 + 0.5 * confidence)
        out = {}
        for j, name in enumerate(self.intervals):
            d = np.abs(np.log(self.estimates[:, j]) - math.log(truth[name]))
            out[name] = float(np.mean(d <= z * self.log_sd[:, j]))
        return out


@dataclass(frozen=True)
class Identification:
    """The film identified from measured impact quantities (`identify`).

    estimates, intervals: unknown -> value [SI], (lo, hi) at `confidence`; covariance: of theta (SI, linearised:
    diag(theta) C_x diag(theta)), log_covariance: C_x of ln(theta) (Eq. I2); jacobian: d q_i / d ln(theta_j)
    (SI units of q_i); sensitivities: d ln q_i / d ln(theta_j); rows in the order of `quantities`, columns in the
    order of `unknowns`; forward: the four quantities at the estimate; residuals: quantity -> (model - measured)/sd;
    chi_square, degrees_of_freedom (measurements - unknowns), condition_number of `sensitivities`, at_bound: the
    unknowns on a bound of the valid range, bounds: unknown -> (lo, hi); solves: forward solves used; method: how;
    warnings: where the forward model is extrapolated (validity_warnings); monte_carlo: the check, if asked for.
    """
    model: str
    unknowns: tuple
    quantities: tuple
    estimates: dict
    intervals: dict
    confidence: float
    covariance: np.ndarray
    log_covariance: np.ndarray
    jacobian: np.ndarray
    sensitivities: np.ndarray
    forward: dict
    residuals: dict
    chi_square: float
    degrees_of_freedom: int
    condition_number: float
    at_bound: tuple
    bounds: dict
    solves: int
    method: str
    warnings: tuple = ()
    monte_carlo: MonteCarlo | None = field(default=None)

    def relative_half_width(self, unknown: str) -> float:
        lo, hi = self.intervals[unknown]
        return 0.5 * (hi - lo) / self.estimates[unknown]

    def as_dict(self) -> dict:
        out = {k: getattr(self, k) for k in ("model", "unknowns", "quantities", "estimates", "intervals", "confidence",
                                             "covariance", "log_covariance", "jacobian", "sensitivities", "forward",
                                             "residuals", "chi_square", "degrees_of_freedom", "condition_number",
                                             "at_bound", "bounds", "solves", "method", "warnings")}
        if self.monte_carlo is not None:
            mc = self.monte_carlo
            out["monte_carlo"] = dict(samples=mc.samples, seed=mc.seed, failed=mc.failed, intervals=mc.intervals)
        return _plain(out)


# --- the checks ------------------------------------------------------------------------------------------------

def _check_fit(problem: _Problem, x, r: np.ndarray, at_bound: tuple) -> None:
    """The chi-square test (CHI2_SIGNIFICANCE): Undecidable when the residual is incompatible with the sd."""
    n, p = len(problem.quantities), len(x)
    dof = max(n - p, 1)
    c2 = float(r @ r)
    limit = float(chi2.ppf(1.0 - CHI2_SIGNIFICANCE, dof))
    if c2 > limit:
        worst = problem.quantities[int(np.argmax(np.abs(r)))]
        where = f" (on the bound of {', '.join(at_bound)})" if at_bound else ""
        raise Undecidable(worst, "no solution inside the forward model's valid range is compatible with the "
                          f"measurements{where}: the chi-square test fails at significance {CHI2_SIGNIFICANCE:g}",
                          {"chi^2": c2, f"chi^2 limit ({dof} dof)": limit,
                           **{f"({k} model - measured)/sd": float(v) for k, v in zip(problem.quantities, r)},
                           **{SYMBOLS[u]: math.exp(v) for u, v in zip(problem.evaluate.unknowns, x)}})


def _check_condition(problem: _Problem, sens: np.ndarray) -> float:
    """cond(d ln q / d ln theta); Undecidable above MAX_CONDITION (two or more unknowns)."""
    if sens.shape[1] < 2:
        return 1.0
    kappa = float(np.linalg.cond(sens))
    if not kappa <= MAX_CONDITION:
        raise Undecidable(", ".join(problem.quantities), "the measured quantities depend on "
                          f"{' and '.join(SYMBOLS[u] for u in problem.evaluate.unknowns)} in nearly the same way: the "
                          f"relative sensitivity matrix is ill-conditioned (bound {MAX_CONDITION:g})",
                          {"condition number": kappa, **_sensitivity_numbers(problem, sens)})
    return kappa


def _sensitivity_numbers(problem: _Problem, sens: np.ndarray) -> dict:
    return {f"d ln {SYMBOLS[q]}/d ln {SYMBOLS[u]}": float(sens[i, j]) for i, q in enumerate(problem.quantities)
            for j, u in enumerate(problem.evaluate.unknowns)}


def _check_widths(problem: _Problem, estimates: dict, intervals: dict, sens: np.ndarray) -> None:
    """Undecidable when an interval's half-width exceeds MAX_RELATIVE_HALF_WIDTH of its estimate."""
    for u in problem.evaluate.unknowns:
        lo, hi = intervals[u]
        w = 0.5 * (hi - lo) / estimates[u]
        if not w <= MAX_RELATIVE_HALF_WIDTH:
            measured = ", ".join(problem.quantities)
            verb = "depends" if len(problem.quantities) == 1 else "depend"
            raise Undecidable(u, f"the measured {measured} barely {verb} on {SYMBOLS[u]} ({u}) here: its interval's "
                              "half-width exceeds "
                              f"{100 * MAX_RELATIVE_HALF_WIDTH:g} % of the estimate",
                              {SYMBOLS[u]: estimates[u], "interval": (lo, hi), "half-width / estimate": w,
                               **_sensitivity_numbers(problem, sens)})


def validity_warnings(problem: _Problem, x, intervals: dict, model: str) -> tuple[str, ...]:
    """Where the forward model is extrapolated at the estimate (d_m/(2h1) outside the depth range of its law) and
    intervals that reach beyond the valid range of an unknown (as analytic.validity warns of a prediction)."""
    out = []
    case, q = problem.evaluate.case_at(x), problem.evaluate(x)
    ratio = q["max_depth"] / case.film_thickness
    lo, hi = problem.ranges["depth_ratio"]
    if not lo <= ratio <= hi:
        out.append(f"{model} model: d_m/(2h1) = {number_text(ratio)} at the estimate is outside the depth range "
                   f"{range_text((lo, hi))} of its contact law: the model is extrapolated")
    for u, blo, bhi in zip(problem.evaluate.unknowns, np.exp(problem.lower), np.exp(problem.upper)):
        ilo, ihi = intervals[u]
        if ilo < blo or ihi > bhi:
            out.append(f"{SYMBOLS[u]}: the interval [{number_text(ilo)}, {number_text(ihi)}] reaches beyond the "
                       f"{model} model's valid range [{number_text(blo)}, {number_text(bhi)}]")
    return tuple(out)


# --- identify --------------------------------------------------------------------------------------------------

def check_request(measurements, unknowns, confidence: float) -> tuple[tuple, tuple]:
    """(measurements, unknowns) as tuples, validated: Measurement objects with distinct quantities, unknowns among
    UNKNOWNS (distinct, not empty), confidence in (0, 1); Undecidable with fewer measurements than unknowns."""
    measurements, unknowns = tuple(measurements), tuple(unknowns)
    if not all(isinstance(m, Measurement) for m in measurements):
        raise ValueError("measurements must be Measurement objects (quantity, value, standard_uncertainty)")
    names = [m.quantity for m in measurements]
    if len(set(names)) != len(names):
        raise ValueError(f"measurements: each quantity at most once, got {names}")
    bad = [u for u in unknowns if u not in UNKNOWNS]
    if bad or not unknowns or len(set(unknowns)) != len(unknowns):
        raise ValueError(f"unknowns must be distinct names among {', '.join(UNKNOWNS)}, got {list(unknowns)}")
    if not (isinstance(confidence, float) and 0.0 < confidence < 1.0):
        raise ValueError(f"confidence must lie in the open interval (0, 1), got {confidence!r}")
    if len(measurements) < len(unknowns):
        raise Undecidable(", ".join(unknowns), f"{len(measurements)} measured quantit"
                          f"{'y' if len(measurements) == 1 else 'ies'} ({', '.join(names) or 'none'}) cannot decide "
                          f"{len(unknowns)} unknowns: measure another quantity or give "
                          f"{' or '.join(SYMBOLS[u] for u in unknowns)} as known",
                          {"measurements": len(measurements), "unknowns": len(unknowns)})
    return measurements, unknowns


def method_text(problem: _Problem, model: str, confidence: float, solves: int) -> str:
    u = problem.evaluate.unknowns
    bounds = ", ".join(f"{SYMBOLS[k]} in [{number_text(math.exp(lo))}, {number_text(math.exp(hi))}]"
                       for k, lo, hi in zip(u, problem.lower, problem.upper))
    return (f"weighted least squares in {', '.join(f'ln {SYMBOLS[k]}' for k in u)} (scipy least_squares, dogbox "
            f"trust region), residuals (model - measured)/sd of {', '.join(SYMBOLS[q] for q in problem.quantities)}, "
            f"forward model: {problem.evaluate.model.text}, bounded to its valid range ({bounds}); Jacobian by forward "
            f"differences in ln(theta), step {JACOBIAN_STEP:g}; {100 * confidence:g} % interval by Gauss' linearised "
            "propagation, covariance (J^T W J)^-1 at the solution, W = diag(1/sd^2), interval "
            "exp(ln theta +- z sigma); "
            f"{solves} forward solves")


def _result(problem: _Problem, x, model: str, confidence: float) -> Identification:
    """The Identification at the solution x, after the refusal checks (chi-square, conditioning, width)."""
    u = problem.evaluate.unknowns
    tol = 1e-9
    at_bound = tuple(k for k, v, lo, hi in zip(u, x, problem.lower, problem.upper) if v - lo < tol or hi - v < tol)
    r = problem.residuals(x)
    _check_fit(problem, x, r, at_bound)
    jac = problem.jacobian(x)
    q = problem.model_values(x)
    sens = jac / q[:, None]
    kappa = _check_condition(problem, sens)
    cx = _log_covariance(problem, jac)
    z = float(norm.ppf(0.5 + 0.5 * confidence))
    theta = np.exp(x)
    sigma = np.sqrt(np.diag(cx))
    estimates = {k: float(t) for k, t in zip(u, theta)}
    intervals = {k: (float(math.exp(v - z * s)), float(math.exp(v + z * s))) for k, v, s in zip(u, x, sigma)}
    _check_widths(problem, estimates, intervals, sens)
    solves = len(problem.evaluate.cache)
    return Identification(
        model=model, unknowns=u, quantities=problem.quantities, estimates=estimates, intervals=intervals,
        confidence=confidence, covariance=cx * np.outer(theta, theta), log_covariance=cx, jacobian=jac,
        sensitivities=sens, forward=dict(problem.evaluate(x)),
        residuals={k: float(v) for k, v in zip(problem.quantities, r)}, chi_square=float(r @ r),
        degrees_of_freedom=len(r) - len(u), condition_number=kappa, at_bound=at_bound,
        bounds={k: (float(math.exp(lo)), float(math.exp(hi))) for k, lo, hi in zip(u, problem.lower, problem.upper)},
        solves=solves, method=method_text(problem, model, confidence, solves),
        warnings=validity_warnings(problem, x, intervals, model))


def identify(case: CoatedPlateCase, measurements, unknowns=("film_thickness",), model: str = "unified",
             confidence: float = 0.95, monte_carlo: int = 0, seed: int = 0,
             film_model: str | None = None) -> Identification:
    """The unknown film properties (`unknowns`: film_thickness = 2h1 and/or film_youngs_modulus = E1) from the
    `measurements` (Measurement objects) of an impact on `case` (the known sphere, plate, nu1, rho1 and V0; its
    values of the unknowns are the starting point), by weighted least squares in ln(theta) through the forward model
    `model` (FORWARD_MODELS), with the `confidence` interval of Gauss' linearised propagation (Eq. I2; the module's
    docstring). `monte_carlo` = N > 0 adds the Monte Carlo check (N re-identifications, numpy default_rng(seed)).
    `film_model`: the unified law's film model ('<kinematics>/<gap>', forward_model; default small/paraboloid).

    Raises ValueError for bad input (naming the parameter) and Undecidable (a ValueError) where the data cannot
    decide: fewer measurements than unknowns, no solution compatible with the measurements inside the model's valid
    range (chi-square), an ill-conditioned sensitivity matrix (MAX_CONDITION) or an interval wider than
    MAX_RELATIVE_HALF_WIDTH of the estimate. A solution at which the model is extrapolated is a warning of the
    result (Identification.warnings)."""
    if not isinstance(case, CoatedPlateCase):
        raise ValueError(f"case must be a CoatedPlateCase, got {type(case).__name__}")
    case.require_velocity()
    measurements, unknowns = check_request(measurements, unknowns, confidence)
    if not (isinstance(monte_carlo, int) and monte_carlo >= 0):
        raise ValueError(f"monte_carlo must be an integer >= 0 (the number of samples), got {monte_carlo!r}")
    problem = _problem(case, measurements, unknowns, model, film_model)
    x, converged = _fit(problem, np.log([getattr(case, u) for u in unknowns]))
    if not converged:
        raise Undecidable(", ".join(unknowns), f"the least-squares fit did not converge in {MAX_EVALUATIONS} "
                          "evaluations", {SYMBOLS[u]: math.exp(v) for u, v in zip(unknowns, x)})
    result = _result(problem, x, model, confidence)
    if monte_carlo:
        mc = monte_carlo_check(problem, x, confidence, monte_carlo, seed)
        result = replace(result, monte_carlo=mc, method=result.method + (
            f"; Monte Carlo check: {mc.samples} samples of the measurements (N(measured, sd^2), seed {mc.seed}) "
            f"re-identified, {100 * confidence:g} % percentile interval"))
    return result


def monte_carlo_check(problem: _Problem, x, confidence: float, samples: int, seed: int) -> MonteCarlo:
    """Draw `samples` measurement sets from N(measured, sd^2), re-identify each (no refusal checks) from the
    Gauss-Newton step from the estimate x (the Jacobian at x: no new solve), and give the percentile interval of the
    estimates and each sample's linearised sigma of ln(theta)."""
    rng = np.random.default_rng(seed)
    draws = problem.values + problem.sd * rng.standard_normal((samples, len(problem.values)))
    step = np.linalg.pinv(problem.jacobian(x) / problem.sd[:, None])
    r0 = problem.residuals(x)
    xs, sds, failed = [], [], 0
    for values in draws:
        try:
            xk, ok = _fit(problem, x - step @ (r0 - (values - problem.values) / problem.sd), values)
            jw = problem.jacobian(xk) / problem.sd[:, None]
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


__all__ = ["Measurement", "Identification", "MonteCarlo", "Undecidable", "identify", "forward", "FORWARD_MODELS",
           "ForwardModel", "QUANTITIES", "UNKNOWNS", "centred_start", "parameter_bounds"]

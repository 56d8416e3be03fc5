"""The model's validity domain: the checks `analytic.model.predict` runs on every prediction.

Each check names the quantity, its value and the range in which the paper's model (or its fits)
was derived or calibrated. Outside that range the prediction is an extrapolation: a
`ValidityWarning`. A prediction that is physically impossible (the sphere deeper than the
film is thick) is a `ValidityError` (a ValueError), whatever `strict` says.

Limits and where they come from (h1, h2 are HALF thicknesses; film 2h1, plate 2h2):

- d_m < 2h1 (error): the deep contact law F = gamma pi E1' R delta^2/(2h1) (Eq. 2) describes a
  sphere pressing INTO the film; at delta = 2h1 it touches the plate (Eq. 23 gives d_m).
- d_m/(2h1) <= 0.4: gamma (Eqs. 2, 3, 63, 64) is calibrated at delta/(2h1) = 0.4 (Appendix A2).
- lambda in [0, 1.3]: the deep fits Eqs. (23), (35)-(37), (43), (54), (55) were fitted and
  checked on lambda from 0 to 1.3 (Section 3.1, Fig. 5; Figs. 3, 10, A6; Appendix A4).
- lambda* in [0, 1.0]: Table 1's shallow fits (from Peng et al. 2021b) state no range; 1.0 is the
  largest lambda* at which this project checks them (verification/claims.py uses 0.2, 0.5, 1.0,
  tests/test_ode.py already finds e* 37 % off the shallow ODE there).
- E2/E1 in [6, 100], R/(2h1) in [2, 100]: the fitted range of gamma1, Eq. (63) (Appendix A1).
- nu1, nu2 in the calibrated ranges of gamma2, Eq. (64) (nu1_range, nu2_range of the
  coefficient file analytic/data/gamma_coefficients.json).
- 2h2 >= 2 a_m, a_m = sqrt(2 R d_m): Appendix A1 builds its FEM (the basis of gamma and of
  the Fig. 4 comparison) with "the plate thickness greater than twice the maximum contact
  radius"; Zener's plate (Eqs. 4-7) treats the contact force as a point force on the plate.
- regime (Section 3.5, Eqs. 59-61): the deep model applies for V0 > V_cr (delta_m > delta_cr),
  the shallow (Hertz/Zener) model for V0 <= V_cr.
- unified model (analytic.unified: one contact law from Hertz to Eq. 2, no regime): E2/E1, R/(2h1), nu1
  and d_m/(2h1) in the ranges its law was fitted on (the 'ranges' of analytic/data/unified_law.json), and the
  plate-thickness check above; no lambda range (no closed fits) and no regime.

Where no model of the paper applies, `check_applicable` and `check_lambda_limits` raise a ValidityError before
anything is solved (every physical case gets a prediction or a named error, in bounded time):

- E2/E1 >= 1 (error): the paper's model is a soft film on a stiffer plate (E2/E1 = 1: a bare plate, Hertz). Conway's law (Eqs. 1, 2) is the
  film stiffened by the plate beneath it; a plate softer than the film has no deep regime, so no critical depth
  (Eq. 58) and no critical velocity V_cr (Eq. 61) to choose the model by.
- gamma > 0 (error): Eq. (63) extrapolated far below its fitted range (E2/E1 < 6, e.g. E2/E1 <= 3 at
  R/(2h1) >= 100) gives gamma1 <= 0: the deep law (Eq. 2) has no positive stiffness and Eqs. (58)-(61) have no
  real solution (`require_deep_law`; an explicit gamma avoids Eq. 63).
- lambda, lambda* <= LAMBDA_LIMIT = 20 (error): beyond it the plate takes all the sphere's energy (the ODE's
  e < 4e-5 and t_t > 200 T at lambda = 20, against e ~ 0.1, t_t ~ 6 T at 1.3), 15 times beyond the range of the
  paper's fits (Section 3.1), and the restitution stage becomes a creeping, stiff return whose cost grows
  with lambda: this project evaluates the model up to lambda = 20 (a plate far too thin or light for the
  sphere: lambda grows like (R/h2)^2, Eq. 19).
"""
from __future__ import annotations

import math
import warnings

from .case import CoatedPlateCase, conway_contact_radius
from .contact import (MODULUS_RATIO_RANGE, RADIUS_RATIO_RANGE, contact_gamma, gamma1, gamma2, gamma2_ranges,
                      load_coefficients)
from .errors import ValidityError, ValidityWarning, number_text, range_text
from .unified import law_ranges

#: Appendix A2: gamma is taken where delta/(2h1) = 0.4.
GAMMA_DEPTH_RATIO = 0.4
#: Range of lambda on which the deep fits (Eqs. 23, 35-37, 43, 54, 55) were fitted (Section 3.1, Fig. 5).
LAMBDA_RANGE = (0.0, 1.3)
#: Range of lambda* for the shallow fits of Table 1 (no range printed; the project's checked range).
SHALLOW_LAMBDA_RANGE = (0.0, 1.0)
#: Appendix A1: plate thickness 2h2 >= PLATE_CONTACT_RATIO * a_m (twice the maximum contact radius).
PLATE_CONTACT_RATIO = 2.0

#: The largest lambda (Eq. 19) and lambda* (Table 1) at which the model is evaluated (an error beyond).
LAMBDA_LIMIT = 20.0

#: The unified models (no regime; analytic.model.unified_rows) and every model `predict` gives.
UNIFIED_MODELS = ("unified", "unified-zener")
MODELS = ("deep", "shallow", *UNIFIED_MODELS)


def _outside(value, valid_range) -> bool:
    lo, hi = valid_range
    return not (lo <= value <= hi)


def ratio_text(case: CoatedPlateCase) -> str:
    """'E2/E1 = ..., R/(2h1) = ..., nu1 = ..., nu2 = ...': the arguments of gamma (Eqs. 63, 64)."""
    return (f"E2/E1 = {number_text(case.modulus_ratio)}, R/(2h1) = {number_text(case.radius_ratio)}, "
            f"nu1 = {case.film_poisson_ratio:.3g}, nu2 = {case.plate_poisson_ratio:.3g}")


def require_deep_law(case: CoatedPlateCase, gamma: float) -> None:
    """ValidityError unless gamma of Eq. (2) is finite and > 0: with gamma <= 0 the deep law
    F = gamma pi E1' R delta^2/(2h1) has no positive stiffness k (Eq. 11), and neither delta_cr (Eq. 58) nor
    V_cr (Eqs. 60, 61) exists. Only Eq. (63) extrapolated far below its fitted range gives such a gamma."""
    if math.isfinite(gamma) and gamma > 0:
        return
    if case.gamma is not None:
        how = f"gamma = {number_text(gamma)} given explicitly"
    else:
        how = (f"Eq. (63), fitted on E2/E1 in {range_text(MODULUS_RATIO_RANGE)}, R/(2h1) in "
               f"{range_text(RADIUS_RATIO_RANGE)}, gives gamma1 = "
               f"{number_text(gamma1(case.modulus_ratio, case.radius_ratio, warn=False))} at E2/E1 = "
               f"{number_text(case.modulus_ratio)}, R/(2h1) = {number_text(case.radius_ratio)} (gamma2 = "
               f"{number_text(gamma2(case.film_poisson_ratio, case.plate_poisson_ratio, warn=False))}, Eq. 64)")
    raise ValidityError(
        "gamma = gamma1 gamma2 (Eq. 3)", gamma, (0.0, math.inf), "deep", "the deep contact law, Eqs. 2, 11",
        f"{how}: the deep law has no positive stiffness, so no deep model, no delta_cr (Eq. 58), no V_cr "
        "(Eq. 61); give gamma explicitly (--gamma) to use one", range_label="(0, inf)")


def check_applicable(case: CoatedPlateCase) -> None:
    """ValidityError if no model of the paper applies to `case` (checked before anything is solved):
    a plate softer than the film (E2/E1 < 1: no deep regime, no V_cr by Eq. 61, Section 3.5), or a gamma
    of Eq. (2) that is not > 0 (`require_deep_law`)."""
    x = case.modulus_ratio
    if not x >= 1.0:
        try:
            g = contact_gamma(case)
        except ValueError:          # gamma2 undefined (no coefficient file): the E2/E1 reason stands alone
            g = 1.0
        extra = ("" if math.isfinite(g) and g > 0 else
                 f"; here Eq. (63) even gives gamma = {number_text(g)} <= 0 and Eq. (61) has no real solution")
        raise ValidityError(
            "E2/E1", x, (1.0, math.inf), None, "Section 3.5, Eqs. 1, 2: a soft film on a stiffer plate (or a bare one)",
            f"the plate is softer than the film (E2 = {number_text(case.plate_youngs_modulus)} Pa, E1 = "
            f"{number_text(case.film_youngs_modulus)} Pa): no deep regime, so no critical depth (Eq. 58) and no "
            f"critical velocity V_cr (Eq. 61) to choose the deep or the shallow model by{extra}", range_label="[1, inf)")
    require_deep_law(case, contact_gamma(case))


def check_lambda_limits(case: CoatedPlateCase, lam: float, lam_star: float, regime: str = "deep") -> None:
    """ValidityError if lambda (Eq. 19, deep) or lambda* (Table 1, shallow) exceeds LAMBDA_LIMIT, the regime's
    model first (checked before the ODEs are solved: their cost grows with lambda)."""
    values = {"deep": ("lambda", lam, "Eq. 19"), "shallow": ("lambda*", lam_star, "Table 1")}
    order = (regime, "shallow" if regime == "deep" else "deep")
    over = [m for m in order if not values[m][1] <= LAMBDA_LIMIT]
    if not over:
        return
    m = over[0]
    quantity, value, eq = values[m]
    note = (f"the plate is far too compliant for the sphere ({quantity} grows like (R/h2)^2, Eq. 19; R/h2 = "
            f"{number_text(case.sphere_radius / case.h2)}): beyond {LAMBDA_LIMIT:g} its flexural waves take all the "
            "sphere's energy (e < 4e-5, t_t > 200 T by Eqs. 15, 10), 15 x the range of the paper's fits "
            "(Section 3.1)")
    if case.plate_thickness < case.film_thickness:
        note += (f"; the plate is also thinner than the film (2h2/2h1 = "
                 f"{number_text(case.plate_thickness / case.film_thickness)}; Eq. 6 assumes h1 << h2)")
    if len(over) == 2:
        other = values[over[1]]
        note += f"; {other[0]} = {number_text(other[1])} ({other[2]}) is beyond {LAMBDA_LIMIT:g} too"
    raise ValidityError(quantity, value, (0.0, LAMBDA_LIMIT), m,
                        f"{eq}; this project evaluates Zener's model up to {LAMBDA_LIMIT:g}", note)


def check_case(case: CoatedPlateCase) -> list[ValidityWarning]:
    """The input ranges of gamma = gamma1 gamma2 (Eqs. 3, 63, 64); none if the case gives gamma explicitly.

    gamma sets the deep contact law (Eq. 2) and, through delta_cr and V_cr (Eqs. 58, 61), the regime.
    """
    if case.gamma is not None:
        return []
    out = []
    for quantity, value, rng in (("E2/E1", case.modulus_ratio, MODULUS_RATIO_RANGE),
                                 ("R/(2h1)", case.radius_ratio, RADIUS_RATIO_RANGE)):
        if _outside(value, rng):
            note = ("Eq. (63) extrapolated" if value < rng[0] else
                    "Appendix A2's rule takes the ratio as 100 (gamma1 = 1 if both ratios exceed 100)")
            out.append(ValidityWarning(quantity, value, rng, "deep", "fitted range of gamma1, Eq. (63), Appendix A1",
                                       note))
    data = load_coefficients()
    if data is not None:
        for quantity, value, rng in zip(("nu1", "nu2"), (case.film_poisson_ratio, case.plate_poisson_ratio),
                                        gamma2_ranges(data)):
            if _outside(value, rng):
                out.append(ValidityWarning(quantity, value, rng, "deep",
                                           "calibrated range of gamma2, Eq. (64)", "Eq. (64) extrapolated"))
    return out


def _require_finite(r: dict) -> None:
    """No silent NaN: every number of the prediction must be finite."""
    def walk(prefix, obj):
        for key, val in obj.items():
            if isinstance(val, dict):
                walk(f"{prefix}{key}.", val)
            elif isinstance(val, float) and not math.isfinite(val):
                raise ValidityError(f"{prefix}{key}", val, (-math.inf, math.inf), None, "prediction",
                                    "the model gave a non-finite number", range_label="finite")
    walk("", {k: v for k, v in r.items() if k in ("gamma", "alpha", "bending_stiffness", "critical_depth",
                                                   "critical_velocity", *MODELS)})


def resolve_model(model: str, regime: str) -> str:
    """'auto' -> the regime's model; else the model named (validated)."""
    if model == "auto":
        return regime
    if model not in MODELS:
        raise ValueError(f"model must be 'auto', {', '.join(repr(m) for m in MODELS)}, got {model!r}")
    return model


def check_prediction(case: CoatedPlateCase, r: dict, model: str = "auto") -> list[ValidityWarning]:
    """The validity findings of one prediction `r` of `analytic.model.predict`.

    `model` is the model whose numbers are used: 'auto' (the one that applies, r['regime']),
    'deep' or 'shallow'. The input ranges of gamma are always checked; the depth, lambda and
    plate-thickness ranges are checked for the model used, and a model used outside its regime
    (V0 against V_cr, Eq. 61) is a finding. Raises ValidityError if the deep model's d_m (or the
    d_m of the model used) reaches the film thickness 2h1 or a number is not finite.
    """
    _require_finite(r)
    used = resolve_model(model, r["regime"])
    film = case.film_thickness
    for name in sorted({"deep", used}):
        if r.get(name) is None:      # the unified model without a law file: check_unified says so
            continue
        dm = r[name]["max_depth_ode"]
        if dm >= film:
            raise ValidityError(
                "maximum depth d_m", dm, (0.0, film), name, "the sphere would pass through the film",
                f"d_m/(2h1) = {dm / film:.3g} >= 1 is impossible for a film 2h1 = {film:.4g} m thick",
                range_label=f"[0, 2h1 = {film:.4g} m)")
    if used == "unified":          # the plate under the distributed load: no point-force assumption
        return check_unified(case, r, used)
    if used == "unified-zener":
        return check_unified(case, r, used) + _plate_check(case, r[used], used)
    out = check_case(case)
    m = r[used]
    ratio = m["max_depth_ode"] / film
    if used == "deep" and ratio > GAMMA_DEPTH_RATIO:
        out.append(ValidityWarning("d_m/(2h1)", ratio, (0.0, GAMMA_DEPTH_RATIO), used,
                                   "gamma is calibrated at delta/(2h1) = 0.4, Appendix A2",
                                   "Eq. (2) with that gamma is extrapolated to this depth"))
    rng, eqs = ((LAMBDA_RANGE, "range of the deep fits Eqs. (23), (35)-(37), (43), (54), (55), Section 3.1")
                if used == "deep" else
                (SHALLOW_LAMBDA_RANGE, "range of Table 1's shallow fits checked by this project"))
    if _outside(m["lam"], rng):
        out.append(ValidityWarning("lambda" if used == "deep" else "lambda*", m["lam"], rng, used, eqs,
                                   "the 'fit' values are extrapolated; the 'ODE' values solve Eq. (15)/(10) exactly"
                                   if used == "deep" else
                                   "the 'fit' values are extrapolated; the 'ODE' values solve Eq. (10) exactly"))
    out += _plate_check(case, m, used)
    vcr, v0 = r["critical_velocity"], case.require_velocity()
    if used != r["regime"]:
        rng = (vcr, math.inf) if used == "deep" else (0.0, vcr)
        out.append(ValidityWarning(
            "V0 [m/s]", v0, rng, used, "Section 3.5, V_cr of Eq. (61)",
            f"V_cr = {vcr:.4g} m/s: the {r['regime']} model applies here",
            range_label=(f"(V_cr = {vcr:.4g}, inf)" if used == "deep" else f"(0, V_cr = {vcr:.4g}]")))
    return out


def _plate_check(case: CoatedPlateCase, m: dict, used: str) -> list[ValidityWarning]:
    """2h2 >= 2 a_m, a_m = sqrt(2 R d_m) (Appendix A1; Zener's point force, Eqs. 4-7)."""
    a_m = conway_contact_radius(case.sphere_radius, m["max_depth_ode"])
    limit = case.plate_thickness / PLATE_CONTACT_RATIO
    if a_m <= limit:
        return []
    return [ValidityWarning(
        "contact radius a_m = sqrt(2 R d_m) [m]", a_m, (0.0, limit), used,
        "Appendix A1: plate thickness greater than twice the maximum contact radius",
        f"2h2 = {case.plate_thickness:.4g} m < 2 a_m = {2 * a_m:.4g} m: the contact is not small against the "
        "plate (Zener's point force, Eqs. 4-7)", range_label=f"[0, 2h2/2 = {limit:.4g} m]")]


def check_unified(case: CoatedPlateCase, r: dict, used: str = "unified") -> list[ValidityWarning]:
    """The unified models' ranges: the inputs and the depth their contact law (analytic.unified, Eq. U1)
    was fitted on, read from the law file. r[used] is the row of 'unified' or 'unified-zener' (None: no law file
    or its solver failed)."""
    row = r.get(used)
    if row is None:
        raise ValidityError("unified contact law", math.nan, (0.0, 0.0), used, "analytic/data/unified_law.json",
                            r.get(f"{used}_error", "no unified law"), range_label="a fitted law")
    rng = law_ranges(row.get("setting"))
    source = f"fitted range of the unified contact law ({row.get('setting')}), analytic/data/unified_law.json"
    out = []
    for quantity, value, key in (("E2/E1", case.modulus_ratio, "modulus_ratio"),
                                 ("R/(2h1)", case.radius_ratio, "radius_ratio"),
                                 ("nu1", case.film_poisson_ratio, "nu1")):
        if _outside(value, rng[key]):
            out.append(ValidityWarning(quantity, value, rng[key], used, source, "the law (Eq. U3) is extrapolated"))
    ratio = row["max_depth_ode"] / case.film_thickness
    if _outside(ratio, rng["depth_ratio"]):
        out.append(ValidityWarning("d_m/(2h1)", ratio, rng["depth_ratio"], used,
                                   "depth range of the static FEM curves the law was fitted to",
                                   "the law is extrapolated to this depth"))
    return out


def issue(findings, strict: bool = False, stacklevel: int = 2) -> None:
    """warnings.warn each finding, or with strict=True raise ValidityError for the first (listing all)."""
    if strict and findings:
        raise ValidityError.from_warning(findings[0], findings)
    for f in findings:
        warnings.warn(f, stacklevel=stacklevel + 1)

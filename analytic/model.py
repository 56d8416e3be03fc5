"""The model's answer for one physical case, deep (Eq. 2 / Eq. 15), shallow (Hertz / Eq. 10), unified (one contact
law from Hertz to Eq. 2 on the plate's FEM-tabulated response, analytic.unified_plate) and unified-zener (that law in Zener's Eq. 4,
analytic.unified)."""
from __future__ import annotations

import math

from .case import CoatedPlateCase, conway_contact_radius
from .errors import ValidityWarning
from .contact import contact_gamma, deep_stiffness, gamma_source, hertz_stiffness
from .critical import critical_depth, critical_velocity_eq61
from .fits import (contact_duration_eq36, max_depth_eq23, restitution_eq55, shallow_contact_duration,
                   shallow_max_depth, shallow_restitution)
from .ode import DEEP, SHALLOW, solve_reference
from .plate import (bending_stiffness, dissipation_factor, shallow_dissipation_factor, shallow_time_scale,
                    time_scale, zener_alpha_eq7)
from .validity import (check_applicable, check_lambda_limits, check_prediction, issue, ratio_text,
                       resolve_model)
from .waves import minimum_plate_radii


def regime_reason(v0: float, critical_velocity: float, critical_depth: float) -> str:
    """Why the regime's model applies: V0 against V_cr (Eq. 61), i.e. delta_m against delta_cr (Eqs. 58, 59)."""
    if v0 > critical_velocity:
        return (f"V0 = {v0:.4g} m/s > V_cr = {critical_velocity:.4g} m/s (Eq. 61): d_m > delta_cr = "
                f"{critical_depth:.4g} m (Eqs. 58, 59), the deep model (Eq. 2, Eq. 15) applies")
    return (f"V0 = {v0:.4g} m/s <= V_cr = {critical_velocity:.4g} m/s (Eq. 61): d_m <= delta_cr = "
            f"{critical_depth:.4g} m (Eqs. 58, 59), the shallow model (Hertz, Eq. 10) applies")


def regime_models(case: CoatedPlateCase) -> dict:
    """The deep (Eq. 15) and the shallow (Eq. 10) model of the case: lambda, T, the force exponent n, the stiffness k
    and the closed fits of d_m, t_t and e (Eqs. 23, 36, 55; Table 1)."""
    return {
        "deep": dict(lam=dissipation_factor(case), T=time_scale(case), n=DEEP, k=deep_stiffness(case),
                     fit_dm=max_depth_eq23, fit_tt=contact_duration_eq36, fit_e=restitution_eq55),
        "shallow": dict(lam=shallow_dissipation_factor(case), T=shallow_time_scale(case), n=SHALLOW,
                        k=hertz_stiffness(case), fit_dm=shallow_max_depth, fit_tt=shallow_contact_duration,
                        fit_e=shallow_restitution),
    }


def model_row(case: CoatedPlateCase, m: dict, v0: float) -> dict:
    """One model's row of `predict` (m: an entry of `regime_models`): d_m, F_m, t_t and e by the closed fits and by
    the ODE, and the Rayleigh radius r_R of the ODE's contact duration, in SI units."""
    lam, T = m["lam"], m["T"]
    # t_t grows like lambda^1.2 for large lambda (t_t = 162 at lambda = 15.8): room to separate
    sol = solve_reference(lam, m["n"], t_max=200.0 * max(1.0, lam) ** 1.5)
    dm_fit = float(m["fit_dm"](lam)) * T * v0
    tt_fit = float(m["fit_tt"](lam)) * T
    return dict(
        lam=lam, T=T,
        max_depth_fit=dm_fit, max_depth_ode=sol.max_depth * T * v0,
        max_force_fit=m["k"] * dm_fit ** m["n"], max_force_ode=m["k"] * (sol.max_depth * T * v0) ** m["n"],
        contact_duration_fit=tt_fit, contact_duration_ode=sol.contact_duration * T,
        restitution_fit=float(m["fit_e"](lam)), restitution_ode=sol.restitution,
        rayleigh_radius=minimum_plate_radii(case, sol.contact_duration * T)["r_R"],
    )


def unified_rows() -> dict:
    """{model name: its prediction_row}: 'unified' (the unified law on the plate's own response with the compliance split,
    analytic.unified_plate) and 'unified-zener' (the unified law in Zener's Eq. 4, analytic.unified)."""
    from . import unified, unified_plate
    return {"unified": unified_plate.prediction_row, "unified-zener": unified.prediction_row}


def check_film_model(film_model: str | None) -> None:
    """A ValueError naming the film models the unified law was fitted in unless `film_model` is one of them (None:
    the default); nothing to check without a law file (the unified rows then say so)."""
    if film_model is None:
        return
    from .unified import law_path, load_law
    law = load_law()
    if law is not None and film_model not in law["settings"]:
        raise ValueError(f"film_model (--kinematics/--gap) must be one the unified law was fitted in "
                         f"({', '.join(sorted(law['settings']))}; {law_path()}), got {film_model!r}")


def unified_entry(case: CoatedPlateCase, film_model: str | None = None) -> dict:
    """{'unified': row, 'unified-zener': row} (no regime, no switch) with the unified law fitted in `film_model`
    ('<kinematics>/<gap>', e.g. 'neo-hookean/sphere'; default the law file's default, small/paraboloid); a model that
    cannot be evaluated (no law file, no fit for the film model, its solver fails, or a value that is not finite) is
    None with '<name>_error' saying why."""
    out = {}
    for name, row in unified_rows().items():
        try:
            out[name] = row(case, film_model)
            bad = [k for k, v in out[name].items() if isinstance(v, float) and not math.isfinite(v)]
            if bad:     # an optional model: its failure is its own, not the prediction's
                raise RuntimeError(f"the {name} model gave {bad[0]} = {out[name][bad[0]]} at {ratio_text(case)}")
        except (ValueError, RuntimeError) as exc:
            out[name], out[f"{name}_error"] = None, str(exc)
    return out


def recommendation_entry(case: CoatedPlateCase, prediction: dict | None = None) -> dict:
    """{'recommendation': the recommended model and why} (analytic.recommend: its FEM error at the nearest validated
    points; the case's depth ratio from the unified model's d_m in `prediction` where it has one), with
    'recommendation_error' (and None) when there is no table of FEM errors or it cannot be used."""
    out = {}
    unified = (prediction or {}).get("unified")
    depth_ratio = unified["max_depth_ode"] / case.film_thickness if unified is not None else None
    try:
        from .recommend import missing_table_reason, recommend
        out["recommendation"] = recommend(case, depth_ratio=depth_ratio)
        if out["recommendation"] is None:
            out["recommendation_error"] = missing_table_reason()
        else:
            with_fem_spread(out["recommendation"])
    except ValueError as exc:
        out["recommendation"], out["recommendation_error"] = None, str(exc)
    return out


def with_fem_spread(recommendation: dict) -> None:
    """Add the FEM's code-to-code spread (analytic.fem_spread, Eq. M2') to `recommendation`: 'fem_spread' (the
    rms and the worst spread per quantity, the corners, the table) and, beside a quoted accuracy, one clause with its
    d_m spread, saying so where the model's error against the FEM is below the worst corner's (then the evidence does
    not resolve that error).
    Nothing where there is no spread table."""
    from .fem_spread import fem_spread
    spread = fem_spread()
    if spread is None:
        return
    recommendation["fem_spread"] = dict(errors=spread.errors, worst=spread.worst, labels=list(spread.labels),
                                        source=spread.source)
    model = recommendation.get("model")
    if model is None or recommendation.get("extrapolated"):
        return
    rms, worst = spread.errors["max_depth"], spread.worst["max_depth"]
    below = recommendation["errors"][model] < worst
    recommendation["reason"] += (f"; the FEM's own code-to-code spread in d_m (CalculiX against dolfinx at "
                                 f"{len(spread.labels)} corners of the validation set): rms {100 * rms:.1f} %, worst "
                                 f"{100 * worst:.1f} %"
                                 + (f", more than {model}'s error: the FEM evidence does not resolve an error that "
                                    "small" if below else ""))


def mindlin_fallback_findings(case: CoatedPlateCase, row: dict) -> list[ValidityWarning]:
    """The unified model ran on Mindlin's plate, the FEM table of the bare plate not covering the case: which of nu2
    and the load radius a/2h2 (a = sqrt(2 R d_m)) lies outside the table (analytic.plate_response.KernelTable)."""
    from .plate_response import SMALL_LOAD_EXTENSION, load_kernel_table
    table = load_kernel_table()
    source = "the FEM table of the bare plate, analytic/data/plate_kernel.json"
    note = "the unified model runs on Mindlin's plate here (its error on the validation set: coatimpact study validation)"
    if table is None:
        return [ValidityWarning("FEM plate table", math.nan, (0.0, 0.0), "unified", source, note,
                                range_label="a tabulated plate")]
    nus = table.poisson_ratios
    out = []
    if not nus[0] <= case.plate_poisson_ratio <= nus[-1]:
        out.append(ValidityWarning("nu2", case.plate_poisson_ratio, (nus[0], nus[-1]), "unified", source, note))
    load = conway_contact_radius(case.sphere_radius, row["max_depth_ode"]) / case.plate_thickness
    span = (table.radius_ratios[0] / SMALL_LOAD_EXTENSION, table.radius_ratios[-1])
    if not span[0] <= load <= span[1] or not out:      # the model's own radius decided (the law's depth, not Zener's)
        out.append(ValidityWarning("a/(2h2)", load, span, "unified", source, note))
    return out


def recommendation_findings(recommendation: dict | None) -> list[ValidityWarning]:
    """A validity finding per descriptor of the case outside the validated region of the recommendation's table
    (analytic.recommend: no accuracy is quoted there)."""
    if not recommendation or not recommendation.get("extrapolated"):
        return []
    source = f"the validated region of {recommendation.get('source') or 'the table of FEM errors'}"
    return [ValidityWarning(o["name"], o["value"], (o["low"], o["high"]), recommendation.get("model"), source,
                            "no validated accuracy for this case") for o in recommendation["outside"]]


def predict(case: CoatedPlateCase, strict: bool = False, model: str = "auto", film_model: str | None = None) -> dict:
    """lambda, T, regime, and d_m, F_m, t_t, e, r_R of both models, in SI units.

    'fit' values use the closed fits (Eqs. 23, 36, 55 and Table 1); 'ode' values
    the adaptive solution of the dimensionless ODE (Eq. 15 deep, Eq. 10 shallow).
    r['regime'] is the model that applies (V0 against V_cr, Eq. 61); both are kept. r['unified'] is the unified
    model's row (analytic.unified_plate.prediction_row: the contact law of Eq. U1 on the plate's own response
    with the compliance split; the same keys, its 'fit' entries are its solution's values), r['unified-zener'] the same law in
    Zener's Eq. 4 (analytic.unified.prediction_row); either is None (r['<name>_error'] says why) when no law file
    exists or its solver fails; they have no regime and are used (model='unified', 'unified-zener') only when asked.
    r['recommendation'] is the model recommended for the case and why (analytic.recommend.recommend: the worst
    |d_m error| against the FEM at the nearest points of the validation set, analytic/data/validation_errors.json),
    or None (r['recommendation_error'] says why) when there is no such table or it cannot be used; a case outside
    the validated region gets no accuracy figure and a validity finding per descriptor outside it.

    film_model: the film's kinematics and contact gap the unified law was fitted in, '<kinematics>/<gap>'
    (analytic/data/unified_law.json: small/paraboloid, the default, and neo-hookean/sphere, finite strain with the
    exact sphere); the deep and shallow models are the paper's whatever it is.

    Validity (analytic.validity): r['validity'] lists the ValidityWarning findings for the
    model whose numbers are used (`model`: 'auto' = the one that applies, 'deep', 'shallow', 'unified');
    each is issued with warnings.warn, or with strict=True the first raises ValidityError
    (a ValueError). A deep d_m >= 2h1 always raises ValidityError. r['gamma_source'] says
    where gamma1 and gamma2 came from (analytic.contact.gamma_source).

    Where no model applies, a ValidityError naming the quantity, its valid range and the reason is raised before
    anything is solved (analytic.validity.check_applicable, check_lambda_limits): a plate softer than the
    film (E2/E1 < 1: no deep regime, no V_cr by Eq. 61), a gamma of Eq. (2) that is not > 0 (Eq. 63
    extrapolated), lambda or lambda* beyond analytic.validity.LAMBDA_LIMIT. r['regime_reason'] says why the
    regime's model applies (V0 against V_cr, Eq. 61, and delta_cr, Eq. 58).
    """
    v0 = case.require_velocity()
    resolve_model(model, "deep")  # validates `model` before any work
    check_film_model(film_model)
    check_applicable(case)
    g = contact_gamma(case)
    out = dict(gamma=g, alpha=zener_alpha_eq7(case), bending_stiffness=bending_stiffness(case),
               critical_depth=critical_depth(case), critical_velocity=critical_velocity_eq61(case))
    out["regime"] = "deep" if v0 > out["critical_velocity"] else "shallow"
    out["regime_reason"] = regime_reason(v0, out["critical_velocity"], out["critical_depth"])
    check_lambda_limits(case, dissipation_factor(case), shallow_dissipation_factor(case), out["regime"])
    for name, m in regime_models(case).items():
        out[name] = model_row(case, m, v0)
    out.update(unified_entry(case, film_model))
    out.update(recommendation_entry(case, out))
    rec = out["recommendation"]
    if rec is not None and film_model not in (None, "small/paraboloid"):
        rec["reason"] += (f"; these are errors against the small-strain FEM of the table, the {film_model} law's own "
                          "accuracy is not in it")
    out["gamma_source"] = gamma_source(case)
    out["validity_model"] = resolve_model(model, out["regime"])
    out["validity"] = check_prediction(case, out, model) + recommendation_findings(out["recommendation"])
    if out["validity_model"] == "unified" and out.get("unified") is not None and out["unified"].get("plate") == "mindlin":
        out["validity"] += mindlin_fallback_findings(case, out["unified"])
    issue(out["validity"], strict=strict, stacklevel=2)
    return out

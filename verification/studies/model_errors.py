"""Which impact model to trust where. The deep (Eq. 15), shallow (Eq. 10), unified (the contact law U1 on the
plate's FEM-tabulated response with the film's effect and the compliance split, analytic.unified_plate) and
unified-zener (the law in Zener's Eq. 4, analytic.unified) models against the dynamic FEM over (V0, h2), on the
Fig. 4 cases and along the lambda sweep; the table `coatimpact predict` recommends a model from (analytic.recommend).

    coatimpact study model_errors [--preset coarse|quick|default] [--workers N] [--promote]
    coatimpact study model_errors --reevaluate TABLE [--promote]

The map: the Fig. 12 material (E1 = 6 GPa, E2 = 72 GPa, 2h1 = 0.1 mm, R = 0.9 mm, Table A1 otherwise) on plates
h2 = 0.15, 0.3, 0.6 and 1.2 mm, at five velocities per plate log-spaced from V_cr/20 to 20 V_cr (V_cr of Eq. 61 for
that plate). The FEM settings are Fig. 12's (verification.studies.fig12.settings_for: mesh and time step follow the
predicted contact, outer radius 1.25 r_R, first contact only), so the h2 = 0.3 mm row is every third point of the
Fig. 12 sweep: the same keys, its stored runs are reused. Convergence: the thickest plate at the lowest speed (its
contact is the smallest) at the three levels of the preset.

The Fig. 4 cases and the lambda sweep: the runs of verification.studies.lambda_sweep (Table A2 rows and beyond, its
settings = verify-fig4's; the Fig. 4 cases are its rows lambda = 0.1, 0.3, 0.6, 1.2), reused from its folder.

Errors: (model - FEM)/FEM of d_m (the depth of Zener's Eq. 4, sphere minus plate-midplane deflection: the FEM's
max_depth_plate), e, t_t and F_m. The models are each solved numerically (deep, shallow: analytic.model; unified and
unified-zener with the committed law, small strain + paraboloid gap like the FEM).

Writes report.md, model_map.png (the error map), lambda_errors.png (the Fig. 4 cases and the lambda sweep) and
model_errors.json, the table analytic.recommend reads. `--promote` copies it to the package data
(analytic/data/model_errors.json), only from a default-preset run with every FEM run complete. `--reevaluate TABLE`
recomputes the models' values and errors of an existing table against its stored FEM values (no FEM run; the FEM
provenance is kept and the re-evaluation's added) and writes model_errors.json to --out.
"""
from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.critical import critical_velocity_eq61
from coatimpact.analytic.plate import dissipation_factor
from coatimpact.analytic.validity import MODELS as PREDICT_MODELS
from coatimpact.analytic.unified import DEFAULT_LAW, UnifiedLaw, law_path, load_law, solve_unified
from coatimpact.analytic.unified_plate import solve_unified_plate
from coatimpact.verification.fig4_cases import FIG4_LAMBDAS
from coatimpact.verification.studies import fig12, lambda_sweep
from coatimpact.meshing.sizing import preset_levels
from coatimpact.verification.studies.common import (H0_RULE, Summary, convergence_rows, convergence_table,
                                                    level_header, level_points, out_folder, add_study_arguments,
                                                    prepared, quiet_predict, run_points, settings_text)
from coatimpact.runs.summary import NOT_AVAILABLE, verdict
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.fem.results import ImpactRun
from coatimpact.runs.text import md_table, pct
from coatimpact.runs.sweep import SweepPoint
from coatimpact.verification.studies.model_errors_figures import plot_lambda, plot_map

NAME = "model_errors"
MODELS = PREDICT_MODELS
#: Quantities compared: the table's key (the FEM's ImpactScalars field, the prediction row's key).
QUANTITIES = {"max_depth": ("max_depth_plate", "max_depth_ode"), "restitution": ("restitution", "restitution_ode"),
              "contact_duration": ("contact_duration", "contact_duration_ode"),
              "max_force": ("max_force", "max_force_ode")}
#: Plate half thicknesses h2 [m] of the map (default/quick presets; coarse: two of them).
PLATES = {"default": (0.15e-3, 0.3e-3, 0.6e-3, 1.2e-3), "quick": (0.15e-3, 0.3e-3, 0.6e-3, 1.2e-3),
          "coarse": (0.3e-3, 0.6e-3)}
#: The target for the unified model: |d_m|, |t_t|, |F_m error| <= 2 % and |e difference| <= 0.02; "the deep and the
#: shallow each exceed 10 %" somewhere on the map.
UNIFIED_TOL, RESTITUTION_TOL, OTHERS_EXCEED = 0.02, 0.02, 0.10
PACKAGE_TABLE = Path(__file__).resolve().parents[2] / "analytic" / "data" / "model_errors.json"
#: The description written into model_errors.json.
TABLE_DESCRIPTION = (f"{', '.join(QUANTITIES)} of the {', '.join(MODELS)} impact models against the dynamic FEM "
                     "(small strain, paraboloid gap, nodal penalty): the (V0, h2) map of the Fig. 12 material and the "
                     "lambda sweep (Table A2 cases); errors: model/FEM - 1; fem_at_peak: the FEM's axis film "
                     "compression and upper-half displacement at its force peak.")


def map_case(h2: float, v0: float = 1.0):
    return table_a1_case(h2, v0, film_youngs_modulus=fig12.FILM_MODULUS)


def map_velocities(h2: float, preset: str) -> np.ndarray:
    """Every third of Fig. 12's 13 velocities (V_cr/20 ... 20 V_cr) for this plate's V_cr; coarse: V_cr/5, 5 V_cr
    (two of Fig. 12's coarse ones). The same expressions as fig12.velocities, so h2 = 0.3 mm gives its floats."""
    vcr = critical_velocity_eq61(map_case(h2))
    if preset == "coarse":
        return (vcr * np.array(fig12.COARSE_FACTORS))[[1, 2]]
    return np.geomspace(vcr / fig12.SPAN, fig12.SPAN * vcr, fig12.POINTS)[::3]


def model_values(case, law, setting: str | None = None) -> dict:
    """d_m [m], e, t_t [s] and F_m [N] of the four models for `case` (None for a model whose solver fails), the unified
    ones with the law fitted in the film model `setting` (default the law file's); "regime" (the one that applies) and
    "plates": the plate model each unified model ran on (analytic.unified_plate's "table", or "mindlin" where the FEM
    table does not cover the case)."""
    p = quiet_predict(case)
    out = {m: {q: p[m][key] for q, (_, key) in QUANTITIES.items()} for m in ("deep", "shallow")}
    out["plates"] = {}
    for name, solve in (("unified", lambda: solve_unified_plate(case, setting=setting, law=law)),
                        ("unified-zener", lambda: solve_unified(case, setting=setting, law=law))):
        try:
            u = solve()
            out[name] = dict(max_depth=u.max_depth_si, restitution=u.restitution,
                             contact_duration=u.contact_duration_si, max_force=u.max_force_si)
            out["plates"][name] = u.plate
        except (RuntimeError, ValueError) as exc:
            out[name] = None
            print(f"[{NAME}] {name} model failed for {case}: {exc}")
    out["regime"] = p["regime"]
    return out


def model_errors(fem: dict, vals: dict) -> dict:
    """{model: {quantity: model/FEM - 1}} over the quantities the FEM values hold (None for a failed model)."""
    return {m: (None if vals[m] is None else {k: float(vals[m][k] / fem[k] - 1) for k in fem}) for m in MODELS}


def table_point(source: str, label: str, case, run: ImpactRun, law) -> dict:
    """One validated point in the schema of analytic.recommend: descriptors, the FEM values and each model's error."""
    s = run.scalars
    fem = {q: float(getattr(s, field)) for q, (field, _) in QUANTITIES.items()}
    vals = model_values(case, law)
    errors = model_errors(fem, vals)
    h = run.history
    k = int(np.argmax(h["contact_force"]))       # the FEM's split of the depth at its force peak, at the axis
    at_peak = dict(force=float(h["contact_force"][k]),
                   film_compression=float(h["interface_displacement_axis"][k] - h["top_displacement_axis"][k]),
                   upper_half=float(h["midplane_displacement_axis"][k] - h["interface_displacement_axis"][k]))
    return dict(source=source, label=label, modulus_ratio=case.plate_youngs_modulus / case.film_youngs_modulus,
                radius_ratio=case.sphere_radius / case.film_thickness, plate_ratio=case.h2 / case.film_thickness,
                velocity_ratio=case.impact_velocity / critical_velocity_eq61(case), nu1=case.film_poisson_ratio,
                lam=float(dissipation_factor(case)), regime=vals["regime"], impact_velocity=case.impact_velocity,
                plate_half_thickness=case.h2, fem=fem, fem_at_peak=at_peak, models={m: vals[m] for m in MODELS},
                errors=errors, recontact=bool(s.recontact))


def law_name(law_file: str | None) -> str:
    p = law_path(law_file)
    return "analytic/data/unified_law.json (committed)" if p.resolve() == DEFAULT_LAW.resolve() else str(p)


def map_label(plate_half_thickness: float, velocity: float) -> str:
    """A map point's label in the table: its plate and velocity (the run's label adds its resolution)."""
    return f"h2={plate_half_thickness * 1e3:g}mm V0={velocity:.5g}"


def compute(preset: str, out: Path, workers: int, law_file: str | None = None) -> dict:
    levels, main = preset_levels(preset)
    law = load_law(law_file)
    if law is None:
        raise FileNotFoundError(f"no unified law at {law_path(law_file)} (run `make unified` and promote it)")
    plates = PLATES[preset]
    points, grid = [], {}
    for h2 in plates:
        for v in map_velocities(h2, preset):
            case = map_case(h2, float(v))
            grid[(h2, float(v))] = SweepPoint(case, fig12.settings_for(case, *main),
                                              f"{map_label(h2, v)} {main[0]}h0/{main[1]}")
            points.append(grid[(h2, float(v))])
    # convergence: the thickest plate at the lowest speed (the smallest contact of the map)
    h2c = plates[-1]
    vc = float(map_velocities(h2c, preset)[0])
    conv_case = map_case(h2c, vc)           # that case at each level, coarse to fine
    conv_points = level_points(grid[(h2c, vc)], levels, main, lambda m, n: SweepPoint(
        conv_case, fig12.settings_for(conv_case, m, n), f"{map_label(h2c, vc)} {m}h0/{n}"))
    points += [p for p in conv_points if p is not grid[(h2c, vc)]]
    root = out.parent
    runs = run_points(points, out / "runs", workers, seeds=[out_folder("fig12", preset, root) / "runs"])
    table = []
    for (h2, v), point in grid.items():
        r = runs[point]
        if r is not None:
            table.append(table_point("map" if abs(h2 - 0.3e-3) > 1e-12 else "fig12", map_label(h2, v), map_case(h2, v), r,
                                     law))
    # the lambda sweep (its runs; the Fig. 4 cases among them)
    lam_out = out_folder("lambda_sweep", preset, root)
    ld = lambda_sweep.compute(preset, lam_out, workers, seeds=[out_folder("fig4", preset, root) / "runs",
                                                               out_folder("fig8a", preset, root) / "runs"])
    lam_rows = []
    for row in ld["rows"]:
        if row["run"] is None:
            continue
        p = table_point("lambda_sweep", f"lambda={row['printed']}", row["case"], row["run"], law)
        p["printed_lambda"] = row["printed"]
        p["fig4"] = row["printed"] in FIG4_LAMBDAS
        lam_rows.append(p)
    failures = list(runs.failures) + list(ld["runs"].failures)
    return dict(points=points, runs=runs, table=table, lam_rows=lam_rows, lam=ld, plates=plates, levels=levels,
                main=main, conv_points=conv_points, failures=failures, law=law, law_file=law_name(law_file),
                expected=len(grid))


# --- report ---------------------------------------------------------------------------------------------------

def worst(points, model, q="max_depth"):
    """max |model/FEM - 1| of quantity q over the points (q = 'restitution_difference': max |e_model - e_FEM|); nan
    when no point has it."""
    vals = []
    for p in points:
        err = p["errors"][model]
        if err is None:
            continue
        if q == "restitution_difference":
            vals.append(abs(err["restitution"] * p["fem"]["restitution"]))
        elif q in err:
            vals.append(abs(err[q]))
    return max(vals) if vals else float("nan")


def best_counts(points) -> dict:
    out = {m: 0 for m in MODELS}
    for p in points:
        errs = {m: abs(p["errors"][m]["max_depth"]) for m in MODELS if p["errors"][m] is not None}
        if errs:
            out[min(errs, key=errs.get)] += 1
    return out


def target_text(points, model: str) -> str:
    """The model's worst errors over `points` in the target's quantities."""
    return (f"d_m {100 * worst(points, model):.2f} %, t_t {100 * worst(points, model, 'contact_duration'):.2f} %, "
            f"F_m {100 * worst(points, model, 'max_force'):.2f} %, e {worst(points, model, 'restitution_difference'):.4f}")


def meets_target(points, complete: bool):
    """The target's verdict for the unified model over `points` (None: incomplete or a quantity missing)."""
    if not (complete and points):
        return None
    rel = [worst(points, "unified", q) for q in ("max_depth", "contact_duration", "max_force")]
    de = worst(points, "unified", "restitution_difference")
    if not all(np.isfinite([*rel, de])):
        return None
    return max(rel) <= UNIFIED_TOL and de <= RESTITUTION_TOL


def _claims(d: dict, summary: Summary) -> None:
    """The claims on the unified model over the map, the Fig. 4 cases and the lambda sweep (the target: d_m, t_t,
    F_m within 2 %, e within 0.02 at every point), the best model per point (a statement) and the worst errors."""
    pts, lam = d["table"], d["lam_rows"]
    f4 = [p for p in lam if p.get("fig4")]
    where = (("the (V0, h2) map", pts, len(pts) == d["expected"], "beyond the paper"),
             ("the Fig. 4 cases (lambda = 0.1, 0.3, 0.6, 1.2)", f4, len(f4) == len(FIG4_LAMBDAS), "beyond the paper; Fig. 4"),
             ("the lambda sweep", lam, len(lam) == len(d["lam"]["rows"]), "beyond the paper; Figs. 7, 10"))
    for name, points, complete, ref in where:
        summary.claim(f"The unified model (FEM-tabulated plate, compliance split) over {name}: d_m, t_t and F_m within "
                      f"{100 * UNIFIED_TOL:g} % of the FEM and e within {RESTITUTION_TOL:g}", ref, "target",
                      f"worst over {len(points)} FEM points: unified {target_text(points, 'unified')}; unified-zener "
                      f"{target_text(points, 'unified-zener')}; deep d_m {100 * worst(points, 'deep'):.2f} %",
                      verdict(meets_target(points, complete), NOT_AVAILABLE))
    wd, ws = worst(pts, "deep"), worst(pts, "shallow")
    summary.claim("The deep and the shallow model each exceed 10 % in d_m somewhere on the (V0, h2) map",
                  "beyond the paper", "> 10 %", f"max |d_m error| over {len(pts)} FEM points: deep {100 * wd:.2f} %, "
                  f"shallow {100 * ws:.2f} %",
                  verdict(wd > OTHERS_EXCEED and ws > OTHERS_EXCEED if len(pts) == d["expected"] and pts else None,
                          NOT_AVAILABLE))
    counts, lam_counts = best_counts(pts), best_counts(lam)
    summary.statements.append("Best model per FEM point (smallest |d_m error|): map " + ", ".join(
        f"{m} {counts[m]}" for m in MODELS) + f" of {len(pts)}; lambda sweep " + ", ".join(
        f"{m} {lam_counts[m]}" for m in MODELS) + f" of {len(lam)}.")
    summary.data.update({f"{m}_max_error_map": worst(pts, m) for m in MODELS})
    summary.data.update(unified_max_error_lambda=worst(lam, "unified"), best_counts_map=counts)


def _error_row(p: dict, extra=()) -> tuple:
    """One row of the error tables: `extra` (the first columns), V0/V_cr, V0, lambda, regime, the FEM d_m and each
    model's d_m error, the FEM e and each model's e error, the two unified models' t_t and F_m errors."""
    def cell(m, q):
        err = p["errors"][m]
        return pct(err[q], 2) if err and q in err else "n/a"
    return (*extra, f"{p['velocity_ratio']:.3g}", f"{p['impact_velocity']:.4g}", f"{p['lam']:.3g}", p["regime"],
            f"{p['fem']['max_depth'] * 1e6:.4f}", *(cell(m, "max_depth") for m in MODELS),
            f"{p['fem']['restitution']:.4f}", *(cell(m, "restitution") for m in MODELS),
            *(cell(m, q) for m in ("unified", "unified-zener") for q in ("contact_duration", "max_force")))


def film_split(case, law, at_peak: dict | None) -> tuple[str, str, str]:
    """(FEM film compression [um], the law's film part delta(F) - w_c F [um], their ratio - 1) at the FEM's force peak
    (`fem_at_peak` of a table point; 'n/a' for a table without it)."""
    from scipy.optimize import brentq
    from coatimpact.analytic.case import conway_contact_radius
    from coatimpact.analytic.plate_response import substrate_compliance
    if not at_peak:
        return "n/a", "n/a", "n/a"
    F = at_peak["force"]
    hi = case.film_thickness
    while float(law.force(hi)) < F:
        hi *= 2.0
    delta = brentq(lambda x: float(law.force(x)) - F, 0.0, hi, xtol=1e-15)
    part = delta - substrate_compliance(case, conway_contact_radius(case.sphere_radius, delta)) * F
    film = at_peak["film_compression"]
    return f"{film * 1e6:.3f}", f"{part * 1e6:.3f}", pct(part / film - 1, 2)


def miss_section(points: list[dict], law: dict) -> Section:
    """Where the unified model misses its target, and the measured split of each F_m miss: to first order,
    F_m error = n x d_m error + the error of the force at equal depth, n = d ln F / d ln delta of the law at the
    FEM's d_m (the depth-driven part and the rest, the law-and-plate relation F(d) at the peak)."""
    rows = []
    for p in points:
        err = p["errors"]["unified"]
        if err is None or "max_force" not in err:
            continue
        de = err["restitution"] * p["fem"]["restitution"]
        missed = [q for q, v in (("d_m", err["max_depth"]), ("t_t", err["contact_duration"]), ("F_m", err["max_force"]))
                  if abs(v) > UNIFIED_TOL] + (["e"] if abs(de) > RESTITUTION_TOL else [])
        if not missed:
            continue
        case = table_case(p)
        law_case = UnifiedLaw(case, law=law)
        dm = p["fem"]["max_depth"]
        n = float(law_case.stiffness(dm) * dm / law_case.force(dm))
        rows.append((p["label"], ", ".join(missed), f"{dm / case.film_thickness:.3f}",
                     pct(err["max_depth"], 2), pct(err["contact_duration"], 2), pct(err["max_force"], 2),
                     f"{n:.3f}", pct(n * err["max_depth"], 2), pct(err["max_force"] - n * err["max_depth"], 2),
                     *film_split(case, law_case, p.get("fem_at_peak"))))
    if not rows:
        return Section(MISSES, ["Nowhere: every point meets the target.", ""])
    return Section(MISSES, [
            f"The points beyond the target ({100 * UNIFIED_TOL:g} % in d_m, t_t, F_m; {RESTITUTION_TOL:g} in e). The "
            "F_m error split, to first order: the depth-driven part n x (d_m error), n = d ln F/d ln delta of the law at "
            "the FEM's d_m, and the rest, the error of the force at equal depth (the law and the plate's local response "
            "at the peak).", "",
            md_table(rows, ["point", "misses", "FEM d_m/2h1", "d_m error", "t_t error", "F_m error", "n",
                            "F_m: depth-driven", "F_m: at equal depth", "FEM film compression at F_m [um]",
                            "the law's film part there [um]", "film: law/FEM - 1"]), "",
            "The last three columns split the force at equal depth, at the FEM's peak force F: the film's compression "
            "at the axis in the impact FEM (interface minus top) against the law's film part at the same force (its "
            "depth delta(F) less the calibration substrate's compression w_c F, P3). A law's film part larger than the "
            "FEM's means the film in the impact carries the force with less compression than in the static "
            "calibration, where it rests on a thick substrate. The unified model takes part of that difference as the "
            "film's thickening by the bending plate's in-plane strain (analytic.plate_response, 5), which these "
            "columns, the law's alone, do not hold; the rest is not modelled.", ""])


#: The case of the limit checks (a Fig. 12 point) and their bounds: the rigid plate's e and d_m (velocity Verlet's
#: O(dt^2) at t_t/400: ~1e-9 and ~3e-6 measured), Kirchhoff's plate without the split against Zener's Eq. (4) (the
#: load's finite radius: ~1e-3 measured).
LIMIT_CASE = (0.3e-3, 3.8366)
RIGID_TOL, ZENER_TOL = 1e-4, 5e-3


def limit_section(summary: Summary, law: dict) -> Section:
    """The unified model's two limits, computed (claims and a table): on a rigid plate it is the law alone (e = 1, d_m
    the root of int F = m_s V0^2/2); on Kirchhoff's plate without the compliance split it is Zener's Eq. (4)."""
    from coatimpact.analytic.plate import bending_stiffness_exact, zener_alpha
    from coatimpact.analytic.unified import conservative_max_depth
    from coatimpact.analytic.unified_plate import PlateModelSettings
    case = map_case(*LIMIT_CASE)
    rigid = solve_unified_plate(case, PlateModelSettings(plate="rigid"), law=law)
    dm_energy = conservative_max_depth(case, law=law)
    kirchhoff = solve_unified_plate(case, PlateModelSettings(plate="kirchhoff", compliance_split=False), law=law)
    zener = solve_unified(case, alpha=zener_alpha(case, bending_stiffness_exact(case)), law=law)
    rel = {k: getattr(kirchhoff, k) / getattr(zener, k) - 1 for k in ("max_depth_si", "contact_duration_si", "max_force_si")}
    where = f"h2 = {LIMIT_CASE[0] * 1e3:g} mm, V0 = {LIMIT_CASE[1]:g} m/s (Fig. 12 material)"
    summary.claim(f"On a rigid plate the unified model is its law alone: e = 1 and d_m = the root of int F = m_s V0^2/2 "
                  f"({where})", "beyond the paper; Eq. 22", f"within {RIGID_TOL:g}",
                  f"e - 1 = {rigid.restitution - 1:+.2e}, d_m / root - 1 = {rigid.max_depth_si / dm_energy - 1:+.2e}",
                  verdict(abs(rigid.restitution - 1) < RIGID_TOL and abs(rigid.max_depth_si / dm_energy - 1) < RIGID_TOL,
                          NOT_AVAILABLE))
    worst = max(map(abs, rel.values()))
    summary.claim(f"On Kirchhoff's plate without the compliance split the unified model is Zener's Eq. (4) ({where})",
                  "beyond the paper; Eqs. 4, 5", f"within {100 * ZENER_TOL:g} %",
                  ", ".join(f"{k.split('_si')[0]} {100 * v:+.3f} %" for k, v in rel.items())
                  + f", e {kirchhoff.restitution - zener.restitution:+.2e}",
                  verdict(worst < ZENER_TOL and abs(kirchhoff.restitution - zener.restitution) < ZENER_TOL,
                          NOT_AVAILABLE))
    return Section("The unified model's limits", [
            f"At {where}: the rigid plate (plate='rigid') against the energy root of its law, and Kirchhoff's plate "
            "without the compliance split against Zener's Eq. (4) with the same alpha (Eq. 5, the exact bending "
            "stiffness); the claims above give the numbers.", ""])


#: The names of the sections both reports have.
MISSES, LAMBDA_SWEEP = "Where the unified model misses", "The lambda sweep and the Fig. 4 cases"

#: The columns of the error tables (_error_row).
ERROR_HEAD = ["V0/V_cr", "V0 [m/s]", "lambda (Eq. 19)", "regime", "FEM d_m [um]", *(f"{m} d_m" for m in MODELS),
              "FEM e", *(f"{m} e" for m in MODELS),
              *(f"{m} {q}" for m in ("unified", "unified-zener") for q in ("t_t", "F_m"))]


def error_rows(pts: list[dict], lam: list[dict]) -> tuple[list, list]:
    """The rows of the map's and the lambda sweep's error tables."""
    map_rows = [_error_row(p, (f"{p['plate_half_thickness'] * 1e3:g}",)) for p in
                sorted(pts, key=lambda p: (p["plate_half_thickness"], p["velocity_ratio"]))]
    lam_rows = [_error_row(p, (f"{p['printed_lambda']:g}" + (" (Fig. 4)" if p.get("fig4") else ""),)) for p in
                sorted(lam, key=lambda p: p["lam"])]
    return map_rows, lam_rows


def report(d: dict, summary: Summary, map_caption: str, lam_caption: str) -> Report:
    """report.md of the job (its claims added to `summary` first)."""
    pts, lam = d["table"], d["lam_rows"]
    _claims(d, summary)
    limits = limit_section(summary, d["law"]), miss_section(pts + lam, d["law"])
    head = ERROR_HEAD
    map_rows, lam_rows = error_rows(pts, lam)
    conv = [d["runs"][p] for p in d["conv_points"]]
    conv_rows, _ = convergence_rows(d["conv_points"][-1].label.rsplit(" ", 1)[0], conv, (
        ("max_depth_plate", "d_m [m]"), ("restitution", "e"), ("contact_duration", "t_t [s]")), d["levels"])
    law_prov = d["law"].get("provenance", {})
    return Report(
        f"The four impact models against the FEM over (V0, h2), the Fig. 4 cases and the lambda sweep -- "
        f"{summary.preset} preset", (
            summary.claims_section(["", summary.statements[-1], ""]), *limits,
            Section("The map (Fig. 12 material, four plates)", [map_caption, "",
            "Errors are (model - FEM)/FEM; models solved numerically: deep = Eq. (15), shallow = Eq. (10), unified = "
            f"the law of `{d['law_file']}` (code revision {law_prov.get('code_revision', 'unknown')}) on the "
            "plate's FEM-tabulated response with the film's effect and the compliance split (analytic.unified_plate; "
            "Mindlin's plate where the table does not reach), unified-zener = the same law in Zener's "
            "Eq. (4) (analytic.unified).", "",
            md_table(map_rows, ["h2 [mm]", *head]), ""]),
            Section(LAMBDA_SWEEP, [lam_caption, "", md_table(lam_rows, ["lambda (Table A2)", *head]), ""]),
            Section("Convergence (thickest plate, lowest speed: the smallest contact of the map)", [
                convergence_table(conv_rows, "case", level_header(d["levels"])), ""]),
            Section("The table for `coatimpact predict`", [
            f"`model_errors.json` ({len(pts) + len(lam)} points): descriptors (V0/V_cr, E2/E1, R/2h1, h2/2h1), the FEM "
            "d_m and e and each model's error; `predict` recommends the model with the smallest worst |d_m error| at the "
            "3 nearest points (analytic.recommend). Promoted to the package data with `--promote` (default preset, "
            "complete runs only).", ""]),
            Section("Re-contact", [d["runs"].recontact(), "", d["runs"].provenance(), ""])))


def write_table(d: dict, out: Path, preset: str, settings: str) -> Path:
    from coatimpact.runs.provenance import provenance
    prov = provenance()
    data = dict(description=TABLE_DESCRIPTION,
                provenance=dict(code_revision=prov["code_revision"], date=prov["date"], preset=preset,
                                command=f"coatimpact study {NAME} --preset {preset}",
                                fem_settings=settings, law_file=d["law_file"],
                                law_revision=d["law"].get("provenance", {}).get("code_revision"),
                                versions={k: prov[k] for k in prov if k.startswith("version_")}),
                points=[{k: v for k, v in p.items()} for p in d["table"] + d["lam_rows"]])
    path = out / "model_errors.json"
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
    return path


def table_case(p: dict):
    """The case of one table point: Table A1 with its h2, V0 and E1 = E2 / (E2/E1); its descriptors checked."""
    base = table_a1_case(p["plate_half_thickness"], p["impact_velocity"])
    case = base.with_(film_youngs_modulus=base.plate_youngs_modulus / p["modulus_ratio"])
    got = dict(radius_ratio=case.radius_ratio, plate_ratio=case.h2 / case.film_thickness, nu1=case.film_poisson_ratio,
               velocity_ratio=case.impact_velocity / critical_velocity_eq61(case))
    bad = {k: (v, p[k]) for k, v in got.items() if not np.isclose(v, p[k], rtol=1e-9, atol=0.0)}
    if bad:
        raise ValueError(f"table point {p.get('label')!r}: the Table A1 case does not match its descriptors {bad}")
    return case


def reevaluate(table_file: Path, out: Path, law_file: str | None = None) -> Path:
    """model_errors.json in `out`: the points of `table_file` with every model's values and errors recomputed
    against the FEM values stored in it (no FEM run); the provenance keeps the FEM's and adds this evaluation's."""
    from coatimpact.runs.provenance import stamp
    data = json.loads(Path(table_file).read_text())
    law = load_law(law_file)
    for p in data["points"]:
        vals = model_values(table_case(p), law)
        p["models"] = {m: vals[m] for m in MODELS}
        p["errors"] = model_errors(p["fem"], vals)
    prov = stamp()
    data["provenance"]["models_reevaluated"] = dict(code_revision=prov["code_revision"], date=prov["date"],
                                                    law_file=law_name(law_file),
                                                    command=f"coatimpact study {NAME} --reevaluate {table_file}")
    data["description"] = TABLE_DESCRIPTION
    out.mkdir(parents=True, exist_ok=True)
    path = out / "model_errors.json"
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
    return path


def reevaluated_report(table: Path, summary: Summary, law_file: str | None = None, source: str | None = None) -> Report:
    """The job's claims and report from a re-evaluated table (`reevaluate`; `source`, the table it re-evaluated):
    the FEM values are the table's (its FEM provenance stated), the models this revision's. The map's and the
    sweep's completeness are the table's: a promoted table is complete (--promote), any other is taken as it is."""
    data = json.loads(Path(table).read_text())
    prov, law = data["provenance"], load_law(law_file)
    pts = [p for p in data["points"] if p["source"] != "lambda_sweep"]
    lam = [p for p in data["points"] if p["source"] == "lambda_sweep"]
    d = dict(table=pts, lam_rows=lam, expected=len(pts), lam=dict(rows=lam))
    _claims(d, summary)
    limits = limit_section(summary, law), miss_section(pts + lam, law)
    map_rows, lam_rows = error_rows(pts, lam)
    return Report(
        "The four impact models against the FEM over (V0, h2), the Fig. 4 cases and the lambda sweep -- models "
        "re-evaluated", (
            Section("Overview", [
            f"The FEM values are those of `{source or table}` (FEM: {prov.get('command', 'n/a')}, revision "
            f"{prov.get('code_revision', 'unknown')}, {str(prov.get('date', ''))[:10]}; preset {prov.get('preset')}; "
            f"{prov.get('fem_settings', '')}); the models are this revision's "
            f"({prov.get('models_reevaluated', {}).get('code_revision', 'not re-evaluated')}), no FEM run.", ""],
                    heading=""),
            summary.claims_section(["", summary.statements[-1], ""]), *limits,
            Section("The map", [md_table(map_rows, ["h2 [mm]", *ERROR_HEAD]), ""]),
            Section(LAMBDA_SWEEP, [md_table(lam_rows, ["lambda (Table A2)", *ERROR_HEAD]), ""])))


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)
    ap.add_argument("--law", default=None, help="unified law file (default: the committed analytic/data/unified_law.json)")
    ap.add_argument("--promote", action="store_true", help="copy model_errors.json to the package data "
                                                           "(default preset, every run complete)")
    ap.add_argument("--reevaluate", metavar="TABLE", default=None,
                    help="recompute the models of an existing model_errors.json against its stored FEM values (no FEM "
                         "run) into --out; with --promote, copy the result to the package data")


def run(args, ap) -> int:
    """The study with parsed options (add_arguments); `ap`, its parser, is not needed."""
    args = prepared(args, NAME)
    if args.reevaluate:
        path = reevaluate(Path(args.reevaluate), args.out, args.law)
        print(f"{NAME}: models re-evaluated against the FEM values of {args.reevaluate} -> {path}")
        summary = Summary(NAME, "Where each impact model holds (models re-evaluated)",
                          f"coatimpact study {NAME} --reevaluate {args.reevaluate}",
                          json.loads(path.read_text())["provenance"].get("preset", "default"), args.out)
        code = summary.write(reevaluated_report(path, summary, args.law, args.reevaluate))
        if args.promote:
            shutil.copyfile(path, PACKAGE_TABLE)
            print(f"{NAME}: promoted {path} -> {PACKAGE_TABLE}")
        return code
    summary = Summary(NAME, "Where each impact model holds", f"coatimpact study {NAME}",
                      args.preset, args.out)
    d = compute(args.preset, args.out, args.workers, args.law)
    summary.failures = d["failures"]
    s0 = d["points"][0]
    settings = settings_text(s0.settings, s0.case)
    hs = [p.settings.contact_size for p in d["points"]]
    c0 = map_case(d["plates"][0])
    vr = sorted(p["velocity_ratio"] for p in d["table"]) or [float("nan")]
    map_caption = (f"(V0, h2) map: E1 = {c0.film_youngs_modulus / 1e9:g} GPa, E2 = {c0.plate_youngs_modulus / 1e9:g} GPa, "
                   f"2h1 = {c0.film_thickness * 1e3:g} mm, R = {c0.sphere_radius * 1e3:g} mm, h2 = "
                   + ", ".join(f"{h * 1e3:g}" for h in d["plates"]) + f" mm, V0/V_cr from {vr[0]:.3g} to {vr[-1]:.3g}. FEM "
                   f"(fig12.settings_for): h = {min(hs) * 1e3:.4f} to {max(hs) * 1e3:.4f} mm ({H0_RULE} x "
                   f"{d['main'][0]:g}), dt = t_t/{d['main'][1]}, penalty {s0.settings.penalty_factor:g} E1'/h, outer radius "
                   f"{fig12.OUTER_FACTOR} r_R; convergence at h2 = {d['plates'][-1] * 1e3:g} mm, lowest V0, levels "
                   + ", ".join(f"{m:g} h0 / t_t/{n}" for m, n in d["levels"]) + " (report.md)")
    ls = d["lam"]["points"][0].settings
    lam_caption = (f"lambda sweep (verification.studies.lambda_sweep, {len(d['lam_rows'])} cases): Table A2 rows and "
                   f"h2 = 0.22 mm beyond it; FEM h = {ls.contact_size * 1e3:g} mm, dt = t_t/{ls.steps_per_contact}, "
                   f"penalty {ls.penalty_factor:g} E1'/h (its report has the convergence at lambda = "
                   f"{lambda_sweep.CONVERGENCE_LAMBDA}); models as in the map")
    if d["table"]:
        summary.figure(plot_map(d, args.out, "d_m error of the four impact models against the FEM. " + map_caption),
                       "Error map of the " + ", ".join(MODELS) + " impact models over (V0/V_cr, h2). " + map_caption)
    if d["lam_rows"]:
        summary.figure(plot_lambda(d, args.out, "d_m and e errors along the lambda sweep. " + lam_caption),
                       "d_m and e errors of the four models along the lambda sweep, Fig. 4 cases circled. " + lam_caption)
    summary.settings = settings
    doc = report(d, summary, map_caption, lam_caption)
    path = write_table(d, args.out, args.preset, settings)
    if args.promote:
        if args.preset != "default" or d["failures"] or len(d["table"]) != d["expected"]:
            print(f"{NAME}: not promoted (needs the default preset and every run complete)", file=sys.stderr)
            return 1
        shutil.copyfile(path, PACKAGE_TABLE)
        print(f"{NAME}: promoted {path} -> {PACKAGE_TABLE}")
    return summary.write(doc)


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study model_errors`."""
    return job_main(sys.modules[__name__], argv)

"""Beyond the paper: every impact model against the dynamic FEM on the frozen validation set, cases no model was
tuned to.

    coatimpact study validation [--preset coarse|quick|default] [--workers N]

The set (analytic.validation_set, analytic/data/validation_set.json) was committed, with its targets and its FEM
settings, before any model was evaluated on it: a Latin hypercube over the domain (E2/E1, R/2h1, nu1, nu2, lambda,
V0/V_cr) and users' material pairs. This study reads everything from that file: the points, the levels of each preset
(coarse to fine, each refining the one before by 2; the finest is the reference), the film model, the outer radius
rule (outer_factor r_R of the predicted t_t, the first contact read, as fig12's; common.contact_settings) and the
targets.

Per point: the FEM at each level of the preset, the change between the two finest levels and the observed order of
the three (common.level_convergence), and the deep (Eq. 15), shallow (Eq. 10), unified (analytic.unified_plate) and
unified-zener (analytic.unified) models' d_m (Zener's depth, sphere minus plate midplane), e, t_t and F_m
(model_errors.model_values), their errors against the finest FEM level: relative for d_m, t_t, F_m, the difference
for e. A point counts for a quantity where its FEM is converged (the frozen fem_converged); elsewhere its FEM change
is reported beside the models' errors and it counts for no model.

The coarse preset (the tests) runs COARSE_POINTS at its one level: a smoke test of the machinery, no verdict.
Writes report.md, validation.json (every point: descriptors, FEM values per level, convergence, the models' values
and errors), validation_errors.png, summary.json and findings.json.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.unified import load_law, law_path
from coatimpact.analytic.validation_set import FROZEN_SET, frozen_set
from coatimpact.analytic.validity import check_unified
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.runs.summary import NOT_AVAILABLE, verdict
from coatimpact.runs.sweep import SweepPoint
from coatimpact.runs.text import md_table, save, wrap
from coatimpact.verification.studies.common import (Runs, Summary, add_study_arguments, contact_settings,
                                                    level_convergence, out_folder, prepared, run_points,
                                                    settings_text)
from coatimpact.verification.studies.model_errors import QUANTITIES, model_values
from coatimpact.verification.studies import validation_history as history
from coatimpact.verification.studies.validation_history import tolerance

NAME = "validation"
#: The tests' preset runs these points of the set (one design point, one users' pair) at its one level.
COARSE_POINTS = ("design 02", "epoxy on aluminium, glass sphere")
#: The FEM's ImpactScalars field of each quantity of model_errors.QUANTITIES (the models' key).
FEM_FIELD = {q: field for q, (field, _) in QUANTITIES.items()}


#: The absolute Newton tolerance / F_c(0.4 2h1) of runs with the exact sphere gap (an evaluation beyond the frozen
#: settings): at the set's slowest impacts the condensed contact Newton's round-off floor with that gap at finite
#: strain lies above the default 1e-12 and above 1e-9 (design 05 did not converge); at 1e-7 a small-strain
#: sphere-gap run of design 05 gives the same d_m and e to every printed digit as at 1e-9.
SPHERE_GAP_ATOL_FACTOR = 1e-7


def settings_for(case: CoatedPlateCase, level, fem: dict):
    """The frozen FEM settings (`fem`: the set's "fem" entry) at one level (contact element factor, steps); with the
    exact sphere gap, the Newton tolerance SPHERE_GAP_ATOL_FACTOR."""
    m, n = level
    extra = {"newton_atol_factor": SPHERE_GAP_ATOL_FACTOR} if fem["gap"] == "sphere" else {}
    return contact_settings(case, m, n, outer_factor=fem["outer_factor"], kinematics=fem["kinematics"],
                            gap=fem["gap"], **extra)


def set_points(preset: str, frozen: dict) -> list[dict]:
    """The set's points of the preset with their sweep points, one per level (coarse to fine)."""
    levels = [tuple(lv) for lv in frozen["fem"]["levels"][preset]]
    entries = [p for p in frozen["points"] if preset != "coarse" or p["label"] in COARSE_POINTS]
    out = []
    for p in entries:
        case = CoatedPlateCase(**p["case"])
        out.append(dict(p, case=case, levels=levels,
                        sweep=[SweepPoint(case, settings_for(case, lv, frozen["fem"]), f"{p['label']} {lv[0]}h0/{lv[1]}")
                               for lv in levels]))
    return out


def fem_convergence(values: list[float]) -> dict:
    """The finest value, the change between the two finest levels (relative) and the observed order of the
    three finest (None where fewer levels, or not monotone; common.level_convergence)."""
    c = level_convergence(values)
    return dict(value=values[-1], change=None if c["change"] is None else float(c["change"]), order=c["order"])


def energy_defect(history: dict) -> float:
    """The FEM run's largest energy defect over its history, |E(t) - E(0)|/E(0), E the sphere's kinetic energy plus
    the solid's kinetic and strain energies and the penalty's (HHT alpha < 0 dissipates a little; Newmark, alpha = 0,
    conserves it)."""
    total = sum(np.asarray(history[k], float) for k in ("energy_sphere", "energy_kinetic_solid", "energy_strain",
                                                          "energy_penalty"))
    return float(np.max(np.abs(total - total[0])) / total[0])


def model_error(quantity: str, model_value: float, fem_value: float) -> float:
    """The model's error: the difference for e, model/FEM - 1 otherwise."""
    return float(model_value - fem_value) if quantity == "restitution" else float(model_value / fem_value - 1)


def point_row(entry: dict, runs, law, targets: dict, setting: str | None = None) -> dict:
    """One point of the table: descriptors, the FEM per level and its convergence, each model's values and errors,
    and per quantity whether the FEM counts (converged)."""
    stored = [runs[sp] for sp in entry["sweep"]]
    row = dict(label=entry["label"], part=entry["part"], descriptors=entry["descriptors"],
               levels=[list(lv) for lv in entry["levels"]], fem=None, models=None, errors=None)
    if any(r is None for r in stored):
        row["failed"] = True
        return row
    row["fem"] = {q: fem_convergence([float(getattr(r.scalars, FEM_FIELD[q])) for r in stored]) for q in QUANTITIES}
    row["fem_energy_defect"] = energy_defect(stored[-1].history)
    row["counts"] = {q: c["change"] is not None and abs(c["change"]) <= targets["fem_converged"]
                     for q, c in row["fem"].items()}
    try:
        vals = model_values(entry["case"], law, setting)
    except (RuntimeError, ValueError) as exc:      # a model outside its validity (named)
        row["model_failure"] = str(exc)
        return row
    row["models"] = {m: vals[m] for m in targets["models"]}
    row["errors"] = {m: (None if vals[m] is None else
                         {q: model_error(q, vals[m][q], row["fem"][q]["value"]) for q in QUANTITIES})
                     for m in targets["models"]}
    row["regime"], row["plates"] = vals["regime"], vals["plates"]
    row["unified_outside"] = law_outside(entry["case"], vals["unified"])
    return row


def law_outside(case: CoatedPlateCase, unified: dict | None) -> list[str]:
    """Where the unified model's contact law is extrapolated at this point (analytic.validity.check_unified: the
    inputs and the depth d_m/(2h1) against the ranges the law was fitted on), as the quantities' names."""
    if unified is None:
        return []
    row = {"unified": {"max_depth_ode": unified["max_depth"], "setting": None}}
    return [w.quantity for w in check_unified(case, row, "unified")]


def estimated_cost(point: SweepPoint) -> float:
    """A rough relative cost of an impact run: the cells of its mesh (the fine zone, zone/h x 2h1/h; the film, kept
    resolved by film_layers elements of at most 2h1/film_layers, and the plate, outer/far x 2h2/far, both out to the
    structured far field if there is one, else to the outer radius; the far field's columns of far_aspect * far_size
    times its layers) times its steps per predicted contact. 0 for a point the sizing refused (it fails at once)."""
    grid, case = point.discretisation, point.case
    if grid is None:
        return 0.0
    m = grid.mesh
    near = m.structured_radius or grid.outer_radius
    film_cell = min(m.far_size, case.film_thickness / m.film_layers)
    cells = (m.contact_radius / m.contact_size) * (case.film_thickness / m.contact_size) \
        + (near / film_cell) * (case.film_thickness / film_cell) + (near / m.far_size) * (case.plate_thickness / m.far_size)
    if m.structured_radius:
        cells += (grid.outer_radius - near) / (m.far_aspect * m.far_size) * (m.film_layers + case.plate_thickness / m.far_size)
    return cells * grid.contact_duration / grid.time_step


#: The report's split of the points by 2h2/2h1 (the plate against the film).
THICKNESS_SPLIT = 2.0

#: The reason a point's run is missing from a --stored report.
NOT_STORED = "not run yet (a --stored report covers the stored runs only; rerun without --stored to run it)"


def stored_runs(points: list[SweepPoint], folder: Path) -> Runs:
    """The runs of `points` already in the store `folder`, nothing run: a missing or invalid one is a failure with
    NOT_STORED as its reason (an interim report of an interrupted sweep)."""
    from coatimpact.runs.sweep import SweepOutcome, case_file, load_point
    results = [load_point(case_file(folder, p), p) for p in points]
    return Runs(points, SweepOutcome(folder, points, results, ["reused" if r else "failed" for r in results],
                                     {i: NOT_STORED for i, r in enumerate(results) if r is None}))


def film_model(fem: dict) -> str:
    """'<kinematics>/<gap>' of the FEM settings `fem` (the unified law's key of the same film model)."""
    return f"{fem['kinematics']}/{fem['gap']}"


def compute(preset: str, out: Path, workers: int, law_file: str | None = None, stored: bool = False,
            kinematics: str | None = None, gap: str | None = None) -> dict:
    """The set's FEM at the preset's levels (the frozen film model, or `kinematics`/`gap`: an evaluation beyond the
    frozen settings, the unified models then with the law fitted in that film model) and every point's row."""
    frozen = frozen_set()
    fem = dict(frozen["fem"], kinematics=kinematics or frozen["fem"]["kinematics"], gap=gap or frozen["fem"]["gap"])
    frozen = dict(frozen, fem=fem)
    law = load_law(law_file)
    if law is None:
        raise FileNotFoundError(f"no unified law at {law_path(law_file)} (run `make unified` and promote it)")
    entries = set_points(preset, frozen)
    # the costliest runs first (longest processing time first: a pool of workers then ends together; the store
    # resumes an interrupted sweep)
    order = sorted((sp for e in entries for sp in e["sweep"]), key=estimated_cost, reverse=True)
    runs = stored_runs(order, out / "runs") if stored else run_points(order, out / "runs", workers)
    rows = [point_row(e, runs, law, frozen["targets"], film_model(fem)) for e in entries]
    return dict(frozen=frozen, entries=entries, runs=runs, rows=rows, preset=preset, history=history.load())


def current_entry(d: dict, change: str) -> dict:
    """This run as a history entry (validation_history.entry)."""
    from coatimpact.runs.provenance import code_revision
    outcome = list(d["runs"].outcome)
    return history.entry(d["rows"], d["frozen"]["targets"], QUANTITIES, d["preset"], change, code_revision(),
                         f"{sum(r is not None for r in outcome)}/{len(outcome)}")


# --- the verdicts ------------------------------------------------------------------------------------------------

def model_summary(rows: list[dict], model: str, targets: dict) -> list[tuple]:
    """Per quantity: the points that count, the median and the largest |error| (and where), and how many meet the
    unified model's target, over the points whose FEM is converged and where the model gave a value."""
    out = []
    for q in QUANTITIES:
        errs = [(abs(r["errors"][model][q]), r["label"]) for r in rows
                if r.get("errors") and r["errors"][model] is not None and r["counts"][q]]
        if not errs:
            out.append((q, 0, "-", "-", "-"))
            continue
        worst = max(errs)
        tol = tolerance(q, targets)
        unit = "" if q == "restitution" else " %"
        scale = 1.0 if q == "restitution" else 100.0
        out.append((q, len(errs), f"{scale * float(np.median([e for e, _ in errs])):.3g}{unit}",
                    f"{scale * worst[0]:.3g}{unit} ({worst[1]})", f"{sum(e <= tol for e, _ in errs)}/{len(errs)}"))
    return out


def unified_target(rows: list[dict], targets: dict):
    """True / False: the unified model meets its target at every counted point and quantity; None: no point counts
    (the coarse preset, or every FEM unconverged or failed)."""
    checks = [abs(r["errors"]["unified"][q]) <= tolerance(q, targets) for r in rows
              if r.get("errors") and r["errors"]["unified"] is not None for q in QUANTITIES if r["counts"][q]]
    return all(checks) if checks else None


# --- figure and report -------------------------------------------------------------------------------------------

def plot(d: dict, out: Path) -> tuple[str, str]:
    rows = [r for r in d["rows"] if r.get("errors")]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    for ax, q in zip(axes.flat, QUANTITIES):
        for model, mark in zip(d["frozen"]["targets"]["models"], "osD^"):
            pts = [(r["descriptors"]["velocity_ratio"], r["errors"][model][q], r["counts"][q]) for r in rows
                   if r["errors"][model] is not None]
            if pts:
                x, y, ok = (np.array(v) for v in zip(*pts))
                ln = ax.semilogx(x[ok], 100 * y[ok] if q != "restitution" else y[ok], mark, ms=4, ls="",
                                 label=model)
                ax.semilogx(x[~ok], 100 * y[~ok] if q != "restitution" else y[~ok], mark, ms=4, ls="", mfc="none",
                            color=ln[0].get_color())
        tol = tolerance(q, d["frozen"]["targets"]) * (1 if q == "restitution" else 100)
        ax.axhspan(-tol, tol, color="0.9")
        ax.set(xlabel="V0/V_cr (Eq. 61)", ylabel=f"{q}: " + ("model - FEM" if q == "restitution" else "model/FEM - 1 [%]"))
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    s = d["entries"][0]["sweep"][-1].settings if d["entries"] else None
    caption = (f"Validation set ({len(d['rows'])} points, {d['preset']} preset): each model's error against the FEM's "
               "finest level; filled: the FEM converged in that quantity (two finest levels within "
               f"{100 * d['frozen']['targets']['fem_converged']:g} %), open: not; grey band: the unified model's target. "
               f"FEM: levels (element factor x h0, steps per t_t) {d['entries'][0]['levels'] if d['entries'] else '-'}; "
               f"e.g. {settings_text(s, d['entries'][0]['case']) if s else '-'}; per-point mesh, time step, penalty and "
               "observed order in report.md")
    fig.suptitle("Blind validation set: model errors against the dynamic FEM", fontsize=10)
    return save(fig, out, "validation_errors", wrap(caption, 130)), caption


def point_lines(d: dict) -> list[str]:
    """The per-point table: descriptors, FEM convergence and every model's errors."""
    head = ["point", "E2/E1", "R/2h1", "nu1", "nu2", "lambda", "V0/V_cr", "FEM energy defect", "quantity",
            "FEM (finest)", "FEM change", "order", *d["frozen"]["targets"]["models"]]
    rows = []
    for r in d["rows"]:
        ds = r["descriptors"]
        desc = (f"{ds['modulus_ratio']:.3g}", f"{ds['radius_ratio']:.3g}", f"{ds['film_poisson_ratio']:.2f}",
                f"{ds['plate_poisson_ratio']:.2f}", f"{ds['dissipation_factor']:.3g}", f"{ds['velocity_ratio']:.3g}")
        if r["fem"] is None:
            rows.append((r["label"], *desc, "-", "-", "FEM missing (failed or not run)", "-", "-",
                         *("-" for _ in head[12:])))
            continue
        for q, c in r["fem"].items():
            errs = [("-" if not r.get("errors") or r["errors"][m] is None else
                     (f"{r['errors'][m][q]:+.4f}" if q == "restitution" else f"{100 * r['errors'][m][q]:+.2f} %"))
                    for m in d["frozen"]["targets"]["models"]]
            rows.append((r["label"], *desc, f"{100 * r['fem_energy_defect']:.2f} %", q, f"{c['value']:.5g}",
                         "-" if c["change"] is None else f"{100 * c['change']:+.3f} %",
                         "-" if c["order"] is None else f"{c['order']:.2f}", *errs))
    return [md_table(rows, head)]


#: The head of a model's summary table (`model_summary`).
SUMMARY_HEAD = ["quantity", "points counted", "median |error|", "largest |error|", "within the unified target"]


def split_section(title: str, intro: str, groups: list[tuple[str, list]], targets: dict) -> Section:
    """A report section: the unified model's summary (`model_summary`) over each group of points."""
    lines = [intro, ""]
    for text, rows in groups:
        lines += [f"{text}, {len(rows)} points:", "", md_table(model_summary(rows, "unified", targets), SUMMARY_HEAD),
                  ""]
    return Section(title, lines)


#: The share of the points at which the unified model must meet its target in every quantity (the reduced-model
#: requirement the set was built for; the frozen statement asks for every point).
SHARE_TARGET = 0.95


def share_claim(rows: list[dict], targets: dict) -> tuple:
    """The claim row of the share of points at which the unified model meets its target in all four quantities
    (over the points where the FEM counts in all four), against SHARE_TARGET; the misses named."""
    pts = [r for r in rows if r.get("errors") and r["errors"]["unified"] is not None and all(r["counts"].values())]
    ok = [r for r in pts if all(abs(r["errors"]["unified"][q]) <= tolerance(q, targets) for q in QUANTITIES)]
    misses = [r["label"] for r in pts if r not in ok]
    ours = (f"{len(ok)}/{len(pts)} points ({100 * len(ok) / len(pts):.1f} %) within all four"
            + (f"; misses: {', '.join(misses)}" if misses else "")) if pts else "no point counts"
    return (f"The unified model within its target in d_m, t_t, F_m and e at >= {100 * SHARE_TARGET:g} % of the "
            "validation points (those whose FEM is converged in all four)", "beyond the paper", "(not claimed)", ours,
            verdict(len(ok) >= SHARE_TARGET * len(pts) if pts else None, NOT_AVAILABLE))


#: The FEM's energy balance at a point holds where its defect is below this fraction of the energy the plate takes.
ENERGY_BALANCE_FRACTION = 0.01


def energy_claim(rows: list[dict]) -> tuple:
    """The claim row of the FEM's energy balance: at every point the largest |E(t) - E(0)|/E(0) of the sphere, solid
    and penalty energies (`energy_defect`: what the sphere lost that is not in the plate) below
    ENERGY_BALANCE_FRACTION of the energy the plate took, 1 - e^2."""
    ratios = [(r["fem_energy_defect"] / (1 - r["fem"]["restitution"]["value"] ** 2), r["label"], r["fem_energy_defect"])
              for r in rows if r.get("fem") is not None]
    worst = max(ratios) if ratios else None
    ours = ("no point run" if worst is None else
            f"largest defect / (1 - e^2) {worst[0]:.2g} ({worst[1]}: defect {100 * worst[2]:.3f} % of E(0)) over "
            f"{len(ratios)} point(s); largest defect {100 * max(r[2] for r in ratios):.3f} %")
    return (f"At every validation point the FEM's energy balances: the sphere's lost kinetic energy is in the plate "
            f"(solid kinetic + strain) and the contact penalty, the defect below {ENERGY_BALANCE_FRACTION:g} of the "
            "1 - e^2 the plate takes", "beyond the paper", "(not claimed)", ours,
            verdict(None if worst is None else worst[0] <= ENERGY_BALANCE_FRACTION, NOT_AVAILABLE))


def worst_text(rows: list[dict], model: str, targets: dict) -> str:
    """The model's largest |error| per quantity over the counted points, as a sentence."""
    parts = [f"{q} {worst} over {n} point(s)" for q, n, _, worst, _ in model_summary(rows, model, targets) if n]
    return "largest |error|: " + "; ".join(parts) if parts else "no point counts (FEM not converged or failed)"


def report(d: dict, summary: Summary) -> Report:
    """report.md of the study (its claims added to `summary` first)."""
    targets = d["frozen"]["targets"]
    ok = unified_target(d["rows"], targets)
    summary.claim(f"The unified model on the frozen validation set: {targets['statement']}", "beyond the paper",
                  "(not claimed)", worst_text(d["rows"], "unified", targets), verdict(ok, NOT_AVAILABLE))
    summary.claim(*share_claim(d["rows"], targets))
    summary.claim(*energy_claim(d["rows"]))
    title = f"Blind validation set: the impact models against the dynamic FEM -- {summary.preset} preset"
    sections = [Section("Overview", [
             f"The set: {FROZEN_SET.name}, frozen at {d['frozen']['frozen']['code_revision'][:12]} "
             f"({d['frozen']['frozen']['date'][:10]}) before any model was evaluated on it; targets, FEM settings and "
             "points are read from it.", "",
             f"FEM film model: {film_model(d['frozen']['fem'])}"
             + ("" if film_model(d["frozen"]["fem"]) == film_model(frozen_set()["fem"]) else
                f" (not the frozen {film_model(frozen_set()['fem'])}: an evaluation beyond the frozen settings; the "
                f"unified models use the law fitted in {film_model(d['frozen']['fem'])})") + ".", ""], heading=""),
                summary.claims_section()]
    for model in targets["models"]:
        sections.append(Section(model, [md_table(model_summary(d["rows"], model, targets), SUMMARY_HEAD), ""]))
    rows = d["rows"]
    sections.append(split_section("unified, split by the plate it ran on",
                         "analytic.unified_plate runs on the FEM table of the bare plate where the table covers the "
                         "case (its Poisson ratios and load radii, analytic/data/plate_kernel.json), on Mindlin's plate "
                         "elsewhere:",
                         [(f"On the {plate} plate", [r for r in rows if r.get("plates", {}).get("unified") == plate])
                          for plate in ("table", "mindlin")], targets))
    ratio = {e["label"]: e["case"].plate_thickness / e["case"].film_thickness for e in d["entries"]}
    sections.append(split_section("unified, split by the plate's thickness against the film's",
                         "2h2/2h1, the plate's thickness against the film's:",
                         [(f"2h2/2h1 < {THICKNESS_SPLIT:g}", [r for r in rows if ratio[r["label"]] < THICKNESS_SPLIT]),
                          (f"2h2/2h1 >= {THICKNESS_SPLIT:g}", [r for r in rows if ratio[r["label"]] >= THICKNESS_SPLIT])],
                         targets))
    outside = [r for r in rows if r.get("unified_outside")]
    sections.append(split_section("unified, split by where its contact law was fitted",
                         "analytic.validity.check_unified: E2/E1, R/(2h1), nu1 and the model's d_m/(2h1) against the "
                         "ranges of the static FEM curves the law was fitted to (analytic/data/unified_law.json).",
                         [("Inside those ranges", [r for r in rows if r.get("errors") and not r.get("unified_outside")]),
                          ("Outside (" + (", ".join(f"{r['label']}: {', '.join(r['unified_outside'])}" for r in outside)
                                          or "none") + ")", outside)], targets))
    lines = ["Each change to the models or the FEM, evaluated on the whole set "
              "after it was made (analytic/data/validation_history.json; `--record` appends this run):", ""]
    lines += history.history_lines(d["history"], QUANTITIES) + [""]
    if d.get("previous") is not None:
        lines += history.moves(d["entry"], d["previous"], QUANTITIES) + [""]
    sections += [Section("History of changes on the set", lines), Section("Every point", point_lines(d) + [""]),
                 Section("FEM settings per point (finest level)", [
                     md_table([(e["label"], settings_text(e["sweep"][-1].settings, e["case"])) for e in d["entries"]],
                              ["point", "mesh, time step, penalty"]), "", d["runs"].provenance(), ""])]
    return Report(title, sections)


#: The recommender's table (analytic.recommend.DEFAULT_TABLE), written by --promote.
RECOMMENDER_TABLE = Path(__file__).resolve().parents[2] / "analytic" / "data" / "validation_errors.json"


def recommender_table(d: dict) -> dict:
    """The set's points in the schema of analytic.recommend: the descriptors of Eqs. (R1, R1') (V0/V_cr, E2/E1,
    R/2h1, h2/2h1, nu1, nu2 and the FEM's d_m/(2h1)) and every model's error per quantity where the FEM counts
    (converged), null elsewhere; the plate the unified model ran on."""
    from coatimpact.runs.provenance import code_revision
    points = []
    for e, r in zip(d["entries"], d["rows"]):
        if not r.get("errors"):
            continue
        c, ds = e["case"], r["descriptors"]
        errors = {m: (None if r["errors"][m] is None else
                      {q: (r["errors"][m][q] if r["counts"][q] else None) for q in QUANTITIES})
                  for m in d["frozen"]["targets"]["models"]}
        points.append(dict(source="validation set", label=r["label"], velocity_ratio=ds["velocity_ratio"],
                           modulus_ratio=ds["modulus_ratio"], radius_ratio=ds["radius_ratio"],
                           plate_ratio=c.h2 / c.film_thickness, nu1=c.film_poisson_ratio, nu2=c.plate_poisson_ratio,
                           depth_ratio=r["fem"]["max_depth"]["value"] / c.film_thickness,
                           plate=r.get("plates", {}).get("unified"), errors=errors))
    return dict(description=f"the frozen validation set ({FROZEN_SET.name}), {d['preset']} preset: every model's "
                            "error against the dynamic FEM at cases no model was tuned to",
                provenance=dict(code_revision=code_revision(), preset=d["preset"],
                                command=f"coatimpact study {NAME} --preset {d['preset']} --promote"),
                points=points)


def write_table(d: dict, out: Path) -> Path:
    path = out / "validation.json"
    path.write_text(json.dumps(dict(preset=d["preset"], frozen=d["frozen"]["frozen"], targets=d["frozen"]["targets"],
                                    fem=d["frozen"]["fem"], rows=d["rows"]), indent=1, default=str) + "\n")
    return path


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)
    ap.add_argument("--stored", action="store_true",
                    help="report on the runs already stored in the output folder, run none (an interrupted sweep's "
                         "interim report; the missing points are listed as not run)")
    ap.add_argument("--record", metavar="CHANGE", default=None,
                    help="append this run to the set's history (analytic/data/validation_history.json) as the "
                         "evaluation of CHANGE (what was changed since the last entry); quick or default preset, "
                         "every run present")
    ap.add_argument("--kinematics", default=None,
                    help="the FEM's film kinematics instead of the frozen one (small): e.g. neo-hookean, with --gap "
                         "sphere; the unified models then use the law fitted in that film model. An evaluation beyond "
                         "the frozen settings: not recorded, not promoted")
    ap.add_argument("--gap", default=None, help="the FEM's contact gap instead of the frozen one (paraboloid)")
    ap.add_argument("--promote", action="store_true",
                    help="write the models' errors on the set to analytic/data/validation_errors.json, the table "
                         "whose accuracy `predict` quotes (quick or default preset, every run present)")


def run(args, ap) -> int:
    """The study with parsed options (add_arguments); `ap`, its parser, is not needed."""
    if (args.kinematics or args.gap) and not args.out:
        frozen_fem = frozen_set()["fem"]
        args.out = str(out_folder(f"{NAME}-{args.kinematics or frozen_fem['kinematics']}-"
                                  f"{args.gap or frozen_fem['gap']}", "quick" if args.quick else args.preset))
    args = prepared(args, NAME)
    summary = Summary(NAME, "The impact models on the frozen validation set", f"coatimpact study {NAME}",
                      args.preset, args.out)
    if (args.record is not None or args.promote) and args.preset == "coarse":
        ap.error("--record/--promote: the coarse preset runs two points of the set; use a quick or default run")
    if (args.record is not None or args.promote) and (args.kinematics or args.gap):
        ap.error("--record/--promote: only with the frozen FEM settings (no --kinematics/--gap)")
    d = compute(args.preset, args.out, args.workers, stored=args.stored, kinematics=args.kinematics, gap=args.gap)
    d["entry"] = current_entry(d, args.record or "(this run, not recorded)")
    d["previous"] = history.last_of(d["history"], d["preset"])      # what this run is compared with
    if args.record is not None:
        if d["runs"].failures:
            ap.error(f"--record: {len(d['runs'].failures)} run(s) missing or failed; record a complete run")
        history.append(d["entry"])
        d["history"] = history.load()
    if args.promote:
        if d["runs"].failures:
            ap.error(f"--promote: {len(d['runs'].failures)} run(s) missing or failed; promote a complete run")
        RECOMMENDER_TABLE.write_text(json.dumps(recommender_table(d), indent=1) + "\n")
        print(f"[{NAME}] wrote {RECOMMENDER_TABLE}")
    summary.failures = d["runs"].failures
    fig, cap = plot(d, args.out)
    summary.figure(fig, cap, figure=[])
    if d["entries"]:
        summary.settings = settings_text(d["entries"][0]["sweep"][-1].settings, d["entries"][0]["case"])
    write_table(d, args.out)
    return summary.write(report(d, summary))


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study validation`."""
    return job_main(sys.modules[__name__], argv)

"""Beyond the paper (Sec. 3.6): a film identified from designed drop tests, on cases no model was tuned to.

    coatimpact study identify_lab [--preset coarse|quick|default] [--workers N]

A lab knows the sphere and the plate, has a rough idea of the film (a prior range of 2h1 and E1) and measures, at
the impact velocities it chooses, the contact duration t_t, the restitution e and the peak force F_m. This study
plays the lab on the frozen validation set (analytic.validation_set: cases committed before any model was evaluated
on them), with the project's dynamic FEM as the truth:

1. the cases: every STRIDE-th point of the set whose E2/E1, R/(2h1) and nu1 lie where the unified law was fitted
   (outside it the identification has no valid range to search: analytic.forward.parameter_bounds), in the set's
   order;
2. the lab's prior: a nominal film off the truth by a seeded factor (numpy default_rng((PRIOR_SEED, point index)),
   ln factor uniform in +-ln NOMINAL_SPREAD, each of 2h1 and E1), and the box nominal /PRIOR_FACTOR .. x PRIOR_FACTOR
   (clipped to the valid range);
3. the design: analytic.design.design_experiment at the nominal film with the study's INSTRUMENTS (NOISE relative
   sd on each of t_t, e and F_m), the model's error read without the case's own validation point (a leave-one-out:
   the error table is the same set), for IMPACTS impacts; the lab runs the recommended design (the fewest impacts
   whose expected worst sd of ln 2h1 is within analytic.design.RECOMMEND_TOLERANCE of the best);
4. the truth: the dynamic FEM of the true case at each designed velocity, at the set's frozen FEM settings and the
   preset's levels (three, each refining the one before by 2; the change between the two finest and the observed
   order are reported, and a case counts only where every measured value changed by <= the frozen fem_converged);
5. the lab's data: the finest FEM values with seeded Gaussian noise (sd NOISE relative; numpy
   default_rng((NOISE_SEED, point index, draw))), DRAWS draws per case;
6. the identification: analytic.identify.identify of 2h1 and E1 from those data, started at the nominal film, with
   the model's error in the covariance (Eq. I3, leave-one-out as above).

Reported: every case's design, FEM convergence, recovered/true - 1 of 2h1 and E1, the 95 % intervals and whether
they hold the truth, the refusals with their reasons. Claims: 2h1 within TARGET_THICKNESS and E1 within
TARGET_MODULUS at >= TARGET_SHARE of the counted cases (draw 0), and the intervals' coverage over all draws and
cases >= COVERAGE_TARGET. The coarse preset (the tests) runs COARSE_POINT at one level and one draw: a smoke test.

Writes report.md, identify_lab.json, identify_lab.png, summary.json, findings.json and, per case, its drop tests
as a measurement file with the lab's case file (examples/drops-<case>.csv, examples/case-<case>.toml).
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.critical import critical_velocity_eq61
from coatimpact.analytic.design import DesignOptions, Instrument, Prior, design_experiment, measurements_for
from coatimpact.analytic.fem_spread import load_spread_table, spread_path
from coatimpact.analytic.forward import SYMBOLS, parameter_bounds
from coatimpact.analytic.identify import Undecidable, identify
from coatimpact.analytic.unified import law_ranges
from coatimpact.analytic.validation_set import frozen_set
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.runs.summary import NOT_AVAILABLE, verdict
from coatimpact.runs.sweep import SweepPoint
from coatimpact.runs.text import md_table, save, wrap
from coatimpact.verification.studies.common import (Summary, add_study_arguments, prepared, run_points,
                                                    settings_text)
from coatimpact.verification.studies.validation import FEM_FIELD, fem_convergence, settings_for

NAME = "identify_lab"
#: The lab's quantities (what a drop test measures: contact time, rebound, force sensor).
LAB_QUANTITIES = ("contact_duration", "restitution", "max_force")
#: The measurement noise, a relative sd on each quantity, and the instruments the design assumes (the same).
NOISE = 0.01
INSTRUMENTS = tuple(Instrument(q, NOISE, True) for q in LAB_QUANTITIES)
#: The unknowns (both film properties).
UNKNOWNS = ("film_thickness", "film_youngs_modulus")
#: Every STRIDE-th identifiable point of the set, by preset (coarse: COARSE_POINT alone).
STRIDE = {"quick": 6, "default": 2}
COARSE_POINT = "design 02"
#: The lab's prior: the nominal film within a factor NOMINAL_SPREAD of the truth (seeded), the box a factor
#: PRIOR_FACTOR either side of the nominal.
NOMINAL_SPREAD, PRIOR_FACTOR, PRIOR_SEED = 1.5, 2.0, 20261226
#: The numbers of impacts designed (the recommended design: analytic.design.ExperimentDesign.recommended).
IMPACTS = (2, 3, 4)
#: The design's candidate velocities and prior samples per axis, by preset (analytic.design.DesignOptions, Prior).
DESIGN_GRID = {"coarse": (7, 2), "quick": (7, 2), "default": (13, 3)}
#: Noisy draws of the lab's data per case, and their seed.
DRAWS = {"coarse": 1, "quick": 1, "default": 2}
NOISE_SEED = 2612
#: The targets: 2h1 within 5 %, E1 within 10 % at >= 90 % of the cases; the 95 % intervals hold the truth in >= 90 %
#: of the draws and cases.
TARGET_THICKNESS, TARGET_MODULUS, TARGET_SHARE, COVERAGE_TARGET, LEVEL = 0.05, 0.10, 0.90, 0.90, 0.95
TARGETS = {"film_thickness": TARGET_THICKNESS, "film_youngs_modulus": TARGET_MODULUS}


def identifiable(case: CoatedPlateCase, ranges: dict) -> bool:
    """E2/E1, R/(2h1) and nu1 inside the unified law's fitted ranges (the identification's valid range)."""
    return all(lo <= v <= hi for v, (lo, hi) in ((case.modulus_ratio, ranges["modulus_ratio"]),
                                                 (case.radius_ratio, ranges["radius_ratio"]),
                                                 (case.film_poisson_ratio, ranges["nu1"])))


def study_cases(preset: str, frozen: dict) -> list[dict]:
    """The cases of the preset (the module's step 1): dict(index, label, case)."""
    ranges = law_ranges(None)
    points = [(i, p["label"], CoatedPlateCase(**p["case"])) for i, p in enumerate(frozen["points"])]
    if preset == "coarse":
        return [dict(index=i, label=label, case=c) for i, label, c in points if label == COARSE_POINT]
    kept = [(i, label, c) for i, label, c in points if identifiable(c, ranges)]
    return [dict(index=i, label=label, case=c) for i, label, c in kept[::STRIDE[preset]]]


def lab_prior(entry: dict) -> tuple[CoatedPlateCase, Prior]:
    """The nominal film (the truth off by a seeded factor) as the case the lab starts from, and its prior box
    (the module's step 2), clipped to the valid range."""
    case, ranges = entry["case"], law_ranges(None)
    f = np.exp(np.random.default_rng((PRIOR_SEED, entry["index"])).uniform(-1, 1, 2) * math.log(NOMINAL_SPREAD))
    nominal = case.with_(film_thickness=float(case.film_thickness * f[0]),
                         film_youngs_modulus=float(case.film_youngs_modulus * f[1]))
    box = {}
    for u in UNKNOWNS:
        lo, hi = parameter_bounds(case, u, ranges)
        box[u] = (max(lo, getattr(nominal, u) / PRIOR_FACTOR), min(hi, getattr(nominal, u) * PRIOR_FACTOR))
    nominal = nominal.with_(**{u: float(min(max(getattr(nominal, u), box[u][0]), box[u][1])) for u in UNKNOWNS})
    return nominal, box


def designed(task: tuple) -> dict:
    """The recommended design of one case (the module's step 3): velocities, quantities, expected sd; or the
    reason there is none."""
    entry, preset = task
    nominal, box = lab_prior(entry)
    count, samples = DESIGN_GRID[preset]
    try:
        ed = design_experiment(nominal, Prior(box["film_thickness"], box["film_youngs_modulus"], samples), INSTRUMENTS,
                               DesignOptions(impacts=IMPACTS, velocity_count=count, exclude=(entry["label"],)))
    except ValueError as exc:
        return dict(refused=str(exc))
    if not ed.designs:
        return dict(refused="; ".join(ed.notes) or "no design found")
    d = ed.recommended
    return dict(refused=None, velocities=list(d.velocities), quantities=list(d.quantities),
                worst_sd=d.worst_sd, half_width=d.half_width, model_share=d.model_share,
                critical_velocity=ed.critical_velocity, nominal={u: getattr(nominal, u) for u in UNKNOWNS},
                box=box, candidates=list(ed.candidates), notes=list(ed.notes))


def _pool_map(fn, tasks: list, workers: int) -> list:
    if workers > 1 and len(tasks) > 1:
        from concurrent.futures import ProcessPoolExecutor
        with ProcessPoolExecutor(max_workers=workers) as pool:
            return list(pool.map(fn, tasks))
    return [fn(t) for t in tasks]


def fem_points(entry: dict, design: dict, levels: list, fem: dict) -> dict:
    """{V0: [SweepPoint per level, coarse to fine]} of the true case at each designed velocity."""
    out = {}
    for v in design["velocities"]:
        case = entry["case"].with_(impact_velocity=float(v))
        out[float(v)] = [SweepPoint(case, settings_for(case, lv, fem), f"{entry['label']} V0={v:.4g} {lv[0]}h0/{lv[1]}")
                         for lv in levels]
    return out


def fem_values(points: dict, runs, converged: float) -> dict:
    """Per velocity the FEM's t_t, e, F_m at each level with convergence (validation.fem_convergence), and whether
    every one changed by <= `converged` between the two finest levels; None where a run failed."""
    out = {}
    for v, sweep in points.items():
        stored = [runs[sp] for sp in sweep]
        if any(r is None for r in stored):
            return None
        out[v] = {q: fem_convergence([float(getattr(r.scalars, FEM_FIELD[q])) for r in stored]) for q in LAB_QUANTITIES}
    counts = all(c["change"] is not None and abs(c["change"]) <= converged for per in out.values() for c in per.values())
    return dict(values=out, counts=counts)


def identified(task: tuple) -> dict:
    """One draw of the lab's data and its identification (the module's steps 5-6)."""
    entry, nominal, values, quantities, draw = task
    rng = np.random.default_rng((NOISE_SEED, entry["index"], draw))
    noisy = {v: {q: per[q]["value"] * (1 + NOISE * rng.standard_normal()) for q in quantities}
             for v, per in values.items()}
    instruments = [i for i in INSTRUMENTS if i.quantity in quantities]
    truth = {u: getattr(entry["case"], u) for u in UNKNOWNS}
    start = entry["case"].with_(**nominal)
    data = measurements_for(noisy, instruments)
    rows = [dict(impact_velocity=m.impact_velocity, quantity=m.quantity, value=m.value,
                 standard_uncertainty=m.standard_uncertainty) for m in data]
    try:
        r = identify(start, data, UNKNOWNS, confidence=LEVEL, exclude=(entry["label"],))
    except Undecidable as exc:
        return dict(draw=draw, refused=str(exc), data=rows)
    return dict(draw=draw, refused=None, data=rows, error={u: r.estimates[u] / truth[u] - 1 for u in UNKNOWNS},
                interval={u: [x / truth[u] - 1 for x in r.intervals[u]] for u in UNKNOWNS},
                inside={u: bool(r.intervals[u][0] <= truth[u] <= r.intervals[u][1]) for u in UNKNOWNS},
                half_width={u: r.relative_half_width(u) for u in UNKNOWNS}, model_share=r.model_share,
                chi_square=r.chi_square, warnings=list(r.warnings), solves=r.solves)


def compute(preset: str, out: Path, workers: int) -> dict:
    """The designs, the FEM at the designed velocities and the identifications of every case."""
    frozen = frozen_set()
    fem = frozen["fem"]
    levels = [tuple(lv) for lv in fem["levels"][preset]][-1 if preset == "coarse" else 0:]
    entries = study_cases(preset, frozen)
    designs = _pool_map(designed, [(e, preset) for e in entries], workers)
    points = [fem_points(e, d, levels, fem) if d["refused"] is None else {} for e, d in zip(entries, designs)]
    runs = run_points([sp for p in points for sweep in p.values() for sp in sweep], out / "runs", workers)
    rows, tasks = [], []
    for e, d, p in zip(entries, designs, points):
        row = dict(index=e["index"], label=e["label"], case=e["case"].as_dict(), design=d, fem=None, draws=[],
                   descriptors=dict(modulus_ratio=e["case"].modulus_ratio, radius_ratio=e["case"].radius_ratio,
                                    critical_velocity=critical_velocity_eq61(e["case"])))
        if d["refused"] is None:
            row["fem"] = fem_values(p, runs, frozen["targets"]["fem_converged"])
        if row["fem"] is not None:
            tasks += [(e, d["nominal"], row["fem"]["values"], d["quantities"], k) for k in range(DRAWS[preset])]
        rows.append(row)
    by_index = {r["index"]: r for r in rows}
    for t, result in zip(tasks, _pool_map(identified, tasks, workers)):
        by_index[t[0]["index"]]["draws"].append(result)
    calculix = calculix_part(preset, workers)
    settings = None
    if any(points):
        first = next(p for p in points if p)
        settings = next(iter(first.values()))[-1]
    return dict(rows=rows, runs=runs, preset=preset, levels=levels, settings=settings, fem=fem, calculix=calculix)


# --- an independent code's data: the CalculiX impacts at the set's corners ---------------------------------------

#: The CalculiX impacts of the validation set's corner points: the committed FEM spread table (analytic.fem_spread,
#: written by `coatimpact crosscheck-calculix --validation --promote`; minutes per ccx run, so read, not run here).
#: One impact each: 2h1 is identified with E1 known.
CALCULIX_RESULTS = spread_path()
#: Noisy draws per CalculiX point, by preset.
CALCULIX_DRAWS = {"coarse": 1, "quick": 4, "default": 10}


def calculix_entries(path: Path) -> list[dict] | None:
    """dict(index, label, case, level, values {V0: {quantity: {"value": x}}}) of each CalculiX impact of the spread
    table at `path`, or None (no file)."""
    table = load_spread_table(path)
    if table is None:
        return None
    labels = {p["label"]: i for i, p in enumerate(frozen_set()["points"])}
    out = []
    for row in table["points"]:
        if row.get("label") not in labels:
            continue
        case = CoatedPlateCase(**row["case"])
        out.append(dict(index=labels[row["label"]], label=row["label"], case=case, level=row.get("level"),
                        values={case.impact_velocity: {q: {"value": float(row["ccx"][q])} for q in LAB_QUANTITIES}}))
    return out


def calculix_identified(task: tuple) -> dict:
    """One noisy draw of a CalculiX impact's t_t, e, F_m and the identification of 2h1 (E1 known) from them."""
    entry, draw = task
    rng = np.random.default_rng((NOISE_SEED, entry["index"], draw, 1))
    noisy = {v: {q: per[q]["value"] * (1 + NOISE * rng.standard_normal()) for q in LAB_QUANTITIES}
             for v, per in entry["values"].items()}
    truth = entry["case"].film_thickness
    start = entry["case"].with_(film_thickness=truth * float(np.exp(rng.uniform(-1, 1) * math.log(NOMINAL_SPREAD))))
    try:
        r = identify(start, measurements_for(noisy, INSTRUMENTS), ("film_thickness",), confidence=LEVEL,
                     exclude=(entry["label"],))
    except Undecidable as exc:
        return dict(label=entry["label"], draw=draw, refused=str(exc))
    lo, hi = r.intervals["film_thickness"]
    return dict(label=entry["label"], draw=draw, refused=None, error=r.estimates["film_thickness"] / truth - 1,
                inside=bool(lo <= truth <= hi), half_width=r.relative_half_width("film_thickness"),
                model_share=r.model_share["film_thickness"])


def _shown(path: Path) -> str:
    """`path` relative to the repository when it lies inside it (the package data), else as given."""
    root = Path(__file__).resolve().parents[2]
    p = Path(path).resolve()
    return str(p.relative_to(root)) if p.is_relative_to(root) else str(path)


def calculix_part(preset: str, workers: int, path: Path = CALCULIX_RESULTS) -> dict:
    entries = calculix_entries(path)
    if entries is None:
        return dict(path=_shown(path), rows=None)
    tasks = [(e, k) for e in entries for k in range(CALCULIX_DRAWS[preset])]
    return dict(path=_shown(path), rows=_pool_map(calculix_identified, tasks, workers),
                levels=sorted({str(e["level"]) for e in entries}))


def calculix_claim(d: dict, summary: Summary) -> None:
    c = d["calculix"]
    rows = [x for x in c["rows"] or [] if x["refused"] is None]
    k = sum(x["inside"] for x in rows)
    cover = k / len(rows) if rows else float("nan")
    ours = (f"{k} of {len(rows)} decided draws ({100 * cover:.0f} %) at {len({x['label'] for x in rows})} CalculiX "
            f"impacts, {sum(x['refused'] is not None for x in c['rows'])} refused" if c["rows"] is not None else
            f"no CalculiX results at {c['path']} (`coatimpact crosscheck-calculix --validation --promote` writes them)")
    summary.claim(f"The {100 * LEVEL:g} % interval of 2h1 from one impact (t_t, e, F_m, {100 * NOISE:g} % noise; E1 "
                  "known) holds the true film of an independent code's impacts (CalculiX) in >= "
                  f"{100 * COVERAGE_TARGET:g} % of the draws", "beyond the paper; Sec. 3.6",
                  f"target: {100 * COVERAGE_TARGET:g} %", ours,
                  verdict(cover >= COVERAGE_TARGET if rows and d["preset"] != "coarse" else None, NOT_AVAILABLE))


def calculix_section(d: dict) -> Section:
    """The identification from the CalculiX impacts of the validation corners (2h1, E1 known)."""
    c = d["calculix"]
    if c["rows"] is None:
        return Section("CalculiX impacts", [f"Not available: no CalculiX results at {c['path']}.", ""])
    out = []
    for label in dict.fromkeys(x["label"] for x in c["rows"]):
        xs = [x for x in c["rows"] if x["label"] == label]
        ok = [x for x in xs if x["refused"] is None]
        out.append((label, len(xs), len(xs) - len(ok),
                    f"{100 * max((abs(x['error']) for x in ok), default=float('nan')):.2f} %",
                    f"{100 * float(np.median([x['half_width'] for x in ok])) if ok else float('nan'):.2g} %",
                    f"{sum(x['inside'] for x in ok)} of {len(ok)}",
                    f"{100 * float(np.median([x['model_share'] for x in ok])) if ok else float('nan'):.0f} %"))
    return Section("CalculiX impacts (2h1 from one impact, E1 known)", [
            f"From {c['path']} (CalculiX levels {', '.join(c['levels'])}); each draw starts 2h1 off the truth by a seeded "
            f"factor within {NOMINAL_SPREAD:g}.", "",
            md_table(out, ["case", "draws", "refused", "largest |2h1 error|", "median 95 % half-width",
                           "interval holds the truth", "median model share of var"]), ""])


# --- the claims ----------------------------------------------------------------------------------------------

def counted(rows: list[dict]) -> list[dict]:
    """The cases that count: designed, every FEM run present and converged."""
    return [r for r in rows if r["fem"] is not None and r["fem"]["counts"]]


def recovered(row: dict) -> bool:
    """Draw 0 decided with both unknowns within their targets."""
    d = row["draws"][0]
    return d["refused"] is None and all(abs(d["error"][u]) <= TARGETS[u] for u in UNKNOWNS)


def claims(d: dict, summary: Summary) -> None:
    rows = counted(d["rows"])
    n_ok = sum(recovered(r) for r in rows)
    share = n_ok / len(rows) if rows else float("nan")
    summary.claim(f"Designed drop tests (t_t, e, F_m with {100 * NOISE:g} % noise) identify 2h1 within "
                  f"{100 * TARGET_THICKNESS:g} % and E1 within {100 * TARGET_MODULUS:g} % at >= "
                  f"{100 * TARGET_SHARE:g} % of the validation cases", "beyond the paper; Sec. 3.6",
                  f"target: {100 * TARGET_SHARE:g} % of the cases",
                  f"{n_ok} of {len(rows)} counted cases ({100 * share:.0f} %); "
                  f"{sum(r['draws'][0]['refused'] is not None for r in rows)} refused; "
                  f"{len(d['rows']) - len(rows)} not counted (no design, a failed or unconverged FEM run)",
                  verdict(share >= TARGET_SHARE if rows and d["preset"] != "coarse" else None, NOT_AVAILABLE))
    draws = [x for r in rows for x in r["draws"] if x["refused"] is None]
    for u in UNKNOWNS:
        k = sum(x["inside"][u] for x in draws)
        cover = k / len(draws) if draws else float("nan")
        summary.claim(f"The {100 * LEVEL:g} % interval of {'2h1' if u == 'film_thickness' else 'E1'} (noise and the "
                      "model's measured error, Eq. I3) holds the FEM's true film in >= "
                      f"{100 * COVERAGE_TARGET:g} % of the draws and cases", "beyond the paper; Sec. 3.6",
                      f"target: {100 * COVERAGE_TARGET:g} %",
                      f"{k} of {len(draws)} decided draws ({100 * cover:.0f} %) over {len(rows)} cases",
                      verdict(cover >= COVERAGE_TARGET if draws and d["preset"] != "coarse" else None, NOT_AVAILABLE))
    calculix_claim(d, summary)


# --- the report ----------------------------------------------------------------------------------------------

def _pct(x) -> str:
    return f"{100 * x:+.2f} %"


def case_rows(rows: list[dict]) -> list[tuple]:
    out = []
    for r in rows:
        d, c = r["design"], r["descriptors"]
        head = (r["label"], f"{c['modulus_ratio']:.3g}", f"{c['radius_ratio']:.3g}")
        if d["refused"] is not None:
            out.append(head + (f"no design: {d['refused']}",) + ("",) * 6)
            continue
        vel = ", ".join(f"{v / c['critical_velocity']:.3g}" for v in d["velocities"])
        expected = f"{100 * d['half_width']['film_thickness']:.2g} % / {100 * d['half_width']['film_youngs_modulus']:.2g} %"
        if r["fem"] is None:
            out.append(head + (vel, ", ".join(d["quantities"]), expected, "a run failed", "", "", ""))
            continue
        change = max((abs(x["change"]) for per in r["fem"]["values"].values() for x in per.values()
                      if x["change"] is not None), default=float("nan"))
        x = r["draws"][0] if r["draws"] else {"refused": "not run"}
        if x["refused"] is not None:
            result = (f"refused: {x['refused']}", "", "")
        else:
            result = tuple(f"{_pct(x['error'][u])} [{_pct(x['interval'][u][0])}, {_pct(x['interval'][u][1])}]"
                           + ("" if x["inside"][u] else " (truth outside)") for u in UNKNOWNS) + (
                f"{100 * x['model_share']['film_thickness']:.0f} %",)
        out.append(head + (vel, ", ".join(d["quantities"]), expected,
                           f"{100 * change:.2g} %" + ("" if r["fem"]["counts"] else " (not counted)")) + result)
    return out


HEAD = ["case", "E2/E1", "R/2h1", "designed V0/V_cr", "quantities", "expected 95 % half-width 2h1 / E1",
        "largest FEM change", "2h1 recovered/true - 1 [interval]", "E1 recovered/true - 1 [interval]",
        "model's share of var ln 2h1"]


def plot(d: dict, out: Path) -> tuple[str, str]:
    rows = [r for r in d["rows"] if r["draws"] and r["draws"][0]["refused"] is None]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=False)
    for ax, u in zip(axes, UNKNOWNS):
        x = np.arange(len(rows))
        y = np.array([100 * r["draws"][0]["error"][u] for r in rows])
        lo = np.array([100 * r["draws"][0]["interval"][u][0] for r in rows])
        hi = np.array([100 * r["draws"][0]["interval"][u][1] for r in rows])
        ax.errorbar(x, y, yerr=[y - lo, hi - y], fmt="o", ms=4, capsize=2)
        ax.axhspan(-100 * TARGETS[u], 100 * TARGETS[u], color="0.9", zorder=0, label="target")
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xticks(x, [r["label"].replace("design ", "d") for r in rows], rotation=90, fontsize=6)
        ax.set(ylabel=f"{'2h1' if u == 'film_thickness' else 'E1'}: recovered/true - 1 [%]")
        ax.legend(fontsize=7)
    s = d["settings"]
    changes = [abs(x["change"]) for r in d["rows"] if r["fem"] for per in r["fem"]["values"].values()
               for x in per.values() if x["change"] is not None]
    caption = (f"Beyond the paper, Sec. 3.6: the film recovered from designed drop tests (t_t, e, F_m with "
               f"{100 * NOISE:g} % noise, draw 0) on {len(rows)} validation cases, with the {100 * LEVEL:g} % intervals "
               "(noise and the model's measured error); grey: the target. FEM truth at levels (element factor x h0, "
               f"steps per t_t) {d['levels']}, e.g. {settings_text(s.settings, s.case) if s is not None else '-'}; "
               f"largest change between the two finest levels {100 * max(changes, default=float('nan')):.2g} % "
               "(per-case changes and observed orders in report.md)")
    fig.suptitle("Film identified from designed drop tests on the validation set", fontsize=10)
    return save(fig, out, "identify_lab", wrap(caption, 130)), caption


def report(d: dict, summary: Summary) -> Report:
    """report.md of the study (its claims added to `summary` first)."""
    rows = d["rows"]
    sections = [summary.claims_section(heading=""),
                Section("Method", [__doc__.split("\n\n", 2)[2].split("Reported:")[0].strip(), "",
             f"Instruments: {', '.join(f'{q} sd {100 * NOISE:g} %' for q in LAB_QUANTITIES)}; impacts designed "
             f"{', '.join(map(str, IMPACTS))}; FEM levels {', '.join(f'{m}h0/{n}' for m, n in d['levels'])}; "
             f"{DRAWS[d['preset']]} noisy draw(s) per case.", "",
             ]),
                Section("Cases (draw 0)", [md_table(case_rows(rows), HEAD), ""])]
    refusals = [(r["label"], x["draw"], x["refused"]) for r in rows for x in r["draws"] if x["refused"]]
    if refusals:
        sections.append(Section("Refusals", [f"- {a}, draw {b}: {c}" for a, b, c in refusals] + [""]))
    misses = [(r["label"], u, r["draws"][0]["error"][u]) for r in counted(rows) if r["draws"][0]["refused"] is None
              for u in UNKNOWNS if abs(r["draws"][0]["error"][u]) > TARGETS[u]]
    if misses:
        sections.append(Section("Outside the targets (draw 0)", [
            f"- {a}: {'2h1' if u == 'film_thickness' else 'E1'} {_pct(e)}" for a, u, e in misses] + [""]))
    split = information_split(rows)
    sections.append(split)
    summary.statements += [f"Designed drop tests, {line[2:]}" for line in split.lines if line.startswith("- ")]
    sections += [Section("FEM convergence at the designed velocities", [
                    md_table(convergence_rows(rows), ["case", "V0 [m/s]", "quantity", "FEM (finest)", "change",
                                                      "order"]), ""]),
                 calculix_section(d), Section("FEM runs", [d["runs"].provenance(), ""])]
    return Report(f"{summary.title} ({d['preset']} preset)", sections)


def _decided(rows: list[dict]) -> list[dict]:
    return [r for r in rows if r["draws"][0]["refused"] is None]


def _within(rows: list[dict], unknown: str) -> int:
    return sum(abs(r["draws"][0]["error"][unknown]) <= TARGETS[unknown] for r in _decided(rows))


def information_split(rows: list[dict]) -> Section:
    """The recovery target against what the data can tell (draw 0, the counted cases): how many designs expect a
    95 % half-width wider than the target (then a recovery within the target is luck, not evidence), the recovery
    inside and outside that group, and whether each miss lies inside its own interval (a miss inside it is the
    noise and the model's error; outside it, a bias)."""
    out = []
    cases = [r for r in counted(rows) if r["design"]["refused"] is None]
    for u in UNKNOWNS:
        name = "2h1" if u == "film_thickness" else "E1"
        wide = [r for r in cases if r["design"]["half_width"][u] > TARGETS[u]]
        narrow = [r for r in cases if r not in wide]
        missed = [r for r in _decided(cases) if abs(r["draws"][0]["error"][u]) > TARGETS[u]]
        out.append(f"- {name}: {len(wide)} of {len(cases)} designs expect a 95 % half-width above the "
                   f"{100 * TARGETS[u]:g} % target; within the target: {_within(narrow, u)} of "
                   f"{len(_decided(narrow))} decided cases where the design expects it, {_within(wide, u)} of "
                   f"{len(_decided(wide))} where it does not; {sum(r['draws'][0]['inside'][u] for r in missed)} of "
                   f"{len(missed)} misses lie inside their own interval.")
    return Section("The targets against the designs' expected intervals (draw 0)", out + [""])


def convergence_rows(rows: list[dict]) -> list[tuple]:
    """Each case's FEM value at each designed velocity, its change between the two finest levels and the observed
    order of the three (validation.fem_convergence)."""
    out = []
    for r in rows:
        for v, per in ((r["fem"] or {}).get("values") or {}).items():
            for q, c in per.items():
                out.append((r["label"], f"{v:.4g}", q, f"{c['value']:.5g}",
                            "-" if c["change"] is None else f"{100 * c['change']:+.3f} %",
                            "-" if c["order"] is None else f"{c['order']:.2f}"))
    return out


def write_examples(d: dict, out: Path) -> list[Path]:
    """For each case with data, its draw-0 drop tests as a measurement file (analytic.measurement_file) and the
    lab's case file (the known sphere and plate, the nominal film as the starting point): `coatimpact identify
    --case case-<label>.toml --measurements drops-<label>.csv --unknown film_thickness --unknown
    film_youngs_modulus` repeats the identification."""
    from coatimpact.analytic.presets import case_file_text
    from coatimpact.runs.provenance import code_revision
    folder = out / "examples"
    folder.mkdir(exist_ok=True)
    written = []
    for r in d["rows"]:
        if not r["draws"] or not r["fem"]:
            continue
        name = r["label"].replace(" ", "-").replace(",", "")
        truth = CoatedPlateCase(**r["case"])
        (folder / f"case-{name}.toml").write_text(
            case_file_text(truth.with_(impact_velocity=None, **r["design"]["nominal"])))
        finest = d["levels"][-1]
        measured = ", ".join(SYMBOLS[q] for q in r["design"]["quantities"])
        header = [f"# {r['label']} of the frozen validation set: {measured} of the dynamic FEM (level "
                  f"{finest[0]}h0/{finest[1]}) at the designed velocities, with {100 * NOISE:g} % Gaussian noise (numpy "
                  f"default_rng(({NOISE_SEED}, {r['index']}, 0)))",
                  f"# true film: film_thickness = {truth.film_thickness!r} m, film_youngs_modulus = "
                  f"{truth.film_youngs_modulus!r} Pa",
                  f"# written by coatimpact study {NAME} ({d['preset']} preset) at {code_revision()}",
                  "impact_velocity,quantity,value,standard_uncertainty"]
        body = [f"{x['impact_velocity']!r},{x['quantity']},{x['value']!r},{x['standard_uncertainty']!r}"
                for x in r["draws"][0]["data"]]
        path = folder / f"drops-{name}.csv"
        path.write_text("\n".join(header + body) + "\n")
        written.append(path)
    return written


def write_json(d: dict, out: Path) -> None:
    rows = [{k: v for k, v in r.items()} for r in d["rows"]]
    (out / "identify_lab.json").write_text(json.dumps(dict(preset=d["preset"], rows=rows, calculix=d["calculix"]),
                                                      indent=1, default=float))


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)


def run(args, ap) -> int:
    args = prepared(args, NAME)
    summary = Summary(NAME, "A film identified from designed drop tests on the validation set",
                      f"coatimpact study {NAME}", args.preset, args.out)
    d = compute(args.preset, args.out, args.workers)
    summary.failures = d["runs"].failures
    claims(d, summary)
    fig, cap = plot(d, args.out)
    summary.figure(fig, cap, figure=[])
    if d["settings"] is not None:
        summary.settings = settings_text(d["settings"].settings, d["settings"].case)
    write_json(d, args.out)
    write_examples(d, args.out)
    return summary.write(report(d, summary))


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study identify_lab`."""
    return job_main(sys.modules[__name__], argv)

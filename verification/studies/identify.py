"""The film from a measured impact (Sec. 3.6: the model "can pave the way for non-destructive evaluation of coating
thickness"): `analytic.identify` on synthetic measurements from the dynamic FEM.

    coatimpact study identify [--model unified|deep] [--preset coarse|quick|default] [--table FILE]

No FEM run. The measurements are the FEM d_m (max_depth_plate: sphere minus plate mid-plane deflection, the depth of
Zener's Eq. 4) and e of the dynamic FEM runs of the committed table analytic/data/model_errors.json (the
model_errors study: the (V0, h2) map of the Fig. 12 material, built by model_errors.map_case, and the lambda sweep,
lambda_sweep.sweep_case), each a run with a known film. Each case is rebuilt from the table's fields by those
builders and checked against the table's descriptors. At each point:

- 2h1 from d_m alone (E1 known), and 2h1 with E1 from (d_m, e) (both unknown);
- each from the FEM values (no noise) and from the FEM values with seeded Gaussian noise (sd DEPTH_SD of d_m,
  RESTITUTION_SD on e; numpy default_rng((NOISE_SEED, point index)));
- the sd given to the identification are those sd, and the covariance adds the forward model's own error measured
  on the validation set (analytic.identify, Eq. I3; these points are the development set's, not in that table); the
  starting values are the geometric centre of the forward model's valid range (analytic.identify.centred_start),
  not the truth.

Reported: recovered/true - 1, the interval, whether the truth lies inside, the refusals with their reasons, the
forward model's own error at the true film (model/FEM - 1, computed now) and its first-order consequence
-error/(d ln d_m/d ln 2h1), and the verdict of "2h1 within 3 %". At MONTE_CARLO_POINT the linearised interval is
checked by Monte Carlo (identify(..., monte_carlo=N), N by preset). `--preset` sets N and, for coarse, a subset of
the points (the map's h2 = 0.3, 0.6 mm and the lambda sweep's 0.1, 0.6, 1.2, 1.3, as model_errors' coarse preset).

Writes report.md, identify.json (every point), identify_recovery.png, summary.json and findings.json.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.critical import critical_velocity_eq61
from coatimpact.analytic.forward import FORWARD_MODELS, forward
from coatimpact.analytic.identify import (MAX_CONDITION, MAX_RELATIVE_HALF_WIDTH, Measurement, Undecidable,
                                          centred_start, identify)
from coatimpact.analytic.plate import dissipation_factor
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.runs.summary import NOT_AVAILABLE, verdict
from coatimpact.runs.text import md_table, pct, save, wrap
from coatimpact.verification.studies import lambda_sweep, model_errors
from coatimpact.verification.studies.common import Summary, add_study_arguments, prepared

NAME = "identify"
#: The committed table of FEM runs with known films (written by the model_errors study).
TABLE = model_errors.PACKAGE_TABLE
#: The target: 2h1 within 3 % of the truth.
TARGET = 0.03
#: The Monte Carlo check: the linearised interval's endpoints within this many standard errors of the percentiles.
MC_AGREEMENT = 4.0
#: The confidence of the intervals (analytic.identify.identify's `confidence`).
LEVEL = 0.95
#: Measurement noise: sd of d_m relative to its value, sd of e (absolute); the seed of the draws.
DEPTH_SD, RESTITUTION_SD, NOISE_SEED = 0.01, 0.005, 2023
#: The two identifications: their unknowns and measured quantities.
KINDS = {"d_m": (("film_thickness",), ("max_depth",)),
         "d_m, e": (("film_thickness", "film_youngs_modulus"), ("max_depth", "restitution"))}
#: Monte Carlo samples of the check of the linearised interval, by preset.
MONTE_CARLO = {"coarse": 20, "quick": 40, "default": 60}
#: The point of the Monte Carlo check: the map point of the h2 = 0.3 mm plate (the Fig. 12 row) nearest to
#: V0/V_cr = 4.5, between Hertz and the deep law, where both identifications are decided.
MONTE_CARLO_POINT = dict(plate_half_thickness=0.3e-3, velocity_ratio=4.5)
#: The coarse preset's subset: map plates h2 [m] and lambda-sweep rows (model_errors / lambda_sweep coarse).
COARSE_PLATES, COARSE_LAMBDAS = (0.3e-3, 0.6e-3), lambda_sweep.COARSE
#: The table's descriptors of the physical case (must match the rebuilt case) and the derived ones (reported).
PHYSICAL = ("modulus_ratio", "radius_ratio", "plate_ratio", "nu1", "impact_velocity", "plate_half_thickness")
DERIVED = ("lam", "velocity_ratio")


# --- the points -----------------------------------------------------------------------------------------------

def rebuilt_case(point: dict):
    """The case of a table point, rebuilt by its study's builder (model_errors.map_case, lambda_sweep.sweep_case)."""
    if point["source"] == "lambda_sweep":
        return lambda_sweep.sweep_case(point["printed_lambda"])[0]
    return model_errors.map_case(point["plate_half_thickness"], point["impact_velocity"])


def descriptors(case) -> dict:
    """The table's descriptors of a case (model_errors.table_point)."""
    return dict(modulus_ratio=case.plate_youngs_modulus / case.film_youngs_modulus,
                radius_ratio=case.sphere_radius / case.film_thickness, plate_ratio=case.h2 / case.film_thickness,
                nu1=case.film_poisson_ratio, impact_velocity=case.impact_velocity, plate_half_thickness=case.h2,
                lam=float(dissipation_factor(case)),
                velocity_ratio=case.impact_velocity / critical_velocity_eq61(case))


def checked_case(point: dict):
    """(case, largest relative deviation of the derived descriptors): ValueError if a physical descriptor of the
    rebuilt case differs from the table's (the FEM ran another case)."""
    case = rebuilt_case(point)
    got = descriptors(case)
    for key in PHYSICAL:
        if not math.isclose(got[key], point[key], rel_tol=1e-9):
            raise ValueError(f"{point['label']}: the rebuilt case has {key} = {got[key]!r}, the table "
                             f"{point[key]!r}: not the case the FEM ran")
    return case, max(abs(got[k] / point[k] - 1.0) for k in DERIVED)


def selected(points: list, preset: str) -> list:
    """The table's points the preset uses (coarse: COARSE_PLATES of the map, COARSE_LAMBDAS of the sweep)."""
    if preset != "coarse":
        return list(points)
    return [p for p in points if (p["source"] == "lambda_sweep" and p["printed_lambda"] in COARSE_LAMBDAS) or
            (p["source"] != "lambda_sweep" and any(math.isclose(p["plate_half_thickness"], h) for h in COARSE_PLATES))]


def measured(fem: dict, quantities: tuple, noise: np.ndarray | None) -> list[Measurement]:
    """The Measurements of the FEM values (noise: standard normal draws for d_m and e, or None)."""
    sd = dict(max_depth=DEPTH_SD * fem["max_depth"], restitution=RESTITUTION_SD)
    eps = dict(zip(("max_depth", "restitution"), noise if noise is not None else (0.0, 0.0)))
    return [Measurement(q, fem[q] + sd[q] * eps[q], sd[q]) for q in quantities]


def attempt(case, measurements, unknowns: tuple, model: str, monte_carlo: int = 0) -> dict:
    """One identification: recovered/true - 1, the interval relative to the truth, the truth inside or not, the
    sensitivities, the warnings; or the refusal's reason."""
    try:
        r = identify(centred_start(case, unknowns, model), measurements, unknowns, model=model, confidence=LEVEL,
                     monte_carlo=monte_carlo, seed=NOISE_SEED)
    except Undecidable as exc:
        return dict(refused=str(exc), quantity=exc.quantity)
    truth = {u: getattr(case, u) for u in unknowns}
    out = dict(refused=None, error={u: r.estimates[u] / truth[u] - 1 for u in unknowns},
               interval={u: tuple(v / truth[u] - 1 for v in r.intervals[u]) for u in unknowns},
               inside={u: r.intervals[u][0] <= truth[u] <= r.intervals[u][1] for u in unknowns},
               half_width={u: r.relative_half_width(u) for u in unknowns}, warnings=list(r.warnings),
               sensitivities=r.sensitivities.tolist(), condition=r.condition_number, method=r.method,
               solves=r.solves)
    if r.monte_carlo is not None:
        mc = r.monte_carlo
        out["monte_carlo"] = dict(samples=mc.samples, failed=mc.failed,
                                  interval={u: tuple(v / truth[u] - 1 for v in mc.intervals[u]) for u in unknowns},
                                  linearised={u: r.intervals[u] for u in unknowns}, percentile=mc.intervals,
                                  log_sd={u: math.sqrt(r.log_covariance[j, j]) for j, u in enumerate(unknowns)})
    return out


def monte_carlo_index(points: list) -> int | None:
    """The table index of MONTE_CARLO_POINT among (index, point) pairs (None if its plate is not among them)."""
    near = [(abs(math.log(p["velocity_ratio"] / MONTE_CARLO_POINT["velocity_ratio"])), i) for i, p in points
            if p["source"] != "lambda_sweep"
            and math.isclose(p["plate_half_thickness"], MONTE_CARLO_POINT["plate_half_thickness"])]
    return min(near)[1] if near else None


def point_result(index: int, point: dict, model: str, monte_carlo: int) -> dict:
    """Every identification of one table point (`monte_carlo` > 0: with the Monte Carlo check of the identifications
    from the FEM values), the forward model's error at the true film and the case check."""
    case, derived = checked_case(point)
    fem = point["fem"]
    true_values = forward(case, model)
    noise = np.random.default_rng((NOISE_SEED, index)).standard_normal(2)
    runs = {kind: {name: attempt(case, measured(fem, quantities, eps), unknowns, model,
                                 monte_carlo if eps is None else 0)
                   for name, eps in (("clean", None), ("noisy", noise))}
            for kind, (unknowns, quantities) in KINDS.items()}
    return dict(index=index, label=point["label"], source=point["source"], lam=point["lam"], regime=point["regime"],
                h2=point["plate_half_thickness"], v0=point["impact_velocity"], fem=fem,
                depth_ratio=fem["max_depth"] / case.film_thickness, derived_deviation=derived, noise=noise.tolist(),
                model_error={q: true_values[q] / fem[q] - 1 for q in ("max_depth", "restitution")}, runs=runs)


def _point_task(task: tuple) -> dict:
    return point_result(*task)


def compute(model: str, preset: str, table: Path = TABLE, workers: int = 1) -> dict:
    """Every point's identifications (`workers` processes share the points; the Monte Carlo point starts first)."""
    data = json.loads(Path(table).read_text())
    points = [(i, p) for i, p in enumerate(data["points"]) if p in selected(data["points"], preset)]
    mc = monte_carlo_index(points)
    tasks = sorted(((i, p, model, MONTE_CARLO[preset] if i == mc else 0) for i, p in points), key=lambda t: -t[3])
    if workers > 1:
        from concurrent.futures import ProcessPoolExecutor
        with ProcessPoolExecutor(max_workers=workers) as pool:
            rows = list(pool.map(_point_task, tasks))
    else:
        rows = [_point_task(t) for t in tasks]
    return dict(rows=sorted(rows, key=lambda r: r["index"]), model=model, table=str(table),
                provenance=data.get("provenance", {}), preset=preset, total=len(data["points"]))


# --- claims ---------------------------------------------------------------------------------------------------

def decided(rows, kind: str, noise: str) -> list:
    return [r for r in rows if r["runs"][kind][noise]["refused"] is None]


def worst_error(rows, kind: str, noise: str, unknown: str = "film_thickness") -> float:
    vals = [abs(r["runs"][kind][noise]["error"][unknown]) for r in decided(rows, kind, noise)]
    return max(vals) if vals else float("nan")


def within_claim(summary: Summary, rows, kind: str, noise: str, where_text: str) -> bool | None:
    """'2h1 within TARGET over <where_text>' for one identification: holds when every point is decided and within."""
    ok = decided(rows, kind, noise)
    n_in = sum(abs(r["runs"][kind][noise]["error"]["film_thickness"]) <= TARGET for r in ok)
    unknowns = " and ".join(("2h1", "E1")[:len(KINDS[kind][0])])
    noise_text = ("the FEM values" if noise == "clean" else
                  f"the FEM values with noise (sd {100 * DEPTH_SD:g} % of d_m" + (f", {RESTITUTION_SD:g} on e)"
                                                                                   if "e" in kind else ")"))
    holds = (len(ok) == len(rows) and n_in == len(rows)) if rows else None
    target = f"{100 * TARGET:g} %"
    summary.claim(f"2h1 recovered within {target} from {kind} ({unknowns} unknown) over {where_text}, from {noise_text}",
                  "beyond the paper; Sec. 3.6", f"target: within {target}",
                  f"{n_in} of {len(rows)} points within {target}, {len(rows) - len(ok)} refused; max |2h1 error| "
                  f"{100 * worst_error(rows, kind, noise):.2f} % over the decided points",
                  verdict(holds, NOT_AVAILABLE))
    return holds


def coverage_claim(summary: Summary, rows) -> None:
    """The linearised LEVEL interval (d_m alone) against the truth: it carries the measurement sd and the forward
    model's measured error (analytic.identify, Eq. I3: from the validation set, whose points these are not)."""
    for noise in ("clean", "noisy"):
        ok = decided(rows, "d_m", noise)
        k = sum(r["runs"]["d_m"][noise]["inside"]["film_thickness"] for r in ok)
        level = f"{100 * LEVEL:g} %"
        summary.claim(f"The {level} interval of 2h1 from d_m alone ({'FEM values' if noise == 'clean' else 'with noise'}) "
                      f"holds the true 2h1 at >= {level} of the points", "beyond the paper; Sec. 3.6", f"target: {level}",
                      f"{k} of {len(ok)} decided points ({100 * k / max(len(ok), 1):.0f} %); the interval propagates "
                      "the measurement sd and the forward model's error measured on the validation set",
                      verdict(k >= LEVEL * len(ok) if ok else None, NOT_AVAILABLE))


def monte_carlo_claim(summary: Summary, rows) -> None:
    """The linearised interval against the Monte Carlo percentiles at MONTE_CARLO_POINT (within MC_AGREEMENT standard
    errors of the percentiles of N normal samples, sqrt(p(1-p)/N)/phi(z) sigma, p the interval's tail)."""
    from scipy.stats import norm
    p_tail = (1.0 - LEVEL) / 2.0
    agrees = f"agrees (within {MC_AGREEMENT:g} standard errors of the percentiles)"
    for kind in KINDS:
        row = next((r for r in rows if r["runs"][kind]["clean"].get("monte_carlo")), None)
        if row is None:
            summary.claim(f"Gauss' linearised {100 * LEVEL:g} % interval ({kind}) agrees with the Monte Carlo percentile interval",
                          "beyond the paper; Sec. 3.6", agrees,
                          "no Monte Carlo check (its point is refused or not among this preset's points)",
                          NOT_AVAILABLE)
            continue
        mc = row["runs"][kind]["clean"]["monte_carlo"]
        n = mc["samples"] - mc["failed"]
        worst = 0.0
        for u, (lo, hi) in mc["linearised"].items():
            se = math.sqrt(p_tail * (1.0 - p_tail) / n) / norm.pdf(norm.ppf(1.0 - p_tail)) * mc["log_sd"][u]
            mlo, mhi = mc["percentile"][u]
            worst = max(worst, abs(math.log(mlo / lo)) / se, abs(math.log(mhi / hi)) / se)
        summary.claim(f"Gauss' linearised {100 * LEVEL:g} % interval ({kind}) agrees with the Monte Carlo percentile interval",
                      "beyond the paper; Sec. 3.6", agrees,
                      f"{n} samples at {row['label']}: largest endpoint difference {worst:.2f} standard errors",
                      verdict(worst <= MC_AGREEMENT, NOT_AVAILABLE))


def claims(d: dict, summary: Summary) -> None:
    rows = d["rows"]
    grid = [r for r in rows if r["source"] != "lambda_sweep"]
    sweep = [r for r in rows if r["source"] == "lambda_sweep"]
    for noise in ("clean", "noisy"):
        within_claim(summary, grid, "d_m", noise, f"the (V0, h2) map ({len(grid)} FEM points)")
    within_claim(summary, sweep, "d_m", "clean", f"the lambda sweep ({len(sweep)} FEM points)")
    within_claim(summary, rows, "d_m, e", "clean", f"the map and the lambda sweep ({len(rows)} FEM points)")
    coverage_claim(summary, rows)
    monte_carlo_claim(summary, rows)
    summary.data.update({f"max_error_{kind}_{noise}": worst_error(rows, kind, noise) for kind in KINDS
                         for noise in ("clean", "noisy")})
    summary.data["model"] = d["model"]


# --- figure ---------------------------------------------------------------------------------------------------

def plot(d: dict, out: Path, caption: str) -> str:
    """(a) recovered/true 2h1 against lambda with the LEVEL interval bars, per identification; (b) the recovery error
    (d_m alone, FEM values) against its first-order cause, -(model d_m error)/(d ln d_m/d ln 2h1)."""
    rows = sorted(d["rows"], key=lambda r: r["lam"])
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.8))
    styles = {("d_m", "clean"): ("C0", "o", 0.97), ("d_m", "noisy"): ("C1", "s", 1.0),
              ("d_m, e", "clean"): ("C2", "^", 1.03)}
    for (kind, noise), (colour, marker, shift) in styles.items():
        ok = [r for r in rows if r["runs"][kind][noise]["refused"] is None]
        x = np.array([r["lam"] * shift for r in ok])
        y = np.array([1 + r["runs"][kind][noise]["error"]["film_thickness"] for r in ok])
        lo = np.array([1 + r["runs"][kind][noise]["interval"]["film_thickness"][0] for r in ok])
        hi = np.array([1 + r["runs"][kind][noise]["interval"]["film_thickness"][1] for r in ok])
        no = [r["lam"] * shift for r in rows if r["runs"][kind][noise]["refused"] is not None]
        ax[0].errorbar(x, y, yerr=[y - lo, hi - y], fmt=marker, color=colour, ms=4, capsize=2, lw=0.8,
                       label=f"{kind}, {'FEM values' if noise == 'clean' else 'with noise'}: {len(ok)} decided, "
                             f"{len(no)} refused (x)")
        ax[0].plot(no, [0.5] * len(no), "x", color=colour, ms=6)
    ax[0].axhspan(1 - TARGET, 1 + TARGET, color="0.85", zorder=0, label=f"within {100 * TARGET:g} % (the target)")
    ax[0].set(xscale="log", xlabel="lambda (Eq. 17)", ylabel="recovered 2h1 / true 2h1", ylim=(0.4, 2.0),
              title=f"2h1 from the FEM's d_m (and e), {100 * LEVEL:g} % intervals; x: refused")
    ax[0].legend(fontsize=7)
    ok = decided(rows, "d_m", "clean")
    pred = [-r["model_error"]["max_depth"] / r["runs"]["d_m"]["clean"]["sensitivities"][0][0] for r in ok]
    got = [r["runs"]["d_m"]["clean"]["error"]["film_thickness"] for r in ok]
    ax[1].plot(100 * np.array(pred), 100 * np.array(got), "o", color="C0", ms=4)
    lo, hi = 100 * min(pred + got + [-TARGET]), 100 * max(pred + got + [TARGET])
    ax[1].plot([lo, hi], [lo, hi], "k:", lw=0.8, label="y = x (first order)")
    ax[1].axhspan(-100 * TARGET, 100 * TARGET, color="0.85", zorder=0)
    ax[1].set(xlabel="-(model d_m error) / (d ln d_m / d ln 2h1) [%]", ylabel="2h1 recovered/true - 1 [%]",
              title="d_m alone (FEM values): the 2h1 error against its first-order cause")
    ax[1].legend(fontsize=7)
    return save(fig, out, "identify_recovery", wrap(caption, 170))


# --- report ---------------------------------------------------------------------------------------------------

def run_cell(run: dict, unknown: str = "film_thickness") -> str:
    if run["refused"] is not None:
        return "refused"
    lo, hi = run["interval"][unknown]
    star = "*" if run["warnings"] else ""
    return (f"{pct(run['error'][unknown], 1)} [{pct(lo, 1)}, {pct(hi, 1)}] "
            f"{'in' if run['inside'][unknown] else 'OUT'}{star}")


def table_rows(rows) -> list[tuple]:
    out = []
    for r in sorted(rows, key=lambda r: (r["source"] == "lambda_sweep", r["lam"])):
        dm = r["runs"]["d_m"]["clean"]
        s = dm["sensitivities"][0][0] if dm["refused"] is None else float("nan")
        both = r["runs"]["d_m, e"]
        out.append((r["source"], r["label"], f"{r['lam']:.3g}", r["regime"], f"{r['depth_ratio']:.3g}",
                    pct(r["model_error"]["max_depth"], 2), pct(r["model_error"]["restitution"], 2),
                    f"{s:.3g}", pct(-r["model_error"]["max_depth"] / s, 1) if np.isfinite(s) else "n/a",
                    run_cell(dm), run_cell(r["runs"]["d_m"]["noisy"]), run_cell(both["clean"]),
                    run_cell(both["clean"], "film_youngs_modulus"), run_cell(both["noisy"])))
    return out


HEAD = ["source", "point", "lambda", "regime", "FEM d_m/2h1", "model d_m error", "model e error",
        "s = d ln d_m/d ln 2h1", "-error/s", "2h1 from d_m", "2h1 from d_m, noisy", "2h1 from (d_m, e)",
        "E1 from (d_m, e)", "2h1 from (d_m, e), noisy"]


def refusal_lines(rows) -> list[str]:
    out = []
    for r in rows:
        for kind, runs in r["runs"].items():
            for noise, run in runs.items():
                if run["refused"] is not None:
                    out.append(f"- {r['label']} ({r['source']}), {kind}, {noise}: {run['refused']}")
    return out or ["- none"]


def monte_carlo_lines(rows) -> list[str]:
    out = []
    for r in rows:
        for kind, runs in r["runs"].items():
            mc = runs["clean"].get("monte_carlo")
            if mc:
                for u, (lo, hi) in mc["interval"].items():
                    llo, lhi = runs["clean"]["interval"][u]
                    out.append((r["label"], kind, u, f"{mc['samples'] - mc['failed']} of {mc['samples']}",
                                f"[{pct(llo)}, {pct(lhi)}]", f"[{pct(lo)}, {pct(hi)}]"))
    return [md_table(out, ["point", "data", "unknown", "samples", "linearised (Eq. I2)", "Monte Carlo percentiles"])
            ] if out else ["(no Monte Carlo check: its point is not among this preset's points)"]


def method_lines(d: dict) -> list[str]:
    """How the identification and the synthetic measurements were made (one identification's method text)."""
    example = next((r["runs"][k]["clean"]["method"] for r in d["rows"] for k in KINDS
                    if r["runs"][k]["clean"]["refused"] is None and len(KINDS[k][0]) == 2), None)
    prov = d["provenance"]
    return [f"Forward model: **{d['model']}** ({FORWARD_MODELS[d['model']].text}). Measurements: the FEM d_m "
            f"(sphere minus plate mid-plane deflection) and e of `{d['table']}` ({len(d['rows'])} of its {d['total']} "
            f"points; FEM {prov.get('fem_settings', 'settings not recorded')}; table revision "
            f"{prov.get('code_revision', 'unknown')}), each case rebuilt by model_errors.map_case / "
            "lambda_sweep.sweep_case and checked against the table's descriptors (the physical ones exactly; the "
            f"largest deviation of the derived lambda, V0/V_cr: {max(r['derived_deviation'] for r in d['rows']):.2g}).",
            "",
            f"Uncertainties: sd = {100 * DEPTH_SD:g} % of d_m, {RESTITUTION_SD:g} on e; the noisy measurements add "
            f"sd x N(0, 1) draws (numpy default_rng((NOISE_SEED = {NOISE_SEED}, point index))). Starting values: the "
            "geometric centre of the forward model's valid range. Refusals (analytic.identify.Undecidable): the "
            f"interval's half-width above {100 * MAX_RELATIVE_HALF_WIDTH:g} % of the estimate, a relative sensitivity "
            f"matrix with condition number above {MAX_CONDITION:g}, a chi-square test that fails, fewer data than "
            "unknowns. `*`: the forward model is extrapolated at the estimate (d_m/(2h1) outside its law's range) or "
            "the interval reaches beyond the valid range.", "",
            f"Method (one identification of 2h1 and E1): {example or 'no identification of two unknowns was decided'}."]


def report(d: dict, summary: Summary, caption: str) -> Report:
    """report.md of the study (its claims added to `summary` first)."""
    claims(d, summary)
    rows = d["rows"]
    ok = decided(rows, "d_m", "clean")
    ratio = [r["runs"]["d_m"]["clean"]["error"]["film_thickness"] /
             (-r["model_error"]["max_depth"] / r["runs"]["d_m"]["clean"]["sensitivities"][0][0]) for r in ok]
    summary.statements.append(
        f"The recovery error of 2h1 from d_m alone is the forward model's d_m error over the sensitivity s = d ln d_m/"
        f"d ln 2h1 (between {min(r['runs']['d_m']['clean']['sensitivities'][0][0] for r in ok):.3g} and "
        f"{max(r['runs']['d_m']['clean']['sensitivities'][0][0] for r in ok):.3g} here): recovered error / (-error/s) "
        f"has the median {np.median(ratio):.3g} over {len(ok)} points; {100 * TARGET:g} % in 2h1 needs the model's d_m "
        f"within {100 * TARGET:g} % x s." if ok else "No identification from d_m alone was decided.")
    return Report(
        f"The film from a measured impact: 2h1 (and E1) identified from the dynamic FEM's d_m (and e) -- "
        f"{summary.preset} preset, {d['model']} model", (
            summary.claims_section(["", summary.statements[-1], ""]),
            Section("Method", method_lines(d) + [""]),
            Section("Every point", [caption, "",
               f"Each cell: recovered/true - 1 [{100 * LEVEL:g} % interval, relative to the truth], whether the truth "
               "lies inside. "
               "`model d_m error`, `model e error`: the forward model at the TRUE film against the FEM "
               "(model/FEM - 1); "
               "`-error/s`: the 2h1 error they cause to first order.", "",
               md_table(table_rows(rows), HEAD), ""]),
            Section("Refusals", refusal_lines(rows) + [""]),
            Section("The linearised interval against Monte Carlo", monte_carlo_lines(rows) + [""])))


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)
    ap.add_argument("--model", choices=tuple(FORWARD_MODELS), default="unified",
                    help="the forward model (analytic.forward.FORWARD_MODELS; default unified); another than unified "
                         "writes to results/identify-<model>[-<preset>]")
    ap.add_argument("--table", type=Path, default=TABLE,
                    help="the table of FEM runs with known films (default: the committed "
                         "analytic/data/model_errors.json)")


def run(args, ap) -> int:
    """The study with parsed options (add_arguments); `ap`, its parser, is not needed. No FEM run: --workers
    processes share the points."""
    if args.out is None and args.model != "unified":
        from coatimpact.verification.studies.common import out_folder
        args.out = out_folder(f"{NAME}-{args.model}", "quick" if args.quick else args.preset)
    args = prepared(args, NAME)
    summary = Summary(NAME, "The film from a measured impact (identify)", f"coatimpact study {NAME}", args.preset,
                      args.out)
    d = compute(args.model, args.preset, args.table, max(1, args.workers))
    caption = (f"2h1 identified by the {d['model']} model from the dynamic FEM's d_m (E1 known) and from (d_m, e) "
               f"(E1 unknown too), {len(d['rows'])} FEM runs with a known film (the (V0, h2) map and the lambda "
               f"sweep of model_errors), sd {100 * DEPTH_SD:g} % of d_m and {RESTITUTION_SD:g} on e, with and without "
               f"that noise; bars: Gauss' linearised {100 * LEVEL:g} % interval")
    summary.figure(plot(d, args.out, caption), caption)
    summary.settings = f"analytic (no FEM run): {d['model']} forward model, FEM values of {d['table']}"
    lines = report(d, summary, caption)
    (args.out / "identify.json").write_text(json.dumps(dict(model=d["model"], table=d["table"], preset=d["preset"],
                                                            rows=d["rows"]), indent=1, default=float) + "\n")
    return summary.write(lines)


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study identify`."""
    return job_main(sys.modules[__name__], argv)

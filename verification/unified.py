"""Report: one contact law from shallow to deep, and the unified impact model against the FEM of Fig. 12.

    coatimpact unified --out results/unified [--quick] [--workers 1]

Runs (or resumes) the static FEM sweeps of calibration/unified_fit.py and fits the law (Eqs. U1-U3 of
analytic.unified) from them, runs a few static checks (mesh convergence and penalty at the Fig. 12 case, the
Fig. 12 plate against the calibration's), takes the dynamic FEM delta_m(V0) sweep of Fig. 12 from
verification/studies/fig12.py (its points and run store: the runs are shared with that study) and
writes <out>/report.md with:

- the law's form, coefficients, COD and maximum error against the FEM over the grid and on cases not fitted;
- the resolution (elements across the contact radius at the smallest depth of every window) and the convergence;
- the limits (Hertz as delta -> 0, Eq. 2 with our gamma at delta/(2h1) = 0.4);
- figures F/F_Hertz and F/F_Conway against delta/(2h1) (FEM dots, the law), and the d_m error of the deep (Eq. 15),
  shallow (Eq. 10) and unified (Eq. 4 with U1) models against the FEM on one plot, with the verdict on the target
  "the unified model is within 3 % of the FEM over the whole range while deep and shallow each exceed 10 %
  somewhere", computed from the numbers.

Every number in the report is computed by the invocation that writes it. `--quick`: the coarse preset (the fit's
quick grid, the coarse Fig. 12 preset; for tests).

The job is this module (its options, folders, captions and summary); the checks and comparisons against the FEM are
verification.unified_compare, the figures verification.unified_figures and the report's text
verification.unified_report.
"""
from __future__ import annotations

import argparse
import sys
import json
import time
from pathlib import Path

import numpy as np

from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report
from coatimpact.runs.summary import NOT_AVAILABLE, verdict
from coatimpact.calibration import unified_fit as UF
from coatimpact.meshing.sizing import FILM_CELLS, WINDOW_LEVELS, preset_name
from coatimpact.verification.studies.common import Summary, convergence_rows, out_folder
from coatimpact.runs.text import wrap
from coatimpact.verification.unified_compare import (OTHERS_EXCEED, UNIFIED_TOL, committed_gamma_check,
                                                     convergence_table, impact, limits, monotonicity, percent,
                                                     plate_rows, resolution_rows, run_checks, shallow_overlap,
                                                     target_verdict)
from coatimpact.verification.unified_figures import impact_figure, law_figures
from coatimpact.verification.unified_report import (closing_sections, fit_section, impact_section, law_sections,
                                                    limit_claims, report_title, resolution_sections)

NAME = "unified"


def add_arguments(ap) -> None:
    """The options of the job (`coatimpact unified`)."""
    ap.add_argument("--out", default=None, help="output folder (default results/unified, --quick: results/unified-quick)")
    ap.add_argument("--quick", action="store_true", help="coarse preset (tests)")
    ap.add_argument("--workers", type=int, default=1, help="FEM processes (default 1)")
    ap.add_argument("--fig12-preset", default=None, help="preset of the Fig. 12 sweep (default: default; --quick: coarse)")
    ap.add_argument("--fig12-out", default=None, help="the Fig. 12 study's folder whose runs/ are used (default "
                                                      "results/fig12[-<preset>])")
    ap.add_argument("--small-only", action="store_true", help="no finite-strain law")


def _folders(args) -> tuple[Path, str, Path]:
    """The job's folder, the Fig. 12 sweep's preset and its folder (whose runs/ are used), both created."""
    quick = args.quick
    out = Path(args.out or ("results/unified-quick" if quick else "results/unified"))
    out.mkdir(parents=True, exist_ok=True)
    f12_preset = args.fig12_preset or ("coarse" if quick else "default")
    f12_out = Path(args.fig12_out) if args.fig12_out else out_folder("fig12", f12_preset)
    f12_out.mkdir(parents=True, exist_ok=True)
    return out, f12_preset, f12_out


def _static_caption(small: list[dict], quick: bool, res_rows: list, a_over_h_min: float, conv_note: str) -> str:
    """The static FEM of the law: its depth windows, load steps, contact element and penalty, the elements across
    the contact and the convergence (`convergence_table`'s note)."""
    pen = UF.window_settings(small[0]["case"], max(UF.WINDOWS[quick]), quick, "small", "paraboloid").penalty_factor
    window_level = WINDOW_LEVELS[preset_name(quick)]
    return (f"static FEM (fem.static), depth windows delta_max/(2h1) = {', '.join(f'{w:g}' for w in UF.WINDOWS[quick])}, "
            f"{window_level.load_steps} uniform load steps each; contact element h = min(a_max/"
            f"{window_level.cells_across}, 2h1/{FILM_CELLS}) per window ({min(r[1].split(' to ')[0] for r in res_rows)} to "
            f"{max(r[1].split(' to ')[1] for r in res_rows)} x 2h1), penalty {pen:g} E1'/h; at least "
            f"{a_over_h_min:.1f} elements across a at the first step of every window; {conv_note}")


def _fig12_convergence(d: dict) -> tuple[list, str]:
    """The convergence rows of the Fig. 12 FEM at its lowest V0 and the note on them for the caption."""
    conv = [d["runs"][p] for p in d["conv_points"]]
    conv12, worst12 = convergence_rows(f"V0 = {d['rows'][0]['v0']:.4g}", conv, (
        ("max_depth_plate", "d_m [m]"), ("contact_duration", "t_t [s]")), d["levels"])
    conv12_note = (f"convergence at the lowest V0 (h and dt refined by 2 twice): last change of d_m and t_t "
                   f"{100 * worst12:.2f} % or less" if len(d["levels"]) >= 2 and np.isfinite(worst12) else
                   "one resolution only at this preset (no convergence evidence)")
    return conv12, conv12_note


def _impact_caption(d: dict, rows: list[dict], f12_preset: str, conv12_note: str) -> str:
    """The Fig. 12 case and its dynamic FEM (velocities, mesh, time step, penalty, outer radius, convergence) and
    the four impact models."""
    from coatimpact.verification.studies.fig12 import OUTER_FACTOR, SPAN
    s_low, c = d["points"][0].settings, d["points"][0].case
    hs = [r["h"] for r in rows]
    return (f"Fig. 12 case (E1 = {c.film_youngs_modulus / 1e9:g} GPa, E2 = {c.plate_youngs_modulus / 1e9:g} GPa, "
            f"2h1 = {c.film_thickness * 1e3:g} mm, h2 = {c.h2 * 1e3:g} mm, R = {c.sphere_radius * 1e3:g} mm), dynamic "
            f"FEM at {len(rows)} velocities from V_cr/{SPAN:g} to {SPAN:g} V_cr (verification/studies/fig12.py, preset "
            f"{f12_preset}): "
            f"h = {min(hs) * 1e3:.4f} to {max(hs) * 1e3:.4f} mm, dt = t_t/{d['main'][1]}, nodal penalty "
            f"{s_low.penalty_factor:g} E1'/h, outer radius {OUTER_FACTOR} r_R; {conv12_note}. Models: ODEs of "
            "Eqs. 15 and 10, and the small-strain unified law on the FEM-tabulated plate (unified) and in Zener's Eq. 4 "
            "(unified-zener)" if rows else "FEM runs failed")


def _summary_data(rows: list[dict], fit: dict) -> dict:
    """The numbers of the job other jobs read: the worst d_m error of each impact model, the law's COD and error."""
    return dict(unified_max_error=max((abs(r["err_unified"]) for r in rows), default=None),
                deep_max_error=max((abs(r["err_deep_ode"]) for r in rows), default=None),
                shallow_max_error=max((abs(r["err_shallow_ode"]) for r in rows), default=None),
                law_cod=fit["statistics_fit"]["cod_phi"], law_max_error=fit["statistics_fit"]["max_abs_rel"])


def main(argv=None) -> int:
    """The job on a parser of its own (tests); the command line is `coatimpact unified`."""
    return job_main(sys.modules[__name__], argv)


def run(args, ap) -> int:
    """The job: the law's static sweeps and fit (calibration.unified_fit), its checks, the Fig. 12 impacts, the
    report and its summary; the exit code of Summary.write. `ap`, its parser, is not needed."""
    quick = args.quick
    out, f12_preset, f12_out = _folders(args)
    t0 = time.perf_counter()
    summary = Summary(NAME, "One contact law, one impact model", "coatimpact unified",
                      "coarse" if quick else "default", out)

    fit_args = argparse.Namespace(out=str(out), quick=quick, workers=args.workers, small_only=args.small_only)
    sweeps, fitted, data = UF.run_fit(fit_args)
    t_fit = time.perf_counter() - t0
    cpts, cres = run_checks(quick, out, args.workers)
    t_checks = time.perf_counter() - t0 - t_fit
    curves = {k: UF.own(v) for k, v in fitted["curves"].items()}     # the FEM points of each film model only
    small = curves["small/paraboloid"]
    overlap = shallow_overlap(curves)
    fit = data["settings"]["small/paraboloid"]
    conv_rows, conv_note = convergence_table(cpts, cres, quick)
    res_rows, a_over_h_min = resolution_rows(small, quick)
    lim = limits(data, small)
    gcheck = committed_gamma_check(data)
    pl_rows, _ = plate_rows(cpts, cres, quick)
    mono = monotonicity(data, curves)
    static_caption = _static_caption(small, quick, res_rows, a_over_h_min, conv_note)
    law_figures(out, curves, data, static_caption, summary)

    d = impact(f12_preset, f12_out, args.workers, data)
    t_impact = time.perf_counter() - t0 - t_fit - t_checks
    rows = d["impact_rows"]
    conv12, conv12_note = _fig12_convergence(d)
    impact_caption = _impact_caption(d, rows, f12_preset, conv12_note)
    f_i = impact_figure(out, rows, d["vcr"], wrap(impact_caption, 170)) if rows else None
    if f_i:
        summary.figure(f_i, "d_m of the deep, shallow, unified and unified-zener impact models against the FEM of Fig. 12 (error on one "
                            "plot); " + impact_caption)
    vtext, vok = target_verdict(rows, len(rows) == len(d["rows"]))
    from coatimpact.verification.studies.fig12 import SPAN
    summary.claim(f"The unified model is within {percent(UNIFIED_TOL)} of the FEM d_m over V_cr/{SPAN:g} ... {SPAN:g} "
                  f"V_cr, while the deep and the shallow model each exceed {percent(OTHERS_EXCEED)} somewhere",
                  "beyond the paper; Fig. 12, Sec. 3.5", "target", vtext, verdict(vok, NOT_AVAILABLE))
    limit_claims(summary, lim, gcheck)
    doc = Report(report_title(quick), (
        *law_sections(quick, summary, data, mono), fit_section(data, curves, overlap, gcheck),
        *resolution_sections(quick, res_rows, a_over_h_min, conv_rows, lim["hertz"]),
        impact_section(d, rows, impact_caption, vtext, vok, pl_rows, conv12),
        *closing_sections(t0, (t_fit, t_checks, t_impact), fitted, cres, d, data)))
    summary.failures = [f for _, (p, o) in sweeps.items() for f in getattr(o, "failures", [])] \
        + list(getattr(cres, "failures", [])) + list(d["runs"].failures)
    summary.settings = static_caption + "; " + impact_caption
    summary.data.update(_summary_data(rows, fit))
    (out / "impact_rows.json").write_text(json.dumps([{k: v for k, v in r.items() if k != "run"} for r in rows],
                                                     indent=1, default=str) + "\n")
    return summary.write(doc)

"""`make calibrate-gamma`: static FEM sweeps, refit of gamma1 (Eq. 63) and gamma2 (Eq. 64),
Fig. 2, Fig. A3, the sensitivity table and a markdown report (Appendix A1, A2).

`--quick` runs a coarse version (3 x 3 gamma1 grid, coarse mesh) in about a minute. The new coefficients are
written to `<out>/gamma_coefficients.json`; they replace the committed package data
(analytic/data/gamma_coefficients.json) only with `--promote` (full runs only). The exit code is non-zero when
any FEM case failed (the report and the figures are still written from the cases that succeeded).

This module is the job: its options, the run (the points and sweeps of calibration.points, the fits of
calibration.sweep_fits, the sections of calibration.report) and the files it writes: the report, the coefficient
file, the baseline mesh and the figures, Figs. 2 and A3 drawn by their one function each (`figure2`, `figureA3`,
the ones verification.figures.FIGURES names).
"""
from __future__ import annotations

import json
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from coatimpact.analytic.contact import PAPER_G, conway_force, gamma1, gamma1_formula, gamma2_formula, hertz_force
from coatimpact.calibration.cases import DEPTH_RATIO, FIG2_PAIRS, PLATE_DEPTH_FACTOR, static_case
from coatimpact.calibration.points import COMMITTED, SETTINGS_FULL_ONLY, base_settings, grid_size, run_sweeps
from coatimpact.calibration.report import (calibration_claims, calibration_findings, convergence_at_18_9,
                                           committed_strain_text, depth_definition_section, fig2_curves,
                                           figure_caption, gamma1_sections, gamma2_section, heading_section,
                                           paper_verdict, report_title, reproducing_settings, residual_sections,
                                           sensitivity_rows, setting_section, verdict_sections, write_job_summary)
from coatimpact.calibration.sweep_fits import (COMMITTED_FILE, coefficient_record, fit_gamma1_sweeps,
                                               fit_gamma2_sweep, mesh_error, uncertainty)
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section, render
from coatimpact.runs.summary import write_findings
from coatimpact.runs.sweep import SweepError
from coatimpact.runs.text import describe_static


def add_arguments(ap) -> None:
    """The options of this job (`python -m` and `coatimpact <job>` share them)."""
    ap.add_argument("--out", default="results/calibration")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--workers", type=int, default=None, help="parallel cases (default: 2 locally, all worker ranks under MPI)")
    ap.add_argument("--skip-extra-settings", action="store_true",
                    help="full run without the extra gamma1 sweeps " + ", ".join("/".join(k) for k in SETTINGS_FULL_ONLY)
                         + " (compared in the report only; the coefficients are the same)")
    ap.add_argument("--skip-setting-sweep", action="store_true",
                    help="full run without the film model x plate thickness sweep (the three gamma1 sweeps, "
                         "gamma2 and the sensitivity only: the run bench/bench_jobs.py times against its 6-min "
                         "target)")
    ap.add_argument("--promote", action="store_true",
                    help=f"replace the committed coefficients ({COMMITTED_FILE}) with this run's (full runs only)")


def main(argv=None) -> int:
    """The job on a parser of its own (tests); the command line is `coatimpact calibrate`."""
    return job_main(sys.modules[__name__], argv)


def run(args, ap) -> int:
    """Run the job with parsed options; `ap` (its parser) reports option conflicts."""
    if args.promote and args.quick:
        ap.error("--promote needs a full run (the quick preset is too coarse to be committed)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()

    sweeps = run_sweeps(args.quick, out, args.workers, args.skip_extra_settings, args.skip_setting_sweep)
    try:
        for pts, outcome in sweeps.values():
            outcome.raise_if_all_failed()
        fits = fit_gamma1_sweeps(sweeps, args.quick)
        g2_data, fit2 = fit_gamma2_sweep(sweeps)
    except (SweepError, RuntimeError) as exc:
        print(f"calibrate-gamma: {exc}", file=sys.stderr)
        for line in failure_lines(sweeps):
            print(line, file=sys.stderr)
        return 1
    coeffs = coefficient_record(args.quick, fits, g2_data, fit2, sweeps)
    coef_path = out / f"gamma_coefficients{'_quick' if args.quick else ''}.json"
    coef_path.write_text(json.dumps(coeffs, indent=2, default=str) + "\n")
    failures = failure_lines(sweeps)
    doc = report(args.quick, out, sweeps, fits, g2_data, fit2, coef_path, time.perf_counter() - t0)
    if failures:
        doc = doc.placed([Section(FAILED, failures + [""], heading="bold")], first=True)
    report_name = f"report{'_quick' if args.quick else ''}.md"
    (out / report_name).write_text(render(doc).removesuffix("\n"))    # ends with its last section's blank line
    write_job_summary(args.quick, out, calibration_claims(fits[COMMITTED].get("trend"), reproducing_settings(fits),
                                                          fit2["cod"], report_name), failures)
    if not args.quick:
        write_findings(out, "gamma recalibration (results/calibration/report.md)", "make calibrate-gamma",
                       calibration_findings(fits, fit2, sweeps))
    print("\n".join(doc.markdown_lines()[:40]))
    print(f"wrote {out}/fig2.png, figA3.png, report, {coef_path}")
    if failures:
        print(f"calibrate-gamma: {len(failures)} FEM case(s) failed:\n" + "\n".join(failures), file=sys.stderr)
        if args.promote:
            print("calibrate-gamma: not promoting coefficients from an incomplete run", file=sys.stderr)
        return 1
    if args.promote:
        if "+dirty" in coeffs["provenance"]["code_revision"]:
            print("calibrate-gamma: refusing to promote coefficients computed from a modified tree "
                  f"({coeffs['provenance']['code_revision']}); commit first", file=sys.stderr)
            return 1
        shutil.copyfile(coef_path, COMMITTED_FILE)
        print(f"promoted {coef_path} -> {COMMITTED_FILE}")
    return 0


#: The name of the section of the failed FEM cases (placed first, after the title).
FAILED = "FEM cases that failed (the fits use the others)"


def failure_lines(sweeps: dict) -> list[str]:
    """One markdown item per failed FEM case of the sweeps."""
    out = []
    for (pts, res) in sweeps.values():
        out += [f"- {label}: {reason}" for label, reason in getattr(res, "failures", [])]
    return out


def figure2(out, curves, fit_G, caption=""):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(9, 7))
    for ax, (r_ratio, m_ratio), tag in zip(axes.flat, FIG2_PAIRS, "abcd"):
        case = static_case(m_ratio, r_ratio)
        for (kin, gap), res in curves[(r_ratio, m_ratio)].items():
            if res is None:
                continue
            ax.plot(res.depth / case.film_thickness, res.force_contact, "o-", ms=3, label=f"FEM {kin}/{gap}")
        d = np.linspace(0, DEPTH_RATIO * case.film_thickness, 100)
        ax.plot(d / case.film_thickness, gamma1(m_ratio, r_ratio) * conway_force(case, d), "k--",
                label=f"Eq. (2), paper gamma = {gamma1(m_ratio, r_ratio):.3f}")
        g_ours = float(gamma1_formula(min(m_ratio, 100), min(r_ratio, 100), fit_G))
        ax.plot(d / case.film_thickness, g_ours * conway_force(case, d), "r-.", label=f"Eq. (2), our gamma = {g_ours:.3f}")
        ax.plot(d / case.film_thickness, hertz_force(case, d), "g:", label="Hertz")
        ax.set(xlabel=r"$\delta/(2h_1)$", ylabel="F [N]", title=f"({tag}) R/2h1 = {r_ratio}, E2/E1 = {m_ratio}")
        ax.legend(fontsize=6)
    fig.suptitle(caption, fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "fig2.png", dpi=130)
    plt.close(fig)


def figureA3(out, g1_data, G, g2_data, g, caption=""):
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(12, 4.8))
    ax = fig.add_subplot(1, 2, 1)
    x, y, z = (np.array(v) for v in zip(*g1_data))
    yy = np.geomspace(2, 100, 60)
    for m in np.unique(x):
        sel = x == m
        ln = ax.plot(y[sel], z[sel], "o", ms=4, label=f"E2/E1 = {m:.3g}")
        ax.plot(yy, gamma1_formula(m, yy, G), "-", color=ln[0].get_color(), lw=1)
        ax.plot(yy, gamma1_formula(m, yy, PAPER_G), "--", color=ln[0].get_color(), lw=0.8)
    ax.set_xscale("log")
    ax.set(xlabel="R/(2h1)", ylabel="gamma1", title="(a) gamma1: FEM (dots), our Eq. 63 fit (solid), paper's (dashed)")
    ax.legend(fontsize=6)
    ax2 = fig.add_subplot(1, 2, 2)
    n1, n2, v = (np.array(w) for w in zip(*g2_data))
    for nu2 in np.unique(n2):
        m = n2 == nu2
        ax2.plot(n1[m], v[m], "o", label=f"FEM nu2 = {nu2}")
        nn = np.linspace(0, 0.49, 100)
        ax2.plot(nn, gamma2_formula(nn, nu2, g), "-", color=ax2.lines[-1].get_color())
    ax2.set(xlabel="nu1", ylabel="gamma2", title="(b) gamma2 at (18, 9): FEM and Eq. (64) refit")
    ax2.legend(fontsize=7)
    fig.suptitle(caption, fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "figA3.png", dpi=130)
    plt.close(fig)


def draw_figures(out: Path, quick: bool, curves: dict, chosen: dict, g2_data, fit2: dict, caption: str) -> str:
    """Figs. 2 and A3 and the gamma1 contour of the committed fit (`chosen`); returns the contour's text."""
    figure2(out, curves, chosen["G"], caption)
    figureA3(out, chosen["data"], chosen["G"], g2_data, fit2["g"], caption + f"; setting {'/'.join(COMMITTED)}")
    from coatimpact.calibration.figures import gamma1_contour
    _, contour_text = gamma1_contour(
        out / "gamma1_contour.png", chosen["G"], [d[:2] for d in chosen["data"]],
        f"Our gamma1: Eq. (63) refitted to the static FEM sweep {describe_static(base_settings(quick, *COMMITTED))}, "
        f"plate {PLATE_DEPTH_FACTOR:g} a_max, delta/(2h1) = {DEPTH_RATIO}, {chosen['points']} points (marked); the "
        f"paper's: G of App. A2. " + caption)
    return contour_text


def baseline_mesh(out: Path, pts_s) -> dict:
    """The baseline mesh at (18, 9), the first sensitivity point's, written to mesh_18_9.xdmf; returns its quality
    summary."""
    from coatimpact.meshing.coated_plate import create_mesh, quality_summary, write_xdmf
    c0, grid = pts_s[0].case, pts_s[0].discretisation
    md = create_mesh(c0.film_thickness, c0.plate_thickness, grid.outer_radius, grid.mesh)
    write_xdmf(md, out / "mesh_18_9.xdmf")
    return quality_summary(md.mesh)


def report(quick, out, sweeps, fits, g2_data, fit2, coef_path, wall_time) -> Report:
    """Figures 2 and A3 and the report (coatimpact.runs.report.Report); every statement is computed from the runs."""
    n_grid = grid_size(quick)
    chosen = fits[COMMITTED]
    unc = uncertainty(chosen, mesh_error(sweeps))
    pts_s, res_s = sweeps[("sensitivity",)]
    runs_s = res_s.runs()                       # the typed runs, in point order
    base = base_settings(quick)
    base_g = runs_s[0].gamma_final if runs_s[0] is not None else float("nan")
    curves = fig2_curves(sweeps, n_grid)
    mesh_q = baseline_mesh(out, pts_s)
    triple, conv, pen_change = convergence_at_18_9(pts_s, res_s, base_g)
    caption = figure_caption(base, conv, pen_change)
    contour_text = draw_figures(out, quick, curves, chosen, g2_data, fit2, caption)
    sens_rows = sensitivity_rows(pts_s, runs_s, base_g)
    verdict = paper_verdict(fits, chosen, pts_s, res_s)
    strain_text = committed_strain_text(pts_s, res_s)
    closest = min(fits, key=lambda k: abs(np.log(fits[k]["paper_fit_mean_ratio"])))
    return Report(report_title(quick), (
        heading_section(quick, base, wall_time, sweeps, mesh_q, triple, conv),
        *gamma1_sections(fits, chosen, unc, contour_text), gamma2_section(fit2, g2_data),
        *verdict_sections(sens_rows, verdict, closest, strain_text, coef_path), depth_definition_section(sweeps),
        setting_section(sweeps, chosen["paper_own_rms"])[0], *residual_sections(fits)))

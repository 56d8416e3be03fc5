"""report.md of `make verify-fig4`: its verdict, the cases, the FEM settings and tables, Fig. 9, the checks.

`report` builds the report (a coatimpact.runs.report.Report of named sections; verification.fig4 places the
chain, the side-by-side comparison and the fields before its CASES and OUTPUTS sections by name) from one run of
the job (Fig4Run: its options, points, stored runs, theory and resolutions) and the tables of verification.fig4_compare: the verdict (the FEM against the theory, Eq. 15), the
cases (Table A2, gamma by Eq. 63), the FEM settings and the fine mesh, the tables per method, of the HAM claims
(Sec. 3.1), of the convergence and of the depth definitions, the re-contact, the plate deflection away from the
centre against Eqs. (50) and (48) (Fig. 9), the outer-radius check, the paper's friction on one impact
(`friction_section`) and the film on a rigid base (lambda -> 0).
"""
from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coatimpact.analytic.contact import contact_gamma
from coatimpact.analytic.plate import time_scale
from coatimpact.fem.dynamic import DynamicSettings
from coatimpact.meshing.sizing import REFINEMENT, impact_mesh_settings
from coatimpact.runs.report import Report, Section
from coatimpact.runs.sweep import SweepOutcome
from coatimpact.runs.text import describe_impact, md_table, rel_percent
from coatimpact.verification.fig4_cases import FIG4_LAMBDAS, FIG9_LAMBDA, FRICTION, PROBE_RADII, Fig4Points
from coatimpact.verification.fig4_compare import DEPTHS, fem_theory_lines
from coatimpact.verification.studies.common import convergence_table, recontact_text, run_provenance, size_header


@dataclass(frozen=True)
class Fig4Run:
    """What the report of one run of the job is made from: the parsed options, the start time (time.perf_counter),
    the output folder, the points, their stored runs, the theory per lambda (`theory`) and the resolutions
    (h, n: dt = t_t/n), coarse to fine."""
    args: argparse.Namespace
    t0: float
    out: Path
    P: Fig4Points
    results: SweepOutcome
    th: dict
    res_pair: tuple


def fine_mesh_quality(out: Path, cases: dict, res_pair) -> tuple[dict, float]:
    """The mesh of the lambda = 0.6 case at the finest resolution, written to mesh_lambda0.6.xdmf: its quality
    summary and its outer radius."""
    from coatimpact.meshing.coated_plate import create_mesh, quality_summary, write_xdmf
    ms06, outer06, _ = impact_mesh_settings(cases[0.6], DynamicSettings(contact_size=res_pair[-1][0]))
    md = create_mesh(cases[0.6].film_thickness, cases[0.6].plate_thickness, outer06, ms06)
    write_xdmf(md, out / "mesh_lambda0.6.xdmf")
    return quality_summary(md.mesh), outer06


#: The sections other modules place sections before (verification.fig4: the chain, the side-by-side, the fields).
CASES, OUTPUTS = "Cases", "Outputs"


def _verdict_section(args, fem_scalars: dict, conv_changes: list, verdict: list, dm_errs: list) -> Section:
    """The verdict: the FEM against the theory per quantity (`verdict`), the range of its d_m error and the peak
    film strains."""
    return Section("Verdict", [
            "The FEM (finest resolution; its largest change from the middle resolution is "
            + (f"{100 * max(conv_changes):.2f} %" if conv_changes else "not available")
            + ", see below) against the paper's theory:", ""] + verdict + [
            "", f"The maximum depth of the FEM differs from the theory by {min(dm_errs, default=float('nan')):+.1f} to "
            f"{max(dm_errs, default=float('nan')):+.1f} %. Peak film strains in these runs: "
            + ", ".join(f"{100 * sf.max_film_strain:.0f} % (lambda = {lam})" for lam, sf in fem_scalars.items())
            + f" ({args.kinematics} kinematics). The static FEM of `make calibrate-gamma` measures how much the "
            "contact law's gamma depends on the film's large-strain model at such strains.", ""])


def _cases_section(cases: dict, notes: dict) -> Section:
    """The Fig. 4 cases: how each was made (Table A2), its gamma and T."""
    return Section(CASES, [f"- lambda = {lam}: {notes[lam]}; gamma = {contact_gamma(cases[lam]):.4f} "
                                f"(Eq. 63 at ({cases[lam].modulus_ratio:g}, {cases[lam].radius_ratio:g})), T = "
                                f"{time_scale(cases[lam]) * 1e6:.4f} us" for lam in FIG4_LAMBDAS] + [""])


def _method_sections(job: Fig4Run, mq: dict, outer06: float, tables: dict) -> list[Section]:
    """The FEM settings and fine mesh, the tables per method, of the HAM claims, of the convergence and of the depth
    definitions, and the re-contact."""
    points, results, res_pair, t0 = job.P.points, job.results, job.res_pair, job.t0
    settings_model = points[0].settings
    table_rows, conv_rows, ham_rows, depth_rows = (tables[k] for k in ("table_rows", "conv_rows", "ham_rows",
                                                                        "depth_rows"))
    return [Section("FEM settings", [
            f"dolfinx, axisymmetric, {describe_impact(settings_model)} (theory t_t), film bonded to the plate, plate bottom "
            f"free, outer edge fixed, frictionless contact (one run with friction: see Friction below). Resolutions: "
            + "; ".join(f"h = {h_ * 1e3:g} mm with dt = t_t/{n_}" for h_, n_ in res_pair)
            + f" (t_t of Eq. 36; penalty k = {settings_model.penalty_factor:g} E1'/h follows h). "
            f"Scalars (d_m, t_t, t_c, e, I_t) are read at the first separation. Wall time "
            f"{time.perf_counter() - t0:.0f} s.", "", run_provenance(points, results), "",
            f"Fine mesh at lambda = 0.6 (`mesh_lambda0.6.xdmf`, opens in ParaView): {mq['cells']} triangles, edges "
            f"{mq['min_edge'] * 1e3:.4f}-{mq['max_edge'] * 1e3:.3f} mm, worst aspect {mq['worst_aspect']:.2f}, "
            f"outer radius {outer06 * 1e3:.1f} mm.", ""]),
            Section("Depth, durations and restitution per method (dimensionless; in brackets: vs the numerical "
                    "reference)", [md_table(table_rows, ["lambda", "method", "d_m", "t_t", "t_c", "e"]), ""]),
            Section("The paper's HAM error claims on these cases (Sec. 3.1)", [
                md_table(ham_rows, ["lambda", "order", "d_m error", "claimed bound", "verdict"]), ""]),
            Section(f"FEM convergence (three resolutions refined by {REFINEMENT:g}; observed order p = "
                    f"log(|f1 - f2| / |f2 - f3|) / log {REFINEMENT:g}; Richardson extrapolation with the observed p)",
                    [convergence_table(conv_rows, "lambda", size_header(res_pair)), ""]),
            Section("Re-contact after the first separation", [recontact_text(points, results), ""]),
            Section("Which FEM depth is the theory's delta", [
            "The theory's delta is the indentation in F = k delta^2 and, in Zener's Eq. (4), delta = x_s - U with U the "
            "plate (midplane) deflection at the impact centre. The FEM quantity with that definition is the sphere "
            "displacement minus the plate-midplane deflection at the axis (`depth_plate`); it is the one compared. "
            "The others (film compression at the axis; sqrt(F/k) with the paper's k) are listed for reference:", "",
            md_table(depth_rows, ["lambda", *(label for _, label in DEPTHS), "ODE d_m", "peak film strain"]), ""])]


def _fig9_section(fig9_rows: list) -> Section | None:
    """The plate deflection away from the centre (Fig. 9): the FEM against Eqs. (50) and (48) (None without rows)."""
    if not fig9_rows:
        return None
    return Section(f"Plate deflection away from the centre (Fig. 9, lambda = {FIG9_LAMBDA:g})", [
            "Plate-midplane deflection of the FEM against Eq. (50) (constant force I_t/t_t during the contact) "
            "and Eq. (48) (Sneddon's convolution with the FEM's own force history), over the run "
            "(max difference relative to the FEM peak):", "",
            md_table(fig9_rows, ["r [mm]", "FEM peak (dimensionless)", "Eq. (50)", "Eq. (48) with FEM force"]), ""])


def _outer_radius_section(results, P: Fig4Points, res_pair) -> Section | None:
    """lambda = 0.6 at the coarsest resolution with the larger outer radius against the same run (None when
    either run failed)."""
    h_c, n_c = res_pair[0]
    rr = results.run(P.outer_radius)
    cc = results.run(P.impact[0.6, (h_c, n_c)])
    if rr is None or cc is None:
        return None
    return Section("Outer radius", [
            f"lambda = 0.6, coarse: outer radius {cc.info['outer_radius'] * 1e3:.1f} mm -> "
            f"{rr.info['outer_radius'] * 1e3:.1f} mm changes d_m by "
            f"{rel_percent(rr.scalars.max_depth_plate, cc.scalars.max_depth_plate):+.4f} %, t_t by "
            f"{rel_percent(rr.scalars.contact_duration, cc.scalars.contact_duration):+.4f} %, e by "
            f"{rel_percent(rr.scalars.restitution, cc.scalars.restitution):+.4f} % "
            f"(the paper used 150 mm); the plate-midplane deflection at r = "
            + ", ".join(f"{rp * 1e3:g} mm by {100 * np.max(np.abs(wr[:n, j] - wc[:n, j])) / np.max(np.abs(wc[:n, j])):.2f} %"
                      for wr, wc in [(rr.history['midplane_displacement_probes'],
                                      cc.history['midplane_displacement_probes'])]
                      for j, rp in enumerate(PROBE_RADII)
                      for n in [min(len(rr.t), len(cc.t))])
            + " of its peak over the whole run.", ""])


def _rigid_base_section(rb) -> Section | None:
    """The film on a rigid, fixed base (lambda -> 0): e, the energy drift and the peak film strain (None without
    the run)."""
    if rb is None:
        return None
    s = rb.scalars
    return Section("lambda -> 0 (film on a rigid, fixed base)", [
            f"e = {s.restitution:.5f}; energy drift {100 * s.energy_drift:.3f} %; peak film strain "
            f"{100 * s.max_film_strain:.0f} %.", ""])


def failures_section(failures: list) -> Section | None:
    """The "FEM runs that failed" section (None if none failed)."""
    if not failures:
        return None
    return Section("FEM runs that failed", [f"- {label}: {reason}" for label, reason in failures] + [""],
                   heading="bold")


def report(job: Fig4Run, tables: dict, fig9_rows: list, failures: list) -> tuple[Report, list[str]]:
    """report.md (a Report: the failed runs, the verdict, the cases, the settings and tables, Fig. 9, the outer
    radius, friction, the rigid base, the outputs) and the verdict lines."""
    args, P, results, res_pair = job.args, job.P, job.results, job.res_pair
    cases = P.cases
    fem_scalars, conv_changes, rb = tables["fem_scalars"], tables["conv_changes"], tables["rigid_run"]
    title = f"Fig. 4 verification ({'QUICK, coarse' if args.quick else 'default resolution'})"
    mq, outer06 = fine_mesh_quality(job.out, cases, res_pair)
    fem_lines, dm_errs = fem_theory_lines(fem_scalars, cases, job.th)
    verdict = [f"- {label}: {text}" for label, text in fem_lines]
    verdict_section = _verdict_section(args, fem_scalars, conv_changes, verdict, dm_errs)
    fr_section, fr_verdict = friction_section(results, P, res_pair)
    verdict += fr_verdict
    outputs = Section(OUTPUTS, ["fig4.png, figA5_fem.png, fig7_8_10_fem.png, fig9.png, fig4.h5 (theory curves, FEM "
                                "histories, settings, provenance); FEM runs cached per case in runs/ (resumable)."])
    return Report(title, (failures_section(failures), verdict_section, _cases_section(cases, P.notes),
                          *_method_sections(job, mq, outer06, tables), _fig9_section(fig9_rows),
                          _outer_radius_section(results, P, res_pair), fr_section, _rigid_base_section(rb),
                          outputs)), verdict


def friction_section(runs, P: Fig4Points, res_pair) -> tuple[Section | None, list]:
    """The lambda = 0.6 impact with the paper's friction (mu = FRICTION) against the frictionless run at the finest
    resolution, beside the change of the frictionless run between the two finest resolutions (the discretisation
    error the friction effect is compared with)."""
    (h1, n1), (h2, n2) = res_pair[-2], res_pair[-1]
    fr, fine, mid = (runs.run(p) for p in (P.friction, P.impact[0.6, (h2, n2)], P.impact[0.6, (h1, n1)]))
    if fr is None or fine is None:
        return None, []
    keys = (("max_depth_plate", "d_m"), ("max_force", "F_m"), ("contact_duration", "t_t"), ("restitution", "e"),
            ("total_impulse", "I_t"))
    rows, effect, disc = [], {}, {}
    for key, name in keys:
        a, b = getattr(fr.scalars, key), getattr(fine.scalars, key)
        effect[name] = a / b - 1
        disc[name] = b / getattr(mid.scalars, key) - 1 if mid is not None else float("nan")
        rows.append((name, f"{b:.6g}", f"{a:.6g}", f"{100 * effect[name]:+.4f} %", f"{100 * disc[name]:+.4f} %"))
    worst = max(effect, key=lambda k: abs(effect[k]))
    below = all(abs(effect[k]) < abs(disc[k]) for k in effect if np.isfinite(disc[k]))
    text = (f"friction mu = {FRICTION:g} (the paper's Abaqus setting, Appendix A1) on the lambda = 0.6 impact: "
            + ", ".join(f"{k} {100 * v:+.3f} %" for k, v in effect.items())
            + f" (largest: {worst}); {'each below' if below else 'NOT all below'} the change between the two finest "
            "resolutions")
    section = Section("Friction (mu = 0.01) on one impact", [
             f"lambda = 0.6 at h = {h2 * 1e3:g} mm, dt = t_t/{n2}: the frictionless run against the same run with the "
             f"paper's tangential penalty friction (mu = {FRICTION:g}, Abaqus's elastic slip 0.005 h; fem.friction, its "
             "stick/slip history committed every time step). Last column: the frictionless run's change from h = "
             f"{h1 * 1e3:g} mm, t_t/{n1} (the discretisation error this effect is set against).", "",
             md_table(rows, ["quantity", "frictionless", f"mu = {FRICTION:g}", "friction effect",
                          "resolution change (frictionless)"]), "", f"Result: {text}.", ""])
    return section, [f"- {text}"]

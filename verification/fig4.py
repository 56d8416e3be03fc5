"""`make verify-fig4`: the Fig. 4 cases (lambda = 0.1, 0.3, 0.6, 1.2) by HAM (0th/1st/2nd order),
the adaptive ODE reference, RK4 and the dynamic FEM, with the force histories (Fig. A5
layout), the plate responses (Figs. 8, 9) and the impulse/restitution points (Figs. 7, 10).

Each FEM case runs at three resolutions (contact element size h, time step and penalty k = factor E1'/h
refined together by 2) for the convergence evidence, reported with the observed order per quantity; the
comparison uses the finest. `--quick` uses fewer time steps. The exit code is non-zero when any FEM run failed
(the report is written from the runs that succeeded and lists the failed ones with their reasons).

The job is this module (its options, runs and files: report.md, fig4.h5, summary.json, findings.json); the cases and
their FEM points are verification.fig4_cases, the theory and the tables against it verification.fig4_compare, the
figures verification.fig4_figures and the report's text verification.fig4_report.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from coatimpact.runs.job import job_main
from coatimpact.analytic.contact import contact_gamma
from coatimpact.fem.contact import GAPS
from coatimpact.fem.elasticity import KINEMATICS
from coatimpact.meshing.sizing import preset_name
from coatimpact.runs.report import Section, render
from coatimpact.runs.store import write_group
from coatimpact.runs.summary import write_findings
from coatimpact.runs.summary import JobHeading, write_summary
from coatimpact.runs.sweep import run_sweep, seed_store
from coatimpact.runs.text import describe_impact, md_table
from coatimpact.verification import chain
from coatimpact.verification.fig4_cases import (FIG4_LAMBDAS, FIG9_LAMBDA, PROBE_RADII, Fig4Points, fig4_points,
                                                resolutions)
from coatimpact.verification.fig4_compare import (convergence_and_depth_rows, fem_theory_lines, fig4_claims,
                                                  ham_error_rows, method_rows, theory)
from coatimpact.verification.fig4_figures import (A5_TAGS, depth_panel, force_panel, plot_fig7_8_10, plot_fig9,
                                                  save_depth_and_force)
from coatimpact.verification.fig4_report import CASES, OUTPUTS, Fig4Run, report
from coatimpact.verification.folders import DEFAULT_MODEL, fig4_out
from coatimpact.verification.figures_analytic import ORDERS, ORDERS_TEXT
from coatimpact.verification.studies.common import level_convergence, recontact_text


#: The job's figures: (file, caption, the paper figures it shows).
FIGURES = (("fig4.png", f"Fig. 4: contact depth by HAM {ORDERS_TEXT}, the ODE, RK4 and the FEM (lambda = "
            + ", ".join(f"{lam:g}" for lam in FIG4_LAMBDAS) + ")", ["Fig. 4"]),
           ("figA5_fem.png", "Fig. A5 layout: contact force with the FEM", ["Fig. A5"]),
           ("fig7_8_10_fem.png", "Figs. 7, 10(b) with the FEM points of the Fig. 4 cases, Fig. 8(b)",
            ["Fig. 7", "Fig. 10", "Fig. 8"]),
           ("fig9.png", "Fig. 9: plate deflection at r = " + ", ".join(f"{r * 1e3:g}" for r in PROBE_RADII)
            + f" mm (lambda = {FIG9_LAMBDA:g})", ["Fig. 9"]))


def write_job_summary(args, out: Path, claims: list[dict], settings: str, failures: list) -> Path:
    """summary.json (coatimpact.runs.summary) of this run: its figures that exist, its claim rows, its settings."""
    figures = [dict(file=f, caption=c, figure=labels) for f, c, labels in FIGURES if (out / f).exists()]
    job = JobHeading("fig4", "Fig. 4 verification (dynamic FEM)", "make verify-fig4", preset_name(args.quick))
    return write_summary(out, job, figures, claims, settings, failures=failures, kinematics=args.kinematics,
                         gap=args.gap)


def write_case_groups(h5, first: bool, lam, T, case, note, fine) -> None:
    """fig4.h5: the theory curves of one Fig. 4 case and its finest FEM history (`first`: a new file)."""
    write_group(h5, f"lambda_{lam}/theory", dict(t=T["t"], depth_ode=T["ref"].depth, force_ode=T["ref"].force,
                                               **{f"depth_ham{n}": T[f"ham{n}"] for n, _, _ in ORDERS}),
                dict(lam=lam, case=case.as_dict(), note=note, gamma=contact_gamma(case)),
                mode="w" if first else "a")
    if fine is not None:
        write_group(h5, f"lambda_{lam}/fem", fine.history,
                    dict(settings=fine.settings, info=fine.info, scalars=fine.scalars.as_dict()))


def plot_depth_and_force(out, th, th0, runs, P: Fig4Points, res_pair, evidence, h5) -> dict:
    """Fig. 4 (depth histories) and Fig. A5 (force histories), the per-method tables and fig4.h5."""
    table_rows, conv_rows, ham_rows, depth_rows, conv_changes = [], [], [], [], []
    fem_scalars, depth_panels, force_panels = {}, [], []
    for k, (lam, tag) in enumerate(zip(FIG4_LAMBDAS, "abcd")):
        case, T = P.cases[lam], th[lam]
        levels = [runs.run(P.impact[lam, (h_, n_)]) for h_, n_ in res_pair]
        fine = levels[-1]
        if fine is not None:
            fem_scalars[lam] = fine.scalars
        depth_panels.append(depth_panel(T, case, fine, rf"({tag}) $\lambda$ = {lam}"))
        if lam in A5_TAGS:
            force_panels.append(force_panel(T, case, fine, rf"({A5_TAGS[lam]}) $\lambda$ = {lam}"))
        table_rows += method_rows(lam, T, case, levels, res_pair)
        ham_rows += ham_error_rows(lam, T)
        if all(res is not None for res in levels):
            rows, change, depth = convergence_and_depth_rows(lam, T, case, levels)
            conv_rows, depth_rows = conv_rows + rows, depth_rows + depth
            conv_changes.append(change)
        write_case_groups(h5, k == 0, lam, T, case, P.notes[lam], fine)
    # A5(a): lambda -> 0 (rigid base) against the conservative ODE
    rb = runs.run(P.rigid_base)
    force_panels.insert(0, force_panel(th0, P.rigid, rb, r"(a) $\lambda$ = 0", ("numerical, lambda = 0",
                                                                               "FEM, film on rigid base")))
    save_depth_and_force(out, depth_panels, force_panels, evidence)
    return dict(fem_scalars=fem_scalars, table_rows=table_rows, conv_rows=conv_rows, ham_rows=ham_rows,
                depth_rows=depth_rows, conv_changes=conv_changes, rigid_run=rb)


def add_arguments(ap) -> None:
    """The options of this job (`python -m` and `coatimpact <job>` share them)."""
    ap.add_argument("--out", default=None, help="output folder (default: verification.folders.fig4_out of the preset, "
                                                "the film model and --side-by-side: results/fig4[-quick][-<kinematics>-"
                                                "<gap>][-side-by-side])")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--workers", type=int, default=None, help="parallel cases (default: 2 locally, all worker ranks under MPI)")
    ap.add_argument("--kinematics", default="small", choices=KINEMATICS, help="film and plate kinematics")
    ap.add_argument("--gap", default="paraboloid", choices=GAPS, help="sphere gap: paraboloid or exact sphere")
    ap.add_argument("--side-by-side", action="store_true",
                    help="also run the finite-strain film (neo-Hookean, exact sphere gap) at the same three "
                         "resolutions and put it beside the main kinematics in the report")


def output_folder(args) -> Path:
    """--out, else verification.folders.fig4_out of the preset, the film model and --side-by-side (the one naming
    rule of verify-fig4's folders: `make verify-fig4` and the lambda sweep's seeds follow it)."""
    return Path(args.out or fig4_out(args.quick, args.kinematics, args.gap, args.side_by_side))


def main(argv=None) -> int:
    """The job on a parser of its own (tests); the command line is `coatimpact verify-fig4`."""
    return job_main(sys.modules[__name__], argv)


def run(args, ap) -> int:
    """Run the job with parsed options; `ap` (its parser) reports option conflicts."""
    out = output_folder(args)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    res_pair = resolutions(preset_name(args.quick))
    P = fig4_points(args.quick, args.kinematics, args.gap)
    points, cases = P.points, P.cases
    if args.side_by_side:   # reuse the plain run's stored cases (same keys) instead of recomputing them
        seed_store(points, out / "runs", [fig4_out(args.quick, args.kinematics, args.gap) / "runs"])
    results = run_sweep(points, out / "runs", args.workers)
    failures = list(results.failures)

    th = {lam: theory(lam) for lam in FIG4_LAMBDAS}
    evidence = (f"FEM h = {res_pair[-1][0] * 1e3:g} mm, dt = t_t/{res_pair[-1][1]}, {describe_impact(points[0].settings)};\n"
                f"convergence over h = " + " / ".join(f"{h_ * 1e3:g}" for h_, _ in res_pair)
                + " mm (observed orders in report.md)")
    tables = plot_depth_and_force(out, th, theory(0.0), results, P, res_pair, evidence, out / "fig4.h5")
    plot_fig7_8_10(out, cases, th, results, P, res_pair, tables["fem_scalars"], evidence)
    fig9_rows = plot_fig9(out, cases[FIG9_LAMBDA], results.run(P.impact[FIG9_LAMBDA, res_pair[-1]]), evidence)
    doc, verdict = report(Fig4Run(args, t0, out, P, results, th, res_pair), tables, fig9_rows, failures)
    chains = {lam: chain.split_errors(cases[lam], results.run(P.static[lam]), tables["fem_scalars"][lam])
              for lam in FIG4_LAMBDAS if results.run(P.static[lam]) and lam in tables["fem_scalars"]}
    chain_section, chain_verdicts = chain.report_section(chains, f"{args.kinematics}/{args.gap}, nodal contact, "
                                                         f"h = {res_pair[-1][0] * 1e3:g} mm")
    verdict += [f"- {v}" for v in chain_verdicts]
    sbs_section = None
    if args.side_by_side:
        sbs_section, sbs_verdicts, sbs_failures = side_by_side(args, out, cases, res_pair, tables["fem_scalars"],
                                                               chains)
        verdict += [f"- {v}" for v in sbs_verdicts]
        failures += sbs_failures
    doc = (doc.placed([chain_section, sbs_section], before=CASES)
           .placed([fields_lambda06(out, results, P, res_pair)], before=OUTPUTS))
    text = render(doc)
    (out / "report.md").write_text(text)
    write_job_summary(args, out, fig4_claims(tables["ham_rows"], fem_theory_lines(tables["fem_scalars"], cases, th)[0]),
                      evidence.replace(";\n", "; "), failures)
    if not args.quick and not args.side_by_side:   # the default resolution's runs of each film model own them
        small = (args.kinematics, args.gap) == DEFAULT_MODEL
        command = "make verify-fig4" + ("" if small else f" KINEMATICS={args.kinematics} GAP={args.gap}")
        write_findings(out, f"Fig. 4 verification, {args.kinematics}/{args.gap} ({out}/report.md)", command,
                       [v[2:] for v in verdict] + [recontact_text(points, results)])
    print(text)
    if failures:
        print(f"verify-fig4: {len(failures)} FEM run(s) failed:\n"
              + "\n".join(f"- {label}: {reason}" for label, reason in failures), file=sys.stderr)
        return 1
    return 0


def fields_lambda06(out: Path, runs, P: Fig4Points, res_pair) -> Section | None:
    """The fields of the lambda = 0.6 case at the finest resolution (`fem.fields`) and their picture, for report.md.

    The sweep's workers return records only, and a SweepPoint's settings are its cache key (a field flag there would
    change the key), so this one run is repeated here, after the sweep, with fields_dir = field_folder(its record)
    (runs/fields/case_<key>/: the same inputs and code as the record); a complete folder is reused. The repeated run
    is checked against the stored one at the written instants (contact force)."""
    import json
    from coatimpact.fem.dynamic import solve_impact
    from coatimpact.fem.fields import field_folder
    from coatimpact.verification.pictures import contact_picture
    from coatimpact.runs.sweep import case_file
    point = P.impact[0.6, res_pair[-1]]
    stored = runs.run(point)
    if stored is None:
        return None
    folder = field_folder(case_file(out / "runs", point))
    index = folder / "index.json"
    name = "Fields at lambda = 0.6 (finest resolution)"
    try:
        if not (index.is_file() and json.loads(index.read_text()).get("complete")):
            solve_impact(point.case, point.settings, point.resolved(), fields_dir=folder)
        instants = json.loads(index.read_text())["instants"]
        png, caption = contact_picture(folder, out / "fields_lambda0.6.png")
    except Exception as exc:  # noqa: BLE001  (post-processing: the report is still written)
        return Section(name, [f"Field output failed: {type(exc).__name__}: {exc}", ""])
    force = stored.history["contact_force"]
    dev = max(abs(i["contact_force"] - np.interp(i["time"], stored.t, force)) for i in instants)
    return Section(name, [f"![deformed mesh near the contact and contact pressure]({png.name})", "", caption, "",
                   f"For ParaView: `{folder.relative_to(out)}/fields.xdmf` ({len(instants)} instants: start, every "
                   "~t_t/20 during the contact, separation, end; displacement, von Mises, sigma_zz, strain_zz, contact "
                   "pressure; `index.json` lists the fields, units, times and recorded forces). The run was repeated "
                   "with field output after the sweep; its contact force at the written instants differs from the "
                   f"stored run's by {dev / np.max(force):.1e} of the peak.", ""])


#: The finite-strain model put beside the main one by --side-by-side (the committed coefficients' setting).
FINITE_STRAIN = ("neo-hookean", "sphere")


def side_by_side(args, out, cases, res_pair, main_scalars, main_chains) -> tuple[Section | None, list, list]:
    """The Fig. 4 cases with the finite-strain film (FINITE_STRAIN) at the same three resolutions, with its own
    static gamma (verification.chain), beside the main kinematics: (report section, verdict lines, failures)."""
    other = "/".join(FINITE_STRAIN)
    if (args.kinematics, args.gap) == FINITE_STRAIN:
        return None, [], []
    Q = fig4_points(args.quick, *FINITE_STRAIN)
    pts = [p for p in Q.points if p is not Q.rigid_base and p is not Q.outer_radius]
    res = run_sweep(pts, out / f"runs-{FINITE_STRAIN[0]}-{FINITE_STRAIN[1]}", args.workers)
    failures = list(getattr(res, "failures", []))
    main = f"{args.kinematics}/{args.gap}"
    rows, diffs = [], {"d_m": [], "t_t": [], "e": []}
    for lam in FIG4_LAMBDAS:
        levels = [res.run(Q.impact[lam, (h, n)]) for h, n in res_pair]
        fine, static = levels[-1], res.run(Q.static[lam])
        if fine is None or lam not in main_scalars:
            continue
        ch = chain.split_errors(cases[lam], static, fine.scalars) if static is not None else None
        for key, label in chain.QUANTITIES:
            a, b = getattr(main_scalars[lam], key), getattr(fine.scalars, key)
            change = (level_convergence([getattr(r.scalars, key) for r in levels])["change"]
                      if all(r is not None for r in levels) else float("nan"))
            diffs[label].append(100 * (b / a - 1))
            rows.append((f"{lam}", label, f"{a:.5g}", f"{b:.5g}", f"{100 * (b / a - 1):+.2f} %",
                         f"{100 * change:+.3f} %",
                         f"{100 * main_chains[lam]['rows'][label]['plate_model']:+.2f} %" if lam in main_chains else "-",
                         f"{100 * ch['rows'][label]['plate_model']:+.2f} %" if ch else "-"))
        rows.append((f"{lam}", "gamma (ours, midplane depth)",
                     f"{main_chains[lam]['gamma_ours']:.4f}" if lam in main_chains else "-",
                     f"{ch['gamma_ours']:.4f}" if ch else "-", "", "", "", ""))
        rows.append((f"{lam}", "peak film strain", f"{100 * main_scalars[lam].max_film_strain:.0f} %",
                     f"{100 * fine.scalars.max_film_strain:.0f} %", "", "", "", ""))
    section = Section(f"{main} and {other} side by side", [
             f"The same cases, resolutions and settings with the {other} film and plate ({describe_impact(pts[0].settings)}); "
             f"runs in runs-{FINITE_STRAIN[0]}-{FINITE_STRAIN[1]}/. Finest resolution h = {res_pair[-1][0] * 1e3:g} mm, "
             f"dt = t_t/{res_pair[-1][1]}; 'last change' = the {other} value's change from the middle resolution. "
             "Plate-model error = FEM / ODE with that model's own static gamma - 1 (verification/chain.py).", "",
             md_table(rows, ["lambda", "quantity", main, other, f"{other} vs {main}", f"last change ({other})",
                          f"plate-model error ({main})", f"plate-model error ({other})"]), ""])
    verdicts = [f"{other} FEM vs {main} FEM: " + ", ".join(
        f"{label} {min(v):+.2f} to {max(v):+.2f} %" for label, v in diffs.items() if v)] if rows else []
    return section, verdicts, failures

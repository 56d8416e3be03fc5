"""The calibration's report, its claims and findings: every statement computed from the runs and the fits.

The report's sections (the heading with the runs and the mesh convergence at (18, 9), the gamma1 fits of Eq. (63)
and their uncertainty, the gamma2 fit of Eq. (64), the sensitivity table and the verdict on the paper's fit, gamma
under the two depth definitions, which film setting reproduces the paper's gamma, the residuals), the captions and
curves of Figs. 2 and A3, the claim rows of Appendix A2 and the job's summary file (coatimpact.runs.summary), and
the headline numbers (`calibration_findings`). calibration.run assembles the report (a coatimpact.runs.report.Report) from these
sections (coatimpact.runs.report.Section, each named).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.contact import (PAPER_G, PAPER_GAMMA1_COD, PAPER_GAMMA2_COD, gamma1, gamma1_formula,
                                         gamma2_formula, gamma_source)
from coatimpact.calibration.cases import DEPTH_RATIO, FIG2_PAIRS, FILM_MODULUS, FILM_THICKNESS, PLATE_DEPTH_FACTOR
from coatimpact.calibration.points import COMMITTED, FIG4_RATIOS, base_settings, ratio_pair, setting_group
from coatimpact.calibration.sweep_fits import COMMITTED_FILE
from coatimpact.meshing.sizing import preset_name
from coatimpact.runs.convergence import observed_order
from coatimpact.runs.report import Section
from coatimpact.runs.summary import JobHeading, claim_row, verdict as claim_verdict, write_summary
from coatimpact.runs.text import describe_static, md_table

#: Appendix A2's trend claim, as the paper words it.
TREND_CLAIM = "'gamma1 tends to 1 as E2/E1 and R/(2h1) increase'"
#: The job's figures: (file, caption, the paper figure it shows).
FIGURES = (("fig2.png", "Fig. 2: static F-delta of the FEM against Hertz, Conway and Eq. 2", "Fig. 2"),
           ("figA3.png", "Fig. A3: gamma1 and gamma2 refitted to the static FEM", "Fig. A3"))


def reproducing_settings(fits: dict) -> list[str]:
    """The film settings ('kinematics/gap') whose FEM the paper's gamma1 fit reproduces within its fitting error."""
    return [f"{k[0]}/{k[1]}" for k, v in fits.items() if v["reproduces_paper"]]


def calibration_claims(trend: dict | None, reproducing: list[str], gamma2_cod: float, evidence: str) -> list[dict]:
    """Claim rows (coatimpact.runs.summary) of the calibration: Appendix A2's trend of gamma1 on our FEM points
    (`approach_to_one`'s result, when the fit computed it), whether the paper's Eq. 63 reproduces our FEM within its
    fitting error (`reproducing_settings`), and the COD of our Eq. 64 refit (the paper gives 0.9999, no claim)."""
    claims = []
    if trend:
        claims.append(claim_row(f"App. A2: {TREND_CLAIM} (on our static FEM points)", "App. A2, Fig. A3(a)",
                                "tends to 1", trend["text"], claim_verdict(trend["holds"]), evidence))
    claims.append(claim_row("Eq. 63 (the paper's gamma1 fit) reproduces the static FEM within its fitting error "
                            f"(COD {PAPER_GAMMA1_COD})", "App. A2, Fig. A3(a)", f"COD {PAPER_GAMMA1_COD}",
                            "reproduced for: " + (", ".join(reproducing) or "no setting"),
                            claim_verdict(bool(reproducing)), evidence))
    claims.append(claim_row("Eq. 64 (gamma2) fits the static FEM", "App. A2, Fig. A3(b)", f"COD {PAPER_GAMMA2_COD}",
                            f"refit COD {gamma2_cod:.5f}", claim_verdict(None), evidence))
    return claims


def write_job_summary(quick: bool, out: Path, claims: list[dict], failures: list[str]) -> Path:
    """summary.json (summary_quick.json for --quick, beside report_quick.md: both presets share the folder) of this
    run: its figures, its claim rows and its settings (coatimpact.runs.summary)."""
    figures = [dict(file=f, caption=c, figure=label) for f, c, label in FIGURES if (out / f).exists()]
    settings = (f"static FEM, baseline {describe_static(base_settings(quick))}, plate {PLATE_DEPTH_FACTOR:g} a_max, "
                f"gamma at delta/(2h1) = {DEPTH_RATIO}; mesh convergence and penalty in each figure's title and the report")
    job = JobHeading("calibration", "gamma calibration (static FEM)", "make calibrate-gamma", preset_name(quick))
    return write_summary(out, job, figures, claims, settings,
                         name=f"summary{'_quick' if quick else ''}.json", failures=failures)


def calibration_findings(fits, fit2, sweeps) -> list[str]:
    """The calibration's headline numbers, from the runs."""
    pts_s, res_s = sweeps[("sensitivity",)]
    paper = float(gamma1(18, 9))
    at = ", ".join(f"{r.gamma_final:.3f} ({p.label.replace('kinematics ', '')})" for p in pts_s.film_models
                   if (r := res_s.run(p)) is not None)
    out = [f"Static FEM gamma at (E2/E1, R/2h1) = (18, 9): {at}; the paper's Eq. (63): {paper:.3f}."]
    for k, v in fits.items():
        out.append(f"{k[0]}/{k[1]}: our gamma1 is on average {v['paper_fit_mean_ratio']:.3f} x the paper's fit "
                   f"(max deviation {100 * v['paper_fit_max_dev']:.1f} %); the paper's fit scores COD "
                   f"{v['paper_fit_cod']:.3f} on our {v['points']} points (its own: {PAPER_GAMMA1_COD}), our refit {v['cod']:.4f}"
                   + ("; within the paper's fitting error" if v["reproduces_paper"] else "; beyond the paper's fitting error")
                   + ".")
    c = fits[COMMITTED]
    out.append(f"Eq. (63) is ill-conditioned: cond(J) = {c['cond']:.1e}, and G printed to 5 significant figures moves "
               f"gamma1 by up to {100 * c['rounding_5_significant']:.1f} % ({COMMITTED[0]}/{COMMITTED[1]} fit).")
    out.append(f"gamma2 (Eq. 64) refit: COD {fit2['cod']:.5f} (paper: {PAPER_GAMMA2_COD}).")
    out += setting_section(sweeps, fits[COMMITTED]["paper_own_rms"])[1]
    return out


def setting_section(sweeps: dict, paper_rms: float) -> tuple[Section | None, list[str]]:
    """The report section (None without the sweep) and findings of the setting sweep: per (kinematics, plate thickness) the FEM gamma against
    the paper's Eq. (63) at each point, and whether all lie within the paper's own fitting error."""
    if ("setting",) not in sweeps:
        return None, []
    pts, res = sweeps[("setting",)]
    groups: dict = {}
    for p in pts:
        groups.setdefault(setting_group(p), []).append((p, res.run(p)))
    pair_names = list(dict.fromkeys(map(ratio_pair, pts)))
    rows, hits = [], []
    for name, members in groups.items():
        devs = {}
        for p, r in members:
            if r is not None:
                paper = float(gamma1_formula(p.case.modulus_ratio, p.case.radius_ratio, PAPER_G))
                devs[ratio_pair(p)] = r.gamma_final / paper - 1
        ok = len(devs) == len(members) and all(abs(d) <= paper_rms for d in devs.values())
        if ok:
            hits.append(name)
        rows.append((name, *(f"{100 * devs[k]:+.1f} %" if k in devs else "failed" for k in pair_names),
                     f"{100 * max(map(abs, devs.values())):.1f} %" if devs else "-", "yes" if ok else "no"))
    section = Section("Which setting reproduces the paper's gamma? (film model x plate thickness)", [
             f"FEM gamma (sphere minus bottom, delta/2h1 = {DEPTH_RATIO}) against the paper's Eq. (63) at each point "
             f"(R/2h1, E2/E1); 'reproduces' = every point within the paper's own fitting error "
             f"({100 * paper_rms:.1f} %, the rms residual its COD {PAPER_GAMMA1_COD} implies). Small strain with the paraboloid "
             "gap, finite strain with the exact sphere; other settings as the baseline.", "",
             md_table(rows, ["film model / plate", *(f"R/2h1={r}, E2/E1={m}" for r, m in pair_names),
                          "max |dev|", "reproduces"], escape=False), ""])
    finding = ("Film model x plate thickness (2 a_max to 10 mm) at (18, 9) and the Fig. 2 points: "
               + (f"{', '.join(hits)} reproduce the paper's Eq. (63) within its fitting error"
                  if hits else "no setting reproduces the paper's Eq. (63) within its fitting error")
               + f" ({100 * paper_rms:.1f} %); closest: "
               + min(rows, key=lambda r: float(r[-2].rstrip(' %')) if r[-2] != '-' else 1e9)[0] + ".")
    return section, [finding]


def depth_definition_section(sweeps: dict) -> Section:
    """gamma under both depth definitions at every gamma1 point: the sphere displacement against
    the fixed plate bottom (the calibration's, as the paper's Abaqus runs presumably) and Zener's depth, sphere
    minus plate-midplane deflection at the axis (Eq. 4, what the impact ODE and the impact FEM's compared depth
    use). The plate is PLATE_DEPTH_FACTOR a_max thick here; the impact chain (verification.chain) measures gamma
    on each impact case's own plate."""
    lines = ["gamma at delta/2h1 = 0.4 with delta = sphere displacement (plate bottom fixed; the fits above) and with "
             "Zener's delta = sphere minus plate midplane at the axis (Eq. 4), per gamma1 point:", ""]
    summary, detail = [], []
    for key, (pts, res) in sweeps.items():
        if key[0] != "gamma1":
            continue
        diffs = [(p.case.modulus_ratio, p.case.radius_ratio, r.gamma_final, r.gamma_midplane_final)
                 for p in pts if (r := res.run(p)) is not None and r.gamma_midplane_final is not None]
        if not diffs:
            continue
        rel = [100 * (gm / gb - 1) for _, _, gb, gm in diffs]
        summary.append((f"{key[1]}/{key[2]}", str(len(diffs)), f"{min(rel):+.2f} %", f"{float(np.mean(rel)):+.2f} %",
                        f"{max(rel):+.2f} %"))
        if key[1:] == COMMITTED:
            detail = [(f"{a:.3g}", f"{b:.3g}", f"{gb:.4f}", f"{gm:.4f}", f"{r:+.2f} %")
                      for (a, b, gb, gm), r in zip(diffs, rel)]
    lines += [md_table(summary, ["setting", "points", "min midplane/bottom - 1", "mean", "max"], escape=False), ""]
    if detail:
        lines += [f"Per point, {'/'.join(COMMITTED)}:", "",
                  md_table(detail, ["E2/E1", "R/2h1", "gamma (sphere - bottom)", "gamma (sphere - midplane)",
                                 "difference"], escape=False), ""]
    return Section("gamma under the two depth definitions", lines)


def fig2_curves(sweeps: dict, n_grid: int) -> dict:
    """Fig. 2's curves: {(R/2h1, E2/E1): {setting: run}} from the points of the gamma1 sweeps after their grid
    (the first n_grid)."""
    curves = {}
    for r_ratio, m_ratio in FIG2_PAIRS:
        curves[(r_ratio, m_ratio)] = {}
        for key, (pts, res) in sweeps.items():
            if key[0] != "gamma1":
                continue
            for p in pts[n_grid:]:
                if abs(p.case.radius_ratio - r_ratio) < 1e-9 and abs(p.case.modulus_ratio - m_ratio) < 1e-9:
                    curves[(r_ratio, m_ratio)][key[1:]] = res.run(p)
    return curves


def convergence_at_18_9(pts_s, res_s, base_g: float) -> tuple[list, dict, float]:
    """At (18, 9): the runs of the mesh triple (2h, h, h/2), their observed order (coatimpact.runs.convergence.observed_order;
    None entries where a run failed) and the relative change of gamma with the penalty x 10."""
    triple = [res_s.run(p) for p in pts_s.mesh]
    conv = (observed_order(*(r.gamma_final for r in triple)) if all(r is not None for r in triple)
            else dict(order=None, extrapolated=None, change=float("nan")))
    pen = res_s.run(pts_s.penalty)
    pen_change = pen.gamma_final / base_g - 1 if pen is not None else float("nan")
    return triple, conv, pen_change


def figure_caption(base, conv: dict, pen_change: float) -> str:
    """The FEM settings, the mesh convergence and the penalty change at (18, 9), as the figures' caption."""
    order_text = "not monotone" if conv["order"] is None else f"observed order {conv['order']:.2f}"
    return (f"FEM: {describe_static(base)}, plate {PLATE_DEPTH_FACTOR:g} a_max; convergence at (18, 9): contact element "
            f"{2 * base.contact_size * 1e3:g} / {base.contact_size * 1e3:g} / {base.contact_size / 2 * 1e3:g} mm, "
            f"last change {100 * conv['change']:+.3f} %, {order_text}; penalty x 10: {100 * pen_change:+.3f} %")


def sensitivity_rows(pts_s, runs_s, base_g: float) -> list[tuple]:
    """The rows of the sensitivity table at (18, 9): gamma of each variant, its change from the baseline, its DOFs and
    film compression."""
    return [(p.label, f"{r.gamma_final:.4f}" if r else "failed",
             f"{100 * (r.gamma_final / base_g - 1):+.2f} %" if r else "", str(r.dofs) if r else "",
             f"{100 * r.max_film_strain:.1f} %" if r is not None and r.max_film_strain is not None else "n/a")
            for p, r in zip(pts_s, runs_s)]


def paper_verdict(fits: dict, chosen: dict, pts_s, res_s) -> str:
    """The verdict on the paper's gamma1 fit: its gamma1(18, 9) against the film models of the sensitivity runs, and
    the settings whose FEM it reproduces within its own fitting error."""
    paper_18_9 = float(gamma1(18, 9))
    kin_runs = {p.label: r.gamma_final for p in pts_s.film_models if (r := res_s.run(p)) is not None}
    lo, hi = min(kin_runs.values()), max(kin_runs.values())
    nearest = min(kin_runs, key=lambda k: abs(kin_runs[k] / paper_18_9 - 1))
    reproducing = reproducing_settings(fits)
    spread = {f"{k[0]}/{k[1]}": v["paper_fit_mean_ratio"] for k, v in fits.items()}
    return (f"At (18, 9) the paper's gamma1 = {paper_18_9:.3f} lies "
            + ("between" if lo <= paper_18_9 <= hi else "outside")
            + f" the film models of the sensitivity table ({lo:.3f} to {hi:.3f}); the nearest is {nearest} "
            f"({kin_runs[nearest]:.3f}, {100 * (kin_runs[nearest] / paper_18_9 - 1):+.1f} %). Over the grid, the "
            f"paper's fit reproduces our FEM within its own fitting error (rms residual of COD {PAPER_GAMMA1_COD}, estimated as "
            f"{chosen['paper_own_rms']:.4f}) for: " + (", ".join(reproducing) if reproducing else "no setting")
            + ". Mean FEM/paper ratio per setting: " + ", ".join(f"{k} {v:.3f}" for k, v in spread.items())
            + f"; the spread between the film models ({100 * (max(spread.values()) / min(spread.values()) - 1):.0f} %)"
            + (" exceeds" if max(spread.values()) / min(spread.values()) - 1 > chosen["paper_own_rms"] else
               " is within") + " the paper's fitting error.")


def committed_strain_text(pts_s, res_s) -> str:
    """The film compression at the axis in the committed setting's static run, as a clause of the report."""
    strain = res_s.run(pts_s.committed)
    return (f"at delta/(2h1) = {DEPTH_RATIO} the film at the axis is compressed by "
            f"{100 * strain.max_film_strain:.0f} % ({pts_s.committed.label}, static FEM)"
            if strain is not None and strain.max_film_strain is not None else
            "the static runs record no film strain")


def report_title(quick: bool) -> str:
    """The report's title."""
    return f"gamma recalibration ({'QUICK, coarse' if quick else 'full resolution'})"


def heading_section(quick: bool, base, wall_time: float, sweeps: dict, mesh_q: dict, triple: list,
                    conv: dict) -> Section:
    """The text under the title: the model, the runs, the baseline mesh and the mesh convergence at (18, 9)."""
    return Section("Overview", [
            f"Static FEM (dolfinx, axisymmetric, frictionless penalty contact), gamma = F/(pi E1' R delta^2/(2h1)) "
            f"at delta/(2h1) = {DEPTH_RATIO}; 2h1 = {FILM_THICKNESS * 1e3:g} mm, E1 = {FILM_MODULUS / 1e9:g} GPa, plate "
            f"thickness {PLATE_DEPTH_FACTOR:g} a_max, bottom fixed, outer edge free. Baseline: {describe_static(base)}. "
            f"Wall time {wall_time:.0f} s.", "",
            "Runs: " + "; ".join(f"{'/'.join(k)}: {res.summary()}" for k, (pts, res) in sweeps.items()), "",
            f"Baseline mesh at (18, 9) (`mesh_18_9.xdmf`, opens in ParaView): {mesh_q['cells']} triangles, "
            f"edges {mesh_q['min_edge'] * 1e3:.4f}-{mesh_q['max_edge'] * 1e3:.3f} mm, worst aspect "
            f"{mesh_q['worst_aspect']:.2f} (1 = equilateral).", "",
            "Mesh convergence at (18, 9) (contact element 2h, h, h/2; penalty k = factor E1'/h follows h): gamma = "
            + " / ".join(f"{r.gamma_final:.6f}" if r else "failed" for r in triple)
            + (f", observed order {conv['order']:.2f}, Richardson estimate {conv['extrapolated']:.6f}"
               if conv["order"] is not None else ", changes not monotone (no observed order)") + ".", ""], heading="")


def gamma1_sections(fits: dict, chosen: dict, unc: dict, contour_text: str) -> list[Section]:
    """The gamma1 fits of Eq. (63), its well-posed form, the uncertainty and the trend (App. A2)."""
    trend = chosen.get("trend")
    g_fmt = ", ".join(repr(c) for c in chosen["G"])
    return [Section("gamma1 fits (Eq. 63)", [
            md_table([(f"{k[0]}/{k[1]}", str(v["points"]), f"{v['cod']:.4f}", f"{v['rms']:.4f}", f"{v['cond']:.2e}",
                    f"{max(v['point_std']):.2e}", f"{100 * v['rounding_5_significant']:.2f} %",
                    f"{v['paper_fit_cod']:.3f}", f"{v['paper_fit_mean_ratio']:.3f}", f"{100 * v['paper_fit_max_dev']:.1f} %")
                   for k, v in fits.items()],
                  ["setting", "points", "COD (ours)", "rms", "cond(J)", "max std of fitted gamma1 at the points",
                   "gamma1 change if G is rounded to 5 digits", "COD of the paper's fit on our points",
                   "mean FEM / paper's gamma1", "max |FEM/paper - 1|"], escape=False), "",
            f"Committed setting {'/'.join(COMMITTED)}: G1..G6 = {g_fmt} (full precision; standard errors "
            + ", ".join(f"{c:.3g}" for c in chosen["coefficient_std"]) + "). The terms of Eq. (63) cancel: "
            "coefficients printed to 5 significant figures move gamma1 by up to "
            f"{100 * chosen['rounding_5_significant']:.2f} %, so use the JSON file's values.", "",
            f"Paper (App. A2): COD = {PAPER_GAMMA1_COD} with G = {PAPER_G}.", "",
            f"gamma1 over (E2/E1, R/2h1), log axes (`gamma1_contour.png`): our {'/'.join(COMMITTED)} fit, the paper's "
            f"Eq. (63) and {contour_text}; the FEM points are marked.", ""]),
            Section("gamma1: a well-posed form and the uncertainty", [
            "Eq. (63) is kept for comparison with the paper. The well-posed form gamma1 = A + B x^p + (C + D x^p) ln y "
            "(x = E2/E1, y = R/2h1; Eq. 63 to first order in G6, with O(1) coefficients) fitted to the same points:", "",
            md_table([(f"{k[0]}/{k[1]}", ", ".join(repr(c) for c in v["wellposed"]["coefficients"]),
                    f"{v['wellposed']['cod']:.4f}", f"{v['wellposed']['cond']:.2e}", f"{v['cod']:.4f}",
                    f"{v['cond']:.2e}") for k, v in fits.items()],
                  ["setting", "A, B, C, D, p", "COD", "cond(J)", "COD of Eq. (63)", "cond(J) of Eq. (63)"],
                  escape=False), "",
            f"Uncertainty of the fitted gamma1 ({COMMITTED[0]}/{COMMITTED[1]}): bootstrap over the points "
            f"({chosen['bootstrap']['eq63']['samples']} resamples), combined with the mesh error at (18, 9) "
            f"({100 * unc['at_fig4_case']['mesh_rel']:.3f} %, from the 2h/h/h/2 triple) as a relative systematic. "
            f"At the Fig. 4 case (E2/E1, R/2h1) = {FIG4_RATIOS}: gamma1 = {unc['at_fig4_case']['gamma1']:.4f} +- "
            f"{unc['at_fig4_case']['total_std']:.4f} (bootstrap {unc['at_fig4_case']['bootstrap_std']:.4f}); at the "
            f"grid points the total standard uncertainty is {min(unc['total'][:-1]):.4f} to {max(unc['total'][:-1]):.4f} "
            "(per point in the coefficient file).", "",
            f"The package's predictions use: {gamma_source(table_a1_case(0.3e-3, 54.398))['gamma1']['text']}.", "",
            (f"Trend (App. A2: {TREND_CLAIM}), on our FEM points: "
             + trend["text"] + (": holds." if trend["holds"] else ": does not hold.")) if trend else "", ""])]


def gamma2_section(fit2: dict, g2_data) -> Section:
    """The gamma2 fit of Eq. (64) at (18, 9) and its table."""
    return Section("gamma2 fit (Eq. 64), at (E2/E1, R/2h1) = (18, 9), setting " + "/".join(COMMITTED), [
            f"g1..g10 = {', '.join(repr(c) for c in fit2['g'])}; COD = {fit2['cod']:.5f} (paper: {PAPER_GAMMA2_COD}); "
            f"cond(J) = {fit2['cond']:.2e}; gamma2(0.21, 0.21) = {fit2['value_at_reference']:.4f}; "
            f"max |residual| = {fit2['max_abs_residual']:.4f}.", "",
            md_table([(f"{a}", f"{b}", f"{c:.4f}", f"{float(gamma2_formula(a, b, fit2['g'])):.4f}") for a, b, c in g2_data],
                  ["nu1", "nu2", "gamma2 FEM", "gamma2 fit"], escape=False), ""])


def verdict_sections(sens_rows: list, verdict: str, closest: tuple, strain_text: str, coef_path) -> list[Section]:
    """The sensitivity table at (18, 9), the verdict on the paper's gamma1 fit and the committed coefficients."""
    paper_18_9 = float(gamma1(18, 9))
    return [Section(f"Sensitivity at (E2/E1, R/2h1) = (18, 9) (paper's fit: gamma1 = {paper_18_9:.3f})", [
                md_table(sens_rows, ["variant", "gamma", "vs baseline", "DOFs", "film compression at the axis"],
                         escape=False), ""]),
            Section("Verdict on the paper's gamma1 fit", [
                verdict, "", f"Closest to the paper's surface on average: {closest[0]}/{closest[1]}.", ""]),
            Section(f"Committed coefficients: {'/'.join(COMMITTED)}", [
            f"The committed file uses the {COMMITTED[0]} film and plate with the {COMMITTED[1]} gap: {strain_text}, "
            "beyond the range of small strain, and the exact gap is the geometry a commercial code's analytic rigid "
            "sphere uses. Which hyperelastic law the paper's Abaqus material amounts to is not stated; the spread "
            "between the laws is itself a result.", "",
            f"Written to `{coef_path}`; the package reads `{COMMITTED_FILE}` (replaced only by `--promote`).", ""])]


def residual_sections(fits: dict) -> list[Section]:
    """Per setting: the gamma1 of the FEM at each point against our fit and the paper's."""
    sections = []
    for key, v in fits.items():
        rows = [(f"{a:.3g}", f"{b:.3g}", f"{c:.6f}", f"{float(gamma1_formula(a, b, v['G'])):.6f}", f"{sd:.1e}",
                 f"{float(gamma1_formula(a, b, PAPER_G)):.4f}",
                 f"{100 * (c / float(gamma1_formula(a, b, PAPER_G)) - 1):+.1f} %")
                for (a, b, c), sd in zip(v["data"], v["point_std"])]
        sections.append(Section(f"Residuals, {key[0]}/{key[1]}", [
            md_table(rows, ["E2/E1", "R/2h1", "gamma1 FEM", "our fit", "std of our fit", "paper's fit",
                            "FEM vs paper"], escape=False), ""]))
    return sections

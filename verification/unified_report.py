"""report.md of `coatimpact unified`: the law, its fit against the FEM, the resolution, the limits, the impacts.

The report is a coatimpact.runs.report.Report of named sections: `report_title` its title, `law_sections` the
claims (from the summary's claim rows) and the law (Eqs. U1-U3 of analytic.unified) with its coefficients
(`theta_table`), `fit_section` the fit statistics per law and per case (`stats_row`), finite against small strain and
the committed gamma1 points, `resolution_sections` the static FEM's resolution, convergence and penalty check and the
limits (Hertz as delta -> 0), `impact_section` the unified impact model against the FEM of Fig. 12 with the verdict,
the plate's share of the error and the FEM's convergence, `closing_sections` what is elsewhere and the run times;
`limit_claims` adds the claims on the law's limits (Hertz, Eq. 2) to the job's summary.
"""
from __future__ import annotations

import time

import numpy as np

from coatimpact.calibration import unified_fit as UF
from coatimpact.calibration.cases import PLATE_DEPTH_FACTOR, static_case
from coatimpact.meshing.sizing import FILM_CELLS, WINDOW_LEVELS, preset_name
from coatimpact.runs.report import Section
from coatimpact.runs.summary import NOT_AVAILABLE, verdict
from coatimpact.runs.text import md_table, pct
from coatimpact.verification.studies.common import Summary, convergence_table, level_header
from coatimpact.verification.unified_compare import (CONVERGENCE_CELLS, FIG12_STATIC_PAIR, HERTZ_CHECK_DEPTH, LIMIT_TOL,
                                                     MONOTONE_DEPTHS, PLATE_VARIANTS, depth_text, pair_text, percent)


def theta_table(fit: dict) -> str:
    n = fit["numerator_degree"]
    names = [f"a{i}" for i in range(1, n + 1)] + [f"b{j}" for j in range(1, fit["denominator_degree"] + 1)]
    return md_table([(nm, *(f"{v:.6g}" for v in row)) for nm, row in zip(names, fit["theta"])],
                    ["coefficient", *(f"theta[{f}]" for f in fit["features"])])


def stats_row(name: str, st: dict, params: int) -> tuple:
    w = st["worst_case"]
    return (name, str(st["cases"]), str(st["points"]), str(params), f"{st['cod_phi']:.6f}", f"{100 * st['rms_rel']:.3f} %",
            f"{100 * st['max_abs_rel']:.3f} %", f"{100 * st['max_abs_deep_rel']:.3f} %",
            f"E2/E1 = {w['modulus_ratio']:.3g}, R/2h1 = {w['radius_ratio']:.3g}, nu1 = {w['nu1']:g}")


def limit_claims(summary: Summary, lim: dict, gcheck: dict | None) -> None:
    """The claims on the law's limits: Hertz as delta -> 0 (at the smallest FEM depth and at delta/2h1 =
    HERTZ_CHECK_DEPTH), Eq. 2 with the FEM's gamma at the deepest point, and the committed gamma1 points."""
    h_rows = lim["hertz"]
    worst_min = max(h_rows, key=lambda r: abs(r["law_at_min"] / r["fem_at_min"] - 1))
    summary.claim("The law reduces to Hertz as delta -> 0 (Phi(0) = 1 by construction); law vs FEM at the smallest "
                  "FEM depth of every case", "beyond the paper", f"law within {percent(LIMIT_TOL)} of the FEM",
                  f"max |law/FEM - 1| = {100 * abs(worst_min['law_at_min'] / worst_min['fem_at_min'] - 1):.2f} % "
                  f"(delta/2h1 = {worst_min['x_min']:.2g}, F/F_Hertz = {worst_min['fem_at_min']:.4f})",
                  verdict(abs(worst_min["law_at_min"] / worst_min["fem_at_min"] - 1) <= LIMIT_TOL, NOT_AVAILABLE))
    fem1e3 = [r["fem_at_1e3"] for r in h_rows if np.isfinite(r["fem_at_1e3"])]
    summary.claim(f"'Hertz to {percent(LIMIT_TOL)} at delta/2h1 = {depth_text(HERTZ_CHECK_DEPTH)}' (the target first set for "
                  "the law)", "beyond the paper", f"|F/F_Hertz - 1| <= {percent(LIMIT_TOL)}",
                  (f"FEM: F/F_Hertz = {min(fem1e3):.4f} to {max(fem1e3):.4f} at delta/2h1 = {depth_text(HERTZ_CHECK_DEPTH)} over "
                   f"the grid; the law is within {percent(LIMIT_TOL)} of Hertz only for delta/2h1 <= "
                   f"{min(r['x_1pct'] for r in h_rows):.2g} to "
                   f"{max(r['x_1pct'] for r in h_rows):.2g} (s = a_H/2h1 <= {min(r['s_1pct'] for r in h_rows):.4f} to "
                   f"{max(r['s_1pct'] for r in h_rows):.4f})") if fem1e3 else f"no FEM point at {depth_text(HERTZ_CHECK_DEPTH)}",
                  verdict(bool(fem1e3) and max(abs(v - 1) for v in fem1e3) <= LIMIT_TOL, NOT_AVAILABLE))
    deep_err = max(abs(r["gamma_law"] / r["gamma_fem"] - 1) for r in lim["deep"])
    deepest = max(r["x"] for r in lim["deep"])
    summary.claim(f"At delta/2h1 = {deepest:.3g} the law is Eq. 2 with the FEM's gamma (small strain, the fitted grid)",
                  "beyond the paper; Eq. 2",
                  f"within {percent(LIMIT_TOL)}", f"max |gamma_law/gamma_FEM - 1| = {100 * deep_err:.2f} %",
                  verdict(deep_err <= LIMIT_TOL, NOT_AVAILABLE))
    if gcheck:
        summary.claim(f"At delta/2h1 = {gcheck['depth_ratio']:g} the finite-strain law is Eq. 2 with our committed "
                      f"gamma1 FEM points (neo-Hookean + sphere gap, {gcheck['points']} points, another mesh)",
                      "beyond the paper; App. A2", f"within {percent(LIMIT_TOL)}",
                      f"max {100 * gcheck['max_abs']:.2f} %, rms {100 * gcheck['rms']:.2f} %, {gcheck['within']} of "
                      f"{gcheck['points']} within {percent(LIMIT_TOL)}",
                      verdict(gcheck["max_abs"] <= LIMIT_TOL, NOT_AVAILABLE))


def _statistics_rows(data: dict) -> list[tuple]:
    """The fit statistics of each law, and of the small-strain law on the hold-out cases when there are any."""
    hold = data["settings"]["small/paraboloid"].get("statistics_holdout")
    st_rows = [stats_row(k, v["statistics_fit"], sum(len(r) for r in v["theta"])) for k, v in data["settings"].items()]
    if hold:
        st_rows.append(stats_row("small/paraboloid, hold-out (not fitted)", hold, 0))
    return st_rows


def _per_case_rows(data: dict, curves: dict) -> list[tuple]:
    """Each law's error per case over every FEM point of every window (and the hold-out cases')."""
    per_rows = []
    for name in data["settings"]:
        st = UF.statistics(data, name, curves[name])
        for p in st["per_case"]:
            per_rows.append((name, f"{p['modulus_ratio']:.4g}", f"{p['radius_ratio']:.4g}", f"{p['nu1']:g}",
                             f"{p['x_min']:.2g} to {p['x_deep']:.2g}", str(p["points"]),
                             f"{100 * p['max_abs_rel']:.3f} %", f"{100 * p['deep_rel']:+.3f} %"))
    if curves.get("holdout"):
        for p in UF.statistics(data, "small/paraboloid", curves["holdout"])["per_case"]:
            per_rows.append(("hold-out (small)", f"{p['modulus_ratio']:.4g}", f"{p['radius_ratio']:.4g}", f"{p['nu1']:g}",
                             f"{p['x_min']:.2g} to {p['x_deep']:.2g}", str(p["points"]),
                             f"{100 * p['max_abs_rel']:.3f} %", f"{100 * p['deep_rel']:+.3f} %"))
    return per_rows


def report_title(quick: bool) -> str:
    """The report's title."""
    return ("One contact law from shallow to deep, one impact model without the delta_cr switch "
            f"({'QUICK, coarse' if quick else 'full resolution'})")


def law_sections(quick: bool, summary: Summary, data: dict, mono: dict) -> list[Section]:
    """The report's claims (from the claim rows of `summary`), and the law (Eqs. U1-U3) with its coefficients."""
    fit = data["settings"]["small/paraboloid"]
    window_level = WINDOW_LEVELS[preset_name(quick)]
    ranges = fit["ranges"]
    claims = Section("Claims and verdicts", summary.claim_lines() + [""])
    lines = ["F(delta) = F_H(delta) Phi(s), s = sqrt(R delta)/(2h1) (Hertz's contact radius over the film thickness), "
             "F_H = 4/3 E1' R^(1/2) delta^(3/2) (Eq. U1, analytic/unified.py);",
             f"Phi(s) = (1 + sum_(i=1..{fit['numerator_degree']}) a_i s^i) / (1 + sum_(j=1..{fit['denominator_degree']}) "
             "b_j s^j) (Eq. U2); a_i, b_j = exp(theta . f) (Eq. U3), f = the features below of X_E = ln(E2/E1), "
             "X_R = ln(R/2h1), X_nu = nu1, each mapped to [-1, 1] over the fitted range "
             f"(E2/E1 in {ranges['modulus_ratio']}, R/2h1 in {ranges['radius_ratio']}, nu1 in {ranges['nu1']}).", "",
             "Phi(0) = 1 (Hertz as delta -> 0); Phi > 0 and d ln Phi/d ln s > -(denominator degree); F is smooth for "
             "delta > 0; at the deep end F/F_C = Phi/(3 pi s/4) is the gamma of Eq. (2). Monotone: d ln F/d ln delta = "
             "3/2 + (1/2) d ln Phi/d ln s, its minimum over "
             + "; ".join(f"{k}: {v['cases']} cases x delta/2h1 = {depth_text(MONOTONE_DEPTHS[0])} ... {depth_text(MONOTONE_DEPTHS[1])} is "
                         f"{v['min']:.4f} (> 0)"
                         for k, v in mono.items()) + ".",
             "", "Small-strain coefficients theta (rows: a_i then b_j; columns: features):", "", theta_table(fit), ""]
    names = {"neo-hookean/sphere": "neo-Hookean + exact sphere gap",
             "abaqus-nlgeom/sphere": "Abaqus NLGEOM with a linear elastic film, the paper's setting, + exact sphere gap"}
    for setting in (k for k in data["settings"] if k != "small/paraboloid"):
        lines += [f"Finite-strain film ({names.get(setting, setting)}), the same form, its own coefficients (fitted to "
                  f"its FEM points; below delta/2h1 = {UF.FINITE_STRAIN_WINDOWS[quick][-1] / window_level.load_steps:g} to "
                  "the small-strain points of the same case, see 'Fit against the FEM'):", "",
                  theta_table(data["settings"][setting]), ""]
    return [claims, Section("The law", lines)]


def fit_section(data: dict, curves: dict, overlap: dict | None, gcheck: dict | None) -> Section:
    """The fit against the FEM: statistics per law and per case, finite against small strain, the committed gamma1
    points."""
    st_rows, per_rows = _statistics_rows(data), _per_case_rows(data, curves)
    lines = [md_table(st_rows, ["law", "cases", "FEM points", "parameters", "COD of F/F_H", "rms |F_law/F_FEM - 1|",
                                "max |F_law/F_FEM - 1|", "max at the deepest point", "worst case"]), "",
             "Per case (every FEM point of every window):", "",
             md_table(per_rows, ["law", "E2/E1", "R/2h1", "nu1", "delta/2h1", "points", "max |F_law/F_FEM - 1|",
                                 "error at the deepest point"]), ""]
    if overlap:
        lines += [f"Finite strain against small strain at the shallowest finite-strain FEM point (delta/2h1 = "
                  f"{overlap['x']:.3g}, {overlap['cases']} cases): max |F_nh/F_small - 1| = {100 * overlap['max']:.2f} % "
                  f"(E2/E1 = {overlap['worst'][0]:.3g}, R/2h1 = {overlap['worst'][1]:.3g}, nu1 = {overlap['worst'][2]:g}); "
                  "below it the finite-strain fit uses the small-strain points of the same case.", ""]
    if gcheck:
        lines += [f"Committed gamma1 points (analytic/data/gamma_coefficients.json, code revision {gcheck['revision']}): "
                  f"the finite-strain law at delta/2h1 = {gcheck['depth_ratio']:g} against {gcheck['points']} FEM gamma1 "
                  f"values: max |error| {100 * gcheck['max_abs']:.2f} % (at E2/E1 = {gcheck['worst'][0]:.3g}, R/2h1 = "
                  f"{gcheck['worst'][1]:.3g}: FEM {gcheck['worst'][2]:.4f}, law {gcheck['worst'][3]:.4f}), rms "
                  f"{100 * gcheck['rms']:.2f} %.", ""]
    return Section("Fit against the FEM", lines)


def resolution_sections(quick: bool, res_rows: list, a_over_h_min: float, conv_rows: list,
                        h_rows: list) -> list[Section]:
    """The resolution of the static FEM, its convergence and penalty check, and the limits (Hertz as delta -> 0)."""
    window_level = WINDOW_LEVELS[preset_name(quick)]
    pen = UF.window_settings(static_case(*FIG12_STATIC_PAIR), max(UF.WINDOWS[quick]), quick, "small",
                             "paraboloid").penalty_factor        # the convergence runs' (check_points)
    s_check, s_1pct = [r["s_check"] for r in h_rows], [r["s_1pct"] for r in h_rows]
    tol = percent(LIMIT_TOL)
    hertz_tab = [(f"{r['modulus_ratio']:.3g}", f"{r['radius_ratio']:.3g}", f"{r['nu1']:g}", f"{r['x_min']:.2g}",
                  f"{r['fem_at_min']:.4f}", f"{r['law_at_min']:.4f}",
                  "n/a" if not np.isfinite(r["fem_at_1e3"]) else f"{r['fem_at_1e3']:.4f}", f"{r['law_at_1e3']:.4f}",
                  f"{r['x_1pct']:.2g}") for r in h_rows]
    return [Section("Resolution", [
            f"Each case is solved in depth windows (separate solves, each with its own mesh; fem.static's load steps are "
            f"uniform and its fine zone follows a_max = sqrt(2 R delta_max)); contact element h = min(a_max/"
            f"{window_level.cells_across}, 2h1/{FILM_CELLS}). Elements across the FEM contact radius a at the FIRST "
            "(smallest) load step of each window:", "",
            md_table(res_rows, ["window delta_max/2h1", "h/(2h1)", "smallest delta/2h1 (first step)",
                                "min a/h at the first step", "max a/h at the first step"]), "",
            f"Smallest depth of the fit: delta/2h1 = {min(r['x_min'] for r in h_rows):.2g}; fewest elements across a at "
            f"any first step: {a_over_h_min:.1f}.", "",
            f"Convergence and penalty at (E2/E1, R/2h1) = {pair_text(FIG12_STATIC_PAIR)} (the Fig. 12 case), small "
            "strain: F at the first and the last load step of the shallowest and the deepest window, contact element "
            "a_max/" + "/".join(str(c) for c in CONVERGENCE_CELLS[quick]) + f" (penalty {pen:g} E1'/h follows h):", "",
            md_table(conv_rows, ["window", "step", "F [N] (coarse / fit / fine)", "a/h", "last change", "observed order",
                                 "penalty x 10 (at the fit's mesh)"]), ""]),
            Section("Limits", [
            f"Hertz as delta -> 0: FEM and law at the smallest FEM depth of each case and at delta/2h1 = "
            f"{depth_text(HERTZ_CHECK_DEPTH)}; the depth below which the law is within {tol} of Hertz. The first correction is "
            "linear in s = a_H/(2h1) (in the FEM points and in the law, Phi = 1 + (a_1 - b_1) s + ...), so at "
            f"delta/2h1 = {depth_text(HERTZ_CHECK_DEPTH)} (s = sqrt({depth_text(HERTZ_CHECK_DEPTH)} R/2h1) = {min(s_check):.2g} to "
            f"{max(s_check):.2g} over the grid) F is several % above Hertz: Hertz to {tol} needs s of about "
            f"{min(s_1pct):.2g} to {max(s_1pct):.2g}.", "",
            md_table(hertz_tab, ["E2/E1", "R/2h1", "nu1", "smallest delta/2h1", "FEM F/F_H there", "law there",
                                 f"FEM F/F_H at {depth_text(HERTZ_CHECK_DEPTH)}", f"law at {depth_text(HERTZ_CHECK_DEPTH)}",
                                 f"law within {tol} of Hertz below delta/2h1"]), ""])]


def impact_section(d: dict, rows: list[dict], impact_caption: str, vtext: str, vok, pl_rows: list,
                   conv12: list) -> Section:
    """The unified impact model against the FEM of Fig. 12: the table, the verdict, the plate's share of the error
    and the FEM's convergence."""
    imp_rows = [(f"{r['v0']:.4g}", f"{r['v0'] / d['vcr']:.3g}", r["regime"], f"{r['x_fem']:.4f}", f"{r['fem'] * 1e6:.4f}",
                 f"{r['deep_ode'] * 1e6:.4f}", f"{r['shallow_ode'] * 1e6:.4f}", f"{r['unified'] * 1e6:.4f}",
                 f"{r['unified_zener'] * 1e6:.4f}", pct(r["err_deep_ode"], 1), pct(r["err_shallow_ode"], 1),
                 pct(r["err_unified"], 2), pct(r["err_unified_zener"], 2),
                 pct(r["err_deep"], 1), f"{r['a_fem'] / r['h']:.1f}") for r in rows]
    return Section("The unified impact model against the FEM of Fig. 12", [
            "unified = the small-strain law on the FEM-tabulated plate (analytic.unified_plate.solve_unified_plate, "
            "docs/unified-model.md); unified-zener = the same law in Zener's Eq. (4) (analytic.unified.solve_unified, "
            "DOP853, events at d' = 0 and "
            "d = 0); deep = Eq. (15) and shallow = Eq. (10) solved by the same adaptive integrator (the closed fits of "
            f"Table 1 are in the last error column). V_cr = {d['vcr']:.5f} m/s (Eq. 61). FEM: {impact_caption}.", "",
            md_table(imp_rows, ["V0 [m/s]", "V0/V_cr", "regime (Eq. 61)", "FEM d_m/2h1", "FEM d_m [um]", "deep [um]",
                                "shallow [um]", "unified [um]", "unified-zener [um]", "deep error", "shallow error",
                                "unified error", "unified-zener error",
                                "deep (fit, Eq. 23) error", "FEM a/h"]), "",
            f"Verdict: {vtext} -> **{verdict(vok, NOT_AVAILABLE)}**.", "",
            f"Where unified-zener's error comes from: the law is the static F(delta) of a plate {PLATE_DEPTH_FACTOR:g} "
            f"a_max thick with its bottom fixed (the calibration's convention, Appendix A1; at this case "
            f"{static_case(*FIG12_STATIC_PAIR).plate_thickness * 1e3:.3g} mm), while the impact FEM's "
            "depth is the sphere displacement minus the plate-midplane deflection (Zener's Eq. 4). Static FEM at the "
            f"Fig. 12 case with the Fig. 12 plate ({PLATE_VARIANTS[0] * 1e3:g} mm) and with its upper half "
            f"({PLATE_VARIANTS[1] * 1e3:g} mm), bottom fixed, against the "
            "calibration's plate at the same depths (small strain, the fit's mesh):", "",
            md_table(pl_rows, ["plate [mm]", "calibration plate [mm]", "delta/2h1", "F / F(calibration plate) - 1"]), "",
            "Convergence of the FEM (lowest speed):", "",
            convergence_table(conv12, "case", level_header(d["levels"])), "",
            d["runs"].provenance(), ""])


def closing_sections(t0: float, times: tuple, fitted: dict, cres, d: dict, data: dict) -> list[Section]:
    """Where the rest is, and the run times: `times` (fit, static checks, impact) of this invocation since t0, and
    the FEM solve times stored in the runs."""
    t_fit, t_checks, t_impact = times
    wall = time.perf_counter() - t0
    static_times = [w["time"] for cv in fitted["curves"].values() for c in cv for w in c["windows"]]
    static_times += [float((r.get("timings") or {}).get("total", 0.0)) for r in cres if r is not None]
    static_time, static_solves = float(np.nansum(static_times)), len(static_times)
    dynamic_time = float(sum(r.timings.get("total", 0.0) for r in d["runs"].outcome.runs() if r is not None))
    return [Section("Elsewhere", [
            "- The error map of the four impact models over (V0, h2), and the checks on the Fig. 4 cases and along "
            "the lambda sweep: verification/studies/model_errors.py (results/model_errors/report.md); its table is "
            "what `coatimpact predict` recommends a model from (analytic/recommend.py).",
            f"- Not done: delta/2h1 = 0.6 (the law is fitted to "
            f"{data['settings']['small/paraboloid']['ranges']['depth_ratio'][1]:g}; beyond it predict warns).", ""]),
            Section("Run times", [
            f"fit sweeps and fit {t_fit:.0f} s, static checks {t_checks:.0f} s, Fig. 12 FEM and impact models "
            f"{t_impact:.0f} s, total {wall:.0f} s (this invocation; stored runs are reused). The FEM solve times "
            f"stored in the runs (when they were computed): static {static_time:.0f} s over {static_solves} solves, "
            f"dynamic {dynamic_time:.0f} s over {len(d['points'])} runs. Static sweeps: " + "; ".join(data["runs"].values()),
            ""])]

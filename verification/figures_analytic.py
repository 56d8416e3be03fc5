"""`coatimpact figures-analytic` (make figures-analytic): the paper's analytic figures, their data (HDF5) and
claim tables.

Fig. 3 (a, b), Fig. 5, Fig. A4, Fig. A5 (analytic curves), Fig. A6, Fig. A7, Fig. 7,
Fig. 10 (analytic and fit curves); claims.md and table_a2.md; summary.json (coatimpact.runs.summary).
"""
from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section, render
from coatimpact.analytic.fits import energy_loss_eq56
from coatimpact.analytic.ham import HAM_NODES, HAMSolution, power_series_coefficients, small_parameter_expansion
from coatimpact.analytic.ode import REFERENCE_RTOL, solve_reference, solve_rk4
from coatimpact.analytic.table_a2 import table_a2_check, table_a2_summary
from coatimpact.runs.summary import FAILS, HOLDS
from coatimpact.verification.claims import claims, markdown_table, sweep
from coatimpact.verification.figures import (FIGA7_PANELS, HistoryPanel, LambdaPanel, Series,
                                             draw_fig7, draw_fig10, draw_figA5, draw_figA6, draw_figA7)
from coatimpact.runs.text import save
from coatimpact.runs.summary import write_findings
from coatimpact.runs.store import write_group
from coatimpact.runs.summary import JobHeading, write_summary

#: The HAM orders the paper draws (Figs. 4, 5, 7, 8, A4-A6): (order, label, matplotlib line style); the one table of
#: the analytic figures, verify-fig4 and the Fig. 8(a) study.
ORDERS = ((0, "HAM 0th", ":"), (1, "HAM 1st", "--"), (2, "HAM 2nd", "-."))
#: "0-2": the orders of ORDERS, for captions.
ORDERS_TEXT = f"{ORDERS[0][0]}-{ORDERS[-1][0]}"
#: The time step of the RK4 curves of the figures (dimensionless, units of T), as the paper's 'numerical solution'.
RK4_STEP = 0.01
#: Fig. A4's case, and the orders of its power series and small-parameter expansion.
FIGA4_LAMBDA = 0.6
POWER_SERIES_ORDER = 100
SMALL_PARAMETER_ORDER = 50
#: The job's figures (file, caption) for the summary (coatimpact.runs.summary; the paper figure is the caption's).
FIGURES = (("fig3.png", "Fig. 3: d_m against lambda, ODE vs Eq. 23, and its relative error"),
           ("fig5.png", f"Fig. 5: relative error of the HAM orders {ORDERS_TEXT} in d_m"),
           ("figA4.png", f"Fig. A4: power series, small-parameter expansion and HAM (lambda = {FIGA4_LAMBDA:g})"),
           ("figA5.png", "Fig. A5: contact force histories (analytic)"),
           ("figA6.png", "Fig. A6: F_m against lambda (analytic)"),
           ("figA7.png", "Fig. A7: t_t, t_c, t_r, eta against lambda (analytic)"),
           ("fig7.png", "Fig. 7: I_t against lambda (analytic)"),
           ("fig10.png", "Fig. 10: xi and e against lambda (analytic)"))
ODE_SETTINGS = f"DOP853 (rtol {REFERENCE_RTOL:g})"
HAM_SETTINGS = f"Clenshaw-Curtis ({HAM_NODES} nodes)"
SETTINGS = f"analytic: {ODE_SETTINGS}, RK4, HAM by {HAM_SETTINGS}"


def fig3(d, out):
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    ax[0].plot(d["lam"], d["ode_max_depth"], "k-", label="numerical (DOP853)")
    ax[0].plot(d["lam"], d["fit_max_depth"], "r--", label="Eq. (23)")
    ax[0].set(xlabel=r"$\lambda$", ylabel=r"$\bar\delta_m$", title="(a)")
    ax[0].legend()
    ax[1].plot(d["lam"], 100 * (d["fit_max_depth"] / d["ode_max_depth"] - 1), "r-")
    ax[1].set(xlabel=r"$\lambda$", ylabel="relative error of Eq. (23) [%]", title="(b)")
    save(fig, out, "fig3")


def fig5(d, out):
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for n, label, ls in ORDERS:
        ax.plot(d["lam"], 100 * (d[f"ham{n}_max_depth"] / d["ode_max_depth"] - 1), ls, label=label)
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set(xlabel=r"$\lambda$", ylabel=r"relative error of $\bar\delta_m$ [%]")
    ax.legend()
    save(fig, out, "fig5")


def figA4(out, lam=FIGA4_LAMBDA):
    ref = solve_reference(lam)
    t = np.linspace(0, ref.contact_duration, 600)
    r = solve_reference(lam, t_eval=t)
    ps = np.polynomial.Polynomial(power_series_coefficients(lam, POWER_SERIES_ORDER))
    sp = small_parameter_expansion(lam, SMALL_PARAMETER_ORDER)
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    ax.plot(t, r.depth, "k-", lw=2, label="numerical")
    ax.plot(t, ps(t), label=f"power series, {POWER_SERIES_ORDER}th order")
    ax.plot(t, sp(t), label=f"small parameter, {SMALL_PARAMETER_ORDER}th order")
    for n, label, ls in ORDERS:
        ax.plot(t, HAMSolution(lam, n, t[-1]).depth(t), ls, label=label)
    ax.set(ylim=(-0.2, 1.2), xlabel=r"$\bar t$", ylabel=r"$\bar\delta$", title=rf"Fig. A4, $\lambda$ = {lam}")
    ax.legend(fontsize=7)
    save(fig, out, "figA4")
    return dict(t=t, numerical=r.depth, power_series=ps(t), small_parameter=sp(t))


def figA5(out, lams=(0.0, 0.3, 0.6, 1.2)):
    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5))
    data, panels = {}, []
    for lam, tag in zip(lams, "abcd"):
        ref = solve_reference(lam)
        t = np.linspace(0, ref.contact_duration, 500)
        r = solve_reference(lam, t_eval=t)
        rk = solve_rk4(lam, dt=RK4_STEP)
        panels.append(HistoryPanel(
            Series(t, r.force, "numerical (DOP853)"), rk4=Series(rk.t[::20], rk.force[::20], f"RK4, dt = {RK4_STEP:g}"),
            ham=tuple(Series(t, np.maximum(HAMSolution(lam, n, t[-1]).depth(t), 0) ** 2, label)
                      for n, label, _ in ORDERS), title=rf"({tag}) $\lambda$ = {lam}"))
        data[f"lam{lam}"] = dict(t=t, force=r.force)
    draw_figA5(axes.flat, panels)
    save(fig, out, "figA5")
    return data


def lambda_curves(d, key: str, fit_label: str, title: str, ham=()) -> LambdaPanel:
    """The panel of quantity `key` against lambda: the ODE (d['ode_<key>']), the fit (d['fit_<key>']), `ham`."""
    lam = d["lam"]
    return LambdaPanel(Series(lam, d[f"ode_{key}"], "numerical"), fit=Series(lam, d[f"fit_{key}"], fit_label), ham=ham,
                       title=title)


def ham_curves(d, key: str, power: int = 1) -> tuple:
    """The HAM orders' d['ham<n>_<key>'] ** power against lambda (Fig. A6 draws the force as the depth squared)."""
    return tuple(Series(d["lam"], d[f"ham{n}_{key}"] ** power, label) for n, label, _ in ORDERS)


def figA6_A7_7_10(d, out):
    lam = d["lam"]
    fig, ax = plt.subplots(figsize=(5, 3.6))
    draw_figA6(ax, lambda_curves(d, "max_force", "Eq. (35)", "Fig. A6", ham_curves(d, "max_depth", 2)))
    save(fig, out, "figA6")

    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5))
    tt, tc = d["fit_contact_duration"], d["fit_compression_duration"]
    a7 = [lambda_curves(d, "contact_duration", "Eq. (36)", "(a)"),
          lambda_curves(d, "compression_duration", "Eq. (37)", "(b)"),
          LambdaPanel(Series(lam, d["ode_recovery_duration"], "numerical"), fit=Series(lam, tt - tc, "Eq. (36) - Eq. (37)"),
                      title="(c)"),
          LambdaPanel(Series(lam, d["ode_asymmetry"], "numerical"), fit=Series(lam, tt / tc - 1, "from Eqs. (36), (37)"),
                      title="(d)")]
    draw_figA7({key: (ax, p) for key, ax, p in zip(FIGA7_PANELS, axes.flat, a7)})
    save(fig, out, "figA7")

    fig, ax = plt.subplots(figsize=(5, 3.6))
    draw_fig7(ax, lambda_curves(d, "total_impulse", "Eq. (43)", "Fig. 7 (FEM points: make verify-fig4)",
                                ham_curves(d, "total_impulse")))
    save(fig, out, "fig7")

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    small = lam < 0.2
    xi = lambda_curves(d, "energy_loss", "Eq. (54)", "(a)")
    draw_fig10({"energy_loss": (axes[0], replace(xi, small_lambda=Series(lam[small], energy_loss_eq56(lam[small]), "Eq. (56)"))),
                "restitution": (axes[1], lambda_curves(d, "restitution", "Eq. (55)", "(b)"))})
    save(fig, out, "fig10")


def table_a2_markdown() -> str:
    """table_a2.md: Table A2 recomputed (`table_a2_report`, rendered)."""
    return render(table_a2_report())


def table_a2_report() -> Report:
    """Table A2 recomputed with Eq. (63)'s gamma and with gamma = 1, each row flagged where neither gives the printed
    lambda."""
    rows = table_a2_check()
    t2 = table_a2_summary(rows)
    lines = ["| printed lambda | h2 [mm] | V0 [m/s] | gamma | lambda, Eq. 19 | difference | lambda, Eq. 19 with gamma = 1 "
             "| difference | flag |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['printed_lambda']:.2f} | {r['h2_mm']} | {r['V0']} | {r['gamma']:.4f} | "
                     f"{r['recomputed_lambda']:.4f} | {100 * r['relative_difference']:+.3f} % | "
                     f"{r['recomputed_lambda_gamma1']:.4f} | {100 * r['relative_difference_gamma1']:+.4f} % | "
                     f"{'NOT REPRODUCED' if r['flagged'] else ''} |")
    which = ("the printed lambdas were computed with gamma = 1, not with Eq. (63)'s gamma"
             if t2["used_gamma_one"] else "the printed lambdas are consistent with Eq. (63)'s gamma")
    return Report("Table A2 recomputed (Table A1 materials, R = 0.9 mm, 2h1 = 0.1 mm)", (Section("Table A2", [
            f"gamma = gamma1(18, 9) gamma2(0.21, 0.21) = {t2['gamma']:.4f} (Eqs. 63, 64). A row is flagged when neither "
            "recomputation, rounded to the table's two decimals, gives the printed lambda. Of the "
            f"{t2['reproduced']} reproduced rows, the largest difference is {100 * t2['max_dev_our_gamma']:.3f} % with "
            f"Eq. (63)'s gamma (gamma^(1/3) - 1 = {100 * t2['gamma_cube_root_shift']:.3f} %) and "
            f"{100 * t2['max_dev_gamma_one']:.4f} % with gamma = 1: {which}.", "", *lines], heading=""),))


def claims_report(rows) -> Report:
    """claims.md: the paper's FEM-free claims, measured (`rows`: verification.claims.claims)."""
    return Report("The paper's FEM-free claims, measured", (Section("Claims", [
        f"Reference: adaptive DOP853 solution of Eq. (15) (rtol {REFERENCE_RTOL:g}) with event detection.", "",
        markdown_table(rows).rstrip("\n")], heading=""),))


def analytic_findings(rows) -> list[str]:
    """One statement per claim with a verdict (the measured-only rows stay in claims.md)."""
    return [f"{r['claim']} ({r['where']}; paper: {r['paper']}): ours {r['ours']} -> **{r['verdict']}**"
            for r in rows if r["verdict"] in (HOLDS, FAILS)]


def add_arguments(ap) -> None:
    """The options of `coatimpact figures-analytic`."""
    ap.add_argument("--out", default="results/analytic", help="output folder (default results/analytic)")


def main(argv=None) -> int:
    """The job on a parser of its own (tests); the command line is `coatimpact figures-analytic`."""
    return job_main(sys.modules[__name__], argv)


def run(args, ap) -> int:
    """The job with parsed options (add_arguments); `ap`, its parser, is not needed."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    d = sweep()
    fig3(d, out)
    fig5(d, out)
    a4 = figA4(out)
    a5 = figA5(out)
    figA6_A7_7_10(d, out)
    h5 = out / "analytic.h5"
    write_group(h5, "lambda_sweep", d, {"description": "reference ODE, fits and HAM scalars vs lambda",
                                        "ode": ODE_SETTINGS, "ham": HAM_SETTINGS}, mode="w")
    write_group(h5, "figA4", a4, {"lam": FIGA4_LAMBDA})
    for k, v in a5.items():
        write_group(h5, f"figA5/{k}", v, {})
    rows = claims(d)
    (out / "claims.md").write_text(render(claims_report(rows)))
    (out / "table_a2.md").write_text(table_a2_markdown())
    write_findings(out, "Analytic claims (results/analytic/claims.md)", "make figures-analytic", analytic_findings(rows))
    write_summary(out, JobHeading("analytic", "Analytic figures and claims", "make figures-analytic", "default"),
                  [dict(file=f, caption=c) for f, c in FIGURES if (out / f).exists()],
                  [dict(r, evidence="claims.md") for r in rows], SETTINGS)
    print(markdown_table(rows))
    print(f"wrote figures, {h5}, claims.md and table_a2.md to {out}/")
    return 0

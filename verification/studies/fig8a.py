"""Fig. 8: the sphere's velocity history (a), FEM against the ODE and HAM of orders 0-2, for the four Fig. 4
cases (lambda = 0.1, 0.3, 0.6, 1.2); and the centre deflection (b) against the HAM's first order.

Theory (Sec. 3.2): V/V0 = 1 - I(t) (Eq. 45) with I the dimensionless impulse of the contact force (Eq. 41); the
ODE's I is exact, the HAM's is the integral of F = max(d_n, 0)^2 up to the HAM's own separation. The plate centre
moves by U = alpha I (Eqs. 46, 47). FEM: the sphere velocity and the plate-midplane deflection at the axis.

The FEM runs are verify-fig4's (verification.fig4_cases.fig4_points: the same points, hence the same store keys):
`--fig4-runs` points at its run folder and the stored runs are copied (and verified) instead of recomputed;
missing ones are run here.
The convergence evidence is verify-fig4's three resolutions of every case; the comparison uses the finest.
"""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from scipy.integrate import cumulative_trapezoid

from coatimpact.analytic.ham import HAMSolution
from coatimpact.analytic.ode import solve_reference
from coatimpact.analytic.plate import time_scale, zener_alpha_eq7
from coatimpact.verification.fig4_cases import FIG4_LAMBDAS, fig4_case, fig4_points, resolutions
from coatimpact.verification.figures_analytic import ORDERS
from coatimpact.verification.figures import Series, draw_fig8b
from coatimpact.verification.studies.common import (Summary, convergence_rows, convergence_table, out_folder,
                                         add_study_arguments, prepared, run_points, settings_text, size_header)
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.fem.results import ImpactRun
from coatimpact.runs.summary import NOT_AVAILABLE, verdict
from coatimpact.runs.text import md_table, save, wrap
from coatimpact.runs.sweep import SweepPoint  # noqa: F401  (type of the points)

NAME = "fig8a"
#: Sec. 3.2: "the 1st-order solution ... relative error to FEM results less than 3 %" (Fig. 8b).
FIG8B_BOUND = 0.03
COARSE_LAMBDAS = (0.1, 1.2)


def fig4_levels(preset: str):
    """verify-fig4's resolutions (contact size [m], steps per t_t), coarse to fine; the coarse preset has one (the
    quick preset's coarsest)."""
    return resolutions(preset)


def fig8_points(preset: str) -> list[SweepPoint]:
    """verify-fig4's FEM points (verification.fig4_cases.fig4_points): every Fig. 4 case at its three resolutions and
    the rigid-base lambda -> 0 run (its outer-radius check and the static chain points are not needed here). The coarse preset keeps
    COARSE_LAMBDAS at the coarsest quick level."""
    P = fig4_points(preset != "default")
    if preset == "coarse":
        h, n = fig4_levels("coarse")[0]
        return [P.impact[lam, (h, n)] for lam in COARSE_LAMBDAS]
    return [p for p in P.points if p is not P.outer_radius and all(p is not q for q in P.static.values())]


def ham_velocity(lam: float, order: int, t: np.ndarray, t_end: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(V/V0 = 1 - I, I, e) of the order-n HAM on t (I integrated up to the HAM's separation, then constant)."""
    h = HAMSolution(lam, order, t_end)
    tt = h.contact_duration()
    tt = t_end if not np.isfinite(tt) else tt
    grid = np.linspace(0, t_end, 4001)
    F = np.where(grid <= tt, np.maximum(h.depth(grid), 0.0) ** 2, 0.0)
    I = np.interp(t, grid, cumulative_trapezoid(F, grid, initial=0.0))
    return 1.0 - I, I, float(np.interp(tt, grid, cumulative_trapezoid(F, grid, initial=0.0)) - 1.0)


def velocity_error(run: ImpactRun, case, lam: float) -> float:
    """max |V_FEM - V_ODE| / V0 over the FEM's first contact (Eq. 45 with the ODE's impulse)."""
    T, ref = time_scale(case), solve_reference(lam)
    t = run.t / T
    window = t <= run.scalars.contact_duration / T
    ode = solve_reference(lam, t_eval=np.clip(t[window], 0, ref.contact_duration))
    v_ode = np.where(t[window] <= ref.contact_duration, ode.sphere_velocity, -ref.restitution)
    return float(np.max(np.abs(run.history["sphere_velocity"][window] / case.impact_velocity - v_ode)))


def compute(preset: str, out: Path, workers: int, fig4_runs: Path | None) -> dict:
    points, P = fig8_points(preset), fig4_points(preset != "default")
    seeds = [fig4_runs] if fig4_runs else [out_folder("fig4", preset) / "runs"]
    runs = run_points(points, out / "runs", workers, seeds=seeds)
    levels = fig4_levels(preset)
    lams = COARSE_LAMBDAS if preset == "coarse" else FIG4_LAMBDAS
    cases = {lam: fig4_case(lam)[0] for lam in lams}
    per = {}
    for lam in lams:
        case = cases[lam]
        T, v0 = time_scale(case), case.impact_velocity
        lev = [runs[P.impact[lam, (h, n)]] for h, n in levels]
        fine = lev[-1]
        ref = solve_reference(lam)
        item = dict(case=case, levels=lev, fine=fine, ref=ref, T=T)
        if fine is not None:
            t = fine.t / T
            tt_fem = fine.scalars.contact_duration / T
            v_fem = fine.history["sphere_velocity"] / v0
            ode = solve_reference(lam, t_eval=np.clip(t, 0, ref.contact_duration))
            v_ode = np.where(t <= ref.contact_duration, ode.sphere_velocity, -ref.restitution)
            i_ode = np.where(t <= ref.contact_duration, ode.impulse, ref.total_impulse)
            window = t <= tt_fem
            item.update(t=t, v_fem=v_fem, v_ode=v_ode, tt_fem=tt_fem, window=window,
                        err={"ODE": float(np.max(np.abs(v_ode - v_fem)[window]))},
                        e={"FEM": fine.scalars.restitution, "ODE": ref.restitution})
            t_end = max(1.4 * ref.contact_duration, 1.05 * float(t[-1]))
            a = zener_alpha_eq7(case)
            u_fem = -fine.history["midplane_displacement_axis"] / (a * case.sphere_mass * v0)
            u_end = float(np.interp(tt_fem, t, u_fem))
            item.update(u_fem=u_fem, i_ode=i_ode, u_end=u_end)
            for n, label, _ in ORDERS:
                v, i_ham, e = ham_velocity(lam, n, np.clip(t, 0, t_end), t_end)
                item[f"v_ham{n}"] = v
                item["err"][label] = float(np.max(np.abs(v - v_fem)[window]))
                item["e"][label] = e
                if n == 1:
                    item["u_ham1"] = i_ham
                    item["fig8b_max"] = float(np.max(np.abs(i_ham - u_fem)[window]) / u_end)
                    item["fig8b_end"] = float(abs(np.interp(tt_fem, t, i_ham) / u_end - 1))
        per[lam] = item
    rigid = runs[P.rigid_base] if preset != "coarse" else None     # the coarse preset has no rigid-base run
    return dict(points=points, runs=runs, levels=levels, lams=lams, per=per, rigid=rigid, preset=preset)


def plot(d: dict, out: Path) -> list[tuple[str, str]]:
    lams = d["lams"]
    ncol = 2
    nrow = (len(lams) + 1) // 2
    fig, axes = plt.subplots(nrow, ncol, figsize=(10, 3.7 * nrow), squeeze=False)
    for ax, lam, tag in zip(axes.flat, lams, "abcd"):
        it = d["per"][lam]
        ref = it["ref"]
        t = np.linspace(0, 1.25 * ref.contact_duration, 500)
        ode = solve_reference(lam, t_eval=np.clip(t, 0, ref.contact_duration))
        ax.plot(t, np.where(t <= ref.contact_duration, ode.sphere_velocity, -ref.restitution), "k-", lw=2.2,
                label="numerical (Eq. 45, DOP853)")
        for n, label, ls in ORDERS:
            ax.plot(t, ham_velocity(lam, n, t, max(1.4 * ref.contact_duration, t[-1]))[0], ls, label=label)
        if "t" in it:
            ax.plot(it["t"], it["v_fem"], "r-", lw=1.3, label="FEM (sphere velocity)")
            ax.axvline(it["tt_fem"], color="r", lw=0.5, ls=":")
        ax.axhline(0, color="0.7", lw=0.5)
        ax.set(xlim=(0, t[-1]), xlabel=r"$\bar t = t/T$", ylabel=r"$\bar V = V/V_0$",
               title=rf"({tag}) $\lambda$ = {lam}")
        if tag == "a":
            ax.legend(fontsize=7)
    for ax in axes.flat[len(lams):]:
        ax.axis("off")
    h, n = d["levels"][-1]
    s = d["points"][len(d["levels"]) - 1].settings
    caption = (f"Fig. 8(a) layout: sphere velocity, FEM vs Eq. 45 with the ODE and HAM orders 0-2 (the Fig. 4 cases). "
               f"FEM {settings_text(s)}; convergence over h = "
               + " / ".join(f"{hh * 1e3:g}" for hh, _ in d["levels"]) + " mm (report.md)")
    f1 = save(fig, out, "fig8a", wrap(caption))

    fig, ax = plt.subplots(figsize=(7, 4.5))
    per = [(lam, d["per"][lam]) for lam in lams if "t" in d["per"][lam]]
    draw_fig8b(ax, [(Series(it["t"], it["u_fem"], f"FEM lambda = {lam}"),
                     Series(it["t"], it["u_ham1"], f"HAM 1st, lambda = {lam}")) for lam, it in per],
               "Fig. 8(b): plate-centre deflection, FEM (solid) vs HAM 1st order (Eq. 47)")
    caption_b = f"Fig. 8(b): centre deflection, FEM vs the 1st-order HAM impulse (Eq. 47). FEM {settings_text(s)}"
    f2 = save(fig, out, "fig8b_ham1", wrap(caption_b))
    return [(f1, caption), (f2, caption_b)]


def report(d: dict, summary: Summary) -> Report:
    """report.md of the job (its claims added to `summary` first)."""
    lams, per = d["lams"], d["per"]
    err_rows, e_rows, conv_rows = [], [], []
    for lam in lams:
        it = per[lam]
        if "err" not in it:
            continue
        err_rows.append((f"{lam}", *(f"{it['err'][k]:.4f}" for k in ("ODE", *[lab for _, lab, _ in ORDERS]))))
        e_rows.append((f"{lam}", *(f"{it['e'][k]:.4f}" for k in ("FEM", "ODE", *[lab for _, lab, _ in ORDERS])),
                       f"{100 * it['fig8b_max']:.2f} %", f"{100 * it['fig8b_end']:.2f} %"))
        rows, _ = convergence_rows(f"{lam}", it["levels"], (
            ("restitution", "e"), (lambda r, lam=lam, c=it["case"]: velocity_error(r, c, lam), "max |V - V_ODE|/V0"),
            ("total_impulse", "I_t [N s]")), d["levels"])
        conv_rows += rows
    es = [per[lam]["e"]["FEM"] for lam in lams if "e" in per[lam]]
    have = len(es) == len(lams)
    mono = have and all(b < a for a, b in zip(es, es[1:]))
    summary.claim("As lambda increases, the rebound velocity of the sphere becomes smaller", "Sec. 3.2, Fig. 8(a)",
                  "decreases", "FEM e = " + ", ".join(f"{e:.4f}" for e in es) + f" at lambda = {', '.join(map(str, lams))}"
                  if have else "runs failed", verdict(mono if have else None, NOT_AVAILABLE))
    f8b = [per[lam]["fig8b_max"] for lam in lams if "fig8b_max" in per[lam]]
    summary.claim("The 1st-order HAM gives the plate-centre deflection within 3 % of the FEM", "Sec. 3.2, Fig. 8(b)",
                  "< 3 %", ("max |U_HAM1 - U_FEM| over the contact / U_FEM(t_t): "
                            + ", ".join(f"{100 * x:.1f} %" for x in f8b)) if f8b else "runs failed",
                  verdict(max(f8b) < FIG8B_BOUND if len(f8b) == len(lams) else None, NOT_AVAILABLE))
    rigid = d["rigid"]
    if rigid is not None:
        e0 = rigid.scalars.restitution
        summary.claim("lambda = 0 (Conway, rigid base): the restitution is 1", "Sec. 3.2, Fig. 8(a)", "e = 1",
                      f"FEM film on a fixed rigid base: e = {e0:.4f}", verdict(abs(e0 - 1) < 0.01, NOT_AVAILABLE))
    best = {lam: min((k for k in per[lam]["err"]), key=lambda k: per[lam]["err"][k]) for lam in lams if "err" in per[lam]}
    summary.statements.append("Sphere velocity, max |V - V_FEM|/V0 over the contact: " + "; ".join(
        f"lambda = {lam}: ODE {per[lam]['err']['ODE']:.3f}, HAM 0/1/2 "
        + "/".join(f"{per[lam]['err'][lab]:.3f}" for _, lab, _ in ORDERS) for lam in lams if "err" in per[lam]))
    title = f"Fig. 8(a): sphere velocity by FEM, ODE and HAM -- {summary.preset} preset"
    return Report(title, (
        Section("Overview", [
             "FEM runs: verify-fig4's (same store keys; " + d["runs"].provenance() + ")", "",
             f"FEM settings (finest level, compared): {settings_text(d['points'][len(d['levels']) - 1].settings)}.", ""], heading=""),
        summary.claims_section(["",
             "The FEM's U is the plate-midplane deflection at the axis: besides Zener's plate deflection (a point force "
             "on an infinite plate, Eq. 46) it contains the local compression of the upper half of the plate under the "
             "contact pressure, which Zener's model does not have.", ""]),
        Section("Velocity history: max |V/V0 - V_FEM/V0| over the FEM's first contact", [
             md_table(err_rows, ["lambda", "ODE (Eq. 45)", *[lab for _, lab, _ in ORDERS]]), "",
             "Closest to the FEM: " + ", ".join(f"lambda = {lam}: {k}" for lam, k in best.items()) + ".", ""]),
        Section("Restitution e = -V(t_t)/V0 and the Fig. 8(b) comparison", [
             md_table(e_rows, ["lambda", "FEM", "ODE", *[lab for _, lab, _ in ORDERS],
                               "Fig. 8b: max |U_HAM1 - U_FEM| / U_FEM(t_t)", "at t_t"]), ""]),
        Section("Convergence (verify-fig4's resolutions)", [
             convergence_table(conv_rows, "lambda", size_header(d["levels"])), ""]),
        Section("Re-contact", [d["runs"].recontact(), ""])))


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)
    ap.add_argument("--fig4-runs", type=Path, default=None,
                    help="verify-fig4's run folder to reuse (default results/fig4[-quick]/runs)")


def run(args, ap) -> int:
    """The study with parsed options (add_arguments); `ap`, its parser, is not needed."""
    args = prepared(args, NAME)
    summary = Summary(NAME, "Fig. 8: sphere velocity and centre deflection", f"coatimpact study {NAME}",
                      args.preset, args.out)
    d = compute(args.preset, args.out, args.workers, args.fig4_runs)
    summary.failures = d["runs"].failures
    for f, cap in plot(d, args.out):
        summary.figure(f, cap)
    summary.settings = settings_text(d["points"][len(d["levels"]) - 1].settings)
    return summary.write(report(d, summary))


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study fig8a`."""
    return job_main(sys.modules[__name__], argv)

"""The figures of `make verify-fig4`: Fig. 4 and Fig. A5's layout, Figs. 7, 8(b), 10 with FEM points, Fig. 9.

Each is drawn by the paper figure's own function (verification.figures): `depth_panel` and `force_panel` are one
case's panels of Fig. 4 (contact depth by the ODE, RK4, the HAM orders and the finest FEM run) and of Fig. A5
(contact force; `save_depth_and_force` saves both), `plot_fig7_8_10` puts the FEM's I_t (Fig. 7, Eq. 43) and e
(Fig. 10(b), Eq. 55) on the theory and its plate-centre deflection on Eq. 47 (Fig. 8(b)), `plot_fig9` the plate
deflection at the probe radii against Eqs. (50) and (48).
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.contact import deep_stiffness
from coatimpact.analytic.deflection import deflection_convolution, deflection_dimensionless
from coatimpact.analytic.fits import restitution_eq55, total_impulse_eq43
from coatimpact.analytic.ode import solve_reference
from coatimpact.analytic.plate import bending_stiffness, time_scale, zener_alpha_eq7
from coatimpact.verification.fig4_cases import FIG4_LAMBDAS, PROBE_RADII, Fig4Points
from coatimpact.verification.fig4_compare import fem_dimensionless
from coatimpact.verification.figures import (HistoryPanel, LambdaPanel, Series, draw_fig4, draw_fig7, draw_fig8b,
                                             draw_fig10, draw_figA5)
from coatimpact.verification.figures_analytic import ORDERS, RK4_STEP


#: Fig. A5's panels (b)-(d) in the paper's layout ((a) is the film on a rigid base, lambda -> 0).
A5_TAGS = {0.3: "b", 0.6: "c", 1.2: "d"}


def depth_panel(T: dict, case, fine, title: str) -> HistoryPanel:
    """Fig. 4's panel of one case: the ODE, RK4, the HAM orders and the three depths of the finest FEM run."""
    fem = ()
    if fine is not None:
        tb, dd = fem_dimensionless(fine, case)
        fem = (Series(tb, dd["depth_plate"], "FEM: s - U (compared)"),
               Series(tb, dd["film_compression"], "FEM: film compression"),
               Series(tb, dd["depth_from_force"], "FEM: sqrt(F/k)"))
    return HistoryPanel(Series(T["t"], T["ref"].depth, "numerical (DOP853)"),
                        rk4=Series(T["rk4"].t[::25], T["rk4"].depth[::25], f"RK4 (dt = {RK4_STEP:g})"),
                        ham=tuple(Series(T["t"], T[f"ham{n}"], label) for n, label, _ in ORDERS), fem=fem,
                        title=title, xlim=(0, T["t"][-1]))


def force_panel(T: dict, case, run, title: str, labels=("numerical", "FEM")) -> HistoryPanel:
    """Fig. A5's panel of one case: the force of the ODE and of the HAM orders (the depth squared) and the FEM
    force, in units of k^(1/3) m_s^(2/3) V0^(4/3); `labels`: the ODE's and the FEM's."""
    fem = ()
    if run is not None:
        kf = deep_stiffness(case) ** (1 / 3) * case.sphere_mass ** (2 / 3) * case.impact_velocity ** (4 / 3)
        fem = (Series(run.t / time_scale(case), run.history["contact_force"] / kf, labels[1]),)
    return HistoryPanel(Series(T["t"], np.maximum(T["ref"].depth, 0) ** 2, labels[0]),
                        ham=tuple(Series(T["t"], np.maximum(T[f"ham{n}"], 0) ** 2, label) for n, label, _ in ORDERS),
                        fem=fem, title=title, xlim=(0, T["t"][-1]))


def save_depth_and_force(out, depth_panels, force_panels, evidence) -> None:
    """fig4.png (Fig. 4) and figA5_fem.png (Fig. A5's layout) from their panels."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    figF, axesF = plt.subplots(2, 2, figsize=(10, 7.5))
    draw_fig4(axes.flat, depth_panels)
    draw_figA5(axesF.flat, force_panels)
    fig.suptitle("Fig. 4: contact depth; " + evidence, fontsize=8)
    figF.suptitle("Fig. A5 layout: contact force; " + evidence, fontsize=8)
    for f_, name in ((fig, "fig4"), (figF, "figA5_fem")):
        f_.tight_layout()
        f_.savefig(out / f"{name}.png", dpi=130)
        plt.close(f_)


def deflection_curves(cases, th, runs, P: Fig4Points, res_pair) -> list[tuple[Series, Series]]:
    """Fig. 8(b)'s (FEM, Eq. 47) pairs: the finest run's plate-centre deflection U/(alpha m_s V0) of each Fig. 4
    case, and the ODE's impulse I(t) (its total after the contact)."""
    curves = []
    for lam in FIG4_LAMBDAS:
        fine = runs.run(P.impact[lam, res_pair[-1]])
        if fine is None:
            continue
        case = cases[lam]
        a, tb = zener_alpha_eq7(case), fine.t / time_scale(case)
        ref = solve_reference(lam, t_eval=np.clip(tb, 0, None))
        scalars = th[lam]["ref_scalars"]
        curves.append((Series(tb, -fine.history["midplane_displacement_axis"] / (a * case.sphere_mass * case.impact_velocity),
                              f"FEM lambda={lam}"),
                       Series(tb, np.where(tb <= scalars["contact_duration"], ref.impulse, scalars["total_impulse"]))))
    return curves


def plot_fig7_8_10(out, cases, th, runs, P: Fig4Points, res_pair, fem_scalars, evidence) -> None:
    """FEM points on Fig. 7 (I_t), Fig. 10b (e) and the plate-centre deflection of Fig. 8b (Eq. 47)."""
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    lamg = np.linspace(0, 1.3, 60)
    ode_e = np.array([solve_reference(l).restitution for l in lamg])
    lams = list(fem_scalars)
    impulse = [s.total_impulse / (cases[lam].sphere_mass * cases[lam].impact_velocity) for lam, s in fem_scalars.items()]
    draw_fig7(ax[0], LambdaPanel(Series(lamg, 1 + ode_e, "numerical"), fit=Series(lamg, total_impulse_eq43(lamg), "Eq. (43)"),
                                 fem=Series(lams, impulse), title="Fig. 7 (dots: FEM)"))
    draw_fig10({"restitution": (ax[1], LambdaPanel(Series(lamg, ode_e, "numerical"),
                                                   fit=Series(lamg, restitution_eq55(lamg), "Eq. (55)"),
                                                   fem=Series(lams, [s.restitution for s in fem_scalars.values()]),
                                                   title="Fig. 10(b) (dots: FEM)"))})
    draw_fig8b(ax[2], deflection_curves(cases, th, runs, P, res_pair), "Fig. 8(b): FEM (solid) vs Eq. 47 (dashed)")
    fig.suptitle(evidence, fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig7_8_10_fem.png", dpi=130)
    plt.close(fig)


def plot_fig9(out, case, fine, evidence) -> list:
    """Fig. 9: plate-midplane deflection at the probe radii, FEM vs Eq. (50) and Eq. (48) with the FEM force."""
    fig9_rows = []
    if fine is not None:
        a, D, Tt = zener_alpha_eq7(case), bending_stiffness(case), time_scale(case)
        s = fine.scalars
        It = s.total_impulse / (case.sphere_mass * case.impact_velocity)
        fig, ax = plt.subplots(figsize=(7.5, 5))
        tb = fine.t / Tt
        scale = a * case.sphere_mass * case.impact_velocity
        for j, rp in enumerate(PROBE_RADII):
            w_fem = -fine.history["midplane_displacement_probes"][:, j] / scale
            w50 = deflection_dimensionless(rp, tb, a, D, Tt, It, s.contact_duration / Tt)
            w48 = deflection_convolution(rp, fine.t[::4], fine.t, fine.history["contact_force"], a, D) / scale
            ln = ax.plot(tb, w_fem, "-", label=f"FEM r = {rp * 1e3:g} mm")
            ax.plot(tb, w50, "--", color=ln[0].get_color(), label=f"Eq. (50) r = {rp * 1e3:g} mm")
            ax.plot(tb[::4], w48, ":", color=ln[0].get_color(), label=f"Eq. (48), FEM force, r = {rp * 1e3:g} mm")
            peak = np.max(np.abs(w_fem))
            fig9_rows.append((f"{rp * 1e3:g}", f"{peak:.3f}", f"{100 * np.max(np.abs(w50 - w_fem)) / peak:.1f} %",
                              f"{100 * np.max(np.abs(w48 - w_fem[::4])) / peak:.1f} %"))
        ax.set(xlabel=r"$\bar t$", ylabel=r"$\bar\omega$", title=f"Fig. 9: V0 = {case.impact_velocity:g} m/s, "
               f"h1 = {case.h1 * 1e3:g} mm, h2 = {case.h2 * 1e3:g} mm")
        ax.legend(fontsize=6)
        fig.suptitle(evidence, fontsize=7)
        fig.tight_layout()
        fig.savefig(out / "fig9.png", dpi=130)
        plt.close(fig)

    return fig9_rows

"""`make verify-fig4`: the Fig. 4 cases (lambda = 0.1, 0.3, 0.6, 1.2) by HAM (0th/1st/2nd order),
the adaptive ODE reference, RK4 and the dynamic FEM, with the force histories (Fig. A5
layout), the plate responses (Figs. 8, 9) and the impulse/restitution points (Figs. 7, 10).

Each FEM case runs at three resolutions (contact element size h, time step and penalty k = factor E1'/h
refined together by 2) for the convergence evidence, reported with the observed order per quantity; the
comparison uses the finest. `--quick` uses fewer time steps. The exit code is non-zero when any FEM run failed
(the report is written from the runs that succeeded and lists the failed ones with their reasons).
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.runs.job import job_main
from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.contact import contact_gamma, deep_stiffness
from coatimpact.analytic.deflection import deflection_convolution, deflection_dimensionless
from coatimpact.analytic.fits import restitution_eq55, total_impulse_eq43
from coatimpact.analytic.ham import HAMSolution
from coatimpact.analytic.ode import solve_reference, solve_rk4
from coatimpact.analytic.plate import (bending_stiffness, dissipation_factor_eq19, time_scale,
                            velocity_for_dissipation_factor, zener_alpha_eq7)
from coatimpact.analytic.table_a2 import TABLE_A2
from coatimpact.fem.contact import GAPS
from coatimpact.fem.elasticity import KINEMATICS
from coatimpact.fem.dynamic import DynamicSettings
from coatimpact.fem.impact_scalars import depth_candidates
from coatimpact.meshing.sizing import (LADDERS, PAPER_CONTACT_SIZE, REFINEMENT, impact_mesh_settings,
                                       preset_name)
from coatimpact.runs.store import write_group
from coatimpact.runs.convergence import observed_order
from coatimpact.runs.summary import write_findings
from coatimpact.verification.claims import verdict as claim_verdict
from coatimpact.runs.summary import JobHeading, claim_row, write_summary
from coatimpact.runs.records import StoredImpact
from coatimpact.runs.sweep import SweepOutcome, SweepPoint, run_sweep, seed_store
from coatimpact.runs.text import describe_impact, md_table, rel_percent
from coatimpact.verification import chain
from coatimpact.verification.folders import DEFAULT_MODEL, fig4_out
from coatimpact.verification.figures_analytic import ORDERS, ORDERS_TEXT, RK4_STEP
from coatimpact.verification.figures import (HistoryPanel, LambdaPanel, Series, draw_fig4, draw_fig7,
                                             draw_fig8b, draw_fig10, draw_figA5)

FIG4_LAMBDAS = (0.1, 0.3, 0.6, 1.2)
PROBE_RADII = (1e-3, 2e-3, 4e-3)
#: The Fig. 4 case whose plate deflection away from the centre is Fig. 9.
FIG9_LAMBDA = 0.6
#: The paper's tangential penalty friction (Appendix A1: mu = 0.01; fem.friction), run on one impact.
FRICTION = 0.01
FRICTION_LABEL = f"lambda=0.6 friction={FRICTION:g}"
DEPTHS = (("depth_plate", "s - U (sphere minus plate midplane)"), ("film_compression", "film compression at axis"),
          ("depth_from_force", "sqrt(F/k)"))


def fig4_case(lam: float):
    """The Table A2 row labelled lam; if its (h2, V0) do not give lam by Eq. 19 within 1 %, V0 is recomputed
    for the printed h2 (Eq. 19: lambda ~ V0^(1/3)). Returns (case, note)."""
    row = next(r for r in TABLE_A2 if abs(r[0] - lam) < 1e-9)
    case = table_a1_case(row[1] * 1e-3, row[2])
    got = dissipation_factor_eq19(case)
    if abs(got / lam - 1) <= 0.01:
        return case, f"Table A2 row: h2 = {row[1]} mm, V0 = {row[2]} m/s (Eq. 19 gives {got:.4f})"
    v0 = velocity_for_dissipation_factor(case, lam)
    new = case.with_(impact_velocity=v0)
    return new, (f"Table A2 row h2 = {row[1]} mm, V0 = {row[2]} m/s gives lambda = {got:.3f} by Eq. 19, not {lam}; "
                 f"V0 recomputed to {v0:.3f} m/s (Eq. 19 gives {dissipation_factor_eq19(new):.4f})")


def resolutions(preset: str) -> tuple[tuple[float, int], ...]:
    """(contact element size [m], time steps per theory t_t), coarse to fine: the preset's ladder
    (meshing.sizing.LADDERS; h, dt and the penalty refined together by REFINEMENT) at the paper's element
    PAPER_CONTACT_SIZE = 2h1/10 (every Fig. 4 case has 2h1 = 0.1 mm)."""
    return LADDERS[preset].sizes(PAPER_CONTACT_SIZE)


def theory(lam: float):
    ref = solve_reference(lam)
    t = np.linspace(0, 1.25 * ref.contact_duration, 800)
    out = dict(t=t, ref=solve_reference(lam, t_eval=t), ref_scalars=ref.scalars(), rk4=solve_rk4(lam, dt=RK4_STEP))
    for n, _, _ in ORDERS:
        h = HAMSolution(lam, n, t[-1])
        tc, dm = h.max_depth()
        out[f"ham{n}"] = h.depth(t)
        out[f"ham{n}_scalars"] = dict(max_depth=dm, compression_duration=tc, contact_duration=h.contact_duration())
    return out


def fem_dimensionless(res: StoredImpact, case):
    T, v0 = time_scale(case), case.impact_velocity
    return res.t / T, {k: v / (T * v0) for k, v in depth_candidates(res.history, case).items()}


class Fig4Points(NamedTuple):
    """The points of verify-fig4 (`points`, in sweep order) and which run each is, the key its run is found by
    (SweepOutcome.run(point)): `impact[lam, (h, n)]` a Fig. 4 case at a resolution, `rigid_base` the film on a rigid
    base (case `rigid`), `outer_radius` the outer-radius check, `friction` the run with the paper's friction,
    `static[lam]` the static indentation of verification.chain; `cases`, `notes`: the Fig. 4 cases by lambda."""
    points: list
    cases: dict
    notes: dict
    rigid: object
    impact: dict
    rigid_base: SweepPoint
    outer_radius: SweepPoint
    friction: SweepPoint
    static: dict


def fig4_points(quick: bool, kinematics: str = "small", gap: str = "paraboloid") -> Fig4Points:
    """The FEM runs of verify-fig4: each Fig. 4 case at three resolutions, the rigid-base limit, an outer-radius
    check, one impact with friction and the static gamma of each case (Fig4Points)."""
    # a tail of one contact duration after separation shows the plate response (Fig. 9); the outer radius
    # 2 r_R keeps edge reflections out until about 2 t_t (checked against 4 r_R below)
    model = dict(kinematics=kinematics, gap=gap, tail_factor=1.0)
    res_pair = resolutions(preset_name(quick))
    cases, notes = {}, {}
    for lam in FIG4_LAMBDAS:
        cases[lam], notes[lam] = fig4_case(lam)
    rigid = table_a1_case(0.3e-3, 20.0).with_(plate_youngs_modulus=4e13)   # lambda -> 0: film on a rigid base
    impact = {}
    for lam in FIG4_LAMBDAS:
        for h, n in res_pair:
            impact[lam, (h, n)] = SweepPoint(cases[lam], DynamicSettings(contact_size=h, steps_per_contact=n,
                                                                         probe_radii=PROBE_RADII, **model),
                                             f"lambda={lam} h={h} n={n}")
    h, n = res_pair[-1]
    rigid_base = SweepPoint(rigid, DynamicSettings(contact_size=h, steps_per_contact=n, fixed_bottom=True,
                                                   outer_radius=4e-3, **model), "rigid base (lambda -> 0)")
    h, n = res_pair[0]
    outer = SweepPoint(cases[0.6], DynamicSettings(contact_size=h, steps_per_contact=n, radius_safety=4.0,
                                                   probe_radii=PROBE_RADII, **model), "lambda=0.6 outer radius x2")
    h, n = res_pair[-1]     # the paper's friction on one impact, at the finest resolution (beside the frictionless run)
    friction = SweepPoint(cases[0.6], DynamicSettings(contact_size=h, steps_per_contact=n, probe_radii=PROBE_RADII,
                                                      friction=FRICTION, **model), FRICTION_LABEL)
    # our gamma in the setting of the finest impact runs (verification.chain)
    fine = impact[FIG4_LAMBDAS[0], res_pair[-1]].settings
    static = {lam: SweepPoint(chain.static_case(cases[lam]), chain.static_settings(fine), f"static lambda={lam}")
              for lam in FIG4_LAMBDAS}
    points = [*impact.values(), rigid_base, outer, friction, *static.values()]
    return Fig4Points(points, cases, notes, rigid, impact, rigid_base, outer, friction, static)


#: The paper's bounds on the HAM's d_m error per order (Sec. 3.1: 3.9 %, 3.3 %, 0.9 %).
HAM_BOUNDS = (0.039, 0.033, 0.009)


def ham_error_rows(lam: float, T: dict) -> list[tuple]:
    """Rows (lambda, order, d_m error, claimed bound, verdict) of the HAM orders against the numerical reference at
    one lambda, from its theory (`theory(lam)`)."""
    ref = T["ref_scalars"]["max_depth"]
    rows = []
    for n, label, _ in ORDERS:
        err = abs(T[f"ham{n}_scalars"]["max_depth"] / ref - 1)
        rows.append((f"{lam}", label, f"{100 * err:.2f} %", f"{100 * HAM_BOUNDS[n]:.1f} %",
                     claim_verdict(err < HAM_BOUNDS[n])))
    return rows


def fem_theory_lines(fem_scalars: dict, cases: dict, th: dict) -> tuple[list[tuple[str, str]], list[float]]:
    """The FEM (finest resolution) against the ODE (Eq. 15 with the paper's gamma) per quantity: [(quantity,
    sentence)] for d_m, t_t, e, and the relative d_m errors."""
    lines, dm_errs = [], []
    for key, label, ref_key in (("max_depth_plate", "d_m", "max_depth"), ("contact_duration", "t_t", "contact_duration"),
                                ("restitution", "e", "restitution")):
        errs = []
        for lam, sfem in fem_scalars.items():
            scale = time_scale(cases[lam]) * (cases[lam].impact_velocity if key == "max_depth_plate" else 1.0)
            val = getattr(sfem, key) / (scale if key != "restitution" else 1.0)
            errs.append((lam, rel_percent(val, th[lam]["ref_scalars"][ref_key])))
            if key == "max_depth_plate":
                dm_errs.append(errs[-1][1])
        lines.append((label, "FEM vs the ODE (Eq. 15 with the paper's gamma) "
                      + ", ".join(f"{e:+.2f} % at lambda = {lam}" for lam, e in errs)))
    return lines, dm_errs


#: Where the paper makes the claims of this job.
WHERE = "Sec. 3.1, Fig. 4"


def fig4_claims(ham_rows: list[tuple], fem_lines: list[tuple[str, str]], evidence: str = "report.md") -> list[dict]:
    """Claim rows (coatimpact.runs.summary) of the job: the HAM d_m error bounds on these cases (`ham_error_rows`) and
    the FEM against the theory per quantity (`fem_theory_lines`; the paper says 'agrees' without a number)."""
    claims = [claim_row(f"HAM {order[4:]} order: d_m error below {bound} (lambda = {lam}, vs the ODE)", WHERE,
                        f"< {bound}", err, v, evidence) for lam, order, err, bound, v in ham_rows]
    claims += [claim_row(f"Fig. 4: the FEM's {label} against the theory (ODE, Eq. 15)", WHERE, "'agrees' (no number)",
                         text.strip(), claim_verdict(None), evidence) for label, text in fem_lines]
    return claims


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


def method_rows(lam, T, case, levels, res_pair) -> list[tuple]:
    """The per-method table rows of one Fig. 4 case: d_m, t_t, t_c (units of T, V0 T) and e of the numerical ODE,
    RK4, the HAM orders and the FEM at each resolution, each against the numerical ODE."""
    R = T["ref_scalars"]
    row = [("numerical (DOP853)", R["max_depth"], R["contact_duration"], R["compression_duration"], R["restitution"]),
           (f"RK4 dt = {RK4_STEP:g}", T["rk4"].max_depth, T["rk4"].contact_duration, T["rk4"].compression_duration,
            T["rk4"].restitution)]
    for n, label, _ in ORDERS:
        S = T[f"ham{n}_scalars"]
        row.append((label, S["max_depth"], S["contact_duration"], S["compression_duration"], float("nan")))
    Tt, v0 = time_scale(case), case.impact_velocity
    for (h_, n_), res in zip(res_pair, levels):
        name = f"FEM h = {h_ * 1e3:g} mm, t_t/{n_}"
        if res is not None:
            s = res.scalars
            row.append((name, s.max_depth_plate / (Tt * v0), s.contact_duration / Tt,
                         s.time_max_depth_plate / Tt, s.restitution))
    return [(f"{lam}", name, f"{dm:.4f} ({rel_percent(dm, R['max_depth']):+.2f} %)",
             f"{tt:.4f} ({rel_percent(tt, R['contact_duration']):+.2f} %)",
             f"{tc:.4f} ({rel_percent(tc, R['compression_duration']):+.2f} %)",
             "-" if np.isnan(e) else f"{e:.4f} ({rel_percent(e, R['restitution']):+.2f} %)")
            for name, dm, tt, tc, e in row]


def convergence_and_depth_rows(lam, T, case, levels) -> tuple[list, list, list]:
    """(convergence rows, their |last change|s, the depth-definition row) of one Fig. 4 case run at all three
    resolutions (observed order with the refinement ratio REFINEMENT)."""
    conv_rows, conv_changes = [], []
    for key in ("max_depth_plate", "contact_duration", "restitution", "max_force"):
        vals = [getattr(res.scalars, key) for res in levels]
        c = observed_order(*vals, ratio=REFINEMENT)
        conv_changes.append(abs(c["change"]))
        conv_rows.append((f"{lam}", key, *(f"{v:.6g}" for v in vals), f"{100 * c['change']:+.3f} %",
                          "not monotone" if c["order"] is None else f"{c['order']:.2f}",
                          "-" if c["extrapolated"] is None else f"{c['extrapolated']:.6g}"))
    s, Tt, v0 = levels[-1].scalars, time_scale(case), case.impact_velocity
    depth_row = (f"{lam}", *(f"{getattr(s, 'max_' + k) / (Tt * v0):.4f}" for k, _ in DEPTHS),
                 f"{T['ref_scalars']['max_depth']:.4f}", f"{100 * s.max_film_strain:.0f} %")
    return conv_rows, conv_changes, [depth_row]


def write_case_groups(h5, first: bool, lam, T, case, note, fine) -> None:
    """fig4.h5: the theory curves of one Fig. 4 case and its finest FEM history (`first`: a new file)."""
    write_group(h5, f"lambda_{lam}/theory", dict(t=T["t"], depth_ode=T["ref"].depth, force_ode=T["ref"].force,
                                               **{f"depth_ham{n}": T[f"ham{n}"] for n, _, _ in ORDERS}),
                dict(lam=lam, case=case.as_dict(), note=note, gamma=contact_gamma(case)),
                mode="w" if first else "a")
    if fine is not None:
        write_group(h5, f"lambda_{lam}/fem", fine.history,
                    dict(settings=fine.settings, info=fine.info, scalars=fine.scalars.as_dict()))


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
            rows, changes, depth = convergence_and_depth_rows(lam, T, case, levels)
            conv_rows, conv_changes, depth_rows = conv_rows + rows, conv_changes + changes, depth_rows + depth
        write_case_groups(h5, k == 0, lam, T, case, P.notes[lam], fine)
    # A5(a): lambda -> 0 (rigid base) against the conservative ODE
    rb = runs.run(P.rigid_base)
    force_panels.insert(0, force_panel(th0, P.rigid, rb, r"(a) $\lambda$ = 0", ("numerical, lambda = 0",
                                                                               "FEM, film on rigid base")))
    save_depth_and_force(out, depth_panels, force_panels, evidence)
    return dict(fem_scalars=fem_scalars, table_rows=table_rows, conv_rows=conv_rows, ham_rows=ham_rows,
                depth_rows=depth_rows, conv_changes=conv_changes, rigid_run=rb)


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


def _verdict_section(args, fem_scalars: dict, conv_changes: list, verdict: list, dm_errs: list) -> list[str]:
    """The verdict: the FEM against the theory per quantity (`verdict`), the range of its d_m error and the peak
    film strains."""
    return ["## Verdict", "",
            "The FEM (finest resolution; its largest change from the middle resolution is "
            + (f"{100 * max(conv_changes):.2f} %" if conv_changes else "not available")
            + ", see below) against the paper's theory:", ""] + verdict + [
            "", f"The maximum depth of the FEM differs from the theory by {min(dm_errs, default=float('nan')):+.1f} to "
            f"{max(dm_errs, default=float('nan')):+.1f} %. Peak film strains in these runs: "
            + ", ".join(f"{100 * sf.max_film_strain:.0f} % (lambda = {lam})" for lam, sf in fem_scalars.items())
            + f" ({args.kinematics} kinematics). The static FEM of `make calibrate-gamma` measures how much the "
            "contact law's gamma depends on the film's large-strain model at such strains.", ""]


def _cases_lines(cases: dict, notes: dict) -> list[str]:
    """The Fig. 4 cases: how each was made (Table A2), its gamma and T."""
    return ["## Cases", ""] + [f"- lambda = {lam}: {notes[lam]}; gamma = {contact_gamma(cases[lam]):.4f} "
                                f"(Eq. 63 at ({cases[lam].modulus_ratio:g}, {cases[lam].radius_ratio:g})), T = "
                                f"{time_scale(cases[lam]) * 1e6:.4f} us" for lam in FIG4_LAMBDAS]


def _method_lines(job: Fig4Run, mq: dict, outer06: float, tables: dict) -> list[str]:
    """The FEM settings and fine mesh, the tables per method, of the HAM claims, of the convergence and of the depth
    definitions, and the re-contact."""
    points, results, res_pair, t0 = job.P.points, job.results, job.res_pair, job.t0
    settings_model = points[0].settings
    table_rows, conv_rows, ham_rows, depth_rows = (tables[k] for k in ("table_rows", "conv_rows", "ham_rows",
                                                                        "depth_rows"))
    return ["", "## FEM settings", "",
            f"dolfinx, axisymmetric, {describe_impact(settings_model)} (theory t_t), film bonded to the plate, plate bottom "
            f"free, outer edge fixed, frictionless contact (one run with friction: see Friction below). Resolutions: "
            + "; ".join(f"h = {h_ * 1e3:g} mm with dt = t_t/{n_}" for h_, n_ in res_pair)
            + f" (t_t of Eq. 36; penalty k = {settings_model.penalty_factor:g} E1'/h follows h). "
            f"Scalars (d_m, t_t, t_c, e, I_t) are read at the first separation. Wall time "
            f"{time.perf_counter() - t0:.0f} s.", "", run_provenance(points, results), "",
            f"Fine mesh at lambda = 0.6 (`mesh_lambda0.6.xdmf`, opens in ParaView): {mq['cells']} triangles, edges "
            f"{mq['min_edge'] * 1e3:.4f}-{mq['max_edge'] * 1e3:.3f} mm, worst aspect {mq['worst_aspect']:.2f}, "
            f"outer radius {outer06 * 1e3:.1f} mm.", "",
            "## Depth, durations and restitution per method (dimensionless; in brackets: vs the numerical reference)",
            "", md_table(table_rows, ["lambda", "method", "d_m", "t_t", "t_c", "e"]), "",
            "## The paper's HAM error claims on these cases (Sec. 3.1)", "",
            md_table(ham_rows, ["lambda", "order", "d_m error", "claimed bound", "verdict"]), "",
            f"## FEM convergence (three resolutions refined by {REFINEMENT:g}; observed order p = "
            f"log(|f1 - f2| / |f2 - f3|) / log {REFINEMENT:g}; Richardson extrapolation with the observed p)", "",
            md_table(conv_rows, ["lambda", "quantity", *(f"h = {h_ * 1e3:g} mm, t_t/{n_}" for h_, n_ in res_pair),
                              "last change", "observed order", "Richardson"]), "",
            "## Re-contact after the first separation", "", recontact_text(points, results), "",
            "## Which FEM depth is the theory's delta", "",
            "The theory's delta is the indentation in F = k delta^2 and, in Zener's Eq. (4), delta = x_s - U with U the "
            "plate (midplane) deflection at the impact centre. The FEM quantity with that definition is the sphere "
            "displacement minus the plate-midplane deflection at the axis (`depth_plate`); it is the one compared. "
            "The others (film compression at the axis; sqrt(F/k) with the paper's k) are listed for reference:", "",
            md_table(depth_rows, ["lambda", *(label for _, label in DEPTHS), "ODE d_m", "peak film strain"]), ""]


def _fig9_lines(fig9_rows: list) -> list[str]:
    """The plate deflection away from the centre (Fig. 9): the FEM against Eqs. (50) and (48)."""
    return [f"## Plate deflection away from the centre (Fig. 9, lambda = {FIG9_LAMBDA:g})", "",
            "Plate-midplane deflection of the FEM against Eq. (50) (constant force I_t/t_t during the contact) "
            "and Eq. (48) (Sneddon's convolution with the FEM's own force history), over the run "
            "(max difference relative to the FEM peak):", "",
            md_table(fig9_rows, ["r [mm]", "FEM peak (dimensionless)", "Eq. (50)", "Eq. (48) with FEM force"]), ""]


def _outer_radius_lines(results, P: Fig4Points, res_pair) -> list[str]:
    """lambda = 0.6 at the coarsest resolution with the larger outer radius against the same run (nothing when
    either run failed)."""
    h_c, n_c = res_pair[0]
    rr = results.run(P.outer_radius)
    cc = results.run(P.impact[0.6, (h_c, n_c)])
    if rr is None or cc is None:
        return []
    return ["## Outer radius", "",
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
            + " of its peak over the whole run.", ""]


def _rigid_base_lines(rb) -> list[str]:
    """The film on a rigid, fixed base (lambda -> 0): e, the energy drift and the peak film strain."""
    s = rb.scalars
    return ["## lambda -> 0 (film on a rigid, fixed base)", "",
            f"e = {s.restitution:.5f}; energy drift {100 * s.energy_drift:.3f} %; peak film strain "
            f"{100 * s.max_film_strain:.0f} %.", ""]


def report(job: Fig4Run, tables: dict, fig9_rows: list, failures: list) -> tuple[list[str], list[str]]:
    """report.md: verdicts, cases, settings, convergence, depth definitions, Fig. 9, outer radius, rigid base."""
    args, P, results, res_pair = job.args, job.P, job.results, job.res_pair
    cases = P.cases
    fem_scalars, conv_changes, rb = tables["fem_scalars"], tables["conv_changes"], tables["rigid_run"]
    lines = [f"# Fig. 4 verification ({'QUICK, coarse' if args.quick else 'default resolution'})", ""]
    if failures:
        lines += ["**FEM runs that failed:**", ""] + [f"- {label}: {reason}" for label, reason in failures] + [""]
    mq, outer06 = fine_mesh_quality(job.out, cases, res_pair)
    fem_lines, dm_errs = fem_theory_lines(fem_scalars, cases, job.th)
    verdict = [f"- {label}: {text}" for label, text in fem_lines]
    lines += _verdict_section(args, fem_scalars, conv_changes, verdict, dm_errs)
    lines += _cases_lines(cases, P.notes)
    lines += _method_lines(job, mq, outer06, tables)
    if fig9_rows:
        lines += _fig9_lines(fig9_rows)
    lines += _outer_radius_lines(results, P, res_pair)
    fr_lines, fr_verdict = friction_section(results, P, res_pair)
    lines += fr_lines
    verdict += fr_verdict
    if rb is not None:
        lines += _rigid_base_lines(rb)
    lines += ["## Outputs", "", "fig4.png, figA5_fem.png, fig7_8_10_fem.png, fig9.png, fig4.h5 (theory curves, FEM "
              "histories, settings, provenance); FEM runs cached per case in runs/ (resumable).", ""]
    return lines, verdict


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
    points, cases, notes, rigid = P.points, P.cases, P.notes, P.rigid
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
    lines, verdict = report(Fig4Run(args, t0, out, P, results, th, res_pair), tables, fig9_rows, failures)
    chains = {lam: chain.split_errors(cases[lam], results.run(P.static[lam]), tables["fem_scalars"][lam])
              for lam in FIG4_LAMBDAS if results.run(P.static[lam]) and lam in tables["fem_scalars"]}
    chain_lines, chain_verdicts = chain.report_section(chains, f"{args.kinematics}/{args.gap}, nodal contact, "
                                                       f"h = {res_pair[-1][0] * 1e3:g} mm")
    at = lines.index("## Cases")
    lines[at:at] = chain_lines
    verdict += [f"- {v}" for v in chain_verdicts]
    at = lines.index("## Outputs")
    lines[at:at] = fields_lambda06(out, results, P, res_pair)
    if args.side_by_side:
        sbs_lines, sbs_verdicts, sbs_failures = side_by_side(args, out, cases, res_pair, tables["fem_scalars"], chains)
        at = lines.index("## Cases")
        lines[at:at] = sbs_lines
        verdict += [f"- {v}" for v in sbs_verdicts]
        failures += sbs_failures
    (out / "report.md").write_text("\n".join(lines))
    write_job_summary(args, out, fig4_claims(tables["ham_rows"], fem_theory_lines(tables["fem_scalars"], cases, th)[0]),
                      evidence.replace(";\n", "; "), failures)
    if not args.quick and not args.side_by_side:   # the default resolution's runs of each film model own them
        small = (args.kinematics, args.gap) == DEFAULT_MODEL
        command = "make verify-fig4" + ("" if small else f" KINEMATICS={args.kinematics} GAP={args.gap}")
        write_findings(out, f"Fig. 4 verification, {args.kinematics}/{args.gap} ({out}/report.md)", command,
                       [v[2:] for v in verdict] + [recontact_text(points, results)])
    print("\n".join(lines))
    if failures:
        print(f"verify-fig4: {len(failures)} FEM run(s) failed:\n"
              + "\n".join(f"- {label}: {reason}" for label, reason in failures), file=sys.stderr)
        return 1
    return 0


def friction_section(runs, P: Fig4Points, res_pair) -> tuple[list, list]:
    """The lambda = 0.6 impact with the paper's friction (mu = FRICTION) against the frictionless run at the finest
    resolution, beside the change of the frictionless run between the two finest resolutions (the discretisation
    error the friction effect is compared with)."""
    (h1, n1), (h2, n2) = res_pair[-2], res_pair[-1]
    fr, fine, mid = (runs.run(p) for p in (P.friction, P.impact[0.6, (h2, n2)], P.impact[0.6, (h1, n1)]))
    if fr is None or fine is None:
        return [], []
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
    lines = ["## Friction (mu = 0.01) on one impact", "",
             f"lambda = 0.6 at h = {h2 * 1e3:g} mm, dt = t_t/{n2}: the frictionless run against the same run with the "
             f"paper's tangential penalty friction (mu = {FRICTION:g}, Abaqus's elastic slip 0.005 h; fem.friction, its "
             "stick/slip history committed every time step). Last column: the frictionless run's change from h = "
             f"{h1 * 1e3:g} mm, t_t/{n1} (the discretisation error this effect is set against).", "",
             md_table(rows, ["quantity", "frictionless", f"mu = {FRICTION:g}", "friction effect",
                          "resolution change (frictionless)"]), "", f"Result: {text}.", ""]
    return lines, [f"- {text}"]


def fields_lambda06(out: Path, runs, P: Fig4Points, res_pair) -> list[str]:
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
        return []
    folder = field_folder(case_file(out / "runs", point))
    index = folder / "index.json"
    head = ["## Fields at lambda = 0.6 (finest resolution)", ""]
    try:
        if not (index.is_file() and json.loads(index.read_text()).get("complete")):
            solve_impact(point.case, point.settings, point.resolved(), fields_dir=folder)
        instants = json.loads(index.read_text())["instants"]
        png, caption = contact_picture(folder, out / "fields_lambda0.6.png")
    except Exception as exc:  # noqa: BLE001  (post-processing: the report is still written)
        return head + [f"Field output failed: {type(exc).__name__}: {exc}", ""]
    force = stored.history["contact_force"]
    dev = max(abs(i["contact_force"] - np.interp(i["time"], stored.t, force)) for i in instants)
    return head + [f"![deformed mesh near the contact and contact pressure]({png.name})", "", caption, "",
                   f"For ParaView: `{folder.relative_to(out)}/fields.xdmf` ({len(instants)} instants: start, every "
                   "~t_t/20 during the contact, separation, end; displacement, von Mises, sigma_zz, strain_zz, contact "
                   "pressure; `index.json` lists the fields, units, times and recorded forces). The run was repeated "
                   "with field output after the sweep; its contact force at the written instants differs from the "
                   f"stored run's by {dev / np.max(force):.1e} of the peak.", ""]


#: The finite-strain model put beside the main one by --side-by-side (the committed coefficients' setting).
FINITE_STRAIN = ("neo-hookean", "sphere")


def side_by_side(args, out, cases, res_pair, main_scalars, main_chains) -> tuple[list, list, list]:
    """The Fig. 4 cases with the finite-strain film (FINITE_STRAIN) at the same three resolutions, with its own
    static gamma (verification.chain), beside the main kinematics: (report lines, verdict lines, failures)."""
    other = "/".join(FINITE_STRAIN)
    if (args.kinematics, args.gap) == FINITE_STRAIN:
        return [], [], []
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
            change = (observed_order(*(getattr(r.scalars, key) for r in levels))["change"]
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
    lines = [f"## {main} and {other} side by side", "",
             f"The same cases, resolutions and settings with the {other} film and plate ({describe_impact(pts[0].settings)}); "
             f"runs in runs-{FINITE_STRAIN[0]}-{FINITE_STRAIN[1]}/. Finest resolution h = {res_pair[-1][0] * 1e3:g} mm, "
             f"dt = t_t/{res_pair[-1][1]}; 'last change' = the {other} value's change from the middle resolution. "
             "Plate-model error = FEM / ODE with that model's own static gamma - 1 (verification/chain.py).", "",
             md_table(rows, ["lambda", "quantity", main, other, f"{other} vs {main}", f"last change ({other})",
                          f"plate-model error ({main})", f"plate-model error ({other})"]), ""]
    verdicts = [f"{other} FEM vs {main} FEM: " + ", ".join(
        f"{label} {min(v):+.2f} to {max(v):+.2f} %" for label, v in diffs.items() if v)] if rows else []
    return lines, verdicts, failures


def run_provenance(points, results) -> str:
    """Which runs were computed now and which were reused from the store, with their code revisions."""
    reused = set(getattr(results, "reused", []))
    revisions = getattr(results, "revisions", {})
    computed = [p.label for p, r in zip(points, results) if r is not None and p.label not in reused]
    text = f"Runs: {len(computed)} computed in this invocation"
    if reused:
        by_rev = {}
        for label in reused:
            by_rev.setdefault(revisions.get(label, "unknown"), []).append(label)
        text += ", " + "; ".join(f"{len(v)} reused from the store (revision {k})" for k, v in by_rev.items())
    return text + "."


def recontact_text(points, results) -> str:
    """The runs in which the sphere touched the plate again after the first separation (flagged by the FEM), from
    the typed runs of the sweep `results` (a SweepOutcome of `points`)."""
    rows = [(p.label, run.scalars) for p, run in zip(points, results.runs())       # the impacts
            if isinstance(run, StoredImpact) and run.scalars is not None]
    hit = [(label, s) for label, s in rows if s.recontact]
    if not rows:
        return "Not recorded by these runs."
    if not hit:
        return f"None of the {len(rows)} runs touches again after the first separation (within its tail)."
    return (f"{len(hit)} of {len(rows)} runs touch again after the first separation (their scalars are read at the "
            "first separation): " + "; ".join(
                f"{label} at t = {s.time_recontact:.3e} s (e at separation "
                f"{s.restitution:.4f}, at the end of the run {s.restitution_end:.4f})"
                for label, s in hit))


"""The lambda sweep: FEM points of Fig. 7 (I_t), Fig. 10 (xi, e), Fig. A6 (F_m) and Fig. A7 (t_t, t_c, t_r, eta).

lambda is set as Table A2 does, through the plate half thickness h2 and V0 (Table A1 materials, R = 0.9 mm,
2h1 = 0.1 mm): 15 of its rows (0.05 to 1.20; the lambda = 0.30 row, whose (h2, V0) gives 0.526 by Eq. 19, with V0
recomputed for its h2 as verify-fig4 does, verification.fig4_cases.fig4_case), two rows beyond the table at
lambda = 1.25 and 1.30 (the h2 = 0.22 mm plate of its last rows, V0 from Eq. 19) for the claim about
lambda > 1.2, and lambda -> 0 (the film on a fixed, rigid base, as verify-fig4). Each point is plotted at the
lambda of Eq. 17 for its case (the package's gamma, not the printed value).

The FEM settings are verify-fig4's (small strain and the paraboloid gap unless `--kinematics`/`--gap` say
otherwise, probes, one t_t of tail), so its runs of the four Fig. 4 cases are reused from the store (`--seed`
folders; by default verify-fig4's folder of the same kinematics and gap). Every case runs at the preset's level;
the lambda = 1.30 case also at the three levels of the convergence evidence. A sweep in another film model
(e.g. `--kinematics abaqus-nlgeom --gap sphere`, the paper's Abaqus setting) writes to
results/lambda_sweep-<kinematics>-<gap>[-<preset>].

Verdicts against the FEM: Eq. 55's e within 5 % for lambda > 0.2 (Sec. 3.3, Fig. 10), and e < 0.1 (xi > 0.99)
for lambda > 1.2 (Sec. 3.2); Fig. 7's ranking of the HAM orders; I_t = 2 at lambda = 0.
"""
from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic import fits
from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.contact import deep_stiffness
from coatimpact.analytic.ode import solve_reference
from coatimpact.analytic.plate import dissipation_factor, time_scale, velocity_for_dissipation_factor
from coatimpact.fem.contact import GAPS
from coatimpact.fem.dynamic import DynamicSettings
from coatimpact.fem.impact_scalars import depth_candidates
from coatimpact.meshing.sizing import PAPER_CONTACT_SIZE
from coatimpact.fem.elasticity import KINEMATICS
from coatimpact.verification.claims import ham_scalars
from coatimpact.verification.fig4_cases import PROBE_RADII, fig4_case
from coatimpact.verification.figures import (FIGA7_PANELS, LambdaPanel, Series, draw_fig7, draw_fig10,
                                             draw_figA6, draw_figA7)
from coatimpact.meshing.sizing import preset_levels
from coatimpact.verification.studies.common import (PAPER_H0_TEXT, levels_text, Summary, contact_settings, convergence_rows,
                                         convergence_table, level_header, level_points, out_folder,
                                         add_study_arguments, prepared, peak_time, run_points, settings_text)
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.fem.results import ImpactRun
from coatimpact.runs.text import md_table, pct, save, wrap
from coatimpact.runs.sweep import SweepPoint
from coatimpact.verification import chain
from coatimpact.verification.folders import fig4_out, model_suffix
from coatimpact.runs.summary import MEASURED, NOT_AVAILABLE, verdict

NAME = "lambda_sweep"
PRINTED = (0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80, 0.90, 1.00, 1.10, 1.20)
BEYOND = (1.25, 1.30)          # h2 = 0.22 mm, V0 from Eq. 19
COARSE = (0.10, 0.60, 1.20, 1.30)
CONVERGENCE_LAMBDA = 1.30
#: Sec. 3.3: "relative error less than 5 % when lambda > 0.2" (Fig. 10); Sec. 3.2: e < 0.1 for lambda > 1.2.
E55_BOUND, E55_FROM = 0.05, 0.2
REBOUND_BOUND, REBOUND_FROM = 0.1, 1.2
H0 = PAPER_CONTACT_SIZE         # verify-fig4's finest contact element (2h1/10)
RIGID = "rigid base (lambda -> 0)"


def refined_tc(run: ImpactRun) -> float:
    """t_c [s]: the time of the largest depth, refined between the samples (common.peak_time)."""
    first = run.t <= run.scalars.contact_duration
    depth = depth_candidates(run.history, run.case)["depth_plate"]
    return peak_time(run.t[first], depth[first])


QUANTITIES = (("restitution", "e"), ("total_impulse", "I_t [N s]"), ("max_force", "F_m [N]"),
              ("contact_duration", "t_t [s]"), (refined_tc, "t_c [s] (between samples)"))


def sweep_case(lam: float):
    """(case, note) of a sweep point: a Table A2 row (verification.fig4_cases.fig4_case), or beyond the table the
    h2 = 0.22 mm plate with V0 from Eq. 19."""
    if lam in PRINTED:
        return fig4_case(lam)
    base = table_a1_case(0.22e-3, 1.0)
    v0 = velocity_for_dissipation_factor(base, lam)
    return base.with_(impact_velocity=v0), f"beyond Table A2: h2 = 0.22 mm, V0 = {v0:.3f} m/s from Eq. 19"


def settings_for(case, m: float, n: int, rigid: bool = False, kinematics: str = "small",
                 gap: str = "paraboloid") -> DynamicSettings:
    """verify-fig4's settings at level (m, n): contact element m * 0.01 mm, dt = t_t/n (verification.fig4_cases.fig4_points:
    probes at 1, 2, 4 mm, one t_t of tail; its rigid-base run has no probes, a fixed bottom and a 4 mm radius).
    Built by common.contact_settings, which gives exactly these for the Table A2 cases and adds a wider fine zone
    where fem.dynamic's own would be too small for a coarse level (lambda = 0.15: V0 = 4.6 m/s, a small contact)."""
    model = dict(kinematics=kinematics, gap=gap, tail_factor=1.0)
    if rigid:
        return contact_settings(case, m, n, element=H0, fixed_bottom=True, outer_radius=4e-3, **model)
    return contact_settings(case, m, n, probe_radii=PROBE_RADII, **model)


def dimensionless(case, run: ImpactRun) -> dict:
    """The FEM scalars in the paper's units (Eqs. 14, 34, 41, 51, 93); t_c = the time of the largest depth
    (delta = s - U), refined between the samples (common.peak_time)."""
    s = run.scalars
    T, v0, m = time_scale(case), case.impact_velocity, case.sphere_mass
    k = deep_stiffness(case)
    first = run.t <= s.contact_duration
    depth = depth_candidates(run.history, case)["depth_plate"]
    tt, tc = s.contact_duration / T, peak_time(run.t[first], depth[first]) / T
    e = s.restitution
    return dict(total_impulse=s.total_impulse / (m * v0), restitution=e, energy_loss=1 - e**2,
                max_force=s.max_force / (k ** (1 / 3) * m ** (2 / 3) * v0 ** (4 / 3)), contact_duration=tt,
                compression_duration=tc, recovery_duration=tt - tc, asymmetry=(tt - tc) / tc,
                max_depth=s.max_depth_plate / (T * v0))


def default_seeds(preset: str, kinematics: str, gap: str) -> list[Path]:
    """verify-fig4's run folder of the same preset and film model (verification.folders.fig4_out: verify-fig4 has
    the quick and the default preset only), and fig8a's (small strain, paraboloid gap)."""
    suffix = model_suffix(kinematics, gap)
    seeds = [fig4_out(preset == "quick", kinematics, gap) / "runs"] if preset in ("quick", "default") else []
    return seeds + ([out_folder("fig8a", preset) / "runs"] if not suffix else [])


def compute(preset: str, out: Path, workers: int, seeds=(), kinematics: str = "small",
            gap: str = "paraboloid") -> dict:
    levels, (m, n) = preset_levels(preset)
    model = dict(kinematics=kinematics, gap=gap)
    lams = COARSE if preset == "coarse" else PRINTED + BEYOND
    cases = {lam: sweep_case(lam) for lam in lams}
    impact = {lam: SweepPoint(cases[lam][0], settings_for(cases[lam][0], m, n, **model), f"lambda={lam} {m}h0/{n}")
              for lam in lams}
    points = list(impact.values())
    conv_points = []            # the convergence case at each level, coarse to fine
    if CONVERGENCE_LAMBDA in lams:
        conv_case = cases[CONVERGENCE_LAMBDA][0]
        conv_points = level_points(impact[CONVERGENCE_LAMBDA], levels, (m, n), lambda mm, nn: SweepPoint(
            conv_case, settings_for(conv_case, mm, nn, **model), f"lambda={CONVERGENCE_LAMBDA} {mm}h0/{nn}"))
        points += [p for p in conv_points if p is not impact[CONVERGENCE_LAMBDA]]
    # our gamma in each case's own setting (verification.chain: contact-law vs plate-model error)
    static = {}
    for lam in lams:
        case = cases[lam][0]
        static[lam] = SweepPoint(chain.static_case(case), chain.static_settings(settings_for(case, m, n, **model)),
                                 f"static lambda={lam}")
        points.append(static[lam])
    rigid = table_a1_case(0.3e-3, 20.0).with_(plate_youngs_modulus=4e13)
    rigid_point = SweepPoint(rigid, settings_for(rigid, m, n, rigid=True, **model), RIGID) if preset != "coarse" else None
    if rigid_point is not None:
        points.append(rigid_point)
    seeds = list(seeds) or default_seeds(preset, kinematics, gap)
    runs = run_points(points, out / "runs", workers, seeds=seeds)
    rows = []
    for lam in lams:
        case, note = cases[lam]
        r = runs[impact[lam]]
        lam_case = dissipation_factor(case)
        ref = solve_reference(lam_case)
        row = dict(printed=lam, lam=lam_case, case=case, note=note, run=r, ode=ref.scalars(),
                   ham={k: ham_scalars(lam_case, k, ref) for k in (0, 1, 2)})
        if r is not None:
            row["fem"] = dimensionless(case, r)
            row["recontact"] = bool(r.scalars.recontact)
            static_run = runs[static[lam]]
            if static_run is not None:
                row["chain"] = chain.split_errors(case, static_run, r.scalars)
        rows.append(row)
    rr = runs[rigid_point] if rigid_point is not None else None
    rigid_row = dict(fem=dimensionless(rigid, rr), run=rr) if rr is not None else None
    return dict(points=points, runs=runs, rows=rows, rigid=rigid_row, levels=levels, main=(m, n),
                conv_points=conv_points, film_model=f"{kinematics}/{gap}")


def curves():
    lam = np.linspace(0, 1.3, 53)
    refs = [solve_reference(x) for x in lam]
    out = {"lam": lam}
    for k in ("total_impulse", "restitution", "energy_loss", "max_force", "contact_duration", "compression_duration",
              "recovery_duration", "asymmetry"):
        out[k] = np.array([getattr(r, k) for r in refs])
    return out


FITS = dict(total_impulse=(fits.total_impulse_eq43, "Eq. (43)"), restitution=(fits.restitution_eq55, "Eq. (55)"),
            energy_loss=(fits.energy_loss_eq54, "Eq. (54)"), max_force=(fits.max_force_eq35, "Eq. (35)"),
            contact_duration=(fits.contact_duration_eq36, "Eq. (36)"),
            compression_duration=(fits.compression_duration_eq37, "Eq. (37)"),
            recovery_duration=(lambda x: fits.contact_duration_eq36(x) - fits.compression_duration_eq37(x),
                               "Eq. (36) - Eq. (37)"),
            asymmetry=(lambda x: fits.contact_duration_eq36(x) / fits.compression_duration_eq37(x) - 1,
                       "from Eqs. (36), (37)"))


def sweep_panel(d: dict, c: dict, key: str, title: str) -> LambdaPanel:
    """The panel of quantity `key`: the ODE on the grid of `curves()` (c), its fit (FITS), the sweep's FEM points
    and the FEM run of the film on a rigid base at lambda = 0."""
    pts = [r for r in d["rows"] if "fem" in r]
    f, flabel = FITS[key]
    rigid = d["rigid"]
    return LambdaPanel(Series(c["lam"], c[key], "numerical (ODE)"), fit=Series(c["lam"], f(c["lam"]), flabel),
                       fem=Series(np.array([r["lam"] for r in pts]), [r["fem"][key] for r in pts], "FEM"),
                       rigid=None if rigid is None else Series(0.0, rigid["fem"][key], "FEM, rigid base"), title=title)


def plot(d: dict, out: Path, caption_settings: str) -> list[tuple[str, str]]:
    """Figs. 7, 10, A6 and A7 with the sweep's FEM points (verification.figures draws them)."""
    c = curves()
    lam = np.array([r["lam"] for r in d["rows"]])
    ham = tuple(Series(lam, [r["ham"][k]["total_impulse"] for r in d["rows"]], f"HAM order {k} (at the FEM lambdas)")
                for k in (0, 1, 2))
    impulse = replace(sweep_panel(d, c, "total_impulse", "Fig. 7"), ham=ham)
    rebound = replace(sweep_panel(d, c, "restitution", "(b)"), bound=(REBOUND_BOUND, REBOUND_FROM))
    specs = (("fig7_fem", "Fig. 7: total impulse", (1, 1), lambda axes: draw_fig7(axes[0], impulse)),
             ("fig10_fem", "Fig. 10: energy loss and restitution", (1, 2),
              lambda axes: draw_fig10({"energy_loss": (axes[0], sweep_panel(d, c, "energy_loss", "(a)")),
                                       "restitution": (axes[1], rebound)})),
             ("figA6_fem", "Fig. A6: maximum contact force", (1, 1),
              lambda axes: draw_figA6(axes[0], sweep_panel(d, c, "max_force", "Fig. A6"))),
             ("figA7_fem", "Fig. A7: durations", (2, 2),
              lambda axes: draw_figA7({k: (ax, sweep_panel(d, c, k, f"({tag})"))
                                       for k, ax, tag in zip(FIGA7_PANELS, axes, "abcd")})))
    n = len([r for r in d["rows"] if "fem" in r])
    figs = []
    for name, title, shape, draw in specs:
        fig, axes = plt.subplots(*shape, figsize=(5.2 * shape[1], 3.9 * shape[0]), squeeze=False)
        draw(list(axes.flat))
        caption = f"{title} with the FEM points of the lambda sweep ({n} cases). FEM {caption_settings}"
        figs.append((save(fig, out, name, wrap(caption, 120)), caption))
    return figs


def _point_rows(rows: list[dict]) -> list[tuple]:
    """The table of the FEM points: I_t, e, F_m, t_t, t_c against the ODE at the same lambda, eta, re-contact."""
    table = []
    for r in rows:
        f, o = r["fem"], r["ode"]
        table.append((f"{r['printed']:.2f}", f"{r['lam']:.4f}", f"{r['case'].h2 * 1e3:g}", f"{r['case'].impact_velocity:.3f}",
                      *(f"{f[k]:.4f} ({pct(f[k] / o[k] - 1, 1)})" for k in
                        ("total_impulse", "restitution", "max_force", "contact_duration", "compression_duration")),
                      f"{f['asymmetry']:.3f}", "yes" if r["recontact"] else "no"))
    return table


def _rebound_claims(d: dict, rows: list[dict], summary: Summary) -> None:
    """The claims on e: Eq. 55 within 5 % of the FEM above lambda = 0.2, and the rebound above lambda = 1.2."""
    above = [r for r in rows if r["lam"] > E55_FROM]
    e55 = [(r["lam"], float(fits.restitution_eq55(r["lam"])) / r["fem"]["restitution"] - 1) for r in above]
    worst = max(e55, key=lambda x: abs(x[1])) if e55 else None
    n_expected = len([r for r in d["rows"] if r["lam"] > E55_FROM])
    summary.claim("e of Eq. 55 within 5 % of the FEM for lambda > 0.2", "Sec. 3.3, Fig. 10(b)", "< 5 %",
                  (f"max |Eq. 55 / FEM - 1| = {100 * abs(worst[1]):.2f} % (lambda = {worst[0]:.3f}) over {len(e55)} "
                   "FEM points") if worst else "runs failed",
                  verdict(all(abs(x) < E55_BOUND for _, x in e55) if e55 and len(e55) == n_expected else None,
                          NOT_AVAILABLE))
    big = [r for r in rows if r["lam"] > REBOUND_FROM + 1e-9]
    summary.claim("lambda > 1.2: rebound below V0/10, more than 99 % of the kinetic energy dissipated (FEM)",
                  "Sec. 3.2, Fig. 8(a)", "e < 0.1, xi > 0.99",
                  "; ".join(f"lambda = {r['lam']:.3f}: e = {r['fem']['restitution']:.4f}, xi = "
                            f"{r['fem']['energy_loss']:.4f}" for r in big) or "no FEM point above 1.2",
                  verdict(all(r["fem"]["restitution"] < REBOUND_BOUND for r in big) if big else None, NOT_AVAILABLE))


def _impulse_and_fit_claims(d: dict, rows: list[dict], summary: Summary) -> None:
    """The claims on I_t (Fig. 7's HAM orders, I_t = 2 at lambda = 0) and the fits of Eqs. 35-37 and 43 against
    the FEM."""
    ham_err = {k: max(abs(r["ham"][k]["total_impulse"] / r["fem"]["total_impulse"] - 1) for r in rows) for k in (0, 1, 2)}
    if rows:
        summary.claim("Fig. 7: the 0th-order HAM has a relatively large I_t error; the 1st and 2nd orders agree well "
                      "with the FEM (verdict: order 0 is the worst of the three)", "Sec. 3.2, Fig. 7",
                      "order 0 worse than 1, 2", "max |I_t,HAM / I_t,FEM - 1|: " + ", ".join(
                          f"order {k} {100 * v:.2f} %" for k, v in ham_err.items()),
                      verdict(ham_err[0] > ham_err[1] and ham_err[0] > ham_err[2], NOT_AVAILABLE))
    rg = d["rigid"]
    if rg is not None:
        summary.claim("lambda = 0 (conservative): I_t = 2 (and e = 1)", "Sec. 3.2, Fig. 7", "I_t = 2",
                      f"FEM, film on a fixed rigid base: I_t = {rg['fem']['total_impulse']:.4f}, e = "
                      f"{rg['fem']['restitution']:.4f}",
                      verdict(abs(rg["fem"]["total_impulse"] - 2) < 0.02, NOT_AVAILABLE))
    for key, label, figure in (("max_force", "Eq. 35 (F_m)", "Fig. A6"), ("contact_duration", "Eq. 36 (t_t)", "Fig. A7"),
                               ("compression_duration", "Eq. 37 (t_c)", "Fig. A7"),
                               ("total_impulse", "Eq. 43 (I_t)", "Fig. 7")):
        if rows:
            dev = max(rows, key=lambda r: abs(float(FITS[key][0](r["lam"])) / r["fem"][key] - 1))
            span = f"[{min(r['lam'] for r in rows):.2f}, {max(r['lam'] for r in rows):.2f}]"
            summary.claim(f"{label} against the FEM, lambda in {span}", "App. A4, Figs. A6, A7, 7",
                          "'agrees well' (no number)",
                          f"max {100 * abs(float(FITS[key][0](dev['lam'])) / dev['fem'][key] - 1):.2f} % at lambda = "
                          f"{dev['lam']:.3f}", MEASURED, figure=[figure])


#: The unified model's target against the FEM, as on the validation set: |d_m|, |t_t|, |F_m error| <= 2 %,
#: |e difference| <= 0.02.
UNIFIED_TOLERANCE, UNIFIED_RESTITUTION_TOLERANCE = 0.02, 0.02
#: The unified model's quantities against the FEM scalars (analytic.unified_plate's field, the FEM's field).
UNIFIED_QUANTITIES = (("d_m", "max_depth_si", "max_depth_plate"), ("e", "restitution", "restitution"),
                      ("t_t", "contact_duration_si", "contact_duration"), ("F_m", "max_force_si", "max_force"))


def unified_rows(d: dict) -> list[tuple] | None:
    """The unified model (analytic.unified_plate, the law fitted in this sweep's film model) against each FEM
    point: (printed lambda, {symbol: error}) with errors relative (the difference for e); None when no law was
    fitted in this film model (analytic/data/unified_law.json)."""
    from coatimpact.analytic.unified import load_law
    from coatimpact.analytic.unified_plate import solve_unified_plate
    law = load_law()
    if law is None or d["film_model"] not in law["settings"]:
        return None
    out = []
    for r in d["rows"]:
        if r.get("run") is None:
            continue
        u, s = solve_unified_plate(r["case"], setting=d["film_model"], law=law), r["run"].scalars
        out.append((r["printed"], {sym: (float(getattr(u, a) - getattr(s, b)) if sym == "e" else
                                         float(getattr(u, a) / getattr(s, b) - 1)) for sym, a, b in UNIFIED_QUANTITIES}))
    return out


def unified_section(d: dict, summary: Summary) -> Section | None:
    """The unified model against this sweep's FEM, with its claim (beyond the paper)."""
    rows = unified_rows(d)
    if rows is None:
        return None
    tol = {"e": UNIFIED_RESTITUTION_TOLERANCE}
    worst = {sym: max(abs(e[sym]) for _, e in rows) for sym, _, _ in UNIFIED_QUANTITIES} if rows else {}
    within = sum(all(abs(e[k]) <= tol.get(k, UNIFIED_TOLERANCE) for k in e) for _, e in rows)
    sample = (" (in-sample: the small-strain sweep is among the points the model's terms were chosen on)"
              if d["film_model"] == "small/paraboloid" else "")
    summary.claim(f"The unified model (law fitted in {d['film_model']}) within 2 % in d_m, t_t, F_m and 0.02 in e of "
                  f"this FEM ({d['film_model']}) at every lambda of the sweep{sample}", "beyond the paper; Figs. 7, 10",
                  "(not claimed)", f"{within} of {len(rows)} points within; largest |error| "
                  + ", ".join(f"{k} {v:.4f}" if k == "e" else f"{k} {100 * v:.2f} %" for k, v in worst.items()),
                  verdict(within == len(rows) if rows else None, NOT_AVAILABLE))
    table = [(f"{lam:.2f}", *(f"{e[k]:+.4f}" if k == "e" else f"{100 * e[k]:+.2f} %" for k, _, _ in UNIFIED_QUANTITIES))
             for lam, e in rows]
    return Section(f"The unified model against this FEM (law fitted in {d['film_model']})", [
            md_table(table, ["printed lambda", *(f"{k} error" for k, _, _ in UNIFIED_QUANTITIES)]), ""])


def report(d: dict, summary: Summary) -> Report:
    """report.md of the job (its claims added to `summary` first)."""
    rows = [r for r in d["rows"] if "fem" in r]
    table = _point_rows(rows)
    _rebound_claims(d, rows, summary)
    _impulse_and_fit_claims(d, rows, summary)
    unified = unified_section(d, summary)
    small = [r for r in rows if r["lam"] < 0.12]
    if small:
        summary.statements.append("xi near the origin (Eq. 56: xi = 3.460 lambda): " + ", ".join(
            f"lambda = {r['lam']:.3f}: FEM xi / (3.46 lambda) = {r['fem']['energy_loss'] / (3.46 * r['lam']):.3f}"
            for r in small))
    conv = [d["runs"][p] for p in d["conv_points"]]
    conv_rows, worst_c = convergence_rows(f"{CONVERGENCE_LAMBDA}", conv, QUANTITIES, d["levels"]) if conv else ([], 0)
    m, n = d["main"]
    title = f"lambda sweep: FEM points of Figs. 7, 10, A6, A7 -- {summary.preset} preset"
    sections = [
        Section("Overview", [
             f"FEM: {settings_text(d['points'][0].settings)} (verify-fig4's settings; level {m:g} x {PAPER_H0_TEXT}, "
             f"t_t/{n}). Dimensionless as the paper: I/(m_s V0), F/(k^(1/3) m_s^(2/3) V0^(4/3)), t/T; lambda of "
             "Eq. 17 for each case. Scalars at the first separation.", ""], heading=""),
        summary.claims_section(),
        Section("FEM points (in brackets: vs the ODE at the same lambda)", [
             md_table(table, ["printed lambda", "lambda (Eq. 17)", "h2 [mm]", "V0 [m/s]", "I_t", "e", "F_m", "t_t",
                              "t_c", "eta", "re-contact"]), "",
             "Cases: " + "; ".join(f"{r['printed']:.2f}: {r['note']}" for r in d["rows"]
                                   if "recomputed" in r["note"] or "beyond" in r["note"]) + ".", ""]),
        Section(f"Convergence (lambda = {CONVERGENCE_LAMBDA}, {levels_text(d['levels'])}; h0 = {PAPER_H0_TEXT})", [
             convergence_table(conv_rows, "lambda", level_header(d["levels"])) if conv_rows else "(not run)", ""]),
        unified,
        Section("Re-contact", [d["runs"].recontact(), "", d["runs"].provenance(), ""])]
    chains = {f"{r['printed']:.2f}": r["chain"] for r in rows if "chain" in r}
    if chains:
        chain_section, chain_verdicts = chain.report_section(chains, settings_text(d["points"][0].settings))
        sections.append(chain_section)
        summary.statements += chain_verdicts
    return Report(title, sections)


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)
    ap.add_argument("--seed", type=Path, action="append", default=[],
                    help="run folders to reuse stored runs from (default: verify-fig4's folder of the same preset, "
                         "kinematics and gap, results/fig4[-quick][-<kinematics>-<gap>]/runs, and fig8a's)")
    ap.add_argument("--kinematics", default="small", choices=KINEMATICS, help="film and plate kinematics")
    ap.add_argument("--gap", default="paraboloid", choices=GAPS, help="sphere gap: paraboloid or exact sphere")


def run(args, ap) -> int:
    """The study with parsed options (add_arguments); its default output folder names a film model other than
    small strain with the paraboloid gap (verification.folders.model_suffix). `ap`, its parser, is not needed."""
    suffix = model_suffix(args.kinematics, args.gap)
    args = prepared(args, NAME + suffix)
    options = f" --kinematics {args.kinematics} --gap {args.gap}" if suffix else ""
    title = "lambda sweep (Figs. 7, 10, A6, A7)" + (f", {args.kinematics}/{args.gap}" if suffix else "")
    summary = Summary(NAME + suffix, title, f"coatimpact study {NAME}{options}",
                      args.preset, args.out)
    d = compute(args.preset, args.out, args.workers, args.seed, args.kinematics, args.gap)
    summary.failures = d["runs"].failures
    summary.settings = settings_text(d["points"][0].settings)
    for f, cap in plot(d, args.out, summary.settings):
        summary.figure(f, cap)
    return summary.write(report(d, summary))


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study lambda_sweep`."""
    return job_main(sys.modules[__name__], argv)

"""Fig. 12: the maximum contact depth against V0 by the deep model, the shallow model and the FEM, and the
velocity that separates them (Sec. 3.5, Eqs. 58-61). E1 = 6 GPa, E2 = 72 GPa, h1 = 0.05 mm, h2 = 0.3 mm,
R = 0.9 mm, the other properties of Table A1.

Models (Table 1): deep delta_m = T V0 (lambda + 1.5^(-2/3))^(-1/2) with the corrected Conway law (Eq. 2), shallow
delta*_m = T* V0 (lambda* + 1.25^(-3/5))^(-2/3) with Hertz's. delta_cr (Eq. 58) is the depth at which both laws do
the same work; V_cr (Eq. 61) the velocity at which the deep model's delta_m reaches delta_cr.

FEM: 13 velocities log-spaced from V_cr/20 to 20 V_cr, the depth delta = sphere displacement - plate-midplane
deflection at the axis (as Zener's Eq. 4 and verify-fig4). The mesh and the time step follow the predicted contact
(verification.studies.common.contact_settings: h0 = min(2h1/10, a_m/12) with a_m from the smaller predicted
d_m, so the low-speed contacts of a few tens of um are resolved as the high-speed ones); the outer radius is
1.25 r_R (edge reflections return after the first separation; only the first contact is used). The lowest
velocity, the smallest contact, is the convergence case (three levels refined by 2).

Verdicts: "the deep model's error exceeds 20 % at low speed, and decreases with the speed" (Fig. 12b);
"below V_cr the shallow model is better, above it the deep one" (better = smaller |model/FEM - 1|, at every FEM
point); the velocity where the two error curves cross, against V_cr.
"""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.critical import critical_depth, critical_velocity_eq61
from coatimpact.meshing.sizing import preset_levels
from coatimpact.verification.studies.common import (H0_RULE, levels_text, Summary, contact_settings, convergence_rows,
                                         add_study_arguments, convergence_table, level_header, level_points,
                                         prepared, quiet_predict, run_points, settings_text)
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.runs.text import md_table, pct, rel_fraction, save, wrap
from coatimpact.runs.sweep import SweepPoint
from coatimpact.runs.summary import MEASURED, NOT_AVAILABLE, verdict

NAME = "fig12"
FILM_MODULUS = 6e9
#: "The error of the deep impact model at low speed exceeds 20 %" (Sec. 3.5, Fig. 12b).
DEEP_LOW_SPEED_ERROR = 0.20
SPAN = 20.0                     # FEM velocities from V_cr/SPAN to SPAN V_cr
POINTS = 13
COARSE_FACTORS = (1 / 20, 1 / 5, 5, 20)
OUTER_FACTOR = 1.25             # outer radius / r_R


def fig12_case(v0: float = 1.0):
    return table_a1_case(0.3e-3, v0, film_youngs_modulus=FILM_MODULUS)


def velocities(preset: str) -> np.ndarray:
    vcr = critical_velocity_eq61(fig12_case())
    if preset == "coarse":
        return vcr * np.array(COARSE_FACTORS)
    return np.geomspace(vcr / SPAN, SPAN * vcr, POINTS)


def settings_for(case, m, n, outer_factor: float = OUTER_FACTOR, **fields):
    """common.contact_settings at level (m, n) with the outer radius outer_factor r_R of the predicted t_t (first
    contact only); `fields`: further DynamicSettings fields (the film model)."""
    return contact_settings(case, m, n, outer_factor=outer_factor, **fields)


def compute(preset: str, out: Path, workers: int) -> dict:
    levels, main = preset_levels(preset)
    vs = velocities(preset)
    case0 = fig12_case()
    vcr, dcr = critical_velocity_eq61(case0), critical_depth(case0)
    at_speed = []               # the point of each velocity at the main level
    for v in vs:
        case = fig12_case(float(v))
        at_speed.append(SweepPoint(case, settings_for(case, *main), f"V0={v:.5g} {main[0]}h0/{main[1]}"))
    low = fig12_case(float(vs[0]))          # the convergence case: the lowest speed at each level, coarse to fine
    conv_points = level_points(at_speed[0], levels, main,
                               lambda m, n: SweepPoint(low, settings_for(low, m, n), f"V0={vs[0]:.5g} {m}h0/{n}"))
    points = at_speed + [p for p in conv_points if p is not at_speed[0]]
    runs = run_points(points, out / "runs", workers)
    rows = []
    for v, point in zip(vs, at_speed):
        p = quiet_predict(fig12_case(float(v)))
        r = runs[point]
        row = dict(v0=float(v), run=r, deep=p["deep"]["max_depth_fit"], shallow=p["shallow"]["max_depth_fit"],
                   deep_ode=p["deep"]["max_depth_ode"], shallow_ode=p["shallow"]["max_depth_ode"], regime=p["regime"])
        if r is not None:
            fem = r.scalars.max_depth_plate
            row.update(fem=fem, err_deep=rel_fraction(row["deep"], fem), err_shallow=rel_fraction(row["shallow"], fem),
                       a_fem=r.scalars.max_contact_radius, h=point.settings.contact_size)
        rows.append(row)
    vg = np.geomspace(vs[0] / 1.5, vs[-1] * 1.5, 60)
    pg = [quiet_predict(fig12_case(float(v))) for v in vg]
    grid = dict(v=vg, deep=np.array([p["deep"]["max_depth_fit"] for p in pg]),
                shallow=np.array([p["shallow"]["max_depth_fit"] for p in pg]))
    return dict(rows=rows, grid=grid, vcr=vcr, dcr=dcr, points=points, runs=runs, levels=levels, main=main,
                conv_points=conv_points)


def crossings(rows) -> list[float]:
    """Velocities where |err_deep| - |err_shallow| changes sign (linear in log V0 between FEM points)."""
    pts = [(np.log(r["v0"]), abs(r["err_deep"]) - abs(r["err_shallow"])) for r in rows if "fem" in r]
    out = []
    for (x0, g0), (x1, g1) in zip(pts, pts[1:]):
        if g0 == 0:
            out.append(float(np.exp(x0)))
        elif g0 * g1 < 0:
            out.append(float(np.exp(x0 + (x1 - x0) * g0 / (g0 - g1))))
    return out


def plot(d: dict, out: Path) -> tuple[str, str]:
    rows = [r for r in d["rows"] if "fem" in r]
    g, vcr, dcr = d["grid"], d["vcr"], d["dcr"]
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.6))
    ax[0].loglog(g["v"], g["deep"] * 1e6, "b-", label="deep model (Table 1, Eq. 2)")
    ax[0].loglog(g["v"], g["shallow"] * 1e6, "g--", label="shallow model (Table 1, Hertz)")
    ax[0].loglog([r["v0"] for r in rows], [r["fem"] * 1e6 for r in rows], "ro", ms=5, label="FEM")
    ax[0].axhline(dcr * 1e6, color="0.4", ls=":", lw=0.8)
    ax[0].axvline(vcr, color="0.4", ls=":", lw=0.8)
    ax[0].text(vcr, dcr * 1e6, f" V_cr = {vcr:.3f} m/s\n delta_cr = {dcr * 1e6:.2f} um", fontsize=7, va="top")
    ax[0].set(xlabel="V0 [m/s]", ylabel=r"$\delta_m$ [um]", title="(a) maximum contact depth")
    ax[0].legend(fontsize=7)
    v = [r["v0"] for r in rows]
    ax[1].semilogx(v, [100 * r["err_deep"] for r in rows], "bo-", label="deep model vs FEM")
    ax[1].semilogx(v, [100 * r["err_shallow"] for r in rows], "gs--", label="shallow model vs FEM")
    for y in (-100 * DEEP_LOW_SPEED_ERROR, 0, 100 * DEEP_LOW_SPEED_ERROR):
        ax[1].axhline(y, color="0.6", lw=0.6, ls=":" if y else "-")
    ax[1].axvline(vcr, color="0.4", ls=":", lw=0.8, label="V_cr (Eq. 61)")
    for vx in crossings(rows):
        ax[1].axvline(vx, color="r", lw=0.8, ls="--")
        ax[1].text(vx, 0.95, f" |errors| cross\n {vx:.3f} m/s", color="r", fontsize=7, va="top",
                   transform=ax[1].get_xaxis_transform())
    ax[1].set(xlabel="V0 [m/s]", ylabel="(model - FEM) / FEM [%]", title="(b) relative error of the two models")
    ax[1].legend(fontsize=7)
    s = d["points"][0].settings
    caption = (f"Fig. 12 layout: E1 = 6 GPa, E2 = 72 GPa, h1 = 0.05 mm, h2 = 0.3 mm, R = 0.9 mm; {len(rows)} FEM points "
               f"from V_cr/{SPAN:g} to {SPAN:g} V_cr. FEM: mesh and dt follow the predicted contact, h = min(2h1/10, "
               f"a_m/12) x {d['main'][0]:g} (from {min(r['h'] for r in rows) * 1e3:.4f} to "
               f"{max(r['h'] for r in rows) * 1e3:.4f} mm), dt = t_t/{d['main'][1]}, penalty 100 E1'/h, outer radius "
               f"{OUTER_FACTOR} r_R; lowest speed: {settings_text(s, fig12_case(d['rows'][0]['v0']))}"
               if rows else "Fig. 12: FEM runs failed")
    return save(fig, out, "fig12", wrap(caption, 140)), caption


def report(d: dict, summary: Summary) -> Report:
    """report.md of the job (its claims added to `summary` first)."""
    rows = [r for r in d["rows"] if "fem" in r]
    vcr, dcr = d["vcr"], d["dcr"]
    complete = len(rows) == len(d["rows"])
    low = rows[0] if rows else None
    below = [r for r in rows if r["v0"] <= vcr * (1 + 1e-9)]
    dec = all(abs(b["err_deep"]) < abs(a["err_deep"]) for a, b in zip(below, below[1:]))
    summary.claim("The deep model's error exceeds 20 % at low speed", "Sec. 3.5, Fig. 12(b)", "> 20 %",
                  f"at V0 = {low['v0']:.4f} m/s (V_cr/{vcr / low['v0']:.0f}): {pct(low['err_deep'], 1)}" if low
                  else "runs failed",
                  verdict(abs(low["err_deep"]) > DEEP_LOW_SPEED_ERROR if low and d["rows"][0]["run"] is not None
                          else None, NOT_AVAILABLE))
    summary.claim("... and the deep model's error decreases as the speed increases (V0 <= V_cr)", "Sec. 3.5, Fig. 12(b)",
                  "decreases", "|deep error| = " + ", ".join(f"{100 * abs(r['err_deep']):.1f} %" for r in below)
                  if below else "runs failed", verdict(dec if len(below) >= 2 and complete else None, NOT_AVAILABLE))
    wrong = [r for r in rows if (abs(r["err_shallow"]) < abs(r["err_deep"])) != (r["v0"] <= vcr)]
    summary.claim("Below V_cr the shallow (Hertz) model is better, above it the deep model", "Sec. 3.5, Eq. 61, Fig. 12",
                  "V_cr separates them",
                  (f"{len(rows) - len(wrong)} of {len(rows)} FEM points agree"
                   + ("" if not wrong else "; not at V0 = " + ", ".join(f"{r['v0']:.4g}" for r in wrong) + " m/s")),
                  verdict(not wrong if complete and rows else None, NOT_AVAILABLE))
    xs = crossings(rows)
    summary.data.update(critical_velocity=vcr, critical_depth=dcr, crossings=xs, film_youngs_modulus=FILM_MODULUS,
                        plate_half_thickness=0.3e-3, fem_points=[(r["v0"], r["fem"]) for r in rows])
    cross_text = (", ".join(f"{x:.4f} m/s = {x / vcr:.3f} V_cr" for x in xs) if xs else "no crossing in the range")
    summary.claim("The velocity where the two error curves cross, against V_cr (Eq. 61)", "Sec. 3.5, Fig. 12(b)",
                  f"V_cr = {vcr:.4f} m/s", cross_text, MEASURED)
    at_vcr = min(rows, key=lambda r: abs(np.log(r["v0"] / vcr))) if rows else None
    if at_vcr is not None:
        summary.statements.append(f"At V0 = {at_vcr['v0']:.4f} m/s the FEM depth is {at_vcr['fem'] * 1e6:.3f} um against "
                                  f"delta_cr = {dcr * 1e6:.3f} um (Eq. 58).")
    table = [(f"{r['v0']:.4g}", f"{r['v0'] / vcr:.3g}", r["regime"], f"{r['fem'] * 1e6:.4f}", f"{r['deep'] * 1e6:.4f}",
              f"{r['shallow'] * 1e6:.4f}", pct(r["err_deep"], 1), pct(r["err_shallow"], 1),
              pct(rel_fraction(r["deep_ode"], r["fem"]), 1), pct(rel_fraction(r["shallow_ode"], r["fem"]), 1),
              "shallow" if abs(r["err_shallow"]) < abs(r["err_deep"]) else "deep",
              f"{r['a_fem'] * 1e6:.1f} / {r['a_fem'] / r['h']:.1f}") for r in rows]
    conv = [d["runs"][p] for p in d["conv_points"]]
    conv_rows, _ = convergence_rows(f"V0 = {d['rows'][0]['v0']:.4g}", conv, (
        ("max_depth_plate", "d_m [m]"), ("max_contact_radius", "contact radius [m]"), ("contact_duration", "t_t [s]"),
        ("restitution", "e")), d["levels"])
    title = f"Fig. 12: deep vs shallow model vs FEM -- {summary.preset} preset"
    return Report(title, (
        Section("Overview", [
             f"Case: Table A1 with E1 = {FILM_MODULUS / 1e9:g} GPa, h2 = 0.3 mm. V_cr = {vcr:.5f} m/s (Eq. 61), delta_cr "
             f"= {dcr * 1e6:.4f} um (Eq. 58).", "",
             f"FEM: level {d['main'][0]:g} h0 and t_t/{d['main'][1]}, h0 = {H0_RULE} "
             "(verification.studies.common.contact_settings), outer radius "
             f"{OUTER_FACTOR} r_R; lowest speed: {settings_text(d['points'][0].settings, fig12_case(d['rows'][0]['v0']))}.",
             ""], heading=""),
        summary.claims_section(),
        Section("Points (errors: (model - FEM)/FEM; Table 1 fits, and the ODEs of Eqs. 15 / 10)", [
             md_table(table, ["V0 [m/s]", "V0/V_cr", "regime (Eq. 61)", "FEM d_m [um]", "deep [um]", "shallow [um]",
                              "deep error", "shallow error", "deep ODE error", "shallow ODE error", "better",
                              "FEM contact radius [um] / elements"]), ""]),
        Section(f"Convergence (lowest speed, {levels_text(d['levels'])})", [
             convergence_table(conv_rows, "case", level_header(d["levels"])), ""]),
        Section("Re-contact", [d["runs"].recontact(), "", d["runs"].provenance(), ""])))


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)


def run(args, ap) -> int:
    """The study with parsed options (add_arguments); `ap`, its parser, is not needed."""
    args = prepared(args, NAME)
    summary = Summary(NAME, "Fig. 12: deep vs shallow model", f"coatimpact study {NAME}", args.preset,
                      args.out)
    d = compute(args.preset, args.out, args.workers)
    summary.failures = d["runs"].failures
    fig, cap = plot(d, args.out)
    summary.figure(fig, cap)
    summary.settings = settings_text(d["points"][0].settings, fig12_case(d["rows"][0]["v0"]))
    return summary.write(report(d, summary))


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study fig12`."""
    return job_main(sys.modules[__name__], argv)

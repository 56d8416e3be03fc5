"""Fig. 11: plate deflection under a SHALLOW impact (V0 = 0.2 m/s, h1 = 0.05 mm, h2 = 0.3 mm, Table A1
materials, R = 0.9 mm) at r = 1, 2, 4 mm from the impact centre.

Theory (Sec. 3.4, Table 1): the contact is Hertz's, F = (4/3) E1' R^(1/2) delta^(3/2), and the impact is Zener's
(Eq. 10) with T* and lambda* (Table 1). The deflection is Eq. 49 (a constant force I*_t/t*_t during the contact)
in the units of Eq. 50 with T -> T*: omega* / (alpha m_s V0) against t / T*, with the starred fits of Table 1
for I*_t and t*_t. A second comparison, Eq. 48 (Sneddon's convolution) with the FEM's own force history, separates
the plate model from the contact model.

The contact is small here: a_m = sqrt(2 R d_m) is about half the film thickness. The FEM mesh and time step follow
the predicted contact (verification.studies.common.contact_settings: h = a_m/12 at the default level, the fine
zone 1.6 a_m, dt = t*_t/400, the outer radius 2 r_R of t*_t); the report states a_m, the FEM's contact radius and
the elements across it, and the three-level convergence of the scalars and of the deflection peaks.

Verdicts: "the prediction of the shallow theory agrees well" (criterion stated: within AGREE_TOL of the FEM
peak at every r), and "the closer to the impact centre, the shallower the valley of the deflection curve"
(the valley = the largest drop of the curve below its running maximum; 0 for a monotone curve).
"""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.deflection import deflection_convolution, deflection_dimensionless
from coatimpact.analytic.fits import shallow_contact_duration, shallow_total_impulse
from coatimpact.analytic.plate import (bending_stiffness, shallow_dissipation_factor, shallow_time_scale,
                            zener_alpha_eq7)
from coatimpact.verification.fig4_cases import PROBE_RADII
from coatimpact.meshing.sizing import CELLS_ACROSS, predicted_contact, preset_levels
from coatimpact.verification.studies.common import (levels_text, Summary, contact_settings, convergence_rows,
                                         add_study_arguments, convergence_table, level_header, prepared,
                                         quiet_predict, run_points, settings_text)
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.runs.text import md_table, pct, rel_fraction, save, wrap
from coatimpact.runs.sweep import SweepPoint
from coatimpact.runs.summary import MEASURED, NOT_AVAILABLE, verdict

NAME = "fig11"
V0 = 0.2
#: "agrees well": max |Eq. 50 - FEM| within this fraction of the FEM peak at every probe radius (our criterion).
AGREE_TOL = 0.10
#: Valleys that differ by less than this (dimensionless deflection) count as equal.
VALLEY_NOISE = 1e-4


def fig11_case():
    return table_a1_case(0.3e-3, V0)


def settings_for(case, m, n):
    return contact_settings(case, m, n, probe_radii=PROBE_RADII, tail_factor=1.0)


def valley(w: np.ndarray) -> float:
    """The largest drop of a curve below its running maximum (starting from 0): 0 for a monotone rise."""
    w = np.asarray(w, float)
    return float(np.max(np.maximum.accumulate(np.r_[0.0, w])[1:] - w))


def compute(preset: str, out: Path, workers: int) -> dict:
    case = fig11_case()
    levels, main = preset_levels(preset)
    at_level = {(m, n): SweepPoint(case, settings_for(case, m, n), f"V0={V0} level {m}/{n}")     # (m, n) -> point
                for m, n in sorted(set(levels) | {main}, key=lambda x: -x[0])}
    points = list(at_level.values())
    runs = run_points(points, out / "runs", workers)
    pc = predicted_contact(case)
    p = quiet_predict(case)
    Ts, lam_s = shallow_time_scale(case), shallow_dissipation_factor(case)
    a, D = zener_alpha_eq7(case), bending_stiffness(case)
    It, tt = float(shallow_total_impulse(lam_s)), float(shallow_contact_duration(lam_s))
    d = dict(case=case, levels=levels, main=main, points=points, runs=runs, at_level=at_level, contact=pc, pred=p,
             Ts=Ts, lam_s=lam_s, alpha=a, D=D, It=It, tt=tt)
    fine = runs[at_level[main]]
    d["fine"] = fine
    if fine is not None:
        scale = a * case.sphere_mass * case.impact_velocity
        tb = fine.t / Ts
        stride = max(1, len(tb) // 400)
        d["curves"] = []
        for j, rp in enumerate(PROBE_RADII):
            w_fem = -fine.history["midplane_displacement_probes"][:, j] / scale
            w50 = deflection_dimensionless(rp, tb, a, D, Ts, It, tt)
            w48 = deflection_convolution(rp, fine.t[::stride], fine.t, fine.history["contact_force"], a, D) / scale
            peak = float(np.max(np.abs(w_fem)))
            after = tb > max(tt, fine.scalars.contact_duration / Ts)
            d["curves"].append(dict(r=rp, tb=tb, w_fem=w_fem, w50=w50, w48=w48, stride=stride, peak=peak,
                                    err50=float(np.max(np.abs(w50 - w_fem)) / peak),
                                    err50_after=float(np.max(np.abs(w50 - w_fem)[after]) / peak) if after.any()
                                    else float("nan"),
                                    err48=float(np.max(np.abs(w48 - w_fem[::stride])) / peak),
                                    valley_fem=valley(w_fem), valley50=valley(w50)))
    return d


def plot(d: dict, out: Path) -> tuple[str, str]:
    fig, ax = plt.subplots(figsize=(8, 5.2))
    for c in d.get("curves", []):
        ln = ax.plot(c["tb"], c["w_fem"], "-", lw=1.4, label=f"FEM r = {c['r'] * 1e3:g} mm")
        ax.plot(c["tb"], c["w50"], "--", color=ln[0].get_color(), label=f"Eq. (50), Table 1 shallow, r = {c['r'] * 1e3:g} mm")
        ax.plot(c["tb"][::c["stride"]], c["w48"], ":", color=ln[0].get_color(), lw=1.6,
                label=f"Eq. (48), FEM force, r = {c['r'] * 1e3:g} mm")
    ax.axvline(d["tt"], color="0.6", lw=0.6, ls=":")
    ax.set(xlabel=r"$\bar t^* = t/T^*$", ylabel=r"$\bar\omega^* = \omega^*/(\alpha m_s V_0)$",
           title=f"Fig. 11: V0 = {V0} m/s, h1 = 0.05 mm, h2 = 0.3 mm (shallow: lambda* = {d['lam_s']:.3f})")
    ax.legend(fontsize=6.5)
    fine = d["fine"]
    s = d["at_level"][d["main"]].settings
    pc = d["contact"]
    extra = ""
    if fine is not None:
        a_fem = fine.scalars.max_contact_radius
        extra = (f"; FEM contact radius {a_fem * 1e3:.4f} mm = {a_fem / s.contact_size:.1f} elements")
    caption = (f"Fig. 11 layout: plate-midplane deflection at r = 1, 2, 4 mm, FEM vs Eq. (50) with the shallow Table 1 "
               f"quantities (I*_t = {d['It']:.4f}, t*_t = {d['tt']:.3f} T*) and vs Eq. (48) with the FEM force. FEM "
               f"{settings_text(s, d['case'])}; predicted a_m = sqrt(2 R d*_m) = {pc['a_m'] * 1e3:.4f} mm{extra}; "
               f"convergence over {len(d['levels'])} level(s) in report.md")
    return save(fig, out, "fig11", wrap(caption, 130)), caption


def _claims(d: dict, summary: Summary) -> None:
    """The job's claims: Eq. 50 (shallow Table 1) against the FEM deflection, the valley depth against r, and
    Eq. 48 with the FEM force."""
    curves = d.get("curves", [])
    ok50 = all(c["err50"] <= AGREE_TOL for c in curves) if len(curves) == len(PROBE_RADII) else None
    summary.claim(f"Fig. 11: the shallow theory (Eq. 49/50 with Table 1's starred I*_t, t*_t) agrees well with the "
                  f"FEM deflection (criterion: within {100 * AGREE_TOL:g} % of the FEM peak at r = 1, 2, 4 mm)",
                  "Sec. 3.4, Fig. 11", "agrees well",
                  ", ".join(f"r = {c['r'] * 1e3:g} mm: {100 * c['err50']:.1f} %" for c in curves) or "run failed",
                  verdict(ok50, NOT_AVAILABLE))
    vals = [c["valley_fem"] for c in curves]
    summary.claim("The closer to the impact centre, the shallower the valley of the deflection curve (FEM; verdict: "
                  "non-decreasing with r and deeper at 4 mm than at 1 mm)",
                  "Sec. 3.4, Fig. 11", "shallower closer in",
                  "valley depth (largest drop below the running maximum) at r = 1, 2, 4 mm: "
                  + ", ".join(f"{v:.4f}" for v in vals) + " (Eq. 50: " + ", ".join(f"{c['valley50']:.4f}" for c in curves)
                  + ")" if curves else "run failed",
                  verdict(all(b >= a - VALLEY_NOISE for a, b in zip(vals, vals[1:])) and vals[-1] > vals[0] + VALLEY_NOISE
                          if len(vals) == len(PROBE_RADII) else None, NOT_AVAILABLE))
    summary.claim("Eq. 48 (Sneddon) with the FEM's own force history reproduces the FEM deflection",
                  "Sec. 3.2, Eq. 48", "(basis of Eqs. 49, 50)",
                  ", ".join(f"r = {c['r'] * 1e3:g} mm: {100 * c['err48']:.1f} % of the peak" for c in curves)
                  or "run failed", MEASURED if curves else NOT_AVAILABLE)


def _scalar_rows(p: dict, fine) -> list[tuple]:
    """d_m, t_t, e, F_m of the FEM (its finest run `fine`) against the shallow and deep fits of Table 1 and the
    shallow ODE (`p`: analytic.model.predict)."""
    rows = []
    s = fine.scalars
    for label, key, dk, sk in (("d_m [m]", "max_depth_plate", "max_depth", "max_depth"),
                               ("t_t [s]", "contact_duration", "contact_duration", "contact_duration"),
                               ("e", "restitution", "restitution", "restitution"),
                               ("F_m [N]", "max_force", "max_force", "max_force")):
        fem = getattr(s, key)
        sh, dp = p["shallow"][f"{sk}_fit"], p["deep"][f"{dk}_fit"]
        rows.append((label, f"{fem:.5g}", f"{sh:.5g} ({pct(rel_fraction(sh, fem), 1)})",
                     f"{dp:.5g} ({pct(rel_fraction(dp, fem), 1)})",
                     f"{p['shallow'][sk + '_ode']:.5g}"))
    return rows


def _contact_rows(d: dict, summary: Summary) -> list[tuple]:
    """The predicted, Hertz and FEM contact radii and the elements across each (and the statement of them)."""
    case, pc, p, s = d["case"], d["contact"], d["pred"], d["fine"].scalars
    s_main = d["at_level"][d["main"]].settings
    a_fem = s.max_contact_radius
    summary.statements.append(
        f"Fig. 11 contact: predicted a_m = sqrt(2 R d*_m) = {pc['a_m'] * 1e6:.1f} um (Hertz radius sqrt(R d*_m) = "
        f"{np.sqrt(case.sphere_radius * p['shallow']['max_depth_fit']) * 1e6:.1f} um), FEM contact radius "
        f"{a_fem * 1e6:.1f} um = {a_fem / s_main.contact_size:.1f} elements of {s_main.contact_size * 1e6:.2f} um.")
    return [("predicted a_m = sqrt(2 R d*_m)", f"{pc['a_m'] * 1e6:.2f} um",
             f"{pc['a_m'] / s_main.contact_size:.1f}"),
            ("Hertz contact radius sqrt(R d*_m)", f"{np.sqrt(case.sphere_radius * p['shallow']['max_depth_fit']) * 1e6:.2f} um",
             f"{np.sqrt(case.sphere_radius * p['shallow']['max_depth_fit']) / s_main.contact_size:.1f}"),
            ("FEM contact radius (max over the contact)", f"{a_fem * 1e6:.2f} um", f"{a_fem / s_main.contact_size:.1f}")]


def _convergence_rows(d: dict) -> list[tuple]:
    """The scalars and the peak deflection at each probe radius over the resolutions."""
    conv = [d["runs"][d["at_level"][lv]] for lv in d["levels"]]
    conv_rows, _ = convergence_rows(f"V0 = {V0}", conv, (
        ("max_depth_plate", "d_m [m]"), ("contact_duration", "t_t [s]"), ("restitution", "e"), ("max_force", "F_m [N]"),
        ("max_contact_radius", "contact radius [m]"),
        *[((lambda r, j=j: np.max(-r.history["midplane_displacement_probes"][:, j])), f"peak deflection r = {rp * 1e3:g} mm [m]")
          for j, rp in enumerate(PROBE_RADII)]), d["levels"])
    return conv_rows


def report(d: dict, summary: Summary) -> Report:
    """report.md of the job (its claims added to `summary` first)."""
    case, p, fine = d["case"], d["pred"], d["fine"]
    s_main = d["at_level"][d["main"]].settings
    _claims(d, summary)
    rows = _scalar_rows(p, fine) if fine is not None else []
    res_rows = _contact_rows(d, summary) if fine is not None else []
    conv_rows = _convergence_rows(d)
    curves = d.get("curves", [])
    h0 = d["points"][0].settings.contact_size / max(d["levels"][0][0], 1)
    title = f"Fig. 11: plate deflection under a shallow impact (V0 = {V0} m/s) -- {summary.preset} preset"
    return Report(title, (
        Section("Overview", [
             f"Regime: {p['regime']} (V_cr = {p['critical_velocity']:.4f} m/s by Eq. 61; delta_cr = "
             f"{p['critical_depth'] * 1e6:.3f} um, Eq. 58). Shallow model (Table 1): T* = {d['Ts'] * 1e6:.4f} us, lambda* = "
             f"{d['lam_s']:.4f}, I*_t = {d['It']:.4f} m_s V0, t*_t = {d['tt']:.4f} T*; alpha = {d['alpha']:.5g} s/kg, "
             f"D = {d['D']:.5g} N m (Eqs. 6, 7).", "",
             f"FEM: {settings_text(s_main, case)}; the mesh and time step follow the predicted contact "
             f"(h0 = a_m/{CELLS_ACROSS} = {h0 * 1e6:.3f} um, fine zone, t*_t and 2 r_R given explicitly; "
             "verification.studies.common.contact_settings). Deflection = plate-midplane displacement at r.", ""],
                heading=""),
        summary.claims_section(),
        Section("The contact and its resolution (default level)", [
             md_table(res_rows, ["radius", "value", "elements across"]) if res_rows else "(run failed)", ""]),
        Section("FEM scalars against the models (fits of Table 1; in brackets vs the FEM)", [
             md_table(rows, ["quantity", "FEM", "shallow (Table 1)", "deep (Table 1)", "shallow ODE (Eq. 10)"])
             if rows else "(run failed)", ""]),
        Section("Deflection (max |theory - FEM| / FEM peak; valley = largest drop below the running maximum)", [
             md_table([(f"{c['r'] * 1e3:g}", f"{c['peak']:.4f}", f"{100 * c['err50']:.1f} %",
                        f"{100 * c['err50_after']:.1f} %", f"{100 * c['err48']:.1f} %",
                        f"{c['valley_fem']:.4f}", f"{c['valley50']:.4f}") for c in curves],
                      ["r [mm]", "FEM peak", "Eq. 50 (shallow Table 1)", "Eq. 50 after the contact",
                       "Eq. 48 (FEM force)", "valley FEM", "valley Eq. 50"]), "",
             "Eq. 49 takes the force constant (I*_t/t*_t) during the contact (Medick); the column 'after the contact' "
             "(t > t*_t) isolates the total impulse of the shallow model from that assumption.", ""]),
        Section(f"Convergence ({levels_text(d['levels'])})", [
             "The contact radius is where the penalty penetration changes sign between two top-surface nodes (linear "
             "interpolation); with the penalty stiffness following h it is the least converged quantity.", "",
             convergence_table(conv_rows, "case", level_header(d["levels"], "t*_t")), ""]),
        Section("Re-contact", [d["runs"].recontact(), "", d["runs"].provenance(), ""])))


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)


def run(args, ap) -> int:
    """The study with parsed options (add_arguments); `ap`, its parser, is not needed."""
    args = prepared(args, NAME)
    summary = Summary(NAME, "Fig. 11: shallow-impact plate deflection", f"coatimpact study {NAME}",
                      args.preset, args.out)
    d = compute(args.preset, args.out, args.workers)
    summary.failures = d["runs"].failures
    fig, cap = plot(d, args.out)
    summary.figure(fig, cap)
    summary.settings = settings_text(d["points"][-1].settings, d["case"])
    return summary.write(report(d, summary))


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study fig11`."""
    return job_main(sys.modules[__name__], argv)

"""Conclusion (2), Sec. 3.3, Eq. 57: near lambda -> 0 the sphere's energy loss xi = 1 - e^2 grows as V0^(1/3)
on the coated plate, and as V0^(1/5) on the bare plate (Peng et al. 2021b, Zener).

Why: for small lambda, xi = 3.460 lambda (Eq. 56) with lambda ~ V0^(1/3) (Eq. 19: the film's quadratic law,
Eq. 2, T ~ V0^(-1/3)); on a bare plate the contact is Hertz's (F ~ delta^(3/2)), T* ~ V0^(-1/5), and Zener's
lambda* = alpha m_s / T* ~ V0^(1/5), xi* = 2.755 lambda* (Table 1).

What "bare" means here. The coated plate is Table A2's thickest (lambda = 0.05 row: 2h2 = 1.6 mm, 2h1 = 0.1 mm,
Table A1 materials). The bare plate is the same 1.6 mm substrate without the film: a homogeneous plate of the
plate material (E2, nu2, rho2), the sphere touching the plate itself, so the contact is Hertz's with E' = E2'.
In the FEM its top 0.1 mm layer is a "film" of plate material (the mesh's fine contact layer; there is no
interface, the materials are equal) on 1.5 mm of plate. Its theory: Hertz with E2', alpha and D of the
homogeneous 1.6 mm plate (Eq. 5 with the exact bending stiffness), lambda* = alpha m_s / T*.

FEM: 6 velocities from 2 to 20 m/s on each plate (all above V_cr = 0.51 m/s of the coated plate, and d_m/(2h1)
<= 0.33, inside the deep model's calibrated depth). The mesh and the time step follow the predicted contact
(contact_settings; Hertz for the bare plate). Slope b of log xi against log V0 by least squares, with its
standard error and a discretisation bound 2 delta / ln(V_max/V_min), delta = the last convergence change of xi
at the middle velocity (three levels refined by 2, per plate). The theory's own slope over the same velocities
(the ODE's xi: finite lambda bends Eq. 54 below its tangent) is the reference at these lambda; the exponents
1/3 and 1/5 are the lambda -> 0 limits.

Verdicts: (i) the claimed exponent: each FEM slope is nearer to its claimed exponent than to the other and
misses it by no more than the theory's own slope at these lambda does (+ 2 sigma); (ii) the coated and the bare
slopes differ by more than 2 sigma. Measured beside (the paper claims nothing there): each FEM slope against its
theory's slope at the same finite lambda.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.case import CoatedPlateCase, table_a1_case
from coatimpact.analytic.ode import DEEP, SHALLOW, solve_reference
from coatimpact.analytic.plate import (bending_stiffness_exact, dissipation_factor, shallow_time_scale,
                            zener_alpha)
from coatimpact.meshing.sizing import preset_levels
from coatimpact.verification.studies.common import (H0_RULE, levels_text, Summary, contact_settings, convergence_rows,
                                         add_study_arguments, convergence_table, level_header, level_points,
                                         prepared, run_points, settings_text)
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.runs.text import md_table, save, wrap
from coatimpact.runs.sweep import SweepPoint
from coatimpact.runs.summary import MEASURED, NOT_AVAILABLE, verdict

NAME = "conclusion2"
PLATE_HALF = 0.8e-3
V_RANGE = (2.0, 20.0)
POINTS = {"coarse": 4, "quick": 6, "default": 6}
CLAIMED = {"coated": 1 / 3, "bare": 1 / 5}
PLATES = ("coated", "bare")


def coated_case(v0: float) -> CoatedPlateCase:
    return table_a1_case(PLATE_HALF, v0)


def bare_case(v0: float) -> CoatedPlateCase:
    """The 1.6 mm substrate alone: its top 0.1 mm (the mesh's contact layer) is plate material."""
    c = coated_case(v0)
    return c.with_(film_youngs_modulus=c.plate_youngs_modulus, film_poisson_ratio=c.plate_poisson_ratio,
                   film_density=c.plate_density, plate_thickness=c.plate_thickness - c.film_thickness, gamma=1.0)


def theory_lambda(plate: str, case: CoatedPlateCase) -> float:
    """lambda (coated, Eq. 17) or Zener's lambda* of the homogeneous plate (bare)."""
    if plate == "coated":
        return dissipation_factor(case)
    return zener_alpha(case, bending_stiffness_exact(case)) * case.sphere_mass / shallow_time_scale(case)


def theory_xi(plate: str, lam: float) -> float:
    return solve_reference(lam, DEEP if plate == "coated" else SHALLOW).energy_loss


def slope(v, xi) -> tuple[float, float]:
    """(b, standard error of b) of log xi = a + b log V0 (least squares; SE from the residuals, n >= 3)."""
    x, y = np.log(np.asarray(v, float)), np.log(np.asarray(xi, float))
    A = np.vstack([np.ones_like(x), x]).T
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ coef
    sxx = float(np.sum((x - x.mean()) ** 2))
    se = math.sqrt(float(np.sum(res**2)) / (len(x) - 2) / sxx) if len(x) > 2 else float("nan")
    return float(coef[1]), se


def settings_for(plate, case, m, n):
    """common.contact_settings at level (m, n): the predicted contact of the coated plate, Hertz's of the bare one
    (model 'shallow')."""
    return contact_settings(case, m, n, model="auto" if plate == "coated" else "shallow")


def compute(preset: str, out: Path, workers: int) -> dict:
    levels, main = preset_levels(preset)
    vs = np.geomspace(*V_RANGE, POINTS[preset])
    make = {"coated": coated_case, "bare": bare_case}
    points, at_speed, conv = [], {}, {}         # (plate, V0) -> its point at the main level; plate -> levels
    vmid = float(vs[len(vs) // 2])
    for plate in PLATES:
        for v in vs:
            case = make[plate](float(v))
            at_speed[(plate, float(v))] = SweepPoint(case, settings_for(plate, case, *main),
                                                     f"{plate} V0={v:.4g} {main[0]}h0/{main[1]}")
            points.append(at_speed[(plate, float(v))])
        mid = make[plate](vmid)
        conv[plate] = level_points(at_speed[(plate, vmid)], levels, main, lambda m, n: SweepPoint(
            mid, settings_for(plate, mid, m, n), f"{plate} V0={vmid:.4g} {m}h0/{n}"))
        points += [p for p in conv[plate] if p is not at_speed[(plate, vmid)]]
    runs = run_points(points, out / "runs", workers)
    data = {}
    for plate in PLATES:
        rows = []
        for v in vs:
            case = make[plate](float(v))
            lam = theory_lambda(plate, case)
            r = runs[at_speed[(plate, float(v))]]
            row = dict(v0=float(v), lam=lam, xi_theory=theory_xi(plate, lam), run=r)
            if r is not None:
                e = r.scalars.restitution
                row.update(e=e, xi=1 - e**2, recontact=bool(r.scalars.recontact))
            rows.append(row)
        ok = [r for r in rows if "xi" in r]
        b, se = slope([r["v0"] for r in ok], [r["xi"] for r in ok]) if len(ok) >= 3 else (float("nan"), float("nan"))
        bt, _ = slope([r["v0"] for r in rows], [r["xi_theory"] for r in rows])
        crows, worst = convergence_rows(plate, [runs[p] for p in conv[plate]], (
            (lambda r: 1 - r.scalars.restitution ** 2, "xi"), ("restitution", "e"),
            ("max_depth_plate", "d_m [m]")), levels)
        xi_change = worst_xi(runs, conv[plate])
        disc = 2 * xi_change / math.log(V_RANGE[1] / V_RANGE[0]) if np.isfinite(xi_change) else 0.0
        data[plate] = dict(rows=rows, b=b, se=se, b_theory=bt, disc=disc, sigma=math.hypot(se if np.isfinite(se) else 0,
                                                                                          disc),
                           conv_rows=crows, complete=len(ok) == len(rows))
    return dict(data=data, points=points, runs=runs, levels=levels, main=main, vs=vs, vmid=vmid, at_speed=at_speed)


def worst_xi(runs, points) -> float:
    """|last change| of xi between the two finest levels (relative), nan with fewer than two levels."""
    res = [runs[p] for p in points]
    if len(res) < 2 or any(r is None for r in res):
        return float("nan")
    a, b = (1 - r.scalars.restitution ** 2 for r in res[-2:])
    return abs(b / a - 1)


def plot(d: dict, out: Path) -> tuple[str, str]:
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.6))
    for plate, color in zip(PLATES, ("b", "g")):
        p = d["data"][plate]
        rows = [r for r in p["rows"] if "xi" in r]
        v = np.array([r["v0"] for r in p["rows"]])
        ax[0].loglog(v, [r["xi_theory"] for r in p["rows"]], color + "-", lw=1,
                     label=f"{plate}: theory (ODE), slope {p['b_theory']:.3f}")
        ax[0].loglog([r["v0"] for r in rows], [r["xi"] for r in rows], color + "o",
                     label=f"{plate}: FEM, slope {p['b']:.3f} +- {p['sigma']:.3f}")
        ref = rows[0]["xi"] if rows else p["rows"][0]["xi_theory"]
        ax[0].loglog(v, ref * (v / v[0]) ** CLAIMED[plate], color + ":", lw=0.8,
                     label=f"V0^(1/{round(1 / CLAIMED[plate])})")
        ax[1].plot([r["lam"] for r in rows], [r["xi"] / r["lam"] for r in rows], color + "o", label=f"{plate}: FEM")
        ax[1].plot([r["lam"] for r in p["rows"]], [r["xi_theory"] / r["lam"] for r in p["rows"]], color + "-", lw=1,
                   label=f"{plate}: theory (ODE)")
    ax[1].axhline(3.460, color="b", ls=":", lw=0.7)
    ax[1].axhline(2.755, color="g", ls=":", lw=0.7)
    ax[0].set(xlabel="V0 [m/s]", ylabel=r"$\xi = 1 - e^2$", title="(a) energy loss of the sphere")
    ax[1].set(xlabel=r"$\lambda$ (coated, Eq. 17) or $\lambda^*$ (bare, Zener)", ylabel=r"$\xi/\lambda$",
              title="(b) xi / lambda (dotted: 3.460 coated, Eq. 56; 2.755 bare, Table 1)")
    ax[0].legend(fontsize=7)
    ax[1].legend(fontsize=7)
    s = d["points"][0].settings
    caption = (f"Conclusion (2): xi against V0 on the coated plate (2h2 = 1.6 mm, 2h1 = 0.1 mm, Table A1) and on the bare "
               f"1.6 mm plate (Hertz on the plate material). FEM at level {d['main'][0]:g} h0, t_t/{d['main'][1]}, "
               f"h0 = {H0_RULE}; coated at 2 m/s: {settings_text(s, coated_case(d['vs'][0]))}")
    return save(fig, out, "conclusion2", wrap(caption, 140)), caption


def _point_rows(D: dict) -> list[tuple]:
    """The rows of the points table: each plate's velocities, e, xi of the FEM and of the theory."""
    return [(plate, f"{r['v0']:.4g}", f"{r['lam']:.4f}", f"{r.get('e', float('nan')):.5f}",
             f"{r.get('xi', float('nan')):.5f}", f"{r['xi_theory']:.5f}",
             f"{100 * (r.get('xi', float('nan')) / r['xi_theory'] - 1):+.1f} %", "yes" if r.get("recontact") else "no")
            for plate in PLATES for r in D[plate]["rows"]]


def report(d: dict, summary: Summary) -> Report:
    """report.md of the job (its claims added to `summary` first)."""
    D = d["data"]
    for plate, other in (("coated", "bare"), ("bare", "coated")):
        p = D[plate]
        claimed, alt = CLAIMED[plate], CLAIMED[other]
        have = p["complete"] and np.isfinite(p["b"])
        corrected = p["b"] * claimed / p["b_theory"]
        lam = [r["lam"] for r in p["rows"]]
        # the claim is the lambda -> 0 exponent: the FEM slope may miss it by as much as the theory itself does at
        # these finite lambda (plus 2 sigma), and must be nearer to it than to the other plate's exponent
        ok = (abs(p["b"] - claimed) <= abs(p["b_theory"] - claimed) + 2 * p["sigma"]
              and abs(p["b"] - claimed) < abs(p["b"] - alt)) if have else None
        summary.claim(f"xi ~ V0^(1/{round(1 / claimed)}) for the {plate} plate near lambda -> 0 (verdict: the FEM slope "
                      "is nearer to this exponent than to the other, and misses it by no more than the theory's own "
                      "slope at these lambda, + 2 sigma)", "Conclusion (2), Sec. 3.3, Eq. 57", f"exponent {claimed:.4f}",
                      f"FEM slope {p['b']:.4f} +- {p['sigma']:.4f} (fit SE {p['se']:.4f}, discretisation {p['disc']:.4f}); "
                      f"theory's slope over the same V0 (lambda {min(lam):.3f}-{max(lam):.3f}) {p['b_theory']:.4f}; "
                      f"FEM slope scaled to lambda -> 0: {corrected:.4f}", verdict(ok, NOT_AVAILABLE))
        dev = [r["xi"] / r["xi_theory"] - 1 for r in p["rows"] if "xi" in r]
        agree = "within" if abs(p["b"] - p["b_theory"]) <= 2 * p["sigma"] else "outside"
        summary.claim(f"{plate} plate at these finite lambda: the FEM slope against the theory's slope (no claim in the "
                      "paper; shown for the model's accuracy)",
                      "Sec. 3.3, Eq. 54" if plate == "coated" else "Table 1 (Zener), Sec. 3.3",
                      f"{p['b_theory']:.4f} (ODE at these lambda)",
                      f"{p['b']:.4f} +- {p['sigma']:.4f} ({agree} 2 sigma of the theory's); FEM xi vs theory "
                      + (f"{100 * min(dev):+.1f} to {100 * max(dev):+.1f} %" if dev else "n/a"),
                      MEASURED if have else NOT_AVAILABLE)
    c, b = D["coated"], D["bare"]
    sig = math.hypot(c["sigma"], b["sigma"])
    summary.claim("The coated plate's exponent exceeds the bare plate's (1/3 vs 1/5)", "Conclusion (2)",
                  "1/3 > 1/5", f"difference of the FEM slopes {c['b'] - b['b']:.4f} +- {sig:.4f}",
                  verdict(c["b"] - b["b"] > 2 * sig if c["complete"] and b["complete"] else None, NOT_AVAILABLE))
    rows = _point_rows(D)
    title = f"Conclusion (2): xi against V0, coated vs bare plate -- {summary.preset} preset"
    return Report(title, (
        Section("Overview", [
             "Bare plate: the 1.6 mm substrate without the film (homogeneous plate material; in the FEM its top 0.1 mm is "
             "a 'film' of plate material, i.e. no interface), so the contact is Hertz's with E2'. Theory: lambda (Eq. 17) "
             "and the deep ODE (Eq. 15) for the coated plate; Zener's lambda* with the homogeneous plate's alpha, D "
             "(Eq. 5) and the shallow ODE (Eq. 10) for the bare plate.", "",
             f"FEM: level {d['main'][0]:g} h0, t_t/{d['main'][1]}, h0 = {H0_RULE} (contact_settings). "
             f"Coated at {d['vs'][0]:g} m/s: {settings_text(d['points'][0].settings, coated_case(d['vs'][0]))}. Bare at "
             f"{d['vs'][0]:g} m/s: {settings_text(d['points'][len(d['vs'])].settings, bare_case(d['vs'][0]))}.", ""], heading=""),
        summary.claims_section(["",
             "sigma = sqrt(SE^2 + disc^2), disc = 2 delta / ln(V_max/V_min) with delta the last convergence change of "
             "xi at the middle velocity. 'Scaled to lambda -> 0' multiplies the FEM slope by (claimed exponent)/(theory's "
             "slope over the range): the part of the deviation that Eq. 54's curvature explains removed.", ""]),
        Section("Points", [
             md_table(rows, ["plate", "V0 [m/s]", "lambda or lambda*", "e FEM", "xi FEM", "xi theory (ODE)",
                             "FEM vs theory", "re-contact"]), ""]),
        Section(f"Convergence (V0 = {d['vmid']:.4g} m/s on each plate, {levels_text(d['levels'])})", [
             convergence_table(D["coated"]["conv_rows"] + D["bare"]["conv_rows"], "plate", level_header(d["levels"])),
             ""]),
        Section("Re-contact", [d["runs"].recontact(), "", d["runs"].provenance(), ""])))


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)


def run(args, ap) -> int:
    """The study with parsed options (add_arguments); `ap`, its parser, is not needed."""
    args = prepared(args, NAME)
    summary = Summary(NAME, "Conclusion (2): xi ~ V0^(1/3) coated vs V0^(1/5) bare",
                      f"coatimpact study {NAME}", args.preset, args.out)
    d = compute(args.preset, args.out, args.workers)
    summary.failures = d["runs"].failures
    fig, cap = plot(d, args.out)
    summary.figure(fig, cap)
    summary.settings = settings_text(d["points"][0].settings, coated_case(d["vs"][0]))
    return summary.write(report(d, summary))


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study conclusion2`."""
    return job_main(sys.modules[__name__], argv)

"""Fig. 6: does the plate radius matter? (Sec. 3.1, Eq. 38; lambda = 0.6. (a) the coated plate, h2 = 0.3 mm,
V0 = 54.398 m/s; (b) the same plate without the film.)

The paper's argument: Zener's plate is infinite, so the sphere must leave before a wave reflected at the plate's
(fixed) edge returns to the impact centre; a wave of speed c returns after 2 r0 / c, so the plate radius must
exceed r = t_t c / 2 (Eq. 38) for c = c_P > c_S > c_R (longitudinal, shear, Rayleigh). The paper ran r0 in each
band r0 < r_R, r_R <= r0 < r_S, r_S <= r0 < r_P, r0 >= r_P with the edge fixed and found "the contact history
almost the same as long as r0 >= r_R", so that "the Rayleigh wave reflection matters, the longitudinal and shear
waves do not" (Fig. 6(a)). For Fig. 6(b): "similar FEM simulations were performed on the bare plate ... compared
with the Zener solution. The results are the same as those of the coated plate".

Here: one FEM run per band and plate (the edge fixed, as in the paper and in fem.dynamic), r0 at the band's middle
(0.5 r_R below r_R, 1.5 r_P above r_P), r_R, r_S, r_P from Eq. 38 with the theory's t_t: Eq. 36 for the coated
plate, Table 1's t*_t (Peng et al. 2021b) for the bare one. Each run is compared with the largest radius of its
plate: d_m, t_t, e, and the depth history (max |delta - delta_ref| / delta_m over the first contact), and the time at
which the history first departs from it (1 % of delta_m) against the return times 2 r0/c of the three waves. Two
histories "agree" when every change is below AGREE_TOL (or three times the FEM's own discretisation change, if
that is larger). The convergence evidence is the three-level run of the r_R <= r0 < r_S case of each plate (the
one closest to the paper's threshold).

The bare plate of Fig. 6(b): the Fig. 6(a) plate without its film (studies.common.without_film, the same
construction as Conclusion (2)'s bare plate): a homogeneous 0.6 mm plate of the Table A1 plate material, the
sphere on it (Hertz, E' = E2'). Its theory is Zener's: Eq. 10 made dimensionless with T* (Table 1) and
lambda* = alpha m_s / T* with alpha and D of the homogeneous plate (Eq. 5 with the exact D,
studies.conclusion2.theory_lambda). The paper's caption gives lambda = 0.6 for the whole figure: the bare plate's
V0 is set so that lambda* = 0.6 (lambda* ~ V0^(1/5)). Its mesh and time step follow the predicted Hertz contact
(studies.common.contact_settings, model 'shallow'). The FEM depth is the sphere minus the midplane of the FEM's
plate layer, which lies h1 below the homogeneous plate's midplane (the top 2h1 is the contact layer): an offset
of the definition that is the same at every radius, so it enters the comparison with the theory, not the
comparison between radii (the claim).
"""
from __future__ import annotations

import sys

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.fits import contact_duration_eq36, shallow_contact_duration
from coatimpact.analytic.ode import DEEP, SHALLOW, solve_reference
from coatimpact.analytic.plate import dissipation_factor, shallow_time_scale, time_scale
from coatimpact.analytic.waves import (longitudinal_wave_speed, minimum_plate_radii, rayleigh_wave_speed,
                                       shear_wave_speed)
from coatimpact.fem.impact_scalars import depth_candidates
from coatimpact.verification.fig4_cases import fig4_case
from coatimpact.meshing.sizing import PAPER_CONTACT_SIZE, preset_levels
from coatimpact.verification.studies.common import (H0_RULE, PAPER_H0_TEXT, levels_text, Runs, Summary, contact_settings, convergence_rows,
                                                    add_study_arguments, convergence_table, level_header,
                                                    level_points, prepared, run_points, settings_text, without_film)
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.runs.text import md_table, pct, rel_fraction, save, wrap
from coatimpact.verification.studies.conclusion2 import theory_lambda
from coatimpact.runs.sweep import SweepPoint
from coatimpact.runs.summary import MEASURED, NOT_AVAILABLE, verdict

NAME = "fig6"
LAM = 0.6
#: The two panels of Fig. 6: (a) the coated plate, (b) the same plate without the film.
PLATES = ("coated", "bare")
PANEL = {"coated": "a", "bare": "b"}
#: Two runs agree when d_m, t_t, e and the depth history differ by less than this (relative; history: / d_m).
AGREE_TOL = 0.01
#: The history departs from the reference when |delta - delta_ref| exceeds this fraction of d_m.
ONSET_TOL = 0.01
BANDS = ("r0 < r_R", "r_R <= r0 < r_S", "r_S <= r0 < r_P", "r0 >= r_P")
CONVERGENCE_BAND = 1
QUANTITIES = (("max_depth_plate", "d_m"), ("contact_duration", "t_t"), ("restitution", "e"), ("max_force", "F_m"))
CHANGES = ("d_m", "t_t", "e", "history")


def plate_case(plate: str):
    """(case, note) of a panel: (a) the Table A2 lambda = 0.6 row (verify-fig4's case); (b) that plate without its
    film (common.without_film), V0 such that Zener's lambda* (conclusion2.theory_lambda) is 0.6: lambda* ~ V0^(1/5)
    (alpha does not depend on V0, T* ~ V0^(-1/5), Table 1), so V0 = 1 m/s (0.6 / lambda*(1 m/s))^5."""
    coated, note = fig4_case(LAM)
    if plate == "coated":
        return coated, note
    bare = without_film(coated)
    v0 = (LAM / theory_lambda("bare", bare.with_(impact_velocity=1.0))) ** 5
    bare = bare.with_(impact_velocity=v0)
    total = bare.plate_thickness + bare.film_thickness
    return bare, (f"the Fig. 6(a) plate without its film: homogeneous {total * 1e3:.3g} mm plate (E2 = "
                  f"{bare.plate_youngs_modulus / 1e9:g} GPa, nu2 = {bare.plate_poisson_ratio:g}, rho2 = "
                  f"{bare.plate_density:g} kg/m^3), R = {bare.sphere_radius * 1e3:g} mm, V0 = {v0:.4g} m/s, for which "
                  f"Zener's lambda* = {theory_lambda('bare', bare):.4f}")


def theory(plate: str, case) -> dict:
    """lambda, the time scale T, the contact-law exponent and t_t [s] of the plate's model: the deep model
    (Eqs. 14, 17, 15; t_t of Eq. 36) for the coated plate, Zener's with Hertz contact (T*, lambda*, Eq. 10; t*_t of
    Table 1) for the bare one; `ode` is the adaptive solution of the model's ODE."""
    if plate == "coated":
        lam, T = dissipation_factor(case), time_scale(case)
        n, tt, name = DEEP, float(contact_duration_eq36(lam)) * T, "deep ODE (Eq. 15)"
    else:
        lam, T = theory_lambda("bare", case), shallow_time_scale(case)
        n, tt, name = SHALLOW, float(shallow_contact_duration(lam)) * T, "Zener (Hertz contact, Eq. 10)"
    return dict(lam=lam, T=T, exponent=n, t_t=tt, name=name, ode=solve_reference(lam, n))


def band_radii(case, contact_duration: float):
    """(r_R, r_S, r_P) of Eq. 38 for the theory's t_t [s], and one radius in each band."""
    w = minimum_plate_radii(case, contact_duration)
    rR, rS, rP = w["r_R"], w["r_S"], w["r_P"]
    return w, (0.5 * rR, 0.5 * (rR + rS), 0.5 * (rS + rP), 1.5 * rP)


#: The element rule of each panel (common.contact_settings): verify-fig4's fixed element for the coated plate, the
#: predicted Hertz contact for the bare one.
PLATE_ELEMENT = {"coated": dict(element=PAPER_CONTACT_SIZE), "bare": dict(model="shallow")}


def settings_for(plate, case, r0, m, n):
    """The coated plate: verify-fig4's mesh (h = m h0, h0 = 2h1/10 = 0.01 mm) and dt = t_t(Eq. 36)/n; the bare
    plate: h and dt from the predicted Hertz contact (model 'shallow'); both by common.contact_settings
    (PLATE_ELEMENT). Outer radius r0 (edge fixed); each run continues one theory t_t after the first separation
    (re-contacts are flagged)."""
    return contact_settings(case, m, n, **PLATE_ELEMENT[plate], outer_radius=r0, tail_factor=1.0)


def compute(preset: str, out, workers: int = 1) -> dict:
    """Both panels' runs in one sweep (out/runs). Returns dict(plates={plate: its case, theory, radii, points,
    band_points (one per band, at the main level), conv_points (the convergence band at each level)}, runs, levels,
    main, points)."""
    levels, (m, n) = preset_levels(preset)
    plates, points = {}, []
    for plate in PLATES:
        case, note = plate_case(plate)
        th = theory(plate, case)
        waves, radii = band_radii(case, th["t_t"])
        mine = [SweepPoint(case, settings_for(plate, case, r0, m, n), f"{plate} {band} r0={r0 * 1e3:.3f}mm {m}h0/{n}")
                for band, r0 in zip(BANDS, radii)]
        band_points = list(mine)
        r_conv = radii[CONVERGENCE_BAND]
        conv_points = level_points(band_points[CONVERGENCE_BAND], levels, (m, n), lambda mm, nn: SweepPoint(
            case, settings_for(plate, case, r_conv, mm, nn),
            f"{plate} {BANDS[CONVERGENCE_BAND]} r0={r_conv * 1e3:.3f}mm {mm}h0/{nn}"))
        mine += [p for p in conv_points if p is not band_points[CONVERGENCE_BAND]]
        points += mine
        plates[plate] = dict(plate=plate, case=case, note=note, theory=th, waves=waves, radii=radii, points=mine,
                             band_points=band_points, conv_points=conv_points,
                             speeds=dict(c_P=longitudinal_wave_speed(case), c_S=shear_wave_speed(case),
                                         c_R=rayleigh_wave_speed(case)))
    runs = run_points(points, out / "runs", workers)
    return dict(plates=plates, runs=runs, levels=levels, main=(m, n), points=points)


def compare(d: dict) -> dict:
    """compare_plate for each panel: {plate: changes against its largest radius}."""
    return {plate: compare_plate(d, plate) for plate in d["plates"]}


def compare_plate(d: dict, plate: str) -> dict:
    """Changes of every run of one plate against its largest radius; onset of the departure; the agreement
    tolerance; the largest radius against the theory (d_m, t_t, e of the model's ODE, in SI units)."""
    runs: Runs = d["runs"]
    P = d["plates"][plate]
    case = P["case"]
    ref = runs[P["band_points"][-1]]
    conv = [runs[p] for p in P["conv_points"]]
    conv_rows, worst = convergence_rows(f"{plate}: {BANDS[CONVERGENCE_BAND]}", conv, QUANTITIES, d["levels"])
    tol = max(AGREE_TOL, 3 * worst) if np.isfinite(worst) else AGREE_TOL
    rows = []
    out = dict(plate=plate, rows=rows, tol=tol, conv_rows=conv_rows, conv_worst=worst, ref=ref, vs_theory=None,
               spread_above=None, small_vs_above=None)
    if ref is None:
        return out
    d_ref = depth_candidates(ref.history, case)["depth_plate"]
    s_ref = ref.scalars
    t_sep = s_ref.contact_duration
    th = P["theory"]
    ode, T, v0 = th["ode"], th["T"], case.impact_velocity
    out["vs_theory"] = dict(d_m=rel_fraction(s_ref.max_depth_plate, ode.max_depth * T * v0),
                            t_t=rel_fraction(s_ref.contact_duration, ode.contact_duration * T),
                            e=rel_fraction(s_ref.restitution, ode.restitution),
                            theory=dict(d_m=ode.max_depth * T * v0, t_t=ode.contact_duration * T, e=ode.restitution))
    for band, r0, point in zip(BANDS, P["radii"], P["band_points"]):
        r = runs[point]
        if r is None:
            rows.append(dict(band=band, r0=r0, run=None))
            continue
        s = r.scalars
        dd = depth_candidates(r.history, case)["depth_plate"]
        k = min(len(dd), len(d_ref))
        t = r.t[:k]
        window = t <= t_sep
        diff = np.abs(dd[:k] - d_ref[:k]) / s_ref.max_depth_plate
        hist = float(diff[window].max())
        over = np.nonzero(window & (diff > ONSET_TOL))[0]
        rows.append(dict(band=band, r0=r0, run=r, d_m=rel_fraction(s.max_depth_plate, s_ref.max_depth_plate),
                         t_t=rel_fraction(s.contact_duration, s_ref.contact_duration),
                         e=rel_fraction(s.restitution, s_ref.restitution), history=hist,
                         onset=float(t[over[0]]) if over.size else None, recontact=bool(s.recontact),
                         time_recontact=s.time_recontact,
                         echo={k_: 2 * r0 / c for k_, c in P["speeds"].items()}, depth=dd))
    ok = [r for r in rows if r.get("run") is not None]
    if len(ok) == len(BANDS):
        # how much the r0 >= r_R runs differ among themselves, and how much the r0 < r_R run differs from the
        # nearest of them (the same measure, pair_change)
        above = ok[1:]
        out["spread_above"] = max(pair_change(x, y, s_ref.max_depth_plate, t_sep)
                                  for i, x in enumerate(above) for y in above[i + 1:])
        out["small_vs_above"] = min(pair_change(ok[0], y, s_ref.max_depth_plate, t_sep) for y in above)
    return out


def agrees(row, tol) -> bool:
    return all(abs(row[k]) <= tol for k in CHANGES)


def largest_change(row) -> float:
    """max |change| of d_m, t_t, e and the history of one run against the largest radius."""
    return max(abs(row[k]) for k in CHANGES)


def pair_change(a: dict, b: dict, d_m: float, t_sep: float) -> float:
    """The largest difference between two runs of a plate: |d_m|, |t_t|, |e| relative to each other and
    max |delta_a - delta_b| / d_m (d_m, t_sep: the largest radius's) over the first contact of the largest radius."""
    sa, sb = a["run"].scalars, b["run"].scalars
    k = min(len(a["depth"]), len(b["depth"]))
    window = a["run"].t[:k] <= t_sep
    hist = float(np.abs(a["depth"][:k] - b["depth"][:k])[window].max()) / d_m
    return max(abs(rel_fraction(sa.max_depth_plate, sb.max_depth_plate)),
               abs(rel_fraction(sa.contact_duration, sb.contact_duration)),
               abs(rel_fraction(sa.restitution, sb.restitution)), hist)


def verdicts(c: dict) -> dict:
    """The paper's three statements for one plate, computed from its rows (None when a run failed):
    unchanged (every r_R <= r0 < r_P run agrees with r0 >= r_P), changed (the r0 < r_R run does not agree),
    and the changes they rest on."""
    ok = [r for r in c["rows"] if r.get("run") is not None]
    if len(ok) != len(BANDS):
        return dict(have=False, unchanged=None, changed=None, small=None, above=[], worst_above=float("nan"))
    small, above = ok[0], ok[1:-1]
    return dict(have=True, unchanged=all(agrees(r, c["tol"]) for r in above), changed=not agrees(small, c["tol"]),
                small=small, above=above, worst_above=max(largest_change(r) for r in above))


def plot(d: dict, c: dict, out) -> tuple[str, str]:
    """Fig. 6's layout: (a) the coated plate, (b) the bare plate, FEM depth histories at the four radii against
    the plate's theory; (c), (d) each run minus the largest radius, with the edge echoes of the smallest plate."""
    fig, ax = plt.subplots(2, 2, figsize=(12, 8.4))
    for col, plate in enumerate(PLATES):
        P, cp = d["plates"][plate], c[plate]
        case, th = P["case"], P["theory"]
        T, v0, lam = th["T"], case.impact_velocity, th["lam"]
        t = np.linspace(0, th["ode"].contact_duration, 600)
        sol = solve_reference(lam, th["exponent"], t_eval=t)
        top, bottom = ax[0, col], ax[1, col]
        sym = "lambda" if plate == "coated" else "lambda*"
        top.plot(t, sol.depth, "k-", lw=2.2, label=f"theory: {th['name']}, {sym} = {lam:.3f}")
        ref_run = cp["ref"]
        d_ref = depth_candidates(ref_run.history, case)["depth_plate"] if ref_run is not None else None
        for row, style in zip(cp["rows"], ("r-", "b--", "g-.", "m:")):
            r = row["run"]
            if r is None:
                continue
            dd = row["depth"]
            top.plot(r.t / T, dd / (T * v0), style, lw=1.3, label=f"FEM {row['band']}: r0 = {row['r0'] * 1e3:.2f} mm")
            if d_ref is not None:
                k = min(len(dd), len(d_ref))
                bottom.plot(r.t[:k] / T, 100 * (dd[:k] - d_ref[:k]) / ref_run.scalars.max_depth_plate, style,
                            lw=1.2, label=f"{row['band']}: r0 = {row['r0'] * 1e3:.2f} mm")
        first = cp["rows"][0] if cp["rows"] else None
        if first is not None and first.get("run") is not None:
            for (name, te), ls in zip(first["echo"].items(), (":", "--", "-")):
                bottom.axvline(te / T, color="r", ls=ls, lw=0.8, alpha=0.7)
                bottom.text(te / T, 0.02, f" 2r0/{name}", color="r", fontsize=7, rotation=90, va="bottom",
                            transform=bottom.get_xaxis_transform())
        scale = "T" if plate == "coated" else "T*"
        what = ("coated plate (h2 = 0.3 mm, 2h1 = 0.1 mm)" if plate == "coated" else
                f"bare plate (no film, {(case.plate_thickness + case.film_thickness) * 1e3:.2g} mm), V0 = {v0:.3g} m/s")
        top.set(xlabel=f"t/{scale}", ylabel=f"delta/({scale} V0)", ylim=(-0.1, 1.1),
                title=f"({PANEL[plate]}) {what}\ncontact depth: sphere - plate midplane at the axis")
        top.legend(fontsize=7)
        bottom.axhspan(-100 * cp["tol"], 100 * cp["tol"], color="0.9")
        lim = 1.5 * ref_run.scalars.contact_duration / T if ref_run is not None else None
        bottom.set(xlabel=f"t/{scale}", ylabel=r"($\delta - \delta_{ref}$) / $\delta_m$ [%]", xlim=(0, lim),
                   ylim=(-30, 30), title=f"({'cd'[col]}) {plate}: minus the largest radius (grey: +-{100 * cp['tol']:.1f} "
                                         "%)\nred: edge echoes 2 r0/c of the smallest plate")
        bottom.legend(fontsize=7)
    Pc, Pb = d["plates"]["coated"], d["plates"]["bare"]
    wc, wb = Pc["waves"], Pb["waves"]
    caption = (f"Fig. 6 layout, edge fixed. (a) coated: lambda = {LAM}, h2 = 0.3 mm, V0 = "
               f"{Pc['case'].impact_velocity:g} m/s; r_R = {wc['r_R'] * 1e3:.2f}, r_S = {wc['r_S'] * 1e3:.2f}, r_P = "
               f"{wc['r_P'] * 1e3:.2f} mm (Eq. 38, t_t of Eq. 36); FEM "
               f"{settings_text(Pc['points'][0].settings, Pc['case']).replace('outer radius', 'outer radius of the first run')}. "
               f"(b) bare (the same plate without the film, Zener/Hertz theory): lambda* = {Pb['theory']['lam']:.3f}, V0 = "
               f"{Pb['case'].impact_velocity:.4g} m/s; r_R = {wb['r_R'] * 1e3:.2f}, r_S = {wb['r_S'] * 1e3:.2f}, r_P = "
               f"{wb['r_P'] * 1e3:.2f} mm (Eq. 38, t*_t of Table 1); FEM "
               f"{settings_text(Pb['points'][0].settings, Pb['case']).replace('outer radius', 'outer radius of the first run')}. "
               f"Convergence: {len(d['levels'])} level(s) per plate (report.md)")
    return save(fig, out, "fig6", wrap(caption, 170)), caption


def plate_claims(d: dict, c: dict, plate: str, summary: Summary) -> dict:
    """The paper's three statements for one plate as claims with computed verdicts; returns verdicts(c)."""
    P, v = d["plates"][plate], verdicts(c)
    tol, fig = c["tol"], f"Fig. 6({PANEL[plate]})"
    who = (lambda text: text) if plate == "coated" else (lambda text: f"Bare plate (no film, Zener's model): "
                                                                       f"{text[0].lower()}{text[1:]}")
    paper = (lambda text: text) if plate == "coated" else (lambda text: f"as the coated plate ({text})")
    small, above = v["small"], v["above"]
    ours_unchanged = (f"largest change of the two runs with r_R <= r0 < r_P vs r0 = {P['radii'][-1] * 1e3:.1f} mm: "
                      f"{100 * v['worst_above']:.2f} % (tolerance {100 * tol:.1f} %)") if v["have"] else "runs failed"
    ours_changed = (f"r0 = {P['radii'][0] * 1e3:.2f} mm: d_m {pct(small['d_m'])}, t_t {pct(small['t_t'])}, e "
                    f"{pct(small['e'])}, history {100 * small['history']:.1f} % of d_m") if v["have"] else "runs failed"
    summary.claim(who("The contact history is (almost) unchanged as long as r0 >= r_R (Eq. 38)"), f"Sec. 3.1, {fig}",
                  paper("almost the same"), ours_unchanged, verdict(v["unchanged"], NOT_AVAILABLE))
    summary.claim(who("With r0 < r_R the contact history changes (Rayleigh-wave reflection matters)"),
                  f"Sec. 3.1, {fig}", paper("changes"), ours_changed, verdict(v["changed"], NOT_AVAILABLE))
    summary.claim(who("Longitudinal (P) and shear (S) wave reflections are negligible (r0 between r_R and r_P agrees "
                      "with r0 >= r_P)"), f"Sec. 3.1, {fig}", paper("negligible"),
                  (f"r_R <= r0 < r_S: {100 * largest_change(above[0]):.2f} %, "
                   f"r_S <= r0 < r_P: {100 * largest_change(above[1]):.2f} %") if v["have"] else "runs failed",
                  verdict(v["unchanged"], NOT_AVAILABLE))
    vt = c["vs_theory"]
    summary.claim(f"{'Coated' if plate == 'coated' else 'Bare'} plate, largest radius: FEM against the theory "
                  f"({P['theory']['name']}; no number claimed)", f"Sec. 3.1, {fig}", "compared (no number)",
                  (f"d_m {pct(vt['d_m'])}, t_t {pct(vt['t_t'])}, e {pct(vt['e'])} (theory: d_m = "
                   f"{vt['theory']['d_m'] * 1e6:.4g} um, t_t = {vt['theory']['t_t'] * 1e6:.4g} us, e = "
                   f"{vt['theory']['e']:.4f})") if vt else "run failed",
                  MEASURED if vt else NOT_AVAILABLE)
    return v


def onset_text(plate: str, small: dict | None) -> str:
    """When the r0 < r_R history departs from the largest radius's, against the three edge echoes."""
    if small is None or small["onset"] is None:
        return ""
    e = small["echo"]
    nearest = min(e, key=lambda k: abs(e[k] - small["onset"]))
    return (f"{plate.capitalize()} plate: the r0 < r_R history departs from the reference ({100 * ONSET_TOL:g} % of d_m) "
            f"at t = {small['onset'] * 1e6:.2f} us; the edge echoes return at 2 r0/c_P = {e['c_P'] * 1e6:.2f}, 2 r0/c_S = "
            f"{e['c_S'] * 1e6:.2f}, 2 r0/c_R = {e['c_R'] * 1e6:.2f} us: the departure is nearest to the {nearest[2:]} echo.")


def run_table(rows) -> str:
    table = [(r["band"], f"{r['r0'] * 1e3:.3f}", pct(r["d_m"]), pct(r["t_t"]), pct(r["e"]), f"{100 * r['history']:.2f} %",
              "-" if r["onset"] is None else f"{r['onset'] * 1e6:.3f}",
              " / ".join(f"{r['echo'][k] * 1e6:.2f}" for k in ("c_P", "c_S", "c_R")),
              f"{r['run'].scalars.restitution:.4f}",
              (f"yes, t = {r['time_recontact'] * 1e6:.2f} us" if r["recontact"] else "no"))
             for r in rows if r.get("run") is not None]
    return md_table(table, ["band", "r0 [mm]", "d_m", "t_t", "e", "history (max / d_m)", "departs at [us]",
                            "echo 2r0/c_P / c_S / c_R [us]", "e (FEM)", "re-contact"])


def _plate_section(d: dict, c: dict, plate: str) -> Section:
    """The section of one plate: its case, theory and wave radii, its FEM settings and its runs against the
    largest radius."""
    P, cp = d["plates"][plate], c[plate]
    w, sp, th = P["waves"], P["speeds"], P["theory"]
    sym = "lambda" if plate == "coated" else "lambda*"
    return Section(f"({PANEL[plate]}) {plate} plate", [
                  f"Case: {P['note']}. Theory: {th['name']}, {sym} = {th['lam']:.4f}, time scale "
                  f"{th['T'] * 1e6:.4g} us, t_t = {th['t_t'] * 1e6:.4g} us "
                  f"({'Eq. 36' if plate == 'coated' else 'Table 1, t*_t'}). Wave speeds of the plate: c_P = "
                  f"{sp['c_P']:.0f}, c_S = {sp['c_S']:.0f}, c_R = {sp['c_R']:.0f} m/s; r_R = {w['r_R'] * 1e3:.3f} mm, "
                  f"r_S = {w['r_S'] * 1e3:.3f} mm, r_P = {w['r_P'] * 1e3:.3f} mm (Eq. 38).", "",
                  f"FEM: {settings_text(P['points'][0].settings, P['case'])} (outer radius set per run; the edge is "
                  f"fixed); agreement tolerance {100 * cp['tol']:.2f} %.", "",
                  "Runs against the largest radius:", "", run_table(cp["rows"]), ""])


def report(d: dict, c: dict, summary: Summary) -> Report:
    """report.md of the job (its claims and statements added to `summary` first): the claims, one section per
    plate, the convergence."""
    title = f"Fig. 6: plate radius (lambda = {LAM}), (a) coated and (b) bare plate -- {summary.preset} preset"
    v = {}
    for plate in PLATES:
        v[plate] = plate_claims(d, c[plate], plate, summary)
    both = all(v[p]["have"] for p in PLATES)
    summary.claim("The bare plate's results are the same as the coated plate's: unchanged for r0 >= r_R, changed for "
                  "r0 < r_R (verdict: both statements hold on both plates)", "Sec. 3.1, Fig. 6(b)", "the same",
                  "; ".join(f"{p}: unchanged {verdict(v[p]['unchanged'], NOT_AVAILABLE)}, changed "
                            f"{verdict(v[p]['changed'], NOT_AVAILABLE)}"
                            for p in PLATES),
                  verdict(all(v[p]["unchanged"] and v[p]["changed"] for p in PLATES) if both else None, NOT_AVAILABLE))
    for plate in PLATES:
        cp, th = c[plate], d["plates"][plate]["theory"]
        text = onset_text(plate, v[plate]["small"])
        if text:
            summary.statements.append(text)
        ok_rows = [r for r in cp["rows"] if r.get("run") is not None]
        summary.statements.append(f"{plate.capitalize()} plate, re-contact after the first separation: " + "; ".join(
            f"{r['band']} (r0 = {r['r0'] * 1e3:.2f} mm): " + (f"yes at {r['time_recontact'] * 1e6:.2f} us"
                                                              if r["recontact"] else "no") for r in ok_rows))
        if cp["ref"] is not None and ok_rows:
            # Eq. 38's radii rest on the theory's t_t; where the FEM contact lasts longer, an echo can return before
            # the FEM separation even in a band the theory calls safe
            t_fem = cp["ref"].scalars.contact_duration
            inside = [f"{r['band']} (2 r0/c_R = {r['echo']['c_R'] * 1e6:.2f} us, separation "
                      f"{r['run'].scalars.contact_duration * 1e6:.2f} us)" for r in ok_rows
                      if r["echo"]["c_R"] < r["run"].scalars.contact_duration]
            summary.statements.append(
                f"{plate.capitalize()} plate: Eq. 38 used t_t = {th['t_t'] * 1e6:.3f} us "
                f"({'Eq. 36' if plate == 'coated' else 'Table 1, t*_t'}); the FEM's t_t at the largest radius is "
                f"{t_fem * 1e6:.3f} us ({pct(rel_fraction(t_fem, th['t_t']))}). The Rayleigh echo returns before the run's "
                f"own separation in: {'; '.join(inside) or 'no run'}.")
        if cp["spread_above"] is not None:
            summary.statements.append(
                f"{plate.capitalize()} plate: the r0 < r_R run differs from the nearest r0 >= r_R run by "
                f"{100 * cp['small_vs_above']:.2f} %; the three r0 >= r_R runs differ among themselves by at most "
                f"{100 * cp['spread_above']:.3f} % (largest of d_m, t_t, e and max |delta_a - delta_b| / d_m).")
    sections = [summary.claims_section(["",
              f"Agreement tolerance: {100 * AGREE_TOL:g} % (or 3 x the FEM's last convergence change of that plate, "
              "if larger) on d_m, t_t, e and on max |delta - delta_ref| / d_m over the first contact of the reference.",
              ""] + [f"- {s}" for s in summary.statements] + [""])]
    sections += [_plate_section(d, c, plate) for plate in PLATES]
    sections.append(Section(
        f"Convergence ({levels_text(d['levels'])}; coated h0 = {PAPER_H0_TEXT}, bare h0 = {H0_RULE})", [
              convergence_table(c["coated"]["conv_rows"] + c["bare"]["conv_rows"], "case", level_header(d["levels"])),
              "",
              d["runs"].provenance(), ""]))
    return Report(title, sections)


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)


def run(args, ap) -> int:
    """The study with parsed options (add_arguments); `ap`, its parser, is not needed."""
    args = prepared(args, NAME)
    summary = Summary(NAME, "Fig. 6: plate radius and wave reflections, coated and bare plate",
                      f"coatimpact study {NAME}", args.preset, args.out)
    d = compute(args.preset, args.out, args.workers)
    c = compare(d)
    summary.failures = d["runs"].failures
    fig, caption = plot(d, c, args.out)
    summary.figure(fig, caption)
    summary.settings = "; ".join(f"{plate}: {settings_text(d['plates'][plate]['points'][0].settings, d['plates'][plate]['case'])}"
                                 for plate in PLATES)
    return summary.write(report(d, c, summary))


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study fig6`."""
    return job_main(sys.modules[__name__], argv)

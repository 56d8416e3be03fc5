"""Report: one contact law from shallow to deep, and the unified impact model against the FEM of Fig. 12.

    coatimpact unified --out results/unified [--quick] [--workers 1]

Runs (or resumes) the static FEM sweeps of calibration/unified_fit.py and fits the law (Eqs. U1-U3 of
analytic.unified) from them, runs a few static checks (mesh convergence and penalty at the Fig. 12 case, the
Fig. 12 plate against the calibration's), takes the dynamic FEM delta_m(V0) sweep of Fig. 12 from
verification/studies/fig12.py (its points and run store: the runs are shared with that study) and
writes <out>/report.md with:

- the law's form, coefficients, COD and maximum error against the FEM over the grid and on cases not fitted;
- the resolution (elements across the contact radius at the smallest depth of every window) and the convergence;
- the limits (Hertz as delta -> 0, Eq. 2 with our gamma at delta/(2h1) = 0.4);
- figures F/F_Hertz and F/F_Conway against delta/(2h1) (FEM dots, the law), and the d_m error of the deep (Eq. 15),
  shallow (Eq. 10) and unified (Eq. 4 with U1) models against the FEM on one plot, with the verdict on the target
  "the unified model is within 3 % of the FEM over the whole range while deep and shallow each exceed 10 %
  somewhere", computed from the numbers.

Every number in the report is computed by the invocation that writes it. `--quick`: the coarse preset (the fit's
quick grid, the coarse Fig. 12 preset; for tests).
"""
from __future__ import annotations

import argparse
import sys
import json
import math
import time
from pathlib import Path
from typing import NamedTuple

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.runs.job import job_main
from coatimpact.analytic.unified import UnifiedLaw, solve_unified
from coatimpact.analytic.unified_plate import solve_unified_plate
from coatimpact.calibration import unified_fit as UF
from coatimpact.calibration.cases import DEPTH_RATIO, PLATE_DEPTH_FACTOR, static_case
from coatimpact.meshing.sizing import FILM_CELLS, WINDOW_LEVELS, preset_name, window_radius
from coatimpact.verification.studies.common import Summary, convergence_rows, out_folder, verdict
from coatimpact.runs.text import md_table, pct, wrap

NAME = "unified"
#: The target: the unified model within 3 % of the FEM everywhere, deep and shallow each beyond 10 % somewhere.
UNIFIED_TOL = 0.03
OTHERS_EXCEED = 0.10
#: The tests' tolerances for the law's limits (tests/test_unified.py).
LIMIT_TOL = 0.01
#: delta/(2h1) of the check 'Hertz to LIMIT_TOL' (the target first set for the law).
HERTZ_CHECK_DEPTH = 1e-3
#: delta/(2h1) range of the law's monotonicity check (`monotonicity`).
MONOTONE_DEPTHS = (1e-7, 0.8)
#: (E2/E1, R/2h1) of the Fig. 12 case (verification/studies/fig12.py: E2 = 72 GPa, E1 = 6 GPa, R = 0.9 mm,
#: 2h1 = 0.1 mm): the static checks' case.
FIG12_STATIC_PAIR = (12.0, 9.0)


def pair_text(pair: tuple[float, float]) -> str:
    """'(12, 9)': an (E2/E1, R/2h1) pair for the report."""
    return "(" + ", ".join(f"{v:g}" for v in pair) + ")"


def depth_text(ratio: float) -> str:
    """'1e-3', '0.4': a delta/(2h1) for the report (below 0.01 as mantissa and power of ten)."""
    if 0 < ratio < 0.01:
        mantissa, exponent = f"{ratio:.3e}".split("e")
        return f"{float(mantissa):g}e{int(exponent)}"
    return f"{ratio:g}"


def percent(fraction: float) -> str:
    """'3 %': a tolerance (a fraction) for the report."""
    return f"{100 * fraction:g} %"
#: Plate thicknesses of the plate-convention check at the Fig. 12 case: its plate 2h2 and the half above the midplane.
PLATE_VARIANTS = (0.6e-3, 0.3e-3)
#: The depth windows delta_max/(2h1) of the plate-convention check.
PLATE_WINDOWS = (0.4, 0.04)
#: Convergence at the Fig. 12 static case: elements across a_max, coarse to fine (the middle one is the fit's).
CONVERGENCE_CELLS = {quick: WINDOW_LEVELS[preset_name(quick)].convergence_cells() for quick in (False, True)}


# --- static checks ---------------------------------------------------------------------------------------------

class CheckPoints(NamedTuple):
    """The static check points (`points`, in sweep order) and which check each is: `convergence[window, cells]`,
    `penalty[window]` (penalty x 10), `plate[thickness, window]` (the Fig. 12 plate and its upper half)."""
    points: list
    convergence: dict
    penalty: dict
    plate: dict


def check_points(quick: bool) -> CheckPoints:
    """Static checks (small strain): mesh convergence and penalty x 10 at the Fig. 12 case (E2/E1 = 12, R/2h1 = 9)
    in the shallowest and the deepest window; the Fig. 12 plate and its upper half against the calibration's."""
    from dataclasses import replace
    from coatimpact.runs.sweep import SweepPoint
    pts, convergence, penalty, plate = [], {}, {}, {}
    case = static_case(*FIG12_STATIC_PAIR)
    windows = (min(UF.WINDOWS[quick]), max(UF.WINDOWS[quick]))
    for w in windows:
        base = UF.window_settings(case, w, quick, "small", "paraboloid")
        a_max = window_radius(case, w)
        for cells in CONVERGENCE_CELLS[quick]:
            h = WINDOW_LEVELS[preset_name(quick)].convergence_size(a_max, case.film_thickness, cells)
            pts.append(SweepPoint(case, replace(base, contact_size=h), f"convergence window {w:g} cells {cells}"))
            convergence[w, cells] = pts[-1]
        # a 10x stiffer penalty needs a tighter linear-solve tolerance (the Schur step's residual test, fem.static)
        pts.append(SweepPoint(case, replace(base, penalty_factor=10 * base.penalty_factor, schur_rtol=1e-8),
                              f"penalty x10 window {w:g}"))
        penalty[w] = pts[-1]
    # the plate of the Fig. 12 FEM (2h2 = 0.6 mm) and its upper half (0.3 mm: the FEM's depth is measured from the
    # plate midplane), bottom fixed, against the calibration's plate (3 a_max): what the law's plate convention costs
    for thickness in PLATE_VARIANTS:
        pc = case.with_(plate_thickness=thickness)
        for w in PLATE_WINDOWS:
            pts.append(SweepPoint(pc, UF.window_settings(pc, w, quick, "small", "paraboloid"),
                                  f"plate {thickness * 1e3:g} mm window {w:g}"))
            plate[thickness, w] = pts[-1]
    return CheckPoints(pts, convergence, penalty, plate)


def run_checks(quick: bool, out: Path, workers: int):
    from coatimpact.runs.sweep import run_sweep
    P = check_points(quick)
    res = run_sweep(P.points, out / f"sweep_{'quick' if quick else 'full'}_checks", workers)
    return P, res


def convergence_table(P: CheckPoints, res, quick: bool) -> tuple[list, str]:
    """F at the first and the last load step of the two windows, three resolutions and penalty x 10."""
    from coatimpact.runs.convergence import observed_order
    rows, notes = [], []
    for w in (min(UF.WINDOWS[quick]), max(UF.WINDOWS[quick])):
        points = [P.convergence[w, c] for c in CONVERGENCE_CELLS[quick]]
        runs, pen = [res.run(q) for q in points], res.run(P.penalty[w])
        if any(r is None for r in runs):
            rows.append((f"{w:g}", "failed", "", "", "", "", ""))
            continue
        for step, name in ((0, "first step"), (-1, "last step")):
            vals = [float(r.force_contact[step]) for r in runs]
            c = observed_order(*vals)
            x = float(runs[1].depth[step]) / points[1].case.film_thickness
            penalty = (float(pen.force_contact[step]) / vals[1] - 1) if pen is not None else float("nan")
            a_h = [float(r.contact_radius[step]) / q.settings.contact_size for r, q in zip(runs, points)]
            rows.append((f"{w:g}", f"{name} (delta/2h1 = {x:.3g})", " / ".join(f"{v:.6g}" for v in vals),
                         " / ".join(f"{v:.1f}" for v in a_h), f"{100 * c['change']:+.3f} %",
                         "not monotone" if c["order"] is None else f"{c['order']:.2f}", pct(penalty, 3)))
            notes.append(abs(c["change"]))
    worst = max(notes) if notes else float("nan")
    return rows, (f"static convergence at (E2/E1, R/2h1) = {pair_text(FIG12_STATIC_PAIR)}: last change of F "
                  f"{100 * worst:.2f} % or less "
                  f"(contact element a_max/{CONVERGENCE_CELLS[quick][1]} -> a_max/{CONVERGENCE_CELLS[quick][2]}, "
                  "penalty following h)" if notes else "static convergence runs failed")


# --- the law against the FEM -----------------------------------------------------------------------------------

def resolution_rows(cvs: list[dict], quick: bool) -> tuple[list, float]:
    """Per window: contact element h/(2h1) range, a/h at its first load step (min over the cases)."""
    rows, smallest = [], math.inf
    for w in sorted(UF.WINDOWS[quick]):
        first = []
        hs = []
        for c in cvs:
            for win in c["windows"]:
                if win["window"] == w:
                    first.append((win["a"][0] / win["h"], win["depth"][0] / c["case"].film_thickness))
                    hs.append(win["h"] / c["case"].film_thickness)
        if not first:
            continue
        mn = min(first)
        smallest = min(smallest, mn[0])
        rows.append((f"{w:g}", f"{min(hs):.3g} to {max(hs):.3g}", f"{mn[1]:.3g}", f"{mn[0]:.1f}",
                     f"{max(f[0] for f in first):.1f}"))
    return rows, smallest


def committed_gamma_check(data: dict) -> dict | None:
    """The finite-strain law at delta/(2h1) = 0.4 against the committed gamma1 FEM points (neo-Hookean + sphere gap,
    analytic/data/gamma_coefficients.json, nu1 = nu2 = 0.21, another mesh and other load steps): Eq. 2 with our
    gamma, an independent FEM reference."""
    from coatimpact.analytic.contact import load_coefficients
    coef = load_coefficients()
    if coef is None or "neo-hookean/sphere" not in data["settings"]:
        return None
    depth_ratio = coef["model"].get("depth_ratio", DEPTH_RATIO)
    errs = []
    for p in coef["gamma1_points"]:
        case = static_case(p["modulus_ratio"], p["radius_ratio"])
        law = UnifiedLaw(case, "neo-hookean/sphere", data)
        g = float(law.gamma(depth_ratio * case.film_thickness))
        errs.append((p["modulus_ratio"], p["radius_ratio"], p["gamma1_fem"], g, g / p["gamma1_fem"] - 1))
    worst = max(errs, key=lambda e: abs(e[4]))
    return dict(points=len(errs), depth_ratio=depth_ratio, max_abs=abs(worst[4]), worst=worst,
                rms=float(np.sqrt(np.mean([e[4] ** 2 for e in errs]))),
                within=sum(abs(e[4]) <= LIMIT_TOL for e in errs), rows=errs, revision=coef["provenance"]["code_revision"])


def shallow_overlap(curves: dict) -> dict | None:
    """|F_nh/F_small - 1| at the shallowest finite-strain point of every case (both FEM)."""
    if "neo-hookean/sphere" not in curves:
        return None
    by = {(c["modulus_ratio"], c["radius_ratio"], c["nu1"]): c for c in curves["small/paraboloid"]}
    rows = []
    for c in curves["neo-hookean/sphere"]:
        s = by.get((c["modulus_ratio"], c["radius_ratio"], c["nu1"]))
        if s is None:
            continue
        x0 = c["x"][0]
        small = float(np.interp(np.log(x0), np.log(s["x"]), s["hertz_ratio"]))
        rows.append((c["modulus_ratio"], c["radius_ratio"], c["nu1"], abs(c["hertz_ratio"][0] / small - 1), x0))
    if not rows:
        return None
    worst = max(rows, key=lambda r: r[3])
    return dict(cases=len(rows), max=worst[3], worst=worst, x=worst[4])


def limits(data: dict, cvs: list[dict]) -> dict:
    """Hertz as delta -> 0 and Eq. 2 at the deep end, for the law and for the FEM."""
    fit = data["settings"]["small/paraboloid"]
    out = dict(hertz=[], deep=[])
    for c in cvs:
        law = UnifiedLaw(c["case"], "small/paraboloid", data)
        h = c["case"].film_thickness
        # the depth where the law is LIMIT_TOL above Hertz, and the FEM and the law at delta/(2h1) = HERTZ_CHECK_DEPTH
        from scipy.optimize import brentq
        s1 = brentq(lambda s: float(law.ratio((s * h) ** 2 / c["case"].sphere_radius)) - 1.0 - LIMIT_TOL, 1e-8, 10.0)
        x1 = s1**2 / c["radius_ratio"]
        x_check = HERTZ_CHECK_DEPTH
        fem_1e3 = (float(np.interp(np.log(x_check), np.log(c["x"]), c["hertz_ratio"])) if c["x"][0] <= x_check
                   else float("nan"))
        out["hertz"].append(dict(modulus_ratio=c["modulus_ratio"], radius_ratio=c["radius_ratio"], nu1=c["nu1"],
                                 x_min=float(c["x"][0]), fem_at_min=float(c["hertz_ratio"][0]),
                                 law_at_min=float(law.ratio(c["x"][0] * h)), fem_at_1e3=fem_1e3,
                                 law_at_1e3=float(law.ratio(x_check * h)), s_1pct=s1, x_1pct=x1,
                                 s_check=math.sqrt(x_check * c["radius_ratio"])))
        out["deep"].append(dict(modulus_ratio=c["modulus_ratio"], radius_ratio=c["radius_ratio"], nu1=c["nu1"],
                                x=float(c["x"][-1]), gamma_fem=float(c["conway_ratio"][-1]),
                                gamma_law=float(law.gamma(c["x"][-1] * h))))
    out["slope"] = fit
    return out


def monotonicity(data: dict, curves: dict) -> dict:
    """min of d ln F/d ln delta = delta F'/F over the fitted cases of each law, delta/(2h1) over MONOTONE_DEPTHS."""
    out = {}
    for name in data["settings"]:
        worst = math.inf
        for c in curves.get(name, []):
            law = UnifiedLaw(c["case"], name, data)
            d = np.geomspace(*MONOTONE_DEPTHS, 400) * c["case"].film_thickness
            worst = min(worst, float(np.min(d * law.stiffness(d) / law.force(d))))
        out[name] = dict(min=worst, cases=len(curves.get(name, [])))
    return out


def plate_rows(P: CheckPoints, res, quick: bool) -> tuple[list, dict]:
    """F with the Fig. 12 plate and its upper half against the calibration's plate (3 a_max), same depths."""
    cells = CONVERGENCE_CELLS[quick][1]
    base = {w: P.convergence.get((w, cells)) for w in PLATE_WINDOWS}    # the calibration's plate, middle resolution
    rows, at = [], {}
    for thickness in PLATE_VARIANTS:
        for w in sorted(PLATE_WINDOWS):
            vp, bp = P.plate[thickness, w], base.get(w)
            v, b = res.run(vp), res.run(bp) if bp is not None else None
            if v is None or b is None:
                continue
            for j in (0, len(v.depth) // 2, len(v.depth) - 1):
                x = float(v.depth[j]) / vp.case.film_thickness
                ratio = float(v.force_contact[j]) / float(b.force_contact[j]) - 1
                rows.append((f"{thickness * 1e3:g}", f"{bp.case.plate_thickness * 1e3:.3g}", f"{x:.3g}", pct(ratio, 2)))
                at[(thickness, round(x, 6))] = ratio
    return rows, at


# --- figures ---------------------------------------------------------------------------------------------------

def panel_cases(cvs: list[dict]) -> list[dict]:
    """Up to nine curves at nu1 = 0.21 spread over the grid (softest/middle/stiffest plate x smallest/middle/largest
    R/2h1)."""
    at = [c for c in cvs if abs(c["nu1"] - 0.21) < 1e-9]
    ms, rs = sorted({c["modulus_ratio"] for c in at}), sorted({c["radius_ratio"] for c in at})
    pick_m = sorted({ms[0], ms[len(ms) // 2], ms[-1]})
    pick_r = sorted({rs[0], rs[len(rs) // 2], rs[-1]})
    return [c for m in pick_m for r in pick_r for c in at if c["modulus_ratio"] == m and c["radius_ratio"] == r]


def law_figure(out: Path, name: str, curves: dict, data: dict, quantity: str, caption: str) -> str:
    """F/F_Hertz ('hertz') or F/F_Conway ('conway') against delta/(2h1): FEM dots and the law, for each film model."""
    small = panel_cases(curves["small/paraboloid"])
    n = len(small)
    cols = 3 if n >= 3 else n
    rows = int(math.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.3 * rows), squeeze=False)
    styles = {"small/paraboloid": ("o", "-", "C0"), "neo-hookean/sphere": ("s", "--", "C3")}
    for ax, c0 in zip(axes.flat, small):
        for setting, cvs in curves.items():
            if setting not in styles:
                continue
            match = [c for c in cvs if c["modulus_ratio"] == c0["modulus_ratio"] and c["radius_ratio"] == c0["radius_ratio"]
                     and c["nu1"] == c0["nu1"]]
            if not match:
                continue
            c = match[0]
            mk, ls, col = styles[setting]
            y = c["hertz_ratio"] if quantity == "hertz" else c["conway_ratio"]
            ax.plot(c["x"], y, mk, ms=3, color=col, mfc="none", label=f"FEM {setting}")
            law = UnifiedLaw(c["case"], setting, data)
            xx = np.geomspace(min(c["x"][0], 1e-4), 0.4, 200)
            d = xx * c["case"].film_thickness
            yy = law.ratio(d) if quantity == "hertz" else law.gamma(d)
            ax.plot(xx, yy, ls, color=col, lw=1, label=f"law {setting}")
        case = c0["case"]
        if quantity == "hertz":
            ax.axhline(1.0, color="0.5", lw=0.8, ls=":", label="Hertz")
            ax.set_ylabel(r"$F/F_{Hertz}$")
        else:
            ax.axhline(float(case.gamma) if case.gamma else 1.0, color="0.5", lw=0.8, ls=":", label="Conway (Eq. 1)")
            ax.set_ylabel(r"$F/F_{Conway}$ (= $\gamma$ of Eq. 2)")
            ax.set_ylim(0, min(4.0, ax.get_ylim()[1]))
        ax.set_xscale("log")
        ax.set(xlabel=r"$\delta/(2h_1)$", title=f"E2/E1 = {c0['modulus_ratio']:.3g}, R/2h1 = {c0['radius_ratio']:.3g}, "
                                                f"nu1 = {c0['nu1']:g}")
        ax.legend(fontsize=6)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(caption, fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"{name}.png", dpi=120)
    plt.close(fig)
    return f"{name}.png"


def impact_figure(out: Path, rows: list[dict], vcr: float, caption: str) -> str:
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.6))
    v = np.array([r["v0"] for r in rows])
    ax[0].loglog(v, [r["fem"] * 1e6 for r in rows], "ko", ms=5, label="FEM (Fig. 12 sweep)")
    for key, st, lab in (("deep_ode", "b-", "deep (Eq. 15)"), ("shallow_ode", "g--", "shallow (Eq. 10)"),
                         ("unified", "r-", "unified (Eq. U1, FEM-tabulated plate)"),
                         ("unified_zener", "m:", "unified-zener (Eq. 4 with Eq. U1)")):
        ax[0].loglog(v, [r[key] * 1e6 for r in rows], st, label=lab)
    ax[0].axvline(vcr, color="0.5", ls=":", lw=0.8)
    ax[0].set(xlabel="V0 [m/s]", ylabel=r"$\delta_m$ [um]", title="(a) maximum depth")
    ax[0].legend(fontsize=7)
    for key, st, lab in (("err_deep_ode", "bo-", "deep (Eq. 15)"), ("err_shallow_ode", "gs--", "shallow (Eq. 10)"),
                         ("err_unified", "r^-", "unified (Eq. U1, FEM-tabulated plate)"),
                         ("err_unified_zener", "mv:", "unified-zener (Eq. 4 with Eq. U1)")):
        ax[1].semilogx(v / vcr, [100 * r[key] for r in rows], st, ms=4, label=lab)
    for y in (-100 * UNIFIED_TOL, 100 * UNIFIED_TOL):
        ax[1].axhline(y, color="r", lw=0.6, ls=":")
    for y in (-100 * OTHERS_EXCEED, 100 * OTHERS_EXCEED):
        ax[1].axhline(y, color="0.5", lw=0.6, ls=":")
    ax[1].axhline(0, color="0.3", lw=0.6)
    ax[1].axvline(1.0, color="0.5", ls=":", lw=0.8)
    ax[1].set(xlabel=r"$V_0/V_{cr}$ (Eq. 61)", ylabel="(model - FEM)/FEM [%]",
              title=f"(b) d_m error of the four impact models (dotted: +-{100 * UNIFIED_TOL:g} %, +-{100 * OTHERS_EXCEED:g} %)")
    ax[1].legend(fontsize=7)
    fig.suptitle(caption, fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "impact_error.png", dpi=120)
    plt.close(fig)
    return "impact_error.png"


# --- the impact comparison -------------------------------------------------------------------------------------

def impact(preset: str, fig12_out: Path, workers: int, data: dict) -> dict:
    """The FEM delta_m(V0) sweep of Fig. 12 (verification.studies.fig12.compute: its points, its run store) and the
    four impact models at each FEM velocity (ODEs: Eq. 15 deep, Eq. 10 shallow, Eq. 4 with U1 unified-zener; the
    unified model: U1 on the FEM-tabulated plate, analytic.unified_plate)."""
    from coatimpact.verification.studies import fig12
    d = fig12.compute(preset, fig12_out, workers)
    rows = []
    for r in d["rows"]:
        if "fem" not in r:
            continue
        case = fig12.fig12_case(r["v0"])
        u, z = solve_unified_plate(case, law=data), solve_unified(case, law=data)
        rows.append(dict(r, unified=u.max_depth_si, unified_e=u.restitution, unified_lam=u.lam, unified_plate=u.plate,
                         unified_zener=z.max_depth_si, err_unified_zener=z.max_depth_si / r["fem"] - 1,
                         err_unified=u.max_depth_si / r["fem"] - 1, err_deep_ode=r["deep_ode"] / r["fem"] - 1,
                         err_shallow_ode=r["shallow_ode"] / r["fem"] - 1, x_fem=r["fem"] / case.film_thickness))
    d["impact_rows"] = rows
    return d


def target_verdict(rows: list[dict], complete: bool) -> tuple[str, bool | None]:
    if not rows:
        return "no FEM point", None
    mu = max(abs(r["err_unified"]) for r in rows)
    md = max(abs(r["err_deep_ode"]) for r in rows)
    ms = max(abs(r["err_shallow_ode"]) for r in rows)
    ok = mu <= UNIFIED_TOL and md > OTHERS_EXCEED and ms > OTHERS_EXCEED
    text = (f"max |error| over {len(rows)} FEM velocities: unified {100 * mu:.2f} % (target <= {100 * UNIFIED_TOL:g} %), "
            f"deep (Eq. 15) {100 * md:.2f} %, shallow (Eq. 10) {100 * ms:.2f} % (target: each > {100 * OTHERS_EXCEED:g} %)")
    return text, (ok if complete else None)


# --- the report ------------------------------------------------------------------------------------------------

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


def add_arguments(ap) -> None:
    """The options of the job (`coatimpact unified`)."""
    ap.add_argument("--out", default=None, help="output folder (default results/unified, --quick: results/unified-quick)")
    ap.add_argument("--quick", action="store_true", help="coarse preset (tests)")
    ap.add_argument("--workers", type=int, default=1, help="FEM processes (default 1)")
    ap.add_argument("--fig12-preset", default=None, help="preset of the Fig. 12 sweep (default: default; --quick: coarse)")
    ap.add_argument("--fig12-out", default=None, help="the Fig. 12 study's folder whose runs/ are used (default "
                                                      "results/fig12[-<preset>])")
    ap.add_argument("--small-only", action="store_true", help="no finite-strain law")


def _folders(args) -> tuple[Path, str, Path]:
    """The job's folder, the Fig. 12 sweep's preset and its folder (whose runs/ are used), both created."""
    quick = args.quick
    out = Path(args.out or ("results/unified-quick" if quick else "results/unified"))
    out.mkdir(parents=True, exist_ok=True)
    f12_preset = args.fig12_preset or ("coarse" if quick else "default")
    f12_out = Path(args.fig12_out) if args.fig12_out else out_folder("fig12", f12_preset)
    f12_out.mkdir(parents=True, exist_ok=True)
    return out, f12_preset, f12_out


def _static_caption(small: list[dict], quick: bool, res_rows: list, a_over_h_min: float, conv_note: str) -> str:
    """The static FEM of the law: its depth windows, load steps, contact element and penalty, the elements across
    the contact and the convergence (`convergence_table`'s note)."""
    pen = UF.window_settings(small[0]["case"], max(UF.WINDOWS[quick]), quick, "small", "paraboloid").penalty_factor
    window_level = WINDOW_LEVELS[preset_name(quick)]
    return (f"static FEM (fem.static), depth windows delta_max/(2h1) = {', '.join(f'{w:g}' for w in UF.WINDOWS[quick])}, "
            f"{window_level.load_steps} uniform load steps each; contact element h = min(a_max/"
            f"{window_level.cells_across}, 2h1/{FILM_CELLS}) per window ({min(r[1].split(' to ')[0] for r in res_rows)} to "
            f"{max(r[1].split(' to ')[1] for r in res_rows)} x 2h1), penalty {pen:g} E1'/h; at least "
            f"{a_over_h_min:.1f} elements across a at the first step of every window; {conv_note}")


def _law_figures(out: Path, curves: dict, data: dict, static_caption: str, summary: Summary) -> None:
    """The law against the FEM as F/F_Hertz and as F/F_Conway, both film models, as figures of the summary."""
    f_h = law_figure(out, "law_hertz", curves, data, "hertz",
                     wrap("F/F_Hertz against delta/(2h1): FEM (dots) and the unified law (lines); " + static_caption, 170))
    summary.figure(f_h, "F/F_Hertz against delta/(2h1), FEM dots and the law (Eq. U1), both film models; "
                        + static_caption)
    f_c = law_figure(out, "law_conway", curves, data, "conway",
                     wrap("F/F_Conway (Eq. 1) against delta/(2h1): FEM (dots) and the unified law; " + static_caption, 170))
    summary.figure(f_c, "F/F_Conway (the gamma of Eq. 2) against delta/(2h1), FEM dots and the law; " + static_caption)


def _fig12_convergence(d: dict) -> tuple[list, str]:
    """The convergence rows of the Fig. 12 FEM at its lowest V0 and the note on them for the caption."""
    conv = [d["runs"][p] for p in d["conv_points"]]
    conv12, worst12 = convergence_rows(f"V0 = {d['rows'][0]['v0']:.4g}", conv, (
        ("max_depth_plate", "d_m [m]"), ("contact_duration", "t_t [s]")), d["levels"])
    conv12_note = (f"convergence at the lowest V0 (h and dt refined by 2 twice): last change of d_m and t_t "
                   f"{100 * worst12:.2f} % or less" if len(d["levels"]) >= 2 and np.isfinite(worst12) else
                   "one resolution only at this preset (no convergence evidence)")
    return conv12, conv12_note


def _impact_caption(d: dict, rows: list[dict], f12_preset: str, conv12_note: str) -> str:
    """The Fig. 12 case and its dynamic FEM (velocities, mesh, time step, penalty, outer radius, convergence) and
    the four impact models."""
    from coatimpact.verification.studies.fig12 import OUTER_FACTOR, SPAN
    s_low, c = d["points"][0].settings, d["points"][0].case
    hs = [r["h"] for r in rows]
    return (f"Fig. 12 case (E1 = {c.film_youngs_modulus / 1e9:g} GPa, E2 = {c.plate_youngs_modulus / 1e9:g} GPa, "
            f"2h1 = {c.film_thickness * 1e3:g} mm, h2 = {c.h2 * 1e3:g} mm, R = {c.sphere_radius * 1e3:g} mm), dynamic "
            f"FEM at {len(rows)} velocities from V_cr/{SPAN:g} to {SPAN:g} V_cr (verification/studies/fig12.py, preset "
            f"{f12_preset}): "
            f"h = {min(hs) * 1e3:.4f} to {max(hs) * 1e3:.4f} mm, dt = t_t/{d['main'][1]}, nodal penalty "
            f"{s_low.penalty_factor:g} E1'/h, outer radius {OUTER_FACTOR} r_R; {conv12_note}. Models: ODEs of "
            "Eqs. 15 and 10, and the small-strain unified law on the FEM-tabulated plate (unified) and in Zener's Eq. 4 "
            "(unified-zener)" if rows else "FEM runs failed")


def _limit_claims(summary: Summary, lim: dict, gcheck: dict | None) -> None:
    """The claims on the law's limits: Hertz as delta -> 0 (at the smallest FEM depth and at delta/2h1 =
    HERTZ_CHECK_DEPTH), Eq. 2 with the FEM's gamma at the deepest point, and the committed gamma1 points."""
    h_rows = lim["hertz"]
    worst_min = max(h_rows, key=lambda r: abs(r["law_at_min"] / r["fem_at_min"] - 1))
    summary.claim("The law reduces to Hertz as delta -> 0 (Phi(0) = 1 by construction); law vs FEM at the smallest "
                  "FEM depth of every case", "beyond the paper", f"law within {percent(LIMIT_TOL)} of the FEM",
                  f"max |law/FEM - 1| = {100 * abs(worst_min['law_at_min'] / worst_min['fem_at_min'] - 1):.2f} % "
                  f"(delta/2h1 = {worst_min['x_min']:.2g}, F/F_Hertz = {worst_min['fem_at_min']:.4f})",
                  verdict(abs(worst_min["law_at_min"] / worst_min["fem_at_min"] - 1) <= LIMIT_TOL))
    fem1e3 = [r["fem_at_1e3"] for r in h_rows if np.isfinite(r["fem_at_1e3"])]
    summary.claim(f"'Hertz to {percent(LIMIT_TOL)} at delta/2h1 = {depth_text(HERTZ_CHECK_DEPTH)}' (the target first set for "
                  "the law)", "beyond the paper", f"|F/F_Hertz - 1| <= {percent(LIMIT_TOL)}",
                  (f"FEM: F/F_Hertz = {min(fem1e3):.4f} to {max(fem1e3):.4f} at delta/2h1 = {depth_text(HERTZ_CHECK_DEPTH)} over "
                   f"the grid; the law is within {percent(LIMIT_TOL)} of Hertz only for delta/2h1 <= "
                   f"{min(r['x_1pct'] for r in h_rows):.2g} to "
                   f"{max(r['x_1pct'] for r in h_rows):.2g} (s = a_H/2h1 <= {min(r['s_1pct'] for r in h_rows):.4f} to "
                   f"{max(r['s_1pct'] for r in h_rows):.4f})") if fem1e3 else f"no FEM point at {depth_text(HERTZ_CHECK_DEPTH)}",
                  verdict(bool(fem1e3) and max(abs(v - 1) for v in fem1e3) <= LIMIT_TOL))
    deep_err = max(abs(r["gamma_law"] / r["gamma_fem"] - 1) for r in lim["deep"])
    deepest = max(r["x"] for r in lim["deep"])
    summary.claim(f"At delta/2h1 = {deepest:.3g} the law is Eq. 2 with the FEM's gamma (small strain, the fitted grid)",
                  "beyond the paper; Eq. 2",
                  f"within {percent(LIMIT_TOL)}", f"max |gamma_law/gamma_FEM - 1| = {100 * deep_err:.2f} %",
                  verdict(deep_err <= LIMIT_TOL))
    if gcheck:
        summary.claim(f"At delta/2h1 = {gcheck['depth_ratio']:g} the finite-strain law is Eq. 2 with our committed "
                      f"gamma1 FEM points (neo-Hookean + sphere gap, {gcheck['points']} points, another mesh)",
                      "beyond the paper; App. A2", f"within {percent(LIMIT_TOL)}",
                      f"max {100 * gcheck['max_abs']:.2f} %, rms {100 * gcheck['rms']:.2f} %, {gcheck['within']} of "
                      f"{gcheck['points']} within {percent(LIMIT_TOL)}", verdict(gcheck["max_abs"] <= LIMIT_TOL))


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


def _law_lines(quick: bool, summary: Summary, data: dict, mono: dict) -> list[str]:
    """The report's heading, its claims, and the law (Eqs. U1-U3) with its coefficients."""
    fit = data["settings"]["small/paraboloid"]
    window_level = WINDOW_LEVELS[preset_name(quick)]
    ranges = fit["ranges"]
    lines = [f"# One contact law from shallow to deep, one impact model without the delta_cr switch "
             f"({'QUICK, coarse' if quick else 'full resolution'})", "",
             "## Claims and verdicts", ""] + summary.claim_lines() + ["",
             "## The law", "",
             "F(delta) = F_H(delta) Phi(s), s = sqrt(R delta)/(2h1) (Hertz's contact radius over the film thickness), "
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
    if "neo-hookean/sphere" in data["settings"]:
        lines += ["Finite-strain film (neo-Hookean + exact sphere gap), the same form, its own coefficients (fitted to "
                  f"its FEM points; below delta/2h1 = {UF.FINITE_STRAIN_WINDOWS[quick][-1] / window_level.load_steps:g} to "
                  "the small-strain points of the same case, see 'Fit against the FEM'):", "",
                  theta_table(data["settings"]["neo-hookean/sphere"]), ""]
    return lines


def _fit_lines(data: dict, curves: dict, overlap: dict | None, gcheck: dict | None) -> list[str]:
    """The fit against the FEM: statistics per law and per case, finite against small strain, the committed gamma1
    points."""
    st_rows, per_rows = _statistics_rows(data), _per_case_rows(data, curves)
    lines = ["## Fit against the FEM", "",
             md_table(st_rows, ["law", "cases", "FEM points", "parameters", "COD of F/F_H", "rms |F_law/F_FEM - 1|",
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
    return lines


def _resolution_lines(quick: bool, res_rows: list, a_over_h_min: float, conv_rows: list, h_rows: list) -> list[str]:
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
    return ["## Resolution", "",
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
                                 "penalty x 10 (at the fit's mesh)"]), "",
            "## Limits", "",
            f"Hertz as delta -> 0: FEM and law at the smallest FEM depth of each case and at delta/2h1 = "
            f"{depth_text(HERTZ_CHECK_DEPTH)}; the depth below which the law is within {tol} of Hertz. The first correction is "
            "linear in s = a_H/(2h1) (in the FEM points and in the law, Phi = 1 + (a_1 - b_1) s + ...), so at "
            f"delta/2h1 = {depth_text(HERTZ_CHECK_DEPTH)} (s = sqrt({depth_text(HERTZ_CHECK_DEPTH)} R/2h1) = {min(s_check):.2g} to "
            f"{max(s_check):.2g} over the grid) F is several % above Hertz: Hertz to {tol} needs s of about "
            f"{min(s_1pct):.2g} to {max(s_1pct):.2g}.", "",
            md_table(hertz_tab, ["E2/E1", "R/2h1", "nu1", "smallest delta/2h1", "FEM F/F_H there", "law there",
                                 f"FEM F/F_H at {depth_text(HERTZ_CHECK_DEPTH)}", f"law at {depth_text(HERTZ_CHECK_DEPTH)}",
                                 f"law within {tol} of Hertz below delta/2h1"]), ""]


def _impact_lines(d: dict, rows: list[dict], impact_caption: str, vtext: str, vok, pl_rows: list,
                  conv12: list) -> list[str]:
    """The unified impact model against the FEM of Fig. 12: the table, the verdict, the plate's share of the error
    and the FEM's convergence."""
    imp_rows = [(f"{r['v0']:.4g}", f"{r['v0'] / d['vcr']:.3g}", r["regime"], f"{r['x_fem']:.4f}", f"{r['fem'] * 1e6:.4f}",
                 f"{r['deep_ode'] * 1e6:.4f}", f"{r['shallow_ode'] * 1e6:.4f}", f"{r['unified'] * 1e6:.4f}",
                 f"{r['unified_zener'] * 1e6:.4f}", pct(r["err_deep_ode"], 1), pct(r["err_shallow_ode"], 1),
                 pct(r["err_unified"], 2), pct(r["err_unified_zener"], 2),
                 pct(r["err_deep"], 1), f"{r['a_fem'] / r['h']:.1f}") for r in rows]
    return ["## The unified impact model against the FEM of Fig. 12", "",
            "unified = the small-strain law on the FEM-tabulated plate (analytic.unified_plate.solve_unified_plate, "
            "docs/unified-model.md); unified-zener = the same law in Zener's Eq. (4) (analytic.unified.solve_unified, "
            "DOP853, events at d' = 0 and "
            "d = 0); deep = Eq. (15) and shallow = Eq. (10) solved by the same adaptive integrator (the closed fits of "
            f"Table 1 are in the last error column). V_cr = {d['vcr']:.5f} m/s (Eq. 61). FEM: {impact_caption}.", "",
            md_table(imp_rows, ["V0 [m/s]", "V0/V_cr", "regime (Eq. 61)", "FEM d_m/2h1", "FEM d_m [um]", "deep [um]",
                                "shallow [um]", "unified [um]", "unified-zener [um]", "deep error", "shallow error",
                                "unified error", "unified-zener error",
                                "deep (fit, Eq. 23) error", "FEM a/h"]), "",
            f"Verdict: {vtext} -> **{verdict(vok)}**.", "",
            f"Where unified-zener's error comes from: the law is the static F(delta) of a plate {PLATE_DEPTH_FACTOR:g} "
            f"a_max thick with its bottom fixed (the calibration's convention, Appendix A1; at this case "
            f"{static_case(*FIG12_STATIC_PAIR).plate_thickness * 1e3:.3g} mm), while the impact FEM's "
            "depth is the sphere displacement minus the plate-midplane deflection (Zener's Eq. 4). Static FEM at the "
            f"Fig. 12 case with the Fig. 12 plate ({PLATE_VARIANTS[0] * 1e3:g} mm) and with its upper half "
            f"({PLATE_VARIANTS[1] * 1e3:g} mm), bottom fixed, against the "
            "calibration's plate at the same depths (small strain, the fit's mesh):", "",
            md_table(pl_rows, ["plate [mm]", "calibration plate [mm]", "delta/2h1", "F / F(calibration plate) - 1"]), "",
            "Convergence of the FEM (lowest speed):", "",
            md_table(conv12, ["case", "quantity", *(f"{m:g} h0, t_t/{n}" for m, n in d["levels"]), "last change",
                              "observed order", "Richardson"]), "",
            d["runs"].provenance(), ""]


def _closing_lines(t0: float, times: tuple, fitted: dict, cres, d: dict, data: dict) -> list[str]:
    """Where the rest is, and the run times: `times` (fit, static checks, impact) of this invocation since t0, and
    the FEM solve times stored in the runs."""
    t_fit, t_checks, t_impact = times
    wall = time.perf_counter() - t0
    static_times = [w["time"] for cv in fitted["curves"].values() for c in cv for w in c["windows"]]
    static_times += [float((r.get("timings") or {}).get("total", 0.0)) for r in cres if r is not None]
    static_time, static_solves = float(np.nansum(static_times)), len(static_times)
    dynamic_time = float(sum(r.timings.get("total", 0.0) for r in d["runs"].outcome.runs() if r is not None))
    return ["## Elsewhere", "",
            "- The error map of the four impact models over (V0, h2), and the checks on the Fig. 4 cases and along "
            "the lambda sweep: verification/studies/model_errors.py (results/model_errors/report.md); its table is "
            "what `coatimpact predict` recommends a model from (analytic/recommend.py).",
            f"- Not done: delta/2h1 = 0.6 (the law is fitted to "
            f"{data['settings']['small/paraboloid']['ranges']['depth_ratio'][1]:g}; beyond it predict warns).", "",
            "## Run times", "",
            f"fit sweeps and fit {t_fit:.0f} s, static checks {t_checks:.0f} s, Fig. 12 FEM and impact models "
            f"{t_impact:.0f} s, total {wall:.0f} s (this invocation; stored runs are reused). The FEM solve times "
            f"stored in the runs (when they were computed): static {static_time:.0f} s over {static_solves} solves, "
            f"dynamic {dynamic_time:.0f} s over {len(d['points'])} runs. Static sweeps: " + "; ".join(data["runs"].values()),
            ""]


def _summary_data(rows: list[dict], fit: dict) -> dict:
    """The numbers of the job other jobs read: the worst d_m error of each impact model, the law's COD and error."""
    return dict(unified_max_error=max((abs(r["err_unified"]) for r in rows), default=None),
                deep_max_error=max((abs(r["err_deep_ode"]) for r in rows), default=None),
                shallow_max_error=max((abs(r["err_shallow_ode"]) for r in rows), default=None),
                law_cod=fit["statistics_fit"]["cod_phi"], law_max_error=fit["statistics_fit"]["max_abs_rel"])


def main(argv=None) -> int:
    """The job on a parser of its own (tests); the command line is `coatimpact unified`."""
    return job_main(sys.modules[__name__], argv)


def run(args, ap) -> int:
    """The job: the law's static sweeps and fit (calibration.unified_fit), its checks, the Fig. 12 impacts, the
    report and its summary; the exit code of Summary.write. `ap`, its parser, is not needed."""
    quick = args.quick
    out, f12_preset, f12_out = _folders(args)
    t0 = time.perf_counter()
    summary = Summary(NAME, "One contact law, one impact model", "coatimpact unified",
                      "coarse" if quick else "default", out)

    fit_args = argparse.Namespace(out=str(out), quick=quick, workers=args.workers, small_only=args.small_only)
    sweeps, fitted, data = UF.run_fit(fit_args)
    t_fit = time.perf_counter() - t0
    cpts, cres = run_checks(quick, out, args.workers)
    t_checks = time.perf_counter() - t0 - t_fit
    curves = {k: UF.own(v) for k, v in fitted["curves"].items()}     # the FEM points of each film model only
    small = curves["small/paraboloid"]
    overlap = shallow_overlap(curves)
    fit = data["settings"]["small/paraboloid"]
    conv_rows, conv_note = convergence_table(cpts, cres, quick)
    res_rows, a_over_h_min = resolution_rows(small, quick)
    lim = limits(data, small)
    gcheck = committed_gamma_check(data)
    pl_rows, _ = plate_rows(cpts, cres, quick)
    mono = monotonicity(data, curves)
    static_caption = _static_caption(small, quick, res_rows, a_over_h_min, conv_note)
    _law_figures(out, curves, data, static_caption, summary)

    d = impact(f12_preset, f12_out, args.workers, data)
    t_impact = time.perf_counter() - t0 - t_fit - t_checks
    rows = d["impact_rows"]
    conv12, conv12_note = _fig12_convergence(d)
    impact_caption = _impact_caption(d, rows, f12_preset, conv12_note)
    f_i = impact_figure(out, rows, d["vcr"], wrap(impact_caption, 170)) if rows else None
    if f_i:
        summary.figure(f_i, "d_m of the deep, shallow, unified and unified-zener impact models against the FEM of Fig. 12 (error on one "
                            "plot); " + impact_caption)
    vtext, vok = target_verdict(rows, len(rows) == len(d["rows"]))
    from coatimpact.verification.studies.fig12 import SPAN
    summary.claim(f"The unified model is within {percent(UNIFIED_TOL)} of the FEM d_m over V_cr/{SPAN:g} ... {SPAN:g} "
                  f"V_cr, while the deep and the shallow model each exceed {percent(OTHERS_EXCEED)} somewhere",
                  "beyond the paper; Fig. 12, Sec. 3.5", "target", vtext, verdict(vok))
    _limit_claims(summary, lim, gcheck)
    lines = (_law_lines(quick, summary, data, mono) + _fit_lines(data, curves, overlap, gcheck)
             + _resolution_lines(quick, res_rows, a_over_h_min, conv_rows, lim["hertz"])
             + _impact_lines(d, rows, impact_caption, vtext, vok, pl_rows, conv12)
             + _closing_lines(t0, (t_fit, t_checks, t_impact), fitted, cres, d, data))
    summary.failures = [f for _, (p, o) in sweeps.items() for f in getattr(o, "failures", [])] \
        + list(getattr(cres, "failures", [])) + list(d["runs"].failures)
    summary.settings = static_caption + "; " + impact_caption
    summary.data.update(_summary_data(rows, fit))
    (out / "impact_rows.json").write_text(json.dumps([{k: v for k, v in r.items() if k != "run"} for r in rows],
                                                     indent=1, default=str) + "\n")
    return summary.write(lines)

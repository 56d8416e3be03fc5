"""The unified law and the unified impact model against the FEM: the checks and comparisons of `coatimpact unified`.

The targets and tolerances of the job's verdicts (UNIFIED_TOL, OTHERS_EXCEED, LIMIT_TOL), the static check points at
the Fig. 12 case (`check_points`, run by `run_checks`: mesh convergence and penalty x 10, `convergence_table`; the
Fig. 12 plate and its upper half against the calibration's, `plate_rows`), the law (Eqs. U1-U3 of
analytic.unified) against its FEM points (the resolution, `resolution_rows`; Hertz as delta -> 0 and Eq. 2 at the
deep end, `limits`; `monotonicity`; finite against small strain, `shallow_overlap`; the committed gamma1 points,
`committed_gamma_check`) and the impact comparison (`impact`: the Fig. 12 FEM sweep of
verification/studies/fig12.py against the deep (Eq. 15), shallow (Eq. 10), unified and unified-zener (Eq. 4 with
U1) models; `target_verdict`). `pair_text`, `depth_text` and `percent` print their numbers for the report.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from coatimpact.analytic.unified import UnifiedLaw, solve_unified
from coatimpact.analytic.unified_plate import solve_unified_plate
from coatimpact.calibration import unified_fit as UF
from coatimpact.calibration.cases import DEPTH_RATIO, static_case
from coatimpact.meshing.sizing import WINDOW_LEVELS, preset_name, window_radius
from coatimpact.runs.text import pct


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

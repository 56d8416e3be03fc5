"""Fig. 13: where each model applies -- the deep/shallow regime map over V0 and a case parameter, with V_cr
(Eq. 61) and the bounds of the theory's validity. Analytic (no FEM).

The paper's Fig. 13 places literature experiments on such a map; the paper's text gives none of their
parameters, so they are left out. Its text names only V0 as an axis; the case parameter is ours: (a) the film
thickness through R/(2h1) over gamma1's fitted range [2, 100] (R = 0.9 mm, Table A1 materials, h2 = 0.3 mm), and
(b) the plate half thickness h2 (2h1 = 0.1 mm, R = 0.9 mm), the parameter with which Table A2 sets lambda; our
FEM cases are marked on (b).

Bounds (analytic.validity): V_cr (Eq. 61; deep above, shallow below); the deep model's d_m/(2h1) = 0.4 (gamma's
calibration depth, App. A2) and d_m = 2h1 (the sphere reaches the plate); lambda = 1.3 (the deep fits' range,
Sec. 3.1) and lambda* = 1.0 (the range this project checks Table 1's shallow fits on); the plate thickness 2h2 = 2
a_m (App. A1; a_m = sqrt(2 R d_m)). The deep model is valid between V_cr and the lowest of its upper bounds.
"""
from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import brentq

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.critical import critical_depth, critical_velocity_eq61
from coatimpact.analytic.fits import max_depth_eq23
from coatimpact.analytic.plate import (dissipation_factor, shallow_dissipation_factor, time_scale,
                            velocity_for_dissipation_factor)
from coatimpact.analytic.table_a2 import TABLE_A2
from coatimpact.analytic.validity import GAMMA_DEPTH_RATIO, LAMBDA_RANGE, SHALLOW_LAMBDA_RANGE
from coatimpact.verification.studies.common import Summary, add_study_arguments, out_folder, prepared
from coatimpact.runs.job import job_main
from coatimpact.runs.report import Report, Section
from coatimpact.runs.text import md_table, save, wrap
from coatimpact.runs.summary import MEASURED, NOT_AVAILABLE, NOT_CHECKABLE, verdict

NAME = "fig13"
V_LIMITS = (1e-3, 1e4)


def deep_depth(case, v0: float) -> float:
    """d_m of the deep model (Table 1 / Eq. 23) at V0."""
    c = case.with_(impact_velocity=v0)
    return float(max_depth_eq23(dissipation_factor(c))) * time_scale(c) * v0


def velocity_at_depth(case, depth: float) -> float:
    """The V0 at which the deep model's d_m equals `depth` (d_m grows monotonically with V0)."""
    f = lambda x: np.log(deep_depth(case, float(np.exp(x))) / depth)  # noqa: E731
    lo, hi = np.log(V_LIMITS[0]), np.log(V_LIMITS[1])
    if f(lo) > 0 or f(hi) < 0:
        return float("nan")
    return float(np.exp(brentq(f, lo, hi, xtol=1e-10)))


def bounds(case) -> dict:
    """The velocities that bound each model for one case (NaN when outside V_LIMITS)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        vcr = critical_velocity_eq61(case)
        lam1 = shallow_dissipation_factor(case.with_(impact_velocity=1.0))
        return dict(vcr=vcr, v04=velocity_at_depth(case, GAMMA_DEPTH_RATIO * case.film_thickness),
                    v_film=velocity_at_depth(case, case.film_thickness),
                    v_plate=velocity_at_depth(case, case.h2**2 / (2 * case.sphere_radius)),
                    v_lam=velocity_for_dissipation_factor(case, LAMBDA_RANGE[1]),
                    v_lam_star=(SHALLOW_LAMBDA_RANGE[1] / lam1) ** 5,
                    dcr=critical_depth(case))


def compute() -> dict:
    ratio = np.geomspace(2, 100, 40)
    R = 0.9e-3
    a = [bounds(table_a1_case(0.3e-3, 1.0, film_thickness=R / y)) for y in ratio]
    h2 = np.geomspace(0.1e-3, 1.0e-3, 40)
    b = [bounds(table_a1_case(h, 1.0)) for h in h2]
    b6 = [bounds(table_a1_case(h, 1.0, film_youngs_modulus=6e9)) for h in h2]
    pts = []
    from coatimpact.verification.fig4_cases import fig4_case
    for lam, h, v in TABLE_A2:
        case, _ = fig4_case(lam)
        pts.append(dict(label=f"Table A2 lambda = {lam}", h2=h * 1e-3, v0=case.impact_velocity, kind="A2",
                        dm_ratio=deep_depth(case, case.impact_velocity) / case.film_thickness,
                        vcr=critical_velocity_eq61(case)))
    for lam, v in ((1.25, None), (1.30, None)):
        base = table_a1_case(0.22e-3, 1.0)
        v0 = velocity_for_dissipation_factor(base, lam)
        pts.append(dict(label=f"lambda sweep {lam}", h2=0.22e-3, v0=v0, kind="sweep",
                        dm_ratio=deep_depth(base, v0) / base.film_thickness, vcr=critical_velocity_eq61(base)))
    fig11 = table_a1_case(0.3e-3, 0.2)
    pts.append(dict(label="Fig. 11", h2=0.3e-3, v0=0.2, kind="fig11", dm_ratio=deep_depth(fig11, 0.2) / 1e-4,
                    vcr=critical_velocity_eq61(fig11)))
    for v in np.geomspace(2, 20, 6):
        c = table_a1_case(0.8e-3, v)
        pts.append(dict(label=f"Conclusion (2) V0 = {v:.3g}", h2=0.8e-3, v0=v, kind="c2",
                        dm_ratio=deep_depth(c, v) / 1e-4, vcr=critical_velocity_eq61(c)))
    return dict(ratio=ratio, a=a, h2=h2, b=b, b6=b6, points=pts)


def _curves(ax, y, bs, scale=1.0):
    get = lambda k: np.array([b[k] for b in bs])  # noqa: E731
    vcr, v04, vfilm, vlam, vplate, vls = (get(k) for k in ("vcr", "v04", "v_film", "v_lam", "v_plate", "v_lam_star"))
    upper = np.nanmin(np.vstack([v04, vlam, vplate]), axis=0)
    yy = y * scale
    ax.fill_betweenx(yy, vcr, np.maximum(upper, vcr), color="tab:blue", alpha=0.15, label="deep model valid")
    ax.fill_betweenx(yy, np.full_like(vcr, V_LIMITS[0]), np.minimum(vcr, vls), color="tab:green", alpha=0.15,
                     label="shallow model valid")
    ax.plot(vcr, yy, "k-", lw=2, label="V_cr (Eq. 61)")
    ax.plot(v04, yy, "b--", label=f"deep d_m = {GAMMA_DEPTH_RATIO} x 2h1 (gamma calibration)")
    ax.plot(vfilm, yy, "r-", lw=1, label="deep d_m = 2h1 (sphere reaches the plate)")
    ax.plot(vlam, yy, "m-.", label=f"lambda = {LAMBDA_RANGE[1]} (deep fits)")
    ax.plot(vls, yy, "g:", label=f"lambda* = {SHALLOW_LAMBDA_RANGE[1]} (shallow fits, checked)")
    ax.plot(vplate, yy, "c--", lw=1, label="2h2 = 2 a_m (App. A1)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(*V_LIMITS)


def plot(d: dict, out: Path, fig12: dict | None) -> tuple[str, str]:
    fig, ax = plt.subplots(1, 2, figsize=(15, 5.2))
    _curves(ax[0], d["ratio"], d["a"])
    ax[0].set(xlabel="V0 [m/s]", ylabel="R / (2h1)", title="(a) film thickness (R = 0.9 mm, h2 = 0.3 mm, Table A1)")
    _curves(ax[1], d["h2"], d["b"], 1e3)
    ax[1].plot([b["vcr"] for b in d["b6"]], d["h2"] * 1e3, "k--", lw=1, label="V_cr with E1 = 6 GPa (Fig. 12)")
    style = dict(A2=("o", "tab:blue", "Table A2 (Fig. 4, lambda sweep)"), sweep=("^", "tab:purple", "lambda = 1.25, 1.3"),
                 fig11=("*", "tab:green", "Fig. 11"), c2=("s", "tab:orange", "Conclusion (2), coated"))
    for kind, (mk, col, lab) in style.items():
        p = [q for q in d["points"] if q["kind"] == kind]
        ax[1].plot([q["v0"] for q in p], [q["h2"] * 1e3 for q in p], mk, color=col, ms=5, mfc="none", label=lab)
    if fig12 and fig12.get("crossings"):
        ax[1].plot(fig12["crossings"], [fig12["plate_half_thickness"] * 1e3] * len(fig12["crossings"]), "kx", ms=9,
                   mew=2, label="Fig. 12 FEM: the model errors cross (E1 = 6 GPa)")
    ax[1].set(xlabel="V0 [m/s]", ylabel="h2 [mm]", title="(b) plate half thickness (2h1 = 0.1 mm, R = 0.9 mm, Table A1)")
    ax[1].legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    caption = ("Fig. 13 layout: the deep/shallow regime map (analytic). Shaded: where each model applies and lies inside "
               "its calibrated ranges. The literature experiments of the paper's Fig. 13 are left out: the paper gives "
               "none of their parameters. Markers in (b): this project's FEM cases" +
               ("; x: velocity where the deep and shallow errors cross in the Fig. 12 FEM" if fig12 else ""))
    return save(fig, out, "fig13", wrap(caption, 160)), caption


def report(d: dict, summary: Summary, fig12: dict | None) -> Report:
    """report.md of the job (its claims added to `summary` first)."""
    pts = d["points"]
    a2 = [p for p in pts if p["kind"] == "A2"]
    deep_all = all(p["v0"] > p["vcr"] for p in a2)
    summary.claim("The paper's FEM cases (Table A2) are deep impacts (V0 > V_cr), as the deep model assumes",
                  "Sec. 3.5, Table A2", "deep", f"{sum(p['v0'] > p['vcr'] for p in a2)} of {len(a2)} rows have V0 > V_cr; "
                  f"smallest V0/V_cr = {min(p['v0'] / p['vcr'] for p in a2):.1f}", verdict(deep_all, NOT_AVAILABLE))
    over = [p for p in a2 if p["dm_ratio"] > GAMMA_DEPTH_RATIO]
    summary.claim(f"Table A2 rows inside gamma's calibration depth d_m/(2h1) <= {GAMMA_DEPTH_RATIO} (App. A2)",
                  "App. A1, A2", "(not discussed)", f"{len(a2) - len(over)} of {len(a2)} rows; beyond: "
                  + (", ".join(f"{p['label'][len('Table A2 '):]} ({p['dm_ratio']:.2f})" for p in over) or "none"),
                  MEASURED)
    f11 = next(p for p in pts if p["kind"] == "fig11")
    summary.claim("Fig. 11's case (V0 = 0.2 m/s) is a shallow impact", "Sec. 3.4, Fig. 11", "shallow",
                  f"V_cr = {f11['vcr']:.4f} m/s > V0 = 0.2 m/s", verdict(f11["v0"] <= f11["vcr"], NOT_AVAILABLE))
    summary.claim("Most literature experiments lie in the deep regime; Chiu and Liou's in the shallow one; Conway "
                  "et al.'s near V_cr", "Sec. 3.5, Fig. 13", "(placed on the map)",
                  "their parameters are not in the paper's text", NOT_CHECKABLE)
    b03 = bounds(table_a1_case(0.3e-3, 1.0))
    ok = b03["vcr"] < min(b03["v04"], b03["v_lam"])
    summary.statements.append(
        f"h2 = 0.3 mm, Table A1: the deep model applies and is calibrated for V_cr = {b03['vcr']:.3g} m/s < V0 < "
        f"{min(b03['v04'], b03['v_lam'], b03['v_plate']):.3g} m/s (d_m/(2h1) = 0.4 at {b03['v04']:.3g} m/s, lambda = 1.3 at "
        f"{b03['v_lam']:.3g} m/s, 2h2 = 2 a_m at {b03['v_plate']:.3g} m/s); window non-empty: {ok}.")
    rows = [(f"{h * 1e3:.3g}", f"{b['vcr']:.4g}", f"{b['v04']:.4g}", f"{b['v_film']:.4g}", f"{b['v_lam']:.4g}",
             f"{b['v_plate']:.4g}", f"{b['v_lam_star']:.4g}") for h, b in zip(d["h2"][::6], d["b"][::6])]
    cross = ""
    if fig12 and fig12.get("crossings"):
        cross = ("Fig. 12 FEM (E1 = 6 GPa, h2 = 0.3 mm): the model errors cross at "
                 + ", ".join(f"{x:.4g} m/s" for x in fig12["crossings"]) + f" against V_cr = {fig12['critical_velocity']:.4g} m/s.")
        summary.statements.append(cross)
    title = f"Fig. 13: regime map (analytic) -- {summary.preset} preset"
    return Report(title, (
        Section("Overview", [
             "No FEM in this figure. The literature experiments of the paper's Fig. 13 are not drawn: their parameters "
             "are not in the paper's text. The second axis is ours (the paper's text names only V0): R/(2h1) in (a), "
             "h2 in (b).", ""], heading=""),
        summary.claims_section(["", cross, ""]),
        Section("Bounds against h2 (2h1 = 0.1 mm, R = 0.9 mm, Table A1) [m/s]", [
             md_table(rows, ["h2 [mm]", "V_cr", "d_m/(2h1) = 0.4", "d_m = 2h1", "lambda = 1.3", "2h2 = 2 a_m",
                             "lambda* = 1.0"]), ""])))


def add_arguments(ap) -> None:
    add_study_arguments(ap, NAME)
    ap.add_argument("--fig12", type=Path, default=None, help="fig12's summary.json (default results/fig12[-preset])")


def run(args, ap) -> int:
    """The study with parsed options (add_arguments); `ap`, its parser, is not needed."""
    args = prepared(args, NAME)
    summary = Summary(NAME, "Fig. 13: regime map", f"coatimpact study {NAME}", args.preset, args.out)
    path = args.fig12 or out_folder("fig12", args.preset) / "summary.json"
    fig12 = json.loads(Path(path).read_text()).get("data") if Path(path).exists() else None
    d = compute()
    fig, cap = plot(d, args.out, fig12)
    summary.figure(fig, cap)
    summary.settings = "analytic (no FEM)"
    summary.data = dict(points=[{k: v for k, v in p.items()} for p in d["points"]])
    return summary.write(report(d, summary, fig12))


def main(argv=None) -> int:
    """The study on a parser of its own (tests); the command line is `coatimpact study fig13`."""
    return job_main(sys.modules[__name__], argv)

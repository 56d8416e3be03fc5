"""The figures of `coatimpact unified`: the law against its FEM points and the impact models against the Fig. 12 FEM.

`law_figure` draws F/F_Hertz or F/F_Conway (the gamma of Eq. 2) against delta/(2h1), FEM dots and the law
(Eq. U1) for each film model, on up to nine cases of the grid (`panel_cases`); `law_figures` saves both as
figures of the job's summary. `impact_figure` draws d_m of the deep (Eq. 15), shallow (Eq. 10), unified and
unified-zener (Eq. 4 with U1) models against the FEM of Fig. 12, with their errors against the target's bounds.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.unified import UnifiedLaw
from coatimpact.runs.text import wrap
from coatimpact.verification.studies.common import Summary
from coatimpact.verification.unified_compare import OTHERS_EXCEED, UNIFIED_TOL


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
    styles = {"small/paraboloid": ("o", "-", "C0"), "neo-hookean/sphere": ("s", "--", "C3"),
              "abaqus-nlgeom/sphere": ("^", "-.", "C2")}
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


def law_figures(out: Path, curves: dict, data: dict, static_caption: str, summary: Summary) -> None:
    """The law against the FEM as F/F_Hertz and as F/F_Conway, both film models, as figures of the summary."""
    f_h = law_figure(out, "law_hertz", curves, data, "hertz",
                     wrap("F/F_Hertz against delta/(2h1): FEM (dots) and the unified law (lines); " + static_caption, 170))
    summary.figure(f_h, "F/F_Hertz against delta/(2h1), FEM dots and the law (Eq. U1), both film models; "
                        + static_caption)
    f_c = law_figure(out, "law_conway", curves, data, "conway",
                     wrap("F/F_Conway (Eq. 1) against delta/(2h1): FEM (dots) and the unified law; " + static_caption, 170))
    summary.figure(f_c, "F/F_Conway (the gamma of Eq. 2) against delta/(2h1), FEM dots and the law; " + static_caption)

"""The calibration's figure of gamma1 (Eq. 63): our fit next to the paper's and their difference.

`gamma1_contour` draws gamma1 over (E2/E1, R/2h1), log axes: our calibrated Eq. (63) fit, the paper's (PAPER_G,
Appendix A2) and their difference in %, with the FEM points marked (matplotlib). `make calibrate-gamma`
(`calibration/run.py`) draws it from the fresh fit, `coatimpact pictures gamma1 OUT.png`
from the committed coefficients.
"""
from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.contact import (MODULUS_RATIO_RANGE, PAPER_G, RADIUS_RATIO_RANGE,
                                         gamma1_formula, load_coefficients)


def gamma1_contour(png, G=None, points=None, caption: str = "") -> tuple[Path, str]:
    """gamma1(E2/E1, R/2h1) of our Eq. (63) fit G (default: the committed coefficients) next to the paper's
    (PAPER_G) and 100 (ours/paper - 1), over the fitted ranges, log axes; FEM points (E2/E1, R/2h1) marked.
    Returns (png, the difference's range as text)."""
    if G is None or points is None:
        data = load_coefficients()
        if data is None:
            raise ValueError("no calibrated gamma1 coefficients: pass G and points (calibration/run.py)")
        G = data["G"] if G is None else G
        points = [(p["modulus_ratio"], p["radius_ratio"]) for p in data["gamma1_points"]] if points is None else points
    if len(G) != 6:
        raise ValueError(f"G must hold the 6 coefficients of Eq. (63), got {len(G)}")
    x = np.geomspace(*MODULUS_RATIO_RANGE, 200)
    y = np.geomspace(*RADIUS_RATIO_RANGE, 200)
    X, Y = np.meshgrid(x, y)
    ours, paper = gamma1_formula(X, Y, G), gamma1_formula(X, Y, PAPER_G)
    diff = 100 * (ours / paper - 1)
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    fig, axes = plt.subplots(1, 3, figsize=(14, 5.0), sharey=True, layout="constrained")
    fig.get_layout_engine().set(rect=(0, 0.07, 1, 0.93))
    lo, hi = np.floor(20 * min(ours.min(), paper.min())) / 20, np.ceil(20 * max(ours.max(), paper.max())) / 20
    levels = np.arange(lo, hi + 0.025, 0.05)
    for ax, Z, title in ((axes[0], ours, "(a) gamma1, our fit (Eq. 63 refitted)"),
                         (axes[1], paper, "(b) gamma1, paper's Eq. (63)")):
        cf = ax.contourf(X, Y, Z, levels=levels, cmap="viridis")
        cl = ax.contour(X, Y, Z, levels=levels[::2], colors="k", linewidths=0.5)
        ax.clabel(cl, fontsize=6, fmt="%.2f")
        ax.set_title(title, fontsize=9)
    fig.colorbar(cf, ax=axes[:2], label="gamma1", ticks=levels[::2])
    m = float(np.max(np.abs(diff)))                     # a round colour range above max |difference|
    lim = min(c * 10.0 ** np.ceil(np.log10(m / c)) for c in (1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8))
    cd = axes[2].contourf(X, Y, diff, levels=np.linspace(-lim, lim, 25), cmap="RdBu_r")
    cl = axes[2].contour(X, Y, diff, levels=np.linspace(-lim, lim, 13), colors="k", linewidths=0.5)
    axes[2].clabel(cl, fontsize=6, fmt="%+.3g")
    axes[2].set_title("(c) ours / paper - 1 [%]", fontsize=9)
    fig.colorbar(cd, ax=axes[2], label="difference [%]", ticks=np.linspace(-lim, lim, 7))
    for ax in axes:
        ax.plot(pts[:, 0], pts[:, 1], "wo", mec="k", ms=4, clip_on=False, label="FEM points")
        ax.set(xscale="log", yscale="log", xlabel="E2/E1")
    axes[0].set_ylabel("R/(2h1)")
    axes[0].legend(fontsize=7, loc="upper right")
    fig.text(0.01, 0.01, "\n".join(textwrap.wrap(caption, 190)), fontsize=7, va="bottom")
    png = Path(png)
    fig.savefig(png, dpi=130)
    plt.close(fig)
    return png, (f"their difference, {diff.min():+.1f} to {diff.max():+.1f} % over E2/E1 in {MODULUS_RATIO_RANGE}, "
                 f"R/(2h1) in {RADIUS_RATIO_RANGE}")

"""The figures of the model_errors study (verification.studies.model_errors): the d_m error map of every impact model
over (V0/V_cr, h2) of the Fig. 12 material, and the d_m and e errors along the lambda sweep (the Fig. 4 cases marked).
"""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.validity import MODELS
from coatimpact.runs.text import save, wrap


def plot_map(d: dict, out: Path, caption: str) -> str:
    """One panel per model (deep, shallow, unified, unified-zener): the signed d_m error (%) at each (V0/V_cr, h2) cell, coloured by its
    magnitude."""
    pts = d["table"]
    plates = sorted({p["plate_half_thickness"] for p in pts})
    cols = sorted({round(np.log10(p["velocity_ratio"]), 6) for p in pts})
    fig, axes = plt.subplots(1, len(MODELS), figsize=(5 * len(MODELS), 4.6), sharey=True)
    vmax = 30.0
    for ax, m in zip(axes, MODELS):
        Z = np.full((len(plates), len(cols)), np.nan)
        for p in pts:
            e = p["errors"][m]
            if e is not None:
                Z[plates.index(p["plate_half_thickness"]), cols.index(round(np.log10(p["velocity_ratio"]), 6))] = \
                    100 * e["max_depth"]
        im = ax.imshow(np.abs(Z), origin="lower", cmap="viridis_r", vmin=0, vmax=vmax, aspect="auto")
        for i in range(len(plates)):
            for j in range(len(cols)):
                if np.isfinite(Z[i, j]):
                    ax.text(j, i, f"{Z[i, j]:+.1f}", ha="center", va="center", fontsize=8,
                            color="w" if abs(Z[i, j]) > 0.6 * vmax else "k")
        worst = np.nanmax(np.abs(Z)) if np.isfinite(Z).any() else float("nan")
        ax.set(xticks=range(len(cols)), xticklabels=[f"{10 ** c:.3g}" for c in cols], xlabel="V0 / V_cr (Eq. 61)")
        ax.set_title(f"{m}: d_m error [%], max |.| {worst:.1f} %", fontsize=9)
        ax.set_yticks(range(len(plates)))
        ax.set_yticklabels([f"{h * 1e3:g}" for h in plates])
    axes[0].set_ylabel("h2 [mm]")
    fig.colorbar(im, ax=axes, shrink=0.85, label=f"|model/FEM - 1| [%] (capped at {vmax:g})")
    fig.suptitle(wrap(caption, 190), fontsize=7, y=1.06)
    fig.savefig(out / "model_map.png", dpi=130, bbox_inches="tight")
    plt.close(fig)
    return "model_map.png"


def plot_lambda(d: dict, out: Path, caption: str) -> str:
    rows = sorted(d["lam_rows"], key=lambda p: p["lam"])
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2))
    for k, (q, name) in enumerate((("max_depth", "d_m"), ("restitution", "e"))):
        for m, st in zip(MODELS, ("bo-", "gs--", "r^-", "mv:")):
            xs = [p["lam"] for p in rows if p["errors"][m] is not None]
            ax[k].plot(xs, [100 * p["errors"][m][q] for p in rows if p["errors"][m] is not None], st, ms=4, label=m)
        f4 = [p for p in rows if p.get("fig4")]
        ax[k].plot([p["lam"] for p in f4], [100 * p["errors"]["unified"][q] for p in f4 if p["errors"]["unified"]],
                   "ko", mfc="none", ms=9, label="Fig. 4 cases (unified)")
        ax[k].axhline(0, color="0.5", lw=0.6)
        ax[k].set(xlabel="lambda (Eq. 19)", ylabel=f"({name} model - FEM)/FEM [%]", title=f"{name} error along the lambda sweep")
        ax[k].legend(fontsize=7)
    return save(fig, out, "lambda_errors", wrap(caption, 170))

"""The text and table helpers of the jobs' reports (calibration and verification share them).

- `cell`, `md_table`: a markdown table ('|' inside a cell escaped, unless asked not to);
- `pct`: a fraction as a signed percentage ('n/a' when missing); `rel_fraction` (a / b - 1) and `rel_percent`
  (100 (a / b - 1)): a relative difference as a fraction or in per cent;
- `wrap`: a long figure title broken into lines; `save`: a figure to `<out>/<name>.png`;
- `describe_impact`, `describe_static`: the FEM model and discretisation of a run, read from its settings;
- `jsonable`: plain JSON types from numpy values, dataclasses, paths and warnings (coatimpact.analytic.jsonable,
  shared with the reduced models).
"""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from coatimpact.analytic.jsonable import jsonable   # noqa: F401  (re-exported: the jobs' JSON)


def cell(x) -> str:
    """A markdown table cell: '|' inside the text is escaped."""
    return str(x).replace("|", "\\|").replace("\n", " ")


def md_table(rows, header, escape: bool = True) -> str:
    """A markdown table of `rows` (each a sequence of cells) under `header`, one string; `escape=False` leaves each
    cell as written (the calibration report's, whose headers hold 'max |dev|')."""
    text = cell if escape else str
    return "\n".join(["| " + " | ".join(text(h) for h in header) + " |", "|" + "---|" * len(header)]
                     + ["| " + " | ".join(text(c) for c in r) + " |" for r in rows])


def pct(x: float, digits: int = 2) -> str:
    """A fraction as a signed percentage ('+1.23 %'); 'n/a' for None or a non-finite value."""
    return "n/a" if x is None or not np.isfinite(x) else f"{100 * x:+.{digits}f} %"


def rel_fraction(a, b) -> float:
    """a / b - 1, the relative difference of a from b as a fraction."""
    return float(a) / float(b) - 1.0


def rel_percent(a, b):
    """100 (a / b - 1), the relative difference of a from b in per cent."""
    return 100.0 * (a / b - 1.0)


def wrap(text: str, width: int = 150) -> str:
    """Break a long figure title into lines."""
    return "\n".join(textwrap.wrap(text, width))


def save(fig, out: Path, name: str, suptitle: str | None = None) -> str:
    """Save a matplotlib figure as `<out>/<name>.png` (with `suptitle` in small type above it) and close it;
    returns the file name."""
    import matplotlib.pyplot as plt
    if suptitle:
        fig.suptitle(suptitle, fontsize=7)
    fig.tight_layout()
    fig.savefig(Path(out) / f"{name}.png", dpi=130)
    plt.close(fig)
    return f"{name}.png"


def describe_impact(settings) -> str:
    """The FEM model and discretisation of an impact run, read from its settings (fem.dynamic.DynamicSettings)."""
    outer = (f"outer radius {settings.outer_radius * 1e3:g} mm" if settings.outer_radius else
             f"outer radius {settings.radius_safety:g} r_R (Eq. 38)")
    return (f"{settings.kinematics}/{settings.gap}, P{settings.degree}, nodal penalty {settings.penalty_factor:g} E1'/h, "
            f"HHT alpha = {settings.alpha:g}, {outer}")


def describe_static(settings) -> str:
    """The model and mesh of a static run, read from its settings (fem.static.StaticSettings)."""
    return (f"{settings.kinematics}/{settings.gap}, P{settings.degree}, contact element {settings.contact_size * 1e3:g} mm, "
            f"penalty {settings.penalty_factor:g} E1'/h, {settings.load_steps} load steps, outer radius "
            f"{settings.outer_radius * 1e3:g} mm")



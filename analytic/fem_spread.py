"""The FEM's own code-to-code spread: how far two finite-element codes disagree on the same impact.

The reduced model's error (analytic.model_error, Eq. M1) is measured against one FEM code, the project's dolfinx
solver. That FEM is itself a discretised model: a second, independent code run on the same mesh, time step, gap and
material (CalculiX, `coatimpact crosscheck-calculix --validation`: the frozen validation set's corner points, the
design points at the extremes of E2/E1, R/2h1 and lambda) gives other numbers. Their difference bounds how well the
project's evidence knows the impact at all; a model error smaller than it is not resolved by that evidence.

The table (analytic/data/fem_spread.json, written by `coatimpact crosscheck-calculix --validation --promote`)
holds, at each corner point, both codes' impact scalars and their spread

    c_q(p) = q_ccx(p) / q_dolfinx(p) - 1        (relative, for t_t, d_m, F_m)                              (M2)
    c_e(p) = e_ccx(p) - e_dolfinx(p)            (absolute, for e)

and the spread at any case is the root mean square over the corners (six points spanning the domain do not
resolve a dependence on the case):

    s_FEM,q = sqrt(mean over the corners p of c_q(p)^2)                                                  (M2')

the dispersion of the two codes' differences observed over the domain, taken as the standard uncertainty of the
project's FEM about the physics. Not divided by sqrt(2), as it would be for two codes with independent errors of
the same size: which code is nearer the physics is unknown. Not the worst corner either: that is a bound (about two
standard deviations of six samples), not a standard uncertainty; `FemSpread.worst` keeps it for what `predict`
quotes.

It enters an identification beside the model's error, in quadrature (analytic.model_error.ModelError.sd): the
model's error against the one code and that code's difference from another are independent parts of the model's
error against a measured impact. `exclude` leaves corners out by label (an identification of a corner's own
CalculiX impact does not use that corner's spread).

Pure numpy; imports nothing from fem/ or verification/.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from .jsonable import read_json

#: The quantities of the spread: relative (ccx/dolfinx - 1) for all but the restitution (ccx - dolfinx).
QUANTITIES = ("contact_duration", "restitution", "max_depth", "max_force")
ABSOLUTE = ("restitution",)
DEFAULT_TABLE = Path(__file__).parent / "data" / "fem_spread.json"
#: An environment variable naming another table (as the recommender's $COATIMPACT_MODEL_ERRORS).
TABLE_ENV = "COATIMPACT_FEM_SPREAD"


def spread_path(path: str | os.PathLike | None = None) -> Path:
    """`path`, else $COATIMPACT_FEM_SPREAD, else the package data analytic/data/fem_spread.json."""
    return Path(path or os.environ.get(TABLE_ENV) or DEFAULT_TABLE)


def spread_of(ccx: dict, dolfinx: dict) -> dict:
    """{quantity: c_q} of Eq. (M2) from the two codes' {quantity: value}."""
    return {q: float(ccx[q] - dolfinx[q]) if q in ABSOLUTE else float(ccx[q] / dolfinx[q] - 1) for q in QUANTITIES}


def check_spread_table(table: dict, source: str = "FEM spread table") -> dict:
    """`table` if it has points, each with a label and a finite spread of every quantity; ValueError naming the
    point and the quantity otherwise."""
    points = table.get("points") if isinstance(table, dict) else None
    if not isinstance(points, list) or not points:
        raise ValueError(f"{source}: no 'points' list")
    for i, p in enumerate(points):
        spread = p.get("spread") if isinstance(p, dict) else None
        if not isinstance(spread, dict):
            raise ValueError(f"{source}: point {i} has no 'spread'")
        for q in QUANTITIES:
            v = spread.get(q)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{source}: point {p.get('label', i)} has no finite spread of {q} (got {v!r})")
    return table


def load_spread_table(path: str | os.PathLike | None = None) -> dict | None:
    """The checked table at `spread_path(path)`, or None when there is no file."""
    p = spread_path(path)
    table = read_json(p, "FEM spread table")
    if table is None:
        return None
    return check_spread_table(table, f"FEM spread table {p}")


@dataclass(frozen=True)
class FemSpread:
    """The FEM's code-to-code spread (Eq. M2'): `errors` {quantity: s_FEM,q, the rms over the corners} (relative;
    absolute for e), `worst` {quantity: the largest |c_q| over them}, the `labels` of the corners it was read from and
    the table's `source`."""
    errors: dict
    worst: dict
    labels: tuple
    source: str

    def text(self) -> str:
        parts = [f"{q} {100 * v:.2g} %" if q not in ABSOLUTE else f"{q} {v:.2g}" for q, v in self.errors.items()]
        return (f"the FEM's code-to-code spread, rms over {len(self.labels)} corner points: {', '.join(parts)} "
                f"(from {self.source})")


def fem_spread(table: dict | None = None, exclude: tuple = ()) -> FemSpread | None:
    """The spread of Eq. (M2') from `table` (default: `load_spread_table()`), the corners labelled in `exclude`
    left out; None when there is no table. ValueError when `exclude` leaves no corner."""
    if table is None:
        table = load_spread_table()
        if table is None:
            return None
    else:
        check_spread_table(table)
    points = [p for p in table["points"] if p.get("label") not in set(exclude)]
    if not points:
        raise ValueError(f"exclude leaves no corner of the FEM spread table ({len(table['points'])} points)")
    errors = {q: math.sqrt(sum(float(p["spread"][q]) ** 2 for p in points) / len(points)) for q in QUANTITIES}
    worst = {q: max(abs(float(p["spread"][q])) for p in points) for q in QUANTITIES}
    provenance = table.get("provenance") if isinstance(table.get("provenance"), dict) else {}
    source = f"{table.get('description', 'the FEM spread table')}, code {provenance.get('code_revision', '?')}"
    return FemSpread(errors=errors, worst=worst, labels=tuple(str(p.get("label")) for p in points), source=source)


__all__ = ["FemSpread", "fem_spread", "load_spread_table", "spread_of", "spread_path", "check_spread_table"]

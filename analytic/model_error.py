"""The reduced model's own error at a case, as a standard uncertainty: what an identification adds to the noise.

A measured impact quantity q_meas differs from the forward model's q(theta_true) by the measurement noise and by the
model's error at the case. The second is not noise: it was measured, against the dynamic FEM, on the frozen
validation set (analytic/data/validation_errors.json, written by `coatimpact study validation --promote`; the same
table the recommender reads, analytic.recommend). At a case it is taken, like the recommender's accuracy (Eq. R3),
as the worst error over the k validated points nearest to the case (Eqs. R1, R1', R2):

    s_q(case) = max over p in N_k of |rel_q(p)|       (relative, for t_t, d_m, F_m)                 (M1)
    s_e(case) = max over p in N_k of |e_model(p) - e_FEM(p)|   (absolute, for e)

and it enters an identification as a standard uncertainty of the model. The worst of k, not their mean: the error is
a smooth function of the case that changes sign between points, and one point near the case can sit at a zero of it.

The table measures the model against one FEM code, and that code is uncertain too: a second code on the same mesh
differs from it by the FEM's code-to-code spread s_FEM,q (analytic.fem_spread, Eq. M2'). Both parts are independent,
so the model's standard uncertainty against a measured impact is

    sigma_q = sqrt(s_q^2 + s_FEM,q^2) |q|      (sqrt(s_e^2 + s_FEM,e^2) for e)                          (M3)

(`spread=None`: s_FEM = 0, the error against the one code alone).

Where the case lies outside the validated region (a descriptor beyond the table's range, recommend's
EXTRAPOLATION_MARGIN), nothing measured the error there; s_q is then the worst error over the whole table, and
`ModelError.extrapolated` says so (an identification warns). `exclude` leaves points out by label (a leave-one-out
evaluation of a point of the table itself, so that a study does not quote a point its own error).

Pure numpy; imports nothing from fem/ or verification/.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .case import CoatedPlateCase
from .fem_spread import FemSpread, fem_spread, spread_path
from .recommend import check_table, load_table, neighbourhood, table_path

#: The quantities of the table's errors: relative (model/FEM - 1) for all but the restitution, whose error is the
#: difference model - FEM.
QUANTITIES = ("contact_duration", "restitution", "max_depth", "max_force")
ABSOLUTE = ("restitution",)
#: `model_error(spread=TABLE_SPREAD)`: the FEM spread of the committed table (analytic.fem_spread), the same points
#: excluded.
TABLE_SPREAD = "table"


@dataclass(frozen=True)
class ModelError:
    """The model's error at a case (Eq. M1): `model`, `errors` {quantity: s_q} (relative; absolute for e), the
    `labels` of the points it was read from, whether the case is `extrapolated` (then over the whole table),
    the table's `source` (its description and code revision), and the FEM's code-to-code `spread` beside it
    (analytic.fem_spread.FemSpread, Eq. M2'; None: not included)."""
    model: str
    errors: dict
    labels: tuple
    extrapolated: bool
    source: str
    spread: FemSpread | None = None

    def relative(self, quantity: str) -> float:
        """sqrt(s_q^2 + s_FEM,q^2) of Eq. (M3): relative, absolute for e."""
        s = self.errors[quantity]
        return math.hypot(s, self.spread.errors[quantity]) if self.spread is not None else s

    def sd(self, quantity: str, value: float) -> float:
        """The model's standard uncertainty of `quantity` at its `value` (SI units, Eq. M3)."""
        s = self.relative(quantity)
        return s if quantity in ABSOLUTE else s * abs(value)

    def text(self) -> str:
        where = ("over the whole table (the case lies outside the validated region)" if self.extrapolated else
                 f"at the {len(self.labels)} nearest validated points ({', '.join(self.labels)})")
        parts = [f"{q} {100 * v:.2g} %" if q not in ABSOLUTE else f"{q} {v:.2g}" for q, v in self.errors.items()]
        text = f"the {self.model} model's worst error {where}: {', '.join(parts)} (from {self.source})"
        return text + (f"; with {self.spread.text()}, in quadrature (Eq. M3)" if self.spread is not None else "")


def _worst(points: list[dict], model: str, quantity: str) -> float | None:
    values = []
    for p in points:
        row = p.get("errors", {}).get(model)
        v = row.get(quantity) if isinstance(row, dict) else None
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return None
        values.append(abs(float(v)))
    return max(values) if values else None


def model_error(case: CoatedPlateCase, model: str = "unified", table: dict | None = None, k: int = 3,
                depth_ratio: float | None = None, exclude: tuple = (),
                spread: FemSpread | str | None = TABLE_SPREAD) -> ModelError:
    """The `model`'s error at `case` (Eq. M1) from `table` (default: the recommender's, analytic.recommend.load_table),
    the points labelled in `exclude` left out. depth_ratio: the case's d_m/(2h1) (Eq. R1'). spread: the FEM's
    code-to-code spread that joins it in Eq. (M3): TABLE_SPREAD (the committed table, analytic.fem_spread, its corners
    in `exclude` left out), a FemSpread, or None (the error against the one FEM code alone). ValueError when there is
    no table, or when the table lacks the model's error of a quantity at a point it uses (naming them)."""
    if table is None:
        table = load_table()
        if table is None:
            raise ValueError(f"no table of the models' FEM errors at {table_path()}: the model's error at the case "
                             "is unknown (`coatimpact study validation --promote` writes it)")
    else:
        check_table(table)
    hood = neighbourhood(case, table, k, depth_ratio, exclude)
    used = hood["points"] if hood["outside"] else hood["near"]
    errors = {}
    for q in QUANTITIES:
        s = _worst(used, model, q)
        if s is None:
            raise ValueError(f"the model-error table has no {model} error of {q} at every point it uses "
                             f"({', '.join(str(p.get('label')) for p in used)})")
        errors[q] = s
    provenance = table.get("provenance") if isinstance(table.get("provenance"), dict) else {}
    source = f"{table.get('description', 'the model-error table')}, code {provenance.get('code_revision', '?')}"
    return ModelError(model=model, errors=errors, labels=tuple(str(p.get("label")) for p in hood["near"]),
                      extrapolated=bool(hood["outside"]), source=source, spread=_spread(spread, exclude))


def _spread(spread: FemSpread | str | None, exclude: tuple) -> FemSpread | None:
    if spread != TABLE_SPREAD:
        if spread is not None and not isinstance(spread, FemSpread):
            raise ValueError(f"spread must be TABLE_SPREAD, a FemSpread or None, got {spread!r}")
        return spread
    out = fem_spread(exclude=exclude)
    if out is None:
        raise ValueError(f"no table of the FEM's code-to-code spread at {spread_path()} (`coatimpact "
                         "crosscheck-calculix --validation --promote` writes it; spread=None leaves it out)")
    return out


__all__ = ["ModelError", "TABLE_SPREAD", "model_error"]

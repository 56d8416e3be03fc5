"""Which impact model to use for a case, and why: its error against the FEM in the nearest validated region.

`predict` gives four models for one case: deep (Eq. 2 / Eq. 15), shallow (Hertz / Eq. 10), unified
(analytic.unified_plate: one contact law from Hertz to Eq. 2 on the plate's own response) and unified-zener (that
law in Zener's Eq. 4, analytic.unified). Section 3.5 chooses between the first
two by V0 against V_cr (Eq. 61); that switch says which law the paper derived for the regime, not how far each
model is from the FEM at this case. This module answers the second question from a table of FEM comparisons:

    the table (analytic/data/model_errors.json, package data; $COATIMPACT_MODEL_ERRORS overrides it) lists
    validated points p, each with the FEM's d_m and e and every model's relative error rel = model/FEM - 1,
    written by the model-error study (the error map over (V0, h2), the Fig. 12 sweep, the lambda sweep).

A case and a point are compared by four dimensionless numbers, the descriptors

    x = (ln V0/V_cr, ln E2/E1, ln R/(2h1), ln h2/(2h1))                                              (R1)

(h2 the plate HALF thickness; 2h1 the film's full thickness). V0/V_cr places the case against the regime switch
(Eq. 61); E2/E1 and R/(2h1) are the arguments of gamma1 (Eq. 63) and of the unified law (Eq. U3); h2/(2h1) is the
plate. Logarithms, because the errors change with ratios, not with differences (a factor 2 in E2/E1 counts the
same at 6 as at 50). The distance is Euclidean, |x_case - x_p|, unweighted.

A table whose every point also has nu1, nu2 and depth_ratio (the FEM's d_m/(2h1); the validation set's table has
them) adds three descriptors,

    x' = (nu1/NU_SCALE, nu2/NU_SCALE, ln d_m/(2h1))                                                   (R1')

the Poisson ratios in steps of NU_SCALE = 0.1 (so that 0.1 in nu counts as a factor e in a ratio), d_m/(2h1) the
case's predicted depth (`predicted_depth_ratio`, or the caller's: `predict` passes the unified model's): where the law
is used deep or shallow, and how far it is from the depths it was fitted to.

The recommendation is a worst case over a neighbourhood, not an interpolation:

    N_k = the k points of the table nearest to the case (k = 3 by default)                            (R2)
    E_m = max over p in N_k of |rel_m(d_m, p)|, for each model m compared at every p in N_k          (R3)
    recommended = argmin_m E_m   (ties: unified, then the model of the case's regime, then the other) (R4)

One point alone can favour a model by chance (its error changing sign near the point); the worst of k asks that
the model be good everywhere near the case. A model without an FEM comparison at one of the k points (null in the
table) is not eligible: its error there is unknown. d_m decides (the quantity the paper's fits and the validity
checks are built on); the restitution errors of the same points are returned beside it.

The case can lie outside the validated region: a descriptor more than ln 1.25 (in its units) beyond the [min, max] of
the table's points (over all of them) makes the recommendation an extrapolation (`extrapolated`, and the reason names
the descriptor). The model is still named, the nearest points being the best evidence there is, but no accuracy is
quoted: nothing measured it there (`predict` adds a validity finding, which --strict turns into a refusal).

No table (the study has not been run and its result committed), no recommendation: `recommend` returns None and
`missing_table_reason` says where the table was looked for. Pure numpy; imports nothing from fem/ or verification/.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .case import CoatedPlateCase
from .critical import critical_velocity_eq61
from .jsonable import read_json
from .validity import MODELS as VALIDITY_MODELS

#: The committed table of the validation study (package data: `coatimpact study validation --promote` writes it): the
#: models' errors on the frozen validation set, cases no model was tuned to. The model-error study's table
#: (model_errors.json, the points the model was developed on) has the same schema.
DEFAULT_TABLE = Path(__file__).parent / "data" / "validation_errors.json"
#: The environment variable that points to another table.
TABLE_ENV = "COATIMPACT_MODEL_ERRORS"
#: The models of `predict` a table can compare.
MODELS = VALIDITY_MODELS
#: The descriptors of Eq. (R1): their names and the keys of a table point holding the ratios (not logarithms).
DESCRIPTOR_NAMES = ("V0/V_cr", "E2/E1", "R/2h1", "h2/2h1")
POINT_KEYS = ("velocity_ratio", "modulus_ratio", "radius_ratio", "plate_ratio")
#: The descriptors of Eq. (R1'), used where every point of the table has them: name, key, scale (None: ln).
NU_SCALE = 0.1
EXTRA_DESCRIPTORS = (("nu1", "nu1", NU_SCALE), ("nu2", "nu2", NU_SCALE), ("d_m/2h1", "depth_ratio", None))
#: A descriptor this far (in ln, or in its units) beyond the table's [min, max] makes the recommendation an
#: extrapolation.
EXTRAPOLATION_MARGIN = math.log(1.25)
#: Worst errors closer than this count as a tie (Eq. R4).
TIE_TOLERANCE = 1e-12
#: The order of the descriptors in the reason text.
REASON_ORDER = (0, 3, 1, 2)


# --- the table ------------------------------------------------------------------------------------------------

def table_path(path: str | os.PathLike | None = None) -> Path:
    """`path`, else $COATIMPACT_MODEL_ERRORS, else the package data analytic/data/model_errors.json."""
    return Path(path or os.environ.get(TABLE_ENV) or DEFAULT_TABLE)


def missing_table_reason(path: str | os.PathLike | None = None) -> str:
    """Why there is no recommendation when the table is missing (where it was looked for)."""
    return (f"no table of the models' FEM errors at {table_path(path)}: `coatimpact study validation --promote` "
            f"writes it, ${TABLE_ENV} points to another one")


def check_table(table: dict, source: str = "model-error table") -> dict:
    """`table` if it has a non-empty 'points' list whose points have the four ratios (> 0) and an 'errors' table;
    else a ValueError naming `source` (the file) and the point."""
    points = table.get("points") if isinstance(table, dict) else None
    if not isinstance(points, list) or not points:
        raise ValueError(f"{source}: expected a non-empty 'points' list of validated points")
    for i, p in enumerate(points):
        name = f"{source}: point {i} ({p.get('label', 'no label') if isinstance(p, dict) else p!r})"
        if not isinstance(p, dict):
            raise ValueError(f"{name}: expected a table with {', '.join(POINT_KEYS)} and 'errors'")
        for key in POINT_KEYS:
            v = p.get(key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: {key} must be a finite number > 0, got {v!r}")
        if not isinstance(p.get("errors"), dict):
            raise ValueError(f"{name}: expected an 'errors' table {{model: {{max_depth, restitution}}}}")
    return table


def load_table(path: str | os.PathLike | None = None) -> dict | None:
    """The table (JSON, checked by `check_table`), or None if the file does not exist."""
    p = table_path(path)
    data = read_json(p, "model-error table")
    return None if data is None else check_table(data, str(p))


# --- the descriptors (Eq. R1) -------------------------------------------------------------------------------------

def descriptors(case: CoatedPlateCase) -> np.ndarray:
    """(ln V0/V_cr, ln E2/E1, ln R/2h1, ln h2/2h1) of the case (Eq. R1; V_cr of Eq. 61, h2 the half thickness)."""
    v0 = case.require_velocity()
    ratios = (v0 / critical_velocity_eq61(case), case.plate_youngs_modulus / case.film_youngs_modulus,
              case.sphere_radius / case.film_thickness, case.h2 / case.film_thickness)
    return np.log(np.array(ratios, float))


def point_descriptors(point: dict, extra: tuple = ()) -> np.ndarray:
    """The same four numbers of a table point (from its velocity_ratio, modulus_ratio, radius_ratio,
    plate_ratio), then those of `extra` (EXTRA_DESCRIPTORS entries, Eq. R1')."""
    base = np.log(np.array([float(point[k]) for k in POINT_KEYS], float))
    return np.r_[base, [_scaled(float(point[key]), scale) for _, key, scale in extra]]


def _scaled(value: float, scale: float | None) -> float:
    return math.log(value) if scale is None else value / scale


def table_extras(points: list[dict]) -> tuple:
    """The EXTRA_DESCRIPTORS every point of the table has (finite numbers; depth_ratio > 0)."""
    def has(p, key, scale):
        v = p.get(key)
        return (not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)
                and (scale is not None or v > 0))
    return tuple(e for e in EXTRA_DESCRIPTORS if all(has(p, e[1], e[2]) for p in points))


def predicted_depth_ratio(case: CoatedPlateCase) -> float:
    """d_m/(2h1) of the closed fit of the regime's model (Eq. 23 deep, Table 1 shallow; V0 against V_cr, Eq. 61).
    From the fits themselves: analytic.model, which holds them as regime_models, imports this module."""
    from .fits import max_depth_eq23, shallow_max_depth
    from .plate import dissipation_factor, shallow_dissipation_factor, shallow_time_scale, time_scale
    v0 = case.require_velocity()
    if v0 > critical_velocity_eq61(case):
        dm = float(max_depth_eq23(dissipation_factor(case))) * time_scale(case) * v0
    else:
        dm = float(shallow_max_depth(shallow_dissipation_factor(case))) * shallow_time_scale(case) * v0
    return dm / case.film_thickness


def case_descriptors(case: CoatedPlateCase, extra: tuple, depth_ratio: float | None = None) -> np.ndarray:
    """Eq. (R1) and, of `extra`, Eq. (R1'): nu1, nu2 of the case, d_m/(2h1) = depth_ratio (else
    `predicted_depth_ratio`)."""
    values = {"nu1": case.film_poisson_ratio, "nu2": case.plate_poisson_ratio}
    if any(key == "depth_ratio" for _, key, _ in extra):
        values["depth_ratio"] = depth_ratio if depth_ratio is not None else predicted_depth_ratio(case)
        if not (math.isfinite(values["depth_ratio"]) and values["depth_ratio"] > 0):
            raise ValueError(f"depth_ratio (the case's d_m/(2h1)) must be a finite number > 0, got {depth_ratio!r}")
    return np.r_[descriptors(case), [_scaled(values[key], scale) for _, key, scale in extra]]


# --- the recommendation (Eqs. R2-R4) --------------------------------------------------------------------------------

def _error(point: dict, model: str, quantity: str) -> float | None:
    """|rel| of one model and quantity at a point, or None if the table has none (null, missing or NaN)."""
    row = point["errors"].get(model)
    v = row.get(quantity) if isinstance(row, dict) else None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        return None
    return abs(float(v))


def _num(x: float) -> str:
    return f"{x:.3g}"


def _span(values) -> str:
    """'a' or 'a to b' of some ratios (3 significant digits)."""
    lo, hi = _num(min(values)), _num(max(values))
    return lo if lo == hi else f"{lo} to {hi}"


def _check_k(k) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"k (the number of nearest validated points) must be an integer >= 1 (at most the "
                         f"table's number of points are used), got {k!r}")
    return int(k)


def _worst_errors(near: list[dict]) -> tuple[dict, dict, dict]:
    """Over the points `near`: {model: worst |d_m error|} of the models compared at every one of them, {model: worst
    |e error|, or None where a point has none} of those, and {model: labels of the points without its d_m
    comparison} of the others (Eq. R3)."""
    errors, restitution, missing = {}, {}, {}
    for m in MODELS:
        if all(m not in p.get("errors", {}) for p in near):
            continue            # a model the table does not know (written before the model existed)
        dm = [_error(p, m, "max_depth") for p in near]
        if any(v is None for v in dm):
            missing[m] = [str(p.get("label", "")) for p, v in zip(near, dm) if v is None]
            continue
        errors[m] = max(dm)
        e = [_error(p, m, "restitution") for p in near]
        restitution[m] = None if any(v is None for v in e) else max(e)
    return errors, restitution, missing


def _best_model(errors: dict, regime: str) -> str | None:
    """Eq. (R4): the model of the smallest worst error (within TIE_TOLERANCE a tie, which prefers unified, then the
    regime's model), or None when no model was compared."""
    priority = {m: (0 if m == "unified" else 1 if m == regime else 2) for m in MODELS}
    model = None
    if errors:
        best = min(errors.values())
        model = min((m for m in errors if errors[m] <= best + TIE_TOLERANCE), key=lambda m: priority[m])
    return model


def _reason(model: str | None, errors: dict, missing: dict, k: int, where: str) -> str:
    """The sentence of the recommendation: the model's worst |d_m error| at the k nearest points (`where`: their
    ratios) beside the others', or why no model was compared there."""
    at = "at the nearest validated point" if k == 1 else f"at the {k} nearest validated points"
    if model is None:
        return (f"no model was compared with the FEM {at} ({where}): "
                + "; ".join(f"{m} missing at {', '.join(labels)}" for m, labels in missing.items()))
    others = [f"{m} {100 * errors[m]:.1f} %" for m in MODELS if m in errors and m != model]
    others += [f"{m} not compared at all {k}" for m in MODELS if m in missing]
    return (f"{model}: worst |d_m error| {100 * errors[model]:.1f} % against the FEM {at} ({where})"
            + (f"; {', '.join(others)}" if others else ""))


def _extrapolated_reason(model: str | None, outside: list[dict], k: int, where: str) -> str:
    """The sentence of a recommendation outside the validated region: the model, the descriptors outside it, the
    nearest points; no accuracy figure (nothing measured it there)."""
    return (f"{model}: no validated accuracy for this case, extrapolated: "
            + ", ".join(f"{o['name']} = {_num(o['value'])} outside the validated {_num(o['low'])} to "
                        f"{_num(o['high'])}" for o in outside)
            + f" (the {k} nearest validated points: {where})")


def neighbourhood(case: CoatedPlateCase, table: dict, k: int = 3, depth_ratio: float | None = None,
                  exclude: tuple = ()) -> dict:
    """The k points of `table` (checked) nearest to `case` (Eqs. R1, R1', R2), the points labelled in `exclude` left
    out (a leave-one-out evaluation): dict(near = the points, nearest first; index = their positions in the points
    kept, distance = the distances of all points kept, table_descriptors, case_descriptors, names, value = (v, j) ->
    descriptor j as a ratio or Poisson ratio, outside = [dict(name, value, low, high)]: the case's descriptors more
    than EXTRAPOLATION_MARGIN beyond the kept points' range)."""
    k = _check_k(k)
    points = [p for p in table["points"] if p.get("label") not in set(exclude)]
    if not points:
        raise ValueError(f"exclude leaves no point of the table ({len(table['points'])} points, {len(exclude)} left out)")
    extra = table_extras(points)
    names = DESCRIPTOR_NAMES + tuple(name for name, _, _ in extra)
    scales = (None,) * len(DESCRIPTOR_NAMES) + tuple(scale for _, _, scale in extra)
    x = case_descriptors(case, extra, depth_ratio)
    xp = np.array([point_descriptors(p, extra) for p in points])
    dist = np.sqrt(np.sum((xp - x) ** 2, axis=1))
    idx = [int(i) for i in np.argsort(dist, kind="stable")[:min(k, len(points))]]
    value = lambda v, j: float(np.exp(v)) if scales[j] is None else float(v * scales[j])      # noqa: E731
    lo, hi = xp.min(axis=0), xp.max(axis=0)
    outside = [dict(name=names[j], value=value(x[j], j), low=value(lo[j], j), high=value(hi[j], j))
               for j in range(len(x)) if x[j] < lo[j] - EXTRAPOLATION_MARGIN or x[j] > hi[j] + EXTRAPOLATION_MARGIN]
    return dict(near=[points[i] for i in idx], index=idx, distance=dist, table_descriptors=xp, case_descriptors=x,
                names=names, value=value, outside=outside, points=points)


def recommend(case: CoatedPlateCase, table: dict | None = None, k: int = 3, depth_ratio: float | None = None) -> dict | None:
    """The recommended model for `case` and why (Eqs. R2-R4), or None when there is no table (`table` None and no
    file at `table_path()`).

    k: the number of nearest validated points (>= 1; a table with fewer points uses all of them).
    depth_ratio: the case's d_m/(2h1) for Eq. (R1') (default `predicted_depth_ratio`); used only where the table has
    depth ratios.
    Returns dict(model = 'deep' | 'shallow' | 'unified' | 'unified-zener' (None if no model was compared at all k points),
    errors = {model: worst |d_m error|}, restitution_errors = {model: worst |e error| or None}, over the k points,
    for the eligible models; missing = {model: labels of the points without its comparison};
    nearest = [dict(label, source, descriptors (Eqs. R1, R1'), ratios {name: value}, distance)], nearest first;
    distance = the largest of the k distances; descriptors = their names; extrapolated (a descriptor beyond the
    table's range by more than ln 1.25) and outside = [dict(name, value, low, high)] (the case's value and the
    table's range, as ratios or Poisson ratios); regime (V0 against V_cr); reason (one sentence with the numbers;
    none quoted where extrapolated); source = the table's description; provenance = the table's code revision).
    """
    k = _check_k(k)
    if table is None:
        table = load_table()
        if table is None:
            return None
    else:
        check_table(table)
    hood = neighbourhood(case, table, k, depth_ratio)
    near, idx, dist, xp, names = hood["near"], hood["index"], hood["distance"], hood["table_descriptors"], hood["names"]
    k = len(near)
    regime = "deep" if hood["case_descriptors"][0] > 0.0 else "shallow"     # V0 > V_cr (Eq. 61), as analytic.model

    errors, restitution, missing = _worst_errors(near)
    model = _best_model(errors, regime)

    value, outside_rows = hood["value"], hood["outside"]
    nearest = [dict(label=p.get("label"), source=p.get("source"), descriptors=xp[i].tolist(),
                    ratios={n: value(xp[i, j], j) for j, n in enumerate(names)}, distance=float(dist[i]))
               for i, p in zip(idx, near)]
    order = REASON_ORDER + tuple(range(len(DESCRIPTOR_NAMES), len(names)))
    where = ", ".join(f"{names[j]} = {_span([value(xp[i, j], j) for i in idx])}" for j in order)
    reason = (_extrapolated_reason(model, outside_rows, k, where) if outside_rows else
              _reason(model, errors, missing, k, where))
    provenance = table.get("provenance") if isinstance(table.get("provenance"), dict) else {}
    return dict(model=model, errors=errors, restitution_errors=restitution, missing=missing, nearest=nearest,
                distance=float(dist[idx[-1]]), descriptors=list(names), extrapolated=bool(outside_rows),
                outside=outside_rows, regime=regime, k=k, reason=reason, source=table.get("description"),
                provenance=provenance.get("code_revision"))

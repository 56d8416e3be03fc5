"""Stored runs as typed records: `StoredImpact` (a dynamic impact) and `StoredIndentation` (a static indentation).

The run store (`coatimpact.runs.store.read_record`, the sweeps' `load_point`) hands a record back as one flat
mapping: its datasets (arrays) and attributes (JSON ones decoded). `load_run(record)` gives it its typed view: the
case as a CoatedPlateCase, the impact's scalars as an ImpactScalars (`coatimpact.analytic.impact_record`), the
histories or load steps as arrays, the provenance apart; `as_dict()` gives the flat mapping back (for a JSON or
HDF5 writer). A sweep's results load through `coatimpact.runs.sweep.SweepOutcome.run(point)`, found by the point's
store key (its case, settings and the solver code), never by its label.

Nothing here imports the FEM stack: a stored run loads where only the analytic model is installed.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.impact_record import ImpactScalars

#: The record's `kind` attribute (the settings class name) of an impact and of an indentation.
IMPACT_KIND, INDENTATION_KIND = "DynamicSettings", "StaticSettings"


def _split(record: Mapping, named: tuple[str, ...]) -> tuple[dict, dict]:
    """(the named attributes present, the provenance: every other attribute) of a flat record; arrays go to
    neither."""
    attrs = {k: v for k, v in record.items() if not isinstance(v, np.ndarray)}
    return ({k: attrs[k] for k in named if k in attrs},
            {k: v for k, v in attrs.items() if k not in named})


#: Attributes every stored run carries besides its results (`coatimpact.runs.sweep.write_point`).
POINT_ATTRS = ("key", "label", "kind", "case", "settings", "discretisation", "complete")


@dataclass(frozen=True, eq=False)
class StoredImpact:
    """One stored impact run. `settings`: the stored settings (`DynamicSettings.as_dict()`); `scalars`: None for an
    incomplete run (a diverged impact's partial history); `history`: the time series by name (t, contact_force,
    sphere_velocity, midplane_displacement_axis, ...: `coatimpact.fem.dynamic.ImpactRun.history`); `provenance`:
    code revision and source hash, date, host, library versions, sweep backend; `discretisation`: the resolved mesh
    and time grid the solver was handed (`coatimpact.meshing.discretisation.ImpactDiscretisation.as_dict()`)."""
    key: str
    label: str
    case: CoatedPlateCase
    settings: dict
    discretisation: dict
    scalars: ImpactScalars | None
    history: dict
    info: dict
    timings: dict
    dofs: int
    complete: bool
    provenance: dict

    RESULT_ATTRS = ("scalars", "info", "timings", "dofs")

    @property
    def t(self) -> np.ndarray:
        """The times of the history [s]."""
        return self.history["t"]

    def as_dict(self) -> dict:
        """The flat record as the store reads it (arrays and attributes)."""
        return {**self.history, "key": self.key, "label": self.label, "kind": IMPACT_KIND, "case": self.case.as_dict(),
                "settings": self.settings, "discretisation": self.discretisation, "complete": self.complete,
                "scalars": self.scalars.as_dict() if self.scalars is not None else {}, "info": self.info,
                "timings": self.timings, "dofs": self.dofs, **self.provenance}


#: The optional arrays of an indentation record (written by newer code: `fem.static.IndentationResult.record`).
INDENTATION_OPTIONAL = ("film_compression_ratio", "newton_residual", "midplane_displacement_axis", "depth_midplane",
                        "gamma_midplane")


@dataclass(frozen=True, eq=False)
class StoredIndentation:
    """One stored static indentation (`coatimpact.fem.static.IndentationResult.record`): per load step the depth
    delta [m], the contact and reaction forces [N], the contact radius [m], gamma = F/F_Conway and the Newton
    iterations; the optional arrays are None where the record has none; gamma_final (sphere minus bottom) and
    gamma_midplane_final (Zener's depth, Eq. 4) at the last step, max_film_strain (None if not recorded)."""
    key: str
    label: str
    case: CoatedPlateCase
    settings: dict
    discretisation: dict
    depth: np.ndarray
    force_contact: np.ndarray
    force_reaction: np.ndarray
    contact_radius: np.ndarray
    gamma: np.ndarray
    newton_iterations: np.ndarray
    film_compression_ratio: np.ndarray | None
    newton_residual: np.ndarray | None
    midplane_displacement_axis: np.ndarray | None
    depth_midplane: np.ndarray | None
    gamma_midplane: np.ndarray | None
    gamma_final: float
    gamma_midplane_final: float | None
    max_film_strain: float | None
    mesh: dict
    timings: dict
    dofs: int
    complete: bool
    provenance: dict

    ARRAYS = ("depth", "force_contact", "force_reaction", "contact_radius", "gamma", "newton_iterations")
    RESULT_ATTRS = ("gamma_final", "gamma_midplane_final", "max_film_strain", "mesh", "timings", "dofs")

    def as_dict(self) -> dict:
        """The flat record as the store reads it (arrays and attributes; what it does not hold is left out)."""
        out = {k: getattr(self, k) for k in self.ARRAYS + INDENTATION_OPTIONAL if getattr(self, k) is not None}
        out.update(key=self.key, label=self.label, kind=INDENTATION_KIND, case=self.case.as_dict(),
                   settings=self.settings, discretisation=self.discretisation, complete=self.complete)
        out.update({k: getattr(self, k) for k in self.RESULT_ATTRS if getattr(self, k) is not None})
        return {**out, **self.provenance}


def _point_fields(record: Mapping) -> dict:
    return dict(key=str(record["key"]), label=str(record.get("label", "")), case=CoatedPlateCase(**record["case"]),
                settings=dict(record["settings"]), discretisation=dict(record.get("discretisation") or {}),
                complete=bool(record.get("complete", True)))


def load_impact(record: Mapping) -> StoredImpact:
    """The typed view of a stored impact record."""
    named, provenance = _split(record, POINT_ATTRS + StoredImpact.RESULT_ATTRS)
    scalars = named.get("scalars") or None
    return StoredImpact(**_point_fields(record), scalars=ImpactScalars(**scalars) if scalars else None,
                        history={k: v for k, v in record.items() if isinstance(v, np.ndarray)},
                        info=dict(named.get("info") or {}), timings=dict(named.get("timings") or {}),
                        dofs=named.get("dofs"), provenance=provenance)


def load_indentation(record: Mapping) -> StoredIndentation:
    """The typed view of a stored indentation record."""
    named, provenance = _split(record, POINT_ATTRS + StoredIndentation.RESULT_ATTRS)
    arrays = {k: record[k] for k in StoredIndentation.ARRAYS}
    optional = {k: record.get(k) for k in INDENTATION_OPTIONAL}
    return StoredIndentation(**_point_fields(record), **arrays, **optional,
                             **{k: named.get(k) for k in StoredIndentation.RESULT_ATTRS}, provenance=provenance)


def load_run(record: Mapping) -> StoredImpact | StoredIndentation:
    """The typed view of a stored run record (as `store.read_record` reads it), by its kind; ValueError for a
    record of another kind."""
    kind = record.get("kind")
    if kind == IMPACT_KIND:
        return load_impact(record)
    if kind == INDENTATION_KIND:
        return load_indentation(record)
    raise ValueError(f"not an impact or indentation record (kind {kind!r})")


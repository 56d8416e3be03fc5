"""The results of the FEM runs, one type per kind: `ImpactRun` (an impact, fem.dynamic.solve_impact) and
`IndentationResult` (a static indentation, fem.static.solve_indentation); the plate's step response has its own,
fem.kernel_run.KernelRun.

Each is a frozen dataclass of plain data: numpy arrays, floats, ints, strings, plain dicts and the frozen
CoatedPlateCase (nothing of dolfinx), what a solver returns, what a sweep worker sends back to its parent, what the
run store keeps and what a stored run loads back into. Units: SI throughout. A run carries its inputs (the case,
the settings as `settings.as_dict()`, the resolved sizes the solver was handed as `discretisation.as_dict()`,
meshing.discretisation); a sweep that stores it adds its store key, its label and the provenance
(coatimpact.runs.sweep.write_point, `dataclasses.replace`): a solver leaves those empty.

- `to_record()`: the flat mapping the run store writes (coatimpact.runs.store.write_record: the numpy arrays are
  its datasets, the rest its attributes, dicts as JSON), the same record as before these types existed;
- `from_record(record)`: a record as coatimpact.runs.store.read_record returns it (datasets and attributes, JSON
  ones decoded) back into the type; every attribute the type does not name is its `provenance`.
`load_run(record)` picks the type by the record's `kind` attribute (the settings' class name).

Nothing here imports the FEM stack (fem/__init__.py loads the PETSc wheel only where it is installed): a stored run
loads where only the analytic model is installed.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields

import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.impact_record import ImpactScalars

#: The record's `kind` attribute (the settings class name) of an impact and of an indentation.
IMPACT_KIND, INDENTATION_KIND = "DynamicSettings", "StaticSettings"
#: Attributes every stored run carries besides its results (coatimpact.runs.sweep.write_point).
POINT_ATTRS = ("key", "label", "kind", "case", "settings", "discretisation", "complete")


@dataclass(frozen=True)
class RunScalars(ImpactScalars, Mapping):
    """The scalars of one impact (analytic.impact_record.ImpactScalars, defined in fem.impact_scalars; SI units),
    read by attribute (`s.restitution`) or by name (`s["restitution"]`, `keys()`, `get`, `items()`: a read-only
    mapping of its fields); `as_dict()` is what the run store writes."""

    @classmethod
    def of(cls, scalars: ImpactScalars | Mapping | None) -> RunScalars | None:
        """The scalars of an ImpactScalars or a mapping of its fields; None for None or an empty mapping (the
        stored scalars of an incomplete run)."""
        if scalars is None or (not isinstance(scalars, ImpactScalars) and not scalars):
            return None
        return cls(**(scalars.as_dict() if isinstance(scalars, ImpactScalars) else dict(scalars)))

    def __getitem__(self, name: str):
        if name not in self._names():
            raise KeyError(name)
        return getattr(self, name)

    def __iter__(self):
        return iter(self._names())

    def __len__(self) -> int:
        return len(self._names())

    def _names(self) -> tuple[str, ...]:
        return tuple(f.name for f in fields(self))


def _split(record: Mapping, named: tuple[str, ...]) -> tuple[dict, dict]:
    """(the named attributes present, the provenance: every other attribute) of a flat record; arrays go to
    neither."""
    attrs = {k: v for k, v in record.items() if not isinstance(v, np.ndarray)}
    return ({k: attrs[k] for k in named if k in attrs},
            {k: v for k, v in attrs.items() if k not in named})


def _check_kind(record: Mapping, kind: str) -> None:
    found = record.get("kind", kind)
    if found != kind:
        raise ValueError(f"not a {kind} record (kind {found!r})")


def _point_fields(record: Mapping) -> dict:
    """The inputs and the store fields of a flat record, as the result types name them."""
    return dict(key=str(record.get("key", "")), label=str(record.get("label", "")),
                case=CoatedPlateCase(**record["case"]), settings=dict(record["settings"]),
                discretisation=dict(record.get("discretisation") or {}), complete=bool(record.get("complete", True)))


def _point_attrs(run, kind: str) -> dict:
    """The attributes of a run's inputs in a record (coatimpact.runs.sweep.write_point's order)."""
    return dict(key=run.key, label=run.label, kind=kind, case=run.case.as_dict(), settings=run.settings,
                discretisation=run.discretisation)


@dataclass(frozen=True, eq=False)
class ImpactRun:
    """One impact run (fem.dynamic.solve_impact), complete or the partial history of a diverged one.

    case: the CoatedPlateCase; settings: its fem.dynamic.DynamicSettings as a dict; discretisation: the mesh, outer
    radius [m], time step [s], contact duration [s] and theory scales it ran with
    (meshing.discretisation.ImpactDiscretisation.as_dict()).
    history: the time series by name, one value per step (fem.dynamic.HISTORY_KEYS): t [s], sphere_displacement [m]
    and sphere_velocity [m/s] (downward positive), contact_force [N], contact_radius [m], the axis probes
    top_/interface_/midplane_displacement_axis [m] (u_z, negative downward), midplane_displacement_probes [m] (one
    column per probe radius), energy_sphere, energy_kinetic_solid, energy_strain, energy_penalty [J],
    max_penetration [m] (the force-carrying top nodes' largest: the force is > 0 iff it is), newton_iterations
    (updates) and newton_residual (||R|| of the accepted state [N]).
    scalars: the impact's scalars (RunScalars: d_m [m], F_m [N], t_t [s], e, I_t [N s], ... of fem.impact_scalars),
    None for an incomplete run.
    info: how it ran: mesh (cells, sizes), outer_radius [m], dt [s], the HHT beta and gamma_newmark,
    penalty_stiffness [N/m^3], theory (the model's scales), solver, newton_residual_reference (m_s V0/dt [N]) and
    newton_residual_tolerance [N], contact_radius_predicted [m], contact_cells (elements across it), timings (mesh,
    factor, total [s]), dofs, contact_dofs, factorisations.
    complete: False for a diverged run's partial history. key, label: the store key and label of its sweep point
    ("" until stored); provenance: code revision and source hash, date, host, library versions, sweep backend, MPI
    worker ({} until stored)."""
    case: CoatedPlateCase
    settings: dict
    discretisation: dict
    history: dict
    scalars: RunScalars | None
    info: dict
    complete: bool = True
    key: str = ""
    label: str = ""
    provenance: dict = field(default_factory=dict)

    @property
    def t(self) -> np.ndarray:
        """The times of the history [s]."""
        return self.history["t"]

    @property
    def dofs(self) -> int | None:
        """The number of degrees of freedom of the solid (info["dofs"])."""
        return self.info.get("dofs")

    @property
    def timings(self) -> dict:
        """Wall times [s]: mesh, factor (factorisations), total (info["timings"])."""
        return self.info.get("timings") or {}

    def to_record(self) -> dict:
        """The flat record the run store writes: the histories (datasets), the inputs, the scalars ({} for an
        incomplete run), info, and its dofs and timings again as attributes of their own, complete, provenance."""
        copies = {k: self.info[k] for k in ("dofs", "timings") if k in self.info}
        return {**self.history, **_point_attrs(self, IMPACT_KIND),
                "scalars": self.scalars.as_dict() if self.scalars is not None else {}, "info": self.info, **copies,
                "complete": self.complete, **self.provenance}

    @classmethod
    def from_record(cls, record: Mapping) -> ImpactRun:
        """The run of a stored impact record (ValueError for a record of another kind)."""
        _check_kind(record, IMPACT_KIND)
        named, provenance = _split(record, POINT_ATTRS + ("scalars", "info", "dofs", "timings"))
        return cls(**_point_fields(record), history={k: v for k, v in record.items() if isinstance(v, np.ndarray)},
                   scalars=RunScalars.of(named.get("scalars")), info=dict(named.get("info") or {}),
                   provenance=provenance)


#: The arrays every indentation record holds, and those that records written by older code may lack.
INDENTATION_ARRAYS = ("depth", "force_contact", "force_reaction", "contact_radius", "gamma", "newton_iterations")
INDENTATION_OPTIONAL = ("film_compression_ratio", "newton_residual", "midplane_displacement_axis", "depth_midplane",
                        "gamma_midplane")
#: The scalars an indentation record holds besides its arrays: its own, then those derived from the arrays.
INDENTATION_ATTRS = ("mesh", "timings", "dofs")
INDENTATION_DERIVED = ("gamma_final", "max_film_strain", "gamma_midplane_final")


@dataclass(frozen=True, eq=False)
class IndentationResult:
    """One static indentation (fem.static.solve_indentation): the sphere pressed to depth delta in load steps.

    case: the CoatedPlateCase (no velocity); settings: its fem.static.StaticSettings as a dict; discretisation: the
    mesh and outer radius [m] it ran with (meshing.discretisation.StaticDiscretisation.as_dict()).
    Per accepted load step: depth (delta, the sphere displacement against the fixed plate bottom [m]),
    force_contact (the contact integral [N]), force_reaction (the bottom reaction [N]), contact_radius [m],
    gamma = F / F_Conway(delta) (Eq. 2 over Eq. 1) and newton_iterations; where recorded (None in records of older
    code): film_compression_ratio ((u_z(interface) - u_z(top)) / 2h1 at r = 0), newton_residual (||R|| of the
    accepted state [N]), midplane_displacement_axis (u_z of the plate midplane at r = 0 [m], <= 0 downward),
    depth_midplane (Zener's depth, Eq. 4: delta plus that deflection [m]) and gamma_midplane (F over Conway's force
    at that depth).
    mesh_info: the mesh (cells, sizes), penalty_stiffness [N/m^3], solver, contact, contact_dofs, factorisations;
    timings: wall times [s] (mesh, solve, total); dofs: degrees of freedom (all ranks).
    complete, key, label, provenance: as for ImpactRun (an indentation that fails stores nothing)."""
    case: CoatedPlateCase
    settings: dict
    discretisation: dict
    depth: np.ndarray
    force_contact: np.ndarray
    force_reaction: np.ndarray
    contact_radius: np.ndarray
    gamma: np.ndarray
    newton_iterations: np.ndarray
    mesh_info: dict
    timings: dict
    dofs: int | None
    film_compression_ratio: np.ndarray | None = None
    newton_residual: np.ndarray | None = None
    midplane_displacement_axis: np.ndarray | None = None
    depth_midplane: np.ndarray | None = None
    gamma_midplane: np.ndarray | None = None
    complete: bool = True
    key: str = ""
    label: str = ""
    provenance: dict = field(default_factory=dict)

    @property
    def gamma_final(self) -> float:
        """gamma at the last load step."""
        return float(self.gamma[-1])

    @property
    def gamma_midplane_final(self) -> float | None:
        """gamma_midplane at the last load step (None if not recorded)."""
        return None if self.gamma_midplane is None else float(self.gamma_midplane[-1])

    @property
    def max_film_strain(self) -> float | None:
        """The largest film compression at the axis over the steps, a fraction of 2h1 (None if not recorded)."""
        return None if self.film_compression_ratio is None else float(np.max(self.film_compression_ratio))

    def to_record(self) -> dict:
        """The flat record the run store writes: the arrays present (datasets), the inputs, mesh, timings, dofs,
        gamma_final and, where their arrays are recorded, max_film_strain and gamma_midplane_final; complete,
        provenance."""
        arrays = {k: getattr(self, k) for k in INDENTATION_ARRAYS + INDENTATION_OPTIONAL if getattr(self, k) is not None}
        derived = {k: getattr(self, k) for k in INDENTATION_DERIVED if getattr(self, k) is not None}
        dofs = {} if self.dofs is None else {"dofs": self.dofs}      # None: a record that had none
        return {**arrays, **_point_attrs(self, INDENTATION_KIND), "mesh": self.mesh_info, "timings": self.timings,
                **dofs, **derived, "complete": self.complete, **self.provenance}

    @classmethod
    def from_record(cls, record: Mapping) -> IndentationResult:
        """The result of a stored indentation record (ValueError for a record of another kind)."""
        _check_kind(record, INDENTATION_KIND)
        named, provenance = _split(record, POINT_ATTRS + INDENTATION_ATTRS + INDENTATION_DERIVED)
        return cls(**_point_fields(record), **{k: record[k] for k in INDENTATION_ARRAYS},
                   **{k: record.get(k) for k in INDENTATION_OPTIONAL}, mesh_info=dict(named.get("mesh") or {}),
                   timings=dict(named.get("timings") or {}), dofs=named.get("dofs"), provenance=provenance)


def load_run(record: Mapping) -> ImpactRun | IndentationResult:
    """The run of a stored record (as coatimpact.runs.store.read_record reads it), by its kind; ValueError for a
    record of another kind."""
    kind = record.get("kind")
    if kind == IMPACT_KIND:
        return ImpactRun.from_record(record)
    if kind == INDENTATION_KIND:
        return IndentationResult.from_record(record)
    raise ValueError(f"not an impact or indentation record (kind {kind!r})")

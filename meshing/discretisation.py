"""The resolved discretisation of one FEM run: the sizes a solver is handed, and the limits it checks them against.

`meshing.sizing` resolves the sizes of a run from the case, its settings and the theory's predicted contact
(`impact_discretisation`, `static_discretisation`), once, when the run is built; the solvers (fem.dynamic,
fem.static) take the result as it is and size nothing themselves. A stored run's key holds these numbers
(`coatimpact.runs.sweep.SweepPoint.key`), so the theory that chose them is not part of the solver code the key
hashes (`coatimpact.runs.provenance.source_hash`): an edit to the reduced models leaves every stored run valid,
while a change of the sizes they predict changes the key through the numbers themselves.

The constants below are the defaults and limits of the settings' sizing inputs (fem.dynamic.DynamicSettings,
fem.static.StaticSettings): they are read by the solvers' settings, so they live here, in the solver's code.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .coated_plate import MeshSettings

#: Fine-zone radius / the predicted contact radius (fem.dynamic.DynamicSettings.contact_zone_factor).
ZONE_FACTOR = 1.6
#: Outer radius / r_R (Eq. 38) of the predicted t_t (fem.dynamic.DynamicSettings.radius_safety).
RADIUS_SAFETY = 2.0
#: A time step longer than t_t/MIN_STEPS_PER_CONTACT is refused (`meshing.sizing.impact_time_step`).
MIN_STEPS_PER_CONTACT = 20
#: Static indentation: fine-zone radius / a_max, a_max = sqrt(2 R delta_max) (fem.static.StaticSettings's default).
STATIC_ZONE_FACTOR = 1.5


def _positive(owner: str, **values) -> None:
    for name, v in values.items():
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{owner}.{name} must be finite and > 0, got {v!r}")


@dataclass(frozen=True)
class StaticDiscretisation:
    """The mesh of a static indentation: element sizes and grading (`mesh`) and the outer radius [m]."""
    mesh: MeshSettings
    outer_radius: float

    def __post_init__(self):
        _positive("StaticDiscretisation", outer_radius=self.outer_radius)

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> StaticDiscretisation:
        return cls(MeshSettings(**d["mesh"]), float(d["outer_radius"]))


@dataclass(frozen=True)
class ImpactDiscretisation:
    """The mesh and time grid of an impact run.

    mesh: element sizes and grading (its contact_radius is the fine zone's radius); outer_radius [m]; time_step
    dt [s]; contact_duration: the contact duration t_t [s] the run's end criteria scale with (it stops
    DynamicSettings.tail_factor * t_t after separation and gives up at max_time_factor * t_t); scales: the theory's
    predictions the sizes were taken from (name -> value: lam, T, tt, dm, r_R, a_m, regime), recorded with the run
    and part of its key (a dict is stored as its sorted items)."""
    mesh: MeshSettings
    outer_radius: float
    time_step: float
    contact_duration: float
    scales: tuple

    def __post_init__(self):
        _positive("ImpactDiscretisation", outer_radius=self.outer_radius, time_step=self.time_step,
                  contact_duration=self.contact_duration)
        if isinstance(self.scales, dict):
            object.__setattr__(self, "scales", tuple(sorted(self.scales.items())))

    @property
    def theory(self) -> dict:
        """The theory's predictions as a dict (`scales`)."""
        return dict(self.scales)

    def as_dict(self) -> dict:
        return dict(mesh=self.mesh.as_dict(), outer_radius=self.outer_radius, time_step=self.time_step,
                    contact_duration=self.contact_duration, scales=self.theory)

    @classmethod
    def from_dict(cls, d: dict) -> ImpactDiscretisation:
        return cls(MeshSettings(**d["mesh"]), float(d["outer_radius"]), float(d["time_step"]),
                   float(d["contact_duration"]), dict(d["scales"]))

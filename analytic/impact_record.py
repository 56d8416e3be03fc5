"""The scalars of one impact as a plain record (SI units): `ImpactScalars`.

The dynamic FEM reads them from its time histories (`coatimpact.fem.impact_scalars.impact_scalars`, whose module
docstring defines each one), the run store keeps them (`as_dict()`) and a stored run loads back into them
(`coatimpact.fem.results.ImpactRun.from_record`, as `RunScalars`). The record lives here, beneath the solvers, so
that the reduced models share it without importing the FEM.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class ImpactScalars:
    """The scalars of `coatimpact.fem.impact_scalars.impact_scalars` (SI units); `as_dict()` is what the run store
    writes."""
    max_depth_plate: float
    time_max_depth_plate: float
    max_film_compression: float
    time_max_film_compression: float
    max_depth_from_force: float
    time_max_depth_from_force: float
    contact_duration: float
    contact_duration_force: float
    time_separation_force: float
    max_force: float
    time_max_force: float
    total_impulse: float
    total_impulse_run: float
    restitution: float
    restitution_end: float
    recontact: bool
    time_recontact: float | None
    max_force_recontact: float
    energy_drift: float
    max_contact_radius: float
    max_film_strain: float

    def as_dict(self) -> dict:
        return asdict(self)

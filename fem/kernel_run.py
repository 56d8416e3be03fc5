"""The result of one run of the plate's step response (fem.plate_kernel.plate_step_response): `KernelRun`.

A frozen dataclass of plain data (numpy arrays, floats, plain dicts), apart from fem.results so that the plate
kernel's run key (coatimpact.runs.provenance.PLATE_KERNEL_ROOTS) and the impact's (SOLVER_ROOTS) stay independent.
`to_record()` is the JSON record calibration.plate_kernel stores per run (<out>/runs/<key>.json), the same as
before this type had it, and `from_record(record)` reads one back.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class KernelRun:
    """One run of the bare plate (thickness 2h2, modulus E, density rho) under a parabolic load step of total force
    F and radius a on its top surface. radius_ratio: a/2h2 [-]; poisson_ratio: the plate's nu [-]; settings: its
    fem.plate_kernel.KernelSettings as a dict (elements across the thickness, the load radius and the far field,
    time steps per unit tau, tau_max, the outer radius in thicknesses); tau: the step times t c / 2h2 [-] (c =
    sqrt(E/rho)); top, middle: the axis displacement of the top surface and of the midplane, w E 2h2 / F [-] (positive
    downward), one per step; info: dofs, steps, contact_size and far_size [m], outer_radius [m], wall_time [s]."""
    radius_ratio: float
    poisson_ratio: float
    settings: dict
    tau: np.ndarray
    top: np.ndarray
    middle: np.ndarray
    info: dict

    def to_record(self) -> dict:
        """The JSON record of the run (the arrays as lists)."""
        return dict(radius_ratio=self.radius_ratio, poisson_ratio=self.poisson_ratio, settings=self.settings,
                    tau=self.tau.tolist(), top=self.top.tolist(), middle=self.middle.tolist(), info=self.info)

    @classmethod
    def from_record(cls, record: Mapping) -> KernelRun:
        """The run of a JSON record (`to_record`, or json.loads of a stored one)."""
        return cls(record["radius_ratio"], record["poisson_ratio"], dict(record["settings"]),
                   *(np.asarray(record[k], dtype=float) for k in ("tau", "top", "middle")), dict(record["info"]))

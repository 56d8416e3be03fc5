"""What an experiment design takes (analytic.design): the lab's instruments (`Instrument`: a measured quantity and
its standard uncertainty), the prior box of the film (`Prior`: 2h1 and E1 ranges, sampled on a log grid) and the
search's options (`DesignOptions`: impacts, candidate velocities, confidence, forward model, model error).

Pure numpy; imports nothing from fem/ or verification/.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from .errors import range_text
from .forward import FORWARD_MODELS, QUANTITIES, SYMBOLS, UNITS, UNKNOWNS


def _positive(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0


@dataclass(frozen=True)
class Instrument:
    """One measured quantity (one of analytic.forward.QUANTITIES) and its standard uncertainty `sd` (> 0): relative
    to the value (`relative`) or absolute in SI units."""
    quantity: str
    sd: float
    relative: bool = True

    def __post_init__(self):
        if self.quantity not in QUANTITIES:
            raise ValueError(f"instrument quantity must be one of {', '.join(QUANTITIES)}, got {self.quantity!r}")
        if not _positive(self.sd):
            raise ValueError(f"sd of the {self.quantity} instrument must be a finite number > 0, got {self.sd!r}")
        if not isinstance(self.relative, bool):
            raise ValueError(f"relative of the {self.quantity} instrument must be True or False, got "
                             f"{self.relative!r}")

    def sd_at(self, value: float) -> float:
        """The standard uncertainty of a measured `value` (SI units)."""
        return self.sd * abs(value) if self.relative else self.sd

    def text(self) -> str:
        """'t_t 1 %' or 'e 0.01'."""
        unit = UNITS[self.quantity]
        return (f"{SYMBOLS[self.quantity]} {100 * self.sd:.3g} %" if self.relative else
                f"{SYMBOLS[self.quantity]} {self.sd:.3g}" + (f" {unit}" if unit else ""))


#: The instruments of a drop test: t_t by electrical contact or a force sensor (1 %), e from the rebound velocity
#: (0.01 absolute), F_m by the force sensor (2 %).
DEFAULT_INSTRUMENTS = (Instrument("contact_duration", 0.01, True), Instrument("restitution", 0.01, False),
                       Instrument("max_force", 0.02, True))


def check_instruments(instruments) -> tuple:
    """The instruments as a tuple of Instrument, one per quantity, at least one (a ValueError names them)."""
    instruments = tuple(instruments)
    if not instruments or not all(isinstance(i, Instrument) for i in instruments):
        raise ValueError(f"instruments must be one or more Instrument objects, got {instruments!r}")
    names = [i.quantity for i in instruments]
    twice = sorted({q for q in names if names.count(q) > 1})
    if twice:
        raise ValueError(f"instruments: one per quantity, got {', '.join(twice)} more than once")
    return instruments


@dataclass(frozen=True)
class Prior:
    """The film's prior range: (lo, hi) of 2h1 [m] and of E1 [Pa]; `samples` per axis of the log grid over the box
    the design is judged on (1: its centre alone; 3: its corners, edge midpoints and centre)."""
    film_thickness: tuple
    film_youngs_modulus: tuple
    samples: int = 3

    def __post_init__(self):
        for name in UNKNOWNS:
            r = getattr(self, name)
            if not (isinstance(r, (tuple, list)) and len(r) == 2 and all(_positive(v) for v in r)):
                raise ValueError(f"prior {name} must be (lo, hi), two finite numbers > 0 [{UNITS[name]}], got {r!r}")
            if not r[0] < r[1]:
                raise ValueError(f"prior {name}: lo must be < hi [{UNITS[name]}], got ({r[0]!r}, {r[1]!r})")
            object.__setattr__(self, name, (float(r[0]), float(r[1])))
        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or self.samples < 1:
            raise ValueError(f"prior samples must be an integer >= 1 (per axis), got {self.samples!r}")

    def centre(self) -> dict:
        """The box's geometric centre {unknown: value}."""
        return {u: math.sqrt(getattr(self, u)[0] * getattr(self, u)[1]) for u in UNKNOWNS}

    def points(self) -> tuple:
        """The prior samples {unknown: value}: the log grid (samples per axis; 1: the centre), and the centre."""
        axes = [np.geomspace(*getattr(self, u), self.samples) if self.samples > 1 else [self.centre()[u]]
                for u in UNKNOWNS]
        grid = [dict(zip(UNKNOWNS, map(float, p))) for p in itertools.product(*axes)]
        centre = self.centre()
        if not any(all(math.isclose(p[u], centre[u], rel_tol=1e-12) for u in UNKNOWNS) for p in grid):
            grid.append(centre)
        return tuple(grid)

    def text(self) -> str:
        return (f"2h1 in {range_text(self.film_thickness)} m, E1 in {range_text(self.film_youngs_modulus)} Pa "
                f"({len(self.points())} samples)")


@dataclass(frozen=True)
class DesignOptions:
    """How the design is searched: the numbers of `impacts` to design (each >= 2); the candidate `velocities` [m/s]
    (None: `velocity_count` log-spaced over `velocity_span` x V_cr of Eq. 61 at the prior's centre, Eq. D1); the
    forward `model` (analytic.forward.FORWARD_MODELS) and the unified law's `film_model`; `model_error`: the forward
    model's own error in the row variance (Eq. D3), from `error_table` (None: analytic.model_error's) without the
    points labelled in `exclude`, with the FEM's code-to-code spread in quadrature where `fem_spread` (Eq. M3); the
    `confidence` of the expected interval (Eq. D6)."""
    impacts: tuple = (2, 3, 4)
    velocities: tuple | None = None
    velocity_count: int = 13
    velocity_span: tuple = (1 / 20, 20)
    model: str = "unified"
    film_model: str | None = None
    model_error: bool = True
    error_table: dict | None = None
    exclude: tuple = ()
    confidence: float = 0.95
    fem_spread: bool = True

    def __post_init__(self):
        impacts = tuple(self.impacts) if isinstance(self.impacts, (tuple, list)) else ()
        if not impacts or not all(isinstance(n, int) and not isinstance(n, bool) and n >= 2 for n in impacts):
            raise ValueError(f"impacts must be one or more integers >= 2 (two unknowns need two impacts to be told "
                             f"apart), got {self.impacts!r}")
        object.__setattr__(self, "impacts", tuple(sorted(set(impacts))))
        if self.velocities is not None:
            v = tuple(self.velocities)
            if not v or not all(_positive(x) for x in v) or len(set(v)) != len(v):
                raise ValueError(f"velocities must be distinct finite numbers > 0 [m/s], got {self.velocities!r}")
            object.__setattr__(self, "velocities", tuple(sorted(float(x) for x in v)))
        if isinstance(self.velocity_count, bool) or not isinstance(self.velocity_count, int) or self.velocity_count < 2:
            raise ValueError(f"velocity_count must be an integer >= 2, got {self.velocity_count!r}")
        span = tuple(self.velocity_span)
        if len(span) != 2 or not all(_positive(x) for x in span) or not span[0] < span[1]:
            raise ValueError(f"velocity_span must be (lo, hi), 0 < lo < hi (multiples of V_cr), got "
                             f"{self.velocity_span!r}")
        if self.model not in FORWARD_MODELS:
            raise ValueError(f"model must be one of {', '.join(FORWARD_MODELS)}, got {self.model!r}")
        if not (isinstance(self.confidence, float) and 0.0 < self.confidence < 1.0):
            raise ValueError(f"confidence must lie in the open interval (0, 1), got {self.confidence!r}")


__all__ = ["Instrument", "DEFAULT_INSTRUMENTS", "Prior", "DesignOptions", "check_instruments"]

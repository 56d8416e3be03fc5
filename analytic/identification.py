"""What an identification takes and gives: a `Measurement` of an impact quantity, the `Identification` of the film
(estimates, intervals of Eq. I2, the covariance and the diagnostics), its `MonteCarlo` check, and the `Undecidable`
refusal where the data cannot decide (analytic.identify).

Pure numpy/scipy; imports nothing from fem/.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import norm

from .errors import number_text
from .forward import QUANTITIES
from .jsonable import jsonable


class Undecidable(ValueError):
    """The data cannot decide the unknown: `quantity` (the unknown or the measured quantity at fault), `reason` and
    the `numbers` behind it."""

    def __init__(self, quantity: str, reason: str, numbers: dict | None = None):
        self.quantity, self.reason, self.numbers = quantity, reason, dict(numbers or {})
        text = f"{quantity}: {reason}"
        if self.numbers:
            text += " (" + ", ".join(f"{k} = {_text(v)}" for k, v in self.numbers.items()) + ")"
        super().__init__(text)

    def as_dict(self) -> dict:
        return dict(type="Undecidable", quantity=self.quantity, reason=self.reason, numbers=jsonable(self.numbers),
                    message=str(self))


def _text(v) -> str:
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_text(x) for x in v) + "]"
    return number_text(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


@dataclass(frozen=True)
class Measurement:
    """One measured impact quantity: `quantity` (one of QUANTITIES), its `value` in SI units, its standard
    uncertainty `standard_uncertainty` (same units, > 0) and the `impact_velocity` V0 [m/s] of its impact (None: the
    case's). Several impacts of one sphere on one plate are measurements at several velocities; a repeated
    (quantity, velocity) is a repeated measurement of that impact."""
    quantity: str
    value: float
    standard_uncertainty: float
    impact_velocity: float | None = None

    def __post_init__(self):
        if self.quantity not in QUANTITIES:
            raise ValueError(f"quantity must be one of {', '.join(QUANTITIES)}, got {self.quantity!r}")
        names = ("value", "standard_uncertainty") + (("impact_velocity",) if self.impact_velocity is not None else ())
        for name in names:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} of the {self.quantity} measurement must be a finite number > 0, got {v!r}")
        if self.quantity == "restitution" and self.value > 1.0:
            raise ValueError(f"value of the restitution measurement must lie in (0, 1], got {self.value!r}")


@dataclass(frozen=True)
class MonteCarlo:
    """The Monte Carlo check of the linearised interval: `samples` sets of measurements drawn from
    N(measured, C) (Eq. I3; numpy default_rng(seed)), each re-identified from the estimate; `estimates` (ok samples x
    unknowns, SI), the linearised sigma of ln(theta) of each (`log_sd`), the percentile `intervals` and the
    number of re-identifications that `failed` (no convergence or a forward solve that failed)."""
    samples: int
    seed: int
    estimates: np.ndarray
    log_sd: np.ndarray
    intervals: dict
    failed: int

    def coverage(self, truth: dict, confidence: float) -> dict:
        """Per unknown, the fraction of the samples whose linearised interval holds truth[unknown] (when the
        measurements were drawn around the truth's forward values: the interval's coverage)."""
        z = norm.ppf(0.5 + 0.5 * confidence)
        out = {}
        for j, name in enumerate(self.intervals):
            d = np.abs(np.log(self.estimates[:, j]) - math.log(truth[name]))
            out[name] = float(np.mean(d <= z * self.log_sd[:, j]))
        return out


@dataclass(frozen=True)
class Identification:
    """The film identified from measured impact quantities (`identify`).

    estimates, intervals: unknown -> value [SI], (lo, hi) at `confidence`; covariance: of theta (SI, linearised:
    diag(theta) C_x diag(theta)), log_covariance: C_x of ln(theta) (Eq. I2); jacobian: d q_i / d ln(theta_j)
    (SI units of q_i); sensitivities: d ln q_i / d ln(theta_j); rows in the order of `quantities` (each at its impact
    velocity, `velocities`; `labels` name them), columns in the order of `unknowns`; forward: the four quantities at
    the estimate at the first velocity, forward_by_velocity: at each; residuals: label -> the whitened residual
    (with a diagonal covariance (model - measured)/sd); chi_square, degrees_of_freedom (measurements - unknowns),
    condition_number of `sensitivities`, at_bound: the unknowns on a bound of the valid range, bounds: unknown ->
    (lo, hi); model_error: the text of the model's error at each velocity (Eq. I3; empty without it), model_share:
    unknown -> the share of its variance from the model's error; solves: forward solves used; method: how;
    warnings: where the forward model is extrapolated (validity_warnings); monte_carlo: the check, if asked for.
    """
    model: str
    unknowns: tuple
    quantities: tuple
    velocities: tuple
    labels: tuple
    estimates: dict
    intervals: dict
    confidence: float
    covariance: np.ndarray
    log_covariance: np.ndarray
    jacobian: np.ndarray
    sensitivities: np.ndarray
    forward: dict
    forward_by_velocity: dict
    residuals: dict
    chi_square: float
    degrees_of_freedom: int
    condition_number: float
    at_bound: tuple
    bounds: dict
    model_error: tuple
    model_share: dict
    solves: int
    method: str
    warnings: tuple = ()
    monte_carlo: MonteCarlo | None = field(default=None)

    def relative_half_width(self, unknown: str) -> float:
        lo, hi = self.intervals[unknown]
        return 0.5 * (hi - lo) / self.estimates[unknown]

    def as_dict(self) -> dict:
        keys = ("model", "unknowns", "quantities", "velocities", "labels", "estimates", "intervals", "confidence",
                "covariance", "log_covariance", "jacobian", "sensitivities", "forward", "residuals", "chi_square",
                "degrees_of_freedom", "condition_number", "at_bound", "bounds", "model_error", "model_share",
                "solves", "method", "warnings")
        out = {k: getattr(self, k) for k in keys}
        out["forward_by_velocity"] = [dict(impact_velocity=v, **q) for v, q in self.forward_by_velocity.items()]
        if self.monte_carlo is not None:
            mc = self.monte_carlo
            out["monte_carlo"] = dict(samples=mc.samples, seed=mc.seed, failed=mc.failed, intervals=mc.intervals)
        return jsonable(out)


__all__ = ["Measurement", "Identification", "MonteCarlo", "Undecidable"]

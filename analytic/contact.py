"""Contact laws of a rigid sphere on a coated plate (paper Section 2.1, Appendix A2).

Hertz (shallow) F = k_H delta^(3/2), k_H = 4 E1' R^(1/2) / 3            (after Eq. 10)
Conway (deep)   F_c = pi E1' R delta^2 / (2h1)                            (Eq. 1, docs/ERRATA.md)
Corrected       F = gamma pi E1' R delta^2 / (2h1), gamma = gamma1 gamma2 (Eqs. 2, 3)
"""
from __future__ import annotations

import json
import math
import os
import warnings
from pathlib import Path

import numpy as np

from .case import CoatedPlateCase, check_poisson
from .errors import ValidityWarning

#: G1..G6 of Eq. (63) as printed in Appendix A2.
PAPER_G = (5.9798, -283.54876, -4.60697, 283.17337, -0.41051, -0.00146)
#: The coefficients of determination the paper gives for its fits (App. A2): Eq. 63 (gamma1) and Eq. 64 (gamma2).
PAPER_GAMMA1_COD, PAPER_GAMMA2_COD = 0.9965, 0.9999

#: Fitted range of Eq. (63) (Appendix A1): E2/E1 in [6, 100], R/(2h1) in [2, 100].
MODULUS_RATIO_RANGE = (6.0, 100.0)
RADIUS_RATIO_RANGE = (2.0, 100.0)
#: Calibrated Poisson's ratio ranges of gamma2 (Eq. 64) when the coefficient file does not state them.
DEFAULT_NU1_RANGE = (0.0, 0.49)
DEFAULT_NU2_RANGE = (0.1, 0.45)
#: The Poisson's ratio that defines gamma2 = 1 (Appendix A2).
REFERENCE_POISSON = 0.21

#: The committed output of `make calibrate-gamma --promote`, shipped as package data (read for gamma2).
DEFAULT_COEFFICIENTS = Path(__file__).resolve().parent / "data" / "gamma_coefficients.json"


def hertz_stiffness(case: CoatedPlateCase) -> float:
    """k_H = 4 E1' R^(1/2) / 3 [N/m^(3/2)] (text after Eq. 10)."""
    return 4.0 / 3.0 * case.film_effective_modulus * math.sqrt(case.sphere_radius)


def hertz_force(case: CoatedPlateCase, depth):
    """F = k_H delta^(3/2) (Eq. 10's contact law); depth in m, force in N."""
    d = np.maximum(np.asarray(depth, dtype=float), 0.0)
    return hertz_stiffness(case) * d**1.5


def conway_force(case: CoatedPlateCase, depth):
    """F_c = pi E1' R delta^2 / (2h1), Conway's thin-film law (Eq. 1, as read in docs/ERRATA.md)."""
    d = np.maximum(np.asarray(depth, dtype=float), 0.0)
    return math.pi * case.film_effective_modulus * case.sphere_radius * d**2 / case.film_thickness


def deep_stiffness(case: CoatedPlateCase, gamma: float | None = None) -> float:
    """k = gamma pi E1' R / (2h1) [N/m^2] (Eqs. 2 and 11)."""
    g = contact_gamma(case) if gamma is None else gamma
    return g * math.pi * case.film_effective_modulus * case.sphere_radius / case.film_thickness


def corrected_force(case: CoatedPlateCase, depth, gamma: float | None = None):
    """F = gamma pi E1' R delta^2 / (2h1) (Eq. 2)."""
    d = np.maximum(np.asarray(depth, dtype=float), 0.0)
    return deep_stiffness(case, gamma) * d**2


def gamma1_formula(modulus_ratio, radius_ratio, coefficients=PAPER_G):
    """Eq. (63) with no clipping: G1 + G2 x^G5 + G3 y^G6 + G4 x^G5 y^G6, x = E2/E1, y = R/(2h1)."""
    G1, G2, G3, G4, G5, G6 = coefficients
    x = np.asarray(modulus_ratio, dtype=float)
    y = np.asarray(radius_ratio, dtype=float)
    return G1 + G2 * x**G5 + G3 * y**G6 + G4 * x**G5 * y**G6


def gamma1_wellposed(modulus_ratio, radius_ratio, coefficients):
    """A well-posed form of Eq. (63): gamma1 = A + B x^p + (C + D x^p) ln y, x = E2/E1, y = R/(2h1).

    Eq. (63) with G6 -> 0 is, to first order in G6 ln y, exactly this form (A = G1 + G3, B = G2 + G4,
    C = G3 G6, D = G4 G6, p = G5): the same surfaces, but with O(1) coefficients instead of terms of
    several thousand that cancel to about 1. `coefficients` = (A, B, C, D, p).
    """
    A, B, C, D, p = coefficients
    x = np.asarray(modulus_ratio, dtype=float)
    ly = np.log(np.asarray(radius_ratio, dtype=float))
    xp = x**p
    return A + B * xp + (C + D * xp) * ly


def gamma1(modulus_ratio, radius_ratio, coefficients=PAPER_G, warn=True):
    """gamma1(E2/E1, R/(2h1)), Eq. (63) with the clipping rules of Appendix A2.

    - both ratios > 100: gamma1 = 1;
    - one ratio > 100: that ratio is taken as 100.
    Below the fitted range (E2/E1 < 6 or R/(2h1) < 2) the formula is extrapolated
    and (warn=True) a ValidityWarning names the parameter and the range. `contact_gamma`
    passes warn=False: `analytic.validity.check_case` reports the ranges of a case once.
    """
    x = np.asarray(modulus_ratio, dtype=float)
    y = np.asarray(radius_ratio, dtype=float)
    if np.any(x <= 0) or np.any(y <= 0):
        raise ValueError("modulus_ratio E2/E1 and radius_ratio R/(2h1) must be > 0")
    if warn:
        for name, v, rng in (("E2/E1", x, MODULUS_RATIO_RANGE), ("R/(2h1)", y, RADIUS_RATIO_RANGE)):
            if np.any(v < rng[0]):
                warnings.warn(ValidityWarning(name, np.min(v), rng, "deep", "fitted range of gamma1, Eq. (63)",
                                              "Eq. (63) extrapolated"), stacklevel=2)
    both = (x > 100.0) & (y > 100.0)
    value = gamma1_formula(np.minimum(x, 100.0), np.minimum(y, 100.0), coefficients)
    value = np.where(both, 1.0, value)
    return float(value) if value.ndim == 0 else value


def gamma2_formula(nu1, nu2, g):
    """Eq. (64): (g1 + g2 nu1 + g3 nu2 + g4 nu2^2 + g5 nu2^3) /
    (1 + g6 nu1 + g7 nu1^2 + g8 nu1^3 + g9 nu2 + g10 nu2^2)."""
    g1, g2, g3, g4, g5, g6, g7, g8, g9, g10 = g
    n1 = np.asarray(nu1, dtype=float)
    n2 = np.asarray(nu2, dtype=float)
    num = g1 + g2 * n1 + g3 * n2 + g4 * n2**2 + g5 * n2**3
    den = 1.0 + g6 * n1 + g7 * n1**2 + g8 * n1**3 + g9 * n2 + g10 * n2**2
    return num / den


def coefficients_path(path: str | os.PathLike | None = None) -> Path:
    """Where the coefficient file is looked up: `path`, else $COATIMPACT_GAMMA_COEFFICIENTS, else the package data."""
    return Path(path or os.environ.get("COATIMPACT_GAMMA_COEFFICIENTS", DEFAULT_COEFFICIENTS))


def gamma2_ranges(data: dict) -> tuple[tuple[float, float], tuple[float, float]]:
    """(nu1_range, nu2_range) on which g1..g10 of Eq. (64) were calibrated (from the coefficient file)."""
    return tuple(data.get("nu1_range", DEFAULT_NU1_RANGE)), tuple(data.get("nu2_range", DEFAULT_NU2_RANGE))


def load_coefficients(path: str | os.PathLike | None = None) -> dict | None:
    """The calibration's coefficient file (JSON), or None if it does not exist.

    Looked up at `path`, else $COATIMPACT_GAMMA_COEFFICIENTS, else
    analytic/data/gamma_coefficients.json (package data).
    """
    p = coefficients_path(path)
    if not p.exists():
        return None
    with open(p) as fh:
        data = json.load(fh)
    if "g" not in data or len(data["g"]) != 10:
        raise ValueError(f"{p}: expected a list 'g' of the 10 coefficients g1..g10 of Eq. (64)")
    return data


def gamma2(nu1, nu2, coefficients: dict | None = None, path=None, warn=True):
    """gamma2(nu1, nu2), Eq. (64).

    g1..g10 are missing from the paper's text (docs/ERRATA.md): they come from the
    coefficient file written by `make calibrate-gamma`. Without that file only
    nu1 = nu2 = 0.21 is defined (gamma2 = 1 by construction, Appendix A2); any
    other value raises unless the caller passes gamma explicitly.
    """
    for name, nu in (("film_poisson_ratio (nu1)", nu1), ("plate_poisson_ratio (nu2)", nu2)):
        for extreme in (float(np.min(nu)), float(np.max(nu))):
            check_poisson(name, extreme)
    data = coefficients if coefficients is not None else load_coefficients(path)
    if data is None:
        if np.allclose(nu1, REFERENCE_POISSON) and np.allclose(nu2, REFERENCE_POISSON):
            return 1.0
        raise ValueError(
            f"gamma2 at nu1={nu1}, nu2={nu2} needs g1..g10 of Eq. (64), which the paper does not print and "
            "no calibration file exists yet (run `make calibrate-gamma`); only nu1 = nu2 = 0.21 is defined, "
            "or pass gamma explicitly (CoatedPlateCase(gamma=...))")
    for name, value, (lo, hi) in zip(("nu1", "nu2"), (nu1, nu2), gamma2_ranges(data)):
        v = np.asarray(value, dtype=float)
        if warn and (np.any(v < lo) or np.any(v > hi)):
            worst = float(np.min(v)) if np.any(v < lo) else float(np.max(v))
            warnings.warn(ValidityWarning(name, worst, (lo, hi), "deep", "calibrated range of gamma2, Eq. (64)",
                                          "Eq. (64) extrapolated"), stacklevel=2)
    # normalised so that gamma2(0.21, 0.21) = 1 exactly, as Appendix A2 defines it
    value = gamma2_formula(nu1, nu2, data["g"]) / gamma2_formula(REFERENCE_POISSON, REFERENCE_POISSON, data["g"])
    return float(value) if np.ndim(value) == 0 else value


def contact_gamma(case: CoatedPlateCase) -> float:
    """gamma = gamma1 gamma2 (Eq. 3), or the case's explicit gamma."""
    if case.gamma is not None:
        return case.gamma
    return (gamma1(case.modulus_ratio, case.radius_ratio, warn=False)
            * gamma2(case.film_poisson_ratio, case.plate_poisson_ratio, warn=False))


def gamma_source(case: CoatedPlateCase) -> dict:
    """Where gamma = gamma1 gamma2 (Eq. 3) of `contact_gamma(case)` comes from.

    Keys: gamma, override (bool), gamma1 and gamma2 (dicts with value, source and, for a
    coefficient file, path and code_revision; None when gamma is given explicitly), text (one line).
    gamma1 is always Eq. (63) with the paper's G1..G6 (PAPER_G, Appendix A2); the refitted G of
    the coefficient file is not used for it. gamma2 (Eq. 64) comes from the coefficient file, or is
    1 by definition at nu1 = nu2 = 0.21 when there is none.
    """
    if case.gamma is not None:
        return dict(gamma=case.gamma, override=True, gamma1=None, gamma2=None,
                    text=f"gamma = {case.gamma:.4f} given explicitly (--gamma); Eqs. (63), (64) not used")
    g1 = gamma1(case.modulus_ratio, case.radius_ratio, warn=False)
    g2 = gamma2(case.film_poisson_ratio, case.plate_poisson_ratio, warn=False)
    s1 = dict(value=g1, source="paper", equation="Eq. (63)", coefficients=PAPER_G,
              text=f"gamma1 = {g1:.4f} from Eq. (63) with the paper's G1..G6 (Appendix A2)")
    path = coefficients_path()
    data = load_coefficients()
    if data is None:
        s2 = dict(value=g2, source="definition", path=None, code_revision=None,
                  text=f"gamma2 = {g2:.4f} by definition at nu1 = nu2 = {REFERENCE_POISSON} (Appendix A2; "
                       f"no coefficient file at {path})")
    else:
        rev = data.get("provenance", {}).get("code_revision")
        s2 = dict(value=g2, source="calibration file", path=str(path.resolve()), code_revision=rev,
                  text=f"gamma2 = {g2:.4f} from Eq. (64) with g1..g10 of {path.resolve()} (code_revision {rev})")
    return dict(gamma=g1 * g2, override=False, gamma1=s1, gamma2=s2, text=f"{s1['text']}; {s2['text']}")


def constrained_modulus_factor(nu1: float) -> float:
    """(1 - nu1)^2 / (1 - 2 nu1): gamma of a thin bonded layer on a rigid base (thin-layer limit).

    Uniaxial strain: the layer's constrained modulus M = E (1-nu)/((1+nu)(1-2nu))
    divided by E1' = E/(1-nu^2) gives (1-nu)^2/(1-2nu) (1.076 at nu = 0.21).
    """
    check_poisson("nu1", nu1)
    return (1.0 - nu1) ** 2 / (1.0 - 2.0 * nu1)

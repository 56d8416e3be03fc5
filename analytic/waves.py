"""Plate wave speeds and the minimum plate radius (paper Eq. 38 and the list before it)."""
from __future__ import annotations

import math

from .case import CoatedPlateCase


def longitudinal_wave_speed(case: CoatedPlateCase) -> float:
    """c_P = sqrt(E2/rho2 (1-nu2)/((1+nu2)(1-2nu2))) (Achenbach, as quoted before Eq. 38)."""
    E, nu, rho = case.plate_youngs_modulus, case.plate_poisson_ratio, case.plate_density
    return math.sqrt(E / rho * (1 - nu) / ((1 + nu) * (1 - 2 * nu)))


def shear_wave_speed(case: CoatedPlateCase) -> float:
    """c_S = sqrt(E2/(2 rho2 (1+nu2)))."""
    E, nu, rho = case.plate_youngs_modulus, case.plate_poisson_ratio, case.plate_density
    return math.sqrt(E / rho / (2 * (1 + nu)))


def rayleigh_wave_speed(case: CoatedPlateCase) -> float:
    """c_R = (0.862 + 1.14 nu2)/(1 + nu2) c_S (Viktorov's approximation quoted by the paper) for nu2 >= 0.

    The approximation is made for 0 <= nu <= 0.5 and turns negative at nu2 < -0.756; for nu2 < 0 c_R is the
    exact root x = (c_R/c_S)^2 in (0, 1) of Rayleigh's equation x^3 - 8x^2 + (24 - 16 q)x - 16(1 - q) = 0,
    q = (c_S/c_P)^2 = (1 - 2 nu2)/(2 (1 - nu2)) (0.874 c_S at nu2 = 0, against 0.862 by the approximation)."""
    nu = case.plate_poisson_ratio
    if nu >= 0:
        return (0.862 + 1.14 * nu) / (1 + nu) * shear_wave_speed(case)
    from scipy.optimize import brentq
    q = (1 - 2 * nu) / (2 * (1 - nu))
    x = brentq(lambda u: u**3 - 8 * u**2 + (24 - 16 * q) * u - 16 * (1 - q), 0.0, 1.0, xtol=1e-15)
    return math.sqrt(x) * shear_wave_speed(case)


def minimum_plate_radii(case: CoatedPlateCase, contact_duration: float) -> dict:
    """r_P, r_S, r_R = t_t c / 2 (Eq. 38): the plate radius below which that wave returns
    to the impact centre before separation. `contact_duration` is t_t in seconds."""
    if not contact_duration > 0:
        raise ValueError(f"contact_duration must be > 0 s, got {contact_duration!r}")
    return {
        "r_P": 0.5 * contact_duration * longitudinal_wave_speed(case),
        "r_S": 0.5 * contact_duration * shear_wave_speed(case),
        "r_R": 0.5 * contact_duration * rayleigh_wave_speed(case),
    }

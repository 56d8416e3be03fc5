"""Critical depth and velocity between shallow (Hertz/Zener) and deep impact (Section 3.5)."""
from __future__ import annotations

import math

import numpy as np

from .case import CoatedPlateCase
from .contact import contact_gamma, deep_stiffness
from .fits import C_DEEP
from .plate import zener_alpha_eq7, dissipation_factor, time_scale


def critical_depth(case: CoatedPlateCase, gamma: float | None = None) -> float:
    """delta_cr = 64/(25 pi^2 gamma^2) (2h1)^2 / R (Eq. 58): equal work of Eq. (2) and Hertz up to delta_cr."""
    g = contact_gamma(case) if gamma is None else gamma
    return 64.0 / (25.0 * math.pi**2 * g**2) * case.film_thickness**2 / case.sphere_radius


def eq60_residual(case: CoatedPlateCase, velocity: float, gamma: float | None = None) -> float:
    """LHS - RHS of Eq. (60) at V0 = velocity: T V0 R gamma^2/(2h1)^2 (lam + c)^(-1/2) - 64/(25 pi^2)."""
    g = contact_gamma(case) if gamma is None else gamma
    c = case.with_(impact_velocity=velocity)
    lhs = time_scale(c, g) * velocity * case.sphere_radius * g**2 / case.film_thickness**2 \
        * (dissipation_factor(c, g) + C_DEEP) ** -0.5
    return lhs - 64.0 / (25.0 * math.pi**2)


def critical_velocity_eq61(case: CoatedPlateCase, gamma: float | None = None) -> float:
    """V_cr of Eq. (61): Ferrari's root x = V^(1/3) of x^4 + phi x + mu = 0 with
    phi = -(8/(5pi))^4 alpha k (2h1)^4/(gamma^4 R^2), mu = -(8/(5pi))^4 (2h1)^4/(gamma^4 R^2) (2k/(3m_s))^(2/3)."""
    g = contact_gamma(case) if gamma is None else gamma
    k = deep_stiffness(case, g)
    a = zener_alpha_eq7(case)
    base = (8.0 / (5.0 * math.pi)) ** 4 * case.film_thickness**4 / (g**4 * case.sphere_radius**2)
    phi = -base * a * k
    mu = -base * (2.0 * k / (3.0 * case.sphere_mass)) ** (2.0 / 3.0)
    root = math.sqrt((phi**2 / 16.0) ** 2 - (mu / 3.0) ** 3)
    y0 = np.cbrt(phi**2 / 16.0 + root) + np.cbrt(phi**2 / 16.0 - root)
    s = math.sqrt(2.0 * y0)
    return (s + math.sqrt(-2.0 * y0 - 2.0 * phi / s)) ** 3 / 8.0


def critical_velocity_numerical(case: CoatedPlateCase, gamma: float | None = None) -> float:
    """The root of Eq. (60) in V0 found by bracketing (independent of Eq. 61)."""
    from scipy.optimize import brentq
    lo, hi = 1e-9, 1.0
    while eq60_residual(case, hi, gamma) < 0:
        hi *= 10.0
        if hi > 1e12:
            raise RuntimeError("Eq. (60) has no root below 1e12 m/s")
    return brentq(lambda v: eq60_residual(case, v, gamma), lo, hi, xtol=1e-14, rtol=1e-14)


def regime(case: CoatedPlateCase, gamma: float | None = None) -> str:
    """'deep' if V0 > V_cr (delta_m > delta_cr), else 'shallow' (Section 3.5)."""
    return "deep" if case.require_velocity() > critical_velocity_eq61(case, gamma) else "shallow"

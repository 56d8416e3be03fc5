"""Critical depth and velocity between shallow (Hertz/Zener) and deep impact (Section 3.5)."""
from __future__ import annotations

import math

from .case import CoatedPlateCase
from .contact import contact_gamma, deep_stiffness
from .fits import C_DEEP
from .plate import zener_alpha_eq7, dissipation_factor, time_scale
from .validity import require_deep_law


def critical_depth(case: CoatedPlateCase, gamma: float | None = None) -> float:
    """delta_cr = 64/(25 pi^2 gamma^2) (2h1)^2 / R (Eq. 58): equal work of Eq. (2) and Hertz up to delta_cr."""
    g = contact_gamma(case) if gamma is None else gamma
    require_deep_law(case, g)
    return 64.0 / (25.0 * math.pi**2 * g**2) * case.film_thickness**2 / case.sphere_radius


def eq60_residual(case: CoatedPlateCase, velocity: float, gamma: float | None = None) -> float:
    """LHS - RHS of Eq. (60) at V0 = velocity: T V0 R gamma^2/(2h1)^2 (lam + c)^(-1/2) - 64/(25 pi^2)."""
    g = contact_gamma(case) if gamma is None else gamma
    require_deep_law(case, g)
    c = case.with_(impact_velocity=velocity)
    lhs = time_scale(c, g) * velocity * case.sphere_radius * g**2 / case.film_thickness**2 \
        * (dissipation_factor(c, g) + C_DEEP) ** -0.5
    return lhs - 64.0 / (25.0 * math.pi**2)


def critical_velocity_eq61(case: CoatedPlateCase, gamma: float | None = None) -> float:
    """V_cr of Eq. (61): Ferrari's root x = V^(1/3) of x^4 + phi x + mu = 0 with
    phi = -(8/(5pi))^4 alpha k (2h1)^4/(gamma^4 R^2), mu = -(8/(5pi))^4 (2h1)^4/(gamma^4 R^2) (2k/(3m_s))^(2/3).

    Eq. (61) as printed, y0 = cbrt(phi^2/16 + r) + cbrt(phi^2/16 - r), r = sqrt((phi^2/16)^2 - (mu/3)^3), loses
    every digit to cancellation when (mu/3)^3 dominates (a thick stiff plate, alpha -> 0: y0 -> 0, then a division
    by zero; 9 % off already at 2h2 = 0.6 m on Table A1's materials). The same
    root is evaluated here without cancellation: with x = |mu|^(1/4) z the quartic is z^4 + P z - 1 = 0,
    P = phi/|mu|^(3/4) < 0, Ferrari's resolvent y0 = |mu|^(1/2) Y with Y^3 + Y - P^2/8 = 0, whose one real root is
    Cardano's in hyperbolic form, Y = (2/sqrt 3) sinh(asinh(3 sqrt(3) P^2/16)/3) > 0; then Eq. (61),
    z = (sqrt(2Y) + sqrt(-2Y - 2P/sqrt(2Y)))/2 and V_cr = x^3 = |mu|^(3/4) z^3. Since phi < 0 and mu < 0 the
    quartic has exactly one positive root (Descartes), so V_cr exists whenever the deep law has a positive
    stiffness; gamma <= 0 (Eq. 63 extrapolated far below its fitted range) raises
    analytic.validity.ValidityError naming gamma (no delta_cr, Eq. 58, and no V_cr).
    """
    g = contact_gamma(case) if gamma is None else gamma
    require_deep_law(case, g)
    k = deep_stiffness(case, g)
    a = zener_alpha_eq7(case)
    base = (8.0 / (5.0 * math.pi)) ** 4 * case.film_thickness**4 / (g**4 * case.sphere_radius**2)
    phi = -base * a * k
    mu = -base * (2.0 * k / (3.0 * case.sphere_mass)) ** (2.0 / 3.0)
    P = phi / (-mu) ** 0.75
    if -P < 1e-100:            # phi -> 0 (rigid plate): z^4 = 1 + |P| z, z = 1 + |P|/4 + O(P^2)
        z = 1.0 - P / 4.0
    else:
        if -P < 1e100:
            Y = 2.0 / math.sqrt(3.0) * math.sinh(math.asinh(3.0 * math.sqrt(3.0) / 16.0 * P * P) / 3.0)
        else:                  # Y^3 = P^2/8 to within a relative 1e-133
            Y = (-P / math.sqrt(8.0)) ** (2.0 / 3.0)
        s = math.sqrt(2.0 * Y)
        z = 0.5 * (s + math.sqrt(-2.0 * Y - 2.0 * P / s))
    return (-mu) ** 0.75 * z**3


def critical_velocity_numerical(case: CoatedPlateCase, gamma: float | None = None) -> float:
    """The root of Eq. (60) in V0 found by bracketing (independent of Eq. 61).

    The left side of Eq. (60) grows like V0^(2/3) (lambda + c)^(-1/2), monotone from 0 to infinity, so one root
    exists; the bracket is widened by decades, at most 60 each way (1e-60 to 1e60 m/s)."""
    from scipy.optimize import brentq
    g = contact_gamma(case) if gamma is None else gamma
    require_deep_law(case, g)
    lo, hi = 1.0, 1.0
    for _ in range(60):
        if eq60_residual(case, lo, g) < 0:
            break
        lo /= 10.0
    for _ in range(60):
        if eq60_residual(case, hi, g) > 0:
            break
        hi *= 10.0
    if not (eq60_residual(case, lo, g) < 0 < eq60_residual(case, hi, g)):
        raise RuntimeError(f"Eq. (60) has no root between {lo:g} and {hi:g} m/s")
    return brentq(lambda v: eq60_residual(case, v, g), lo, hi, xtol=1e-300, rtol=1e-14)


def regime(case: CoatedPlateCase, gamma: float | None = None) -> str:
    """'deep' if V0 > V_cr (delta_m > delta_cr), else 'shallow' (Section 3.5)."""
    return "deep" if case.require_velocity() > critical_velocity_eq61(case, gamma) else "shallow"

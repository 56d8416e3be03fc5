"""Plate model and scaling (paper Sections 2.2, 3.1, Table 1).

Zener's plate: the flexural response of an infinite plate to a point force,
U(t) = alpha I(t) at the impact centre (Eq. 46), with alpha from Eq. (5).
"""
from __future__ import annotations

import math

from .case import CoatedPlateCase
from .contact import contact_gamma, deep_stiffness


def bending_stiffness(case: CoatedPlateCase) -> float:
    """D = (2/3) h2^3 E2' (1 + 3 h1 E1' / (h2 E2')) (Eq. 6; neutral plane at the plate midplane)."""
    h1, h2 = case.h1, case.h2
    E1, E2 = case.film_effective_modulus, case.plate_effective_modulus
    return 2.0 / 3.0 * h2**3 * E2 * (1.0 + 3.0 * h1 * E1 / (h2 * E2))


def bending_stiffness_exact(case: CoatedPlateCase) -> float:
    """Exact bending stiffness of the bonded two-layer plate (the value Eq. 6 approximates).

    Layers: plate z in [-h2, h2] (E2'), film z in [h2, h2 + 2h1] (E1'); the neutral
    plane z_n = sum(E' int z dz) / sum(E' int dz); D = sum E' int (z - z_n)^2 dz.
    """
    h1, h2 = case.h1, case.h2
    layers = ((case.plate_effective_modulus, -h2, h2), (case.film_effective_modulus, h2, h2 + 2.0 * h1))
    axial = sum(E * (b - a) for E, a, b in layers)
    first = sum(E * (b**2 - a**2) / 2.0 for E, a, b in layers)
    zn = first / axial
    return sum(E * ((b - zn) ** 3 - (a - zn) ** 3) / 3.0 for E, a, b in layers)


def mass_per_area(case: CoatedPlateCase) -> float:
    """2 rho1 h1 + 2 rho2 h2 [kg/m^2] (Eq. 5)."""
    return case.film_density * case.film_thickness + case.plate_density * case.plate_thickness


def zener_alpha(case: CoatedPlateCase, bending: float | None = None) -> float:
    """alpha = (1/8) m^-1 (m/D)^(1/2) = 1 / (8 sqrt(m D)) [s/kg] (Eq. 5), m = 2 rho1 h1 + 2 rho2 h2.

    `bending` defaults to D of Eq. (6); pass bending_stiffness_exact(case) for the exact plate.
    """
    D = bending_stiffness(case) if bending is None else bending
    m = mass_per_area(case)
    return 1.0 / 8.0 / m * math.sqrt(m / D)


def zener_alpha_eq7(case: CoatedPlateCase) -> float:
    """alpha = (3 rho2/E2')^(1/2) / (16 rho2 h2^2) (1 + 3h1E1'/(h2E2'))^(-1/2) (1 + rho1h1/(rho2h2))^(-1/2) (Eq. 7)."""
    h1, h2 = case.h1, case.h2
    E1, E2 = case.film_effective_modulus, case.plate_effective_modulus
    r1, r2 = case.film_density, case.plate_density
    return (math.sqrt(3.0 * r2 / E2) / (16.0 * r2 * h2**2)
            / math.sqrt(1.0 + 3.0 * h1 * E1 / (h2 * E2)) / math.sqrt(1.0 + r1 * h1 / (r2 * h2)))


def plate_wave_speed(case: CoatedPlateCase) -> float:
    """V' = sqrt(E2'/rho2) [m/s] (after Eq. 19)."""
    return math.sqrt(case.plate_effective_modulus / case.plate_density)


def time_scale(case: CoatedPlateCase, gamma: float | None = None) -> float:
    """T = (m_s / (k V0))^(1/3) [s] (Eq. 14), k of Eq. (11)."""
    return (case.sphere_mass / (deep_stiffness(case, gamma) * case.require_velocity())) ** (1.0 / 3.0)


def dissipation_factor(case: CoatedPlateCase, gamma: float | None = None) -> float:
    """lambda = alpha m_s / T (Eq. 17), alpha from Eq. (7)."""
    return zener_alpha_eq7(case) * case.sphere_mass / time_scale(case, gamma)


def dissipation_factor_eq19(case: CoatedPlateCase, gamma: float | None = None) -> float:
    """lambda of Eq. (19) (the explicit form; must equal Eq. 17)."""
    g = contact_gamma(case) if gamma is None else gamma
    h1, h2, R = case.h1, case.h2, case.sphere_radius
    E1, E2 = case.film_effective_modulus, case.plate_effective_modulus
    return (math.pi / (8.0 * 3.0 ** (1.0 / 6.0)) * g ** (1 / 3)
            * (case.require_velocity() / plate_wave_speed(case)) ** (1 / 3)
            * (case.sphere_density / case.plate_density) ** (2 / 3) * (E1 / E2) ** (1 / 3)
            * (R / h2) ** 2 * (R / h1) ** (1 / 3)
            / math.sqrt(1.0 + 3.0 * h1 * E1 / (h2 * E2))
            / math.sqrt(1.0 + case.film_density * h1 / (case.plate_density * h2)))


def velocity_for_dissipation_factor(case: CoatedPlateCase, lam: float, gamma: float | None = None) -> float:
    """The V0 at which Eq. (19) gives lambda = lam for the case's geometry (lambda ~ V0^(1/3))."""
    probe = case.with_(impact_velocity=1.0)
    return (lam / dissipation_factor_eq19(probe, gamma)) ** 3


def shallow_time_scale(case: CoatedPlateCase) -> float:
    """T* = (3 m_s / (4 E1'))^(2/5) (R V0)^(-1/5) [s] (Table 1); = (m_s / (k_H V0^(1/2)))^(2/5)."""
    return (3.0 * case.sphere_mass / (4.0 * case.film_effective_modulus)) ** 0.4 \
        * (case.sphere_radius * case.require_velocity()) ** -0.2


def shallow_dissipation_factor(case: CoatedPlateCase) -> float:
    """lambda* = alpha m_s / T*, the damping coefficient of Eq. (10) made dimensionless with T*:
    d2d/dt2 + lambda* d(d^(3/2))/dt + d^(3/2) = 0."""
    return zener_alpha_eq7(case) * case.sphere_mass / shallow_time_scale(case)


def shallow_dissipation_factor_table1(case: CoatedPlateCase) -> float:
    """lambda* as printed in Table 1 (Zener's inelasticity parameter, with V' = sqrt(E2'/rho2)):
    pi^(3/5)/3^(1/2) (V0/V')^(1/5) (rho_s/rho2)^(3/5) (E1'/E2')^(2/5) (R/2h2)^2
    (1 + 3h1E1'/(h2E2'))^(-1/2) (1 + rho1h1/(rho2h2))^(-1/2).
    Table 1 prints '1/lambda*' on the left; Zener's parameter is lambda* itself (docs/ERRATA.md)."""
    h1, h2, R = case.h1, case.h2, case.sphere_radius
    E1, E2 = case.film_effective_modulus, case.plate_effective_modulus
    return (math.pi ** 0.6 / math.sqrt(3.0) * (case.require_velocity() / plate_wave_speed(case)) ** 0.2
            * (case.sphere_density / case.plate_density) ** 0.6 * (E1 / E2) ** 0.4 * (R / (2 * h2)) ** 2
            / math.sqrt(1.0 + 3.0 * h1 * E1 / (h2 * E2))
            / math.sqrt(1.0 + case.film_density * h1 / (case.plate_density * h2)))


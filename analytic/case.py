"""The physical case: one frozen dataclass that flows meshing -> fem -> results.

All quantities in SI units. Thicknesses are FULL thicknesses (`film_thickness`
is the paper's 2h1, `plate_thickness` is 2h2); the half thicknesses h1, h2 of
the paper's formulas are the properties `h1` and `h2`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace, asdict


def effective_modulus(youngs_modulus: float, poisson_ratio: float) -> float:
    """E' = E / (1 - nu^2), the paper's 'equivalent elastic modulus' (after Eq. 1)."""
    return youngs_modulus / (1.0 - poisson_ratio**2)


def check_positive(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


def check_poisson(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and -1.0 < value < 0.5):
        raise ValueError(f"{name} must lie in the open interval (-1, 0.5), got {value!r}")


def conway_contact_radius(sphere_radius: float, depth: float) -> float:
    """a = sqrt(2 R delta) [m], the contact radius of the deep model (Eq. 1, Conway et al., 1970; paper Fig. 1) at
    the depth delta [m] of a sphere of radius R [m].

    The thin film of Eq. (1) is pressed only where the sphere reaches it: the pressure E1' (delta - r^2/2R)/(2h1)
    under the paraboloid sphere vanishes where it leaves the undeformed surface, r = a = sqrt(2 R delta), and its
    integral over r < a is Eq. (1)'s F = pi E1' R delta^2/(2h1) (docs/ERRATA.md: E1', not E1^2). A half-space
    sinks around the contact instead: Hertz's a^2 = R delta."""
    check_positive("sphere_radius", sphere_radius)
    if not (isinstance(depth, (int, float)) and math.isfinite(depth) and depth >= 0):
        raise ValueError(f"depth must be a finite number >= 0 [m], got {depth!r}")
    return math.sqrt(2.0 * sphere_radius * depth)


@dataclass(frozen=True)
class CoatedPlateCase:
    """A rigid sphere hitting a plate coated with a soft film (paper Fig. 1).

    Parameters (SI units)
    ---------------------
    sphere_radius : R [m]
    sphere_density : rho_s [kg/m^3]
    film_thickness : 2h1 [m]  (full thickness of the soft film)
    film_youngs_modulus, film_poisson_ratio, film_density : E1 [Pa], nu1, rho1
    plate_thickness : 2h2 [m] (full thickness of the plate)
    plate_youngs_modulus, plate_poisson_ratio, plate_density : E2 [Pa], nu2, rho2
    impact_velocity : V0 [m/s]; None for a static indentation case
    gamma : contact correction factor of Eq. (2); None = gamma1*gamma2 (Eqs. 3, 63, 64)
    """

    sphere_radius: float
    sphere_density: float
    film_thickness: float
    film_youngs_modulus: float
    film_poisson_ratio: float
    film_density: float
    plate_thickness: float
    plate_youngs_modulus: float
    plate_poisson_ratio: float
    plate_density: float
    impact_velocity: float | None = None
    gamma: float | None = None

    def __post_init__(self):
        for name in ("sphere_radius", "sphere_density", "film_thickness", "film_youngs_modulus",
                     "film_density", "plate_thickness", "plate_youngs_modulus", "plate_density"):
            check_positive(name, getattr(self, name))
        check_poisson("film_poisson_ratio", self.film_poisson_ratio)
        check_poisson("plate_poisson_ratio", self.plate_poisson_ratio)
        if self.impact_velocity is not None:
            check_positive("impact_velocity", self.impact_velocity)
        if self.gamma is not None:
            check_positive("gamma", self.gamma)

    # --- derived quantities -------------------------------------------------
    @property
    def h1(self) -> float:
        """Film HALF thickness h1 [m]."""
        return 0.5 * self.film_thickness

    @property
    def h2(self) -> float:
        """Plate HALF thickness h2 [m]."""
        return 0.5 * self.plate_thickness

    @property
    def film_effective_modulus(self) -> float:
        """E1' [Pa]."""
        return effective_modulus(self.film_youngs_modulus, self.film_poisson_ratio)

    @property
    def plate_effective_modulus(self) -> float:
        """E2' [Pa]."""
        return effective_modulus(self.plate_youngs_modulus, self.plate_poisson_ratio)

    @property
    def sphere_mass(self) -> float:
        """m_s = rho_s (4/3) pi R^3 [kg]."""
        return self.sphere_density * 4.0 / 3.0 * math.pi * self.sphere_radius**3

    @property
    def modulus_ratio(self) -> float:
        """E2/E1 (the first argument of gamma1, Eq. 63)."""
        return self.plate_youngs_modulus / self.film_youngs_modulus

    @property
    def radius_ratio(self) -> float:
        """R/(2h1) (the second argument of gamma1, Eq. 63)."""
        return self.sphere_radius / self.film_thickness

    def require_velocity(self) -> float:
        if self.impact_velocity is None:
            raise ValueError("impact_velocity is required for an impact quantity (got None)")
        return self.impact_velocity

    def with_(self, **changes) -> "CoatedPlateCase":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def as_dict(self) -> dict:
        return asdict(self)


def table_a1_case(plate_half_thickness: float, impact_velocity: float | None = None,
                  **overrides) -> CoatedPlateCase:
    """Table A1 materials, R = 0.9 mm, 2h1 = 0.1 mm (Appendix A1, dynamic model).

    The sphere of Table A1 is rigid (E = inf); its density is 2500 kg/m^3.
    `plate_half_thickness` is Table A2's column "h2 (mm)" in metres.
    """
    values = dict(
        sphere_radius=0.9e-3, sphere_density=2500.0,
        film_thickness=0.1e-3, film_youngs_modulus=4e9, film_poisson_ratio=0.21, film_density=1200.0,
        plate_thickness=2.0 * plate_half_thickness, plate_youngs_modulus=72e9,
        plate_poisson_ratio=0.21, plate_density=2500.0, impact_velocity=impact_velocity,
    )
    values.update(overrides)
    return CoatedPlateCase(**values)

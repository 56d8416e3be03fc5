"""The static cases of Appendix A1/A2 and the sweep grids."""
from __future__ import annotations

import numpy as np

from coatimpact.analytic.case import CoatedPlateCase, conway_contact_radius
from coatimpact.analytic.plate_response import CALIBRATION_SUBSTRATE_FACTOR
from coatimpact.analytic.validity import GAMMA_DEPTH_RATIO

FILM_THICKNESS = 0.1e-3   # 2h1 = 0.1 mm (Appendix A1)
FILM_MODULUS = 4e9        # E1 = 4 GPa
DEPTH_RATIO = GAMMA_DEPTH_RATIO                 # gamma taken at delta/(2h1) = 0.4 (Appendix A2)
PLATE_DEPTH_FACTOR = CALIBRATION_SUBSTRATE_FACTOR  # plate thickness / a_max; the paper: "greater than twice the
                                                   # maximum contact radius" (the unified model's split reads it too)

#: Fig. 2's four (R/2h1, E2/E1) pairs; the caption's "(c) ... E2/E1 = 6 = 50" is read as 50.
FIG2_PAIRS = ((2, 6), (15, 30), (50, 50), (100, 100))


def max_contact_radius(radius_ratio: float, depth_ratio: float = DEPTH_RATIO) -> float:
    """a_max = sqrt(2 R delta_max) [m] (`conway_contact_radius`) for R = radius_ratio * 2h1,
    delta_max = depth_ratio * 2h1."""
    return conway_contact_radius(radius_ratio * FILM_THICKNESS, depth_ratio * FILM_THICKNESS)


def static_case(modulus_ratio: float, radius_ratio: float, nu1: float = 0.21, nu2: float = 0.21,
                plate_depth_factor: float = PLATE_DEPTH_FACTOR) -> CoatedPlateCase:
    """Appendix A1 static case: 2h1 = 0.1 mm, E1 = 4 GPa, E2 = modulus_ratio E1, R = radius_ratio 2h1,
    plate thickness = plate_depth_factor * a_max. Densities are irrelevant here (static)."""
    if not (modulus_ratio > 0 and radius_ratio > 0 and plate_depth_factor > 0):
        raise ValueError("modulus_ratio, radius_ratio and plate_depth_factor must be > 0")
    return CoatedPlateCase(
        sphere_radius=radius_ratio * FILM_THICKNESS, sphere_density=2500.0,
        film_thickness=FILM_THICKNESS, film_youngs_modulus=FILM_MODULUS, film_poisson_ratio=nu1, film_density=1200.0,
        plate_thickness=plate_depth_factor * max_contact_radius(radius_ratio),
        plate_youngs_modulus=modulus_ratio * FILM_MODULUS, plate_poisson_ratio=nu2, plate_density=2500.0)


def gamma1_grid(n_modulus: int = 7, n_radius: int = 7):
    """Log-spaced E2/E1 in [6, 100] x R/(2h1) in [2, 100] (Appendix A1 ranges)."""
    return [(float(m), float(r)) for m in np.geomspace(6, 100, n_modulus) for r in np.geomspace(2, 100, n_radius)]


def gamma2_grid(quick: bool = False):
    """(nu1, nu2) at (E2/E1, R/2h1) = (18, 9); nu1 in [0, 0.49], nu2 in [0.1, 0.45]."""
    nu1 = (0.0, 0.21, 0.4, 0.49) if quick else (0.0, 0.1, 0.21, 0.3, 0.35, 0.4, 0.45, 0.475, 0.49)
    nu2 = (0.1, 0.21, 0.45) if quick else (0.1, 0.21, 0.3, 0.45)
    return [(a, b) for a in nu1 for b in nu2]

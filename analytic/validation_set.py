"""The reduced models' validation set: cases spread over the whole domain and the material pairs users have, fixed
before any model is evaluated on them.

Two parts (`design_cases`, `material_cases`):

- the domain: N_DESIGN points of a Latin hypercube (scipy.stats.qmc.LatinHypercube, optimised for its centred
  discrepancy, seed DESIGN_SEED) over DOMAIN: ln E2/E1, ln R/2h1 (the ranges of gamma1's fit, Eq. 63), nu1, nu2
  (the gamma2 range of Eq. 64's fit, nu2 from 0.15), ln lambda (Eq. 17) and ln V0/V_cr (Eq. 61). A point becomes a
  case on the film of Table A1 (2h1 = 0.1 mm, rho1 = 1200 kg/m^3) and a plate of E2 = 72 GPa, rho2 = 2500 kg/m^3,
  with a sphere of 2500 kg/m^3 (Table A1): E1 = E2 / (E2/E1), R = (R/2h1) 2h1, and the plate thickness and V0 the
  pair that gives the point's lambda and V0/V_cr together (`case_for`: lambda grows with V0 as V0^(1/3), Eq. 19,
  and V_cr depends on the plate, so h2 is found by a root search with V0 = (V0/V_cr) V_cr of each trial plate);
- users' pairs: MATERIAL_PAIRS, epoxy, PMMA, polyurethane and polyimide films on steel, aluminium, soda-lime glass
  and titanium plates, hit by steel or glass spheres in the geometries of drop tests (film 50-200 um, sphere
  1-5 mm, plate 1-3 mm, 0.5-4 m/s). Their ratios may lie outside the domain (a soft film on steel): the point says
  so (`descriptors`), nothing is dropped.

The frozen set is analytic/data/validation_set.json (`frozen_set`), written by `write_frozen` in a commit of its own
before any model was evaluated on it, together with the targets and the FEM settings (TARGETS, FEM_SETTINGS); the test suite checks that this module still
gives the same cases (tests/test_validation_set.py), so a change of the design shows as a failing test, not as a
silently different set.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from scipy.optimize import brentq
from scipy.stats import qmc

from .case import CoatedPlateCase
from .contact import MODULUS_RATIO_RANGE, RADIUS_RATIO_RANGE
from .critical import critical_velocity_eq61
from .plate import dissipation_factor

#: The design: its size, the generator's seed and the ranges (name -> (low, high, scale)); "log" ranges are sampled
#: uniformly in the logarithm.
N_DESIGN = 40
DESIGN_SEED = 20261225
DOMAIN = {
    "modulus_ratio": (*MODULUS_RATIO_RANGE, "log"),       # E2/E1
    "radius_ratio": (*RADIUS_RATIO_RANGE, "log"),         # R/2h1
    "film_poisson_ratio": (0.0, 0.45, "linear"),          # nu1
    "plate_poisson_ratio": (0.15, 0.35, "linear"),        # nu2
    "dissipation_factor": (0.01, 1.5, "log"),             # lambda, Eq. (17)
    "velocity_ratio": (1 / 20, 20.0, "log"),              # V0/V_cr, Eq. (61)
}
#: The design's film, plate and sphere where the descriptors leave them free (Table A1's film and densities; the
#: plate modulus of Table A1's 72 GPa).
DESIGN_BASE = dict(film_thickness=0.1e-3, film_density=1200.0, plate_youngs_modulus=72e9, plate_density=2500.0,
                   sphere_density=2500.0)
#: The plate half thickness h2 is searched between these multiples of 2h1.
PLATE_SEARCH = (1e-2, 1e4)

#: Materials: Young's modulus [Pa], Poisson ratio, density [kg/m^3] (handbook values of the common grades).
FILMS = {"epoxy": (3.5e9, 0.35, 1200.0), "PMMA": (3.0e9, 0.37, 1190.0), "polyurethane": (0.5e9, 0.45, 1150.0),
         "polyimide": (2.5e9, 0.34, 1420.0)}
PLATES = {"steel": (210e9, 0.30, 7850.0), "aluminium": (70e9, 0.33, 2700.0), "glass": (72e9, 0.22, 2500.0),
          "titanium": (114e9, 0.34, 4430.0)}
SPHERES = {"steel": 7850.0, "glass": 2500.0}
#: Users' pairs: (film, plate, sphere, 2h1 [m], R [m], 2h2 [m], V0 [m/s]).
MATERIAL_PAIRS = (
    ("epoxy", "steel", "steel", 100e-6, 2.5e-3, 2.0e-3, 1.0),
    ("epoxy", "aluminium", "glass", 200e-6, 1.0e-3, 1.0e-3, 2.0),
    ("epoxy", "titanium", "steel", 50e-6, 1.0e-3, 3.0e-3, 4.0),
    ("PMMA", "glass", "steel", 100e-6, 2.5e-3, 3.0e-3, 0.5),
    ("PMMA", "aluminium", "steel", 200e-6, 5.0e-3, 2.0e-3, 1.0),
    ("PMMA", "steel", "glass", 50e-6, 2.5e-3, 1.0e-3, 2.0),
    ("polyurethane", "steel", "steel", 200e-6, 2.5e-3, 2.0e-3, 2.0),
    ("polyurethane", "aluminium", "glass", 100e-6, 5.0e-3, 3.0e-3, 0.5),
    ("polyurethane", "titanium", "steel", 50e-6, 1.0e-3, 1.0e-3, 4.0),
    ("polyimide", "titanium", "glass", 100e-6, 1.0e-3, 2.0e-3, 1.0),
    ("polyimide", "glass", "steel", 50e-6, 5.0e-3, 2.0e-3, 0.5),
    ("polyimide", "steel", "steel", 200e-6, 2.5e-3, 3.0e-3, 4.0),
)
#: The committed frozen set.
FROZEN_SET = Path(__file__).resolve().parent / "data" / "validation_set.json"


def design_unit_points(n: int = N_DESIGN, seed: int = DESIGN_SEED) -> np.ndarray:
    """The n x 6 Latin hypercube in [0, 1)^6 (optimised for its centred discrepancy), in DOMAIN's order."""
    return qmc.LatinHypercube(d=len(DOMAIN), optimization="random-cd", rng=np.random.default_rng(seed)).random(n)


def scale_point(unit) -> dict:
    """The descriptors of one unit-cube point: each coordinate mapped onto its DOMAIN range."""
    out = {}
    for u, (name, (lo, hi, scale)) in zip(unit, DOMAIN.items()):
        out[name] = float(math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))) if scale == "log"
                          else lo + u * (hi - lo))
    return out


def _trial(base: CoatedPlateCase, plate_half_thickness: float, velocity_ratio: float) -> CoatedPlateCase:
    plate = base.with_(plate_thickness=2 * plate_half_thickness, impact_velocity=1.0)
    return plate.with_(impact_velocity=velocity_ratio * critical_velocity_eq61(plate))


def case_for(descriptors: dict) -> CoatedPlateCase:
    """The design case of one point's descriptors (module docstring): the plate half thickness h2 at which
    lambda (Eq. 17) is the point's, with V0 = (V0/V_cr) V_cr (Eq. 61) of that plate. ValueError if no h2 in
    PLATE_SEARCH x 2h1 gives it."""
    d = descriptors
    b = DESIGN_BASE
    base = CoatedPlateCase(sphere_radius=d["radius_ratio"] * b["film_thickness"], sphere_density=b["sphere_density"],
                           film_thickness=b["film_thickness"],
                           film_youngs_modulus=b["plate_youngs_modulus"] / d["modulus_ratio"],
                           film_poisson_ratio=d["film_poisson_ratio"], film_density=b["film_density"],
                           plate_thickness=b["film_thickness"], plate_youngs_modulus=b["plate_youngs_modulus"],
                           plate_poisson_ratio=d["plate_poisson_ratio"], plate_density=b["plate_density"],
                           impact_velocity=1.0)

    def miss(log_h2):
        return math.log(dissipation_factor(_trial(base, math.exp(log_h2), d["velocity_ratio"]))) \
            - math.log(d["dissipation_factor"])

    lo, hi = (math.log(f * b["film_thickness"]) for f in PLATE_SEARCH)
    if miss(lo) * miss(hi) > 0:
        raise ValueError(f"no plate half thickness h2 in {PLATE_SEARCH} x 2h1 gives lambda = "
                         f"{d['dissipation_factor']:.4g} at V0/V_cr = {d['velocity_ratio']:.4g} for {d}")
    log_h2 = brentq(miss, lo, hi, xtol=1e-14, rtol=1e-13)
    return _trial(base, math.exp(log_h2), d["velocity_ratio"])


def material_case(film: str, plate: str, sphere: str, film_thickness: float, sphere_radius: float,
                  plate_thickness: float, impact_velocity: float) -> CoatedPlateCase:
    """One users' pair (MATERIAL_PAIRS) as a case."""
    e1, nu1, rho1 = FILMS[film]
    e2, nu2, rho2 = PLATES[plate]
    return CoatedPlateCase(sphere_radius=sphere_radius, sphere_density=SPHERES[sphere], film_thickness=film_thickness,
                           film_youngs_modulus=e1, film_poisson_ratio=nu1, film_density=rho1,
                           plate_thickness=plate_thickness, plate_youngs_modulus=e2, plate_poisson_ratio=nu2,
                           plate_density=rho2, impact_velocity=impact_velocity)


def descriptors(case: CoatedPlateCase) -> dict:
    """The case's DOMAIN descriptors and whether each lies inside its range ("outside": the names that do not)."""
    values = dict(modulus_ratio=case.modulus_ratio, radius_ratio=case.radius_ratio,
                  film_poisson_ratio=case.film_poisson_ratio, plate_poisson_ratio=case.plate_poisson_ratio,
                  dissipation_factor=float(dissipation_factor(case)),
                  velocity_ratio=case.require_velocity() / critical_velocity_eq61(case))
    outside = [k for k, v in values.items() if not DOMAIN[k][0] * (1 - 1e-9) <= v <= DOMAIN[k][1] * (1 + 1e-9)]
    return dict(values, outside=outside)


def design_cases() -> list[tuple[str, CoatedPlateCase]]:
    """(label, case) of the N_DESIGN design points, in the design's order."""
    return [(f"design {i:02d}", case_for(scale_point(u))) for i, u in enumerate(design_unit_points())]


def material_cases() -> list[tuple[str, CoatedPlateCase]]:
    """(label, case) of the users' pairs."""
    return [(f"{film} on {plate}, {sphere} sphere", material_case(film, plate, sphere, *geometry))
            for film, plate, sphere, *geometry in MATERIAL_PAIRS]


def all_cases() -> list[tuple[str, CoatedPlateCase]]:
    """The design's cases, then the users' pairs."""
    return design_cases() + material_cases()


def frozen_set(path: Path = FROZEN_SET) -> dict:
    """The committed validation set (the JSON `coatimpact study validation --freeze` wrote)."""
    with open(path) as fh:
        return json.load(fh)


def frozen_cases(path: Path = FROZEN_SET) -> list[tuple[str, CoatedPlateCase]]:
    """(label, case) of every point of the committed set, as frozen."""
    return [(p["label"], CoatedPlateCase(**p["case"])) for p in frozen_set(path)["points"]]


#: What the set checks, frozen with it: the quantities (the FEM's ImpactScalars field -> its name in the reports),
#: the unified model's target on them, and when an FEM point counts (its two finest levels within FEM_CONVERGED).
TARGETS = dict(
    quantities={"max_depth_plate": "d_m (sphere minus plate midplane, Zener's Eq. 4)", "restitution": "e",
                "contact_duration": "t_t", "max_force": "F_m"},
    models=["deep", "shallow", "unified", "unified-zener"],
    unified_relative_tolerance=0.02, unified_restitution_tolerance=0.02,
    fem_converged=0.01,
    statement=("every model's error at every point is reported; the unified model's target: |d_m|, |t_t|, |F_m "
               "error| <= 2 % and |e difference| <= 0.02 at every point whose FEM is converged (the change between "
               "its two finest levels <= 1 % in that quantity); a point whose FEM is not converged is reported with "
               "its FEM change, not counted for or against a model"),
)
#: The FEM of every point, frozen with it: the sizing rule of the studies (meshing.sizing.contact_fields: h0 =
#: min(2h1/FILM_CELLS, a_min/CELLS_ACROSS) of the predicted contact, the levels (contact element factor, steps per
#: predicted contact duration) coarse to fine per preset, the finest level the reference), small strain, the
#: paraboloid gap, the plate's outer edge at OUTER_FACTOR r_R (Eq. 38) of the predicted t_t (the first contact is
#: read, as in Fig. 12's study).
FEM_SETTINGS = dict(
    kinematics="small", gap="paraboloid", outer_factor=1.25, sizing="meshing.sizing.contact_fields",
    levels={"coarse": [[4, 50]], "quick": [[4, 50], [2, 100], [1, 200]], "default": [[4, 100], [2, 200], [1, 400]]},
    reference="the finest level of the preset; the three levels give the observed order",
)


def freeze_content(revision: str, date: str) -> dict:
    """The validation set as committed (FROZEN_SET): the design (seed, ranges, base), the users' materials, every
    point's label, part, descriptors and case, the targets and the FEM settings, and when and from what it was
    made."""
    points = [dict(label=label, part="design" if label.startswith("design") else "materials",
                   descriptors=descriptors(case), case=case.as_dict()) for label, case in all_cases()]
    return dict(description=("The reduced models' validation set, fixed before any model was evaluated on it "
                             "(analytic.validation_set): a Latin hypercube over the domain and users' material "
                             "pairs; the targets and the FEM settings are part of it."),
                design=dict(n=N_DESIGN, seed=DESIGN_SEED, generator="scipy.stats.qmc.LatinHypercube(d=6, "
                            "optimization='random-cd', rng=numpy.random.default_rng(seed))",
                            domain={k: list(v) for k, v in DOMAIN.items()}, base=DESIGN_BASE,
                            plate_search=list(PLATE_SEARCH)),
                materials=dict(films=FILMS, plates=PLATES, spheres=SPHERES,
                               pairs=[list(p) for p in MATERIAL_PAIRS]),
                targets=TARGETS, fem=FEM_SETTINGS, points=points,
                frozen=dict(code_revision=revision, date=date))


def write_frozen(revision: str, date: str, path: Path = FROZEN_SET) -> Path:
    """Write `freeze_content` to `path` (the committed set: done once, before any model is evaluated on it)."""
    path.write_text(json.dumps(freeze_content(revision, date), indent=1) + "\n")
    return path

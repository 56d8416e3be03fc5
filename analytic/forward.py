"""The forward models an identification inverts, and an experiment design evaluates: the four measurable impact
quantities (contact duration t_t, restitution e, maximum depth d_m, maximum force F_m) of a case, and where each
model is valid.

A forward model (`ForwardModel`) is a solver, case -> {quantity: value in SI units}, with its data read once, and
the ranges of the descriptors its contact law was fitted on (E2/E1, R/(2h1), nu1, d_m/(2h1)). FORWARD_MODELS names
them: the unified model (the contact law U1 on the FEM-tabulated plate, analytic.unified_plate), unified-zener
(Zener's Eq. 4 with U1, analytic.unified) and the paper's deep model (Eq. 2 in Zener's Eq. 4, the ODE of Eq. 15).
`parameter_bounds` turns those ranges into the bounds of an unknown film property (2h1 from R/(2h1), E1 from E2/E1).

Pure numpy/scipy; imports nothing from fem/.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable

from .case import CoatedPlateCase

#: The measurable impact quantities (SI units: s, -, m, N), the keys of `forward`'s dict.
QUANTITIES = ("contact_duration", "restitution", "max_depth", "max_force")
#: Their symbols in the text of results and refusals.
SYMBOLS = {"contact_duration": "t_t", "restitution": "e", "max_depth": "d_m", "max_force": "F_m",
           "film_thickness": "2h1", "film_youngs_modulus": "E1"}
#: The SI unit of each quantity and unknown ('' for the dimensionless restitution).
UNITS = {"contact_duration": "s", "restitution": "", "max_depth": "m", "max_force": "N", "film_thickness": "m",
         "film_youngs_modulus": "Pa"}
#: The unknowns that can be identified (fields of CoatedPlateCase).
UNKNOWNS = ("film_thickness", "film_youngs_modulus")


def unified_values(u) -> dict:
    """The four QUANTITIES of an analytic.unified.UnifiedImpact (SI units)."""
    return dict(contact_duration=u.contact_duration_si, restitution=u.restitution, max_depth=u.max_depth_si,
                max_force=u.max_force_si)


def unified_solver(film_model: str | None = None) -> Callable[[CoatedPlateCase], dict]:
    """case -> the four quantities of the unified model (analytic.unified_plate.solve_unified_plate: the law U1 fitted
    in `film_model`, default small/paraboloid, on the FEM-tabulated plate, or Mindlin's where the table does not
    cover the case), the law file read once."""
    from .unified import load_law
    from .unified_plate import solve_unified_plate
    law = load_law()
    return lambda case: unified_values(solve_unified_plate(case, setting=film_model, law=law))


def unified_zener_solver(film_model: str | None = None) -> Callable[[CoatedPlateCase], dict]:
    """case -> the four quantities of the unified-zener model (analytic.unified.solve_unified: Zener's Eq. 4 with
    the law U1 fitted in `film_model`), the law file read once."""
    from .unified import load_law, solve_unified
    law = load_law()
    return lambda case: unified_values(solve_unified(case, setting=film_model, law=law))


def deep_solver() -> Callable[[CoatedPlateCase], dict]:
    """case -> the four quantities of the deep model (Eq. 2 in Zener's Eq. 4, the ODE of Eq. 15:
    analytic.model.model_row's *_ode values)."""
    from .model import model_row, regime_models

    def solve(case: CoatedPlateCase) -> dict:
        row = model_row(case, regime_models(case)["deep"], case.require_velocity())
        return {q: row[f"{q}_ode"] for q in QUANTITIES}
    return solve


def unified_ranges(film_model: str | None = None) -> dict:
    """modulus_ratio, radius_ratio, nu1, depth_ratio: the ranges the unified law (of `film_model`) was fitted on
    (law_ranges)."""
    from .unified import law_ranges
    return law_ranges(film_model)


def deep_ranges() -> dict:
    """Eq. (63)'s fitted E2/E1, R/(2h1) (Appendix A1), Eq. (64)'s nu1 and gamma's calibration depth
    d_m/(2h1) <= 0.4 (Appendix A2): analytic.validity's ranges of the deep model."""
    from .contact import MODULUS_RATIO_RANGE, RADIUS_RATIO_RANGE, gamma2_ranges, load_coefficients
    from .validity import GAMMA_DEPTH_RATIO
    data = load_coefficients()
    nu1 = gamma2_ranges(data)[0] if data is not None else (0.21, 0.21)
    return dict(modulus_ratio=MODULUS_RATIO_RANGE, radius_ratio=RADIUS_RATIO_RANGE, nu1=nu1,
                depth_ratio=(0.0, GAMMA_DEPTH_RATIO))


@dataclass(frozen=True)
class ForwardModel:
    """A forward model: `solver()` -> a function case -> the four QUANTITIES in SI units (its data read once),
    `ranges()` -> where it is valid (modulus_ratio E2/E1, radius_ratio R/(2h1), nu1, depth_ratio d_m/(2h1)), and
    its description."""
    solver: Callable[[], Callable[[CoatedPlateCase], dict]]
    ranges: Callable[[], dict]
    text: str


#: The forward models by name: another model is registered by adding one entry.
FORWARD_MODELS = {
    "unified": ForwardModel(unified_solver, unified_ranges,
                            "unified model (the contact law U1 on the FEM-tabulated plate, analytic.unified_plate)"),
    "unified-zener": ForwardModel(unified_zener_solver, unified_ranges,
                                  "unified-zener model (Zener's Eq. 4 with the contact law U1, analytic.unified)"),
    "deep": ForwardModel(deep_solver, deep_ranges, "deep model (Eq. 2 in Zener's Eq. 4: the ODE of Eq. 15)"),
}


def forward_model(model: str, film_model: str | None = None) -> ForwardModel:
    """FORWARD_MODELS[model]; with `film_model` ('<kinematics>/<gap>' of the unified law, e.g. 'neo-hookean/sphere'),
    the unified models with the law fitted in it (the deep model is the paper's: no film model)."""
    if model not in FORWARD_MODELS:
        raise ValueError(f"model must be one of {', '.join(FORWARD_MODELS)}, got {model!r}")
    fm = FORWARD_MODELS[model]
    if film_model is None:
        return fm
    if model == "deep":
        raise ValueError("film_model applies to the unified models; the deep model (Eq. 2) has none")
    from .model import check_film_model
    check_film_model(film_model)
    return ForwardModel(functools.partial(fm.solver, film_model), functools.partial(fm.ranges, film_model),
                        f"{fm.text}, law fitted in {film_model}")


def forward(case: CoatedPlateCase, model: str = "unified", film_model: str | None = None) -> dict:
    """contact_duration [s], restitution, max_depth [m], max_force [N] of `case` by the forward model `model`
    (FORWARD_MODELS; `film_model`: forward_model)."""
    return forward_model(model, film_model).solver()(case)


def parameter_bounds(case: CoatedPlateCase, unknown: str, ranges: dict) -> tuple[float, float]:
    """(lo, hi) of an unknown where the forward model is valid: 2h1 from R/(2h1) in ranges['radius_ratio'], E1 from
    E2/E1 in ranges['modulus_ratio']."""
    if unknown == "film_thickness":
        lo, hi = ranges["radius_ratio"]
        return case.sphere_radius / hi, case.sphere_radius / lo
    lo, hi = ranges["modulus_ratio"]
    return case.plate_youngs_modulus / hi, case.plate_youngs_modulus / lo


__all__ = ["QUANTITIES", "SYMBOLS", "UNITS", "UNKNOWNS", "ForwardModel", "FORWARD_MODELS", "forward_model", "forward",
           "parameter_bounds"]

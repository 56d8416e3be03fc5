"""Axisymmetric (r, z) elasticity: the stored-energy densities W(u) and the stresses of the film and the plate.

One physical idea: every hyperelastic model here is a stored-energy density W(u) integrated with the
axisymmetric measure 2 pi r dx (`fem.problem`); residuals and tangents are its UFL derivatives,
so small strain and finite strain are a parameter, not a fork. The one model that is not
hyperelastic ("abaqus-nlgeom") gives its first Piola-Kirchhoff stress P(F) instead, and its residual
is int P : grad_axisym(v) 2 pi r dx (`residual_density`). The models, their equations and what each declares
(energy or stress, tangent, finite strain, default gap, deck counterpart) are the entries of
`fem.film_models.FILM_MODELS`; the functions here take a model's name (`KINEMATICS`) and dispatch through it. The
kinematics (F, H = F - I, eps, grad_axisym) and the round-off of the finite-strain energies: `fem.strain`.
"""
from __future__ import annotations

import math

import ufl

from .film_models import FILM_MODELS, film_model
from .strain import axisym_gradient, deformation_gradient, displacement_gradient, small_strain

#: The film and plate models' names (`fem.film_models.FILM_MODELS`, in its order): the `--kinematics` choices.
KINEMATICS = tuple(FILM_MODELS)
#: The models with a stored energy W(u) (the others give a stress: `first_piola_kirchhoff`).
HYPERELASTIC = tuple(name for name, model in FILM_MODELS.items() if model.hyperelastic)
TWO_PI = 2 * math.pi


def lame(youngs_modulus: float, poisson_ratio: float) -> tuple[float, float]:
    """(lambda, mu) of an isotropic solid."""
    mu = youngs_modulus / (2 * (1 + poisson_ratio))
    lam = youngs_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio))
    return lam, mu


def is_hyperelastic(kinematics: str) -> bool:
    """The model has a stored energy W (HYPERELASTIC); ValueError for an unknown name."""
    return film_model(kinematics).hyperelastic


def energy_of_deformation(H, lam, mu, kinematics: str):
    """W [J/m^3] of the finite-strain hyperelastic models as a function of the displacement gradient H = F - I
    (axisymmetric, `displacement_gradient`), in the terms of `fem.strain.strain_invariants` (its docstring:
    round-off)."""
    model = film_model(kinematics)
    if not model.hyperelastic:
        raise ValueError(f"kinematics {kinematics!r} ({model.description}) is not hyperelastic: it has no stored "
                         "energy W; use its stress (first_piola_kirchhoff) and residual (residual_density)")
    if not model.finite_strain:
        raise ValueError(f"kinematics {kinematics!r} is small strain: its W is of eps (energy_density), not of H")
    return model.energy(H, lam, mu)


def energy_density(u, r, lam, mu, kinematics: str):
    """Stored energy per unit reference volume [J/m^3]; ValueError for a model without one ("abaqus-nlgeom")."""
    model = film_model(kinematics)
    if model.hyperelastic and not model.finite_strain:
        return model.energy(small_strain(u, r), lam, mu)
    return energy_of_deformation(displacement_gradient(u, r), lam, mu, kinematics)


def first_piola_kirchhoff(u, r, lam, mu, kinematics: str):
    """3x3 first Piola-Kirchhoff stress P [Pa] (components (r, z, theta)); "small": the linear stress sigma(eps).

    Hyperelastic models: P = dW/dF = dW/dH (ufl.diff on H = F - I as a ufl.variable). "abaqus-nlgeom":
    P = J dW_hencky/dF, i.e. Cauchy stress sigma = P F^T / J = tau_hencky / J = D : ln V."""
    model = film_model(kinematics)
    if model.stress is not None:
        return model.stress(u, r, lam, mu)
    H = ufl.variable(displacement_gradient(u, r))
    return ufl.diff(model.energy(H, lam, mu), H)


def cauchy_stress(u, r, lam, mu, kinematics: str):
    """3x3 Cauchy stress sigma = P F^T / J [Pa] (small strain: sigma(eps))."""
    P = first_piola_kirchhoff(u, r, lam, mu, kinematics)
    if not film_model(kinematics).finite_strain:
        return P
    F = deformation_gradient(u, r)
    return P * F.T / ufl.det(F)


def residual_density(u, v, r, lam, mu, kinematics: str):
    """P(u) : grad_axisym(v) [J/m^3 per unit v]: the elastic residual density of any model; for a hyperelastic one
    it equals dW[v] (the Gateaux derivative of `energy_density`), the form `fem.problem` uses for those."""
    return ufl.inner(first_piola_kirchhoff(u, r, lam, mu, kinematics), axisym_gradient(v, r))

"""The film and plate models, each a named `FilmModel` with a declared interface, and their registry `FILM_MODELS`.

A model declares its stored energy W (or None) and its first Piola-Kirchhoff stress, whether its tangent is
symmetric and whether it is finite strain, the contact gap its runs use by default, and its material and NLGEOM flag
in a CalculiX/Abaqus deck (`calculix.options.DeckOptions`) where a deck models it. The solvers reach a model only
through `FILM_MODELS` (`fem.elasticity`, `fem.problem`, `fem.settings`, `fem.fields`), in its order
(`fem.elasticity.KINEMATICS`, the `--kinematics` choices): a new model is one entry. All models have the
small-strain limit given by (E, nu) (the paper's linear elastic film and plate, Appendix A1); the finite-strain
energies are written in H = F - I without cancellation (`fem.strain`).

- "small":       W = lam/2 tr(eps)^2 + mu eps:eps, eps_thth = u_r / r;
- "neo-hookean": compressible, W = mu/2 (I1 - 3) - mu ln J + lam/2 (ln J)^2;
- "hencky":      W = mu |ln U|^2 + lam/2 (tr ln U)^2 (logarithmic strain): Kirchhoff stress
  tau = D : ln V; the principal stretches of the (r, z) block come from the invariants of C with a
  series for the smooth function artanh(sqrt y)/sqrt y, so W stays differentiable at zero strain;
- "abaqus-nlgeom" (Abaqus-equivalent kinematics): Abaqus's linear elastic material under NLGEOM, whose CAUCHY
  stress is sigma = D : ln V for coaxial deformations without large rotation (the paper's Abaqus
  runs, Appendix A1). It is sigma = tau_hencky / J, so pointwise P = J P_hencky, P_hencky = dW_hencky/dF.
  Not hyperelastic (no stored energy; its tangent is not symmetric): `fem.elasticity.energy_density` refuses it;
- "neo-hookean-abaqus" (Abaqus-equivalent kinematics): the neo-Hookean in Abaqus's form (*HYPERELASTIC, NEO HOOKE),
  W = C10 (J^(-2/3) I1 - 3) + (J - 1)^2 / D1, C10 = mu/2, D1 = 2/K, K = lam + 2 mu/3 (isochoric and
  volumetric parts separate), beside our compressible neo-Hookean.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import ufl

from .strain import (artanh_ratio_series, deformation_gradient, displacement_gradient, expm1_remainder,
                     log1p_remainder, small_strain, strain_invariants)


@dataclass(frozen=True)
class FilmModel:
    """One film and plate model (module docstring). `energy` is W(X, lam, mu) [J/m^3] of the model's strain X: the
    displacement gradient H = F - I (finite strain, `fem.strain.displacement_gradient`) or the small strain eps
    (`fem.strain.small_strain`); None: no stored energy. `stress` is P(u, r, lam, mu) [Pa]; None: P = dW/dH of
    `energy` (a finite-strain hyperelastic model). `deck_material` and `deck_nlgeom` are the deck's
    `DeckOptions.material` and `nlgeom` (None: no deck models it)."""
    name: str
    description: str
    finite_strain: bool
    energy: Callable | None
    stress: Callable | None
    symmetric_tangent: bool
    default_gap: str
    deck_material: str | None = None
    deck_nlgeom: bool | None = None

    def __post_init__(self):
        if self.stress is None and (self.energy is None or not self.finite_strain):
            raise ValueError(f"film model {self.name!r}: without a stress of its own it needs a finite-strain energy")
        if (self.deck_material is None) != (self.deck_nlgeom is None):
            raise ValueError(f"film model {self.name!r}: a deck counterpart needs both its material and NLGEOM flag")

    @property
    def hyperelastic(self) -> bool:
        """The model has a stored energy W."""
        return self.energy is not None


def small_energy(eps, lam, mu):
    """W = lam/2 tr(eps)^2 + mu eps:eps [J/m^3] of the small strain eps."""
    return 0.5 * lam * ufl.tr(eps) ** 2 + mu * ufl.inner(eps, eps)


def small_stress(u, r, lam, mu):
    """The linear stress sigma(eps) = lam tr(eps) I + 2 mu eps [Pa] (small strain: P = sigma)."""
    eps = small_strain(u, r)
    return lam * ufl.tr(eps) * ufl.Identity(3) + 2 * mu * eps


def neo_hookean_energy(H, lam, mu):
    """W = mu/2 (tr C - 3) - mu ln J + lam/2 (ln J)^2 [J/m^3] of H = F - I, in the terms of `strain_invariants`."""
    j, t, d = strain_invariants(H)
    ln_j = j - log1p_remainder(j)                 # ln J = ln(1 + j)
    # mu/2 (tr C - 3) - mu ln J + lam/2 (ln J)^2 = mu/2 d + lam/2 (ln J)^2
    return 0.5 * mu * d + 0.5 * lam * ln_j**2


def neo_hookean_abaqus_energy(H, lam, mu):
    """W = C10 (I1bar - 3) + (J - 1)^2 / D1 [J/m^3] of H = F - I (Abaqus's NEO HOOKE), in the terms of
    `strain_invariants`."""
    j, t, d = strain_invariants(H)
    ln_j = j - log1p_remainder(j)                 # ln J = ln(1 + j)
    # Abaqus NEO HOOKE: C10 (I1bar - 3) + (J - 1)^2 / D1, I1bar = J^(-2/3) tr C; C10 = mu/2, 1/D1 = K/2.
    # With x = -2/3 ln J, J^(-2/3) = 1 + m, m = x + (e^x - 1 - x): I1bar - 3 = (1 + m)(3 + t) - 3
    # = 3 (e^x - 1 - x) + d + m t
    x = -2.0 / 3.0 * ln_j
    phi = expm1_remainder(x)
    bulk = lam + 2 * mu / 3
    return 0.5 * mu * (3 * phi + d + (x + phi) * t) + 0.5 * bulk * j**2


def hencky_energy(H, lam, mu):
    """W = mu |ln U|^2 + lam/2 (tr ln U)^2 of an axisymmetric displacement gradient H = F - I (the (r, z) block and
    the hoop strain H[2, 2]), from the principal values c1, c2 of the (r, z) block of C = I + G, G = H + H^T + H^T H:
    ln c1 + ln c2 = 2 ln det(I + H_rz), (c1 - c2)^2 = (G_rr - G_zz)^2 + 4 G_rz^2 (no O(1) term cancelled)."""
    H2 = ufl.as_matrix([[H[0, 0], H[0, 1]], [H[1, 0], H[1, 1]]])
    G = H2 + H2.T + H2.T * H2                     # C2 - I
    j2 = H[0, 0] + H[1, 1] + H[0, 0] * H[1, 1] - H[0, 1] * H[1, 0]     # det F2 - 1
    a = 2 * (j2 - log1p_remainder(j2))            # ln c1 + ln c2 = ln det C2
    y = ((G[0, 0] - G[1, 1]) ** 2 + 4 * G[0, 1] ** 2) / (2 + ufl.tr(G)) ** 2   # ((c1 - c2)/(c1 + c2))^2
    b2 = 4 * y * artanh_ratio_series(y) ** 2      # (ln c1 - ln c2)^2
    ln_cth = 2 * (H[2, 2] - log1p_remainder(H[2, 2]))
    sum_e2 = 0.25 * (0.5 * (a**2 + b2) + ln_cth**2)
    lnJ = 0.5 * (a + ln_cth)
    return mu * sum_e2 + 0.5 * lam * lnJ**2


def abaqus_nlgeom_stress(u, r, lam, mu):
    """P = J dW_hencky/dF [Pa]: Cauchy stress sigma = P F^T / J = tau_hencky / J = D : ln V."""
    H = ufl.variable(displacement_gradient(u, r))
    return ufl.det(deformation_gradient(u, r)) * ufl.diff(hencky_energy(H, lam, mu), H)


#: The film and plate models by name, in the order of the `--kinematics` choices (`fem.elasticity.KINEMATICS`).
FILM_MODELS = {m.name: m for m in (
    FilmModel("small", "linear elastic small strain, W = lam/2 tr(eps)^2 + mu eps:eps (the paper's film and plate, "
              "Appendix A1)", finite_strain=False, energy=small_energy, stress=small_stress, symmetric_tangent=True,
              default_gap="paraboloid", deck_material="elastic", deck_nlgeom=False),
    FilmModel("neo-hookean", "compressible neo-Hookean, W = mu/2 (I1 - 3) - mu ln J + lam/2 (ln J)^2",
              finite_strain=True, energy=neo_hookean_energy, stress=None, symmetric_tangent=True,
              default_gap="sphere", deck_material="neo-hooke", deck_nlgeom=True),
    FilmModel("hencky", "Hencky's logarithmic strain, W = mu |ln U|^2 + lam/2 (tr ln U)^2: Kirchhoff stress "
              "tau = D : ln V", finite_strain=True, energy=hencky_energy, stress=None, symmetric_tangent=True,
              default_gap="sphere"),
    FilmModel("abaqus-nlgeom", "Abaqus's linear elastic material under NLGEOM, Cauchy stress sigma = D : ln V = "
              "tau_hencky / J (the paper's Abaqus runs, Appendix A1)", finite_strain=True, energy=None,
              stress=abaqus_nlgeom_stress, symmetric_tangent=False, default_gap="sphere", deck_material="elastic",
              deck_nlgeom=True),
    FilmModel("neo-hookean-abaqus", "the neo-Hookean in Abaqus's form (*HYPERELASTIC, NEO HOOKE), "
              "W = C10 (J^(-2/3) I1 - 3) + (J - 1)^2 / D1, C10 = mu/2, D1 = 2/K", finite_strain=True,
              energy=neo_hookean_abaqus_energy, stress=None, symmetric_tangent=True, default_gap="sphere",
              deck_material="neo-hooke", deck_nlgeom=True))}


def film_model(kinematics: str) -> FilmModel:
    """FILM_MODELS[kinematics]; ValueError for an unknown name."""
    if kinematics not in FILM_MODELS:
        raise ValueError(f"kinematics must be one of {tuple(FILM_MODELS)}, got {kinematics!r}")
    return FILM_MODELS[kinematics]

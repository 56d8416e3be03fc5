"""The plate's response under the contact, beyond Zener's infinite Kirchhoff plate (paper Eqs. 4-7).

Zener's plate moves at the impact centre as U(t) = alpha I(t), alpha = 1/(8 sqrt(m D)) (Eq. 5): the velocity response
of an infinite Kirchhoff plate to a point force. Two things that matter for a plate a few contact radii thick are
missing from it, and this module supplies both, for a load of radius a (the contact's):

1. The dynamic response of the plate midplane, by Mindlin's plate theory (shear deformation and rotary inertia;
   R. D. Mindlin, "Influence of rotatory inertia and shear on flexural motions of isotropic, elastic plates",
   J. Appl. Mech. 18 (1951) 31-38; used for a sphere on a bare plate by Boettcher, Russell and Mueller, IJSS 2017).
   For the infinite plate, Hankel-transformed in r (wavenumber k), the deflection w and the rotation psi obey

       m w'' + s (k^2 w - k psi) = q(k),        J psi'' + (D k^2 + s) psi - s k w = 0,                    (P1)

   m = 2 rho1 h1 + 2 rho2 h2 (Eq. 5), D the exact bending stiffness of the bonded film and plate (Eq. 6 is its
   approximation with the neutral plane at the plate's midplane), shear stiffness s = kappa^2 G2 2h2 (kappa^2 = pi^2/12, Mindlin),
   rotary inertia J = rho2 (2h2)^3/12. The midplane deflection at the axis under a force step F H(t) is

       w(0, t) = F int_0^inf q^(k) sum_j phi_j^2 (1 - cos w_j t)/w_j^2 k dk / (2 pi)                      (P2)

   over the two branches j (mass-normalised modes phi_j of (P1)), with the load's transform q^ (the parabolic
   pressure p0 (1 - r^2/a^2): q^ = 8 J2(ka)/(ka)^2). With s -> inf, J -> 0 and a -> 0, (P2) is Zener's
   w = F t / (8 sqrt(m D)) (Eq. 5) exactly; `mindlin_step_response(..., shear=False)` is that Kirchhoff limit.

2. The static compliance near the contact, the part of the depth the contact law already holds. The unified law
   (analytic.unified, Eq. U1) was fitted to static indentations of the film on a substrate of thickness
   CALIBRATION_SUBSTRATE_FACTOR * a_max (a_max = sqrt(2 R 0.4 2h1)), bottom fixed, with the depth measured from the
   fixed bottom. The impact's depth is Zener's (Eq. 4): the sphere minus the plate midplane. So the law's depth holds
   the calibration substrate's compression w_c, which the plate does not have, and lacks the compression of the
   plate's upper half (top minus midplane) w_u, which the compared depth holds:

       depth = delta_law(F) - w_c(F) + w_u(F),                                                              (P3)

   both from linear elasticity of an isotropic layer bonded to a rigid base under the same parabolic load
   (Burmister's layered system, D. M. Burmister, J. Appl. Phys. 16 (1945) 89-94, solved by Hankel transforms, I. N.
   Sneddon, Fourier Transforms, 1951), w_u for the plate of thickness 2h2 (top minus midplane). Limits (tests): a
   thin layer compresses as p H/(lambda + 2 mu) (uniaxial strain), a thick one as Boussinesq's half-space.

3. The exact response of the bare plate, tabulated once by the axisymmetric elastodynamic FEM (fem.plate_kernel,
   written by `coatimpact plate-kernel` to analytic/data/plate_kernel.json with its convergence evidence): the axis
   displacement of the top surface and of the midplane under the parabolic load step, w E2 2h2 / F against
   tau = t c / 2h2 (c = sqrt(E2/rho2)), for load radii a/2h2 and Poisson ratios nu2. `tabulated_step_response`
   interpolates it (bicubic splines in ln(a/2h2) and tau, an interpolating spline across nu2; KernelTable), adds the film's effect on the plate (4) and
   takes the film's thickening (5) from the top's response, and
   beyond the table's tau_max continues the midplane with Mindlin's bare plate (the top-minus-midplane part held),
   from the table's end values without their ringing (a line fitted over the last TAIL_WINDOW of tau).
   With it the depth needs only the calibration substrate out of the law (w_c of P3): the upper half's compression
   is in the top-minus-midplane response itself.

4. The film's effect on the plate: the laminate's response minus Mindlin's bare plate's (P2). The contact problem is
   split exactly in two: (a) the film on a rigid base under the contact pressure (Burmister's layer again,
   `film_tractions`: T_n, T_s, the normal and the outward shear traction the film puts on the base per unit
   pressure; T_n(0) = 1, T_s ~ k 2h1 nu1/(1 - nu1) as k -> 0, the laterally constrained film), whose base does not
   move; (b) the bonded film and plate loaded at their interface z = -h2 by those tractions. (b) is solved as one
   first-order shear-deformation laminate (J. M. Whitney and N. J. Pagano, "Shear deformation in heterogeneous
   anisotropic plates", J. Appl. Mech. 37 (1970) 1031-1036): with z down from the plate's midplane (the film on top,
   z in [-h2 - 2h1, -h2]), u_r = u + z psi, u_z = w, and for each layer Q = E/(1 - nu^2),

       A, B, D = sum Q int (1, z, z^2) dz,   I0, I1, I2 = sum rho int (1, z, z^2) dz,   s = kappa^2 sum G 2h

   (Mindlin's kappa^2 = pi^2/12 applied to the laminate, an approximation: Whitney and Pagano discuss the shear factor
   of laminates), and the Hankel-transformed motion of (w, u, psi) is M x'' + K(k) x = f,
   M = [[I0, 0, 0], [0, I0, I1], [0, I1, I2]], K = [[s k^2, 0, -s k], [0, A k^2, B k^2], [-s k, B k^2, D k^2 + s]]
   (P1 with the in-plane motion, which the film's offset couples to the bending through B and I1). Three branches
   (flexural, thickness-shear, extensional); the deflection under a force step is (P2) with phi_j^2 replaced by
   phi_wj (phi_j . f), and the interface tractions give f = q^ (T_n, T_s, -h2 T_s) (virtual work of a radial traction
   at z = -h2 on u + z psi). The plate's midplane moves only in (b).
   Checked against the FEM of the coated plate under the load step (tests/test_plate_model.py).

5. The film's thickening by the plate's strain. In (a) the film's base does not strain, as the law's calibration
   substrate (thick, strained only locally under the load) nearly does not; in (b) the film is strained in-plane as
   the laminate bends and stretches. A film of in-plane dilatation e, free of normal stress beyond (a)'s, changes its
   thickness by -2h1 nu1/(1 - nu1) e (plane stress); under the contact e < 0 at the film's level, so the film thickens
   and the sphere meets it earlier: the top response the law's film rests on is H_top minus this thickening, with e
   of (b) at the film's mid-thickness z_c = -(h2 + h1) (e is linear in z), e~ = k (u~ + z_c psi~), at the axis
   (`film_responses`). Checked against the FEM: the coated plate's film compression less the same film's on the
   calibration substrate (tests/test_plate_model.py).
Pure numpy/scipy; imports nothing from fem/.
"""
from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.special import j0, j1

from .case import CoatedPlateCase, conway_contact_radius
from .plate import bending_stiffness_exact, mass_per_area
from .validity import GAMMA_DEPTH_RATIO

#: Mindlin's shear coefficient kappa^2 = pi^2/12 (Mindlin 1951: the thickness-shear frequency of the exact theory).
SHEAR_COEFFICIENT = math.pi**2 / 12.0
#: The unified law's calibration substrate: thickness = factor * sqrt(2 R depth_ratio 2h1), bottom fixed, the depth
#: ratio gamma's calibration depth (Appendix A2); calibration.cases builds its static cases from these two.
CALIBRATION_SUBSTRATE_FACTOR = 3.0
CALIBRATION_SUBSTRATE_DEPTH_RATIO = GAMMA_DEPTH_RATIO
#: Wavenumber quadrature: points per (P2) integral, and its range in units of 1/a (above) and of the flexural
#: wavenumber of the longest time (below).
WAVENUMBERS = 600
WAVENUMBER_SPAN = (1e-3, 300.0)
#: Quadrature of the static layer integrals (P3): this many points log-spaced over 1e-2/max(a, H) .. 400/min(a, H)
#: (about 600 a decade for H/a between 1/100 and 100: the load's transform oscillates with period 2 pi/a in k, a thin
#: layer needs the density to its end); a fixed count keeps the result smooth in a and H.
LAYER_WAVENUMBERS = 4000


def load_transform(k, load_radius: float) -> np.ndarray:
    """q^(k) / F for the parabolic pressure p0 (1 - r^2/a^2) of total force F: 8 J2(ka)/(ka)^2 (-> 1 as k -> 0)."""
    x = np.asarray(k, float) * load_radius
    small = x < 1e-2
    safe = np.where(small, 1.0, x)
    j2 = 2.0 * j1(safe) / safe - j0(safe)                 # J2 by the recurrence (j0, j1 are cheaper than jv)
    return np.where(small, 1.0 - x**2 / 12.0 + x**4 / 384.0, 8.0 * j2 / safe**2)


def _layer_families(k: np.ndarray, thickness: float, z: float, lam: float, mu: float):
    """Hankel-space displacements (U: order 1 of u_r, W: order 0 of u_z; z down from the top) and the tractions
    (sigma_zz, sigma_rz) of the four homogeneous solutions of Navier's equations, each bounded in the layer: two
    decaying from the top, (a + b kz) e^(-kz), two from the bottom in zeta = H - z. Shape (k, 4) each."""
    k0 = 3.0 - 4.0 * lam / (2.0 * (lam + mu))        # 3 - 4 nu
    f, g = np.exp(-k * z), np.exp(-k * (thickness - z))
    kz, kzeta = k * z, k * (thickness - z)
    U = np.stack([f, kz * f, g, kzeta * g], -1)
    W = np.stack([f, (k0 + kz) * f, -g, -(k0 + kzeta) * g], -1)
    dU = np.stack([-k * f, k * (1 - kz) * f, k * g, k * (kzeta - 1) * g], -1)
    dW = np.stack([-k * f, k * (1 - k0 - kz) * f, -k * g, -k * (k0 - 1 + kzeta) * g], -1)
    kk = k[:, None]
    return U, W, lam * (kk * U + dW) + 2 * mu * dW, mu * (dU - kk * W)


def _pressed_layer(k: np.ndarray, thickness: float, youngs_modulus: float, poisson_ratio: float):
    """(lambda, mu, c): the Lame constants and the coefficients (k, 4) of _layer_families' solutions for a layer
    bonded to a rigid base (u = 0 at the bottom) under a unit normal pressure of wavenumber k on its free top."""
    lam = youngs_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio))
    mu = youngs_modulus / (2 * (1 + poisson_ratio))
    _, _, s0, t0 = _layer_families(k, thickness, 0.0, lam, mu)
    UH, WH, _, _ = _layer_families(k, thickness, thickness, lam, mu)
    rhs = np.zeros((len(k), 4, 1))
    rhs[:, 0, 0] = -1.0                                # sigma_zz = -p^ (compressive), sigma_rz = 0 on top
    return lam, mu, np.linalg.solve(np.stack([s0, t0, UH, WH], -2), rhs)[..., 0]


def layer_axis_compliance(load_radius: float, thickness: float, youngs_modulus: float, poisson_ratio: float,
                          depths=(0.0,)) -> np.ndarray:
    """u_z / F [m/N] at the axis, at `depths` below the top, of an isotropic layer of `thickness` bonded to a rigid
    base (u = 0 at the bottom) under the parabolic pressure of radius `load_radius` (module docstring, P3)."""
    for name, v in (("load_radius", load_radius), ("thickness", thickness), ("youngs_modulus", youngs_modulus)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be finite and > 0, got {v!r}")
    if not -1.0 < poisson_ratio < 0.5:
        raise ValueError(f"poisson_ratio must lie in (-1, 0.5), got {poisson_ratio!r}")
    lo, hi = 1e-2 / max(load_radius, thickness), 400.0 / min(load_radius, thickness)
    k = np.geomspace(lo, hi, LAYER_WAVENUMBERS)
    lam, mu, c = _pressed_layer(k, thickness, youngs_modulus, poisson_ratio)
    q = load_transform(k, load_radius) / (2 * np.pi)   # p^ = F q^/(2 pi); u_z(0, z) = int W k dk
    out = []
    for z in depths:
        W = np.sum(_layer_families(k, thickness, float(z), lam, mu)[1] * c, -1)
        out.append(np.trapezoid(W * q * k * k, np.log(k)))
    return np.asarray(out)


def calibration_substrate_thickness(case: CoatedPlateCase) -> float:
    """The thickness of the unified law's calibration substrate for this film and sphere (module docstring, P3)."""
    return CALIBRATION_SUBSTRATE_FACTOR * conway_contact_radius(
        case.sphere_radius, CALIBRATION_SUBSTRATE_DEPTH_RATIO * case.film_thickness)


def substrate_compliance(case: CoatedPlateCase, load_radius: float) -> float:
    """w_c/F [m/N] of (P3): the calibration substrate's top compression under the parabolic load of radius
    `load_radius` (the part of the law's depth that the plate does not have)."""
    return float(layer_axis_compliance(load_radius, calibration_substrate_thickness(case), case.plate_youngs_modulus,
                                       case.plate_poisson_ratio)[0])


def upper_half_compliance(case: CoatedPlateCase, load_radius: float) -> float:
    """w_u/F [m/N] of (P3): the plate's upper-half compression (top minus midplane at the axis, bottom fixed)."""
    top, mid = layer_axis_compliance(load_radius, case.plate_thickness, case.plate_youngs_modulus,
                                     case.plate_poisson_ratio, (0.0, case.h2))
    return float(top - mid)


def mindlin_modes(case: CoatedPlateCase, k: np.ndarray, shear: bool = True):
    """(omega^2, phi_w^2) of (P1), shape (branches, k): the flexural and (shear=True) the thickness-shear branch,
    phi_w the deflection entry of the mass-normalised mode. shear=False: Kirchhoff's plate (one branch). D: the
    bonded film and plate's exact bending stiffness (analytic.plate.bending_stiffness_exact; Eq. 6 approximates it),
    m of Eq. (5); the shear stiffness and the rotary inertia are the plate's."""
    m, D = mass_per_area(case), bending_stiffness_exact(case)
    if not shear:
        return (D * k**4 / m)[None], np.full((1, len(k)), 1.0 / m)
    s = SHEAR_COEFFICIENT * case.plate_youngs_modulus / (2 * (1 + case.plate_poisson_ratio)) * case.plate_thickness
    J = case.plate_density * case.plate_thickness**3 / 12.0
    b = m * (D * k**2 + s) + J * s * k**2
    c = s * D * k**4
    root = np.sqrt(b * b - 4.0 * m * J * c)
    w2 = np.stack([2.0 * c / (b + root), (b + root) / (2.0 * m * J)])
    vw, vpsi = s * k, s * k**2 - m * w2
    return w2, vw**2 / (m * vw**2 + J * vpsi**2)


def film_tractions(case: CoatedPlateCase, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T_n, T_s) of (4): the normal traction (order-0 transform) and the outward shear traction (order 1) that the
    film (2h1, E1, nu1), bonded to a rigid base, puts on the base per unit normal pressure of wavenumber k on its top
    (Burmister's layer, _layer_families)."""
    H = case.film_thickness
    lam, mu, c = _pressed_layer(k, H, case.film_youngs_modulus, case.film_poisson_ratio)
    _, _, sH, tH = _layer_families(k, H, H, lam, mu)
    return -np.sum(sH * c, -1), -np.sum(tH * c, -1)     # on the base (normal -z): t = -sigma . e_z


def laminate_constants(case: CoatedPlateCase) -> dict:
    """A, B, D, I0, I1, I2 and s of (4) about the plate's midplane (z down, the film on top)."""
    h1, h2 = case.h1, case.h2
    layers = ((case.plate_youngs_modulus, case.plate_poisson_ratio, case.plate_density, -h2, h2),
              (case.film_youngs_modulus, case.film_poisson_ratio, case.film_density, -h2 - 2.0 * h1, -h2))

    def moment(value, n):
        return sum(value(E, nu, rho) * (b ** (n + 1) - a ** (n + 1)) / (n + 1) for E, nu, rho, a, b in layers)

    A, B, D = (moment(lambda E, nu, rho: E / (1 - nu**2), n) for n in range(3))
    I0, I1, I2 = (moment(lambda E, nu, rho: rho, n) for n in range(3))
    s = SHEAR_COEFFICIENT * moment(lambda E, nu, rho: E / (2 * (1 + nu)), 0)
    return dict(A=A, B=B, D=D, I0=I0, I1=I1, I2=I2, s=s)


def laminate_modes(case: CoatedPlateCase, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(omega^2, phi) of (4): shape (k, 3) and (k, 3 dof (w, u, psi), 3 branches), phi mass-normalised."""
    c = laminate_constants(case)
    M = np.array([[c["I0"], 0.0, 0.0], [0.0, c["I0"], c["I1"]], [0.0, c["I1"], c["I2"]]])
    Li = np.linalg.inv(np.linalg.cholesky(M))
    K = np.zeros((len(k), 3, 3))
    K[:, 0, 0] = c["s"] * k**2
    K[:, 0, 2] = K[:, 2, 0] = -c["s"] * k
    K[:, 1, 1] = c["A"] * k**2
    K[:, 1, 2] = K[:, 2, 1] = c["B"] * k**2
    K[:, 2, 2] = c["D"] * k**2 + c["s"]
    w2, V = np.linalg.eigh(Li[None] @ K @ Li.T[None])
    return w2, np.einsum("ij,kjm->kim", Li.T, V)


@dataclass(frozen=True)
class WavenumberGrid:
    """The quadrature of (P2) for several loads on one grid: `count` points up to WAVENUMBER_SPAN[1]/`radius` (the
    smallest load's) whatever the load's radius, so that the loads' quadrature errors are the same (smooth in the
    radius: analytic.unified_plate interpolates responses across radii). A plain count: the grid of the load's own
    radius."""
    count: int
    radius: float


def _wavenumbers(case: CoatedPlateCase, load_radius: float, t_max: float,
                 wavenumbers: "int | WavenumberGrid") -> np.ndarray:
    """The quadrature wavenumbers of (P2): from the flexural wavelength reached at t_max to WAVENUMBER_SPAN[1]/a (a
    the load's radius, or a WavenumberGrid's)."""
    lo, hi = WAVENUMBER_SPAN
    if isinstance(wavenumbers, WavenumberGrid):
        load_radius, wavenumbers = wavenumbers.radius, wavenumbers.count
    return np.geomspace(lo * (mass_per_area(case) / bending_stiffness_exact(case)) ** 0.25 / math.sqrt(t_max),
                        hi / load_radius, wavenumbers)


def _mindlin_terms(case: CoatedPlateCase, load_radius: float, t_max: float, shear: bool,
                   wavenumbers: "int | WavenumberGrid"):
    """(amplitudes, omega) of (P2) for one plate, both branches side by side."""
    k = _wavenumbers(case, load_radius, t_max, wavenumbers)
    w2, phi2 = mindlin_modes(case, k, shear)
    weight = np.gradient(np.log(k)) * k * k * load_transform(k, load_radius) / (2 * np.pi)
    return (weight * phi2 / w2).ravel(), np.sqrt(w2).ravel()


def _laminate_terms(case: CoatedPlateCase, load_radius: float, t_max: float,
                    wavenumbers: "int | WavenumberGrid") -> list:
    """[(amplitudes, omega)] of (4) for the coated plate, per branch, of the deflection, phi_wj (phi_j . f) /
    omega_j^2, and of the in-plane dilatation at the film's mid-thickness z_c (order 0), k (phi_uj + z_c phi_psij)
    (phi_j . f) / omega_j^2 (5)."""
    k = _wavenumbers(case, load_radius, t_max, wavenumbers)
    w2, phi = laminate_modes(case, k)
    normal, shear = film_tractions(case, k)
    q = load_transform(k, load_radius)
    zc = -(case.h2 + case.h1)                      # the film's mid-thickness (the dilatation's level, 5)
    f = np.stack([q * normal, q * shear, -case.h2 * q * shear], -1)    # the interface tractions of (4)
    modal = np.einsum("kim,ki->km", phi, f) / w2 * (np.gradient(np.log(k)) * k * k / (2 * np.pi))[:, None]
    omega = np.sqrt(w2).T.ravel()
    return [((phi[:, 0, :] * modal).T.ravel(), omega),
            ((k[:, None] * (phi[:, 1, :] + zc * phi[:, 2, :]) * modal).T.ravel(), omega)]


def _step_sums(terms, dt: float, count: int, offset: float) -> np.ndarray:
    """sum_i g_i (1 - cos(omega_i t_m)) at t_m = (m + offset) dt for each (g, omega) of `terms`, shape
    (len(terms), count). The cosines follow the recurrence cos((m+1)x) = 2 cos(x) cos(mx) - cos((m-1)x) (no
    transcendental call per time; its round-off grows like m eps), all rows' frequencies in one array, each
    frequency array (the same object in several terms) once."""
    blocks, starts = [], {}
    for _, omega in terms:
        if id(omega) not in starts:
            starts[id(omega)] = sum(len(b) for b in blocks)
            blocks.append(omega)
    x = np.concatenate(blocks) * dt
    G = np.zeros((len(terms), len(x)))
    for i, (g, omega) in enumerate(terms):
        G[i, starts[id(omega)]:starts[id(omega)] + len(g)] = g
    out = np.empty((len(terms), count))
    before, now, twice = np.cos(x * (offset - 1.0)), np.cos(x * offset), 2.0 * np.cos(x)
    total = G.sum(axis=1)
    for m in range(count):
        out[:, m] = total - G @ now
        before, now = now, twice * now - before
    return out


def _check_times(load_radius: float, dt: float, count: int, offset: float) -> None:
    if not (load_radius > 0 and dt > 0 and count >= 1 and offset >= 0):
        raise ValueError(f"need load_radius > 0, dt > 0, count >= 1, offset >= 0; got {load_radius!r}, {dt!r}, "
                         f"{count!r}, {offset!r}")


def _span(dt: float, count: int, offset: float, span: float | None) -> float:
    return span or ((count - 1 + offset) * dt if count > 1 or offset > 0 else dt)


def mindlin_step_response(case: CoatedPlateCase, load_radius: float, dt: float, count: int, shear: bool = True,
                          wavenumbers: int = WAVENUMBERS, offset: float = 0.5, span: float | None = None) -> np.ndarray:
    """w(0, t) / F [m/N] of the plate midplane under a force step of the parabolic load (P2), at the `count` times
    t_m = (m + offset) dt (_step_sums). `span` [s] (default: the last time) sets the wavenumber grid's lower end; a
    caller whose count jumps with its inputs passes a span that does not, so that the result stays smooth.
    `wavenumbers`: the grid's points, or a WavenumberGrid (also its upper end)."""
    _check_times(load_radius, dt, count, offset)
    t_max = _span(dt, count, offset, span)
    return _step_sums([_mindlin_terms(case, load_radius, t_max, shear, wavenumbers)], dt, count, offset)[0]


def film_responses(case: CoatedPlateCase, load_radius: float, dt: float, count: int, wavenumbers: int = WAVENUMBERS,
                   offset: float = 0.5, span: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(effect, thickening, bare) / F [m/N] under the contact's force step at t_m = (m + offset) dt: the film's effect
    on the midplane deflection (4: the laminate under the load the film passes on, minus Mindlin's bare plate under
    the parabolic load), the film's thickening at the axis (5: -2h1 nu1/(1 - nu1) times the laminate's in-plane
    dilatation at the film's mid-thickness) and that bare plate's deflection (P2)."""
    _check_times(load_radius, dt, count, offset)
    t_max = _span(dt, count, offset, span)
    coated, dilatation, plain = _step_sums([*_laminate_terms(case, load_radius, t_max, wavenumbers),
                                            _mindlin_terms(bare(case), load_radius, t_max, True, wavenumbers)],
                                           dt, count, offset)
    nu = case.film_poisson_ratio
    return coated - plain, -case.film_thickness * nu / (1.0 - nu) * dilatation, plain


#: The FEM table is used down to its smallest load radius over this factor (the small-load asymptote, KernelTable.responses).
SMALL_LOAD_EXTENSION = 4.0
#: The span of tau (t c/2h2) at the end of the FEM table over which its responses are averaged (a least-squares line)
#: before Mindlin's plate continues them: several periods of the thickness modes (tau of about 2 to 3), whose ringing a
#: continuation from the last value would hold as an offset at every later time, different for every load radius.
TAIL_WINDOW = 20.0
#: The FEM table of the bare plate's step response (module docstring, 3).
KERNEL_TABLE = Path(__file__).resolve().parent / "data" / "plate_kernel.json"


@dataclass(frozen=True)
class KernelTable:
    """The FEM table as smooth surfaces: per Poisson ratio, bicubic splines over (ln(a/2h2), tau) of the midplane's
    f_mid and of the local part (f_top - f_mid) a/2h2 (nearly constant in a for small loads), both 0 at tau = 0; a
    spline (not piecewise-linear) interpolation keeps the model smooth in the case's parameters (its derivatives are
    what `coatimpact identify` propagates)."""
    radius_ratios: tuple
    tau_max: float
    surfaces: dict          # f"{nu:g}" -> (mid spline, local spline)
    data: dict

    @classmethod
    def of(cls, data: dict) -> "KernelTable":
        from scipy.interpolate import RectBivariateSpline
        ratios = np.asarray(data["radius_ratios"], float)
        tau = np.r_[0.0, np.asarray(data["tau"], float)]
        surfaces = {}
        for nu, rows in data["poisson_ratios"].items():
            top, mid = (np.asarray(rows[k], float) for k in ("top", "middle"))
            mid0 = np.column_stack([np.zeros(len(ratios)), mid])
            local0 = np.column_stack([np.zeros(len(ratios)), (top - mid) * ratios[:, None]])
            surfaces[nu] = tuple(RectBivariateSpline(np.log(ratios), tau, v, kx=min(3, len(ratios) - 1), ky=3)
                                 for v in (mid0, local0))
        return cls(tuple(ratios), float(tau[-1]), surfaces, data)

    @property
    def poisson_ratios(self) -> np.ndarray:
        """The tabulated nu2, ascending."""
        return np.array(sorted(float(k) for k in self.surfaces))

    def covers(self, case: CoatedPlateCase, ratio: float) -> bool:
        """The case's nu2 lies within the tabulated range (interpolated between, `responses`) and the load radius
        a/2h2 = ratio within the table's (down to the small-load extension)."""
        nus = self.poisson_ratios
        return (nus[0] - 1e-9 <= case.plate_poisson_ratio <= nus[-1] + 1e-9
                and self.radius_ratios[0] / SMALL_LOAD_EXTENSION <= ratio <= self.radius_ratios[-1])

    def poisson_key(self, case: CoatedPlateCase) -> str | None:
        """The table's key of the case's nu2 where it is a tabulated one, else None (then `responses` interpolates)."""
        return next((k for k in self.surfaces if abs(float(k) - case.plate_poisson_ratio) < 1e-9), None)

    def responses(self, case: CoatedPlateCase, ratio: float, tau: np.ndarray,
                  exclude: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(f_mid, f_top - f_mid) at a/2h2 = ratio and the times tau (<= tau_max); ValueError where the table does not
        cover the case. Below the smallest radius: the small-load asymptote (the midplane's response no longer depends
        on a, the local part is Boussinesq's ~ F/(E a)), the smallest radius's surfaces with the local part scaled.
        A nu2 between the tabulated ones: the interpolating spline through the tabulated nu2 (cubic, not-a-knot,
        where four or more are tabulated; the table's `interpolation` entry states its error). `exclude`: leave that nu2 out (that check)."""
        lo, hi = self.radius_ratios[0], self.radius_ratios[-1]
        if not self.covers(case, ratio):
            raise ValueError(f"the FEM plate table covers nu2 in [{self.poisson_ratios[0]:g}, "
                             f"{self.poisson_ratios[-1]:g}] and a/2h2 in [{lo / SMALL_LOAD_EXTENSION:g}, {hi:g}]; "
                             f"the case has nu2 = {case.plate_poisson_ratio:g}, a/2h2 = {ratio:.4g}")
        x = np.full(len(tau), math.log(max(ratio, lo)))
        key = self.poisson_key(case)
        if key is not None and key != exclude:
            mid, local = (spline.ev(x, tau) for spline in self.surfaces[key])
            return mid, local / ratio
        from scipy.interpolate import make_interp_spline
        keys = sorted((k for k in self.surfaces if k != exclude), key=float)
        nus = np.array([float(k) for k in keys])
        values = np.array([[spline.ev(x, tau) for spline in self.surfaces[k]] for k in keys])   # (nu, 2, tau)
        at = make_interp_spline(nus, values, k=min(3, len(nus) - 1), axis=0)(case.plate_poisson_ratio)
        return at[0], at[1] / ratio


@functools.lru_cache(maxsize=4)
def _read_table(path: str, modified_ns: int, size: int) -> KernelTable:
    with open(path) as fh:
        return KernelTable.of(json.load(fh))


def load_kernel_table(path: str | Path | None = None) -> KernelTable | None:
    """The FEM table (module docstring, 3) as a KernelTable, or None if there is none (read once per file version)."""
    p = Path(path or KERNEL_TABLE)
    if not p.exists():
        return None
    st = p.stat()
    return _read_table(str(p.resolve()), st.st_mtime_ns, st.st_size)


def bare(case: CoatedPlateCase) -> CoatedPlateCase:
    """The plate without its film (a film of the plate's material, 1e-9 of its thickness), for Mindlin's plate."""
    return case.with_(film_thickness=case.plate_thickness * 1e-9, film_youngs_modulus=case.plate_youngs_modulus,
                      film_poisson_ratio=case.plate_poisson_ratio, film_density=case.plate_density)


def tabulated_step_response(case: CoatedPlateCase, load_radius: float, dt: float, count: int, offset: float = 0.5,
                            table: "KernelTable | None" = None, wavenumbers: int = WAVENUMBERS,
                            span: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(top, midplane) axis displacement / F [m/N] of the coated plate under the parabolic load step of radius
    `load_radius`, at t_m = (m + offset) dt (module docstring, 3). ValueError where the table does not cover the case
    or there is none."""
    table = table if table is not None else load_kernel_table()
    if table is None:
        raise ValueError(f"no FEM plate table at {KERNEL_TABLE} (run `coatimpact plate-kernel --promote`)")
    T, E2 = case.plate_thickness, case.plate_youngs_modulus
    tau = (np.arange(count) + offset) * dt * math.sqrt(E2 / case.plate_density) / T
    late = tau > table.tau_max
    f_mid, f_local = (f / (E2 * T) for f in table.responses(case, load_radius / T, np.minimum(tau, table.tau_max)))
    film, thickening, plain = film_responses(case, load_radius, dt, count, wavenumbers, offset, span)
    if late.any():          # Mindlin's bare plate from the table's end on, the local part held
        window = np.linspace(table.tau_max - TAIL_WINDOW, table.tau_max, 201)
        end_mid, end_local = (_line_end(window, f / (E2 * T), table.tau_max)
                              for f in table.responses(case, load_radius / T, window))
        f_local[late] = end_local
        f_mid[late] = plain[late] - _line_end(tau, plain, table.tau_max) + end_mid
    return f_mid + f_local + film - thickening, f_mid + film


def _line_end(tau: np.ndarray, y: np.ndarray, end: float) -> float:
    """y at tau = `end` by the least-squares line through the samples with tau in [end - TAIL_WINDOW, end]: the end
    value of a response without its thickness modes' ringing (linear interpolation where fewer than 3 samples)."""
    sel = (tau >= end - TAIL_WINDOW) & (tau <= end)
    if sel.sum() < 3:
        return float(np.interp(end, tau, y))
    slope, intercept = np.polyfit(tau[sel] - end, y[sel], 1)
    return float(intercept)

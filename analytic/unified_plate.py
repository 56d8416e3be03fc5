"""The unified impact model with the plate's own response: the unified law (Eq. U1) on the plate under the contact.

analytic.unified solves Zener's Eq. (4), the depth driven by the plate velocity U' = alpha F of an infinite Kirchhoff
plate (Eq. 5). Here the plate's displacements under the contact are convolutions of the contact-force history with
the plate's step responses, and the depth is split as the law was measured (analytic.plate_response, P1-P3 and 3):

    m_s z'' = -F,   F = F_law(delta)  (Eq. U1),                                                          (M1)
    z = delta - w_c F + w_top(t),   depth = z - w_mid(t),   w(t) = int_0^t H(t - tau) dF(tau),            (M2)

z the sphere displacement, delta the law's depth, w_c the compression of the law's calibration substrate (P3),
w_top and w_mid the plate's axis displacements at its top surface and its midplane, depth Zener's (sphere minus
midplane, Eq. 4; the compared depth of the dynamic FEM). The step responses H are those of the parabolic load of the
contact radius a = sqrt(2 R delta_m) (Conway's deep-contact radius at the maximum depth, iterated) for `plate`:
- "table" (the unified model): the bare plate's exact responses, tabulated by the dynamic FEM, plus the film's
  effect (the bonded laminate under the load the film passes on, minus Mindlin's bare plate) and less the film's
  thickening by the laminate's strain (analytic.plate_response, 3 to 5); "mindlin" where the table does not reach;
- "mindlin": H_mid of Mindlin's plate (P2) and H_top = H_mid + w_u, the static upper-half compression (P3);
- "kirchhoff": the same without shear and rotary inertia; "rigid": no plate response and no split.
The limits: a rigid plate is the law alone, energy conserving (e = 1, d_m of int F = m_s V0^2/2); Kirchhoff's plate
without the split (compliance_split=False) with a -> 0 is Zener's Eq. (4) (analytic.unified.solve_unified).

Time stepping: velocity Verlet for the sphere (second order, symplectic: the rigid plate conserves energy to
O(dt^2)); the force increment of each step acts from its midpoint, w_{n+1} = sum_j H(t_{n+1} - t_{j-1/2}) dF_j, so the
step's own increment enters through H(dt/2) and the law is solved for delta by Newton at every step. Separation:
the first step whose force-free law depth is <= 0; t_t and e = -v_s(t_t)/V0 (Eq. 53) by quadratic interpolation.

Pure numpy/scipy; imports nothing from fem/.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .case import CoatedPlateCase, conway_contact_radius
from .fits import shallow_contact_duration, shallow_max_depth
from .plate import dissipation_factor, shallow_time_scale, time_scale
from .plate_response import (WAVENUMBERS, load_kernel_table, mindlin_step_response, substrate_compliance,
                             tabulated_step_response, upper_half_compliance)
from .unified import UnifiedImpact, UnifiedLaw, impact_row

#: The plate models: the FEM table of the bare plate with the film's effect (plate_response, 3 to 5), Mindlin's
#: plate (P1, P2), Kirchhoff's (P1 without shear and rotary inertia), a rigid plate.
PLATES = ("table", "mindlin", "kirchhoff", "rigid")


@dataclass(frozen=True)
class PlateModelSettings:
    """Numerics and physics switches of `solve_unified_plate` (the defaults are the unified model)."""
    plate: str = "table"            # PLATES; "table" falls back to "mindlin" where the FEM table does not cover the case
    compliance_split: bool = True   # (P3): the law's calibration substrate out, the plate's upper half in
    steps_per_contact: int = 400    # dt = t_t / steps_per_contact, t_t of the pass before
    max_contact_factor: float = 30.0  # give up when no separation by this many times the Hertz estimate of t_t
    wavenumbers: int = WAVENUMBERS  # quadrature points of (P2)
    radius_iterations: int = 2      # passes, each with the load radius from the previous one's maximum depth
    kernel_table: str | None = None  # the FEM plate table file (None: the package's, analytic/data/plate_kernel.json)

    def __post_init__(self):
        if self.plate not in PLATES:
            raise ValueError(f"plate must be one of {PLATES}, got {self.plate!r}")
        if self.steps_per_contact < 50 or self.wavenumbers < 50 or self.radius_iterations < 1:
            raise ValueError(f"need steps_per_contact >= 50, wavenumbers >= 50, radius_iterations >= 1; got "
                             f"{self.steps_per_contact}, {self.wavenumbers}, {self.radius_iterations}")
        if not self.max_contact_factor > 2:
            raise ValueError(f"max_contact_factor must be > 2, got {self.max_contact_factor!r}")


@dataclass(frozen=True)
class History:
    """One time-stepped impact (SI): times, sphere displacement and velocity, force, compared depth, the law's depth,
    the step of separation (index of the first force-free step) and its interpolation fraction inside the last step."""
    t: np.ndarray
    z: np.ndarray
    v: np.ndarray
    force: np.ndarray
    depth: np.ndarray
    law_depth: np.ndarray
    end: int
    fraction: float


def _law_depth(law: UnifiedLaw, free: float, guess: float, slope: float) -> tuple[float, float]:
    """(delta, F(delta)) of one step: delta + slope F(delta) = free, slope = H(dt/2) - (w_c - w_u)/F (from M1, M2:
    z = delta - corr F + w_hist + H(dt/2)(F - F_n)), `free` the compared depth the step would have without force;
    Newton from `guess`, delta >= 0."""
    x = max(guess, 0.0)
    for _ in range(60):
        f, k = law.force_and_stiffness(x)
        jac = 1.0 + slope * k
        if jac <= 0:
            raise ValueError(f"the compliance split makes the contact stiffer than rigid (1 + {slope:.3g} m/N * "
                             f"dF/d delta = {jac:.3g} <= 0): the plate model does not apply to this case")
        step = (x + slope * f - free) / jac
        x = max(x - step, 0.0)
        if abs(step) <= 1e-13 * max(x, 1e-30) or x == 0.0:
            break
    return x, law.force_and_stiffness(x)[0]


def crossing(before: float, now: float, after: float) -> float:
    """s in (0, 1] where the parabola through (-1, before), (0, now > 0), (1, after <= 0) crosses 0 (the law's depth at
    separation; second order where a straight line is first, so t_t and e are smooth in the case's parameters)."""
    a, b = 0.5 * (after - 2.0 * now + before), 0.5 * (after - before)
    roots = [r.real for r in np.roots([a, b, now]) if abs(r.imag) < 1e-12 and 0.0 < r.real <= 1.0] if a else []
    return float(min(roots)) if roots else (now / (now - after) if now > after else 1.0)


def quadratic_at(y: np.ndarray, j: int, s: float) -> float:
    """y at the fractional index j - 1 + s (0 < s <= 1) by the parabola through y[j-2], y[j-1], y[j]."""
    a, b, c = y[j - 2], y[j - 1], y[j]
    return float(b + 0.5 * s * (c - a) + 0.5 * s * s * (c - 2.0 * b + a))


def time_step_history(case: CoatedPlateCase, law: UnifiedLaw, kernels: tuple[np.ndarray, np.ndarray], corr: float,
                      dt: float) -> History:
    """(M1)-(M2) by the scheme of the module docstring. kernels = (H_z, H_d): H_z[m] = H((m + 1/2) dt) [m/N] of the
    plate point the law's film rests on (its length the step limit), H_d of the midplane (the compared depth's
    reference); corr [m/N] the compliance taken out of the law's depth (P3)."""
    ms, v0 = case.sphere_mass, case.require_velocity()
    kz, kd = kernels
    n_max = len(kz) - 1
    rz, rd = kz[::-1].copy(), kd[::-1].copy()   # r[L-1-n : L-1] . dF[1:n+1] = sum_j H(t_{n+1} - t_{j-1/2}) dF_j
    L, hz0, hd0 = len(kz), float(kz[0]), float(kd[0])
    z, v, F, dF, x, depth = (np.zeros(n_max + 2) for _ in range(6))
    v[0] = v0
    for n in range(n_max):
        z[n + 1] = z[n] + dt * v[n] - 0.5 * dt * dt * F[n] / ms
        hist = float(np.dot(rz[L - 1 - n:L - 1], dF[1:n + 1])) if n else 0.0
        free = z[n + 1] - hist + hz0 * F[n]       # the law's depth if the step's force were 0
        if free > 0.0:
            guess = 3.0 * (x[n] - x[n - 1]) + x[n - 2] if n > 1 else x[n]     # quadratic extrapolation
            x[n + 1], F[n + 1] = _law_depth(law, free, guess, hz0 - corr)
        dF[n + 1] = F[n + 1] - F[n]
        v[n + 1] = v[n] - 0.5 * dt * (F[n] + F[n + 1]) / ms
        plate = (float(np.dot(rd[L - 1 - n:L - 1], dF[1:n + 1])) if n else 0.0) + hd0 * dF[n + 1]
        depth[n + 1] = z[n + 1] - plate
        if free <= 0.0 and n > 0:
            frac = crossing(x[n - 1], x[n], free)
            return History(dt * np.arange(n + 2), z[:n + 2], v[:n + 2], F[:n + 2], depth[:n + 2], x[:n + 2], n + 1,
                           float(frac))
    raise RuntimeError(f"unified plate model: no separation within {n_max} steps ({n_max * dt:.3g} s) for "
                       f"E2/E1 = {case.modulus_ratio:.4g}, R/(2h1) = {case.radius_ratio:.4g}, 2h2 = "
                       f"{case.plate_thickness:.4g} m, V0 = {v0:.4g} m/s")


def compliance_split(case: CoatedPlateCase, settings: PlateModelSettings, plate: str, radius: float) -> tuple[float, float]:
    """(corr, w_u) [m/N] of (M2) for `plate` at load radius `radius`: the calibration substrate's compliance taken out
    of the law's depth, and the static upper-half compliance added to Mindlin's or Kirchhoff's top response (the
    FEM table holds the plate's own; a rigid plate, or compliance_split=False, neither)."""
    if plate == "rigid" or not settings.compliance_split:
        return 0.0, 0.0
    w_u = 0.0 if plate == "table" else upper_half_compliance(case, radius)
    return substrate_compliance(case, radius), w_u


def plate_kernels(case: CoatedPlateCase, settings: PlateModelSettings, plate: str, radius: float, dt: float,
                  span: float, upper_half: float) -> tuple[np.ndarray, np.ndarray]:
    """(H_z, H_d) of time_step_history for `plate` (PLATES) at load radius `radius`, over `span` [s]; `upper_half`
    (w_u of compliance_split) added to H_z of Mindlin's and Kirchhoff's plates (module docstring)."""
    steps = int(math.ceil(span / dt))
    if plate == "rigid":
        return np.zeros(steps + 1), np.zeros(steps + 1)
    if plate == "table":
        return tabulated_step_response(case, radius, dt, steps + 1, table=load_kernel_table(settings.kernel_table),
                                       wavenumbers=settings.wavenumbers, span=span)
    H = mindlin_step_response(case, radius, dt, steps + 1, plate == "mindlin", settings.wavenumbers, span=span)
    return H + upper_half, H


def hertz_scales(case: CoatedPlateCase) -> tuple[float, float]:
    """(t_t [s], d_m [m]) of Hertz's film half-space on a rigid plate: the shallow model's fits at lambda* = 0
    (Table 1, analytic.fits; Eq. 10 without the plate), the first pass's time scale and load radius."""
    T = shallow_time_scale(case)
    return float(shallow_contact_duration(0.0)) * T, float(shallow_max_depth(0.0)) * T * case.require_velocity()


def run_pass(case: CoatedPlateCase, law: UnifiedLaw, settings: PlateModelSettings, plate: str, radius: float,
             dt: float, expected: float, margin: float = 1.5) -> History:
    """One time-stepped impact on `plate` at load radius `radius` and step dt; the kernels cover
    `margin` x the `expected` contact duration and are extended (doubled) until separation, up to
    settings.max_contact_factor x Hertz's t_t."""
    span, limit = margin * expected, settings.max_contact_factor * hertz_scales(case)[0]
    corr, upper_half = compliance_split(case, settings, plate, radius)
    while True:
        kernels = plate_kernels(case, settings, plate, radius, dt, span, upper_half)
        try:
            return time_step_history(case, law, kernels, corr, dt)
        except RuntimeError:
            if span >= limit:
                raise
            span = min(2.0 * span, limit)


def covered_plate(case: CoatedPlateCase, settings: PlateModelSettings, radius: float) -> str:
    """settings.plate, or "mindlin" when it is "table" and the FEM table does not cover the case at this radius."""
    if settings.plate != "table":
        return settings.plate
    table = load_kernel_table(settings.kernel_table)
    return "table" if table is not None and table.covers(case, radius / case.plate_thickness) else "mindlin"


def peak(y: np.ndarray, dt: float) -> tuple[float, float]:
    """(time, value) of the maximum of the sampled y: the parabola through the largest sample and its neighbours
    (second order, and smooth in the case's parameters where the sample maximum is a staircase)."""
    k = int(np.argmax(y))
    if k == 0 or k == len(y) - 1:
        return k * dt, float(y[k])
    a, b, c = y[k - 1], y[k], y[k + 1]
    curv = a - 2.0 * b + c
    s = 0.5 * (a - c) / curv if curv < 0 else 0.0
    return (k + s) * dt, float(b - 0.25 * (a - c) * s)


def _impact(case: CoatedPlateCase, law: UnifiedLaw, h: History, dt: float, lam: float, T: float) -> UnifiedImpact:
    """The scalars of a History in the form of analytic.unified.UnifiedImpact (dimensionless with T, T V0); d_m,
    t_c and F_m at the parabolic peak of the samples (`peak`)."""
    v0, ms = case.require_velocity(), case.sphere_mass
    j, f = h.end, h.fraction
    tt = dt * (j - 1 + f)
    e = -quadratic_at(h.v, j, f) / v0
    tc, dm = peak(h.depth[:j], dt)
    fm = peak(h.force[:j], dt)[1]
    L, Fs = T * v0, ms * v0 / T
    impulse = np.concatenate([[0.0], np.cumsum(0.5 * dt * (h.force[1:j + 1] + h.force[:j]))])
    total = impulse[j - 1] + f * (impulse[j] - impulse[j - 1])
    depth = np.maximum(h.depth[:j + 1], 0.0)
    rate = np.gradient(depth, dt)
    return UnifiedImpact(lam=lam, T=T, max_depth=dm / L, max_force=fm / Fs, compression_duration=tc / T,
                         contact_duration=tt / T, restitution=float(e), total_impulse=float(total / (ms * v0)),
                         max_depth_si=dm, max_force_si=fm, compression_duration_si=tc, contact_duration_si=tt,
                         setting=law.setting, t=h.t[:j + 1] / T, depth=depth / L, depth_rate=rate / v0,
                         impulse=impulse / (ms * v0))


def solve_unified_plate(case: CoatedPlateCase, settings: PlateModelSettings = PlateModelSettings(),
                        setting: str | None = None, law: dict | None = None) -> UnifiedImpact:
    """The unified model (M1)-(M2): the unified law (Eq. U1, film model `setting`) on the plate of `settings`.
    A first pass at a quarter of the resolution on Hertz's time scale (load radius from Hertz's d_m) gives t_t and
    delta_m; the next ones (radius_iterations in all, at half the resolution) and the last one (dt = t_t /
    steps_per_contact) each use the radius sqrt(2 R delta_m) and the t_t of the pass before. Scales: T of
    Eq. (14) and lambda = alpha m_s / T (Eqs. 7, 17) with the case's gamma, as in analytic.unified.solve_unified."""
    F = UnifiedLaw(case, setting, law)
    T, lam = time_scale(case), dissipation_factor(case)
    expected, delta_m = hertz_scales(case)
    # the passes before the last resolve a quarter, then half the steps: their d_m and t_t only set the last one's
    # load radius and dt (tests/test_plate_model.py checks the result against more and finer passes)
    for i in range(settings.radius_iterations):
        dt = expected / (settings.steps_per_contact // (4 if i == 0 else 2))
        radius = conway_contact_radius(case.sphere_radius, delta_m)
        # the first pass's time scale is Hertz's estimate: room for a contact three times as long
        h = run_pass(case, F, settings, covered_plate(case, settings, radius), radius, dt, expected,
                           3.0 if i == 0 else 1.5)
        delta_m = peak(h.law_depth[:h.end], dt)[1]          # the law's depth at its maximum (M2)
        expected = dt * (h.end - 1 + h.fraction)
    dt = expected / settings.steps_per_contact
    radius = conway_contact_radius(case.sphere_radius, delta_m)
    plate = covered_plate(case, settings, radius)
    h = run_pass(case, F, settings, plate, radius, dt, expected)
    u = replace(_impact(case, F, h, dt, lam, T), plate=plate)
    if not 0.0 <= u.restitution <= 1.0 + 1e-6:
        raise RuntimeError(f"unified plate model: e = -v_s/V0 = {u.restitution:.4g} at separation (E2/E1 = "
                           f"{case.modulus_ratio:.4g}, 2h2 = {case.plate_thickness:.4g} m, V0 = {case.require_velocity():.4g} "
                           "m/s): the plate recedes faster than the sphere, which still moves towards it; a second "
                           "contact follows, and the first contact's restitution is not the impact's" if u.restitution < 0
                           else f"unified plate model: e = {u.restitution:.6g} > 1 (more energy out than in)")
    return u


def prediction_row(case: CoatedPlateCase, setting: str | None = None) -> dict:
    """The unified model's row of analytic.model.predict (analytic.unified.impact_row of its solution)."""
    return impact_row(case, solve_unified_plate(case, setting=setting))

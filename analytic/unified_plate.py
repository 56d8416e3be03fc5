"""The unified impact model with the plate's own response: the unified law (Eq. U1) on the plate under the contact.

analytic.unified solves Zener's Eq. (4), the depth driven by the plate velocity U' = alpha F of an infinite Kirchhoff
plate (Eq. 5). Here the plate's displacements under the contact are convolutions of the contact-force history with
the plate's step responses, and the depth is split as the law was measured (analytic.plate_response, P1-P3 and 3):

    m_s z'' = -F,   F = F_law(delta)  (Eq. U1),                                                          (M1)
    z = delta - w_c + w_top(t),   depth = z - w_mid(t),                                                   (M2)

z the sphere displacement, delta the law's depth, w_c the compression of the law's calibration substrate (P3),
w_top and w_mid the plate's axis displacements at its top surface and its midplane, depth Zener's (sphere minus
midplane, Eq. 4; the compared depth of the dynamic FEM). The plate is loaded by the contact pressure, taken as the
parabolic load q(r; a) of total force F and radius a (analytic.plate_response); H(t; a) its step responses, for
`plate`:
- "table" (the unified model): the bare plate's exact responses, tabulated by the dynamic FEM, plus the film's
  effect (the bonded laminate under the load the film passes on, minus Mindlin's bare plate) and less the film's
  thickening by the laminate's strain (analytic.plate_response, 3 to 5); "mindlin" where the table does not reach;
- "mindlin": H_mid of Mindlin's plate (P2) and H_top = H_mid + w_u, the static upper-half compression (P3);
- "kirchhoff": the same without shear and rotary inertia; "rigid": no plate response and no split.

The load radius (PlateModelSettings.load_radius). The law is elastic and history-free: at depth delta the pressure
is F(delta) q(r; a(delta)), a function of the current depth alone. Superposing its increments in time,
d[F q(a)] = q(a) dF + F (dq/da) da, the plate's linear response is

    w(t) = int_0^t H(t - tau; a(tau)) dF(tau) + int_0^t F(tau) dH/da(t - tau; a(tau)) da(tau).            (M3)

With the responses tabulated at K radii a_k (log-spaced from a_top/radius_span to a_top) and interpolated in ln a,
H(t; a) = sum_k w_k(a) H_k(t) (w_k: the not-a-knot cubic spline through the unit data, exact for H cubic in ln a;
the radius clamped to [a_1, a_K]), the load is F q(a) = sum_k G_k q_k with G_k = F w_k(a), and (M3) is exactly

    w(t_n) = sum_k sum_j H_k(t_n - t_{j-1/2}) dG_k,j,   dG_k,j = F_j w_k(a_j) - F_{j-1} w_k(a_{j-1}),     (M3')

a_j = a(delta_j) of the law's depth at step j. Superposing dF_j q(a_j) instead (each force increment kept at its
radius; the first term of M3 alone) would represent the load at t_n by sum_j dF_j q(a_j), the parabolas of every
past radius: more concentrated than F q(a(t_n)) while the contact grows, and, as it shrinks (dF < 0 at ever smaller
radii), a self-equilibrated pressure (zero net force) left on the plate after separation. (M3') carries both terms
at the same cost. The terms of the split that depend on the radius follow it the same way: w_c = F corr(a) and
Mindlin's w_u = F w_u(a) (compliance_split) are interpolated in ln a with the same weights (w_u enters H_top).
load_radius = "maximum" holds a fixed, a = a(delta_m) of the pass before (K = 1, w_1 = 1, M3' is
w = sum_j H(t_n - t_{j-1/2}) dF_j): the model before the radius followed the contact.

The radius rule a(delta) (PlateModelSettings.radius_rule):
- "conway": a = sqrt(2 R delta) (analytic.case.conway_contact_radius): the thin film's, pressed where the sphere
  reaches the undeformed surface, with its parabolic pressure (Eq. 1); it overestimates the radius where the film
  sinks around the contact (Hertz: a^2 = R delta, an elliptic pressure);
- "exponent" (the default): the radius of the self-similar contact with the law's own exponent
  n = d ln F/d ln delta (clipped to EXPONENT_RANGE). For a body whose surface displacement under a point force
  decays as r^(alpha - 2) (alpha = 1 the elastic half-space, alpha -> 0 the thin bonded layer, Winkler's), the
  paraboloid contact has, by reciprocity with the flat punch of the same radius (pressure p_1 ~ (a^2 - r^2)^(-alpha/2);
  F(delta, a) = int (delta - r^2/2R) p_1 dA, stationary in a at the smooth edge: Shield 1967, Barber 1974),
  F ~ delta^((4 - alpha)/2) and

      a^2 = (2 - alpha) R delta = 2 (n - 1) R delta,   p ~ (1 - r^2/a^2)^(n - 1),                         (M4)

  Hertz at n = 3/2, Conway at n = 2. The load is then the parabola of the same Boussinesq centre displacement
  (int_0^a p dr / F, the local compression that the radius mostly sets): a_p = rho(n - 1) a with
  rho(m) = 8 Gamma(m + 3/2) / (3 sqrt(pi) (m + 1) Gamma(m + 1)) (rho = 1 at n = 2, 32/(9 pi) at n = 3/2).
  Hertz's contact thus loads the plate at a_p = 1.13 sqrt(R delta), 0.80 of Conway's radius; a deep contact at
  Conway's. The film on a stiffer plate is not self-similar: (M4) takes, at each depth, the member of the family of
  the law's local exponent (exact at both ends), and beyond n = 2 (a nearly incompressible film, which bulges
  around the contact) extrapolates the formula. Checked against the contact of a paraboloid on a film bonded to a
  rigid base (the Burmister layer of analytic.plate_response, solved on rings): given that layer's own exponent,
  (M4)'s a_p is the layer pressure's equivalent parabola within the bound tests/test_plate_model.py states, from
  Hertz to the thin layer and for nu1 up to 0.45, where Conway's radius is far too large on the Hertz side.

Numerics of the following load: the K radii are log-spaced from a_top/radius_span to a_top = TOP_MARGIN a(delta_m)
(not below the FEM table's small-load extension); all K responses on one wavenumber grid (plate_kernels); a(delta)
through a cubic spline in ln delta (radius_spline). The passes before the last use half the K radii (at least 3).

The limits: a rigid plate is the law alone, energy conserving (e = 1, d_m of int F = m_s V0^2/2); Kirchhoff's plate
without the split (compliance_split=False) with a -> 0 is Zener's Eq. (4) (analytic.unified.solve_unified); a
constant radius rule (all dG_k but one zero) is the fixed radius (tests/test_plate_model.py).

Time stepping: velocity Verlet for the sphere (second order, symplectic: the rigid plate conserves energy to
O(dt^2)); the force increments of each step act from its midpoint (M3': H_k(t_n - t_{j-1/2})), so the step's own
increment enters through H_k(dt/2), and the law is solved for delta by Newton at every step:
delta + F(delta) g(delta) = free, g = sum_k w_k(a(delta)) (H_top,k(dt/2) - corr_k), `free` the depth the step would
have without force. Separation: the first step whose force-free law depth is <= 0; t_t and e = -v_s(t_t)/V0 (Eq. 53)
by quadratic interpolation.

Pure numpy/scipy; imports nothing from fem/.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, replace

import numpy as np

from .case import CoatedPlateCase, conway_contact_radius
from .fits import shallow_contact_duration, shallow_max_depth
from .plate import dissipation_factor, shallow_time_scale, time_scale
from .plate_response import (SMALL_LOAD_EXTENSION, WAVENUMBERS, WavenumberGrid, load_kernel_table,
                             mindlin_step_response, substrate_compliance, tabulated_step_response,
                             upper_half_compliance)
from .unified import UnifiedImpact, UnifiedLaw, impact_row

#: The plate models: the FEM table of the bare plate with the film's effect (plate_response, 3 to 5), Mindlin's
#: plate (P1, P2), Kirchhoff's (P1 without shear and rotary inertia), a rigid plate.
PLATES = ("table", "mindlin", "kirchhoff", "rigid")
#: The load radius over the history (M3): following the contact, or fixed at the radius of the maximum depth.
LOAD_RADII = ("following", "maximum")
#: The default is the fixed radius of the maximum depth with Conway's rule: on the points the model was developed on
#: (analytic/data/model_errors.json) the following load with either rule moved no point across a target, and a
#: following-load solve computes the responses at K radii (bench/bench_analytic.py times both), which the inverse
#: problem and the experiment design pay hundreds of times over. "following" stays a setting.
DEFAULT_LOAD_RADIUS = "maximum"
#: The radius rule a(delta) (M4): the law's self-similar radius, or Conway's sqrt(2 R delta).
RADIUS_RULES = ("exponent", "conway")
#: The law exponents n of the radius rule (M4): Hertz's 3/2 up to somewhat beyond Conway's 2 (the layer check of
#: tests/test_plate_model.py reaches n = 2.17 with a nearly incompressible film).
EXPONENT_RANGE = (1.5, 2.25)
#: The samples of the radius rule's spline in ln delta (radius_spline).
RADIUS_SAMPLES = 64
#: The largest tabulated radius over the rule's radius at the pass before's maximum depth (room for this pass's).
TOP_MARGIN = 1.05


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
    load_radius: str = DEFAULT_LOAD_RADIUS  # LOAD_RADII (M3)
    radius_rule: str = "conway"     # RADIUS_RULES (M4)
    radius_nodes: int = 8           # K, the radii the responses are tabulated at (load_radius="following")
    radius_span: float = 10.0       # a_K / a_1 (below a_1 the load is taken at a_1)

    def __post_init__(self):
        for name, allowed in (("plate", PLATES), ("load_radius", LOAD_RADII), ("radius_rule", RADIUS_RULES)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")
        if self.steps_per_contact < 50 or self.wavenumbers < 50 or self.radius_iterations < 1:
            raise ValueError(f"need steps_per_contact >= 50, wavenumbers >= 50, radius_iterations >= 1; got "
                             f"{self.steps_per_contact}, {self.wavenumbers}, {self.radius_iterations}")
        if not self.max_contact_factor > 2:
            raise ValueError(f"max_contact_factor must be > 2, got {self.max_contact_factor!r}")
        if self.radius_nodes < 2 or not self.radius_span > 1:
            raise ValueError(f"need radius_nodes >= 2 and radius_span > 1; got {self.radius_nodes!r}, "
                             f"{self.radius_span!r}")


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


# --- the radius rule (M4) ----------------------------------------------------------------------------------------

def equivalent_parabola(m: float) -> float:
    """rho(m) of (M4): the radius, over a, of the parabolic load with the Boussinesq centre displacement
    (int_0^a p dr / F) of p ~ (1 - r^2/a^2)^m: 8 Gamma(m + 3/2) / (3 sqrt(pi) (m + 1) Gamma(m + 1))."""
    return 8.0 * math.exp(math.lgamma(m + 1.5) - math.lgamma(m + 1.0)) / (3.0 * math.sqrt(math.pi) * (m + 1.0))


def law_exponent(law: UnifiedLaw, depth: float) -> float:
    """n = d ln F / d ln delta of the law at `depth` > 0, clipped to EXPONENT_RANGE (M4)."""
    f, k = law.force_and_stiffness(depth)
    lo, hi = EXPONENT_RANGE
    return min(max(depth * k / f, lo), hi) if f > 0 else lo


def contact_radius(case: CoatedPlateCase, law: UnifiedLaw, depth: float, rule: str) -> float:
    """a(delta) [m] of the parabolic load at the law's depth `depth` [m] by `rule` (RADIUS_RULES, M4)."""
    if rule == "conway":
        return conway_contact_radius(case.sphere_radius, depth)
    n = law_exponent(law, depth)
    return equivalent_parabola(n - 1.0) * math.sqrt(2.0 * (n - 1.0) * case.sphere_radius * depth)


def radius_spline(case: CoatedPlateCase, law: UnifiedLaw, rule: str, radii: np.ndarray) -> "PiecewiseCubic":
    """ln a(delta) of `contact_radius` as a cubic spline in ln delta (RADIUS_SAMPLES points) over the depths whose
    radius spans `radii` (the rules' a^2 lies between 1.28 and 2.3 R delta; clamped beyond): Newton's residual and
    Jacobian in `_law_depth` at the cost of a spline evaluation."""
    lo, hi = math.log(radii[0] ** 2 / (2.5 * case.sphere_radius)), math.log(radii[-1] ** 2 / (1.2 * case.sphere_radius))
    u = np.linspace(lo, hi, RADIUS_SAMPLES)
    return PiecewiseCubic(u, np.log([contact_radius(case, law, math.exp(v), rule) for v in u]))


# --- the load at K radii (M3') -----------------------------------------------------------------------------------

class PiecewiseCubic:
    """The not-a-knot cubic spline through (x_k, I) in x = ln a (the weights w_k of M3'), and the scalar one through
    (x_k, y_k) (y = sum_k w_k y_k by linearity); x clamped to [x_1, x_K]. One node: w = 1."""

    def __init__(self, x: np.ndarray, y: np.ndarray):
        from scipy.interpolate import CubicSpline
        self.x = [float(v) for v in x]
        if len(x) == 1:
            self.w, self.c = None, [[0.0, 0.0, 0.0, float(y[0])]]
            return
        self.w = CubicSpline(x, np.eye(len(x))).c          # (4, K - 1, K)
        self.c = CubicSpline(x, y).c.T.tolist()             # per interval: cubic, quadratic, linear, constant

    def _at(self, x: float) -> tuple[int, float, bool]:
        if len(self.x) == 1:
            return 0, 0.0, True
        clamped = not self.x[0] <= x <= self.x[-1]
        x = min(max(x, self.x[0]), self.x[-1])
        i = min(max(bisect.bisect_right(self.x, x) - 1, 0), len(self.x) - 2)
        return i, x - self.x[i], clamped

    def value(self, x: float) -> tuple[float, float]:
        """(y(x), dy/dx) of the scalar spline (0 slope where clamped)."""
        i, d, clamped = self._at(x)
        c3, c2, c1, c0 = self.c[i]
        return ((c3 * d + c2) * d + c1) * d + c0, 0.0 if clamped else (3.0 * c3 * d + 2.0 * c2) * d + c1

    def weights(self, x: float) -> np.ndarray:
        """w_k(x), shape (K,), summing to 1."""
        if self.w is None:
            return np.ones(1)
        i, d, _ = self._at(x)
        c = self.w[:, i, :]
        return ((c[0] * d + c[1]) * d + c[2]) * d + c[3]


@dataclass(frozen=True)
class Load:
    """The plate's responses at the K load radii of one pass (M3'): kz[m, k] = H_top,k((m + 1/2) dt) [m/N] of the
    plate point the law's film rests on (with Mindlin's upper half w_u), kd of the midplane, the splines in ln a of
    the weights and of g = H_top(dt/2) - corr (the step's Newton), and the radius rule's ln a(ln delta)
    (radius_spline; None: the fixed radius)."""
    kz: np.ndarray
    kd: np.ndarray
    spline: PiecewiseCubic
    radius: PiecewiseCubic | None = None

    def slope(self, depth: float) -> tuple[float, float]:
        """(g, dg/d delta) at the law's depth `depth` (M3')."""
        if self.radius is None or depth <= 0.0:
            return self.spline.value(self.spline.x[0])[0], 0.0
        x, dx = self.radius.value(math.log(depth))
        g, dg = self.spline.value(x)
        return g, dg * dx / depth

    def weights(self, depth: float) -> np.ndarray:
        """w_k(a(delta)) (M3')."""
        if self.radius is None or depth <= 0.0:
            return self.spline.weights(self.spline.x[0])
        return self.spline.weights(self.radius.value(math.log(depth))[0])


def _law_depth(law: UnifiedLaw, free: float, guess: float, load: Load) -> tuple[float, float]:
    """(delta, F(delta)) of one step: delta + g(delta) F(delta) = free (module docstring: from M1-M3',
    z = delta - corr F + w_hist + sum_k H_top,k(dt/2) (G_k - G_k,n)), by Newton from `guess`, delta >= 0;
    the Jacobian 1 + g dF/d delta + F dg/d delta."""
    x = max(guess, 0.0)
    for _ in range(60):
        f, k = law.force_and_stiffness(x)
        g, dg = load.slope(x)
        jac = 1.0 + g * k + f * dg
        if jac <= 0:
            raise ValueError(f"the compliance split makes the contact stiffer than rigid (1 + {g:.3g} m/N * "
                             f"dF/d delta + F dg/d delta = {jac:.3g} <= 0): the plate model does not apply to this case")
        step = (x + g * f - free) / jac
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


def time_step_history(case: CoatedPlateCase, law: UnifiedLaw, load: Load, dt: float) -> History:
    """(M1)-(M3') by the scheme of the module docstring; `load` (its kz's length the step limit) holds the plate's
    responses per radius and the split's compliance (P3)."""
    ms, v0 = case.sphere_mass, case.require_velocity()
    L, K = load.kz.shape
    n_max = L - 1
    # reversed in time: r[L-1-n : L-1] . dG[1:n+1] = sum_k sum_j H_k(t_{n+1} - t_{j-1/2}) dG_k,j (contiguous rows)
    rz, rd = load.kz[::-1].copy(), load.kd[::-1].copy()
    hz0, hd0 = load.kz[0].copy(), load.kd[0].copy()
    z, v, F, x, depth = (np.zeros(n_max + 2) for _ in range(5))
    G, dG = np.zeros((n_max + 2, K)), np.zeros((n_max + 2, K))
    v[0] = v0
    for n in range(n_max):
        z[n + 1] = z[n] + dt * v[n] - 0.5 * dt * dt * F[n] / ms
        hist = float(np.vdot(rz[L - 1 - n:L - 1], dG[1:n + 1])) if n else 0.0
        free = z[n + 1] - hist + float(np.dot(hz0, G[n]))      # the law's depth if the step's force were 0
        if free > 0.0:
            guess = 3.0 * (x[n] - x[n - 1]) + x[n - 2] if n > 1 else x[n]     # quadratic extrapolation
            x[n + 1], F[n + 1] = _law_depth(law, free, guess, load)
            G[n + 1] = F[n + 1] * load.weights(x[n + 1])
        dG[n + 1] = G[n + 1] - G[n]
        v[n + 1] = v[n] - 0.5 * dt * (F[n] + F[n + 1]) / ms
        plate = (float(np.vdot(rd[L - 1 - n:L - 1], dG[1:n + 1])) if n else 0.0) + float(np.dot(hd0, dG[n + 1]))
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
                  span: float, upper_half: float, grid_radius: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(H_z, H_d) of time_step_history for `plate` (PLATES) at load radius `radius`, over `span` [s]; `upper_half`
    (w_u of compliance_split) added to H_z of Mindlin's and Kirchhoff's plates (module docstring). The wavenumber
    grid of (P2) and (4) reaches WAVENUMBER_SPAN[1]/grid_radius (default: the radius's own): the K radii of one pass
    share the smallest one's, so that their quadrature errors are the same and their interpolation in ln a smooth
    (on each radius's own grid those errors differ from node to node, and the derivative of the interpolation
    weights, (M3')'s redistribution F dw_k, turns them into a ripple of the depth at every node the contact passes)."""
    steps = int(math.ceil(span / dt))
    if plate == "rigid":
        return np.zeros(steps + 1), np.zeros(steps + 1)
    grid = WavenumberGrid(settings.wavenumbers, grid_radius or radius)
    if plate == "table":
        return tabulated_step_response(case, radius, dt, steps + 1, table=load_kernel_table(settings.kernel_table),
                                       wavenumbers=grid, span=span)
    H = mindlin_step_response(case, radius, dt, steps + 1, plate == "mindlin", grid, span=span)
    return H + upper_half, H


def load_radii(case: CoatedPlateCase, settings: PlateModelSettings, plate: str, top: float) -> np.ndarray:
    """The K radii [m] of (M3'), log-spaced from top/radius_span to `top` (the table's: not below its small-load
    extension, KernelTable.covers); load_radius="maximum": [top]."""
    if settings.load_radius == "maximum":
        return np.array([top])
    low = top / settings.radius_span
    if plate == "table":
        low = max(low, load_kernel_table(settings.kernel_table).radius_ratios[0] / SMALL_LOAD_EXTENSION
                  * case.plate_thickness * (1.0 + 1e-9))
    return np.geomspace(low, top, settings.radius_nodes) if low < top / 1.01 else np.array([top])


def plate_load(case: CoatedPlateCase, law: UnifiedLaw, settings: PlateModelSettings, plate: str, radii: np.ndarray,
               dt: float, span: float) -> Load:
    """The Load of time_step_history: the responses (plate_kernels) and the split (compliance_split) at each of
    `radii`, over `span` [s] at step dt."""
    columns, g = [], []
    for a in radii:
        corr, upper_half = compliance_split(case, settings, plate, float(a))
        columns.append(plate_kernels(case, settings, plate, float(a), dt, span, upper_half, float(radii[0])))
        g.append(columns[-1][0][0] - corr)
    kz, kd = (np.column_stack([c[i] for c in columns]) for i in (0, 1))
    radius = radius_spline(case, law, settings.radius_rule, radii) if len(radii) > 1 else None
    return Load(kz, kd, PiecewiseCubic(np.log(radii), np.asarray(g)), radius)


def hertz_scales(case: CoatedPlateCase) -> tuple[float, float]:
    """(t_t [s], d_m [m]) of Hertz's film half-space on a rigid plate: the shallow model's fits at lambda* = 0
    (Table 1, analytic.fits; Eq. 10 without the plate), the first pass's time scale and load radius."""
    T = shallow_time_scale(case)
    return float(shallow_contact_duration(0.0)) * T, float(shallow_max_depth(0.0)) * T * case.require_velocity()


def run_pass(case: CoatedPlateCase, law: UnifiedLaw, settings: PlateModelSettings, plate: str, radii: np.ndarray,
             dt: float, expected: float, margin: float = 1.5) -> History:
    """One time-stepped impact on `plate` with the load radii `radii` (load_radii) and step dt; the kernels cover
    `margin` x the `expected` contact duration and are extended (doubled) until separation, up to
    settings.max_contact_factor x Hertz's t_t."""
    span, limit = margin * expected, settings.max_contact_factor * hertz_scales(case)[0]
    while True:
        load = plate_load(case, law, settings, plate, radii, dt, span)
        try:
            return time_step_history(case, law, load, dt)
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


def pass_radii(case: CoatedPlateCase, law: UnifiedLaw, settings: PlateModelSettings,
               delta_m: float) -> tuple[str, np.ndarray]:
    """(plate, radii) of a pass from the pass before's maximum law depth: the rule's radius a(delta_m) (M4), for
    load_radius="following" times TOP_MARGIN as the largest of the K radii (load_radii); the plate by covered_plate
    at that radius."""
    top = contact_radius(case, law, delta_m, settings.radius_rule)
    top *= TOP_MARGIN if settings.load_radius == "following" else 1.0
    plate = covered_plate(case, settings, top)
    return plate, load_radii(case, settings, plate, top)


def solve_unified_plate(case: CoatedPlateCase, settings: PlateModelSettings = PlateModelSettings(),
                        setting: str | None = None, law: dict | None = None) -> UnifiedImpact:
    """The unified model (M1)-(M3'): the unified law (Eq. U1, film model `setting`) on the plate of `settings`.
    A first pass at a quarter of the resolution on Hertz's time scale (load radii from Hertz's d_m) gives t_t and
    delta_m; the next ones (radius_iterations in all, at half the resolution) and the last one (dt = t_t /
    steps_per_contact) each take the load radii (pass_radii: M4 at delta_m) and the t_t of the pass before; the
    passes before the last with half the K radii. Scales: T
    of Eq. (14) and lambda = alpha m_s / T (Eqs. 7, 17) with the case's gamma, as in analytic.unified.solve_unified."""
    F = UnifiedLaw(case, setting, law)
    T, lam = time_scale(case), dissipation_factor(case)
    expected, delta_m = hertz_scales(case)
    # the passes before the last resolve a quarter, then half the steps, with half the K radii (at least 3): their d_m
    # and t_t only set the last one's load radii and dt (tests/test_plate_model.py checks the result against more
    # and finer passes, and more radii)
    coarse = replace(settings, radius_nodes=min(settings.radius_nodes, max(3, settings.radius_nodes // 2)))
    for i in range(settings.radius_iterations):
        dt = expected / (settings.steps_per_contact // (4 if i == 0 else 2))
        # the first pass's time scale is Hertz's estimate: room for a contact three times as long
        h = run_pass(case, F, coarse, *pass_radii(case, F, coarse, delta_m), dt, expected, 3.0 if i == 0 else 1.5)
        delta_m = peak(h.law_depth[:h.end], dt)[1]          # the law's depth at its maximum (M2)
        expected = dt * (h.end - 1 + h.fraction)
    dt = expected / settings.steps_per_contact
    plate, radii = pass_radii(case, F, settings, delta_m)
    h = run_pass(case, F, settings, plate, radii, dt, expected)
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

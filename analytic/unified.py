"""One contact law from shallow to deep indentation, and one impact model without the delta_cr switch.

The paper uses two laws and switches between them at delta_cr / V_cr (Section 3.5, Eqs. 58-61): Hertz,
F = 4/3 E1' R^(1/2) delta^(3/2) (the film as a half-space, text after Eq. 10), for shallow contact, and the
corrected Conway law F = gamma pi E1' R delta^2/(2h1) (Eq. 2) for deep contact. Section 3.3 remarks that "the two
theories should be changed gradually rather than suddenly". Here the change is gradual:

    F(delta) = F_H(delta) Phi(s),   s = sqrt(R delta)/(2h1) = a_H/(2h1)                             (U1)
    Phi(s) = (1 + a_1 s + ... + a_n s^n) / (1 + b_1 s + ... + b_m s^m),   a_i, b_j > 0              (U2)
    a_i, b_j = exp(theta . f(E2/E1, R/(2h1), nu1))                                                   (U3)

a_H = sqrt(R delta) is Hertz's contact radius. In small strain with the paraboloid gap the static problem depends
on R and delta only through R delta (scaling delta -> c delta, R -> R/c multiplies every displacement by c), so Phi
is a function of s, the moduli and the plate; R/(2h1) enters (U3) because the calibration's plate thickness
follows the contact (3 a_max, calibration.cases) and, for the finite-strain film, through a/R = s/(R/2h1).

Properties: Phi(0) = 1 by construction, so F -> F_H as delta -> 0; the first correction, (a_1 - b_1) s, is
linear in s (as for a thin layer bonded to a rigid base, e.g. Dimitriadis et al. 2002, Biophys. J. 82, 2798-2810:
background only, the law is not compared with it); Phi > 0 (positive coefficients) and d ln Phi/d ln s > -m, so
F ~ s^3 Phi is monotone,
dF/d delta = F_H/delta (3/2 Phi + 1/2 s Phi') > 0, by construction when the denominator degree m <= 3 and, for the
committed m = 4, checked over the fitted range and beyond (tests/test_unified.py); F is C-infinity for delta > 0. At the deep end F/F_C = Phi / (3 pi s/4) (F_C: Eq. 1) is the
gamma of Eq. (2); the coefficients are fitted to the static FEM F(delta) curves from delta/(2h1) = 5e-4 to 0.4
(calibration/unified_fit.py), and shipped as package data (analytic/data/unified_law.json) with their fit
statistics and provenance. One law per film model: small strain + paraboloid gap (the model of the dynamic FEM, the
default) and the finite-strain film of the committed gamma (neo-Hookean + exact sphere gap), the same form with its
own coefficients.

The unified impact model is Zener's equation (Eq. 4) with this F:

    d2 delta/dt2 + alpha dF(delta)/dt + F(delta)/m_s = 0,  delta(0) = 0, d delta/dt(0) = V0        (Eqs. 4, 8)

alpha of Eq. (7), solved numerically (scipy solve_ivp, DOP853) in the variables of Eq. (15): delta = T V0 u,
t = T tau with T of Eq. (14), which makes it u'' + lambda f'(u) u' + f(u) = 0 with lambda of Eq. (17) and
f(u) = F(T V0 u) T / (m_s V0) (= u^2 for the deep law, Eq. 15). The outputs are those of the paper's ODEs:
d_m, F_m, t_c, t_t, e (Eq. 18), xi = 1 - e^2 (Eq. 51), I_t (Eq. 42), dimensionless with T, T V0 and
m_s V0 / T = k^(1/3) m_s^(2/3) V0^(4/3) (Eq. 33), and in SI units.

Pure numpy/scipy; imports nothing from fem/.
"""
from __future__ import annotations

import functools
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.integrate import quad, solve_ivp

from .case import CoatedPlateCase
from .contact import contact_gamma, conway_force, hertz_stiffness
from .ode import impact_events
from .plate import time_scale, zener_alpha_eq7

#: The committed law (written by `coatimpact unified-fit --promote`).
DEFAULT_LAW = Path(__file__).resolve().parent / "data" / "unified_law.json"
#: The film model of the law used by default: small strain + paraboloid gap, the model of the dynamic FEM.
DEFAULT_SETTING = "small/paraboloid"


# --- the law --------------------------------------------------------------------------------------------------

def law_path(path: str | os.PathLike | None = None) -> Path:
    """`path`, else $COATIMPACT_UNIFIED_LAW, else the package data analytic/data/unified_law.json."""
    return Path(path or os.environ.get("COATIMPACT_UNIFIED_LAW", DEFAULT_LAW))


@functools.lru_cache(maxsize=8)
def _read_law(path: str, modified_ns: int, size: int) -> dict:
    """The parsed law file, read once per (path, modification time, size): parsing it costs a sizeable part of one
    model solve."""
    with open(path) as fh:
        data = json.load(fh)
    if "settings" not in data:
        raise ValueError(f"{path}: expected a 'settings' table of fitted laws")
    return data


def load_law(path: str | os.PathLike | None = None) -> dict | None:
    """The law file (JSON), or None if there is none. The dict is shared between calls: read it, do not modify it."""
    p = law_path(path)
    if not p.exists():
        return None
    st = p.stat()
    return _read_law(str(p.resolve()), st.st_mtime_ns, st.st_size)


def law_for(setting: str | None = None, law: dict | None = None) -> dict:
    """The fitted law of one film model (a key of the law file's settings: 'small/paraboloid', 'neo-hookean/sphere',
    ...); ValueError if missing."""
    data = law if law is not None else load_law()
    if data is None:
        raise ValueError(f"no unified contact law at {law_path()} (run `coatimpact unified-fit "
                         "--promote`)")
    name = setting or data.get("default_setting", DEFAULT_SETTING)
    if name not in data["settings"]:
        raise ValueError(f"unified law: no fit for the film model {name!r}; available: {sorted(data['settings'])}")
    return data["settings"][name]


def scaled_inputs(modulus_ratio, radius_ratio, nu1, scaling: dict):
    """The fit's inputs mapped to [-1, 1] over their fitted ranges: X_E = ln(E2/E1), X_R = ln(R/2h1), X_nu = nu1."""
    def unit(v, lo, hi):
        return (2.0 * np.asarray(v, float) - (lo + hi)) / (hi - lo)
    (e0, e1), (r0, r1), (n0, n1) = scaling["log_modulus_ratio"], scaling["log_radius_ratio"], scaling["nu1"]
    return unit(np.log(modulus_ratio), e0, e1), unit(np.log(radius_ratio), r0, r1), unit(nu1, n0, n1)


#: Feature functions of (X_E, X_R, X_nu) that Eq. (U3) may use (the law file names the ones it uses).
FEATURES = {
    "1": lambda e, r, n: np.ones_like(e), "E": lambda e, r, n: e, "R": lambda e, r, n: r, "nu": lambda e, r, n: n,
    "E2": lambda e, r, n: e * e, "R2": lambda e, r, n: r * r, "nu2": lambda e, r, n: n * n,
    "E*R": lambda e, r, n: e * r, "E*nu": lambda e, r, n: e * n, "R*nu": lambda e, r, n: r * n,
}


def feature_matrix(names, modulus_ratio, radius_ratio, nu1, scaling: dict) -> np.ndarray:
    """(points, features) matrix f of Eq. (U3)."""
    e, r, n = np.broadcast_arrays(*scaled_inputs(modulus_ratio, radius_ratio, nu1, scaling))
    return np.stack([FEATURES[k](e, r, n) for k in names], axis=-1)


def coefficients(fit: dict, modulus_ratio, radius_ratio, nu1):
    """(a, b) of Eq. (U2) at one or many (E2/E1, R/2h1, nu1): a_i, b_j = exp(theta . f) (Eq. U3)."""
    f = feature_matrix(fit["features"], modulus_ratio, radius_ratio, nu1, fit["scaling"])
    theta = np.asarray(fit["theta"], float)           # (n + m, features)
    c = np.exp(f @ theta.T)
    n = int(fit["numerator_degree"])
    return c[..., :n], c[..., n:]


def shape(s, a, b):
    """Phi(s) and dPhi/ds of Eq. (U2) for coefficient vectors a (numerator), b (denominator)."""
    s = np.asarray(s, float)
    a, b = np.asarray(a, float), np.asarray(b, float)
    pa = np.arange(1, a.shape[-1] + 1)
    pb = np.arange(1, b.shape[-1] + 1)
    sp = s[..., None]
    num = 1.0 + np.sum(a * sp**pa, axis=-1)
    den = 1.0 + np.sum(b * sp**pb, axis=-1)
    dnum = np.sum(a * pa * sp ** (pa - 1), axis=-1)
    dden = np.sum(b * pb * sp ** (pb - 1), axis=-1)
    return num / den, (dnum * den - num * dden) / den**2


def shape_second_derivative(s, a, b, h: float = 1e-4):
    """d2Phi/ds2 by central differences of the exact first derivative (for the smoothness checks)."""
    s = np.asarray(s, float)
    return (shape(s + h, a, b)[1] - shape(np.maximum(s - h, 0.0), a, b)[1]) / (s + h - np.maximum(s - h, 0.0))


def contact_variable(case: CoatedPlateCase, depth):
    """s = sqrt(R delta)/(2h1) (Eq. U1), Hertz's contact radius over the film thickness."""
    d = np.maximum(np.asarray(depth, float), 0.0)
    return np.sqrt(case.sphere_radius * d) / case.film_thickness


class UnifiedLaw:
    """F(delta) of Eqs. (U1)-(U3) for one case and one film model (coefficients evaluated once)."""

    def __init__(self, case: CoatedPlateCase, setting: str | None = None, law: dict | None = None):
        self.case = case
        data = law if law is not None else load_law()
        self.setting = setting or (data or {}).get("default_setting", DEFAULT_SETTING)
        self.fit = law_for(self.setting, data)
        a, b = coefficients(self.fit, case.modulus_ratio, case.radius_ratio, case.film_poisson_ratio)
        self.a, self.b = np.asarray(a, float).ravel(), np.asarray(b, float).ravel()
        self.k_hertz = hertz_stiffness(case)
        self.c = math.sqrt(case.sphere_radius) / case.film_thickness     # s = c sqrt(delta)
        self._a, self._b = [float(x) for x in self.a], [float(x) for x in self.b]

    def ratio(self, depth):
        """F/F_H = Phi(s)."""
        d = np.maximum(np.asarray(depth, float), 0.0)
        return shape(self.c * np.sqrt(d), self.a, self.b)[0]

    def force(self, depth):
        """F(delta) [N] (Eq. U1); 0 for delta <= 0."""
        d = np.maximum(np.asarray(depth, float), 0.0)
        return self.k_hertz * d**1.5 * shape(self.c * np.sqrt(d), self.a, self.b)[0]

    def stiffness(self, depth):
        """dF/d delta [N/m] = k_H delta^(1/2) (3/2 Phi + 1/2 s Phi'); 0 for delta <= 0."""
        d = np.maximum(np.asarray(depth, float), 0.0)
        s = self.c * np.sqrt(d)
        phi, dphi = shape(s, self.a, self.b)
        return self.k_hertz * np.sqrt(d) * (1.5 * phi + 0.5 * s * dphi)

    def force_and_stiffness(self, depth: float) -> tuple[float, float]:
        """(F, dF/d delta) at one depth in scalar arithmetic (the numbers of `force` and `stiffness`, without numpy's
        per-call overhead: the time-stepping solvers call it every step)."""
        d = max(float(depth), 0.0)
        sq = math.sqrt(d)
        phi, dphi = _shape_scalar(self.c * sq, self._a, self._b)
        return self.k_hertz * d * sq * phi, self.k_hertz * sq * (1.5 * phi + 0.5 * self.c * sq * dphi)

    def work(self, depth: float) -> float:
        """int_0^delta F d delta [J]."""
        return float(quad(lambda d: float(self.force(d)), 0.0, float(depth), epsabs=0.0, epsrel=1e-12, limit=200)[0])

    def gamma(self, depth):
        """F/F_C: the gamma of Eq. (2) the law implies at depth delta (F_C: Eq. 1)."""
        return self.force(depth) / conway_force(self.case, depth)


def unified_force(case: CoatedPlateCase, depth, setting: str | None = None):
    """F(delta) [N] of the unified law (Eq. U1) for `case`."""
    return UnifiedLaw(case, setting).force(depth)


# --- the unified impact model ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class UnifiedImpact:
    """The unified model's impact (Zener's Eq. 4 with Eq. U1). Dimensionless with the deep scales of the paper:
    depth / (T V0), time / T (T of Eq. 14), force / (m_s V0 / T) (Eq. 33), impulse / (m_s V0); lam = alpha m_s/T
    (Eq. 17). SI values in the *_si fields."""
    lam: float
    T: float
    max_depth: float
    max_force: float
    compression_duration: float
    contact_duration: float
    restitution: float
    total_impulse: float
    max_depth_si: float
    max_force_si: float
    compression_duration_si: float
    contact_duration_si: float
    setting: str
    t: np.ndarray
    depth: np.ndarray
    depth_rate: np.ndarray
    impulse: np.ndarray
    plate: str = "zener"         # the plate model: "zener" (Eq. 4), or analytic.unified_plate's "table", "mindlin", ...

    @property
    def energy_loss(self) -> float:
        """xi = 1 - e^2 (Eq. 51)."""
        return 1.0 - self.restitution**2

    @property
    def recovery_duration(self) -> float:
        return self.contact_duration - self.compression_duration

    def scalars(self) -> dict:
        return dict(lam=self.lam, max_depth=self.max_depth, max_force=self.max_force,
                    compression_duration=self.compression_duration, contact_duration=self.contact_duration,
                    recovery_duration=self.recovery_duration, total_impulse=self.total_impulse,
                    restitution=self.restitution, energy_loss=self.energy_loss)


#: The unified ODE's bound on right-hand side evaluations (a bounded cost whatever the law's extrapolation;
#: a case inside the fitted range with lambda <= 20 needs fewer than 10^4).
MAX_RHS_EVALUATIONS = 200_000


class _Budget(Exception):
    """Raised inside solve_ivp when the right-hand side budget is spent."""


def _shape_scalar(s: float, a, b) -> tuple[float, float]:
    """Phi(s) and dPhi/ds of Eq. (U2) for one s (Python floats; `shape` for arrays)."""
    num, dnum, den, dden = 1.0, 0.0, 1.0, 0.0
    p = 1.0                                   # s^(i-1)
    for i, ai in enumerate(a, 1):
        dnum += i * ai * p
        num += ai * p * s
        p *= s
    p = 1.0
    for j, bj in enumerate(b, 1):
        dden += j * bj * p
        den += bj * p * s
        p *= s
    return num / den, (dnum * den - num * dden) / (den * den)


def solve_unified(case: CoatedPlateCase, setting: str | None = None, alpha: float | None = None,
                  rtol: float = 1e-10, atol: float = 1e-12, law: dict | None = None) -> UnifiedImpact:
    """Zener's Eq. (4) with the unified law (Eq. U1), delta(0) = 0, delta'(0) = V0 (Eq. 8), by DOP853 with event
    location of the maximum depth (d' = 0) and of separation (d = 0). alpha: Eq. (7) unless given (alpha = 0:
    the rigid plate, lambda = 0, energy conserving). Scales T (Eq. 14) and lambda = alpha m_s/T (Eq. 17) use the
    case's gamma (Eqs. 3, 63, 64), as the deep model does; they only scale the variables."""
    v0 = case.require_velocity()
    F = UnifiedLaw(case, setting, law)
    ms = case.sphere_mass
    T = time_scale(case, contact_gamma(case))
    a = zener_alpha_eq7(case) if alpha is None else float(alpha)
    if not (math.isfinite(a) and a >= 0):
        raise ValueError(f"alpha must be finite and >= 0, got {alpha!r}")
    lam = a * ms / T
    L, Fs = T * v0, ms * v0 / T            # depth and force scales
    ca, cb = [float(x) for x in F.a], [float(x) for x in F.b]
    kf, kd, c = F.k_hertz / Fs, F.k_hertz * L / Fs, F.c
    calls = [0]

    def rhs(t, y):
        # F.force and F.stiffness in scalar arithmetic (the same numbers, without numpy's per-call overhead)
        calls[0] += 1
        if calls[0] > MAX_RHS_EVALUATIONS:
            raise _Budget()
        d = max(y[0], 0.0) * L
        sq = math.sqrt(d)
        phi, dphi = _shape_scalar(c * sq, ca, cb)
        f = kf * d * sq * phi
        df = kd * sq * (1.5 * phi + 0.5 * c * sq * dphi)
        return [y[1], -lam * df * y[1] - f, f]

    peak, separation = impact_events()
    t_max = 200.0 * max(1.0, lam) ** 1.5
    try:
        sol = solve_ivp(rhs, (0.0, t_max), [0.0, 1.0, 0.0], method="DOP853", rtol=rtol, atol=atol,
                        events=(peak, separation), dense_output=True)
    except _Budget:
        raise RuntimeError(f"unified impact ODE: no separation within {MAX_RHS_EVALUATIONS} right-hand side "
                           f"evaluations (lambda = {lam:.4g}, E2/E1 = {case.modulus_ratio:.4g}, R/(2h1) = "
                           f"{case.radius_ratio:.4g})") from None
    if sol.status != 1 or len(sol.t_events[1]) == 0 or len(sol.t_events[0]) == 0:
        raise RuntimeError(f"unified impact ODE: no separation before t = {t_max} T (solver status {sol.status}: "
                           f"{sol.message})")
    tt, tc = float(sol.t_events[1][0]), float(sol.t_events[0][0])
    dm = float(sol.y_events[0][0][0])
    end = sol.y_events[1][0]
    t = np.linspace(0.0, tt, 1001)
    y = sol.sol(t)
    fm = float(F.force(dm * L))
    return UnifiedImpact(lam=lam, T=T, max_depth=dm, max_force=fm / Fs, compression_duration=tc, contact_duration=tt,
                         restitution=float(-end[1]), total_impulse=float(end[2]), max_depth_si=dm * L,
                         max_force_si=fm, compression_duration_si=tc * T, contact_duration_si=tt * T,
                         setting=F.setting, t=t, depth=y[0], depth_rate=y[1], impulse=y[2])


def conservative_max_depth(case: CoatedPlateCase, setting: str | None = None, law: dict | None = None) -> float:
    """d_m [m] of the rigid plate (alpha = 0) from energy conservation: int_0^d_m F = m_s V0^2 / 2 (cf. Eq. 22)."""
    from scipy.optimize import brentq
    F = UnifiedLaw(case, setting, law)
    e0 = 0.5 * case.sphere_mass * case.require_velocity() ** 2
    hi = case.film_thickness * 1e-3
    while F.work(hi) < e0:
        hi *= 2.0
    return brentq(lambda d: F.work(d) - e0, 0.0, hi, xtol=1e-18, rtol=1e-13)


def prediction_row(case: CoatedPlateCase, setting: str | None = None) -> dict:
    """The unified-zener model's row of analytic.model.predict (`impact_row` of its solution)."""
    return impact_row(case, solve_unified(case, setting))


def impact_row(case: CoatedPlateCase, u: UnifiedImpact) -> dict:
    """A row of analytic.model.predict from a UnifiedImpact (SI units; the same keys as the deep and shallow rows;
    no closed fits exist for the unified models, so the 'fit' entries are their solutions' values)."""
    from .waves import minimum_plate_radii
    return dict(lam=u.lam, T=u.T, setting=u.setting, plate=u.plate,
                max_depth_fit=u.max_depth_si, max_depth_ode=u.max_depth_si,
                max_force_fit=u.max_force_si, max_force_ode=u.max_force_si,
                contact_duration_fit=u.contact_duration_si, contact_duration_ode=u.contact_duration_si,
                compression_duration_ode=u.compression_duration_si,
                restitution_fit=u.restitution, restitution_ode=u.restitution,
                energy_loss_ode=u.energy_loss, total_impulse_ode=u.total_impulse,
                rayleigh_radius=minimum_plate_radii(case, u.contact_duration_si)["r_R"],
                dimensionless=u.scalars())


def hertz_ratio_at(case: CoatedPlateCase, depth, setting: str | None = None):
    """F_law / F_Hertz at depth(s) delta (Phi of Eq. U2)."""
    return UnifiedLaw(case, setting).ratio(depth)


def law_ranges(setting: str | None = None, law: dict | None = None) -> dict:
    """The ranges the law was fitted on: modulus_ratio, radius_ratio, nu1, depth_ratio (delta/(2h1))."""
    fit = law_for(setting, law)
    return {k: tuple(v) for k, v in fit["ranges"].items()}


__all__ = ["UnifiedLaw", "UnifiedImpact", "solve_unified", "unified_force", "prediction_row",
           "conservative_max_depth", "law_ranges", "load_law", "law_for", "shape", "coefficients"]

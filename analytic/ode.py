"""The dimensionless impact ODEs and their numerical solutions.

Deep impact, Eq. (15):     d'' + lam d(d^2)/dt + d^2 = 0        (= d'' + 2 lam d d' + d^2)
Shallow impact, Eq. (10) made dimensionless with T* and lambda* = alpha m_s / T*:
                           d'' + lam d(d^(3/2))/dt + d^(3/2) = 0
Both with d(0) = 0, d'(0) = 1 (Eq. 16). One function serves both: the contact-law
exponent n (2 deep, 3/2 shallow) is a parameter.

Derived histories (dimensionless): force F = d^n (Eq. 34), impulse I = int F dt
(Eq. 41), sphere velocity V = 1 - I (Eq. 45), plate-centre deflection U = I in
units of alpha m_s V0 (Eq. 47, docs/ERRATA.md); in units of T V0 the deflection is lam I.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

DEEP = 2.0
SHALLOW = 1.5
#: Relative and absolute tolerances of the adaptive DOP853 reference (`solve_reference`).
REFERENCE_RTOL = 1e-12
REFERENCE_ATOL = 1e-13


def check_lambda(lam: float) -> None:
    if not (np.isfinite(lam) and lam >= 0):
        raise ValueError(f"dissipation factor lambda must be finite and >= 0, got {lam!r}")


def rhs(lam, exponent: float):
    """Right-hand side f(t, y) of y = (d, d', I) for Eq. (15) / dimensionless Eq. (10).

    `lam` and the rows of y may be arrays (many lambda at once, `solve_many`)."""
    n = exponent
    # For an integer exponent (deep law, n = 2) the force is continued smoothly past
    # d = 0, so the step that crosses separation keeps the integrator's order;
    # d^(3/2) has no smooth continuation and is clipped at 0.
    smooth = float(n).is_integer()

    def f(t, y):
        d = y[0] if smooth else np.maximum(y[0], 0.0)
        force = d**n
        return np.array([y[1], -lam * n * d ** (n - 1.0) * y[1] - force, force])
    return f


@dataclass(frozen=True)
class ImpactSolution:
    """Dimensionless impact history and its scalars (paper notation with bars dropped).

    max_depth d_m, max_force F_m = d_m^n, compression_duration t_c (time of d_m),
    contact_duration t_t (separation), recovery_duration t_r = t_t - t_c,
    asymmetry eta = t_r / t_c (Eq. 93), total_impulse I_t (Eq. 42), restitution
    e = -d'(t_t) (Eq. 18), energy_loss xi = 1 - e^2 (Eq. 51).
    """
    lam: float
    exponent: float
    t: np.ndarray
    depth: np.ndarray
    depth_rate: np.ndarray
    impulse: np.ndarray
    max_depth: float
    compression_duration: float
    contact_duration: float
    restitution: float
    total_impulse: float
    method: str

    @property
    def force(self):
        return np.maximum(self.depth, 0.0) ** self.exponent

    @property
    def sphere_velocity(self):
        """V/V0 = 1 - I (Eq. 45)."""
        return 1.0 - self.impulse

    @property
    def plate_deflection(self):
        """U/(alpha m_s V0) = I (Eq. 47)."""
        return self.impulse

    @property
    def max_force(self):
        return self.max_depth**self.exponent

    @property
    def recovery_duration(self):
        return self.contact_duration - self.compression_duration

    @property
    def asymmetry(self):
        """eta = t_r / t_c (Eq. 93)."""
        return self.recovery_duration / self.compression_duration

    @property
    def energy_loss(self):
        """xi = 1 - V_F^2 = 1 - e^2 (Eq. 51)."""
        return 1.0 - self.restitution**2

    def scalars(self) -> dict:
        return dict(lam=self.lam, max_depth=self.max_depth, max_force=self.max_force,
                    compression_duration=self.compression_duration, contact_duration=self.contact_duration,
                    recovery_duration=self.recovery_duration, asymmetry=self.asymmetry,
                    total_impulse=self.total_impulse, restitution=self.restitution,
                    energy_loss=self.energy_loss)


def impact_events():
    """The events of an impact ODE in (depth, velocity, ...): the maximum depth (d' = 0, decreasing) and the
    separation (d = 0, decreasing; terminal), for solve_ivp."""
    def peak(t, y):
        return y[1]
    peak.direction = -1

    def separation(t, y):
        return y[0] if t > 0 else 1.0
    separation.terminal = True
    separation.direction = -1
    return peak, separation


def solve_reference(lam: float, exponent: float = DEEP, t_eval=None, rtol=REFERENCE_RTOL, atol=REFERENCE_ATOL,
                    t_max: float = 200.0) -> ImpactSolution:
    """Adaptive high-order reference (DOP853) with event detection of the maximum depth
    (d' = 0) and of separation (d = 0, decreasing)."""
    check_lambda(lam)
    peak, separation = impact_events()
    sol = solve_ivp(rhs(lam, exponent), (0.0, t_max), [0.0, 1.0, 0.0], method="DOP853",
                    rtol=rtol, atol=atol, events=(peak, separation), dense_output=True)
    if sol.status != 1 or len(sol.t_events[1]) == 0:
        raise RuntimeError(f"impact ODE (lambda={lam}, n={exponent}): no separation before t={t_max} "
                           f"(solver status {sol.status}: {sol.message})")
    tt = float(sol.t_events[1][0])
    tc = float(sol.t_events[0][0])
    dm = float(sol.y_events[0][0][0])
    y_end = sol.y_events[1][0]
    t = np.linspace(0.0, tt, 2001) if t_eval is None else np.asarray(t_eval, dtype=float)
    y = sol.sol(np.clip(t, 0.0, tt))
    return ImpactSolution(lam, exponent, t, y[0], y[1], y[2], dm, tc, tt, float(-y_end[1]),
                          float(y_end[2]), "DOP853")


def hermite(t0, h, y0, y1, s0, s1, theta):
    """Cubic Hermite interpolant on [t0, t0+h] at fraction theta (values y, slopes s)."""
    h00 = 2 * theta**3 - 3 * theta**2 + 1
    h10 = theta**3 - 2 * theta**2 + theta
    h01 = -2 * theta**3 + 3 * theta**2
    h11 = theta**3 - theta**2
    return h00 * y0 + h10 * h * s0 + h01 * y1 + h11 * h * s1


def hermite_root(h, y0, y1, s0, s1):
    """Fraction theta in [0, 1] where the Hermite cubic crosses zero (y0, y1 of opposite sign)."""
    from scipy.optimize import brentq
    return brentq(lambda th: hermite(0.0, h, y0, y1, s0, s1, th), 0.0, 1.0, xtol=1e-15)


def solve_rk4(lam: float, exponent: float = DEEP, dt: float = 1e-3, t_max: float = 200.0) -> ImpactSolution:
    """Fixed-step classical RK4, as the paper's 'numerical solution' (Section 3).

    Maximum depth and separation are located inside a step with cubic Hermite
    interpolation (4th-order consistent), so the scalars converge at 4th order.
    """
    check_lambda(lam)
    if not (0 < dt < 0.5):
        raise ValueError(f"time step dt must lie in (0, 0.5), got {dt!r}")
    f = rhs(lam, exponent)
    nmax = int(np.ceil(t_max / dt))
    ys = [np.array([0.0, 1.0, 0.0])]
    fs = [f(0.0, ys[0])]
    tc = dm = None
    for i in range(nmax):
        t, y = i * dt, ys[-1]
        k1 = fs[-1]
        k2 = f(t + dt / 2, y + dt / 2 * k1)
        k3 = f(t + dt / 2, y + dt / 2 * k2)
        k4 = f(t + dt, y + dt * k3)
        y1 = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        f1 = f(t + dt, y1)
        ys.append(y1)
        fs.append(f1)
        if tc is None and y[1] > 0 >= y1[1]:
            th = hermite_root(dt, y[1], y1[1], fs[-2][1], f1[1])
            tc = t + th * dt
            dm = hermite(0, dt, y[0], y1[0], y[1], y1[1], th)
        if y1[0] < 0 <= y[0] and t > 0:
            th = hermite_root(dt, y[0], y1[0], y[1], y1[1])
            tt = t + th * dt
            v_end = hermite(0, dt, y[1], y1[1], fs[-2][1], f1[1], th)
            imp_end = hermite(0, dt, y[2], y1[2], fs[-2][2], f1[2], th)
            Y = np.array(ys)
            tgrid = dt * np.arange(len(ys))
            return ImpactSolution(lam, exponent, tgrid, Y[:, 0], Y[:, 1], Y[:, 2], float(dm), float(tc),
                                  float(tt), float(-v_end), float(imp_end), f"RK4(dt={dt})")
    raise RuntimeError(f"RK4 (lambda={lam}, n={exponent}, dt={dt}): no separation before t={t_max}")


def conservative_max_depth(exponent: float = DEEP) -> float:
    """d_m of the lambda = 0 problem from energy conservation: d_m^(n+1)/(n+1) = 1/2
    ((3/2)^(1/3) deep, Eq. 22; (5/4)^(2/5) shallow)."""
    return ((exponent + 1.0) / 2.0) ** (1.0 / (exponent + 1.0))


def conservative_contact_duration(exponent: float = DEEP) -> float:
    """t_t of the lambda = 0 problem: 2 int_0^dm dd / sqrt(1 - 2 d^(n+1)/(n+1)),
    in closed form 2 dm B(1/(n+1), 1/2)/(n+1)."""
    from scipy.special import beta
    dm = conservative_max_depth(exponent)
    return 2.0 * dm * beta(1.0 / (exponent + 1.0), 0.5) / (exponent + 1.0)


def solve_many(lams, exponent: float = DEEP, dt: float = 2e-3, t_max: float = 60.0) -> dict:
    """Scalars of the impact ODE for many lambda at once: classical RK4 vectorised over lambda,
    maximum depth and separation located by cubic Hermite interpolation (4th order, like
    `solve_rk4`; at dt = 2e-3 the deep scalars agree with DOP853 to ~1e-11, the shallow
    ones to ~1e-6 because d^(3/2) is not smooth at separation).

    Returns arrays max_depth, compression_duration, contact_duration, restitution, total_impulse.
    """
    lam = np.asarray(lams, dtype=float)
    for v in np.atleast_1d(lam):
        check_lambda(float(v))
    rhs_t = rhs(lam, exponent)

    def f(y):
        return rhs_t(0.0, y)

    y = np.zeros((3, lam.size))
    y[1] = 1.0
    fy = f(y)
    out = {k: np.full(lam.size, np.nan) for k in
           ("max_depth", "compression_duration", "contact_duration", "restitution", "total_impulse")}
    active = np.ones(lam.size, bool)
    for i in range(int(t_max / dt)):
        k1 = fy
        k2 = f(y + dt / 2 * k1)
        k3 = f(y + dt / 2 * k2)
        k4 = f(y + dt * k3)
        y1 = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        f1 = f(y1)
        t = i * dt
        peak = active & (y[1] > 0) & (y1[1] <= 0)
        for j in np.nonzero(peak)[0]:
            th = hermite_root(dt, y[1, j], y1[1, j], fy[1, j], f1[1, j])
            out["compression_duration"][j] = t + th * dt
            out["max_depth"][j] = hermite(0, dt, y[0, j], y1[0, j], y[1, j], y1[1, j], th)
        sep = active & (y1[0] < 0) & (y[0] >= 0) & (t > 0)
        for j in np.nonzero(sep)[0]:
            th = hermite_root(dt, y[0, j], y1[0, j], y[1, j], y1[1, j])
            out["contact_duration"][j] = t + th * dt
            out["restitution"][j] = -hermite(0, dt, y[1, j], y1[1, j], fy[1, j], f1[1, j], th)
            out["total_impulse"][j] = hermite(0, dt, y[2, j], y1[2, j], fy[2, j], f1[2, j], th)
        active &= ~sep
        if not active.any():
            return out
        y, fy = y1, f1
    raise RuntimeError(f"solve_many: {int(active.sum())} of {lam.size} cases did not separate before t={t_max}")

"""Homotopy analysis method for Eq. (15) (Section 2.4, Appendix A3).

Linear operator L(d) = d'' + A dm d' + B dm d with A = lam - 0.125, B = 0.8
(Eqs. 66-68) and dm from Eq. (23). The i-th term obeys Eq. (75),
L(d_i) = f_i(t) (Eq. 30), d_i(0) = d_i'(0) = 0 (Eq. 76, i >= 1), solved by
variation of parameters (Eqs. 83-88):
    d_i = exp(-beta t) [C_i1(t) sin(w t) + C_i2(t) cos(w t)],
    C_i1 = int_0^t cos(w s)/w exp(beta s) f_i(s) ds,  C_i2 = -int_0^t sin(w s)/w exp(beta s) f_i(s) ds.
Because C_i1' sin + C_i2' cos = 0, d_i' = -beta d_i + w exp(-beta t)[C_i1 cos - C_i2 sin]
exactly, so no numerical differentiation is needed.

Two independent evaluations:
- `HAMSolution`: cumulative quadrature of Eq. (29) by Clenshaw-Curtis (Chebyshev
  interpolation on [0, t_end] and exact integration of the interpolant), any order;
- `ExpPoly` / `ham_closed_form`: exact symbolic terms c t^m exp(p t), any order;
- `first_order_eq32`: the paper's printed closed form of the 1st-order solution (Eq. 32).
"""
from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
from numpy.polynomial import Chebyshev

from .fits import max_depth_eq23
from .ode import check_lambda

A_SHIFT = 0.125  # A = lam - 0.125, Eq. (67)
B_COEF = 0.8     # Eq. (68)
#: Chebyshev-Lobatto intervals of `HAMSolution`'s Clenshaw-Curtis quadrature (nodes + 1 points).
HAM_NODES = 192


def ham_parameters(lam: float) -> tuple[float, float, float, float]:
    """(A dm, B dm, beta, omega) of Eqs. (25), (26), (78), (79)."""
    check_lambda(lam)
    dm = max_depth_eq23(lam)
    a, b = (lam - A_SHIFT) * dm, B_COEF * dm
    disc = 4.0 * b - a * a
    if disc <= 0:
        raise ValueError(f"HAM linear operator is not under-damped at lambda={lam} (4 B dm - A^2 dm^2 = {disc:.3g} <= 0)")
    return a, b, a / 2.0, math.sqrt(disc) / 2.0


def forcing(i, lam, a, b, d, dd):
    """f_i of Eq. (30) from lists d[k], dd[k] (k < i) of term values and derivatives."""
    f = a * dd[i - 1] + b * d[i - 1]
    for k in range(i):
        f = f - 2.0 * lam * d[k] * dd[i - 1 - k] - d[k] * d[i - 1 - k]
    return f


class HAMSolution:
    """n-th order HAM solution by cumulative Clenshaw-Curtis quadrature of Eq. (29)."""

    def __init__(self, lam: float, order: int, t_end: float, nodes: int = HAM_NODES):
        if order < 0 or int(order) != order:
            raise ValueError(f"HAM order must be an integer >= 0, got {order!r}")
        if not t_end > 0:
            raise ValueError(f"t_end must be > 0, got {t_end!r}")
        self.lam, self.order, self.t_end = lam, int(order), float(t_end)
        a, b, self.beta, self.omega = ham_parameters(lam)
        s = 0.5 * t_end * (1.0 - np.cos(np.pi * np.arange(nodes + 1) / nodes))  # Chebyshev-Lobatto
        w, be = self.omega, self.beta
        sin, cos, ex = np.sin(w * s), np.cos(w * s), np.exp(-be * s)
        d = [ex * sin / w]
        dd = [ex * (cos - be * sin / w)]
        self.coeffs = []  # (C_i1, C_i2) Chebyshev series for i >= 1
        for i in range(1, self.order + 1):
            f = forcing(i, lam, a, b, d, dd)
            g1 = cos / w / ex * f
            g2 = -sin / w / ex * f
            c1 = Chebyshev.fit(s, g1, nodes, domain=[0, t_end]).integ(lbnd=0.0)
            c2 = Chebyshev.fit(s, g2, nodes, domain=[0, t_end]).integ(lbnd=0.0)
            self.coeffs.append((c1, c2))
            C1, C2 = c1(s), c2(s)
            di = ex * (C1 * sin + C2 * cos)
            d.append(di)
            dd.append(-be * di + w * ex * (C1 * cos - C2 * sin))

    def terms(self, t):
        """Values and derivatives of d_0..d_n on the grid t (0 <= t <= t_end)."""
        t = np.asarray(t, dtype=float)
        if np.any(t < 0) or np.any(t > self.t_end * (1 + 1e-12)):
            raise ValueError(f"t must lie in [0, t_end={self.t_end}]")
        w, be = self.omega, self.beta
        sin, cos, ex = np.sin(w * t), np.cos(w * t), np.exp(-be * t)
        vals = [ex * sin / w]
        ders = [ex * (cos - be * sin / w)]
        for c1, c2 in self.coeffs:
            C1, C2 = c1(t), c2(t)
            di = ex * (C1 * sin + C2 * cos)
            vals.append(di)
            ders.append(-be * di + w * ex * (C1 * cos - C2 * sin))
        return vals, ders

    def depth(self, t):
        """d_nth = sum_{i<=n} d_i (Eqs. 27, 74)."""
        return np.sum(self.terms(t)[0], axis=0)

    def depth_rate(self, t):
        return np.sum(self.terms(t)[1], axis=0)

    def max_depth(self, samples: int = 2001) -> tuple[float, float]:
        """(t_c, d_m) of the n-th order solution: first zero of d' (refined by bisection)."""
        from scipy.optimize import brentq
        t = np.linspace(0, self.t_end, samples)
        v = self.depth_rate(t)
        idx = np.nonzero((v[:-1] > 0) & (v[1:] <= 0))[0]
        if len(idx) == 0:
            raise RuntimeError(f"HAM order {self.order} (lambda={self.lam}): no maximum before t={self.t_end}")
        j = idx[0]
        tc = brentq(lambda x: float(self.depth_rate(np.array([x]))[0]), t[j], t[j + 1], xtol=1e-14)
        return tc, float(self.depth(np.array([tc]))[0])

    def contact_duration(self, samples: int = 2001) -> float:
        """First return of d_nth to zero after the maximum (nan if it does not return by t_end)."""
        from scipy.optimize import brentq
        t = np.linspace(0, self.t_end, samples)
        d = self.depth(t)
        idx = np.nonzero((d[1:-1] > 0) & (d[2:] <= 0))[0]
        if len(idx) == 0:
            return float("nan")
        j = idx[0] + 1
        return brentq(lambda x: float(self.depth(np.array([x]))[0]), t[j], t[j + 1], xtol=1e-14)


def first_order_eq32(lam: float, t):
    """The closed-form 1st-order solution d_1st = d_0 + d_1 as printed in Eq. (32), with chi_1..chi_10.

    A = (lam - 0.125) d_m with d_m from Eq. (23); beta, omega from Eqs. (25), (26)."""
    _, _, be, w = ham_parameters(lam)
    dm = max_depth_eq23(lam)
    A = (lam - A_SHIFT) * dm
    t = np.asarray(t, dtype=float)
    S, Cc, E, Ei = np.sin(w * t), np.cos(w * t), np.exp(-be * t), np.exp(be * t)
    chi1 = be**4 + 10 * w**2 * be**2 + 9 * w**4
    chi2 = np.sin(2 * w * t) / (4 * w)
    chi5, chi6, chi7, chi8 = S**2, Cc**3, Cc**2, S**3
    chi9, chi10 = be**2 + 9 * w**2, be**2 + w**2
    chi3 = (2 * w**2 * be * chi6 - 2 * w**2 * be * Ei - 3 * w**3 * chi8 - be**2 * w * chi8 + be**3 * Cc * chi5
            + 3 * be * w**2 * Cc * chi5 + 2 * be**2 * w * chi7 * S)
    chi4 = (3 * w / (4 * chi9) - 3 * w / (4 * chi10)
            + E / 4 * ((3 * be * S + 3 * w * Cc) / chi10 - (be * np.sin(3 * w * t) + 3 * w * np.cos(3 * w * t)) / chi9))
    sin_bracket = (1 / w + A * (0.5 * t + chi2) / w + E * chi3 / (w**3 * chi1) + B_COEF * dm * chi5 / (2 * w**3)
                   - A * be * chi5 / (2 * w**3) - 2 * lam * be * E * chi3 / (chi1 * w**3)
                   + 2 * lam * E / (w**2 * chi1) * (-3 * w**3 * Ei - w * be**2 * Ei - 2 * w * be**2 * Cc
                                                     + 2 * w**2 * be * S + 3 * w**3 * chi6 + 3 * w * be**2 * chi6
                                                     + be**3 * chi7 * S + w**2 * be * chi7 * S))
    cos_bracket = (chi4 / w**3 + B_COEF * dm * (0.5 * t - chi2) / w**2 - 2 * lam * be * chi4 / w**3
                   + A * chi5 / (2 * w**2) - A * be * (0.5 * t - chi2) / w**2 + 2 * lam * E * chi3 / (w**2 * chi1))
    return E * (S * sin_bracket - Cc * cos_bracket)


# --- exact exponential-polynomial terms -------------------------------------------
class ExpPoly:
    """A finite sum of terms c t^m exp(p t) (complex c, p; integer m >= 0)."""

    def __init__(self, terms=None):
        self.terms = defaultdict(complex)
        for (m, p), c in (terms or {}).items():
            self.add(m, p, c)

    @staticmethod
    def key(p):
        return complex(round(p.real, 13), round(p.imag, 13))

    def add(self, m, p, c):
        self.terms[(m, self.key(complex(p)))] += c

    def __add__(self, other):
        out = ExpPoly(dict(self.terms))
        for (m, p), c in other.terms.items():
            out.add(m, p, c)
        return out

    def scale(self, s):
        return ExpPoly({k: s * c for k, c in self.terms.items()})

    def __sub__(self, other):
        return self + other.scale(-1.0)

    def __mul__(self, other):
        out = ExpPoly()
        for (m1, p1), c1 in self.terms.items():
            for (m2, p2), c2 in other.terms.items():
                out.add(m1 + m2, p1 + p2, c1 * c2)
        return out

    def derivative(self):
        out = ExpPoly()
        for (m, p), c in self.terms.items():
            if m:
                out.add(m - 1, p, c * m)
            if p != 0:
                out.add(m, p, c * p)
        return out

    def integral(self):
        """int_0^t (.) ds, exactly: int s^m e^{ps} = e^{pt} sum_j (-1)^j m!/(m-j)! t^(m-j)/p^(j+1) - (-1)^m m!/p^(m+1)."""
        out = ExpPoly()
        for (m, p), c in self.terms.items():
            if abs(p) < 1e-12:
                out.add(m + 1, 0.0, c / (m + 1))
                continue
            for j in range(m + 1):
                out.add(m - j, p, c * (-1) ** j * math.factorial(m) / math.factorial(m - j) / p ** (j + 1))
            out.add(0, 0.0, -c * (-1) ** m * math.factorial(m) / p ** (m + 1))
        return out

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        total = np.zeros_like(t, dtype=complex)
        for (m, p), c in self.terms.items():
            total += c * t**m * np.exp(p * t)
        return total.real


def ham_closed_form(lam: float, order: int) -> list[ExpPoly]:
    """Exact terms d_0..d_order of Eq. (75) as ExpPoly objects (order 1 is the closed form of Eq. 32)."""
    a, b, be, w = ham_parameters(lam)
    ep, em = complex(-be, w), complex(-be, -w)
    d = [ExpPoly({(0, ep): 1 / (2j * w), (0, em): -1 / (2j * w)})]
    dd = [d[0].derivative()]
    sinp = ExpPoly({(0, 1j * w): 1 / 2j, (0, -1j * w): -1 / 2j})
    cosp = ExpPoly({(0, 1j * w): 0.5, (0, -1j * w): 0.5})
    grow, decay = ExpPoly({(0, be): 1.0}), ExpPoly({(0, -be): 1.0})
    for i in range(1, order + 1):
        f = dd[i - 1].scale(a) + d[i - 1].scale(b)
        for k in range(i):
            f = f - (d[k] * dd[i - 1 - k]).scale(2 * lam) - d[k] * d[i - 1 - k]
        C1 = (cosp * grow * f).scale(1 / w).integral()
        C2 = (sinp * grow * f).scale(-1 / w).integral()
        di = decay * (C1 * sinp + C2 * cosp)
        d.append(di)
        dd.append(di.derivative())
    return d


# --- series expansions for Fig. A4 ----------------------------------------------
def power_series_coefficients(lam: float, degree: int) -> np.ndarray:
    """Taylor coefficients a_k of d(t) = sum a_k t^k solving Eq. (15), d(0)=0, d'(0)=1:
    (j+2)(j+1) a_{j+2} = -2 lam sum_k a_k (j+1-k) a_{j+1-k} - sum_k a_k a_{j-k}."""
    a = np.zeros(degree + 1)
    if degree >= 1:
        a[1] = 1.0
    for j in range(0, degree - 1):
        conv = sum(a[k] * a[j - k] for k in range(j + 1))
        dconv = sum(a[k] * (j + 1 - k) * a[j + 1 - k] for k in range(j + 2))
        a[j + 2] = (-2 * lam * dconv - conv) / ((j + 2) * (j + 1))
    return a


def small_parameter_expansion(lam: float, order: int) -> np.polynomial.Polynomial:
    """Perturbation series in eps of d'' + eps (2 lam d d' + d^2) = 0, d0 = t, evaluated at eps = 1:
    d_i'' = -sum_{k<i} (2 lam d_k d_{i-1-k}' + d_k d_{i-1-k}), d_i(0) = d_i'(0) = 0."""
    P = np.polynomial.Polynomial
    d = [P([0.0, 1.0])]
    for i in range(1, order + 1):
        rhs = P([0.0])
        for k in range(i):
            rhs = rhs - 2 * lam * d[k] * d[i - 1 - k].deriv() - d[k] * d[i - 1 - k]
        d.append(rhs.integ(2))
    return sum(d[1:], d[0])

"""Plate deflection away from the impact centre (Section 3.2, Eqs. 48-50; Sneddon 1951, art. 20.3).

For a point force on an infinite plate (mass per area m, bending stiffness D),
a unit impulse gives w(r, t) = (2 alpha/pi) [pi/2 - Si(x)], x = r^2/(32 alpha D t),
alpha = 1/(8 sqrt(m D)) (Eq. 5). Convolving with F(t) and integrating by parts
gives Eq. (48); a constant force over [0, t_t] gives Eq. (49) with
H(x) = pi/2 - Si(x) + x Ci(x) - sin(x), since d/dt [t H(c/t)] = pi/2 - Si(c/t).
"""
from __future__ import annotations

import numpy as np
from scipy.special import sici


def H(x):
    """H(x) = pi/2 - Si(x) + x Ci(x) - sin(x) (after Eq. 49); H(0) = pi/2."""
    x = np.asarray(x, dtype=float)
    si, ci = sici(np.where(x > 0, x, 1.0))
    out = np.pi / 2 - si + x * ci - np.sin(x)
    return np.where(x > 0, out, np.pi / 2)


def _tH(c, t):
    """t H(c/t) for t > 0, and 0 for t <= 0 (the limit)."""
    t = np.asarray(t, dtype=float)
    safe = np.where(t > 0, t, 1.0)
    return np.where(t > 0, safe * H(c / safe), 0.0)


def deflection_constant_force(r, t, alpha, bending_stiffness, total_impulse, contact_duration):
    """omega(r, t) of Eq. (49): the force is taken constant, I_t/t_t, during [0, t_t].

    Works in any consistent units: with alpha -> 1, D -> alpha D T ... use
    `deflection_dimensionless` for Eq. (50). r in m, t in s, result in m.
    """
    c = np.asarray(r, dtype=float) ** 2 / (32.0 * alpha * bending_stiffness)
    pref = 2.0 * alpha * total_impulse / (np.pi * contact_duration)
    return pref * (_tH(c, t) - _tH(c, np.asarray(t) - contact_duration))


def deflection_dimensionless(r, tbar, alpha, bending_stiffness, time_scale, total_impulse, contact_duration):
    """omega-bar = omega/(alpha m_s V0) of Eq. (50); tbar = t/T, I_t and t_t dimensionless."""
    c = np.asarray(r, dtype=float) ** 2 / (32.0 * alpha * bending_stiffness * time_scale)
    pref = 2.0 * total_impulse / (np.pi * contact_duration)
    return pref * (_tH(c, tbar) - _tH(c, np.asarray(tbar) - contact_duration))


def impulse_response(r, tau, alpha, bending_stiffness):
    """Deflection per unit impulse, g(r, tau) = (2 alpha/pi)[pi/2 - Si(r^2/(32 alpha D tau))], tau > 0."""
    tau = np.asarray(tau, dtype=float)
    x = np.asarray(r, dtype=float) ** 2 / (32.0 * alpha * bending_stiffness * np.where(tau > 0, tau, 1.0))
    return np.where(tau > 0, 2 * alpha / np.pi * (np.pi / 2 - sici(x)[0]), 0.0)


def step_response(r, tau, alpha, bending_stiffness):
    """Deflection under a unit force switched on at tau = 0: int_0^tau g = (2 alpha/pi) tau H(c/tau),
    c = r^2/(32 alpha D) (the identity behind Eq. 49)."""
    c = np.asarray(r, dtype=float) ** 2 / (32.0 * alpha * bending_stiffness)
    return 2.0 * alpha / np.pi * _tH(c, tau)


def deflection_convolution(r, t, force_t, force, alpha, bending_stiffness):
    """omega(r, t) for any force history (Eq. 48): omega = int_0^t F(u) g(r, t - u) du.

    The force is taken piecewise constant (interval means of the samples force_t,
    force) and each piece is convolved exactly with the impulse response through its
    closed-form integral `step_response`; the error is O(dt^2) in the sampling of F.
    Valid at r = 0 too, where the sin-kernel form of Eq. (48) degenerates."""
    ft, fv = np.asarray(force_t, float), np.asarray(force, float)
    if ft.ndim != 1 or ft.shape != fv.shape or np.any(np.diff(ft) <= 0):
        raise ValueError("force_t must be increasing and force the same length")
    fmean = 0.5 * (fv[1:] + fv[:-1])
    t = np.atleast_1d(np.asarray(t, dtype=float))
    # sum_j F_j [S(t - u_j) - S(t - u_{j+1})], S the step response (zero for negative argument)
    S = step_response(r, t[:, None] - ft[None, :], alpha, bending_stiffness)
    return np.sum(fmean[None, :] * (S[:, :-1] - S[:, 1:]), axis=1)

"""Closed fits of the paper (dimensionless, functions of lambda or lambda*).

Deep impact (Section 2.3, 3.1-3.3, Appendix A4) and the shallow (Hertz/Zener)
counterparts of Table 1 (from Peng et al. 2021b).
"""
from __future__ import annotations

import numpy as np

from .ode import check_lambda

C_DEEP = 1.5 ** (-2.0 / 3.0)   # (3/2)^(-2/3), Eq. (22)
C_SHALLOW = 1.25 ** (-0.6)      # 1.25^(-3/5), Table 1


def _lam(lam):
    arr = np.asarray(lam, dtype=float)
    for v in np.atleast_1d(arr):
        check_lambda(float(v))
    return arr


def max_depth_eq23(lam):
    """d_m = (lam + (3/2)^(-2/3))^(-1/2) (Eq. 23)."""
    return (_lam(lam) + C_DEEP) ** -0.5


def max_force_eq35(lam):
    """F_m = (lam + (3/2)^(-2/3))^(-1) (Eqs. 35, 90)."""
    return (_lam(lam) + C_DEEP) ** -1.0


def contact_duration_eq36(lam):
    """t_t = 3.210 exp(0.476 lam^1.182) (Eqs. 36, 91)."""
    return 3.210 * np.exp(0.476 * _lam(lam) ** 1.182)


def compression_duration_eq37(lam):
    """t_c = 1.605 exp(-0.158 lam^0.697) (Eqs. 37, 92)."""
    return 1.605 * np.exp(-0.158 * _lam(lam) ** 0.697)


def total_impulse_eq43(lam):
    """I_t = 1 + exp(-1.730 lam) (Eq. 43)."""
    return 1.0 + np.exp(-1.730 * _lam(lam))


def energy_loss_eq54(lam):
    """xi = 1 - exp(-3.460 lam) (Eq. 54)."""
    return 1.0 - np.exp(-3.460 * _lam(lam))


def energy_loss_eq56(lam):
    """xi = 3.460 lam, small-lambda expansion of Eq. (54) (Eq. 56)."""
    return 3.460 * _lam(lam)


def restitution_eq55(lam):
    """e = exp(-1.730 lam) (Eq. 55)."""
    return np.exp(-1.730 * _lam(lam))


def energy_loss_eq52(total_impulse):
    """xi = 2 I_t - I_t^2 (Eq. 52)."""
    return 2.0 * total_impulse - total_impulse**2


def restitution_eq53(total_impulse):
    """e = I_t - 1 (Eq. 53)."""
    return total_impulse - 1.0


# --- shallow impact, Table 1 ------------------------------------------------------
def shallow_max_depth(lam_star):
    """d*_m / (T* V0) = (lam* + 1.25^(-3/5))^(-2/3) (Table 1)."""
    return (_lam(lam_star) + C_SHALLOW) ** (-2.0 / 3.0)


def shallow_contact_duration(lam_star):
    """t*_t / T* = 3.214 exp(0.23 lam*^1.80) (Table 1)."""
    return 3.214 * np.exp(0.23 * _lam(lam_star) ** 1.80)


def shallow_total_impulse(lam_star):
    """I*_t / (m_s V0) = 1 + exp(-1.378 lam*) (Table 1, docs/ERRATA.md)."""
    return 1.0 + np.exp(-1.378 * _lam(lam_star))


def shallow_energy_loss(lam_star):
    """xi* = 1 - exp(-2.755 lam*) (Table 1)."""
    return 1.0 - np.exp(-2.755 * _lam(lam_star))


def shallow_restitution(lam_star):
    """e* = exp(-1.378 lam*) (Table 1)."""
    return np.exp(-1.378 * _lam(lam_star))

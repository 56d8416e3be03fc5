"""Convergence evidence from three resolutions: the observed order and the Richardson extrapolation."""
from __future__ import annotations

import numpy as np


def observed_order(coarse: float, medium: float, fine: float, ratio: float = 2.0) -> dict:
    """Observed convergence order p = log(|f_c - f_m| / |f_m - f_f|) / log(ratio) of three resolutions refined
    by `ratio`, and the Richardson extrapolation f_f + (f_f - f_m)/(ratio^p - 1). Neither is claimed (None) when
    the changes oscillate; the extrapolation is None when p <= 0 (the changes do not shrink)."""
    d1, d2 = medium - coarse, fine - medium
    if d1 == 0 or d2 == 0 or d1 * d2 < 0:
        return dict(order=None, extrapolated=None, change=d2 / fine)
    p = float(np.log(abs(d1) / abs(d2)) / np.log(ratio))
    return dict(order=p, extrapolated=fine + d2 / (ratio**p - 1) if p > 0 else None, change=d2 / fine)

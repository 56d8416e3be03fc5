"""The least-squares searches of calibration.fit try exponents that overflow x^p without a RuntimeWarning, and see
such a trial as a rejected step (not a NaN)."""
import warnings

import numpy as np
import pytest

from coatimpact.analytic.contact import PAPER_G, gamma1_formula, gamma1_wellposed
from coatimpact.calibration.fit import OVERFLOW_RESIDUAL, fit_gamma1_wellposed, residual_of


def two_column_surface():
    """The paper's Eq. (63) at two E2/E1 (6 and sqrt(6 * 100)) x three R/(2h1) (2 to 100): the exponent p of the
    well-posed form is not identified (any p != 0 gives the same fit), so the search tries large ones."""
    x, y = (a.ravel() for a in np.meshgrid((6.0, 600.0 ** 0.5), np.geomspace(2, 100, 3), indexing="ij"))
    return x, y, gamma1_formula(x, y, PAPER_G)


def test_wellposed_fit_of_a_known_surface_raises_no_runtime_warning():
    # Against per-column straight lines in ln y (np.polyfit): with two distinct E2/E1 the well-posed form is exactly
    # an independent line A_i + C_i ln y per column, for every exponent p != 0, so its best fit is theirs.
    x, y, g = two_column_surface()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        f = fit_gamma1_wellposed(x, y, g)
    assert np.all(np.isfinite(f["coefficients"]))
    lines = np.concatenate([np.polyval(np.polyfit(np.log(y[x == c]), g[x == c], 1), np.log(y[x == c]))
                            for c in np.unique(x)])
    order = np.argsort(x, kind="stable")
    best_rms = np.sqrt(np.mean((lines - g[order]) ** 2))
    assert f["rms"] == pytest.approx(best_rms, rel=1e-6)
    assert np.max(np.abs(gamma1_wellposed(x, y, f["coefficients"]) - g)) == pytest.approx(f["max_abs_residual"])


def test_an_overflowing_trial_is_a_large_finite_residual_not_a_nan():
    # x^p with p = 1000 overflows; B x^p + D x^p ln y is inf - inf = NaN without the guard
    x, y, g = two_column_surface()
    r = residual_of(lambda c: gamma1_wellposed(x, y, c), g)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        trial = r(np.array([1.0, 1.0, 0.0, -1.0, 1000.0]))
    assert np.all(trial == OVERFLOW_RESIDUAL)
    finite = r(np.array([1.0, 0.0, 0.0, 0.0, 1.0]))
    assert finite == pytest.approx(1.0 - g)


def test_non_positive_ratios_are_a_named_error():
    x, y, g = two_column_surface()
    with pytest.raises(ValueError, match="modulus_ratio E2/E1 and radius_ratio R/\\(2h1\\) must be > 0"):
        fit_gamma1_wellposed(-x, y, g)

"""A full `make calibrate-gamma` reproduces the committed coefficients (make test-full; about half an hour).

The committed file (analytic/data/gamma_coefficients.json) stores every FEM gamma it was fitted to. A fresh full
run must give the same gamma at every point to 1e-6 (relative) and the same fitted surfaces. G of Eq. (63) is
ill-conditioned, so G itself is compared only to what its conditioning allows: the well-posed form's fitted surface at
the grid points to 1e-6, Eq. (63)'s to its measured non-uniqueness (below), and each G_i to cond(J) times the largest
point difference (plus round-off).
"""
import json

import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)

from coatimpact.analytic.contact import DEFAULT_COEFFICIENTS, gamma1_formula, gamma1_wellposed, gamma2_formula

pytestmark = [pytest.mark.fem, pytest.mark.full]


def test_full_calibration_reproduces_the_committed_coefficients(tmp_path):
    from coatimpact.calibration.run import main
    committed = json.loads(DEFAULT_COEFFICIENTS.read_text())
    assert "+dirty" not in committed["provenance"]["code_revision"], "committed coefficients come from a dirty tree"
    assert main(["--out", str(tmp_path)]) == 0
    fresh = json.loads((tmp_path / "gamma_coefficients.json").read_text())
    a = np.array([p["gamma1_fem"] for p in committed["gamma1_points"]])
    b = np.array([p["gamma1_fem"] for p in fresh["gamma1_points"]])
    assert [(p["modulus_ratio"], p["radius_ratio"]) for p in committed["gamma1_points"]] == \
        [(p["modulus_ratio"], p["radius_ratio"]) for p in fresh["gamma1_points"]]
    np.testing.assert_allclose(b, a, rtol=1e-6)
    np.testing.assert_allclose([p["gamma2_fem"] for p in fresh["gamma2_points"]],
                               [p["gamma2_fem"] for p in committed["gamma2_points"]], rtol=1e-6)
    x = np.array([p["modulus_ratio"] for p in committed["gamma1_points"]])
    y = np.array([p["radius_ratio"] for p in committed["gamma1_points"]])
    # the well-posed form (cond(J) ~ 1e2): its fitted surface follows the points to 1e-6
    wp_fresh, wp_committed = fresh["gamma1_wellposed"], committed["gamma1_wellposed"]
    np.testing.assert_allclose(gamma1_wellposed(x, y, wp_fresh["coefficients"]),
                               gamma1_wellposed(x, y, wp_committed["coefficients"]), rtol=1e-6)
    # Eq. (63) (cond(J) ~ 1e12) is not unique in its surface: two Levenberg-Marquardt starts on the SAME committed
    # points end with surfaces 2.0e-5 apart (costs 1.22160e-2 and 1.22164e-2, measured 2026-12-18); a fresh run whose
    # points moved by 1e-8 lands 1.5e-5 away. Its surface is compared to 1e-4, five times that non-uniqueness.
    np.testing.assert_allclose(gamma1_formula(x, y, fresh["G"]), gamma1_formula(x, y, committed["G"]), rtol=1e-4)
    n1 = np.array([p["nu1"] for p in committed["gamma2_points"]])
    n2 = np.array([p["nu2"] for p in committed["gamma2_points"]])
    np.testing.assert_allclose(gamma2_formula(n1, n2, fresh["g"]), gamma2_formula(n1, n2, committed["g"]), rtol=1e-6)
    tol = committed["gamma1_jacobian_condition"] * max(float(np.max(np.abs(b / a - 1))), 1e-12)
    np.testing.assert_allclose(fresh["G"], committed["G"], rtol=max(tol, 1e-9), atol=1e-9)

"""Plate scaling (Eqs. 5-7, 14, 17, 19), contact laws, gamma, critical velocity, Table A2."""
import math

import numpy as np
import pytest
from conftest import LAMBDA06_OPTIONS

from coatimpact.analytic.case import CoatedPlateCase, table_a1_case
from coatimpact.analytic.contact import (conway_force, constrained_modulus_factor, corrected_force, gamma1, gamma2,
                              gamma1_formula, hertz_force)
from coatimpact.analytic.critical import critical_depth, critical_velocity_eq61, critical_velocity_numerical
from coatimpact.analytic.deflection import H, deflection_constant_force, deflection_convolution, impulse_response
from coatimpact.analytic.plate import (bending_stiffness, bending_stiffness_exact, dissipation_factor, dissipation_factor_eq19,
                            shallow_dissipation_factor, shallow_dissipation_factor_table1, time_scale, zener_alpha,
                            zener_alpha_eq7)
from coatimpact.analytic.table_a2 import TABLE_A2, table_a2_check, table_a2_summary


def random_cases(n, seed=1):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield CoatedPlateCase(
            sphere_radius=rng.uniform(0.2e-3, 5e-3), sphere_density=rng.uniform(1e3, 8e3),
            film_thickness=rng.uniform(20e-6, 500e-6), film_youngs_modulus=rng.uniform(0.5e9, 10e9),
            film_poisson_ratio=rng.uniform(0.0, 0.45), film_density=rng.uniform(900, 2000),
            plate_thickness=rng.uniform(0.3e-3, 3e-3), plate_youngs_modulus=rng.uniform(50e9, 210e9),
            plate_poisson_ratio=rng.uniform(0.2, 0.35), plate_density=rng.uniform(2e3, 8e3),
            impact_velocity=rng.uniform(0.1, 100), gamma=rng.uniform(0.8, 1.2))


def test_eq19_equals_alpha_ms_over_T_for_random_inputs():
    for case in random_cases(50):
        assert dissipation_factor_eq19(case) == pytest.approx(dissipation_factor(case), rel=1e-12)
        # Eq. (7) is Eq. (5) with Eq. (6) substituted
        assert zener_alpha_eq7(case) == pytest.approx(zener_alpha(case), rel=1e-12)
        # T of Eq. (14) reproduces the ODE scaling: k T^3 V0 = m_s
        k = corrected_force(case, 1.0)
        assert k * time_scale(case) ** 3 * case.impact_velocity == pytest.approx(case.sphere_mass, rel=1e-12)
        # Table 1's lambda* is alpha m_s / T*, the coefficient of Eq. (10) made dimensionless
        assert shallow_dissipation_factor_table1(case) == pytest.approx(shallow_dissipation_factor(case), rel=1e-12)


def test_bending_stiffness_eq6_against_exact_two_layer_plate():
    # Plate alone: D = E2' (2h2)^3 / 12 exactly.
    bare = table_a1_case(0.3e-3).with_(film_youngs_modulus=1.0)
    assert bending_stiffness_exact(bare) == pytest.approx(bare.plate_effective_modulus * bare.plate_thickness**3 / 12,
                                                          rel=1e-8)
    # The paper: "relative error of Eq. (6) is less than 2.6 %". Over Table A2's plates it is below 2 %.
    errs = [abs(bending_stiffness(c) / bending_stiffness_exact(c) - 1)
            for c in (table_a1_case(h2 * 1e-3, v0) for _, h2, v0 in TABLE_A2)]
    assert max(errs) < 0.026


def test_contact_laws():
    case = table_a1_case(0.3e-3)
    E1p, R, t = case.film_effective_modulus, case.sphere_radius, case.film_thickness
    assert hertz_force(case, 1e-6) == pytest.approx(4 / 3 * E1p * math.sqrt(R) * 1e-9)
    assert conway_force(case, 1e-5) == pytest.approx(math.pi * E1p * R * 1e-10 / t)
    assert corrected_force(case, 1e-5, gamma=0.9) == pytest.approx(0.9 * conway_force(case, 1e-5))


def test_gamma1_printed_value_and_clipping():
    assert round(gamma1(18, 9), 3) == 0.996  # Appendix A2
    assert gamma1(150, 200) == 1.0
    assert gamma1(150, 9) == pytest.approx(gamma1(100, 9))
    with pytest.warns(UserWarning, match="E2/E1"):
        gamma1(3, 9)
    with pytest.warns(UserWarning, match="R/\\(2h1\\)"):
        gamma1(18, 1)


def test_gamma2_without_coefficients_only_at_reference_poisson(tmp_path):
    missing = tmp_path / "none.json"
    assert gamma2(0.21, 0.21, path=missing) == 1.0
    with pytest.raises(ValueError, match="g1..g10"):
        gamma2(0.3, 0.21, path=missing)


def test_constrained_modulus_limit():
    assert constrained_modulus_factor(0.21) == pytest.approx(1.076, abs=5e-4)


def test_critical_velocity_eq61_equals_root_of_eq60():
    for case in list(random_cases(20, seed=3)) + [table_a1_case(h2 * 1e-3, v) for _, h2, v in TABLE_A2[:5]]:
        assert critical_velocity_eq61(case) == pytest.approx(critical_velocity_numerical(case), rel=1e-9)


def test_critical_depth_equates_the_work_of_both_laws():
    case = table_a1_case(0.3e-3, 1.0)
    dcr = critical_depth(case)
    from scipy.integrate import quad
    w_deep = quad(lambda d: float(corrected_force(case, d)), 0, dcr)[0]
    w_hertz = quad(lambda d: float(hertz_force(case, d)), 0, dcr)[0]
    assert w_deep == pytest.approx(w_hertz, rel=1e-10)


def test_table_a2_recomputed():
    rows = {r["printed_lambda"]: r for r in table_a2_check()}
    # every row but lambda = 0.30 reproduces the printed two decimals; with gamma = 1 exactly (to 5e-5, the
    # rounding of the printed V0), with gamma = 0.996 shifted by gamma^(1/3) - 1 = -0.13 %
    for lam, r in rows.items():
        if lam != 0.30:
            assert not r["flagged"] and abs(r["relative_difference_gamma1"]) < 5e-5, r
            assert r["relative_difference"] == pytest.approx(0.9961**(1 / 3) - 1, abs=5e-5)
    # the printed row lambda = 0.30 (h2 = 0.3 mm, V0 = 36.773 m/s) gives lambda = 0.526: flagged
    assert rows[0.30]["flagged"] and rows[0.30]["recomputed_lambda"] == pytest.approx(0.526, abs=1e-3)
    summary = table_a2_summary()
    assert summary["reproduced"] == 23 and summary["used_gamma_one"]


def test_claim_verdicts_are_computed():
    # the "gamma1 tends to 1" verdict follows the numbers: Eq. 63 moves away from 1 along R/(2h1) at E2/E1 = 6
    from coatimpact.calibration.fit import approach_to_one
    m, r = np.array([6.0, 100.0]), np.array([2.0, 100.0])
    towards = approach_to_one(m, r, np.array([[1.5, 1.2], [1.2, 1.0]]))
    away = approach_to_one(m, r, gamma1_formula(m[:, None], r[None, :]))
    assert towards["holds"] and not away["holds"] and away["steps_away_radius"] >= 1


def brute_force_deflection(r, t, force, alpha, D, n=400001):
    """omega = int_0^t F(u) g(r, t-u) du by the trapezoid rule on a very fine grid (independent check)."""
    u = np.linspace(0.0, t, n)
    return np.trapezoid(force(u) * impulse_response(r, t - u, alpha, D), u)


def test_H_and_eq49_against_brute_force_quadrature():
    assert float(H(0.0)) == pytest.approx(math.pi / 2)
    case = table_a1_case(0.3e-3, 54.398)
    a, D = zener_alpha_eq7(case), bending_stiffness(case)
    It, tt = 1e-3, 4e-6
    for r in (0.0, 2e-3, 5e-3):
        for t in (1e-6, 3e-6, 6e-6):
            const = lambda u: np.where(u <= tt, It / tt, 0.0)
            assert deflection_constant_force(r, t, a, D, It, tt) == pytest.approx(
                brute_force_deflection(r, t, const, a, D), rel=2e-4, abs=1e-12)
    # r = 0: the plate centre follows U = alpha I(t) (Eq. 46)
    assert deflection_constant_force(0.0, 2e-6, a, D, It, tt) == pytest.approx(a * It / 2)


def test_convolution_eq48_for_a_half_sine_force():
    case = table_a1_case(0.3e-3, 54.398)
    a, D = zener_alpha_eq7(case), bending_stiffness(case)
    tt, Fm = 4e-6, 300.0
    force = lambda u: np.where((u >= 0) & (u <= tt), Fm * np.sin(np.pi * np.clip(u, 0, tt) / tt), 0.0)
    ft = np.linspace(0, tt, 801)
    for r in (0.0, 3e-3):
        for t in (2e-6, 5e-6, 1.5e-5):
            got = deflection_convolution(r, t, ft, force(ft), a, D)[0]
            assert got == pytest.approx(brute_force_deflection(r, t, force, a, D), rel=1e-4)
    # r = 0: alpha I(t)
    impulse = Fm * tt / np.pi * (1 - np.cos(np.pi * 2e-6 / tt))
    assert deflection_convolution(0.0, 2e-6, ft, force(ft), a, D)[0] == pytest.approx(a * impulse, rel=1e-5)


@pytest.mark.parametrize("field,value,match", [
    ("film_poisson_ratio", 0.5, r"\(-1, 0.5\)"), ("plate_poisson_ratio", -1.0, r"\(-1, 0.5\)"),
    ("film_thickness", 0.0, "film_thickness"), ("plate_youngs_modulus", -1.0, "plate_youngs_modulus"),
    ("sphere_density", float("nan"), "sphere_density"), ("impact_velocity", -2.0, "impact_velocity")])
def test_bad_input_names_the_parameter(field, value, match):
    with pytest.raises(ValueError, match=match):
        table_a1_case(0.3e-3, **{"impact_velocity": 10.0, field: value})


def test_velocity_is_required_for_impact_quantities():
    with pytest.raises(ValueError, match="impact_velocity"):
        dissipation_factor(table_a1_case(0.3e-3))


def test_cli_predict_runs(capsys):
    from coatimpact.cli import main
    rc = main(["predict", *LAMBDA06_OPTIONS])
    out = capsys.readouterr().out
    assert rc == 0 and "regime: deep" in out and "5.99" in out  # Table A2: lambda = 0.60
    bad = list(LAMBDA06_OPTIONS)
    bad[bad.index("--film-poisson-ratio") + 1] = "0.7"
    rc = main(["predict", *bad])
    assert rc == 2 and "film_poisson_ratio" in capsys.readouterr().err


def test_gamma2_from_a_coefficient_file(tmp_path):
    import json
    g = [1.0, 0.5, 0.1, 0, 0, 0, 0, 0, 0, 0]   # gamma2 = (1 + 0.5 nu1 + 0.1 nu2), normalised at (0.21, 0.21)
    p = tmp_path / "c.json"
    p.write_text(json.dumps({"g": g}))
    assert gamma2(0.21, 0.21, path=p) == pytest.approx(1.0)
    assert gamma2(0.4, 0.3, path=p) == pytest.approx((1 + 0.2 + 0.03) / (1 + 0.105 + 0.021))
    p.write_text(json.dumps({"g": [1.0, 2.0]}))
    with pytest.raises(ValueError, match="g1..g10"):
        gamma2(0.3, 0.3, path=p)


def test_paper_gamma1_fit_is_discontinuous_at_its_clipping_rule_and_not_tending_to_one():
    # App. A2: "when both ratios are greater than 100, take gamma1 = 1" and "gamma1 tends to 1 with the
    # increase of E2/E1 and R/(2h1)". With the printed G1..G6, Eq. 63 gives 1.0605 at (100, 100): a 6 % jump
    # to 1 just beyond, and gamma1 falls with R/(2h1) at E2/E1 = 6 (0.314 at 100).
    from coatimpact.analytic.contact import PAPER_G, gamma1_formula
    assert float(gamma1_formula(100, 100, PAPER_G)) == pytest.approx(1.0605, abs=5e-4)
    assert gamma1(101, 101) == 1.0
    assert gamma1(6, 100) < 0.35 < gamma1(6, 2)


def test_observed_order_recovers_a_known_power_law():
    # f(h) = 1 + 0.3 h^1.7 sampled at h = 4, 2, 1: p = 1.7 exactly and the extrapolation is f(0) = 1
    from coatimpact.runs.convergence import observed_order
    f = [1 + 0.3 * h**1.7 for h in (4.0, 2.0, 1.0)]
    c = observed_order(*f)
    assert c["order"] == pytest.approx(1.7, rel=1e-12) and c["extrapolated"] == pytest.approx(1.0, rel=1e-12)
    assert observed_order(1.0, 1.1, 1.05)["order"] is None     # oscillating: no order claimed
    assert observed_order(1.0, 1.01, 1.03)["extrapolated"] is None   # growing changes: no extrapolation

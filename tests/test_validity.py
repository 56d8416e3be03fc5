"""The model's validity domain (analytic.validity) through predict() and the `coatimpact` CLI.

Expected values come from outside the code under test: the paper's numbers (Table A2, gamma1 = 0.996
of Appendix A2, the 0.4 calibration depth, lambda in [0, 1.3], Eq. 63's fitted range) and Eq. (23)'s
closed form d_m = T V0 (lambda + (3/2)^(-2/3))^(-1/2) written out below from Eqs. (7), (11), (14), (17).
"""
import json
import math
import warnings

import pytest
from conftest import LAMBDA06_OPTIONS

from coatimpact.analytic.case import table_a1_case
from coatimpact.cli import main as predict_main
from coatimpact.analytic.critical import critical_velocity_numerical
from coatimpact.analytic.model import predict
from coatimpact.analytic.validity import ValidityError, ValidityWarning

#: Appendix A2: gamma1 = 0.996 at E2/E1 = 18, R/(2h1) = 9 (docs/ERRATA.md), gamma2 = 1 at nu1 = nu2 = 0.21.
PAPER_GAMMA_TABLE_A1 = 0.996
TABLE_A1 = dict(R=0.9e-3, rho_s=2500.0, t1=0.1e-3, E1=4e9, nu1=0.21, rho1=1200.0, E2=72e9, nu2=0.21, rho2=2500.0)


def options(plate_thickness, velocity, **extra):
    """LAMBDA06_OPTIONS with another plate thickness and V0 (and any option replaced)."""
    opts = list(LAMBDA06_OPTIONS)
    extra = {"--plate-thickness": plate_thickness, "--impact-velocity": velocity, **extra}
    for flag, value in extra.items():
        opts[opts.index(flag) + 1] = str(value)
    return opts


def eq23_closed_form(t2, V0, gamma=PAPER_GAMMA_TABLE_A1, R=0.9e-3, rho_s=2500.0, t1=0.1e-3, E1=4e9, nu1=0.21,
                     rho1=1200.0, E2=72e9, nu2=0.21, rho2=2500.0):
    """(lambda, T, d_m) of Eqs. (7), (11), (14), (17), (23), written out independently of analytic/."""
    h1, h2 = t1 / 2, t2 / 2
    E1p, E2p = E1 / (1 - nu1**2), E2 / (1 - nu2**2)
    ms = rho_s * 4 / 3 * math.pi * R**3
    k = gamma * math.pi * E1p * R / t1
    T = (ms / (k * V0)) ** (1 / 3)
    alpha = (math.sqrt(3 * rho2 / E2p) / (16 * rho2 * h2**2) / math.sqrt(1 + 3 * h1 * E1p / (h2 * E2p))
             / math.sqrt(1 + rho1 * h1 / (rho2 * h2)))
    lam = alpha * ms / T
    return lam, T, T * V0 * (lam + 1.5 ** (-2 / 3)) ** -0.5


#: These tests are about the models' validity domain: the recommendation's own findings are left out (conftest).
pytestmark = pytest.mark.usefixtures("without_the_recommenders_table")


def findings(case, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = predict(case, **kw)
    issued = [w.message for w in caught if issubclass(w.category, ValidityWarning)]
    return r, issued


def test_a_case_well_inside_the_domain_gives_no_warning(capsys):
    # Table A2 row lambda = 0.40 (h2 = 0.3 mm, V0 = 16.118 m/s): d_m/(2h1) = 0.24 by Eq. (23), lambda in [0, 1.3].
    lam, _, dm = eq23_closed_form(0.6e-3, 16.118)
    assert lam == pytest.approx(0.40, abs=0.005) and dm / 0.1e-3 < 0.3 and 2 * math.sqrt(2 * 0.9e-3 * dm) < 0.6e-3
    r, issued = findings(table_a1_case(0.3e-3, 16.118))
    assert r["validity"] == [] and issued == []
    predict(table_a1_case(0.3e-3, 16.118), strict=True)  # does not raise
    assert predict_main(["predict", *options(6e-4, 16.118), "--strict"]) == 0
    out, err = capsys.readouterr()
    assert err == "" and "regime: deep" in out


def test_table_a2_lambda06_row_is_beyond_the_gamma_calibration_depth_only(capsys):
    # The paper's own lambda = 0.6 case (Fig. 4): Eq. (23) gives d_m/(2h1) = 0.494 > 0.4 (Appendix A2's depth),
    # everything else is inside: lambda = 0.6, E2/E1 = 18, R/(2h1) = 9, nu = 0.21, V0 >> V_cr.
    lam, _, dm = eq23_closed_form(0.6e-3, 54.398)
    assert lam == pytest.approx(0.60, abs=0.005) and dm / 0.1e-3 == pytest.approx(0.494, abs=0.002)
    r, issued = findings(table_a1_case(0.3e-3, 54.398))
    assert [w.quantity for w in r["validity"]] == ["d_m/(2h1)"] and len(issued) == 1
    w = r["validity"][0]
    assert w.valid_range == (0.0, 0.4) and w.model == "deep" and "[0, 0.4]" in str(w) and "Appendix A2" in str(w)
    assert w.value == pytest.approx(dm / 0.1e-3, rel=0.01)   # Eq. (23) is within 1 % of the ODE (Fig. 3)
    # CLI: one warning line, exit 0; --strict: one error line, exit 2
    assert predict_main(["predict", *LAMBDA06_OPTIONS]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("warning: ") and "d_m/(2h1)" in err[0]
    assert predict_main(["predict", *LAMBDA06_OPTIONS, "--strict"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.splitlines()) == 1 and err.startswith("coatimpact: error: ") and "0.4" in err
    with pytest.raises(ValidityError) as exc:
        predict(table_a1_case(0.3e-3, 54.398), strict=True)
    assert isinstance(exc.value, ValueError) and exc.value.quantity == "d_m/(2h1)"


@pytest.mark.parametrize("velocity", [200.0, 1e6])
def test_a_depth_beyond_the_film_thickness_is_an_error(velocity, capsys):
    # Reported: 200 m/s gave d_m = 0.106 mm, 1e6 m/s d_m = 9.9 mm for a 0.1 mm film. Eq. (23) agrees: impossible.
    lam, T, dm = eq23_closed_form(0.6e-3, velocity)
    assert dm > 0.1e-3
    with pytest.raises(ValidityError) as exc:
        predict(table_a1_case(0.3e-3, velocity))
    e = exc.value
    assert isinstance(e, ValueError) and e.model == "deep" and "d_m" in e.quantity
    assert e.valid_range == (0.0, 0.1e-3) and "2h1" in str(e)
    # the ODE's d_m against the closed form of Eq. 23 (the fit is within 1 % up to lambda = 1.3, and at 15.8 too)
    assert e.value == pytest.approx(dm, rel=0.01)
    # the error is not a warning: strict or not, exit 2 with one line
    assert predict_main(["predict", *options(6e-4, velocity)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.splitlines()) == 1 and err.startswith("coatimpact: error: ") and "2h1" in err


def test_1e6_case_is_the_lambda_15_8_case():
    lam, _, _ = eq23_closed_form(0.6e-3, 1e6)
    assert lam == pytest.approx(15.8, abs=0.05)


def test_lambda_beyond_the_fitted_range_warns():
    # A thin plate (2h2 = 0.12 mm) at 110 m/s: lambda = 15.8 by Eq. (17), d_m < 2h1; t_t(fit) of Eq. (36) is
    # then ~1e5 times the ODE's. Also the contact radius sqrt(2 R d_m) exceeds h2 (Appendix A1's rule).
    lam, _, dm = eq23_closed_form(1.2e-4, 110.0)
    assert lam == pytest.approx(15.8, abs=0.1) and dm < 0.1e-3
    r, issued = findings(table_a1_case(0.06e-3, 110.0))
    by = {w.quantity: w for w in r["validity"]}
    w = by["lambda"]
    # rel 1e-4: Appendix A2 prints gamma1 to 3 digits (lambda ~ gamma^(1/3))
    assert w.value == pytest.approx(lam, rel=1e-4) and w.valid_range == (0.0, 1.3) and "[0, 1.3]" in str(w)
    assert r["deep"]["contact_duration_fit"] > 1e3 * r["deep"]["contact_duration_ode"]  # why it matters
    plate = [q for q in by if q.startswith("contact radius")]
    assert plate and by[plate[0]].value == pytest.approx(math.sqrt(2 * 0.9e-3 * dm), rel=0.01)
    assert by[plate[0]].valid_range == (0.0, 0.06e-3)
    assert len(issued) == len(r["validity"])


def test_regime_warning_when_a_model_is_used_outside_it():
    case = table_a1_case(0.3e-3, 0.2)           # V_cr = 0.565 m/s: shallow applies
    vcr = critical_velocity_numerical(case)      # root of Eq. (60), independent of Eq. (61)
    r, issued = findings(case)
    assert r["regime"] == "shallow" and r["validity"] == [] and issued == []
    r, issued = findings(case, model="deep")
    w = [w for w in r["validity"] if w.quantity.startswith("V0")]
    assert len(w) == 1 and w[0].model == "deep" and w[0].value == 0.2
    assert w[0].valid_range[0] == pytest.approx(vcr, rel=1e-6) and w[0].valid_range[1] == math.inf
    # above V_cr the shallow model is out of its regime
    r, _ = findings(table_a1_case(0.3e-3, 16.118), model="shallow")
    w = [w for w in r["validity"] if w.quantity.startswith("V0")]
    assert len(w) == 1 and w[0].valid_range == pytest.approx((0.0, critical_velocity_numerical(
        table_a1_case(0.3e-3, 16.118))), rel=1e-6)
    with pytest.raises(ValueError, match="model"):
        predict(case, model="hertz")


def test_gamma_input_ranges_warn_once():
    # E2/E1 = 3 (below Eq. 63's fitted [6, 100]): one finding, one warning (gamma1 no longer warns by itself)
    r, issued = findings(table_a1_case(0.3e-3, 16.118, plate_youngs_modulus=12e9))
    e2 = [w for w in r["validity"] if w.quantity == "E2/E1"]
    assert len(e2) == 1 and e2[0].value == pytest.approx(3.0) and e2[0].valid_range == (6.0, 100.0)
    assert sum("E2/E1" in str(w) for w in issued) == 1
    # R/(2h1) = 150 > 100
    r, _ = findings(table_a1_case(0.3e-3, 1.0, film_thickness=6e-6))
    assert any(w.quantity == "R/(2h1)" and w.valid_range == (2.0, 100.0) for w in r["validity"])
    # nu2 outside the calibrated range of the coefficient file
    coeffs = json.loads((__import__("coatimpact.analytic.contact", fromlist=["x"]).DEFAULT_COEFFICIENTS).read_text())
    lo2 = coeffs["nu2_range"][0]
    r, _ = findings(table_a1_case(0.3e-3, 16.118, plate_poisson_ratio=lo2 / 2))
    w = [w for w in r["validity"] if w.quantity == "nu2"]
    assert len(w) == 1 and w[0].valid_range == tuple(coeffs["nu2_range"])
    # an explicit gamma does not use Eqs. 63/64: no gamma range findings
    r, _ = findings(table_a1_case(0.3e-3, 16.118, plate_youngs_modulus=12e9, gamma=1.0))
    assert not any(w.quantity == "E2/E1" for w in r["validity"])


def test_gamma_source_line(capsys, tmp_path, monkeypatch):
    from coatimpact.analytic.contact import DEFAULT_COEFFICIENTS
    committed = json.loads(DEFAULT_COEFFICIENTS.read_text())
    assert predict_main(["predict", *options(6e-4, 16.118)]) == 0
    line = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("gamma source:")]
    assert len(line) == 1
    assert "gamma1 = 0.9961 from Eq. (63) with the paper's G1..G6" in line[0]   # Appendix A2: 0.996
    assert str(DEFAULT_COEFFICIENTS) in line[0] and committed["provenance"]["code_revision"] in line[0]
    # another coefficient file (the environment variable): its path, its revision, its gamma2
    g = [1.0, 0.5, 0.1, 0, 0, 0, 0, 0, 0, 0]
    p = tmp_path / "c.json"
    p.write_text(json.dumps({"g": g, "nu1_range": [0, 0.49], "nu2_range": [0.1, 0.45],
                             "provenance": {"code_revision": "abc123"}}))
    monkeypatch.setenv("COATIMPACT_GAMMA_COEFFICIENTS", str(p))
    assert predict_main(["predict", *options(6e-4, 16.118, **{"--film-poisson-ratio": 0.3})]) == 0
    line = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("gamma source:")][0]
    expected = (1 + 0.5 * 0.3 + 0.1 * 0.21) / (1 + 0.5 * 0.21 + 0.1 * 0.21)
    assert f"gamma2 = {expected:.4f}" in line and str(p) in line and "abc123" in line
    # an explicit gamma
    assert predict_main(["predict", *options(6e-4, 16.118), "--gamma", "1.2"]) == 0
    line = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("gamma source:")][0]
    assert "gamma = 1.2000 given explicitly" in line


def test_cli_bad_option_names_the_option(capsys):
    assert predict_main(["predict", *options(6e-4, "-3")]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "--impact-velocity" in err and "impact_velocity" in err


# --- fem-check: option checks and error paths (no FEM run) ------------------------------------------------
@pytest.mark.parametrize("flag, typo", [("--kinematics", "neohookean"), ("--gap", "spheer")])
def test_fem_check_option_typo_fails_before_any_prediction(flag, typo, capsys):
    from coatimpact.fem.contact import GAPS
    from coatimpact.fem.elasticity import KINEMATICS
    from coatimpact.cli import main
    assert main(["fem-check", *LAMBDA06_OPTIONS, flag, typo]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.splitlines()) == 1 and flag in err and typo in err
    for valid in (KINEMATICS if flag == "--kinematics" else GAPS):
        assert repr(valid) in err


def test_fem_check_strict_stops_before_the_fem(capsys, monkeypatch):
    import coatimpact.cli as cli
    monkeypatch.setattr(cli, "fem_check", lambda *a: pytest.fail("FEM must not run"))
    assert cli.main(["fem-check", *LAMBDA06_OPTIONS, "--strict"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("coatimpact: error: ") and "d_m/(2h1)" in err


@pytest.mark.fem
def test_fem_check_setup_error_is_one_line_and_debug_reraises(capsys, monkeypatch):
    # V0 = 3 m/s: d_m (Eq. 23) = 7.5 um, a_m = 0.12 mm. fem-check sizes its levels from a_m, so force the old
    # fixed h = 40 um (> fine zone/6): the solver's own refusal must reach the user as one line.
    import coatimpact.cli as cli
    from coatimpact.fem.dynamic import DynamicSettings
    monkeypatch.setattr(cli, "fem_settings", lambda *a: [DynamicSettings(contact_size=4e-5, steps_per_contact=50)])
    args = ["fem-check", *options(6e-4, 3.0)]
    assert cli.main(args) == 2
    out, err = capsys.readouterr()
    assert "regime: deep" in out and len(err.splitlines()) == 1 and "mesh too coarse" in err
    with pytest.raises(ValueError, match="mesh too coarse"):
        cli.main([*args, "--debug"])


@pytest.mark.fem
def test_fem_check_convergence_error_exits_1(capsys, monkeypatch):
    import coatimpact.cli as cli
    from coatimpact.fem.static import ConvergenceError

    def diverge(*a):
        raise ConvergenceError("step 17 (t = 1.2e-06 s): Newton did not converge\nresidual 3.4e-03 after 40 iterations")
    monkeypatch.setattr(cli, "fem_check", diverge)
    assert cli.main(["fem-check", *options(6e-4, 16.118)]) == 1
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "step 17" in err and "residual 3.4e-03" in err


@pytest.mark.fem
def test_fem_check_prints_the_settings_it_used(capsys, monkeypatch):
    import coatimpact.cli as cli
    from coatimpact.fem.dynamic import DynamicSettings
    s = DynamicSettings(kinematics="hencky", gap="sphere", degree=1, penalty_factor=37.0, alpha=-0.125)
    run = dict(h=4e-5, n=100, settings=s, max_depth_plate=1e-5, max_force=1.0, contact_duration=1e-6,
               restitution=0.5, max_film_strain=0.1, energy_drift=1e-4, dofs=10, outer_radius=5e-3)
    monkeypatch.setattr(cli, "fem_check", lambda *a: [run, run, run])
    assert cli.main(["fem-check", *options(6e-4, 16.118)]) == 0
    line = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("FEM (")][0]
    assert "hencky strain, sphere gap, P1, penalty 37 E1'/h, HHT alpha = -0.125" in line
    # the three resolutions the CLI builds: DynamicSettings defaults apart from h, n, kinematics, gap
    levels = cli.fem_settings(table_a1_case(0.3e-3, 16.118), "quick", "small", "paraboloid")
    assert [(p.contact_size, p.steps_per_contact) for p in levels] == [(4e-5, 50), (2e-5, 100), (1e-5, 200)]

"""The inverse problem (analytic.identify, `coatimpact identify`): the film from measured impact quantities.

References, each independent of the fit: a round trip (a known film -> its forward quantities -> identify returns it
to the fit's tolerance, FIT_XTOL), the linearised sigma against a central difference of the forward model with another
step, the interval's first-order scaling with the sd, and the coverage of the linearised interval by Monte Carlo
against the binomial distribution. Each refusal and each bad input is provoked and must name its quantity.
A few cases only (each forward solve is ~15-40 ms).
"""
import json
import math

import numpy as np
import pytest
from scipy.stats import binom, norm

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.contact import contact_gamma
from coatimpact.analytic.forward import forward
from coatimpact.analytic.identify import (FIT_XTOL, MAX_CONDITION, MAX_RELATIVE_HALF_WIDTH, Measurement,
                                          Undecidable, centred_start)
from coatimpact.analytic.identify import identify as identify_with_model_error


def identify(*args, **kwargs):
    """The procedure on the forward model's own values: the noise alone in the covariance (the model's error,
    Eq. I3, has its own tests in tests/test_identify_lab.py)."""
    kwargs.setdefault("model_error", False)
    return identify_with_model_error(*args, **kwargs)


#: The Fig. 12 material (E1 = 6 GPa) on the h2 = 0.3 mm plate at V0 = 3.8 m/s: between Hertz and the deep law,
#: where d_m and e depend on 2h1 and E1 differently (verification.studies.model_errors.map_case).
CASE = table_a1_case(0.3e-3, 3.8, film_youngs_modulus=6e9)
#: The thick plate (h2 = 1.2 mm) at a low speed: lambda = 0.004, e -> 1 whatever the film.
THICK = table_a1_case(1.2e-3, 0.0374, film_youngs_modulus=6e9)
BOTH = ("film_thickness", "film_youngs_modulus")


@pytest.fixture(scope="module")
def q():
    return forward(CASE)


def depth(q, rel_sd=0.01, scale=1.0):
    return Measurement("max_depth", scale * q["max_depth"], rel_sd * q["max_depth"])


def fit_tolerance(value: float) -> float:
    """The fit stops when a step changes ln(theta) by < FIT_XTOL (FIT_XTOL + |ln theta|); Gauss-Newton's last
    step is far larger than the error it leaves (quadratic convergence): 10 x that step, relative."""
    return 10 * FIT_XTOL * (FIT_XTOL + abs(math.log(value)))


def test_forward_dispatches_to_the_models_it_names():
    from coatimpact.analytic.model import model_row, regime_models
    from coatimpact.analytic.unified import solve_unified
    from coatimpact.analytic.unified_plate import solve_unified_plate
    for model, u in (("unified", solve_unified_plate(CASE)), ("unified-zener", solve_unified(CASE))):
        assert forward(CASE, model) == dict(contact_duration=u.contact_duration_si, restitution=u.restitution,
                                            max_depth=u.max_depth_si, max_force=u.max_force_si)
    row = model_row(CASE, regime_models(CASE)["deep"], CASE.impact_velocity)
    assert forward(CASE, "deep")["max_depth"] == row["max_depth_ode"]
    with pytest.raises(ValueError, match="model"):
        forward(CASE, "shallow")


@pytest.mark.parametrize("model", ["unified", "deep"])
def test_round_trip_of_the_film_thickness_from_the_depth_alone(model):
    qm = forward(CASE, model)
    r = identify(centred_start(CASE, ["film_thickness"], model), [depth(qm)], model=model)
    assert r.estimates["film_thickness"] == pytest.approx(CASE.film_thickness, rel=fit_tolerance(CASE.film_thickness))
    lo, hi = r.intervals["film_thickness"]
    assert lo < CASE.film_thickness < hi and r.chi_square < 1e-6 and r.degrees_of_freedom == 0
    assert r.forward["max_depth"] == pytest.approx(qm["max_depth"], rel=1e-6)
    assert "linearised" in r.method and model in r.method


def test_round_trip_of_thickness_and_modulus_from_depth_and_restitution(q):
    r = identify(centred_start(CASE, BOTH), [depth(q), Measurement("restitution", q["restitution"], 0.005)], BOTH)
    for name in BOTH:
        truth = getattr(CASE, name)
        assert r.estimates[name] == pytest.approx(truth, rel=fit_tolerance(truth))
    assert r.covariance.shape == (2, 2) and r.condition_number < MAX_CONDITION


def test_linearised_sigma_is_sd_over_the_slope_of_the_forward_model(q):
    # one unknown, one quantity: (J^T W J)^(-1/2) = sd / |dq/d ln 2h1|, the slope by a central difference with a
    # step 10 x the identification's (truncation ~1e-6 relative)
    r = identify(CASE, [depth(q)])
    h = 1e-3
    up, down = (forward(CASE.with_(film_thickness=CASE.film_thickness * math.exp(s)))["max_depth"] for s in (h, -h))
    slope = (up - down) / (2 * h)
    assert math.sqrt(r.log_covariance[0, 0]) == pytest.approx(0.01 * q["max_depth"] / abs(slope), rel=1e-3)
    assert r.sensitivities[0, 0] == pytest.approx(slope / q["max_depth"], rel=1e-3)


def test_halving_the_uncertainty_halves_the_interval_to_first_order(q):
    wide, narrow = (identify(CASE, [depth(q, sd)]) for sd in (0.01, 0.005))
    z = norm.ppf(0.975)
    a = z * math.sqrt(wide.log_covariance[0, 0])
    # in ln(2h1) exactly proportional to the sd (the same Jacobian at the same estimate)
    assert math.sqrt(narrow.log_covariance[0, 0] / wide.log_covariance[0, 0]) == pytest.approx(0.5, rel=1e-4)
    # in 2h1 the interval exp(x +- a) has the half-width 2h1 sinh(a): halving a gives 1/(2 cosh(a/2)), i.e. 1/2 to
    # first order, the second-order term a^2/8
    ratio = narrow.relative_half_width("film_thickness") / wide.relative_half_width("film_thickness")
    assert ratio == pytest.approx(0.5, abs=0.5 * a**2 / 8 + 1e-6)
    assert ratio != pytest.approx(0.25, abs=0.1)


def test_monte_carlo_coverage_of_the_linearised_interval():
    # measurements drawn around the truth's forward value, re-identified, each with its own linearised 95 %
    # interval: the number that holds the truth is Binomial(n, 0.95) if the interval is right (two-sided 99.9 %);
    # the percentile interval of the estimates agrees with the linearised one within its sampling error. The deep
    # model (Eq. 15; half the cost of a unified solve): the Monte Carlo code is the same for every forward model
    n = 200
    r = identify(CASE, [depth(forward(CASE, "deep"), 0.02)], model="deep", monte_carlo=n, seed=20231)
    mc = r.monte_carlo
    ok = n - mc.failed
    assert mc.failed == 0 and len(mc.estimates) == ok
    covered = round(mc.coverage({"film_thickness": CASE.film_thickness}, 0.95)["film_thickness"] * ok)
    assert binom.ppf(0.0005, ok, 0.95) <= covered <= binom.ppf(0.9995, ok, 0.95)
    lo, hi = r.intervals["film_thickness"]
    mlo, mhi = mc.intervals["film_thickness"]
    # the 2.5 % and 97.5 % percentiles of n normal samples: standard error sqrt(p(1-p)/n)/phi(z) sigma each
    sigma = math.sqrt(r.log_covariance[0, 0])
    se = math.sqrt(0.025 * 0.975 / n) / norm.pdf(norm.ppf(0.975)) * sigma
    assert abs(math.log(mlo / lo)) < 4 * se and abs(math.log(mhi / hi)) < 4 * se


# --- refusals -----------------------------------------------------------------------------------------------------

def test_refused_with_fewer_measurements_than_unknowns(q):
    with pytest.raises(Undecidable, match="max_depth") as exc:
        identify(CASE, [depth(q)], BOTH)
    assert "film_thickness" in exc.value.quantity and "film_youngs_modulus" in exc.value.quantity


def test_refused_restitution_alone_as_lambda_goes_to_zero():
    # the thick plate takes (almost) no energy: e = 0.990 whatever the film, d ln e / d ln 2h1 ~ 1e-3
    e = forward(THICK)["restitution"]
    assert e > 0.98
    with pytest.raises(Undecidable, match="restitution") as exc:
        identify(THICK.with_(film_thickness=0.15e-3), [Measurement("restitution", e, 0.005)])
    assert exc.value.quantity == "film_thickness"
    assert exc.value.numbers["half-width / estimate"] > MAX_RELATIVE_HALF_WIDTH
    assert abs(exc.value.numbers["d ln e/d ln 2h1"]) < 0.01


def test_refused_when_the_quantities_do_not_tell_thickness_and_modulus_apart():
    # the deep law with an explicit gamma (Eq. 2): d_m and t_t depend on E1 and 2h1 nearly only through
    # k = gamma pi E1' R / (2h1), so their relative sensitivities are nearly opposite columns
    case = THICK.with_(impact_velocity=14.9, gamma=contact_gamma(THICK))
    qd = forward(case, "deep")
    ms = [depth(qd), Measurement("contact_duration", qd["contact_duration"], 0.01 * qd["contact_duration"])]
    with pytest.raises(Undecidable, match="condition number") as exc:
        identify(case, ms, BOTH, model="deep")
    assert exc.value.numbers["condition number"] > MAX_CONDITION
    assert "max_depth" in exc.value.quantity and "contact_duration" in exc.value.quantity


def test_refused_when_no_film_in_the_valid_range_fits(q):
    # a depth 3x the model's, 1 % sd: the fit ends on the bound of the valid range with a residual of ~200 sd
    with pytest.raises(Undecidable, match="chi-square") as exc:
        identify(CASE, [depth(q, scale=3.0)])
    assert exc.value.quantity == "max_depth" and "bound" in exc.value.reason
    # d_m of this film and e of a film twice as thick: no one 2h1 gives both (chi^2 with 1 degree of freedom)
    e2 = forward(CASE.with_(film_thickness=2 * CASE.film_thickness))["restitution"]
    with pytest.raises(Undecidable, match="chi-square"):
        identify(CASE, [depth(q, 0.002), Measurement("restitution", e2, 0.001)])


def test_refused_when_a_known_film_property_is_outside_the_valid_range(q):
    with pytest.raises(Undecidable, match="E2/E1") as exc:
        identify(CASE.with_(film_youngs_modulus=24e9), [depth(q)])      # E2/E1 = 3 < 6
    assert exc.value.quantity == "film_youngs_modulus"


# --- bad input ----------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("args, name", [
    (("max_depth", 1e-6, -1e-8), "standard_uncertainty"), (("max_depth", 1e-6, 0.0), "standard_uncertainty"),
    (("depth", 1e-6, 1e-8), "quantity"), (("max_depth", math.nan, 1e-8), "value"),
    (("restitution", 1.2, 0.01), "value"), (("max_force", -1.0, 0.1), "value")])
def test_a_bad_measurement_names_its_parameter(args, name):
    with pytest.raises(ValueError, match=name):
        Measurement(*args)


@pytest.mark.parametrize("kwargs, name", [
    (dict(model="shallow"), "model"), (dict(unknowns=("film_density",)), "unknowns"), (dict(unknowns=()), "unknowns"),
    (dict(confidence=1.5), "confidence"), (dict(monte_carlo=-1), "monte_carlo")])
def test_a_bad_request_names_its_parameter(q, kwargs, name):
    with pytest.raises(ValueError, match=name) as exc:
        identify(CASE, [depth(q)], **kwargs)
    assert not isinstance(exc.value, Undecidable)


def test_a_repeated_measurement_counts_as_one_with_the_smaller_sd(q):
    # n independent measurements of one quantity with sd s carry the information of one with sd s / sqrt(n)
    twice = identify(CASE, [depth(q, 0.01), depth(q, 0.01)])
    once = identify(CASE, [depth(q, 0.01 / math.sqrt(2))])
    assert twice.log_covariance[0, 0] == pytest.approx(once.log_covariance[0, 0], rel=1e-6)
    assert twice.labels == ("max_depth at 3.8 m/s", "max_depth at 3.8 m/s #2")


def test_bad_measurement_lists_and_cases_name_the_parameter(q):
    with pytest.raises(ValueError, match="measurements"):
        identify(CASE, [depth(q), ("max_depth", 1e-5, 1e-7)])
    with pytest.raises(ValueError, match="impact_velocity"):
        identify(CASE.with_(impact_velocity=None), [depth(q)])


# --- the command line ---------------------------------------------------------------------------------------------

def test_the_command_prints_the_estimate_and_refuses_with_exit_code_2(q, capsys):
    from coatimpact.cli import main
    base = ["identify", "--preset", "fig12", "--impact-velocity", "3.8"]
    assert main(base + ["--max-depth", repr(q["max_depth"]), "--max-depth-sd", repr(0.01 * q["max_depth"]),
                        "--json"]) == 0
    out = json.loads(capsys.readouterr().out)["identification"]
    assert out["estimates"]["film_thickness"] == pytest.approx(CASE.film_thickness, rel=1e-6)
    assert main(base + ["--restitution", "0.6", "--restitution-sd", "0.01", "--unknown", "film_thickness",
                        "--unknown", "film_youngs_modulus"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("coatimpact: error: identify refused:") and "restitution" in err
    assert main(base + ["--max-depth", "8e-6"]) == 2
    assert "--max-depth-sd" in capsys.readouterr().err
    assert np.isfinite(out["intervals"]["film_thickness"]).all()


def test_identify_takes_the_film_model_of_the_law():
    # The finite-strain law (neo-hookean/sphere): its forward model gives other quantities than the small-strain
    # one at the same film; identifying 2h1 from its own d_m and e recovers the film, and the small-strain model,
    # fed the same data, does not (the film model matters at this depth, so the option is not cosmetic).
    large = forward(CASE, film_model="neo-hookean/sphere")
    assert large["max_depth"] != pytest.approx(forward(CASE)["max_depth"], rel=1e-3)
    data = [Measurement("max_depth", large["max_depth"], 0.01 * large["max_depth"]),
            Measurement("restitution", large["restitution"], 0.005)]
    start = centred_start(CASE, ("film_thickness",), film_model="neo-hookean/sphere")
    r = identify(start, data, film_model="neo-hookean/sphere")
    assert r.estimates["film_thickness"] == pytest.approx(CASE.film_thickness, rel=1e-4)
    assert "neo-hookean/sphere" in r.method
    with pytest.raises(ValueError, match="film_model"):
        identify(start, data, film_model="hencky/sphere")
    with pytest.raises(ValueError, match="deep model"):
        forward(CASE, "deep", film_model="neo-hookean/sphere")

"""Property-based tests (hypothesis): random valid cases keep the model's invariants, random invalid
inputs give a named error. The numbers of examples tried are summed in conftest.HYPOTHESIS_COUNTS and
printed at the end of the run (pytest_terminal_summary).

Invariants checked (independent of the code under test):
- momentum: I_t = 1 + e (the impulse integrates the force; the sphere's velocity is 1 - I, Eq. 45);
- energy: xi = 1 - e^2 equals the energy the plate takes, 2 lambda n int d^(n-1) d'^2 dt
  (multiply Eq. 15 / dimensionless Eq. 10 by d' and integrate over the contact);
- e in (0, 1], and e and d_m decrease as lambda grows (Eqs. 23, 55: the plate dissipates more);
- a case drawn inside the validity domain gives finite numbers and no validity finding;
- any physical case (E2/E1 1e-3..1e3, 2h2/2h1 1e-2..1e3, R/(2h1) 1e-2..1e4, V0 1e-6..1e3 m/s, nu in (-1, 0.5))
  gives a finite prediction with its regime and why, or a ValidityError whose quantity and value are checked
  against the inputs (E2/E1, Eq. 63 written out, the explicit lambda of Eq. 19 and lambda* of Table 1);
- V_cr of Eq. (61) is the root of Eq. (60) found by bracketing, over that whole space.
"""
import contextlib
import io
import math
import warnings

import numpy as np
import pytest
from conftest import HYPOTHESIS_COUNTS, LAMBDA06_OPTIONS
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import simpson

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.contact import contact_gamma, load_coefficients
from coatimpact.analytic.critical import critical_depth
from coatimpact.analytic.model import predict
from coatimpact.analytic.ode import DEEP, SHALLOW, solve_reference
from coatimpact.analytic.plate import dissipation_factor
from coatimpact.analytic.validity import LAMBDA_LIMIT, LAMBDA_RANGE, ValidityError, ValidityWarning


#: These tests are about the models' validity domain: the recommendation's own findings are left out (conftest).
pytestmark = pytest.mark.usefixtures("without_the_recommenders_table")


SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow])
COEFFS = load_coefficients()
NU1_RANGE, NU2_RANGE = tuple(COEFFS["nu1_range"]), tuple(COEFFS["nu2_range"])

POSITIVE_FIELDS = ("sphere_radius", "sphere_density", "film_thickness", "film_youngs_modulus", "film_density",
                   "plate_thickness", "plate_youngs_modulus", "plate_density", "impact_velocity", "gamma")
POISSON_FIELDS = ("film_poisson_ratio", "plate_poisson_ratio")


def count(kind):
    HYPOTHESIS_COUNTS[kind] += 1


# --- the dimensionless ODE (Eq. 15 deep, Eq. 10 shallow) on lambda in [0, 1.3] -------------------------
lambdas = st.floats(*LAMBDA_RANGE, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, **SETTINGS)
@given(lam=lambdas, exponent=st.sampled_from([DEEP, SHALLOW]))
def test_ode_momentum_and_energy_invariants(lam, exponent):
    count("valid")
    s = solve_reference(lam, exponent)
    assert all(math.isfinite(v) for v in s.scalars().values())
    e = s.restitution
    assert 0.0 < e <= 1.0 + 1e-9
    assert s.total_impulse == pytest.approx(1.0 + e, abs=1e-9)            # I_t = 1 + e (Eq. 53)
    d = np.maximum(s.depth, 0.0)
    dissipated = 2.0 * lam * exponent * simpson(d ** (exponent - 1.0) * s.depth_rate**2, x=s.t)
    # Simpson on 2001 points; d^(1/2) makes the shallow integrand's derivative singular at d = 0
    assert 1.0 - e**2 == pytest.approx(dissipated, abs=1e-7 if exponent == DEEP else 2e-4)
    assert s.energy_loss == pytest.approx(dissipated, abs=1e-7 if exponent == DEEP else 2e-4)


@st.composite
def lambda_pairs(draw):
    lo = draw(st.floats(LAMBDA_RANGE[0], LAMBDA_RANGE[1] - 1e-3))
    return lo, draw(st.floats(lo + 1e-3, LAMBDA_RANGE[1]))


@settings(max_examples=40, **SETTINGS)
@given(pair=lambda_pairs(), exponent=st.sampled_from([DEEP, SHALLOW]))
def test_restitution_and_depth_decrease_with_lambda(pair, exponent):
    count("valid")
    lo, hi = pair
    s_lo, s_hi = solve_reference(lo, exponent), solve_reference(hi, exponent)
    assert s_hi.restitution < s_lo.restitution
    assert s_hi.max_depth < s_lo.max_depth


# --- physical cases inside the validity domain ---------------------------------------------------------
@st.composite
def cases_inside_the_domain(draw):
    """E2/E1 in [6, 100], R/(2h1) in [2, 100], nu in the calibrated ranges (Eqs. 63, 64); V0 such that the
    lambda = 0 depth (3/2)^(1/3) (m_s/k)^(1/3) V0^(2/3) (Eqs. 14, 22), an upper bound of d_m, is a drawn
    fraction q <= 0.4 of 2h1 and at least twice delta_cr (Eq. 58); 2h2 at least 2 sqrt(2 R q 2h1)."""
    t1 = draw(st.floats(10e-6, 500e-6))
    E1 = draw(st.floats(0.5e9, 20e9))
    base = dict(
        film_thickness=t1, film_youngs_modulus=E1,
        # ratios a hair inside the closed ranges: E1 * 6 / E1 may round to 5.999...
        plate_youngs_modulus=E1 * draw(st.floats(6.0 * (1 + 1e-9), 100.0 * (1 - 1e-9))),
        sphere_radius=t1 * draw(st.floats(2.0 * (1 + 1e-9), 100.0 * (1 - 1e-9))),
        film_poisson_ratio=draw(st.floats(*NU1_RANGE)), plate_poisson_ratio=draw(st.floats(*NU2_RANGE)),
        sphere_density=draw(st.floats(1e3, 2e4)), film_density=draw(st.floats(800.0, 3000.0)),
        plate_density=draw(st.floats(1e3, 2e4)), plate_thickness=1.0)
    static = CoatedPlateCase(**base)
    q_min = max(0.02, 2.0 * critical_depth(static) / t1)
    assume(q_min < 0.39)
    q = draw(st.floats(q_min, 0.39))
    R = base["sphere_radius"]
    base["plate_thickness"] = 2.0 * math.sqrt(2.0 * R * q * t1) * draw(st.floats(1.0, 10.0))
    k = contact_gamma(static) * math.pi * static.film_effective_modulus * R / t1
    v0 = (q * t1 / (1.5 ** (1 / 3) * (static.sphere_mass / k) ** (1 / 3))) ** 1.5
    case = CoatedPlateCase(**base, impact_velocity=v0)
    assume(dissipation_factor(case) <= LAMBDA_RANGE[1])
    return case


def finite_numbers(obj):
    for v in obj.values():
        if isinstance(v, dict):
            yield from finite_numbers(v)
        elif isinstance(v, float):
            yield math.isfinite(v)


@settings(max_examples=80, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much], deadline=None)
@given(case=cases_inside_the_domain())
def test_cases_inside_the_domain_are_finite_and_give_no_finding(case):
    count("valid")
    with warnings.catch_warnings():
        warnings.simplefilter("error", ValidityWarning)      # any finding fails the example
        r = predict(case, strict=True)
    assert all(finite_numbers(r)) and r["validity"] == [] and r["regime"] == "deep"
    for m in ("deep", "shallow"):
        assert 0.0 < r[m]["restitution_ode"] <= 1.0 and 0.0 < r[m]["restitution_fit"] <= 1.0
        assert r[m]["max_depth_ode"] > 0 and r[m]["contact_duration_ode"] > 0
    assert r["deep"]["max_depth_ode"] <= 0.4 * case.film_thickness


@settings(max_examples=40, **SETTINGS)
@given(case=cases_inside_the_domain(), factor=st.floats(1.5, 1e4))
def test_findings_name_a_value_outside_their_range(case, factor):
    # the same case, faster: whatever is found is a ValidityWarning whose value is outside its valid range,
    # or the prediction is impossible (d_m >= 2h1), a ValidityError that says so
    count("valid")
    fast = case.with_(impact_velocity=case.impact_velocity * factor)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)
            r = predict(fast)
    except ValidityError as exc:
        if exc.quantity in ("lambda", "lambda*"):          # lambda ~ V0^(1/3) (Eq. 19): past the model's limit
            assert exc.value > LAMBDA_LIMIT and exc.valid_range == (0.0, LAMBDA_LIMIT)
            return
        assert exc.value >= fast.film_thickness and exc.valid_range == (0.0, fast.film_thickness)
        return
    assert all(finite_numbers(r))
    for w in r["validity"]:
        lo, hi = w.valid_range
        assert isinstance(w, ValidityWarning) and w.quantity and not (lo <= w.value <= hi)


# --- the whole physical space: a finite prediction or a named error -------------------------------------
def log_uniform(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda x: 10.0**x)


poisson = st.floats(-1.0, 0.5, exclude_min=True, exclude_max=True)


@st.composite
def physical_cases(draw):
    """Any physical case: E2/E1 in [1e-3, 1e3], 2h2/2h1 in [1e-2, 1e3], R/(2h1) in [1e-2, 1e4], V0 in
    [1e-6, 1e3] m/s, nu1 and nu2 in (-1, 0.5); film 1 um to 1 mm thick, E1 from 1 MPa to 100 GPa, densities
    from 100 to 20000 kg/m^3."""
    t1, E1 = draw(log_uniform(1e-6, 1e-3)), draw(log_uniform(1e6, 1e11))
    return CoatedPlateCase(
        film_thickness=t1, film_youngs_modulus=E1, film_poisson_ratio=draw(poisson),
        film_density=draw(log_uniform(100.0, 2e4)), plate_youngs_modulus=E1 * draw(log_uniform(1e-3, 1e3)),
        plate_thickness=t1 * draw(log_uniform(1e-2, 1e3)), plate_poisson_ratio=draw(poisson),
        plate_density=draw(log_uniform(100.0, 2e4)), sphere_radius=t1 * draw(log_uniform(1e-2, 1e4)),
        sphere_density=draw(log_uniform(100.0, 2e4)), impact_velocity=draw(log_uniform(1e-6, 1e3)))


def all_numbers(obj):
    """Every number of a prediction (nested dicts and lists; findings and strings skipped)."""
    if isinstance(obj, dict):
        for v in obj.values():
            yield from all_numbers(v)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            yield from all_numbers(v)
    elif isinstance(obj, (int, float, complex, np.number)) and not isinstance(obj, bool):
        yield obj


@settings(max_examples=300, **SETTINGS)
@given(case=physical_cases())
def test_every_physical_case_gives_a_finite_prediction_or_a_named_error(case):
    """Either a finite prediction that names its regime and why, or a ValidityError (a ValueError) naming the
    quantity, its valid range and the reason; each refusal is checked against an independent fact (the inputs'
    ratios, the explicit lambda of Eq. 19 / Table 1, gamma of Eq. 63 written out)."""
    from coatimpact.analytic.plate import dissipation_factor_eq19, shallow_dissipation_factor_table1
    count("valid")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)
            r = predict(case)
    except ValidityError as exc:
        text = str(exc)
        assert exc.quantity in text and exc.range_label in text and exc.note and exc.note in text
        lo, hi = exc.valid_range
        assert not (lo < exc.value < hi)
        if exc.quantity == "E2/E1":
            assert exc.value == pytest.approx(case.plate_youngs_modulus / case.film_youngs_modulus)
            assert exc.value < 1.0
            assert "V_cr" in text and exc.valid_range == (1.0, math.inf)
        elif exc.quantity.startswith("gamma"):
            G1, G2, G3, G4, G5, G6 = 5.9798, -283.54876, -4.60697, 283.17337, -0.41051, -0.00146   # Eq. (63)
            x, y = case.plate_youngs_modulus / case.film_youngs_modulus, case.sphere_radius / case.film_thickness
            x, y = (1.0, 1.0) if x > 100 and y > 100 else (min(x, 100.0), min(y, 100.0))
            gamma1 = G1 + G2 * x**G5 + G3 * y**G6 + G4 * x**G5 * y**G6
            assert gamma1 <= 1e-9 and exc.value <= 0 and "--gamma" in text
        elif exc.quantity == "lambda":
            assert exc.value == pytest.approx(dissipation_factor_eq19(case), rel=1e-9) and exc.value > LAMBDA_LIMIT
        elif exc.quantity == "lambda*":
            assert exc.value == pytest.approx(shallow_dissipation_factor_table1(case), rel=1e-9)
            assert exc.value > LAMBDA_LIMIT
        else:
            assert exc.quantity == "maximum depth d_m" and exc.value >= case.film_thickness
        return
    numbers = list(all_numbers(r))
    assert numbers and all(not isinstance(v, complex) and math.isfinite(v) for v in numbers)
    assert r["regime"] in ("deep", "shallow") and "V_cr" in r["regime_reason"]
    assert (case.impact_velocity > r["critical_velocity"]) == (r["regime"] == "deep")
    for m in ("deep", "shallow") + (("unified",) if r["unified"] is not None else ()):
        row = r[m]
        assert 0.0 <= row["restitution_ode"] <= 1.0 + 1e-9 and row["max_depth_ode"] > 0
        assert row["contact_duration_ode"] > 0 and row["rayleigh_radius"] > 0 and row["max_force_ode"] > 0
    for m in {"deep", r["regime"]}:         # the film is not pierced by the deep model nor the one that applies
        assert r[m]["max_depth_ode"] < case.film_thickness
    assert r["deep"]["lam"] <= LAMBDA_LIMIT and r["shallow"]["lam"] <= LAMBDA_LIMIT


@settings(max_examples=200, **SETTINGS)
@given(case=physical_cases())
def test_critical_velocity_eq61_is_the_root_of_eq60_everywhere(case):
    """V_cr of Eq. (61) (evaluated without cancellation) against the bracketed root of Eq. (60), over the whole
    space where the deep law has a positive gamma; where gamma <= 0 both refuse with the same named error."""
    from coatimpact.analytic.critical import critical_velocity_eq61, critical_velocity_numerical, eq60_residual
    count("valid")
    if not contact_gamma(case) > 0:
        for f in (critical_velocity_eq61, critical_velocity_numerical):
            with pytest.raises(ValidityError, match="gamma"):
                f(case)
        return
    vcr = critical_velocity_eq61(case)
    assert math.isfinite(vcr) and vcr > 0
    assert vcr == pytest.approx(critical_velocity_numerical(case), rel=1e-9)
    assert eq60_residual(case, vcr * (1 - 1e-6)) < 0 < eq60_residual(case, vcr * (1 + 1e-6))


# --- invalid inputs: a ValueError naming the parameter --------------------------------------------------
VALID = dict(sphere_radius=0.9e-3, sphere_density=2500.0, film_thickness=1e-4, film_youngs_modulus=4e9,
             film_poisson_ratio=0.21, film_density=1200.0, plate_thickness=6e-4, plate_youngs_modulus=72e9,
             plate_poisson_ratio=0.21, plate_density=2500.0, impact_velocity=54.398)

bad_positive = st.one_of(st.just(math.nan), st.just(math.inf), st.just(-math.inf), st.just(0.0), st.just(-0.0),
                         st.floats(max_value=0.0, allow_nan=False), st.text(max_size=8))
bad_poisson = st.one_of(st.just(math.nan), st.just(math.inf), st.just(-math.inf),
                        st.floats(min_value=0.5, allow_nan=False), st.floats(max_value=-1.0, allow_nan=False),
                        st.text(max_size=8))


@st.composite
def invalid_field(draw):
    if draw(st.booleans()):
        return draw(st.sampled_from(POSITIVE_FIELDS)), draw(bad_positive)
    return draw(st.sampled_from(POISSON_FIELDS)), draw(bad_poisson)


@settings(max_examples=150, **SETTINGS)
@given(bad=invalid_field())
def test_invalid_case_field_is_a_named_value_error(bad):
    count("invalid")
    field, value = bad
    with pytest.raises(ValueError, match=field):
        predict(CoatedPlateCase(**{**VALID, field: value}))


FLAGS = {f: "--" + f.replace("_", "-") for f in (*POSITIVE_FIELDS, *POISSON_FIELDS)}
bad_positive_text = st.one_of(st.sampled_from(["nan", "inf", "-inf", "0", "-0", "1e400", "-1e400", "", "abc", "1,5"]),
                              st.floats(max_value=0.0, allow_nan=False).map(repr))
bad_poisson_text = st.one_of(st.sampled_from(["nan", "inf", "0.5", "-1", "1", "", "x"]),
                             st.floats(min_value=0.5, allow_nan=False).map(repr),
                             st.floats(max_value=-1.0, allow_nan=False).map(repr))


@settings(max_examples=150, **SETTINGS)
@given(field=st.sampled_from(tuple(FLAGS)), data=st.data(), command=st.sampled_from(["predict", "fem-check"]))
def test_invalid_cli_option_exits_2_naming_the_option(field, data, command):
    count("invalid")
    from coatimpact.cli import main
    text = data.draw(bad_poisson_text if field in POISSON_FIELDS else bad_positive_text)
    flag = FLAGS[field]
    argv = list(LAMBDA06_OPTIONS)
    if flag in argv:                       # drop the valid value, give the bad one as --flag=text
        del argv[argv.index(flag):argv.index(flag) + 2]
    argv.append(f"{flag}={text}")
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([command, *argv])
    lines = err.getvalue().splitlines()
    assert rc == 2 and out.getvalue() == ""
    assert len(lines) == 1 and lines[0].startswith("coatimpact: error: ") and flag in lines[0]


# --- fem-check sizes its mesh and time step from the predicted contact ---------------------------------
@pytest.mark.fem
@settings(max_examples=60, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much], deadline=None)
@given(case=cases_inside_the_domain(), slower=st.floats(0.02, 1.0), resolution=st.sampled_from(("quick", "default")))
def test_fem_check_levels_pass_the_solver_resolution_checks(case, slower, resolution):
    """Any case inside the validity domain, deep or (V0 lowered up to 50 x) shallow: the three levels of
    `coatimpact fem-check` pass the solver's own refusal checks (meshing.sizing: element <= fine zone / 6) and
    the finest resolves the predicted contact radius with >= 12 elements (what the solver is told to aim for)."""
    from coatimpact.cli import fem_settings
    from coatimpact.meshing.sizing import impact_mesh_settings, predicted_contact
    case = case.with_(impact_velocity=case.impact_velocity * slower)
    levels = fem_settings(case, resolution, "small", "paraboloid")
    assert [s.contact_size for s in levels] == sorted((s.contact_size for s in levels), reverse=True)
    for s in levels:
        ms, outer, sc = impact_mesh_settings(case, s)        # raises ValueError "mesh too coarse" if not
        assert ms.contact_radius <= outer
    assert predicted_contact(case)["a_min"] / levels[-1].contact_size >= 12 * (1 - 1e-9)

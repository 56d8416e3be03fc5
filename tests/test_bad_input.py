"""Physical inputs where the paper's model does not apply: each gets a named error (quantity, valid range, reason),
through `coatimpact predict` (coatimpact.cli.main) as a user meets it, and quickly (no ODE is solved).

Reproductions: a plate softer than the film (--plate-youngs-modulus 2e9 or 1e6 on Table A2's lambda = 0.6 case)
ended in "internal error TypeError: must be real number, not complex" (Eq. 61 has no real solution there); a
1 um plate (--plate-thickness 1e-6) gave no answer after 120 s (lambda = 7725: the ODE's restitution stage is
stiff); a 10 um plate reported "deep.contact_duration_fit = inf", the symptom and not the reason.

Expected values come from outside the code under test: Table A1's E1 = 4 GPa, the explicit lambda of Eq. (19)
and lambda* of Table 1 written out below, and the rigid-plate limit of Eq. (60) in closed form.
"""
import json
import math
import re
import warnings

import pytest

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.validity import LAMBDA_LIMIT, ValidityError
from coatimpact.cli import main

PRESET = ["predict", "--preset", "table-a2:0.6"]
#: Table A1 (Appendix A1) and the Table A2 row lambda = 0.6: h2 = 0.3 mm, V0 = 54.398 m/s.
R, RHO_S, T1, E1, NU, RHO1, E2, RHO2, V0 = 0.9e-3, 2500.0, 0.1e-3, 4e9, 0.21, 1200.0, 72e9, 2500.0, 54.398


def run(argv, capsys):
    rc = main(argv)
    out, err = capsys.readouterr()
    return rc, out, err


def lambdas_closed_form(t2, v0=V0, gamma=0.996):
    """(lambda of Eq. 19, lambda* of Table 1) for Table A1 materials with plate thickness t2 (gamma1 = 0.996 of
    Appendix A2 at E2/E1 = 18, R/(2h1) = 9)."""
    h1, h2 = T1 / 2, t2 / 2
    E1p, E2p = E1 / (1 - NU**2), E2 / (1 - NU**2)
    V = math.sqrt(E2p / RHO2)
    corr = (1 + 3 * h1 * E1p / (h2 * E2p)) ** -0.5 * (1 + RHO1 * h1 / (RHO2 * h2)) ** -0.5
    lam = (math.pi / (8 * 3 ** (1 / 6)) * gamma ** (1 / 3) * (v0 / V) ** (1 / 3) * (RHO_S / RHO2) ** (2 / 3)
           * (E1p / E2p) ** (1 / 3) * (R / h2) ** 2 * (R / h1) ** (1 / 3) * corr)
    lam_star = (math.pi**0.6 / math.sqrt(3) * (v0 / V) ** 0.2 * (RHO_S / RHO2) ** 0.6 * (E1p / E2p) ** 0.4
                * (R / (2 * h2)) ** 2 * corr)
    return lam, lam_star


def one_error_line(rc, out, err):
    lines = err.splitlines()
    assert rc == 2 and out == "" and len(lines) == 1 and lines[0].startswith("coatimpact: error: ")
    assert "internal error" not in lines[0] and "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("plate_modulus", [2e9, 1e6])
def test_a_plate_softer_than_the_film_is_a_named_error(plate_modulus, capsys):
    line = one_error_line(*run([*PRESET, "--plate-youngs-modulus", str(plate_modulus)], capsys))
    ratio = plate_modulus / E1
    assert f"E2/E1 = {ratio:.4g} is outside the valid range [1, inf)" in line
    assert "softer than the film" in line and "V_cr (Eq. 61)" in line and "no deep regime" in line
    # --json: the same error on stdout, with its fields
    rc, out, err = run([*PRESET, "--plate-youngs-modulus", str(plate_modulus), "--json"], capsys)
    assert rc == 2 and len(err.splitlines()) == 1
    data = json.loads(out)
    e = data["error"]
    assert e["type"] == "ValidityError" and e["quantity"] == "E2/E1" and e["value"] == pytest.approx(ratio)
    assert e["valid_range"] == [1.0, None] and "V_cr" in e["note"]      # JSON has no inf: null
    assert data["case"]["plate_youngs_modulus"] == plate_modulus


@pytest.mark.parametrize("plate_thickness, ratio", [(1e-6, 0.01), (1e-5, 0.1)])
def test_a_plate_thinner_than_the_film_names_lambda_and_why(plate_thickness, ratio, capsys):
    # 1 um: no answer after 120 s before; 10 um: "deep.contact_duration_fit = inf is outside ... finite"
    line = one_error_line(*run([*PRESET, "--plate-thickness", str(plate_thickness)], capsys))
    assert "finite" not in line and "inf" not in line
    assert f"is outside the valid range [0, {LAMBDA_LIMIT:g}]" in line
    assert "far too compliant" in line and f"thinner than the film (2h2/2h1 = {ratio:g}" in line
    rc, out, _ = run([*PRESET, "--plate-thickness", str(plate_thickness), "--json"], capsys)
    e = json.loads(out)["error"]
    lam, lam_star = lambdas_closed_form(plate_thickness)
    assert rc == 2 and lam > LAMBDA_LIMIT and lam_star > LAMBDA_LIMIT
    assert e["quantity"] in ("lambda", "lambda*") and e["valid_range"] == [0.0, LAMBDA_LIMIT]
    if e["quantity"] == "lambda":      # rel 1e-4: Appendix A2 prints gamma1 to 3 digits (lambda ~ gamma^(1/3))
        assert e["value"] == pytest.approx(lam, rel=1e-4)
    else:
        assert e["value"] == pytest.approx(lam_star, rel=1e-9)
        other = float(re.search(r"lambda = ([0-9.e+-]+) \(Eq\. 19\)", e["note"]).group(1))
        assert other == pytest.approx(lam, rel=1e-3)      # the note names the deep lambda too (4 digits)


def test_gamma_below_zero_is_a_named_error_and_gamma_overrides_it(capsys):
    # E2/E1 = 2 at R/(2h1) = 225: Eq. (63) (R/(2h1) taken as 100) is
    # G1 + G3 100^G6 + (G2 + G4 100^G6) 2^G5 < 0 with the printed G1..G6 (Appendix A2)
    G1, G2, G3, G4, G5, G6 = 5.9798, -283.54876, -4.60697, 283.17337, -0.41051, -0.00146
    gamma1 = G1 + G3 * 100**G6 + (G2 + G4 * 100**G6) * 2**G5
    assert gamma1 < 0
    args = [*PRESET, "--plate-youngs-modulus", "8e9", "--film-thickness", "4e-6"]
    line = one_error_line(*run(args, capsys))
    assert f"gamma = gamma1 gamma2 (Eq. 3) = {gamma1:.4g} is outside the valid range (0, inf)" in line
    assert "no V_cr (Eq. 61)" in line and "--gamma" in line
    rc, out, err = run([*args, "--gamma", "1", "--impact-velocity", "1"], capsys)
    assert rc == 0 and "regime: " in out


def test_regime_and_its_reason_are_printed_and_in_json(capsys):
    from coatimpact.analytic.critical import critical_velocity_numerical
    vcr = critical_velocity_numerical(table_a1_case(0.3e-3, V0))   # the root of Eq. (60), not Eq. (61)
    rc, out, _ = run(PRESET, capsys)
    line = [ln for ln in out.splitlines() if ln.startswith("regime: ")]
    assert rc == 0 and len(line) == 1
    assert line[0].startswith(f"regime: deep (V0 = {V0:.4g} m/s > V_cr = {vcr:.4g} m/s (Eq. 61)")
    rc, out, _ = run([*PRESET, "--json"], capsys)
    p = json.loads(out)["prediction"]
    assert rc == 0 and p["regime"] == "deep" and f"V_cr = {vcr:.4g} m/s" in p["regime_reason"]


def test_the_python_api_raises_the_same_named_errors():
    import coatimpact
    with pytest.raises(ValidityError) as exc:
        coatimpact.predict(table_a1_case(0.3e-3, V0, plate_youngs_modulus=2e9))
    assert isinstance(exc.value, ValueError) and exc.value.quantity == "E2/E1" and exc.value.value == 0.5
    with pytest.raises(ValidityError) as exc:
        coatimpact.predict(table_a1_case(0.5e-6, V0))
    assert exc.value.quantity in ("lambda", "lambda*") and exc.value.valid_range == (0.0, LAMBDA_LIMIT)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = coatimpact.predict(table_a1_case(0.3e-3, V0))
    assert p.regime == "deep" and "V_cr" in p.regime_reason


def test_critical_velocity_of_a_rigid_plate_is_the_closed_form():
    """A 0.6 m thick plate of E2 = 7.2 TPa: alpha -> 0 (Eq. 7), and Eq. (60) at lambda = 0 gives
    V_cr = [64/(25 pi^2) c^(1/2) (2h1)^2/(R gamma^2)]^(3/2) (k/m_s)^(1/2), c = (3/2)^(-2/3), k of Eq. (11).
    Eq. (61) as printed divides by zero here (its two cube roots cancel)."""
    from coatimpact.analytic.critical import critical_velocity_eq61
    gamma = 1.0
    case = table_a1_case(0.3, 1.0, plate_youngs_modulus=7.2e12, gamma=gamma)
    k = gamma * math.pi * E1 / (1 - NU**2) * R / T1
    ms = RHO_S * 4 / 3 * math.pi * R**3
    rigid = (64 / (25 * math.pi**2) * 1.5 ** (-1 / 3) * T1**2 / (R * gamma**2)) ** 1.5 * math.sqrt(k / ms)
    lam_at_vcr = lambdas_closed_form(0.6, rigid, gamma)[0]          # with E2 = 72 GPa: an upper bound
    assert lam_at_vcr < 1e-3
    assert critical_velocity_eq61(case) == pytest.approx(rigid, rel=lam_at_vcr)


def test_a_negative_poisson_plate_has_a_positive_rayleigh_radius():
    # Viktorov's c_R/c_S = (0.862 + 1.14 nu)/(1 + nu) is negative below nu = -0.756; Rayleigh's equation gives
    # 0.874 at nu = 0 (Achenbach) and stays in (0, 1) down to nu -> -1
    from coatimpact.analytic.waves import rayleigh_wave_speed, shear_wave_speed
    ratios = [rayleigh_wave_speed(c) / shear_wave_speed(c)
              for c in (table_a1_case(0.3e-3, V0, plate_poisson_ratio=nu) for nu in (-1e-12, -0.5, -0.8, -0.999))]
    assert ratios[0] == pytest.approx(0.8741, abs=1e-4)
    assert all(0 < b < a < 1 for a, b in zip(ratios, ratios[1:]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from coatimpact.analytic.model import predict
        r = predict(table_a1_case(0.3e-3, V0, plate_poisson_ratio=-0.9))
    assert r["deep"]["rayleigh_radius"] > 0 and r["shallow"]["rayleigh_radius"] > 0


def test_the_unified_ode_has_a_bounded_cost(monkeypatch):
    # a bounded number of right-hand side evaluations: past it, the unified-zener row is None and says why
    import coatimpact.analytic.unified as unified
    from coatimpact.analytic.model import predict
    monkeypatch.setattr(unified, "MAX_RHS_EVALUATIONS", 10)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = predict(table_a1_case(0.3e-3, V0))
    assert r["unified-zener"] is None and "10 right-hand side evaluations" in r["unified-zener_error"]
    assert r["regime"] == "deep" and r["deep"]["max_depth_ode"] > 0

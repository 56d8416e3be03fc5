"""Identification from a lab's measurements (analytic.identify, analytic.model_error, analytic.measurement_file).

References, each independent of the code under test: the true film of noise-free forward quantities (a joint fit of
two impacts must return it), the variance of a one-unknown fit by hand (sd^2 + sigma_model^2)/J^2 for Eq. I3, a
synthetic error table whose nearest points are known by construction (Eq. M1), and the file format written by hand
(each bad row names its line and column).
"""
import json
import math

import pytest

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.critical import critical_velocity_eq61
from coatimpact.analytic.forward import forward
from coatimpact.analytic.identify import Measurement, Undecidable, identify
from coatimpact.analytic.measurement_file import read_measurements
from coatimpact.analytic.model_error import model_error
from coatimpact.analytic.recommend import descriptors

#: The Fig. 12 material (E1 = 6 GPa, 2h1 = 0.1 mm) on the h2 = 0.3 mm plate.
CASE = table_a1_case(0.3e-3, 3.8, film_youngs_modulus=6e9)
BOTH = ("film_thickness", "film_youngs_modulus")
#: The lab's instruments: t_t and F_m relative, e absolute.
SD = {"contact_duration": 0.01, "restitution": 0.01, "max_force": 0.02}


def lab_rows(case, velocities):
    """Noise-free t_t, e and F_m of the forward model at each velocity, with the instruments' sd."""
    rows = []
    for v in velocities:
        q = forward(case.with_(impact_velocity=v))
        for name, sd in SD.items():
            rows.append(Measurement(name, q[name], sd if name == "restitution" else sd * q[name], v))
    return rows


def two_velocities(case):
    vcr = critical_velocity_eq61(case)
    return (vcr / 5, 5 * vcr)


def test_two_impacts_recover_both_film_properties_jointly():
    rows = lab_rows(CASE, two_velocities(CASE))
    start = CASE.with_(film_thickness=1.5 * CASE.film_thickness, film_youngs_modulus=CASE.film_youngs_modulus / 1.5)
    r = identify(start, rows, BOTH, model_error=False)
    # the fit's own tolerance: FIT_XTOL ~1e-8 in ln theta (tests/test_identify.py's fit_tolerance)
    assert r.estimates["film_thickness"] == pytest.approx(CASE.film_thickness, rel=1e-6)
    assert r.estimates["film_youngs_modulus"] == pytest.approx(CASE.film_youngs_modulus, rel=1e-6)
    assert len(r.forward_by_velocity) == 2 and r.chi_square < 1e-6


def test_one_impact_cannot_tell_the_two_apart_and_two_can():
    one = identify(CASE, lab_rows(CASE, two_velocities(CASE)[1:]), BOTH, model_error=False, max_half_width=10.0)
    two = identify(CASE, lab_rows(CASE, two_velocities(CASE)), BOTH, model_error=False)
    assert two.condition_number < one.condition_number
    assert two.relative_half_width("film_thickness") < one.relative_half_width("film_thickness")


def test_the_model_error_adds_to_the_variance_as_eq_i3_says():
    # one unknown, one measurement: sigma_x^2 = (sd^2 + sigma_model^2) / J^2, J = d q / d ln 2h1 the same in both
    q = forward(CASE)
    row = [Measurement("contact_duration", q["contact_duration"], 0.01 * q["contact_duration"])]
    noise = identify(CASE, row, model_error=False)
    both = identify(CASE, row)
    sigma_m = model_error(CASE, depth_ratio=q["max_depth"] / CASE.film_thickness).sd("contact_duration",
                                                                                      q["contact_duration"])
    expected = (1.0 + (sigma_m / (0.01 * q["contact_duration"])) ** 2) * noise.log_covariance[0, 0]
    assert both.log_covariance[0, 0] == pytest.approx(expected, rel=1e-6)
    assert both.model_share["film_thickness"] == pytest.approx(1 - noise.log_covariance[0, 0] / expected, rel=1e-6)
    assert both.model_error and "validated point" in both.model_error[0]


def _point(case, label, errors):
    x = [math.exp(v) for v in descriptors(case)]
    return dict(label=label, velocity_ratio=x[0], modulus_ratio=x[1], radius_ratio=x[2], plate_ratio=x[3],
                errors={"unified": errors})


def test_the_model_error_is_the_worst_of_the_nearest_points_and_leaves_one_out():
    errors = lambda s: dict(contact_duration=s, restitution=-s / 10, max_depth=2 * s, max_force=-3 * s)   # noqa: E731
    near, far = CASE.with_(impact_velocity=4.0), CASE.with_(impact_velocity=40.0)
    table = dict(description="synthetic", points=[_point(CASE, "at", errors(0.01)), _point(near, "near", errors(0.02)),
                                                 _point(far, "far", errors(0.05))])
    me = model_error(CASE, table=table, k=1)
    assert me.labels == ("at",) and me.errors == pytest.approx(dict(contact_duration=0.01, restitution=0.001,
                                                                   max_depth=0.02, max_force=0.03))
    assert model_error(CASE, table=table, k=2).errors["max_force"] == pytest.approx(0.06)
    assert model_error(CASE, table=table, k=1, exclude=("at",)).labels == ("near",)
    assert model_error(CASE, table=table, k=3, spread=None).sd("max_force", 200.0) == pytest.approx(0.15 * 200.0)
    # far beyond the table: the worst error over the whole table, flagged
    out = model_error(CASE.with_(impact_velocity=4000.0), table=table, k=1)
    assert out.extrapolated and out.errors["max_depth"] == pytest.approx(0.1)


def test_refused_where_the_model_error_sets_the_interval():
    q = forward(CASE)
    precise = [Measurement("contact_duration", q["contact_duration"], 1e-5 * q["contact_duration"])]
    with pytest.raises(Undecidable, match="model's own error") as exc:
        identify(CASE, precise)
    assert exc.value.numbers["share of the variance from the model's error"] > 0.8
    assert identify(CASE, precise, max_model_share=1.0).model_share["film_thickness"] > 0.8


def test_refused_where_the_interval_is_wider_than_the_stated_target():
    q = forward(CASE)
    row = [Measurement("max_depth", q["max_depth"], 0.01 * q["max_depth"])]
    w = identify(CASE, row).relative_half_width("film_thickness")
    with pytest.raises(Undecidable, match="half-width exceeds"):
        identify(CASE, row, max_half_width=0.5 * w)


# --- the measurement file -----------------------------------------------------------------------------------------

def test_a_measurement_file_reads_as_its_rows(tmp_path):
    f = tmp_path / "drops.csv"
    f.write_text("# two drops\nimpact_velocity,quantity,value,standard_uncertainty,operator\n"
                 "0.5,contact_duration,1.2e-5,1.2e-7,A\n\n0.5,restitution,0.93,0.01,A\n4,max_force,300,6,B\n")
    assert read_measurements(f) == [Measurement("contact_duration", 1.2e-5, 1.2e-7, 0.5),
                                    Measurement("restitution", 0.93, 0.01, 0.5),
                                    Measurement("max_force", 300.0, 6.0, 4.0)]


@pytest.mark.parametrize("body, where", [
    ("impact_velocity,quantity,value\n1,max_force,3\n", "line 1: missing column(s) standard_uncertainty"),
    ("impact_velocity,quantity,value,standard_uncertainty\n1,max_force,3,0.1\n1,peak_force,3,0.1\n",
     "line 3: column 'quantity': unknown quantity 'peak_force'"),
    ("impact_velocity,quantity,value,standard_uncertainty\n1,max_force,3,0\n", "line 2: column 'standard_uncertainty'"),
    ("impact_velocity,quantity,value,standard_uncertainty\n1,max_force,3,-1\n", "line 2: column 'standard_uncertainty'"),
    ("impact_velocity,quantity,value,standard_uncertainty\n1,max_force,abc,0.1\n", "line 2: column 'value': not a "),
    ("impact_velocity,quantity,value,standard_uncertainty\nfast,max_force,3,0.1\n", "line 2: column 'impact_velocity'"),
    ("impact_velocity,quantity,value,standard_uncertainty\n1,restitution,1.2,0.01\n", "line 2: column 'value'"),
    ("impact_velocity,quantity,value,standard_uncertainty\n1,max_force,3\n", "line 2: expected 4"),
    ("impact_velocity,quantity,value,standard_uncertainty\n", "no measurement rows")])
def test_a_bad_measurement_file_names_its_line_and_column(tmp_path, body, where):
    f = tmp_path / "bad.csv"
    f.write_text(body)
    with pytest.raises(ValueError, match=where.replace("(", r"\(").replace(")", r"\)")) as exc:
        read_measurements(f)
    assert "\n" not in str(exc.value) and str(f) in str(exc.value)


def test_the_command_fits_a_measurement_file_of_two_impacts(tmp_path, capsys):
    from coatimpact.cli import main
    rows = lab_rows(CASE, two_velocities(CASE))
    f = tmp_path / "drops.csv"
    f.write_text("impact_velocity,quantity,value,standard_uncertainty\n"
                 + "".join(f"{m.impact_velocity!r},{m.quantity},{m.value!r},{m.standard_uncertainty!r}\n" for m in rows))
    base = ["identify", "--preset", "fig12", "--measurements", str(f),
            "--unknown", "film_thickness", "--unknown", "film_youngs_modulus"]
    assert main(base + ["--json"]) == 0
    out = json.loads(capsys.readouterr().out)["identification"]
    assert out["estimates"]["film_thickness"] == pytest.approx(CASE.film_thickness, rel=1e-5)
    lo, hi = out["intervals"]["film_youngs_modulus"]
    assert lo < CASE.film_youngs_modulus < hi and len(out["forward_by_velocity"]) == 2
    assert main(base) == 0
    assert "V0 = " in capsys.readouterr().out
    assert main(base + ["--max-force", "300", "--max-force-sd", "6"]) == 2
    assert "exclude each other" in capsys.readouterr().err
    f.write_text("impact_velocity,quantity,value,standard_uncertainty\n1,max_force,3,-1\n")
    assert main(base) == 2
    assert "line 2: column 'standard_uncertainty'" in capsys.readouterr().err


def _lab_row(label, expected, error, inside=(True, True), refused=None):
    """A case of the identify_lab study as its report reads it: the design's expected half-width and draw 0."""
    u = ("film_thickness", "film_youngs_modulus")
    return dict(label=label, fem=dict(counts=True), design=dict(refused=None, half_width=dict(zip(u, expected))),
                draws=[dict(refused=refused, error=dict(zip(u, error)), inside=dict(zip(u, inside)))])


def test_the_lab_report_splits_the_misses_by_the_designs_expected_interval():
    # Built by hand: two designs expect 2h1 within 5 % (one recovered, one not), two expect wider intervals (one
    # recovered by luck, one missed inside its interval), one refused; E1 is recovered everywhere it was decided.
    from coatimpact.verification.studies.identify_lab import information_split
    rows = [_lab_row("a", (0.04, 0.05), (0.01, 0.0)), _lab_row("b", (0.04, 0.05), (0.07, 0.0), inside=(False, True)),
            _lab_row("c", (0.2, 0.05), (0.02, 0.0)), _lab_row("d", (0.2, 0.05), (0.15, 0.0)),
            _lab_row("e", (0.2, 0.05), (0.0, 0.0), refused="chi-square")]
    thickness, modulus = [line for line in information_split(rows).lines if line.startswith("- ")]
    assert thickness == ("- 2h1: 3 of 5 designs expect a 95 % half-width above the 5 % target; within the target: "
                         "1 of 2 decided cases where the design expects it, 1 of 2 where it does not; 1 of 2 misses "
                         "lie inside their own interval.")
    assert modulus.startswith("- E1: 0 of 5 designs expect") and "4 of 4 decided cases where" in modulus

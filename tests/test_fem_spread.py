"""The FEM's code-to-code spread and how it joins the model's error (analytic.fem_spread, Eqs. M2, M2', M3).

References, each independent of the code under test: a synthetic spread table whose rms and worst corner are known
by construction, the 3-4-5 right triangle for the quadrature of Eq. M3, the committed table's own two codes' values
(its spread must be their ratio), and the frozen validation set's corner points (the table must hold exactly them).
"""
import json
import math

import pytest

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.fem_spread import (QUANTITIES, check_spread_table, fem_spread, load_spread_table,
                                            spread_of)
from coatimpact.analytic.forward import forward
from coatimpact.analytic.identify import Measurement, identify
from coatimpact.analytic.model_error import model_error
from coatimpact.analytic.recommend import descriptors
from coatimpact.analytic.validation_set import frozen_set

CASE = table_a1_case(0.3e-3, 3.8, film_youngs_modulus=6e9)


def _spread_point(label, s):
    return dict(label=label, spread=dict(contact_duration=s, restitution=-s / 10, max_depth=-2 * s, max_force=3 * s))


SYNTHETIC = dict(description="synthetic", points=[_spread_point("a", 0.01), _spread_point("b", -0.02)])


def test_the_spread_is_the_rms_over_the_corners_and_leaves_one_out():
    s = fem_spread(SYNTHETIC)
    assert s.labels == ("a", "b")
    rms = math.sqrt((0.01 ** 2 + 0.02 ** 2) / 2)
    assert s.errors == pytest.approx(dict(contact_duration=rms, restitution=rms / 10, max_depth=2 * rms,
                                          max_force=3 * rms))
    assert s.worst == pytest.approx(dict(contact_duration=0.02, restitution=0.002, max_depth=0.04, max_force=0.06))
    assert fem_spread(SYNTHETIC, exclude=("b",)).errors["max_force"] == pytest.approx(0.03)
    with pytest.raises(ValueError, match="leaves no corner"):
        fem_spread(SYNTHETIC, exclude=("a", "b"))


def test_the_spread_is_relative_but_absolute_for_the_restitution():
    c = spread_of(dict(contact_duration=1.1, restitution=0.5, max_depth=2.0, max_force=3.0),
                  dict(contact_duration=1.0, restitution=0.45, max_depth=2.5, max_force=3.0))
    assert c == pytest.approx(dict(contact_duration=0.1, restitution=0.05, max_depth=-0.2, max_force=0.0))


@pytest.mark.parametrize("bad, match", [(dict(points=[]), "no 'points'"),
                                        (dict(points=[dict(label="x")]), "has no 'spread'"),
                                        (dict(points=[_spread_point("x", math.nan)]), "x has no finite spread")])
def test_a_bad_table_is_refused_naming_the_point(bad, match):
    with pytest.raises(ValueError, match=match):
        check_spread_table(bad)


def test_the_model_error_and_the_spread_add_in_quadrature():
    x = [math.exp(v) for v in descriptors(CASE)]
    point = dict(label="at", velocity_ratio=x[0], modulus_ratio=x[1], radius_ratio=x[2], plate_ratio=x[3],
                 errors={"unified": dict(contact_duration=0.03, restitution=0.03, max_depth=0.03, max_force=0.03)})
    table = dict(description="synthetic", points=[point])
    spread = fem_spread(dict(points=[dict(label="c", spread=dict(contact_duration=0.04, restitution=0.04,
                                                                 max_depth=0.04, max_force=0.04))]))
    me = model_error(CASE, table=table, k=1, spread=spread)
    assert me.sd("max_force", 200.0) == pytest.approx(0.05 * 200.0, rel=1e-12)          # 3-4-5
    assert me.sd("restitution", 0.7) == pytest.approx(0.05, rel=1e-12)                 # absolute for e
    assert model_error(CASE, table=table, k=1, spread=None).sd("max_force", 200.0) == pytest.approx(6.0)
    assert "code-to-code spread" in me.text()


def test_the_spread_widens_an_identification_interval():
    q = forward(CASE)
    row = [Measurement("contact_duration", q["contact_duration"], 0.01 * q["contact_duration"])]
    without = identify(CASE, row, fem_spread=False)
    with_spread = identify(CASE, row)
    assert with_spread.log_covariance[0, 0] > without.log_covariance[0, 0]
    assert "code-to-code spread" in with_spread.model_error[0]


def test_the_committed_table_holds_the_validation_corners_and_their_two_codes():
    from coatimpact.verification.crosscheck_compare import validation_corners
    table = load_spread_table()
    assert table is not None, "analytic/data/fem_spread.json: `coatimpact crosscheck-calculix --validation --promote`"
    assert [p["label"] for p in table["points"]] == [p["label"] for p in validation_corners(frozen_set())]
    for p in table["points"]:
        assert p["same_mesh"] and p["same_time_step"] and p["gap"] == "sphere"
        for q in QUANTITIES:
            expected = (p["ccx"][q] - p["dolfinx"][q] if q == "restitution" else p["ccx"][q] / p["dolfinx"][q] - 1)
            assert p["spread"][q] == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_predict_quotes_the_spread_beside_the_models_error():
    from coatimpact.analytic.model import predict
    r = predict(CASE)
    rec = r["recommendation"]
    assert set(rec["fem_spread"]["errors"]) == set(QUANTITIES)
    assert "code-to-code spread" in rec["reason"]


def test_no_spread_table_means_no_clause(tmp_path, monkeypatch):
    from coatimpact.analytic.model import predict
    monkeypatch.setenv("COATIMPACT_FEM_SPREAD", str(tmp_path / "none.json"))
    rec = predict(CASE)["recommendation"]
    assert "fem_spread" not in rec and "code-to-code" not in rec["reason"]


def test_json_roundtrip_of_a_spread_file(tmp_path, monkeypatch):
    path = tmp_path / "spread.json"
    path.write_text(json.dumps(SYNTHETIC))
    monkeypatch.setenv("COATIMPACT_FEM_SPREAD", str(path))
    assert fem_spread().worst["max_depth"] == pytest.approx(0.04)
    path.write_text("{not json")
    with pytest.raises(ValueError, match="not JSON"):
        fem_spread()

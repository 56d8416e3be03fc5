"""`predict` recommends a model and says why (analytic.recommend): its worst |d_m error| against the FEM at the
nearest validated points of a table of FEM comparisons.

The tables here are synthetic (written to tmp_path, in the schema of analytic/data/model_errors.json), with errors
chosen by hand so that the expected choice is known without the code: which model wins near a group of points,
where one point and the worst of three disagree, where a model is missing. The case's descriptors are checked
against the paper's numbers (E2/E1 = 72/6, R/2h1 = 0.9/0.1, h2/2h1 = 0.3/0.1 for Fig. 12) and V_cr from the
bracketed root of Eq. (60) (critical_velocity_numerical), not Eq. (61) that the code uses.
"""
from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

from coatimpact.analytic.critical import critical_velocity_numerical
from coatimpact.analytic.model import predict
from coatimpact.analytic.presets import preset
from coatimpact.analytic.recommend import (DEFAULT_TABLE, descriptors, load_table, point_descriptors, recommend,
                                           table_path)

#: Fig. 12: E1 = 6 GPa, E2 = 72 GPa, R = 0.9 mm, 2h1 = 0.1 mm, h2 = 0.3 mm.
FIG12_RATIOS = dict(modulus_ratio=72.0 / 6.0, radius_ratio=0.9 / 0.1, plate_ratio=0.3 / 0.1)


def fig12(velocity_ratio: float, **changes):
    """The Fig. 12 case (with `changes`) at V0 = velocity_ratio V_cr, V_cr the root of Eq. (60) by bracketing."""
    base = preset("fig12").with_(impact_velocity=1.0, **changes)
    return base.with_(impact_velocity=velocity_ratio * critical_velocity_numerical(base))


def point(label, velocity_ratio, deep, shallow, unified, source="map", **ratios):
    """A table point at Fig. 12's ratios (or `ratios`); deep/shallow/unified: the d_m error (None = no
    comparison); the restitution error is twice it (to tell the two apart)."""
    r = {**FIG12_RATIOS, **ratios}
    row = lambda v: None if v is None else {"max_depth": v, "restitution": 2 * v}   # noqa: E731
    return dict(source=source, label=label, velocity_ratio=velocity_ratio, nu1=0.21, lam=0.5,
                fem={"max_depth": 1e-5, "restitution": 0.7},
                errors=dict(deep=row(deep), shallow=row(shallow), unified=row(unified)), **r)


def table(points, revision="abc1234"):
    return dict(description="synthetic", provenance=dict(code_revision=revision, date="2024-01-01", preset="default",
                                                        command="test", fem_settings="none"), points=points)


def write(tmp_path, t, name="model_errors.json"):
    p = tmp_path / name
    p.write_text(json.dumps(t))
    return p


#: Group A around V_cr: unified best (2 %); group B far into the deep regime: deep best (1 %).
GROUP_A = [point("A1", 0.78, -0.15, 0.05, 0.02), point("A2", 1.0, 0.12, -0.04, -0.015),
           point("A3", 1.25, 0.10, 0.042, 0.01)]
GROUP_B = [point("B1", 8.0, 0.01, -0.30, 0.04), point("B2", 10.0, -0.008, 0.35, 0.03),
           point("B3", 12.5, 0.005, 0.40, -0.035)]
TWO_GROUPS = table(GROUP_A + GROUP_B)


def test_descriptors_are_the_paper_ratios():
    case = fig12(1.7)
    assert descriptors(case) == pytest.approx(np.log([1.7, 12.0, 9.0, 3.0]), rel=1e-9, abs=1e-9)
    assert point_descriptors(point("x", 1.7, 0, 0, 0)) == pytest.approx(np.log([1.7, 12.0, 9.0, 3.0]))


def test_the_choice_follows_the_nearest_group():
    near_a = recommend(fig12(1.0), TWO_GROUPS)
    assert near_a["model"] == "unified"
    assert sorted(p["label"] for p in near_a["nearest"]) == ["A1", "A2", "A3"]
    assert near_a["errors"] == pytest.approx(dict(deep=0.15, shallow=0.05, unified=0.02))
    assert near_a["restitution_errors"] == pytest.approx(dict(deep=0.30, shallow=0.10, unified=0.04))
    assert near_a["reason"].startswith("unified: worst |d_m error| 2.0 % ")
    assert "deep 15.0 %" in near_a["reason"] and "shallow 5.0 %" in near_a["reason"]
    assert "V0/V_cr = 0.78 to 1.25" in near_a["reason"] and "E2/E1 = 12" in near_a["reason"]
    assert near_a["provenance"] == "abc1234" and not near_a["extrapolated"]
    # the largest of the three distances: |ln 1.0 - ln 0.78| (A1 at 0.78 is farther than A3 at 1.25)
    assert near_a["distance"] == pytest.approx(-math.log(0.78), rel=1e-6)
    near_b = recommend(fig12(10.0), TWO_GROUPS)
    assert near_b["model"] == "deep"
    assert sorted(p["label"] for p in near_b["nearest"]) == ["B1", "B2", "B3"]
    assert near_b["errors"]["deep"] == pytest.approx(0.01) and near_b["reason"].startswith("deep: worst |d_m error| 1.0 %")


def test_worst_of_k_not_the_nearest_point():
    """P1 (nearest) favours deep; over P1..P3 deep's worst is 20 %, unified's 5 %; shallow is best at P1 and P3 but
    has no FEM comparison at P2, so it is not eligible once P2 is among the k points."""
    t = table([point("P1", 1.0, 0.01, 0.5, 0.03), point("P2", 1.1, -0.20, None, 0.04),
               point("P3", 0.88, 0.02, 0.0, -0.05), point("far", 20.0, 0.0, 0.0, 0.0)])
    case = fig12(1.0)
    assert recommend(case, t, k=1)["model"] == "deep"
    r3 = recommend(case, t, k=3)
    assert r3["model"] == "unified"
    assert [p["label"] for p in r3["nearest"]] == ["P1", "P2", "P3"]
    assert r3["errors"] == pytest.approx(dict(deep=0.20, unified=0.05))
    assert "shallow" not in r3["errors"] and r3["missing"] == {"shallow": ["P2"]}
    assert "shallow not compared" in r3["reason"]
    assert recommend(case, t, k=2)["model"] == "unified"      # P1, P2: deep 20 %, unified 4 %


def test_ties_prefer_unified_then_the_regime():
    t = table([point("T", 1.0, 0.03, 0.03, 0.03)])
    assert recommend(fig12(1.0), t)["model"] == "unified"
    t = table([point("T", 1.0, 0.03, 0.03, None)])
    assert recommend(fig12(3.0), t)["model"] == "deep"        # V0 > V_cr: the deep regime
    assert recommend(fig12(0.5), t)["model"] == "shallow"


def test_extrapolation_names_the_descriptor():
    # the table's E2/E1 spans 12 to 18
    t = table(GROUP_A + [point("E18", 1.0, 0.1, 0.1, 0.02, modulus_ratio=18.0)])
    inside = recommend(fig12(1.0), t)
    assert not inside["extrapolated"] and "extrapolated" not in inside["reason"]
    # 1.2 x the largest E2/E1 is within the margin ln 1.25; 50 is not
    assert not recommend(fig12(1.0, plate_youngs_modulus=6e9 * 18 * 1.2), t)["extrapolated"]
    far = recommend(fig12(1.0, plate_youngs_modulus=6e9 * 50), t)
    assert far["extrapolated"] and [o["name"] for o in far["outside"]] == ["E2/E1"]
    assert "extrapolated: E2/E1 = 50 outside the validated 12 to 18" in far["reason"]
    assert far["model"] == "unified"                           # still the best evidence there is


def test_no_table_gives_none_and_the_reason(tmp_path, monkeypatch):
    missing = tmp_path / "nowhere.json"
    monkeypatch.setenv("COATIMPACT_MODEL_ERRORS", str(missing))
    case = fig12(1.0)
    assert recommend(case) is None and load_table() is None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = predict(case)
    assert r["recommendation"] is None and "nowhere.json" in r["recommendation_error"]
    # with a table, the rest of predict's answer is unchanged
    monkeypatch.setenv("COATIMPACT_MODEL_ERRORS", str(write(tmp_path, TWO_GROUPS)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r2 = predict(case)
    assert r2["recommendation"]["model"] == "unified" and "recommendation_error" not in r2
    assert r2["deep"] == r["deep"] and r2["shallow"] == r["shallow"] and r2["regime"] == r["regime"]


def test_environment_variable_overrides_the_package_table(tmp_path, monkeypatch):
    monkeypatch.delenv("COATIMPACT_MODEL_ERRORS", raising=False)
    assert table_path() == DEFAULT_TABLE and DEFAULT_TABLE.parent.name == "data"
    p = write(tmp_path, table(GROUP_B, revision="envrev"))
    monkeypatch.setenv("COATIMPACT_MODEL_ERRORS", str(p))
    assert table_path() == p and load_table()["provenance"]["code_revision"] == "envrev"
    r = recommend(fig12(1.0))                                   # only group B in this table: deep
    assert r["model"] == "deep" and r["provenance"] == "envrev"
    other = write(tmp_path, TWO_GROUPS, "other.json")
    assert table_path(other) == other and len(load_table(other)["points"]) == 6   # an explicit path wins


def test_bad_input(tmp_path):
    case = fig12(1.0)
    for k in (0, -1, 1.5):
        with pytest.raises(ValueError, match=r"k .*integer >= 1"):
            recommend(case, TWO_GROUPS, k=k)
    bad = write(tmp_path, {"description": "no points"}, "bad.json")
    with pytest.raises(ValueError, match="bad.json.*points"):
        load_table(bad)
    broken = table([point("neg", -1.0, 0.1, 0.1, 0.1)])
    with pytest.raises(ValueError, match="velocity_ratio"):
        recommend(case, broken)


def test_predict_reports_a_bad_table(tmp_path, monkeypatch):
    monkeypatch.setenv("COATIMPACT_MODEL_ERRORS", str(write(tmp_path, {"points": []})))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = predict(fig12(1.0))
    assert r["recommendation"] is None and "points" in r["recommendation_error"]


def test_cli_prints_the_recommendation(tmp_path, monkeypatch, capsys):
    from coatimpact import predict as object_predict
    from coatimpact.cli import main
    vcr = critical_velocity_numerical(preset("fig12").with_(impact_velocity=1.0))
    args = ["predict", "--preset", "fig12", "--impact-velocity", f"{vcr:.6g}"]
    monkeypatch.setenv("COATIMPACT_MODEL_ERRORS", str(tmp_path / "none.json"))
    assert main(args) == 0
    line = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("recommended model:")]
    assert len(line) == 1 and line[0].startswith("recommended model: not available (") and "none.json" in line[0]
    monkeypatch.setenv("COATIMPACT_MODEL_ERRORS", str(write(tmp_path, TWO_GROUPS)))
    assert main(args) == 0
    line = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("recommended model:")]
    assert line == [line[0]] and line[0].startswith("recommended model: unified (unified: worst |d_m error| 2.0 %")
    assert main([*args, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    rec = data["prediction"]["recommendation"]
    assert rec["model"] == "unified" and rec["errors"]["unified"] == pytest.approx(0.02)
    assert [p["label"] for p in rec["nearest"]] == ["A2", "A3", "A1"]    # distances ln 1, ln 1.25, -ln 0.78
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert object_predict(fig12(1.0)).recommendation["model"] == "unified"


def test_poisson_ratios_and_depth_are_descriptors_where_the_table_has_them():
    # Two groups at the same four ratios, told apart by nu2 alone: unified best at nu2 = 0.2, deep best at 0.33.
    # A case at nu2 = 0.32 follows the second; the table's depth ratios (one value, 0.1) put the case's predicted
    # d_m/(2h1) among the descriptors.
    def at(label, nu2, deep, unified):
        p = point(label, 1.0, deep, 0.5, unified)
        return dict(p, nu2=nu2, depth_ratio=0.1)
    t = table([at("low1", 0.20, 0.10, 0.01), at("low2", 0.21, 0.12, 0.012), at("low3", 0.19, 0.11, 0.011),
               at("high1", 0.33, 0.01, 0.10), at("high2", 0.34, 0.012, 0.12), at("high3", 0.32, 0.011, 0.11)])
    case = fig12(1.0, plate_poisson_ratio=0.32)
    r = recommend(case, t, depth_ratio=0.1)
    assert r["descriptors"][-3:] == ["nu1", "nu2", "d_m/2h1"] and r["model"] == "deep"
    assert sorted(p["label"] for p in r["nearest"]) == ["high1", "high2", "high3"]
    assert recommend(case.with_(plate_poisson_ratio=0.2), t, depth_ratio=0.1)["model"] == "unified"


def test_outside_the_validated_region_no_accuracy_is_quoted_and_strict_refuses(tmp_path, monkeypatch):
    from coatimpact.analytic.errors import ValidityError
    pts = [dict(p, nu2=0.21, depth_ratio=0.1) for p in GROUP_A]
    monkeypatch.setenv("COATIMPACT_MODEL_ERRORS", str(write(tmp_path, table(pts))))
    case = fig12(1.0, plate_poisson_ratio=0.3)           # nu2 0.3: 0.9 units beyond 0.21 (margin ln 1.25)
    r = recommend(case, depth_ratio=0.1)
    assert r["extrapolated"] and [o["name"] for o in r["outside"]] == ["nu2"]
    assert "no validated accuracy" in r["reason"] and "%" not in r["reason"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = predict(case)
    assert any(f.quantity == "nu2" and "no validated accuracy" in f.note for f in p["validity"])
    with pytest.raises(ValidityError):
        predict(case, strict=True)


def test_the_unified_model_on_mindlins_plate_says_so():
    # nu2 = 0.4 lies beyond the FEM plate table (0.15 to 0.35): the unified model runs on Mindlin's plate there and
    # its validity findings say so (no silent fallback).
    case = fig12(1.0, plate_poisson_ratio=0.4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = predict(case, model="unified")
    assert p["unified"]["plate"] == "mindlin"
    assert any(f.quantity == "nu2" and "Mindlin" in f.note for f in p["validity"])

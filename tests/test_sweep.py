"""Resumable sweeps: finished cases are skipped, a corrupt case file is detected and redone, failures are
reported per case and in one line, the cache key follows the solver code."""
import signal
from types import SimpleNamespace

import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)

from coatimpact.calibration.cases import static_case
from coatimpact.fem.static import StaticSettings
from coatimpact.runs import provenance
from coatimpact.runs.sweep import (SweepError, SweepOutcome, SweepPoint, case_file, load_point,
                                run_sweep)

pytestmark = pytest.mark.fem

FAST = StaticSettings(contact_size=2e-5, load_steps=2, max_depth_ratio=0.2)
#: The solver refuses this mesh for R/2h1 = 2 (contact_size > a_max / 4): a case that fails in the worker.
TOO_COARSE = StaticSettings(contact_size=1e-4, load_steps=2, max_depth_ratio=0.2)


def test_sweep_resumes_and_redoes_a_corrupt_case(tmp_path):
    points = [SweepPoint(static_case(18, 4), FAST, "a"), SweepPoint(static_case(30, 4), FAST, "b"),
              SweepPoint(static_case(18, 4), FAST, "a again")]          # same inputs as "a": run once
    logs = []
    handlers = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    first = run_sweep(points, tmp_path, workers=1, log=logs.append)
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == handlers   # restored
    assert "3 cases, 0 already done, 3 to run" in logs[0]
    assert sum("/2 " in line for line in logs) == 2                     # two runs for three points
    assert all(r is not None for r in first) and len(first) == 3
    assert first.status == ["computed"] * 3 and first.reused == [] and first.failures == []
    assert first[0]["case"]["plate_youngs_modulus"] == pytest.approx(18 * 4e9)
    assert first[2]["gamma_final"] == first[0]["gamma_final"]
    assert "version_dolfinx" in first[0] and "code_revision" in first[0]
    assert first[0]["code_source_hash"] == provenance.source_hash()
    assert logs[-1] == first.summary() == f"sweep {tmp_path.name}: 3 cases, 0 reused, 3 computed, 0 failed"
    # interrupted sweep: a truncated file and a foreign file are not accepted
    path = case_file(tmp_path, points[1])
    path.write_bytes(path.read_bytes()[:200])
    assert load_point(path, points[1]) is None
    assert load_point(case_file(tmp_path, points[0]), points[1]) is None
    logs.clear()
    second = run_sweep(points, tmp_path, workers=1, log=logs.append)
    assert logs[0].endswith("redoing b: truncated file (200 bytes)")
    assert "3 cases, 2 already done, 1 to run" in logs[1]
    assert second.status == ["reused", "computed", "reused"]
    assert second.reused == ["a", "a again"] and second.computed == ["b"]
    rev = first[0]["code_revision"]
    assert second.revisions == {"a": rev, "b": rev, "a again": rev}
    short = rev[:12] + rev[40:]
    assert second.summary() == f"sweep {tmp_path.name}: 3 cases, 2 reused (revision {short}), 1 computed, 0 failed"
    assert second[1]["gamma_final"] == pytest.approx(first[1]["gamma_final"], rel=1e-10)
    assert [p for p, r in zip(points, second) if r is None] == []
    logs.clear()
    third = run_sweep(points, tmp_path, workers=1, log=logs.append)
    assert "0 to run" in logs[0] and third.reused == ["a", "b", "a again"]


def test_failures_are_listed_with_their_reason_and_a_sweep_of_failures_in_one_line(tmp_path):
    logs = []
    mixed = run_sweep([SweepPoint(static_case(18, 4), FAST, "ok"), SweepPoint(static_case(18, 2), TOO_COARSE, "bad")],
                      tmp_path / "mixed", workers=2, log=logs.append)
    assert mixed[0] is not None and mixed[1] is None and mixed.status == ["computed", "failed"]
    [(label, reason)] = mixed.failures
    assert label == "bad" and reason.startswith("ValueError: mesh too coarse for the contact") and "\n" not in reason
    assert any(line.endswith(f"FAILED bad: {reason}") for line in logs)
    assert mixed.summary().startswith(f"sweep mixed: 2 cases, 0 reused, 1 computed, 1 FAILED: bad: {reason[:150]}")
    assert "\n" not in mixed.summary() and logs[-1] == mixed.summary()
    assert not mixed.all_failed and mixed.raise_if_all_failed() is mixed

    bad = run_sweep([SweepPoint(static_case(18, 2), TOO_COARSE, "bad1"),
                     SweepPoint(static_case(30, 2), TOO_COARSE, "bad2")], tmp_path / "bad", workers=2, log=logs.append)
    assert bad.all_failed and list(bad) == [None, None]
    with pytest.raises(SweepError) as err:
        bad.raise_if_all_failed()
    assert "\n" not in str(err.value)
    line = str(err.value)
    assert line == bad.summary() and line.startswith("sweep bad: all 2 cases FAILED: bad1: ValueError: mesh too coarse")
    assert "; bad2: ValueError: mesh too coarse" in line
    assert [lbl for lbl, _ in err.value.failures] == ["bad1", "bad2"]
    assert list((tmp_path / "bad").glob("case_*")) == []


def test_changed_solver_sources_change_the_key_and_are_refused_mid_sweep(tmp_path, monkeypatch):
    point = SweepPoint(static_case(18, 4), FAST, "a")
    key = point.key()
    monkeypatch.setattr(provenance, "source_hash", lambda: "0" * 64)   # as if fem/ had been edited
    assert point.key() != key
    # this process now keys the point with other sources than those the (fresh) workers import
    out = run_sweep([point], tmp_path, workers=1, log=lambda line: None)
    assert out.all_failed
    assert out.failures[0][1].startswith("SweepError: the solver sources changed after the sweep's process hashed")
    assert not case_file(tmp_path, point).exists()


def test_outcome_behaves_as_the_list_of_results():
    case = SimpleNamespace(as_dict=lambda: {"x": 1})
    grid = SimpleNamespace(as_dict=lambda: {"h": 1})
    pts = [SweepPoint(case, SimpleNamespace(as_dict=lambda i=i: {"i": i}), f"p{i}", grid) for i in range(4)]
    rev_a, rev_b = "a" * 40, "b" * 40 + "+dirty"
    results = [{"code_revision": rev_a, "v": 0}, {"code_revision": rev_b, "v": 1}, None, {"code_revision": "c", "v": 3}]
    out = SweepOutcome("/x/runs", pts, results, ["reused", "reused", "failed", "computed"],
                       {2: "ConvergenceError: step 3 diverged"})
    assert len(out) == 4 and list(out) == results and out[1] is results[1] and out[-1] is results[3]
    assert out[:2] == results[:2]
    assert [p.label for p, r in zip(pts, out) if r is None] == ["p2"]
    assert out.reused == ["p0", "p1"] and out.computed == ["p3"]
    assert out.failures == [("p2", "ConvergenceError: step 3 diverged")]
    assert out.revisions == {"p0": rev_a, "p1": rev_b, "p3": "c"}
    assert out.summary() == ("sweep runs: 4 cases, 2 reused (revisions aaaaaaaaaaaa, bbbbbbbbbbbb+dirty), "
                             "1 computed, 1 FAILED: p2: ConvergenceError: step 3 diverged")
    assert not out.all_failed
    many = SweepOutcome("/x/runs", pts, [None] * 4, ["failed"] * 4, {i: f"E{i}: " + "x" * 300 for i in range(4)})
    line = many.summary()
    assert many.all_failed and line.startswith("sweep runs: all 4 cases FAILED: p0: E0: xxx")
    assert line.endswith("; and 1 more (see the log)") and line.count("...;") == 3 and len(line) < 700
    empty = SweepOutcome("/x/none", [], [], [], {})
    assert not empty.all_failed and empty.summary() == "sweep none: 0 cases, 0 reused, 0 computed, 0 failed"
    assert np.isclose(sum(r["v"] for r in out if r is not None), 4)


def test_the_sweep_starts_the_static_point_with_the_most_fine_zone_elements_first():
    # Against the resolved meshes: a point's cost is (fine-zone radius / contact element)^2 x degree^2; the finer of
    # two otherwise equal static points (half the element) costs four times as much; an impact keeps its place (0)
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.runs.sweep import cost_hint
    case = static_case(18, 9)
    coarse, fine = (SweepPoint(case, StaticSettings(contact_size=h, load_steps=2)) for h in (2e-5, 1e-5))
    zone = coarse.discretisation.mesh.contact_radius
    assert cost_hint(coarse) == pytest.approx((zone / 2e-5) ** 2 * 4, rel=1e-12)
    assert cost_hint(fine) == pytest.approx(4 * cost_hint(coarse), rel=1e-12)
    from coatimpact.analytic.table_a2 import table_a2_case
    assert cost_hint(SweepPoint(table_a2_case(0.6), DynamicSettings(contact_size=4e-5, steps_per_contact=60))) == 0.0

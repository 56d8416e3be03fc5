"""The validation set's history (verification.studies.validation_history): an entry holds what the study measured,
and the moves between two entries name the points that moved, by hand-made rows whose answer is known."""
from __future__ import annotations

import pytest

from coatimpact.verification.studies import validation_history as history

QUANTITIES = ("max_depth", "restitution", "contact_duration", "max_force")
TARGETS = dict(models=["unified"], unified_relative_tolerance=0.02, unified_restitution_tolerance=0.02)


def row(label, errors, fem=1.0, counts=True):
    return dict(label=label, fem={q: dict(value=fem) for q in QUANTITIES},
                errors={"unified": dict(zip(QUANTITIES, errors))}, counts={q: counts for q in QUANTITIES})


def test_an_entry_counts_and_keeps_every_point():
    rows = [row("a", (0.01, 0.001, 0.03, -0.01)), row("b", (-0.005, 0.03, 0.0, 0.001)),
            row("c", (0.5, 0.5, 0.5, 0.5), counts=False), dict(label="failed", fem=None)]
    e = history.entry(rows, TARGETS, QUANTITIES, "quick", "a change", "abc", "3/4")
    s = e["summary"]["unified"]
    assert s["max_depth"] == dict(counted=2, within=2, median=pytest.approx(0.0075), largest=0.01)
    assert s["contact_duration"]["within"] == 1 and s["restitution"]["within"] == 1
    assert set(e["points"]) == {"a", "b", "c"} and e["points"]["c"]["max_force"]["unified"] is None


def test_moves_name_the_points_that_moved(tmp_path):
    before = history.entry([row("a", (0.01,) * 4), row("b", (0.03,) * 4)], TARGETS, QUANTITIES, "quick", "one", "r1",
                           "2/2")
    after = history.entry([row("a", (0.01,) * 4, fem=1.002), row("b", (0.001,) * 4)], TARGETS, QUANTITIES, "quick",
                          "two", "r2", "2/2")
    lines = "\n".join(history.moves(after, before, QUANTITIES))
    assert "1/2 -> 2/2" in lines and "b: 3.00 % -> 0.10 %" in lines and "0.200 % (a)" in lines
    path = tmp_path / "history.json"
    history.append(before, path)
    history.append(after, path)
    data = history.load(path)
    assert [e["change"] for e in data["entries"]] == ["one", "two"] and history.last_of(data, "quick")["change"] == "two"
    assert history.last_of(data, "default") is None

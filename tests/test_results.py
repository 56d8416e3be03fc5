"""One result type per kind of FEM run (coatimpact.fem.results, coatimpact.fem.kernel_run): each goes to its record
and back exactly, a stored record loads into its kind, and `coatimpact fem-check` stores its runs through the sweep
store and reuses them.

The constructed runs need no FEM; the real ones are small: the plate's step response on a coarse mesh here, an
impact and an indentation in tests/test_dynamic_fem.py and tests/test_static_fem.py (the `record_round_trip`
fixture of tests/conftest.py).
"""
import dataclasses
import json
import traceback

import numpy as np
import pytest

from conftest import assert_same_run
from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.impact_record import ImpactScalars
from coatimpact.fem.kernel_run import KernelRun
from coatimpact.fem.results import IMPACT_KIND, INDENTATION_KIND, ImpactRun, IndentationResult, RunScalars, load_run

CASE = table_a1_case(0.3e-3, 20.0)
#: Made-up scalars of one impact (a re-contact flagged, no time of it, a NaN).
SCALARS = {f.name: 1e-6 * (i + 1) for i, f in enumerate(dataclasses.fields(ImpactScalars))}
SCALARS.update(recontact=True, time_recontact=None, energy_drift=float("nan"))


def constructed_impact(complete: bool = True) -> ImpactRun:
    t = np.linspace(0.0, 1e-5, 7)
    history = {"t": t, "contact_force": np.sin(t * 3e5), "sphere_velocity": 20.0 - 1e6 * t,
               "midplane_displacement_probes": np.outer(t, [1.0, 2.0]), "newton_iterations": np.arange(7)}
    info = dict(mesh={"cells": 123, "sizes": (1e-5, 2e-5)}, dt=t[1], theory={"tt": 4e-6, "regime": "deep"},
                timings=dict(mesh=0.1, total=1.5), dofs=4242, factorisations=np.int64(3))
    return ImpactRun(CASE, {"contact_size": 4e-5, "probe_radii": (1e-3, 2e-3)}, {"time_step": 1e-7}, history,
                     RunScalars(**SCALARS) if complete else None, info, complete)


def constructed_indentation(optional: bool = True) -> IndentationResult:
    depth = np.array([1e-6, 2e-6, 4e-6])
    extra = dict(film_compression_ratio=depth / 1e-4, newton_residual=np.array([1e-9, 2e-9, 3e-9]),
                 midplane_displacement_axis=-0.1 * depth, depth_midplane=0.9 * depth,
                 gamma_midplane=np.array([0.95, 0.96, 0.97])) if optional else {}
    return IndentationResult(CASE.with_(impact_velocity=None), {"load_steps": 3}, {"outer_radius": 6e-3}, depth,
                             3.0 * depth ** 1.5, 3.0 * depth ** 1.5, np.sqrt(8e-4 * depth), np.array([0.97, 0.98, 0.99]),
                             np.array([3, 4, 4]), {"cells": 1234, "solver": "schur"}, {"total": 1.25}, 6252, **extra)


@pytest.mark.parametrize("run", [constructed_impact(), constructed_impact(complete=False), constructed_indentation(),
                                 constructed_indentation(optional=False)],
                         ids=["impact", "partial impact", "indentation", "indentation of older code"])
def test_a_constructed_run_goes_to_its_record_and_back_exactly(run, record_round_trip):
    loaded = record_round_trip(run)
    assert load_run(run.to_record()).__class__ is type(run)
    assert loaded.complete is run.complete


def test_the_records_are_the_store_s_flat_mappings():
    rec = constructed_impact().to_record()
    assert rec["kind"] == IMPACT_KIND and rec["scalars"] == constructed_impact().scalars.as_dict()
    assert rec["dofs"] == 4242 and rec["timings"] == {"mesh": 0.1, "total": 1.5}     # info's, as attributes too
    assert constructed_impact(complete=False).to_record()["scalars"] == {}
    rec = constructed_indentation().to_record()
    assert rec["kind"] == INDENTATION_KIND and rec["gamma_final"] == 0.99 and rec["gamma_midplane_final"] == 0.97
    assert rec["max_film_strain"] == pytest.approx(0.04, rel=1e-15) and rec["mesh"]["solver"] == "schur"
    old = constructed_indentation(optional=False)
    assert not {"max_film_strain", "gamma_midplane_final", "depth_midplane"} & set(old.to_record())
    assert old.max_film_strain is None and old.gamma_midplane_final is None
    with pytest.raises(ValueError, match="not an impact or indentation record"):
        load_run({**rec, "kind": "KernelSettings"})
    with pytest.raises(ValueError, match="not a DynamicSettings record"):
        ImpactRun.from_record(rec)


def test_the_scalars_read_by_attribute_and_by_name():
    s = constructed_impact().scalars
    assert isinstance(s, ImpactScalars) and s["max_force"] == s.max_force and s.get("missing") is None
    assert list(s) == list(SCALARS) and dict(s.items()) == s.as_dict() and "restitution" in s
    assert RunScalars.of({}) is None and RunScalars.of(None) is None
    assert RunScalars.of(ImpactScalars(**SCALARS)).as_dict() == s.as_dict()
    with pytest.raises(KeyError):
        s["as_dict"]


def test_a_constructed_kernel_run_goes_to_its_json_record_and_back_exactly():
    run = KernelRun(0.35, 0.21, {"thickness_cells": 4, "tau_max": 3.0}, np.arange(1, 7) / 2.0,
                    np.linspace(0.1, 0.6, 6) / 3.0, np.linspace(0.0, 0.5, 6) / 7.0, {"dofs": 99, "wall_time": 0.5})
    text = json.dumps(run.to_record())
    assert_same_run(KernelRun.from_record(json.loads(text)), run)
    assert json.dumps(KernelRun.from_record(json.loads(text)).to_record()) == text


@pytest.mark.fem
def test_a_real_kernel_run_goes_to_its_json_record_and_back_exactly(tmp_path):
    from coatimpact.calibration.plate_kernel import cached_run
    from coatimpact.fem.plate_kernel import KernelSettings
    settings = KernelSettings(thickness_cells=2, radius_cells=1, far_cells=1, steps_per_tau=2, tau_max=4.0,
                              outer_factor=3.0)
    run = cached_run(tmp_path, 0.35, 0.21, settings)           # computed and stored
    [stored] = (tmp_path / "runs").glob("*.json")
    assert stored.read_text() == json.dumps(run.to_record())
    assert run.settings == dataclasses.asdict(settings) and run.tau.shape == run.top.shape == (8,)
    assert_same_run(cached_run(tmp_path, 0.35, 0.21, settings), run)     # loaded back
    assert_same_run(KernelRun.from_record(run.to_record()), run)


# --- fem-check through the sweep store ---------------------------------------------------------------------------

@pytest.mark.fem
def test_fem_check_stores_its_runs_through_the_sweep_and_reuses_them(tmp_path, capsys, monkeypatch):
    import tempfile

    import coatimpact.cli as cli
    from coatimpact.runs import sweep
    from coatimpact.runs.store import read_record
    out = tmp_path / "runs"
    args = ["fem-check", "--preset", "table-a2:0.6"]
    assert cli.main([*args, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    case = cli.case_from_args(cli.build_parser(["fem-check"]).parse_args([*args]))
    points = [sweep.SweepPoint(case, s) for s in cli.fem_settings(case, "quick", "small", "paraboloid")]
    files = [sweep.case_file(out, p) for p in points]
    assert sorted(out.glob("case_*.h5")) == sorted(files)
    runs = [ImpactRun.from_record(read_record(f)[0]) for f in files]
    assert [r.label for r in runs] == [f"h={p.settings.contact_size:.4g} n={p.settings.steps_per_contact}"
                                       for p in points]
    assert f"{runs[-1].scalars.restitution:24.4e}" in printed
    stamps = [f.stat().st_mtime_ns for f in files]

    def no_solve(point, *args, **kw):
        raise AssertionError(f"{point.name} was solved again")
    monkeypatch.setattr(sweep, "solve_point", no_solve)
    assert cli.main([*args, "--out", str(out)]) == 0           # every run reused from the store
    assert capsys.readouterr().out == printed and [f.stat().st_mtime_ns for f in files] == stamps

    # without --out: a temporary store, removed after; the runs (here: the stored ones, as a worker returns them)
    # are stored there and read back as with --out
    by_key = {p.key(): dataclasses.replace(r, key="", label="", provenance={}) for p, r in zip(points, runs)}
    monkeypatch.setattr(sweep, "solve_point", lambda point, *a, **kw: by_key[point.key()])
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "scratch"))
    (tmp_path / "scratch").mkdir()
    assert cli.main(args) == 0
    assert capsys.readouterr().out == printed and list((tmp_path / "scratch").iterdir()) == []


@pytest.mark.fem
def test_fem_check_reports_a_failed_run_with_its_own_error(tmp_path, capsys, monkeypatch):
    # one level that diverges at its first step: the sweep keeps its partial history, fem-check reports the
    # solver's ConvergenceError as before (exit 1, one line; --debug raises it with its traceback)
    import coatimpact.cli as cli
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.fem.errors import ConvergenceError
    diverges = DynamicSettings(solver="newton", max_newton=1, contact_size=4e-5, steps_per_contact=40)
    monkeypatch.setattr(cli, "fem_settings", lambda *a: [diverges])
    args = ["fem-check", "--preset", "table-a2:0.6", "--out", str(tmp_path)]
    assert cli.main(args) == 1
    last = capsys.readouterr().err.splitlines()[-1]
    assert last.startswith("coatimpact: error: FEM did not converge: impact step 1 (t = ") and "diverged" in last
    assert [f.name.endswith(".partial.h5") for f in tmp_path.glob("case_*.h5")] == [True]
    with pytest.raises(ConvergenceError, match="diverged") as err:
        cli.main([*args, "--debug"])
    assert any(frame.name == "solve_impact" for frame in traceback.extract_tb(err.value.__traceback__))

"""Sweeps on MPI (mpi4py.futures): the same results as the local pool, resume across backends, failed cases.

Every sweep runs in a subprocess on a copy of the packages made once for this module (as in
test_sweep_interrupt), so the solver-source hash, and with it every case key, is the same in all the runs
compared here even if someone edits fem/ meanwhile. MPI runs are `mpiexec -n 3 python -m mpi4py.futures
sweep_mpi_script.py ...` with the venv's mpiexec (MPICH hydra from the mpi4py wheel; no flags needed on one
machine: hydra starts local ranks with its fork launcher, runs 3 ranks on 2 cores and binds nothing). Rank 0
runs the sweep and writes the store; ranks 1 and 2 solve.

Seven points: four cheap static cases, and three that fail in the worker in different ways: a mesh refused at
set-up (ValueError), a static solve that cannot reach its tolerance (ConvergenceError), and an impact that
diverges at its first step (ConvergenceError, leaving a partial history, which under MPI the root writes).

Four runs, in two folders, so that every good case is computed once locally and once on MPI:
  A: local (cases 1, 2 and two bad points), then MPI with workers=1 (all points: cases 3, 4 computed);
  B: MPI (cases 1, 2 and the three bad points), then local (all points: cases 3, 4 computed).
"""
import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from coatimpact.runs import mpi_sweep, sweep
from coatimpact.runs.mpi_sweep import RemoteCaseError
from coatimpact.runs.processes import without_launcher_env
from coatimpact.runs.provenance import REPO
from coatimpact.runs.store import read_record
from coatimpact.runs.sweep import SweepError, load_point, pool_size, resolve_backend

pytestmark = pytest.mark.fem

MPIEXEC = Path(sys.executable).parent / "mpiexec"
RANKS = 3
SCRIPT = textwrap.dedent('''
    import json, sys
    from coatimpact.analytic.table_a2 import table_a2_case
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.fem.static import StaticSettings
    from coatimpact.runs.sweep import SweepPoint, run_sweep

    FAST = StaticSettings(contact_size=2e-5, load_steps=2, max_depth_ratio=0.2)
    #: refused at mesh set-up for R/2h1 = 2: contact_size > a_max / 4 (ValueError)
    TOO_COARSE = StaticSettings(contact_size=1e-4, load_steps=2, max_depth_ratio=0.2)
    #: a residual tolerance below round-off, one bisection: the solver raises ConvergenceError
    UNREACHABLE = StaticSettings(contact_size=2e-5, load_steps=1, max_depth_ratio=0.1, schur_rtol=1e-16,
                                 residual_atol_factor=0.0, max_newton=8, max_bisections=1)
    #: one Newton update per step: the impact diverges at step 1 and leaves its partial history
    DIVERGES = DynamicSettings(solver="newton", max_newton=1, contact_size=4e-5, steps_per_contact=40)

    POINTS = [SweepPoint(static_case(6, 2), FAST, "E2/E1=6 R/2h1=2"),
              SweepPoint(static_case(18, 4), FAST, "E2/E1=18 R/2h1=4"),
              SweepPoint(static_case(18, 2), TOO_COARSE, "too coarse"),
              SweepPoint(static_case(30, 4), FAST, "E2/E1=30 R/2h1=4"),
              SweepPoint(static_case(18, 4), UNREACHABLE, "unreachable tolerance"),
              SweepPoint(table_a2_case(0.6), DIVERGES, "impact diverges"),
              SweepPoint(static_case(60, 3), FAST, "E2/E1=60 R/2h1=3")]

    def main():
        folder, which, workers = sys.argv[1], sys.argv[2], sys.argv[3]
        points = POINTS if which == "all" else [POINTS[int(i)] for i in which.split(",")]
        out = run_sweep(points, folder, workers=int(workers) if workers != "-" else None,
                        log=lambda line: print(line, flush=True))
        print("OUTCOME " + json.dumps({"backend": out.backend, "status": out.status, "reused": out.reused,
                                       "computed": out.computed, "failures": out.failures}), flush=True)

    if __name__ == "__main__":
        main()
''')
GOOD = ["E2/E1=6 R/2h1=2", "E2/E1=18 R/2h1=4", "E2/E1=30 R/2h1=4", "E2/E1=60 R/2h1=3"]
BAD = {"too coarse": "ValueError: mesh too coarse for the contact",
       "unreachable tolerance": "ConvergenceError: static indentation did not converge",
       "impact diverges": "ConvergenceError: impact step 1 "}
ALL = ["E2/E1=6 R/2h1=2", "E2/E1=18 R/2h1=4", "too coarse", "E2/E1=30 R/2h1=4", "unreachable tolerance",
       "impact diverges", "E2/E1=60 R/2h1=3"]


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    root = tmp_path_factory.mktemp("tree")
    for pkg in ("analytic", "meshing", "fem", "calibration", "verification"):
        shutil.copytree(REPO / pkg, root / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    (root / "sweep_mpi_script.py").write_text(SCRIPT)
    return root


def sweep_run(tree, folder: Path, log: Path, backend: str, which: str = "all", workers: str = "-",
              env: dict | None = None) -> dict:
    """Run the sweep script locally (`python script`) or on MPI (`mpiexec -n 3 python -m mpi4py.futures
    script`); it must succeed. Returns its OUTCOME."""
    script = ["sweep_mpi_script.py", str(folder), which, workers]
    cmd = ([str(MPIEXEC), "-n", str(RANKS), sys.executable, "-m", "mpi4py.futures"] if backend == "mpi"
           else [sys.executable]) + script
    full_env = {k: v for k, v in os.environ.items() if k != "COATIMPACT_SWEEP_BACKEND"}   # auto unless set here
    full_env.update(OMP_NUM_THREADS="1", PYTHONDONTWRITEBYTECODE="1", **(env or {}))
    with log.open("w") as fh:
        proc = subprocess.Popen(cmd, cwd=tree, env=full_env, stdout=fh, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            rc = proc.wait(timeout=150)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGTERM)             # mpiexec forwards it to the ranks
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)      # the session started above, nothing else
                proc.wait()
            pytest.fail(f"{' '.join(cmd)} did not finish in 150 s:\n{log.read_text()}")
    text = log.read_text()
    assert rc == 0, text
    lines = [ln for ln in text.splitlines() if ln.startswith("OUTCOME ")]
    assert len(lines) == 1, text
    return json.loads(lines[0][len("OUTCOME "):])


def case_files(folder: Path) -> dict[str, dict]:
    """label -> stored result of every complete case file."""
    out = {}
    for f in sorted(folder.glob("case_*.h5")):
        if not f.name.endswith(".partial.h5"):
            rec = load_point(f)
            assert rec is not None, f"{f} does not verify"
            out[rec["label"]] = rec | {"file": f.name}
    return out


def partial_files(folder: Path) -> dict[str, dict]:
    out = {}
    for f in folder.glob("case_*.partial.h5"):
        rec, why = read_record(f, allow_incomplete=True)
        assert rec is not None and not rec["complete"], why
        out[rec["label"]] = rec | {"file": f.name}
    return out


def computed_in_log(log: Path) -> list[str]:
    """Labels the log reports as computed ("[sweep x] k/n <label>: gamma = ..."), repeats kept."""
    return [ln.split("] ", 1)[1].split(" ", 1)[1].split(": gamma = ")[0] for ln in log.read_text().splitlines()
            if ln.startswith("[sweep ") and ": gamma = " in ln]


def check_failures(out: dict, labels: list[str]) -> None:
    """The bad points among `labels` (the run's points, in order) failed, in point order, each with its own
    reason; the good ones were reused or computed."""
    assert [label for label, _ in out["failures"]] == [lb for lb in labels if lb in BAD]
    for label, reason in out["failures"]:
        assert reason.startswith(BAD[label]) and "\n" not in reason, (label, reason)
    assert len(out["status"]) == len(labels)
    assert [st == "failed" for st in out["status"]] == [lb in BAD for lb in labels], out["status"]


def assert_same(stored: dict, reference: dict) -> None:
    """Same case files (keys) and the same results to 1e-12."""
    assert sorted(stored) == sorted(reference) == sorted(GOOD)
    for label, ref in reference.items():
        got = stored[label]
        assert got["file"] == ref["file"] and got["key"] == ref["key"]
        assert got["gamma_final"] == pytest.approx(ref["gamma_final"], rel=1e-12, abs=0)
        for k in ("depth", "force_contact", "force_reaction", "contact_radius", "gamma", "newton_iterations"):
            np.testing.assert_allclose(got[k], ref[k], rtol=1e-12, atol=0, err_msg=f"{label}: {k}")


@pytest.fixture(scope="module")
def runs(tree, tmp_path_factory):
    """The four runs (module docstring): outcomes, logs, folders, and the partial history run A1 stored."""
    tmp = tmp_path_factory.mktemp("runs")
    a, b = tmp / "local_then_mpi", tmp / "mpi_then_local"
    out = {"a": a, "b": b, "log": {k: tmp / f"{k}.txt" for k in ("a1", "a2", "b1", "b2")}}
    # started locally (backend chosen by the variable), finished on MPI with one case in flight at a time
    out["a1"] = sweep_run(tree, a, out["log"]["a1"], "local", which="0,1,2,5", env={"COATIMPACT_SWEEP_BACKEND": "local"})
    out["a1 partial"] = partial_files(a)
    out["a2"] = sweep_run(tree, a, out["log"]["a2"], "mpi", workers="1", env={"COATIMPACT_SWEEP_BACKEND": "mpi"})
    # started on MPI (auto-detected), finished locally (auto)
    out["b1"] = sweep_run(tree, b, out["log"]["b1"], "mpi", which="0,1,2,4,5")
    out["b1 partial"] = partial_files(b)
    out["b2"] = sweep_run(tree, b, out["log"]["b2"], "local")
    return out


def test_mpi_and_local_runs_store_the_same_results(runs):
    a, b = case_files(runs["a"]), case_files(runs["b"])
    assert_same(a, b)                                              # same files (keys) and results to 1e-12
    backend = {lb: (a[lb]["sweep_backend"], b[lb]["sweep_backend"]) for lb in GOOD}
    assert backend == {**dict.fromkeys(GOOD[:2], ("local", "mpi")), **dict.fromkeys(GOOD[2:], ("mpi", "local"))}
    # run B1 had two cases in flight: both worker ranks solved one
    assert {b[lb]["worker"].split(" on ")[0] for lb in GOOD[:2]} == {"rank 1", "rank 2"}
    assert all(a[lb]["worker"].startswith(("rank 1 on ", "rank 2 on ")) for lb in GOOD[2:])
    assert "worker" not in a[GOOD[0]] and "worker" not in b[GOOD[2]]
    assert "7 cases, 2 already done, 5 to run (on MPI: 1 of 2 worker ranks)" in runs["log"]["a2"].read_text()
    assert "5 cases, 0 already done, 5 to run (on MPI: 2 of 2 worker ranks)" in runs["log"]["b1"].read_text()
    for folder in (runs["a"], runs["b"]):
        assert list(folder.glob("*.tmp")) == []


def test_resume_across_backends_loses_and_repeats_nothing(runs):
    for first, second, backends in (("a1", "a2", ("local", "mpi")), ("b1", "b2", ("mpi", "local"))):
        o1, o2 = runs[first], runs[second]
        assert (o1["backend"], o2["backend"]) == backends
        assert o1["computed"] == GOOD[:2] and not o1["reused"]
        assert o2["reused"] == GOOD[:2] and o2["computed"] == GOOD[2:]   # 0 lost
        logged = computed_in_log(runs["log"][first]) + computed_in_log(runs["log"][second])
        assert sorted(logged) == sorted(GOOD)                            # each case computed once: 0 twice
    assert sorted(case_files(runs["a"])) == sorted(case_files(runs["b"])) == sorted(GOOD)


def test_a_failed_case_is_listed_with_its_reason_and_does_not_stop_the_others(runs):
    check_failures(runs["a1"], [ALL[i] for i in (0, 1, 2, 5)])
    check_failures(runs["b1"], [ALL[i] for i in (0, 1, 2, 4, 5)])
    check_failures(runs["a2"], ALL)
    check_failures(runs["b2"], ALL)
    assert [label for label, _ in runs["b2"]["failures"]] == ["too coarse", "unreachable tolerance", "impact diverges"]
    assert [r for lb, r in runs["a2"]["failures"]] == [r for lb, r in runs["b2"]["failures"]]   # same reasons
    # the diverged impact's partial history: written by the local worker in A1, sent back by its rank and
    # written by the root in B1; the same record
    local, mpi = runs["a1 partial"], runs["b1 partial"]
    assert sorted(local) == sorted(mpi) == ["impact diverges"]
    got, ref = mpi["impact diverges"], local["impact diverges"]
    assert got["file"] == ref["file"]
    arrays = sorted(k for k, v in ref.items() if isinstance(v, np.ndarray) and v.dtype.kind in "fiu")
    assert "t" in arrays and arrays == sorted(k for k, v in got.items() if isinstance(v, np.ndarray)
                                              and v.dtype.kind in "fiu")
    for k in arrays:
        np.testing.assert_allclose(got[k], ref[k], rtol=1e-12, atol=0, err_msg=k)


def test_mpi_ranks_without_mpi4py_futures_are_refused(tree, tmp_path):
    """`mpiexec -n 2 python script` (no -m mpi4py.futures) would run the whole sweep twice: SweepError."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "COATIMPACT_SWEEP_BACKEND": "auto"}
    r = subprocess.run([str(MPIEXEC), "-n", "2", sys.executable, "sweep_mpi_script.py", str(tmp_path / "runs"), "0",
                        "-"], cwd=tree, env=env, capture_output=True, text=True, timeout=120)
    text = r.stdout + r.stderr
    assert r.returncode != 0
    assert text.count("SweepError: this process is one of 2 MPI processes started without mpi4py.futures") == 2, text
    assert not list((tmp_path / "runs").glob("case_*"))


# --- the pieces, without MPI ------------------------------------------------------------------------------

def test_backend_choice(monkeypatch):
    monkeypatch.delenv(sweep.BACKEND_ENV, raising=False)
    assert resolve_backend() == "local" == resolve_backend("auto") == resolve_backend("local")
    monkeypatch.setenv(sweep.BACKEND_ENV, " Local ")
    assert resolve_backend() == "local"
    monkeypatch.setenv(sweep.BACKEND_ENV, "mpi")
    with pytest.raises(SweepError, match=r"backend mpi \(\$COATIMPACT_SWEEP_BACKEND\) needs mpi4py.futures worker"):
        resolve_backend()
    assert resolve_backend("local") == "local"                     # the argument wins over the variable
    with pytest.raises(SweepError, match=r"backend mpi \(backend\) needs"):
        resolve_backend("mpi")
    monkeypatch.setenv(sweep.BACKEND_ENV, "dask")
    with pytest.raises(ValueError, match="unknown sweep backend 'dask'"):
        resolve_backend()
    assert pool_size("local", None, 5)[0] == sweep.LOCAL_WORKERS and pool_size("local", 8, 3)[0] == 3
    assert pool_size("local", 1, 3) == (1, "in a local pool of 1 worker")


def partial_impact(t, settings=None):
    """A diverged impact's partial history (coatimpact.fem.results.ImpactRun, complete = False), made up."""
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.results import ImpactRun
    return ImpactRun(static_case(18, 4), settings or {}, {}, {"t": np.asarray(t, float)}, None, {}, complete=False)


def fake_indentation(i: int):
    """What a worker returns for a static point (coatimpact.fem.results.IndentationResult), made up: gamma 1 + i."""
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.results import IndentationResult
    depth = np.arange(3.0) * i
    return IndentationResult(static_case(18, 4), {"i": i}, {}, depth, depth, depth, depth, np.full(3, 1.0 + i),
                             np.ones(3, dtype=int), {}, {"total": 0.05}, 10)


def test_a_remote_failure_pickles_with_its_reason_and_partial_history():
    exc = RemoteCaseError("ConvergenceError: impact step 3 diverged", partial_impact(np.arange(3.0)), "rank 2 on node7")
    back = pickle.loads(pickle.dumps(exc))
    assert str(back) == back.reason == "ConvergenceError: impact step 3 diverged" and back.where == "rank 2 on node7"
    np.testing.assert_array_equal(back.partial.history["t"], [0.0, 1.0, 2.0])
    assert back.partial.complete is False
    assert sweep.one_line(back) == "RemoteCaseError: ConvergenceError: impact step 3 diverged"   # not used as such


def test_local_pool_workers_start_without_the_launchers_variables(monkeypatch):
    monkeypatch.setenv("PMI_FD", "9")
    monkeypatch.setenv("PMI_RANK", "0")
    monkeypatch.setenv("HYDI_CONTROL_FD", "7")
    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    with without_launcher_env():
        assert not any(k.startswith(("PMI_", "HYDI_")) for k in os.environ) and os.environ["OMP_NUM_THREADS"] == "1"
    assert os.environ["PMI_FD"] == "9" and os.environ["HYDI_CONTROL_FD"] == "7"


def test_the_mpi_loop_keeps_at_most_workers_cases_in_flight_and_the_root_writes_everything(tmp_path, monkeypatch):
    """mpi_sweep.run_mpi with a thread pool standing in for MPIPoolExecutor (2 "ranks"): `workers` caps the cases in
    flight, results and a failed case's partial history are written by the caller's process, a failure does not
    stop the rest."""
    import threading
    import time
    from concurrent.futures import ThreadPoolExecutor
    from dataclasses import asdict, dataclass

    import mpi4py.futures

    from coatimpact.calibration.cases import static_case
    from coatimpact.runs.sweep import SweepPoint, case_file, load_partial, run_sweep

    from coatimpact.meshing.coated_plate import MeshSettings
    from coatimpact.meshing.discretisation import StaticDiscretisation
    GRID = StaticDiscretisation(MeshSettings(contact_size=2e-5, contact_radius=1e-4, far_size=1e-4), 6e-3)

    @dataclass(frozen=True)
    class Settings:
        i: int

        def as_dict(self):
            return asdict(self)

    state = {"now": 0, "max": 0, "threads": set()}
    lock = threading.Lock()

    def fake_solve(point, code):
        with lock:
            state["now"] += 1
            state["max"] = max(state["max"], state["now"])
            state["threads"].add(threading.get_ident())
        time.sleep(0.05)
        with lock:
            state["now"] -= 1
        if point.settings.i == 2:
            raise RemoteCaseError("ConvergenceError: impact step 1 diverged", partial_impact([0.0, 1e-7]), "rank 2 on x")
        return fake_indentation(point.settings.i)

    class FakePool(ThreadPoolExecutor):
        def __init__(self, **kw):
            super().__init__(max_workers=2)

    monkeypatch.setattr(mpi4py.futures, "MPIPoolExecutor", FakePool)
    monkeypatch.setattr(sweep, "solve_point_mpi", fake_solve)
    monkeypatch.setattr(mpi_sweep, "under_mpi4py_futures", lambda: True)
    monkeypatch.setattr(mpi_sweep, "mpi_world_size", lambda: 3)
    monkeypatch.setattr(mpi_sweep, "use_petsc_comm_self", lambda: False)
    points = [SweepPoint(static_case(18, 4), Settings(i), f"p{i}", GRID) for i in range(5)]
    for workers, expect in ((1, 1), (None, 2), (8, 2)):
        state.update(now=0, max=0, threads=set())
        logs = []
        out = run_sweep(points, tmp_path / f"w{workers}", workers=workers, log=logs.append, backend="auto")
        assert out.backend == "mpi" and state["max"] == expect, (workers, state)
        assert out.computed == ["p0", "p1", "p3", "p4"] and out.failures == [("p2", "ConvergenceError: impact step 1 "
                                                                                    "diverged")]
        assert out[4]["gamma_final"] == 5.0 and out[4]["sweep_backend"] == "mpi"
        assert case_file(tmp_path / f"w{workers}", points[4]).exists()
        np.testing.assert_array_equal(load_partial(tmp_path / f"w{workers}", points[2])["t"], [0.0, 1e-7])
        assert f"to run (on MPI: {expect} of 2 worker ranks{'; 8 asked for' if workers == 8 else ''})" in logs[0]


def test_a_rank_with_other_solver_sources_refuses_its_case():
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.runs.sweep import SweepPoint, solve_point_mpi
    with pytest.raises(RemoteCaseError) as err:
        solve_point_mpi(SweepPoint(static_case(18, 4), StaticSettings(), "a"), "0" * 64)
    assert err.value.reason.startswith("SweepError: rank 0 on ") and "other solver sources than the sweep's root" \
        in err.value.reason and err.value.partial is None

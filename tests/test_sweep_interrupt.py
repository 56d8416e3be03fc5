"""Interrupted sweeps: workers never outlive the parent, a stop leaves no half-written file, a rerun resumes.

The sweeps run in subprocesses (`python sweep_script.py <folder>`) on a copy of the packages made once for this
module, so that the solver-source hash, and with it every case key, stays the same across the runs compared here
even if someone edits fem/ meanwhile. Six cheap static cases, two workers; every case's result is deterministic,
so an interrupted-then-resumed sweep must store exactly what an uninterrupted one stores.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from coatimpact.runs.provenance import REPO
from coatimpact.runs.sweep import SweepBusy, SweepPoint, _folder_lock, load_point, run_sweep

pytestmark = pytest.mark.fem

N_CASES = 6
SCRIPT = textwrap.dedent('''
    import json, sys
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.runs.sweep import SweepPoint, run_sweep

    def main():
        s = StaticSettings(contact_size=2e-5, load_steps=2, max_depth_ratio=0.2)
        points = [SweepPoint(static_case(m, r), s, f"E2/E1={m} R/2h1={r}")
                  for m, r in ((6, 2), (18, 4), (30, 4), (60, 3), (18, 6), (100, 2))]
        out = run_sweep(points, sys.argv[1], workers=2, log=lambda line: print(line, flush=True))
        print("OUTCOME " + json.dumps({"reused": out.reused, "computed": out.computed, "failures": out.failures}),
              flush=True)

    if __name__ == "__main__":
        main()
''')


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    root = tmp_path_factory.mktemp("tree")
    for pkg in ("analytic", "meshing", "fem", "calibration", "verification"):
        shutil.copytree(REPO / pkg, root / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    (root / "sweep_script.py").write_text(SCRIPT)
    return root


def start(tree, folder: Path, log: Path) -> subprocess.Popen:
    """The sweep in its own session (process group), as a driver started from a shell."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONDONTWRITEBYTECODE": "1"}
    return subprocess.Popen([sys.executable, str(tree / "sweep_script.py"), str(folder)], cwd=tree, env=env,
                            stdout=log.open("w"), stderr=subprocess.STDOUT, start_new_session=True)


#: A guard against a hang (six cases take seconds; a cold JIT cache on a loaded machine, a minute or two; longer than JIT_TIMEOUT, so that a stuck compilation reports itself).
HANG_GUARD = 900


def run_to_completion(tree, folder: Path, log: Path) -> dict:
    proc = start(tree, folder, log)
    try:
        rc = proc.wait(timeout=HANG_GUARD)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)       # the sweep's own session: it and its workers
        proc.wait()
        pytest.fail(f"the sweep did not finish in {HANG_GUARD} s:\n{log.read_text()}")
    assert rc == 0, log.read_text()
    lines = [ln for ln in log.read_text().splitlines() if ln.startswith("OUTCOME ")]
    assert len(lines) == 1, log.read_text()
    return json.loads(lines[0][len("OUTCOME "):])


def case_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.glob("case_*.h5") if not p.name.endswith(".partial.h5"))


def wait_for_first_case(proc, folder: Path, log: Path, timeout=60.0) -> None:
    t0 = time.monotonic()
    while not case_files(folder):
        assert proc.poll() is None, "the sweep ended before writing a case:\n" + log.read_text()
        assert time.monotonic() - t0 < timeout, "no case file after 60 s:\n" + log.read_text()
        time.sleep(0.02)


def proc_stat(pid: int):
    """(ppid, start time, state) of a live process, or None."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2:].split()   # after "pid (comm) "
    return int(fields[1]), int(fields[19]), fields[0]


def descendants(pid: int) -> dict[int, tuple[int, str]]:
    """pid -> (start time, command line) of every live descendant of `pid` (scan of /proc/*/stat)."""
    table = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit() and (st := proc_stat(int(d.name))) is not None:
            table[int(d.name)] = st
    out, frontier = {}, [pid]
    while frontier:
        parent = frontier.pop()
        for child, (ppid, start_time, _) in table.items():
            if ppid == parent and child not in out:
                try:
                    cmd = Path(f"/proc/{child}/cmdline").read_bytes().replace(b"\0", b" ").decode()
                except OSError:
                    cmd = ""
                out[child] = (start_time, cmd)
                frontier.append(child)
    return out


def still_running(recorded: dict[int, tuple[int, str]]) -> list[str]:
    """The recorded processes that still run (same pid and start time, not a zombie)."""
    alive = []
    for pid, (start_time, cmd) in recorded.items():
        st = proc_stat(pid)
        if st is not None and st[1] == start_time and st[2] not in ("Z", "X"):
            alive.append(f"{pid}: {cmd[:120]}")
    return alive


def labels(files) -> set[str]:
    return {load_point(f)["label"] for f in files}


@pytest.fixture(scope="module")
def reference(tree, tmp_path_factory):
    """An uninterrupted sweep into its own folder: {file name: stored result}."""
    folder = tmp_path_factory.mktemp("reference")
    out = run_to_completion(tree, folder / "runs", folder / "log.txt")
    assert len(out["computed"]) == N_CASES and not out["reused"] and not out["failures"], \
        f"{out}\n{(folder / 'log.txt').read_text()[-3000:]}"
    return {f.name: load_point(f) for f in case_files(folder / "runs")}


def assert_same_results(folder: Path, reference: dict) -> None:
    stored = {f.name: load_point(f) for f in case_files(folder)}
    assert sorted(stored) == sorted(reference) and len(stored) == N_CASES
    for name, ref in reference.items():
        got = stored[name]
        assert got["label"] == ref["label"]
        assert got["gamma_final"] == pytest.approx(ref["gamma_final"], rel=1e-12, abs=0)
        for k in ("depth", "force_contact", "force_reaction", "contact_radius", "gamma", "newton_iterations"):
            np.testing.assert_allclose(got[k], ref[k], rtol=1e-12, atol=0, err_msg=f"{ref['label']}: {k}")


def assert_resumes(tree, folder: Path, log: Path, stored_before: set[str], computed_before: set[str],
                   reference: dict) -> None:
    """The rerun loads every stored case (0 lost) and runs only the others (0 computed twice)."""
    out = run_to_completion(tree, folder, log)
    assert not out["failures"]
    assert set(out["reused"]) == stored_before
    assert len(out["reused"]) + len(out["computed"]) == N_CASES
    assert not set(out["computed"]) & computed_before          # nothing computed in both runs
    assert not set(out["computed"]) & stored_before
    assert_same_results(folder, reference)


def computed_in_log(log: Path) -> set[str]:
    """Labels of the cases the log reports as computed ("[sweep x] k/n <label>: gamma = ...")."""
    out = set()
    for line in log.read_text().splitlines():
        if line.startswith("[sweep ") and ": gamma = " in line:
            out.add(line.split("] ", 1)[1].split(" ", 1)[1].split(": gamma = ")[0])
    return out


def test_sigkill_leaves_no_worker_and_the_rerun_resumes(tree, reference, tmp_path):
    folder, log = tmp_path / "runs", tmp_path / "first.txt"
    proc = start(tree, folder, log)
    wait_for_first_case(proc, folder, log)
    children = descendants(proc.pid)
    workers = [c for _, c in children.values() if "spawn_main" in c]
    assert len(workers) == 2, f"expected the 2 pool workers among the children: {children}"
    proc.kill()
    proc.wait(timeout=10)
    stored = labels(case_files(folder))
    assert 1 <= len(stored) < N_CASES, "the kill should land mid-sweep"
    time.sleep(5)
    assert still_running(children) == [], "processes of the killed sweep still run"
    logged = computed_in_log(log)
    assert logged <= stored                      # what the log reports as done is stored
    assert_resumes(tree, folder, tmp_path / "second.txt", stored, logged, reference)


def test_sigterm_stops_cleanly_with_143_and_the_rerun_resumes(tree, reference, tmp_path):
    folder, log = tmp_path / "runs", tmp_path / "first.txt"
    proc = start(tree, folder, log)
    wait_for_first_case(proc, folder, log)
    children = descendants(proc.pid)
    assert sum("spawn_main" in c for _, c in children.values()) == 2, children
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=20) == 143, log.read_text()
    text = log.read_text()
    stop = [ln for ln in text.splitlines() if "interrupted by SIGTERM" in ln]
    assert len(stop) == 1 and "rerun the same command to resume" in stop[0], text
    stored = labels(case_files(folder))
    assert f"{len(stored)}/{N_CASES} cases stored" in stop[0]
    assert "Traceback" not in text, text
    time.sleep(1)   # the resource tracker exits by itself once its pipe closes
    assert still_running(children) == [], "processes of the stopped sweep still run"
    assert list(folder.glob("*.tmp")) == []
    assert_resumes(tree, folder, tmp_path / "second.txt", stored, computed_in_log(log), reference)


def test_sigint_raises_keyboardinterrupt_and_kills_the_workers(tree, tmp_path):
    folder, log = tmp_path / "runs", tmp_path / "first.txt"
    proc = start(tree, folder, log)
    wait_for_first_case(proc, folder, log)
    children = descendants(proc.pid)
    assert sum("spawn_main" in c for _, c in children.values()) == 2, children
    os.killpg(proc.pid, signal.SIGINT)      # Ctrl-C: the parent and its workers get SIGINT
    # an uncaught KeyboardInterrupt ends Python as killed by SIGINT: shell status 130
    assert proc.wait(timeout=20) == -signal.SIGINT, log.read_text()
    text = log.read_text()
    sweep_lines = [ln for ln in text.splitlines() if ln.startswith("[sweep ")]
    assert sum("interrupted by SIGINT" in ln for ln in sweep_lines) == 1, text
    assert not any("FAILED" in ln for ln in sweep_lines), text
    assert "KeyboardInterrupt: [sweep runs] interrupted by SIGINT" in text
    time.sleep(1)
    assert still_running(children) == []
    assert list(folder.glob("*.tmp")) == []


# --- the pieces, without FEM -----------------------------------------------------------------------------

def python(code: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=REPO, capture_output=True, text=True,
                          timeout=60, env={**os.environ, "OMP_NUM_THREADS": "1"}, **kw)


def test_parent_death_signal_is_set_on_linux():
    if not sys.platform.startswith("linux"):
        pytest.fail("these checks are written for Linux (/proc, prctl)")
    r = python('''
        import ctypes, signal
        from coatimpact.runs.processes import set_parent_death_signal
        assert set_parent_death_signal(signal.SIGKILL)
        sig = ctypes.c_int(0)
        ctypes.CDLL(None).prctl(2, ctypes.byref(sig), 0, 0, 0)    # PR_GET_PDEATHSIG
        print(sig.value)
    ''')
    assert r.returncode == 0, r.stderr
    assert int(r.stdout) == signal.SIGKILL


def test_watchdog_ends_a_worker_whose_parent_died(tmp_path):
    """The fallback without PR_SET_PDEATHSIG: a grandchild watching its parent exits once that parent is gone."""
    ready = tmp_path / "ready"
    r = python(f'''
        import os, subprocess, sys, time
        child = subprocess.Popen([sys.executable, "-c",
            "import os, pathlib, time\\n"
            "from coatimpact.runs.processes import watch_parent\\n"
            "watch_parent(os.getppid(), interval=0.1)\\n"
            "pathlib.Path({str(ready)!r}).write_text('x')\\n"
            "time.sleep(60)\\n"])
        while not os.path.exists({str(ready)!r}):
            time.sleep(0.02)
        print(child.pid, flush=True)
        os._exit(0)      # the parent goes away without waiting for its child
    ''')
    assert r.returncode == 0, r.stderr
    pid = int(r.stdout)
    st = proc_stat(pid)
    orphan = {pid: (st[1], "")} if st else {}
    t0 = time.monotonic()
    while still_running(orphan) and time.monotonic() - t0 < 5:
        time.sleep(0.05)
    assert still_running(orphan) == [], "the orphan still runs (it would sleep for 60 s)"


def test_worker_exits_if_its_parent_is_already_gone():
    r = python('''
        import time
        from coatimpact.runs.processes import worker_init
        worker_init(-1)          # not our parent's pid: as if the parent died before the initializer ran
        time.sleep(30)
    ''')
    assert r.returncode == 1


def test_one_sweep_per_folder(tmp_path):
    from dataclasses import asdict, dataclass

    from coatimpact.calibration.cases import static_case

    from coatimpact.meshing.coated_plate import MeshSettings
    from coatimpact.meshing.discretisation import StaticDiscretisation
    GRID = StaticDiscretisation(MeshSettings(contact_size=2e-5, contact_radius=1e-4, far_size=1e-4), 6e-3)

    @dataclass(frozen=True)
    class Settings:
        x: int = 1

        def as_dict(self):
            return asdict(self)

    with _folder_lock(tmp_path):
        with pytest.raises(SweepBusy, match="another sweep is running"):
            run_sweep([SweepPoint(static_case(18, 4), Settings(), "a", GRID)], tmp_path, log=lambda line: None)

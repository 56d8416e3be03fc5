"""Timing helpers of the bench scripts: one run of the current code, and the same run of the reference
(unaccelerated) solver code (`BASELINE_COMMIT`, extracted from git into a temporary folder and run in a subprocess on
the same machine, right after), so each table row carries its speed-up measured in the same conditions.

Times are wall clock and CPU (process) time; on a shared machine the CPU time is the steadier of the two.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

from coatimpact.runs.processes import set_parent_death_signal  # a child dies with this process (SIGKILL)

REPO = Path(__file__).resolve().parents[1]
#: The reference (unaccelerated) solver code: fem/ and meshing/ of this commit (before the condensed contact
#: solvers) are the baseline.
BASELINE_COMMIT = "7b30145"

_TREES: dict = {}


def baseline_tree(commit: str = BASELINE_COMMIT) -> Path | None:
    """A folder with fem/ and meshing/ of `commit` (None if git or the commit is not available)."""
    if commit in _TREES:
        return _TREES[commit]
    out = Path(tempfile.mkdtemp(prefix=f"coatimpact-{commit}-"))
    try:
        repo = os.environ.get("COATIMPACT_BASELINE_REPO", str(REPO))   # a clone with the commit
        blob = subprocess.run(["git", "-C", repo, "archive", commit, "fem", "meshing"], check=True,
                              capture_output=True).stdout
        with tarfile.open(fileobj=__import__("io").BytesIO(blob)) as tar:
            tar.extractall(out, filter="data")
    except (OSError, subprocess.CalledProcessError, tarfile.TarError):
        out = None
    _TREES[commit] = out
    return out


def timed(fn):
    """(result, wall [s], cpu [s]) of fn()."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def make_case(spec):
    """The CoatedPlateCase of a spec: ("static", E2/E1, R/2h1) (calibration.cases.static_case), ("table_a2", lambda),
    ("table_a1", h2 [m], V0 [m/s])."""
    kind, *args = spec
    if kind == "static":
        from coatimpact.calibration.cases import static_case
        return static_case(*args)
    if kind == "table_a2":
        from coatimpact.analytic.table_a2 import table_a2_case
        return table_a2_case(*args)
    from coatimpact.analytic.case import table_a1_case
    return table_a1_case(*args)


def run(kind: str, case_spec, settings: dict, package: str = "coatimpact.") -> dict:
    """One run: {value (gamma_final or restitution), dofs, wall, cpu, result}. `package`: "coatimpact." for the
    current code, "" for the baseline tree (its fem/ and meshing/ are top-level packages, with this checkout's
    analytic/ beside them)."""
    import importlib

    import dolfinx_solver  # noqa: F401
    dynamic = importlib.import_module(f"{package}fem.dynamic")     # imports are not timed
    static = importlib.import_module(f"{package}fem.static")
    DynamicSettings, solve_impact = dynamic.DynamicSettings, dynamic.solve_impact
    StaticSettings, solve_indentation = static.StaticSettings, static.solve_indentation
    case = make_case(case_spec)
    if package != "coatimpact.":   # the baseline's own case class
        case = importlib.import_module(f"{package}analytic.case").CoatedPlateCase(**case.as_dict())
    s = (StaticSettings if kind == "static" else DynamicSettings)(**settings)
    # the current solvers are handed their sizes (meshing.sizing, not timed); the baseline's sized themselves
    grid = (importlib.import_module(f"{package}meshing.sizing").discretisation(case, s),) if package == "coatimpact." else ()
    t0, c0 = time.perf_counter(), time.process_time()
    if kind == "static":
        r = solve_indentation(case, s, *grid)
        out = dict(value=float(r.gamma_final), dofs=int(r.dofs))
    else:
        r = solve_impact(case, s, *grid)
        out = dict(value=float(r.scalars["restitution"]), dofs=int(r.info["dofs"]))
    out.update(wall=time.perf_counter() - t0, cpu=time.process_time() - c0)
    return dict(out, result=r)


_SNIPPET = r"""
import json, sys
sys.path.append(sys.argv[2])
from timing import run
out = run(*json.loads(sys.argv[1]), package="")
out.pop("result")
print("BENCH " + json.dumps(out))
"""


def run_baseline(kind: str, case_spec, settings: dict, commit: str = BASELINE_COMMIT) -> dict | None:
    """`run` with the baseline code, in a subprocess: {value, dofs, wall, cpu} (None if unavailable or refused)."""
    tree = baseline_tree(commit)
    if tree is None:
        return None
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=os.pathsep.join([str(tree), str(REPO)]))
    spec = json.dumps([kind, list(case_spec), settings])
    done = subprocess.run([sys.executable, "-c", _SNIPPET, spec, str(Path(__file__).parent)], env=env,
                          capture_output=True, text=True, cwd=tree, preexec_fn=set_parent_death_signal)
    for line in done.stdout.splitlines():
        if line.startswith("BENCH "):
            return json.loads(line[6:])
    err = done.stderr.strip().splitlines()
    return dict(error=err[-1] if err else f"exit {done.returncode}")


def wants_baseline(argv=None) -> bool:
    """`--no-baseline` skips the baseline runs (they take as long as the unaccelerated solvers do)."""
    return "--no-baseline" not in (sys.argv[1:] if argv is None else argv)


def ratio(base: dict | None, wall: float, cpu: float) -> str:
    if base is None:
        return f"{'-':>9s}{'-':>9s}{'-':>8s}{'-':>8s}"
    if "error" in base:
        return f"{'refused':>9s}{'':>9s}{'':>8s}{'':>8s}"
    return f"{base['wall']:9.2f}{base['cpu']:9.2f}{base['wall'] / wall:8.2f}{base['cpu'] / cpu:8.2f}"


RATIO_HEADER = f"{'base s':>9s}{'base cpu':>9s}{'x wall':>8s}{'x cpu':>8s}"

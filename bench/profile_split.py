"""Where the time of one run goes: assembly, factorisation, solves, mesh, Python (prints a table).

    python bench/profile_split.py [ROW ...] [--no-baseline]

ROW: a key of ROWS (default: DEFAULT_ROWS, all but the default-resolution neo-Hookean impact). Each run is
profiled (cProfile, CPU time) with the current code and,
unless --no-baseline, with the reference (unaccelerated) solver code (bench/timing.py) in a subprocess.
The categories are sums of the functions' own time: "assembly" (dolfinx assemblers), "factorisation" (MUMPS analysis and
numeric factorisation, the compliance and unit solves of the condensed solvers), "solves" (single
solves), "SNES" (PETSc's Newton loop of the static reference: its factorisations and solves), "mesh" (gmsh),
"Python" (everything else: numpy, the contact, the drivers).
"""
from __future__ import annotations

import cProfile
import json
import os
import pstats
import subprocess
import sys
import time
from pathlib import Path

from coatimpact.runs.processes import set_parent_death_signal  # a child dies with this process (SIGKILL)

sys.path.insert(0, str(Path(__file__).parent))
from timing import REPO, baseline_tree, run  # noqa: E402 (bench/ is a folder of scripts, not a package)

NH = dict(kinematics="neo-hookean", gap="sphere")
ROWS = {
    "static-nh": ("static", ("static", 18, 9), dict(contact_size=1e-5, **NH)),
    "static-hencky": ("static", ("static", 18, 9), dict(contact_size=1e-5, kinematics="hencky", gap="sphere")),
    "impact-small": ("dynamic", ("table_a2", 0.6), dict(contact_size=1e-5)),
    "impact-nh-quick": ("dynamic", ("table_a2", 0.6), dict(contact_size=2e-5, steps_per_contact=200, **NH)),
    "impact-nh-default": ("dynamic", ("table_a2", 0.6), dict(**NH)),      # slow (its baseline: minutes): by name only
}
DEFAULT_ROWS = ("static-nh", "static-hencky", "impact-small", "impact-nh-quick")
CATEGORIES = (   # (category, ((file, function or None), ...)), first match wins
    ("factorisation", (("fem/linalg.py", "refactor"), ("fem/linalg.py", "mumps_lu"), ("fem/linalg.py", "compliance"),
                       ("fem/linalg.py", "solve_unit"), ("fem/linalg.py", "__init__"))),
    ("solves", (("fem/linalg.py", "solve"), ("fem/dynamic.py", "solve"))),
    ("SNES", (("dolfinx/fem/petsc.py", "solve"),)),
    ("assembly", (("dolfinx/fem/assemble.py", None), ("dolfinx/fem/petsc.py", None), ("dolfinx/la/", None))),
    ("mesh", (("gmsh.py", None), ("dolfinx/mesh.py", None), ("dolfinx/io/", None))),
)


def category(filename: str, name: str) -> str:
    for cat, patterns in CATEGORIES:
        if any(f in filename and (fn is None or fn == name) for f, fn in patterns):
            return cat
    return "Python"


def split(kind, spec, settings, package: str = "coatimpact.") -> dict:
    """CPU split of one run (`package`: "coatimpact." current code, "" the baseline tree, as timing.run)."""
    import importlib

    import dolfinx_solver  # noqa: F401  (imports are not profiled)
    importlib.import_module(f"{package}fem.dynamic")
    importlib.import_module(f"{package}fem.static")
    prof = cProfile.Profile(time.process_time)
    prof.enable()
    out = run(kind, spec, settings, package)
    prof.disable()
    totals = {}
    for (filename, _, name), (_, _, tottime, _, _) in pstats.Stats(prof).stats.items():
        cat = category(filename, name)
        totals[cat] = totals.get(cat, 0.0) + tottime
    totals["total"] = out["cpu"]
    return totals


_SNIPPET = r"""
import json, sys
sys.path.insert(0, sys.argv[2])
from profile_split import split
print("SPLIT " + json.dumps(split(*json.loads(sys.argv[1]), package="")))
"""


def split_baseline(kind, spec, settings) -> dict | None:
    tree = baseline_tree()
    if tree is None:
        return None
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=os.pathsep.join([str(tree), str(REPO)]))
    done = subprocess.run([sys.executable, "-c", _SNIPPET, json.dumps([kind, list(spec), settings]),
                           str(Path(__file__).parent)], env=env, capture_output=True, text=True, cwd=tree,
                          preexec_fn=set_parent_death_signal)
    for line in done.stdout.splitlines():
        if line.startswith("SPLIT "):
            return json.loads(line[6:])
    return None


def main(argv):
    keys = [a for a in argv if not a.startswith("--")] or list(DEFAULT_ROWS)
    cats = [c for c, _ in CATEGORIES] + ["Python", "total"]
    print(f"{'run (CPU seconds)':28s}{'code':>10s}" + "".join(f"{c:>15s}" for c in cats))
    for key in keys:
        kind, spec, settings = ROWS[key]
        for label, res in (("now", split(kind, spec, settings)),
                           ("before", split_baseline(kind, spec, settings) if "--no-baseline" not in argv else None)):
            if res is None:
                continue
            print(f"{key:28s}{label:>10s}" + "".join(f"{res.get(c, 0.0):15.2f}" for c in cats), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])

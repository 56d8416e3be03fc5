"""Wall time of one small static sweep on each sweep backend: the local process pool (1 and 2 workers) and MPI
through mpi4py.futures (`mpiexec -n 2` and `-n 3`: rank 0 runs the sweep and the store, the other ranks solve).
Prints a table; nothing is asserted.

    .venv/bin/python bench/bench_cluster.py [--preset quick|tiny] [--repeat K] [--ranks 2 3]

Every run is a fresh process (or MPI job) sweeping into an empty folder, so the table includes what a user
waits for: interpreter and FEM-stack start-up, worker start-up (spawned processes or MPI ranks), the sweep, the
store. Columns: `wall` the whole command, `sweep` the run_sweep call, `start` wall - sweep, `sum solve` the
solver time summed over the cases (from the stored timings), `overhead` sweep - sum solve / solving workers
(what the backend costs beyond ideal parallel solving), `speed-up` wall of "local, 1 worker" / wall. The
machine load is printed: other jobs on the cores inflate every row.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from coatimpact.runs.processes import set_parent_death_signal  # a child dies with this process (SIGKILL)

REPO = Path(__file__).resolve().parents[1]
PAIRS = ((6, 2), (18, 4), (30, 4), (60, 3), (18, 9), (100, 5))


def settings(preset: str):
    from coatimpact.fem.static import StaticSettings
    if preset == "tiny":
        return StaticSettings(contact_size=2e-5, load_steps=2, max_depth_ratio=0.2)
    return StaticSettings(contact_size=2e-5)     # the QUICK mesh (h = 0.02 mm), default load steps and depth


def child(folder: str, preset: str, workers: int | None) -> None:
    """One sweep; prints a JSON line with its timings."""
    from coatimpact.calibration.cases import static_case
    from coatimpact.runs.sweep import SweepPoint, run_sweep
    s = settings(preset)
    points = [SweepPoint(static_case(m, r), s, f"E2/E1={m} R/2h1={r}") for m, r in PAIRS]
    t0 = time.perf_counter()
    out = run_sweep(points, folder, workers=workers, log=lambda line: None)
    sweep_s = time.perf_counter() - t0
    print("RESULT " + json.dumps({
        "backend": out.backend, "sweep_s": sweep_s, "failures": out.failures,
        "solve_sum": sum(r["timings"]["total"] for r in out if r is not None),
        "gammas": [r["gamma_final"] if r is not None else None for r in out]}), flush=True)


def run(label: str, cmd: list[str], backend: str, solving: int, preset: str) -> dict:
    with tempfile.TemporaryDirectory(prefix="bench_cluster_") as tmp:
        env = {**os.environ, "OMP_NUM_THREADS": "1", "COATIMPACT_SWEEP_BACKEND": backend}
        t0 = time.perf_counter()
        proc = subprocess.run(cmd + ["--child", str(Path(tmp) / "runs"), "--preset", preset], cwd=REPO, env=env,
                              capture_output=True, text=True, timeout=1800, preexec_fn=set_parent_death_signal)
        wall = time.perf_counter() - t0
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    if proc.returncode != 0 or len(lines) != 1:
        raise SystemExit(f"{label}: {' '.join(cmd)} failed (exit {proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    res = json.loads(lines[0][len("RESULT "):])
    if res["backend"] != backend or res["failures"]:
        raise SystemExit(f"{label}: backend {res['backend']}, failures {res['failures']}")
    return {"label": label, "solving": solving, "wall": wall, **res}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--workers", type=int, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--preset", choices=("quick", "tiny"), default="quick",
                    help="quick: h = 0.02 mm, 8 load steps to 0.4 2h1 (default); tiny: the test preset")
    ap.add_argument("--repeat", type=int, default=1, help="runs per row; the fastest is shown")
    ap.add_argument("--ranks", type=int, nargs="+", default=[2, 3], help="MPI job sizes (mpiexec -n)")
    args = ap.parse_args(argv)
    if args.child:
        child(args.child, args.preset, args.workers)
        return
    py, mpiexec, me = sys.executable, str(Path(sys.executable).parent / "mpiexec"), str(Path(__file__).resolve())
    rows = [(f"local, {w} worker{'s' if w > 1 else ''}", [py, me, "--workers", str(w)], "local", w) for w in (1, 2)]
    rows += [(f"MPI, mpiexec -n {n}", [mpiexec, "-n", str(n), py, "-m", "mpi4py.futures", me], "mpi", n - 1)
             for n in args.ranks]
    load0 = os.getloadavg()[0]
    results = []
    for label, cmd, backend, solving in rows:
        best = min((run(label, cmd, backend, solving, args.preset) for _ in range(args.repeat)),
                   key=lambda r: r["wall"])
        results.append(best)
    load1 = os.getloadavg()[0]
    ref = results[0]
    print(f"sweep of {len(PAIRS)} static points ({args.preset} preset), {os.cpu_count()} cores, "
          f"load average {load0:.1f} -> {load1:.1f}, best of {args.repeat}")
    print(f"{'backend':22s}{'solving':>8s}{'wall s':>8s}{'sweep s':>9s}{'start s':>9s}{'sum solve s':>13s}"
          f"{'overhead s':>12s}{'speed-up':>10s}{'max |dgamma|':>14s}")
    for r in results:
        overhead = r["sweep_s"] - r["solve_sum"] / r["solving"]
        dg = max(abs(a - b) for a, b in zip(r["gammas"], ref["gammas"]))
        print(f"{r['label']:22s}{r['solving']:8d}{r['wall']:8.1f}{r['sweep_s']:9.1f}{r['wall'] - r['sweep_s']:9.1f}"
              f"{r['solve_sum']:13.1f}{overhead:12.1f}{ref['wall'] / r['wall']:10.2f}{dg:14.1e}")
    print("solving = processes that solve cases (MPI: ranks 1..N-1; rank 0 runs the sweep and writes the store). "
          "overhead = sweep - sum solve / solving (worker start-up inside the sweep, imports, pickling, the "
          "store, idle workers at the end).")


if __name__ == "__main__":
    main()

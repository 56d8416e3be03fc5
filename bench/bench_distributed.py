"""Speed-up of one large static case on a distributed mesh: serial vs `mpiexec -n 2`. Prints a table;
nothing is asserted.

    .venv/bin/python bench/bench_distributed.py [--h 5e-6 2.5e-6] [--ranks 2] [--load-steps 8] [--repeat K]

The case: calibration.cases.static_case(18, 9), small strain, paraboloid gap, the SNES path
(`StaticSettings(solver="snes")`, the static solver that runs distributed, `fem.static`), contact element h
(default 0.005 mm and 0.0025 mm: 1/2 and 1/4 of the calibration's; 55 350 and 195 622 DOFs), 8 load steps to
delta = 0.4 (2h1). About 5 min. Each row is a fresh process: the serial run is
`python bench_distributed.py --child ...` on MPI.COMM_SELF (what sweeps use), the distributed run
`mpiexec -n N python -m mpi4py bench_distributed.py --child ...` on MPI.COMM_WORLD (Gmsh meshes on rank 0,
dolfinx partitions the mesh, SNES + MUMPS solve in parallel; `fem.static` module docstring).

Columns: `mesh s` Gmsh + partitioning, `solve s` set-up and the load steps, `total s` the solve_indentation call
(the slowest rank), `command s` the whole command (interpreter, imports, MPI start-up), `cpu s` CPU time summed
over the ranks, `cpu/rank s` that of the busiest rank, `speed-up` serial total / total, `x cpu` serial cpu /
cpu/rank (the speed-up when each rank has a core of its own; a lower bound, since MPICH busy-waits and a waiting
rank burns CPU too), `max |d gamma|` the largest relative difference of gamma over the load steps from the
serial run (the solver tolerance bounds it; tests/test_distributed.py asserts 1e-8 on a coarser mesh).
The machine load is printed. On a shared machine the times are noisy: other jobs on the cores inflate every row,
and an MPI job suffers most (each rank waits for the slowest), so read `x cpu` there.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from coatimpact.runs.processes import set_parent_death_signal  # a child dies with this process (SIGKILL)

REPO = Path(__file__).resolve().parents[1]
PAIR = (18, 9)


def child(out: str, h: float, load_steps: int) -> None:
    """One solve on MPI.COMM_WORLD (COMM_SELF when it has one process); rank 0 writes the JSON."""
    from mpi4py import MPI
    world = MPI.COMM_WORLD
    comm = world if world.size > 1 else MPI.COMM_SELF
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings, solve_indentation
    from coatimpact.meshing.sizing import static_discretisation
    settings = StaticSettings(solver="snes", contact_size=h, load_steps=load_steps)
    case = static_case(*PAIR)
    grid = static_discretisation(case, settings)
    world.Barrier()
    t0, c0 = time.perf_counter(), time.process_time()
    r = solve_indentation(case, settings, grid, comm=comm)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    wall = world.allreduce(wall, op=MPI.MAX)
    cpu_rank = world.allreduce(cpu, op=MPI.MAX)
    cpu = world.allreduce(cpu)
    timings = {k: world.allreduce(v, op=MPI.MAX) for k, v in r.timings.items()}
    if world.rank == 0:
        Path(out).write_text(json.dumps(dict(
            ranks=world.size, dofs=r.dofs, cells=r.mesh_info["cells"], wall=wall, cpu=cpu, cpu_rank=cpu_rank,
            timings=timings,
            gamma=r.gamma.tolist(), newton=int(r.newton_iterations.sum()), steps=len(r.depth))))


def run(cmd: list[str], h: float, load_steps: int) -> dict:
    with tempfile.TemporaryDirectory(prefix="bench_distributed_") as tmp:
        out = Path(tmp) / "out.json"
        env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
        full = cmd + ["--child", str(out), "--h", repr(h), "--load-steps", str(load_steps)]
        t0 = time.perf_counter()
        proc = subprocess.Popen(full, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True, preexec_fn=set_parent_death_signal)
        try:
            stdout, stderr = proc.communicate(timeout=3600)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            raise SystemExit(f"{' '.join(full)}: no answer in 3600 s")
        command = time.perf_counter() - t0
        if proc.returncode != 0 or not out.exists():
            raise SystemExit(f"{' '.join(full)} failed (exit {proc.returncode}):\n{stdout}\n{stderr}")
        return dict(json.loads(out.read_text()), command=command)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--h", type=float, nargs="+", default=[5e-6, 2.5e-6],
                    help="contact element sizes [m] (default 5e-6 2.5e-6)")
    ap.add_argument("--ranks", type=int, nargs="+", default=[2], help="MPI job sizes (mpiexec -n), default 2")
    ap.add_argument("--load-steps", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=1, help="runs per row; the fastest is shown")
    args = ap.parse_args(argv)
    if args.child:
        child(args.child, args.h[0], args.load_steps)
        return
    import numpy as np
    py, mpiexec, me = sys.executable, str(Path(sys.executable).parent / "mpiexec"), str(Path(__file__).resolve())
    load0 = os.getloadavg()[0]
    rows = []
    for h in args.h:
        cmds = [("serial (COMM_SELF)", [py, me])]
        cmds += [(f"mpiexec -n {n} (COMM_WORLD)", [mpiexec, "-n", str(n), py, "-m", "mpi4py", me]) for n in args.ranks]
        ref = None
        for label, cmd in cmds:
            best = min((run(cmd, h, args.load_steps) for _ in range(args.repeat)), key=lambda r: r["wall"])
            ref = ref or best
            dg = float(np.max(np.abs(np.array(best["gamma"]) / np.array(ref["gamma"]) - 1)))
            rows.append((h, label, best, ref["wall"] / best["wall"], ref["cpu"] / best["cpu_rank"], dg))
    load1 = os.getloadavg()[0]
    print(f"static case (E2/E1, R/2h1) = {PAIR}, SNES, {args.load_steps} load steps to delta = 0.4 (2h1); "
          f"{os.cpu_count()} cores, load average {load0:.1f} -> {load1:.1f} (a shared machine: times may be noisy), "
          f"best of {args.repeat}")
    print(f"{'h mm':>6s}  {'run':26s}{'DOFs':>8s}{'Newton':>7s}{'mesh s':>8s}{'solve s':>8s}{'total s':>8s}"
          f"{'command s':>10s}{'cpu s':>8s}{'cpu/rank s':>11s}{'gamma_final':>14s}{'max |d gamma|':>15s}"
          f"{'speed-up':>9s}{'x cpu':>7s}")
    for h, label, r, speedup, xcpu, dg in rows:
        t = r["timings"]
        print(f"{h * 1e3:6.4f}  {label:26s}{r['dofs']:8d}{r['newton']:7d}{t['mesh']:8.2f}{t['solve']:8.2f}"
              f"{r['wall']:8.2f}{r['command']:10.2f}{r['cpu']:8.2f}{r['cpu_rank']:11.2f}{r['gamma'][-1]:14.10f}"
              f"{dg:15.1e}{speedup:9.2f}{xcpu:7.2f}")
    print("total = the solve_indentation call (slowest rank); speed-up = serial total / total; cpu summed over the "
          "ranks; x cpu = serial cpu / cpu of the busiest rank (the speed-up on cores of its own; a lower bound, as "
          "MPICH busy-waits); max |d gamma| = max over the load steps of |gamma / gamma_serial - 1|.")


if __name__ == "__main__":
    main()

"""A sweep's cases on MPI: the worker ranks of an mpi4py.futures job (the "mpi" backend of
coatimpact.runs.sweep.run_sweep),

    mpiexec -n N python -m mpi4py.futures -m coatimpact calibrate --workers W ...

Rank 0 runs the driver and the store (lock, resume, HDF5 writes, checksums: all as for the local pool); ranks
1..N-1 solve cases, each one case at a time on MPI.COMM_SELF (coatimpact.runs.sweep.solve_point_mpi). `workers`
caps the cases in flight (default, or more than N-1: all N-1 worker ranks). A worker whose solver sources differ
from the root's (another checkout on a node) refuses its cases. A case that raises on a worker is a failed case,
like a local one (same reason text, carried back by `RemoteCaseError`); a diverged impact's partial history is
sent back and written by the root. Signals are not handled here: mpiexec / srun forward SIGINT / SIGTERM (Ctrl-C,
scancel, the time limit) to every rank and tear the whole job down; the cases stored until then are complete
files (written to a temporary name, then renamed), a half-written temporary is removed by the next run, and
rerunning the same command resumes. A rank that crashes (SIGSEGV, out of memory) ends the job the same way.

- `under_mpi4py_futures`, `mpi_world_size`, `mpi_worker_ranks`: where this process stands (the backend choice,
  coatimpact.runs.sweep.resolve_backend, reads them);
- `run_mpi`: the loop on the root that keeps the worker ranks busy and hands each result to the sweep's recorder.

PETSc under mpi4py.futures: PetscInitialize is collective over PETSC_COMM_WORLD (MPI.COMM_WORLD by default),
but the root and the worker ranks are not in lockstep, so the first rank that imports PETSc would wait forever.
Importing this module under `python -m mpi4py.futures` therefore initialises PETSc on MPI.COMM_SELF (each rank
on its own, `use_petsc_comm_self`); coatimpact.runs.sweep imports it, so a script run that way must import
coatimpact.runs.sweep (or call `use_petsc_comm_self()`) before it imports dolfinx or petsc4py.PETSc. The drivers
(calibration.run, verification.fig4) do.
"""
from __future__ import annotations

import sys
from collections import deque
from concurrent.futures import FIRST_COMPLETED, wait

from coatimpact.runs import provenance
from coatimpact.runs.processes import launched_by_mpi


class RemoteCaseError(Exception):
    """A case that failed on an MPI worker rank: `reason` is the one-line reason of the original exception
    (the text a local failure gives), `partial` a diverged impact's partial history (a coatimpact.fem.results.ImpactRun,
    complete = False; or None), `where` the rank and host. Holds only plain data, so it always pickles back to the
    root."""

    def __init__(self, reason: str, partial: dict | None = None, where: str = ""):
        super().__init__(reason, partial, where)
        self.reason, self.partial, self.where = reason, partial, where

    def __str__(self) -> str:
        return self.reason


def mpi_rank() -> int:
    """This process's rank in MPI.COMM_WORLD; 0 where mpi4py.MPI is not imported."""
    mpi = sys.modules.get("mpi4py.MPI")
    return mpi.COMM_WORLD.Get_rank() if mpi is not None else 0


def under_mpi4py_futures() -> bool:
    """True in every rank of `python -m mpi4py.futures ...` (its shared worker pool is set up)."""
    core = sys.modules.get("mpi4py.futures._core")
    return core is not None and getattr(core, "SharedPool", None) is not None


def mpi_world_size() -> int:
    """Processes in MPI.COMM_WORLD; 1 without MPI (mpi4py is imported only if a launcher started us or it
    already is)."""
    if "mpi4py.MPI" not in sys.modules and not launched_by_mpi():
        return 1
    try:
        from mpi4py import MPI
    except ImportError:
        return 1
    return MPI.COMM_WORLD.Get_size()


def mpi_worker_ranks() -> int:
    """Worker ranks of the mpi4py.futures pool this process is the root of (COMM_WORLD size - 1), 0 when not
    run under `python -m mpi4py.futures`."""
    return mpi_world_size() - 1 if under_mpi4py_futures() else 0


def use_petsc_comm_self() -> bool:
    """Initialise PETSc on MPI.COMM_SELF, before anything imports petsc4py.PETSc (see the module docstring).
    False if PETSc (or the FEM stack) is unavailable or was already initialised."""
    if "petsc4py.PETSc" in sys.modules:
        return False
    try:
        import dolfinx_solver  # noqa: F401  (orders mpi4py.MPI ahead of the bindings)
        import petsc4py
        from mpi4py import MPI
    except ImportError:
        return False
    petsc4py.init(comm=MPI.COMM_SELF)
    return True


def run_mpi(rec, size: int) -> None:
    """The cases on the mpi4py.futures worker ranks, at most `size` at once, in point order. No signal
    handling: mpiexec / srun tear the job down (finished cases are stored; a rerun resumes). `rec`: the sweep's
    recorder (coatimpact.runs.sweep), which names each run's task (`rec.task`), stores what comes back
    (`rec.finish`) and removes the temporaries of a stopped run (`rec.remove_temporaries`)."""
    from mpi4py.futures import MPIPoolExecutor
    provenance.library_versions()     # import the FEM stack on the root once, before the first result arrives
    queue = deque(rec.runs.values())
    pool = MPIPoolExecutor()
    try:
        in_flight = {}
        while queue or in_flight:
            while queue and len(in_flight) < size:
                idx = queue.popleft()
                in_flight[pool.submit(*rec.task(idx))] = idx
            finished, _ = wait(in_flight, timeout=1.0, return_when=FIRST_COMPLETED)
            for fut in finished:
                rec.finish(fut, in_flight.pop(fut))
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        rec.remove_temporaries()
        raise
    pool.shutdown(wait=True)


if under_mpi4py_futures():   # every rank of `python -m mpi4py.futures`: PETSc on COMM_SELF (module docstring)
    use_petsc_comm_self()

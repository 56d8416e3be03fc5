"""Resumable FEM sweeps: one checksummed HDF5 file per case, written atomically.

A point is a CoatedPlateCase with StaticSettings (static indentation) or DynamicSettings (impact) and the
discretisation resolved from them (meshing.sizing); it is identified by a hash of the three and of the solver
sources (`coatimpact.runs.provenance.source_hash`), so a change to the FEM code, or to the sizes a run gets,
redoes the case, and an edit to the reduced models or the reports does not. A sweep that is interrupted and
restarted loads the finished files and runs only the rest; a file that is unreadable, truncated, fails its
checksum, is incomplete or belongs to other inputs or code is redone. Points with the same inputs run once. A
diverged impact keeps its partial history in `case_<key>.partial.h5` (attribute complete = False). Cases run on a backend (below) with a progress line and an ETA.

`run_sweep` returns a SweepOutcome: the list of results in point order (None = failed) plus which cases were
reused, computed or failed (with the reason) and a one-line summary.

Backends (`run_sweep(..., backend=)`, else the environment variable COATIMPACT_SWEEP_BACKEND, else "auto"):

- "local" (the default): a process pool (spawn) on this machine, `workers` processes (default 2: both cores).
  Workers die with the parent, even on SIGKILL (Linux PR_SET_PDEATHSIG, plus a thread that watches the parent
  pid). SIGINT / SIGTERM during a sweep: the finished results are kept, pending cases are cancelled, the
  workers are killed, temporary files are removed, one line is logged, and KeyboardInterrupt (uncaught: Python
  ends as killed by SIGINT, shell status 130) or SweepTerminated (a SystemExit(143)) is raised. A rerun
  resumes. Started inside an MPI job, the pool's workers are started without the launcher's variables (PMI_*,
  ...), so each initialises MPI as a singleton instead of failing to join the job.
- "mpi": the worker ranks of an mpi4py.futures job,

      mpiexec -n N python -m mpi4py.futures -m coatimpact calibrate --workers W ...

  Rank 0 runs the driver and the store (lock, resume, HDF5 writes, checksums: all as for "local"); ranks
  1..N-1 solve cases, each one case at a time on MPI.COMM_SELF. `workers` caps the cases in flight (default,
  or more than N-1: all N-1 worker ranks). A worker whose solver sources differ from the root's (another
  checkout on a node) refuses its cases. A case that raises on a worker is a failed case, like a local one
  (same reason text); a diverged impact's partial history is sent back and written by the root. Signals are
  not handled here: mpiexec / srun forward SIGINT / SIGTERM (Ctrl-C, scancel, the time limit) to every rank
  and tear the whole job down; the cases stored until then are complete files (written to a temporary name,
  then renamed), a half-written temporary is removed by the next run, and rerunning the same command resumes.
  A rank that crashes (SIGSEGV, out of memory) ends the job the same way.
- "auto": "mpi" when this process is the root of `python -m mpi4py.futures` with at least one worker rank,
  else "local". MPI processes started without mpi4py.futures (`mpiexec -n 4 coatimpact calibrate`) would
  each run the whole sweep: "auto" and "mpi" refuse that with SweepError (saying how to launch).

PETSc under mpi4py.futures: PetscInitialize is collective over PETSC_COMM_WORLD (MPI.COMM_WORLD by default),
but the root and the worker ranks are not in lockstep, so the first rank that imports PETSc would wait forever.
Importing this module under `python -m mpi4py.futures` therefore initialises PETSc on MPI.COMM_SELF (each rank
on its own); a script run that way must import coatimpact.runs.sweep (or call `use_petsc_comm_self()`) before
it imports dolfinx or petsc4py.PETSc. The drivers (calibration.run, verification.fig4) do.
"""
from __future__ import annotations

import contextlib
import ctypes
import hashlib
import json
import os
import platform
import shutil
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.runs import provenance
from coatimpact.runs.progress import count_progress
from coatimpact.runs.records import StoredImpact, StoredIndentation, load_run
from coatimpact.runs.store import read_record, temporary_path, write_record

try:
    import fcntl
except ImportError:  # non-POSIX: no folder lock
    fcntl = None

#: Exit status of a process stopped by SIGTERM during a sweep (128 + 15).
SIGTERM_EXIT_CODE = 128 + signal.SIGTERM
#: How often (s) a worker's fallback watchdog checks that its parent is alive.
PARENT_POLL_INTERVAL = 0.5
#: Sweep backends (see the module docstring).
BACKENDS = ("auto", "local", "mpi")
#: Environment variable choosing the backend when run_sweep is not given one.
BACKEND_ENV = "COATIMPACT_SWEEP_BACKEND"
#: Local pool size when `workers` is not given (both cores of the reference machine).
LOCAL_WORKERS = 2
#: Prefixes of the variables an MPI launcher sets for its ranks (MPICH hydra, Slurm PMI/PMI2/PMIx, Open MPI).
LAUNCHER_ENV_PREFIXES = ("PMI_", "PMI2_", "PMIX_", "HYDI_", "MPI_LOCALNRANKS", "MPI_LOCALRANKID",
                         "OMPI_COMM_WORLD_", "OMPI_UNIVERSE_SIZE", "OMPI_FIRST_RANKS")


@dataclass(frozen=True)
class SweepPoint:
    """One FEM run: the case, the solver settings (fem.static.StaticSettings or fem.dynamic.DynamicSettings) and the
    discretisation the solver is handed (meshing.discretisation), resolved here once from the two
    (meshing.sizing.discretisation) unless given. A point whose sizes the sizing rule refuses (a mesh too coarse for
    the contact, a time step too long) is kept with the refusal (`refusal`): the sweep reports it as a failed case
    with that reason."""
    case: CoatedPlateCase
    settings: object
    label: str = ""
    discretisation: object = None
    refusal: str = ""

    def __post_init__(self):
        if self.discretisation is None and not self.refusal:
            from coatimpact.meshing.sizing import discretisation
            try:
                object.__setattr__(self, "discretisation", discretisation(self.case, self.settings))
            except ValueError as exc:
                object.__setattr__(self, "refusal", str(exc))

    @property
    def kind(self) -> str:
        return type(self.settings).__name__

    def resolved(self):
        """The discretisation the solver is handed; ValueError with the sizing's refusal where it refused."""
        if self.discretisation is None:
            raise ValueError(self.refusal)
        return self.discretisation

    def key(self) -> str:
        """The run's resolved inputs (case, settings, discretisation, or the sizing's refusal) and the solver code
        (`provenance.source_hash`)."""
        sizes = self.discretisation.as_dict() if self.discretisation is not None else {"refusal": self.refusal}
        blob = json.dumps({"case": self.case.as_dict(), "settings": self.settings.as_dict(), "discretisation": sizes,
                           "code": provenance.source_hash()}, sort_keys=True, default=str)
        return hashlib.sha1(blob.encode()).hexdigest()[:16]

    @property
    def name(self) -> str:
        """How the point is reported: its label, or its file name if it has none."""
        return self.label or f"case_{self.key()}"


class SweepError(RuntimeError):
    """A sweep that could not produce results; `failures` lists (label, reason)."""

    def __init__(self, message: str, failures: list[tuple[str, str]] = ()):
        super().__init__(message)
        self.failures = list(failures)


class SweepBusy(RuntimeError):
    """Another process is running a sweep in the same folder."""


class SweepTerminated(SystemExit):
    """SIGTERM during a sweep (finished cases are stored; a rerun resumes). Exit status 143."""

    def __init__(self, message: str):
        super().__init__(SIGTERM_EXIT_CODE)
        self.message = message

    def __str__(self) -> str:
        return self.message


def one_line(exc: BaseException, limit: int = 300) -> str:
    """`Type: first line of the message` (at most `limit` characters)."""
    text = str(exc).strip()
    line = text.splitlines()[0] if text else ""
    out = f"{type(exc).__name__}: {line}" if line else type(exc).__name__
    return out if len(out) <= limit else out[:limit - 3] + "..."


class SweepOutcome(Sequence):
    """The results of a sweep in the order of its points (None = failed), as a read-only list, plus:

    status[i]   "reused" (loaded from the store), "computed" (run now) or "failed"
    failures    [(label, reason)] in point order; reason = "ExceptionType: first line of the message"
    reused      labels of the points loaded from the store; computed: labels of the points run now
    revisions   label -> code_revision of the stored run (reused and computed points)
    all_failed  True if the sweep has points and every one failed
    backend     "local" or "mpi": where the cases of this run were (or would have been) computed
    summary()   one line, e.g. "sweep runs: 12 cases, 8 reused (revision abc123), 3 computed, 1 FAILED: a: reason"
    run(point)  the typed stored run of a point (coatimpact.runs.records), found by its store key; stored(i): of
                the i-th point; runs(): all of them, in point order
    """

    def __init__(self, directory: str | Path, points: list[SweepPoint], results: list[dict | None],
                 status: list[str], reasons: dict[int, str], backend: str = "local"):
        if not (len(points) == len(results) == len(status)):
            raise ValueError("points, results and status must have the same length")
        self.directory = Path(directory)
        self.backend = backend
        self.points = list(points)
        self.results = list(results)
        self.status = list(status)
        self._reasons = dict(reasons)
        self._index: dict[str, int] | None = None     # store key -> the first point with it (`run`)
        self._typed: dict[int, StoredImpact | StoredIndentation] = {}

    def __len__(self) -> int:
        return len(self.results)

    def __getitem__(self, i):
        return self.results[i]

    def __repr__(self) -> str:
        return f"SweepOutcome({self.summary()!r})"

    def _names(self, status: str) -> list[str]:
        return [p.name for p, s in zip(self.points, self.status) if s == status]

    @property
    def reused(self) -> list[str]:
        return self._names("reused")

    @property
    def computed(self) -> list[str]:
        return self._names("computed")

    @property
    def failures(self) -> list[tuple[str, str]]:
        return [(p.name, self._reasons.get(i, "unknown reason")) for i, (p, s) in
                enumerate(zip(self.points, self.status)) if s == "failed"]

    @property
    def revisions(self) -> dict[str, str]:
        return {p.name: str(r.get("code_revision", "unknown")) for p, r in zip(self.points, self.results)
                if r is not None}

    @property
    def all_failed(self) -> bool:
        return bool(self.points) and all(s == "failed" for s in self.status)

    def summary(self, max_reasons: int = 3, reason_chars: int = 200) -> str:
        """One line. Failed cases are grouped by reason; at most `max_reasons` groups are spelled out (reasons
        cut at `reason_chars`), the rest counted (all of them are in `failures` and in the log)."""
        name, n = self.directory.name, len(self.points)
        by_reason: dict[str, list[str]] = {}
        for label, reason in self.failures:
            by_reason.setdefault(reason, []).append(label)
        groups = list(by_reason.items())
        def cut(reason):
            return reason if len(reason) <= reason_chars else reason[:reason_chars - 3] + "..."
        details = "; ".join(f"{', '.join(labels)}: {cut(reason)}" for reason, labels in groups[:max_reasons])
        if len(groups) > max_reasons:
            details += f"; and {sum(len(labels) for _, labels in groups[max_reasons:])} more (see the log)"
        if self.all_failed:
            return f"sweep {name}: all {n} cases FAILED: {details}"
        revs = sorted({provenance.short_revision(self.revisions[label]) for label in self.reused})
        reused = f"{len(self.reused)} reused" + (f" (revision{'s' if len(revs) > 1 else ''} {', '.join(revs)})"
                                                 if revs else "")
        failed = f"{len(self.failures)} FAILED: {details}" if self.failures else "0 failed"
        return f"sweep {name}: {n} cases, {reused}, {len(self.computed)} computed, {failed}"

    def stored(self, i: int) -> StoredImpact | StoredIndentation | None:
        """The typed stored run of the i-th point (coatimpact.runs.records.load_run), None if it failed."""
        if self.results[i] is None:
            return None
        if i not in self._typed:
            self._typed[i] = load_run(self.results[i])
        return self._typed[i]

    def runs(self) -> list[StoredImpact | StoredIndentation | None]:
        """The typed stored runs in the order of the points (None = failed)."""
        return [self.stored(i) for i in range(len(self.results))]

    def run(self, point: SweepPoint) -> StoredImpact | StoredIndentation | None:
        """The typed stored run of `point`, found by its store key (its case and settings, and the solver code), None
        if it failed. KeyError if no point of this sweep has that key (a point built otherwise than the sweep's)."""
        if self._index is None:
            self._index = {p.key(): i for i, p in reversed(list(enumerate(self.points)))}
        key = point.key()
        if key not in self._index:
            raise KeyError(f"no run of this sweep has the inputs of {point.name}")
        return self.stored(self._index[key])

    def raise_if_all_failed(self) -> "SweepOutcome":
        """Raise SweepError(summary line) if every point failed; otherwise return the outcome."""
        if self.all_failed:
            raise SweepError(self.summary(), self.failures)
        return self


def case_file(directory: Path, point: SweepPoint) -> Path:
    return Path(directory) / f"case_{point.key()}.h5"


def partial_file(directory: Path, point: SweepPoint) -> Path:
    return Path(directory) / f"case_{point.key()}.partial.h5"


def seed_store(points, target: Path, sources) -> int:
    """Copy stored runs with the same key (same case, settings and solver code) from other studies' run folders
    into `target`, so that run_sweep reuses them (it still verifies each file). Returns how many were copied."""
    target = Path(target)
    target.mkdir(parents=True, exist_ok=True)
    n = 0
    for src in sources:
        src = Path(src)
        if not src.is_dir() or src.resolve() == target.resolve():
            continue
        for p in points:
            dst, s = case_file(target, p), case_file(src, p)
            if s.exists() and not dst.exists():
                shutil.copyfile(s, dst)
                n += 1
    return n


def check_point(path: Path, point: SweepPoint | None = None) -> tuple[dict | None, str]:
    """(stored result, "ok") or (None, why it is not accepted). With `point`, the file must be for its inputs
    and for the current solver code."""
    expect = None if point is None else {"key": point.key(), "code_source_hash": provenance.source_hash()}
    return read_record(path, expect)


def load_point(path: Path, point: SweepPoint | None = None) -> dict | None:
    """The stored result (datasets and attributes), or None if missing, unreadable, corrupt (checksum),
    incomplete, or for other inputs or other solver code."""
    return check_point(path, point)[0]


def load_partial(directory: Path, point: SweepPoint) -> dict | None:
    """The partial history a diverged impact of `point` left (`case_<key>.partial.h5`, complete = False), if any."""
    expect = {"key": point.key(), "code_source_hash": provenance.source_hash()}
    return read_record(partial_file(directory, point), expect, allow_incomplete=True)[0]


def write_point(path: Path, point: SweepPoint, result: dict, complete: bool = True) -> None:
    """Write a result ({"arrays": ..., "attrs": ...}) with the point's inputs and provenance, atomically."""
    write_record(path, result["arrays"],
                 {"key": point.key(), "label": point.label, "kind": point.kind, "case": point.case.as_dict(),
                  "settings": point.settings.as_dict(), "discretisation": point.discretisation.as_dict(),
                  **result["attrs"], **provenance.provenance()}, complete)


def solve_point(point: SweepPoint, partial_path: str | None = None, code: str | None = None,
                on_partial=None) -> dict:
    """Worker: one FEM run -> plain dict of arrays and metadata (picklable). `code`: the source hash the parent
    keyed the point with; a worker that imported other sources refuses to run (its result would be mislabelled).
    A diverged impact's partial history (a record) is written to `partial_path` and/or passed to `on_partial`."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from coatimpact.fem.dynamic import DynamicSettings, solve_impact
    from coatimpact.fem.static import solve_indentation
    mine = provenance.source_hash()   # the sources as this worker imported them
    if code is not None and mine != code:
        raise SweepError(f"the solver sources changed after the sweep's process hashed them (worker {mine[:12]}, "
                         f"sweep {code[:12]}); rerun in a new process")
    grid = point.resolved()
    if isinstance(point.settings, DynamicSettings):
        def keep(run):
            record = dynamic_record(run)
            if partial_path:
                write_point(Path(partial_path), point, record, complete=False)
            if on_partial is not None:
                on_partial(record)
        out = dynamic_record(solve_impact(point.case, point.settings, grid, on_partial=keep))
    else:
        out = solve_indentation(point.case, point.settings, grid).record()
    return out


class RemoteCaseError(Exception):
    """A case that failed on an MPI worker rank: `reason` is the one-line reason of the original exception
    (the text a local failure gives), `partial` the record of a diverged impact's partial history (or None),
    `where` the rank and host. Holds only plain data, so it always pickles back to the root."""

    def __init__(self, reason: str, partial: dict | None = None, where: str = ""):
        super().__init__(reason, partial, where)
        self.reason, self.partial, self.where = reason, partial, where

    def __str__(self) -> str:
        return self.reason


def _mpi_rank() -> int:
    mpi = sys.modules.get("mpi4py.MPI")
    return mpi.COMM_WORLD.Get_rank() if mpi is not None else 0


def solve_point_mpi(point: SweepPoint, code: str) -> dict:
    """MPI worker rank: solve_point on this rank alone (COMM_SELF), nothing written here. A failure comes back
    as RemoteCaseError with its reason and any partial history; the result names the rank and host."""
    use_petsc_comm_self()
    where = f"rank {_mpi_rank()} on {platform.node()}"
    mine = provenance.source_hash()
    if mine != code:
        raise RemoteCaseError(f"SweepError: {where} has other solver sources than the sweep's root (worker "
                              f"{mine[:12]}, root {code[:12]}): every rank must run the same checkout", None, where)
    partial: list[dict] = []
    try:
        out = solve_point(point, None, code, on_partial=partial.append)
    except Exception as exc:  # noqa: BLE001  (any failure of the case is reported, like a local one)
        raise RemoteCaseError(one_line(exc), partial[-1] if partial else None, where) from None
    out["attrs"]["worker"] = where
    return out


def dynamic_record(run) -> dict:
    return dict(arrays=dict(run.history), attrs=dict(scalars=run.scalars, info=run.info, dofs=run.info["dofs"],
                                                     timings=run.info["timings"]))


# --- workers that do not outlive the parent ----------------------------------------------------------------

def set_parent_death_signal(sig: int = signal.SIGKILL) -> bool:
    """Linux: have the kernel send `sig` to this process when its parent dies. False where unavailable."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        pr_set_pdeathsig = 1
        return libc.prctl(pr_set_pdeathsig, ctypes.c_ulong(int(sig)), ctypes.c_ulong(0), ctypes.c_ulong(0),
                          ctypes.c_ulong(0)) == 0
    except (OSError, AttributeError):
        return False


def watch_parent(parent_pid: int, interval: float = PARENT_POLL_INTERVAL) -> threading.Thread:
    """Start a daemon thread that ends this process (os._exit) as soon as its parent is no longer `parent_pid`
    (the fallback where PR_SET_PDEATHSIG is unavailable, and the race of a parent dying at start-up)."""
    def run():
        while os.getppid() == parent_pid:
            time.sleep(interval)
        os._exit(1)
    t = threading.Thread(target=run, name="parent-watchdog", daemon=True)
    t.start()
    return t


def _worker_init(parent_pid: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # the parent decides what an interrupt means
    set_parent_death_signal(signal.SIGKILL)
    if os.getppid() != parent_pid:                 # the parent died before the death signal was set
        os._exit(1)
    watch_parent(parent_pid)


def _kill_pool(pool: ProcessPoolExecutor) -> None:
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for p in procs:
        with contextlib.suppress(Exception):
            p.kill()
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        with contextlib.suppress(Exception):
            p.join(timeout=5)


def _remove_temporaries(directory: Path, points: list[SweepPoint]) -> None:
    for p in points:
        for path in (case_file(directory, p), partial_file(directory, p)):
            temporary_path(path).unlink(missing_ok=True)


@contextlib.contextmanager
def _folder_lock(directory: Path):
    """One sweep at a time per folder (released by the kernel when the process dies)."""
    if fcntl is None:
        yield
        return
    path = directory / ".sweep.lock"
    with open(path, "a+") as fh:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            raise SweepBusy(f"another sweep is running in {directory} ({fh.read().strip() or 'pid unknown'}); "
                            "wait for it or stop it") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()}\n")
        fh.flush()
        try:
            yield
        finally:
            fh.seek(0)
            fh.truncate()
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


class _StopSignals:
    """Within: SIGINT/SIGTERM only record the signal (in `received`); the previous handlers come back after.
    An inherited SIG_IGN is respected; outside the main thread nothing is installed. `reassert()` installs the
    handlers again (PETSc, initialised when the FEM stack is first imported, installs its own SIGTERM handler)."""

    def __init__(self):
        self.received: list[int] = []
        self.previous: dict = {}

    def _handler(self, signum, frame):
        self.received.append(signum)

    def reassert(self) -> None:
        for sig in self.previous:
            signal.signal(sig, self._handler)

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                old = signal.getsignal(sig)
                if old is not signal.SIG_IGN:
                    self.previous[sig] = old
            self.reassert()
        return self

    def __exit__(self, *exc):
        for sig, old in self.previous.items():
            signal.signal(sig, old if old is not None else signal.SIG_DFL)
        return False


# --- backends -------------------------------------------------------------------------------------------

def _launched_by_mpi() -> bool:
    return any(k.startswith(LAUNCHER_ENV_PREFIXES) for k in os.environ)


def under_mpi4py_futures() -> bool:
    """True in every rank of `python -m mpi4py.futures ...` (its shared worker pool is set up)."""
    core = sys.modules.get("mpi4py.futures._core")
    return core is not None and getattr(core, "SharedPool", None) is not None


def mpi_world_size() -> int:
    """Processes in MPI.COMM_WORLD; 1 without MPI (mpi4py is imported only if a launcher started us or it
    already is)."""
    if "mpi4py.MPI" not in sys.modules and not _launched_by_mpi():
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


def resolve_backend(backend: str | None = None) -> str:
    """"local" or "mpi": `backend`, else $COATIMPACT_SWEEP_BACKEND, else "auto" ("mpi" as the root of
    `python -m mpi4py.futures` with worker ranks, else "local"). ValueError for an unknown name; SweepError for
    "mpi" without worker ranks, and for "auto" / "mpi" in an MPI job started without mpi4py.futures."""
    source = "backend" if backend is not None else f"${BACKEND_ENV}"
    choice = (backend if backend is not None else os.environ.get(BACKEND_ENV, "")).strip().lower() or "auto"
    if choice not in BACKENDS:
        raise ValueError(f"unknown sweep backend {choice!r} ({source}); use one of {', '.join(BACKENDS)}")
    if choice == "local":
        return "local"
    launch = "mpiexec -n N python -m mpi4py.futures -m <module> ... (or: ... -m mpi4py.futures <script.py> ...)"
    if not under_mpi4py_futures() and (world := mpi_world_size()) > 1:
        raise SweepError(f"this process is one of {world} MPI processes started without mpi4py.futures: each would "
                         f"run the whole sweep; launch it as {launch}, or choose backend local")
    ranks = mpi_worker_ranks()
    if choice == "mpi" and ranks < 1:
        raise SweepError(f"sweep backend mpi ({source}) needs mpi4py.futures worker ranks: launch as {launch} "
                         f"with N >= 2" + (" (this job has one process)" if under_mpi4py_futures() else ""))
    return "mpi" if ranks > 0 else "local"


def pool_size(backend: str, workers: int | None, n_runs: int) -> tuple[int, str]:
    """(cases run at once, how the log describes it)."""
    if backend == "mpi":
        ranks = mpi_worker_ranks()
        n = max(1, min(ranks if workers is None else workers, ranks, n_runs))
        note = f"; {workers} asked for" if workers is not None and workers > ranks else ""
        return n, f"on MPI: {n} of {ranks} worker rank{'s' if ranks > 1 else ''}{note}"
    n = max(1, min(LOCAL_WORKERS if workers is None else workers, n_runs))
    return n, f"in a local pool of {n} worker{'s' if n > 1 else ''}"


@contextlib.contextmanager
def _without_launcher_env():
    """Within: os.environ without the variables an MPI launcher gives its ranks (nothing changes outside an MPI
    job). A local pool worker started meanwhile would otherwise join the launcher's job as a duplicate rank when
    the FEM stack initialises MPI (MPICH: "PMI_Init returned -1", a broken pool); without them it is a singleton."""
    saved = {k: os.environ.pop(k) for k in list(os.environ) if k.startswith(LAUNCHER_ENV_PREFIXES)}
    try:
        yield
    finally:
        os.environ.update(saved)


# --- the sweep ---------------------------------------------------------------------------------------------

def cost_hint(point: SweepPoint) -> float:
    """A relative cost of a static point for the order in which a sweep starts its cases (the largest first): the
    number of elements across the fine zone of its resolved mesh, squared, times the element degree squared (1 for
    settings without one); 0 for an impact run or a refused point, which keeps those in their given order (the sort
    is stable)."""
    grid = point.discretisation
    if grid is None or hasattr(grid, "time_step"):
        return 0.0
    return (grid.mesh.contact_radius / grid.mesh.contact_size) ** 2 * getattr(point.settings, "degree", 1) ** 2


def run_sweep(points: list[SweepPoint], directory: str | Path, workers: int | None = None, log=print,
              backend: str | None = None) -> SweepOutcome:
    """Run (or resume) a sweep into `directory`; returns a SweepOutcome (the stored results in the order of
    `points`, None = failed, plus reused / computed / failures and a summary line, which is also logged).

    `backend`: "local", "mpi" or "auto" (None: $COATIMPACT_SWEEP_BACKEND, else "auto"; see the module
    docstring). `workers`: cases run at once (local: processes, default 2; mpi: default all worker ranks).

    Local backend: raises KeyboardInterrupt (SIGINT) or SweepTerminated (SIGTERM, exit status 143) after a
    clean stop. Raises SweepBusy if another sweep runs in the same folder, SweepError if the backend cannot run
    here (see resolve_backend)."""
    kind = resolve_backend(backend)
    if kind == "mpi":
        use_petsc_comm_self()    # before the store imports the FEM stack (library versions)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    tag = f"[sweep {directory.name}]"
    with _folder_lock(directory):
        _remove_temporaries(directory, points)      # left by a killed run; nothing else writes here now
        results: list[dict | None] = [None] * len(points)
        status = ["failed"] * len(points)
        reasons: dict[int, str] = {}
        runs: dict[str, list[int]] = {}             # key -> indices of the points with those inputs
        for i, p in enumerate(points):
            path = case_file(directory, p)
            res, why = check_point(path, p)
            if res is not None:
                results[i], status[i] = res, "reused"
            else:
                runs.setdefault(p.key(), []).append(i)
                if path.exists():
                    log(f"{tag} redoing {p.name}: {why}")
        # longest first (LPT): the big cases do not start last and leave the other workers idle at the end
        runs = dict(sorted(runs.items(), key=lambda kv: -cost_hint(points[kv[1][0]])))
        keys = {p.key() for p in points}
        stale = sum(1 for f in directory.glob("case_*.h5") if not f.name.endswith(".partial.h5")
                    and f.stem[len("case_"):] not in keys)
        todo = sum(len(v) for v in runs.values())
        size, where = pool_size(kind, workers, len(runs))
        log(f"{tag} {len(points)} cases, {len(points) - todo} already done, {todo} to run"
            + (f" ({where})" if runs else "")
            + (f" ({stale} case files of other inputs or older solver code are ignored)" if stale else ""))
        if runs:
            rec = _Recorder(points, directory, runs, log, tag, _PointStates(results, status, reasons), kind)
            with count_progress(f"{tag} cases", len(runs)) as bar:   # drawn on a terminal only
                rec.on_done = bar
                (_run_mpi if kind == "mpi" else _run_local)(rec, size)
    outcome = SweepOutcome(directory, points, results, status, reasons, backend=kind)
    log(outcome.summary())
    return outcome


@dataclass(frozen=True)
class _PointStates:
    """What a sweep knows of each of its points (index i), filled in as its cases finish: results[i] (the stored run,
    None until there is one), status[i] ("reused", "computed" or "failed") and reasons[i] (why it failed)."""
    results: list
    status: list
    reasons: dict


class _Recorder:
    """Stores the finished cases of one sweep run (the root/parent side, whatever the backend)."""

    def __init__(self, points, directory, runs, log, tag, states: _PointStates, backend):
        self.points, self.directory, self.runs, self.log, self.tag = points, directory, runs, log, tag
        self.results, self.status, self.reasons, self.backend = states.results, states.status, states.reasons, backend
        self.t0, self.done, self.n_runs = time.perf_counter(), 0, len(runs)
        self.code = provenance.source_hash()
        self.on_done = lambda done: None      # the progress bar's callback (coatimpact.runs.progress)

    def fail(self, idx, reason) -> None:
        for i in idx:
            self.status[i], self.reasons[i] = "failed", reason
        self.log(f"{self.tag} {self.done}/{self.n_runs} FAILED {self.points[idx[0]].name}: {reason}")
        self.on_done(self.done)

    def finish(self, fut, idx) -> None:
        p = self.points[idx[0]]
        self.done += 1
        elapsed = time.perf_counter() - self.t0
        eta = elapsed / self.done * (self.n_runs - self.done)
        try:
            res = fut.result()
        except RemoteCaseError as exc:  # failed on an MPI rank; retried on the next run
            if exc.partial is not None:
                write_point(partial_file(self.directory, p), p, exc.partial, complete=False)
            self.fail(idx, exc.reason)
            return
        except Exception as exc:  # reported; retried on the next run
            self.fail(idx, one_line(exc))
            return
        res["attrs"]["sweep_backend"] = self.backend
        path = case_file(self.directory, p)
        write_point(path, p, res)
        stored, why = check_point(path, p)
        if stored is None:
            self.fail(idx, f"the stored file does not verify: {why}")
            return
        for i in idx:
            self.results[i], self.status[i] = stored, "computed"
        attrs = res["attrs"]
        summary = (f"gamma = {attrs['gamma_final']:.4f}" if "gamma_final" in attrs
                   else f"e = {attrs.get('scalars', {}).get('restitution', float('nan')):.4f}")
        on = f", {attrs['worker']}" if "worker" in attrs else ""
        self.log(f"{self.tag} {self.done}/{self.n_runs} {p.name}: {summary} "
                 f"({attrs.get('timings', {}).get('total', float('nan')):.1f} s, {attrs.get('dofs', '?')} dofs{on})  "
                 f"elapsed {elapsed:.0f} s, ETA {eta:.0f} s")
        self.on_done(self.done)


def _run_mpi(rec: _Recorder, size: int) -> None:
    """The cases on the mpi4py.futures worker ranks, at most `size` at once, in point order. No signal
    handling: mpiexec / srun tear the job down (finished cases are stored; a rerun resumes)."""
    from mpi4py.futures import MPIPoolExecutor
    points, directory = rec.points, rec.directory
    provenance.library_versions()     # import the FEM stack on the root once, before the first result arrives
    queue = deque(rec.runs.values())
    pool = MPIPoolExecutor()
    try:
        in_flight = {}
        while queue or in_flight:
            while queue and len(in_flight) < size:
                idx = queue.popleft()
                in_flight[pool.submit(solve_point_mpi, points[idx[0]], rec.code)] = idx
            finished, _ = wait(in_flight, timeout=1.0, return_when=FIRST_COMPLETED)
            for fut in finished:
                rec.finish(fut, in_flight.pop(fut))
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        _remove_temporaries(directory, points)
        raise
    pool.shutdown(wait=True)


def _run_local(rec: _Recorder, size: int) -> None:
    points, directory, results, status = rec.points, rec.directory, rec.results, rec.status
    provenance.library_versions()     # import (and so initialise) the FEM stack before installing the handlers
    with _StopSignals() as stop:
        received = stop.received
        pool = ProcessPoolExecutor(max_workers=size, mp_context=get_context("spawn"),
                                   initializer=_worker_init, initargs=(os.getpid(),))
        try:
            futures = {}
            with _without_launcher_env():       # the workers start during the submissions
                for idx in rec.runs.values():
                    if received:
                        break
                    p = points[idx[0]]
                    futures[pool.submit(solve_point, p, str(partial_file(directory, p)), rec.code)] = idx
            pending = set(futures)
            while pending and not received:
                finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                for fut in finished:
                    # finished work is stored even if a signal came meanwhile; a worker that died with the
                    # signal (Ctrl-C reaches the whole process group) is not a failed case
                    if received and (fut.cancelled() or fut.exception() is not None):
                        continue
                    rec.finish(fut, futures[fut])
                stop.reassert()
        except BaseException:
            _kill_pool(pool)
            _remove_temporaries(directory, points)
            raise
        if not received:
            pool.shutdown(wait=True)
            return
        _kill_pool(pool)
        _remove_temporaries(directory, points)
        signum = received[0]
        name = signal.Signals(signum).name
        stored = sum(r is not None for r in results)
        message = (f"{rec.tag} interrupted by {name}: {stored}/{len(points)} cases stored "
                   f"({sum(s == 'computed' for s in status)} computed in this run), "
                   f"{len(points) - stored} not stored; rerun the same command to resume")
        rec.log(message)
    if signum == signal.SIGINT:
        # exactly KeyboardInterrupt (not a subclass): uncaught, Python then ends as killed by SIGINT (status 130)
        raise KeyboardInterrupt(message)
    raise SweepTerminated(message)


if under_mpi4py_futures():   # every rank of `python -m mpi4py.futures`: PETSc on COMM_SELF (module docstring)
    use_petsc_comm_self()

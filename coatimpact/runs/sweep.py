"""Resumable FEM sweeps: one checksummed HDF5 file per case, written atomically.

A point is a CoatedPlateCase with StaticSettings (static indentation) or DynamicSettings (impact) and the
discretisation resolved from them (meshing.sizing); it is identified by a hash of the three and of the solver
sources (`coatimpact.runs.provenance.source_hash`), so a change to the FEM code, or to the sizes a run gets,
redoes the case, and an edit to the reduced models or the reports does not. A sweep that is interrupted and
restarted loads the finished files and runs only the rest; a file that is unreadable, truncated, fails its
checksum, is incomplete or belongs to other inputs or code is redone. Points with the same inputs run once. A
diverged impact keeps its partial history in `case_<key>.partial.h5` (attribute complete = False). Cases run on a backend (below) with a progress line and an ETA.

A case's result is the solver's own type (coatimpact.fem.results: an ImpactRun or an IndentationResult), what a
worker sends back and what the store writes (`write_point`: its `to_record()`, with the point's key and label and
the provenance); `SweepOutcome.run(point)` loads it back into that type (`from_record`).

`run_sweep` returns a SweepOutcome: the list of stored records in point order (None = failed) plus which cases were
reused, computed or failed (with the reason) and a one-line summary. This module is the sweeps' public face: the
points, the outcome (coatimpact.runs.outcome, its names imported here), the case files, the case a worker solves
(`solve_point`; on an MPI rank `solve_point_mpi`) and the driver. The backends that run the cases are modules of
their own, and so is the process plumbing they share (coatimpact.runs.processes).

Backends (`run_sweep(..., backend=)`, else the environment variable COATIMPACT_SWEEP_BACKEND, else "auto"):

- "local" (the default): a process pool (spawn) on this machine, `workers` processes (default 2: both cores;
  coatimpact.runs.pool). Workers die with the parent, even on SIGKILL; SIGINT / SIGTERM during a sweep stop it
  cleanly (the finished results are kept) and raise KeyboardInterrupt or coatimpact.runs.pool.SweepTerminated (a
  SystemExit(143)). A rerun resumes.
- "mpi": the worker ranks of an mpi4py.futures job (coatimpact.runs.mpi_sweep),

      mpiexec -n N python -m mpi4py.futures -m coatimpact calibrate --workers W ...

  Rank 0 runs the driver and the store (all as for "local"); ranks 1..N-1 solve cases, each one case at a time
  on MPI.COMM_SELF (`solve_point_mpi`). `workers` caps the cases in flight (default: all N-1 worker ranks).
  Signals are not handled here: mpiexec / srun tear the whole job down, and rerunning the same command resumes.
- "inline": the cases one after another in this process, no pool (`coatimpact fem-check`: a few cases, each with
  its own progress bar, `run_sweep(progress=)`); Ctrl-C raises KeyboardInterrupt from the running case (the
  finished ones are stored).
- "auto": "mpi" when this process is the root of `python -m mpi4py.futures` with at least one worker rank,
  else "local". MPI processes started without mpi4py.futures (`mpiexec -n 4 coatimpact calibrate`) would
  each run the whole sweep: "auto" and "mpi" refuse that with SweepError (saying how to launch).

Importing this module under `python -m mpi4py.futures` initialises PETSc on MPI.COMM_SELF (it imports
coatimpact.runs.mpi_sweep, whose docstring says why); a script run that way must import it before it imports
dolfinx or petsc4py.PETSc. The drivers (calibration.run, verification.fig4) do.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import platform
import shutil
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.runs import mpi_sweep, provenance
from coatimpact.fem.results import ImpactRun, IndentationResult
from coatimpact.runs.outcome import SweepError, SweepOutcome, one_line
from coatimpact.runs.pool import run_inline, run_local
from coatimpact.runs.progress import count_progress
from coatimpact.runs.store import read_record, temporary_path, write_record

try:
    import fcntl
except ImportError:  # non-POSIX: no folder lock
    fcntl = None

#: Sweep backends (see the module docstring).
BACKENDS = ("auto", "local", "mpi", "inline")
#: Environment variable choosing the backend when run_sweep is not given one.
BACKEND_ENV = "COATIMPACT_SWEEP_BACKEND"
#: Local pool size when `workers` is not given (both cores of the reference machine).
LOCAL_WORKERS = 2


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


class SweepBusy(RuntimeError):
    """Another process is running a sweep in the same folder."""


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


def write_point(path: Path, point: SweepPoint, run: ImpactRun | IndentationResult, **extra) -> None:
    """Write a run of `point` (coatimpact.fem.results; a diverged impact's partial history has complete = False)
    atomically: its `to_record()` with the point's key and label and, after the run's own and `extra` (the sweep
    backend), the provenance (coatimpact.runs.provenance)."""
    record = replace(run, key=point.key(), label=point.label,
                     provenance={**run.provenance, **extra, **provenance.provenance()}).to_record()
    complete = record.pop("complete")
    arrays = {k: v for k, v in record.items() if isinstance(v, np.ndarray)}
    write_record(path, arrays, {k: v for k, v in record.items() if k not in arrays}, complete)


def solve_point(point: SweepPoint, partial_path: str | None = None, code: str | None = None,
                on_partial=None, progress=None, fields_dir: str | None = None) -> ImpactRun | IndentationResult:
    """Worker: one FEM run -> its result (coatimpact.fem.results, picklable). `code`: the source hash the parent
    keyed the point with; a worker that imported other sources refuses to run (its result would be mislabelled).
    A diverged impact's partial history (an ImpactRun, complete = False) is written to `partial_path` and/or passed
    to `on_partial`. `progress`, `fields_dir`: the solver's (a progress callback; a folder for the fields)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from coatimpact.fem.dynamic import DynamicSettings, solve_impact
    from coatimpact.fem.static import solve_indentation
    mine = provenance.source_hash()   # the sources as this worker imported them
    if code is not None and mine != code:
        raise SweepError(f"the solver sources changed after the sweep's process hashed them (worker {mine[:12]}, "
                         f"sweep {code[:12]}); rerun in a new process")
    grid = point.resolved()
    if not isinstance(point.settings, DynamicSettings):
        return solve_indentation(point.case, point.settings, grid, progress=progress, fields_dir=fields_dir)

    def keep(run):
        if partial_path:
            write_point(Path(partial_path), point, run)
        if on_partial is not None:
            on_partial(run)
    return solve_impact(point.case, point.settings, grid, progress=progress, on_partial=keep, fields_dir=fields_dir)


def solve_point_mpi(point: SweepPoint, code: str, fields_dir: str | None = None) -> ImpactRun | IndentationResult:
    """MPI worker rank: solve_point on this rank alone (COMM_SELF), nothing written here but the fields (with
    `fields_dir`). A failure comes back as RemoteCaseError with its reason and any partial history; the result's
    provenance names the rank and host (`worker`)."""
    mpi_sweep.use_petsc_comm_self()
    where = f"rank {mpi_sweep.mpi_rank()} on {platform.node()}"
    mine = provenance.source_hash()
    if mine != code:
        raise mpi_sweep.RemoteCaseError(f"SweepError: {where} has other solver sources than the sweep's root "
                                        f"(worker {mine[:12]}, root {code[:12]}): every rank must run the same "
                                        "checkout", None, where)
    partial: list[ImpactRun] = []
    try:
        out = solve_point(point, None, code, on_partial=partial.append, fields_dir=fields_dir)
    except Exception as exc:  # noqa: BLE001  (any failure of the case is reported, like a local one)
        raise mpi_sweep.RemoteCaseError(one_line(exc), partial[-1] if partial else None, where) from None
    return replace(out, provenance={**out.provenance, "worker": where})


# --- the sweep's folder ------------------------------------------------------------------------------------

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


# --- backends -------------------------------------------------------------------------------------------

def resolve_backend(backend: str | None = None) -> str:
    """"local", "mpi" or "inline": `backend`, else $COATIMPACT_SWEEP_BACKEND, else "auto" ("mpi" as the root of
    `python -m mpi4py.futures` with worker ranks, else "local"). ValueError for an unknown name; SweepError for
    "mpi" without worker ranks, and for "auto" / "mpi" in an MPI job started without mpi4py.futures."""
    source = "backend" if backend is not None else f"${BACKEND_ENV}"
    choice = (backend if backend is not None else os.environ.get(BACKEND_ENV, "")).strip().lower() or "auto"
    if choice not in BACKENDS:
        raise ValueError(f"unknown sweep backend {choice!r} ({source}); use one of {', '.join(BACKENDS)}")
    if choice in ("local", "inline"):
        return choice
    launch = "mpiexec -n N python -m mpi4py.futures -m <module> ... (or: ... -m mpi4py.futures <script.py> ...)"
    if not mpi_sweep.under_mpi4py_futures() and (world := mpi_sweep.mpi_world_size()) > 1:
        raise SweepError(f"this process is one of {world} MPI processes started without mpi4py.futures: each would "
                         f"run the whole sweep; launch it as {launch}, or choose backend local")
    ranks = mpi_sweep.mpi_worker_ranks()
    if choice == "mpi" and ranks < 1:
        one = " (this job has one process)" if mpi_sweep.under_mpi4py_futures() else ""
        raise SweepError(f"sweep backend mpi ({source}) needs mpi4py.futures worker ranks: launch as {launch} "
                         f"with N >= 2" + one)
    return "mpi" if ranks > 0 else "local"


def pool_size(backend: str, workers: int | None, n_runs: int) -> tuple[int, str]:
    """(cases run at once, how the log describes it)."""
    if backend == "mpi":
        ranks = mpi_sweep.mpi_worker_ranks()
        n = max(1, min(ranks if workers is None else workers, ranks, n_runs))
        note = f"; {workers} asked for" if workers is not None and workers > ranks else ""
        return n, f"on MPI: {n} of {ranks} worker rank{'s' if ranks > 1 else ''}{note}"
    if backend == "inline":
        return 1, "in this process"
    n = max(1, min(LOCAL_WORKERS if workers is None else workers, n_runs))
    return n, f"in a local pool of {n} worker{'s' if n > 1 else ''}"


def runner(backend: str):
    """The function that runs a sweep's cases on `backend` ("local", "mpi", "inline"): f(recorder, cases at once)."""
    return {"local": run_local, "mpi": mpi_sweep.run_mpi, "inline": run_inline}[backend]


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


@dataclass(frozen=True)
class CaseOptions:
    """How a sweep runs its cases: the backend ("local", "mpi" or "inline"); `progress`, the inline backend's bar per
    case: progress(i, point) (i: the point's index) -> a context manager yielding the solver's progress callback,
    drawn instead of the sweep's own bar of cases (None: that bar); `fields`: each case computed now writes its fields
    (coatimpact.fem.fields) to fem.fields.field_folder(its case file)."""
    backend: str
    progress: object = None
    fields: bool = False


def run_sweep(points: list[SweepPoint], directory: str | Path, workers: int | None = None, log=print,
              backend: str | None = None, progress=None, fields: bool = False) -> SweepOutcome:
    """Run (or resume) a sweep into `directory`; returns a SweepOutcome (the stored results in the order of
    `points`, None = failed, plus reused / computed / failures and a summary line, which is also logged).

    `backend`: "local", "mpi", "inline" or "auto" (None: $COATIMPACT_SWEEP_BACKEND, else "auto"; see the module
    docstring). `workers`: cases run at once (local: processes, default 2; mpi: default all worker ranks; inline:
    one). `progress`, `fields`: CaseOptions (a bar per case is drawn by the inline backend only).

    Local backend: raises KeyboardInterrupt (SIGINT) or coatimpact.runs.pool.SweepTerminated (SIGTERM, exit
    status 143) after a clean stop. Raises SweepBusy if another sweep runs in the same folder, SweepError if the
    backend cannot run here (see resolve_backend)."""
    kind = resolve_backend(backend)
    if kind == "mpi":
        mpi_sweep.use_petsc_comm_self()    # before the store imports the FEM stack (library versions)
    options = CaseOptions(kind, progress if kind == "inline" else None, fields)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    tag = f"[sweep {directory.name}]"
    with _folder_lock(directory):
        _remove_temporaries(directory, points)      # left by a killed run; nothing else writes here now
        states, runs = _stored(points, directory, log, tag)
        todo = sum(len(v) for v in runs.values())
        size, where = pool_size(kind, workers, len(runs))
        stale = _stale_files(directory, points)
        log(f"{tag} {len(points)} cases, {len(points) - todo} already done, {todo} to run"
            + (f" ({where})" if runs else "")
            + (f" ({stale} case files of other inputs or older solver code are ignored)" if stale else ""))
        if runs:
            rec = _Recorder(points, directory, runs, log, tag, states, options)
            bar = (count_progress(f"{tag} cases", len(runs)) if options.progress is None   # drawn on a terminal only
                   else contextlib.nullcontext(lambda done: None))
            with bar as on_done:
                rec.on_done = on_done
                runner(kind)(rec, size)
    outcome = SweepOutcome(directory, points, states.results, states.status, states.reasons, backend=kind,
                           errors=states.errors)
    log(outcome.summary())
    return outcome


@dataclass(frozen=True)
class _PointStates:
    """What a sweep knows of each of its points (index i), filled in as its cases finish: results[i] (the stored run,
    None until there is one), status[i] ("reused", "computed" or "failed"), reasons[i] (why it failed) and errors[i]
    (the exception its case raised, if it raised one)."""
    results: list
    status: list
    reasons: dict
    errors: dict


def _stored(points: list[SweepPoint], directory: Path, log, tag: str) -> tuple[_PointStates, dict[str, list[int]]]:
    """(the states of `points` with those already in the store reused, the runs still to do: key -> the indices of
    the points with those inputs, longest first). A case file that is not accepted is logged and redone."""
    states = _PointStates([None] * len(points), ["failed"] * len(points), {}, {})
    runs: dict[str, list[int]] = {}
    for i, p in enumerate(points):
        path = case_file(directory, p)
        res, why = check_point(path, p)
        if res is not None:
            states.results[i], states.status[i] = res, "reused"
        else:
            runs.setdefault(p.key(), []).append(i)
            if path.exists():
                log(f"{tag} redoing {p.name}: {why}")
    # longest first (LPT): the big cases do not start last and leave the other workers idle at the end
    return states, dict(sorted(runs.items(), key=lambda kv: -cost_hint(points[kv[1][0]])))


def _stale_files(directory: Path, points: list[SweepPoint]) -> int:
    """Case files in `directory` that belong to no point (other inputs or older solver code)."""
    keys = {p.key() for p in points}
    return sum(1 for f in directory.glob("case_*.h5") if not f.name.endswith(".partial.h5")
               and f.stem[len("case_"):] not in keys)


def result_line(run: ImpactRun | IndentationResult) -> str:
    """What a sweep's log says of a computed run: gamma at the last load step, or the impact's restitution."""
    if isinstance(run, IndentationResult):
        return f"gamma = {run.gamma_final:.4f}"
    return f"e = {run.scalars.restitution if run.scalars is not None else float('nan'):.4f}"


class _Recorder:
    """Stores the finished cases of one sweep run (the root/parent side, whatever the backend)."""

    def __init__(self, points, directory, runs, log, tag, states: _PointStates, options: CaseOptions):
        self.points, self.directory, self.runs, self.log, self.tag = points, directory, runs, log, tag
        self.results, self.status, self.reasons, self.errors = states.results, states.status, states.reasons, states.errors
        self.options, self.backend = options, options.backend
        self.t0, self.done, self.n_runs = time.perf_counter(), 0, len(runs)
        self.code = provenance.source_hash()
        self.on_done = lambda done: None      # the progress bar's callback (coatimpact.runs.progress)

    def task(self, idx) -> tuple:
        """What a backend submits for the run of the points `idx`: the worker function and its arguments, as
        (function, *arguments). Locally the worker writes a diverged impact's partial history itself; on MPI it
        sends it back and `finish` writes it here."""
        p = self.points[idx[0]]
        fn = solve_point_mpi if self.backend == "mpi" else solve_point
        if self.options.fields:
            from coatimpact.fem.fields import field_folder
            fn = functools.partial(fn, fields_dir=str(field_folder(case_file(self.directory, p))))
        if self.backend == "mpi":
            return fn, p, self.code
        return fn, p, str(partial_file(self.directory, p)), self.code

    def case_progress(self, idx):
        """The inline backend's bar of the run of the points `idx` (CaseOptions.progress; none for a point the sizing
        refused, which fails before it starts): a context manager yielding the solver's callback or None."""
        p = self.points[idx[0]]
        if self.options.progress is None or p.refusal:
            return contextlib.nullcontext()
        return self.options.progress(idx[0], p)

    def remove_temporaries(self) -> None:
        """Remove the temporary files of this sweep's case files (a stopped run's half-written ones)."""
        _remove_temporaries(self.directory, self.points)

    def fail(self, idx, reason, exc: BaseException | None = None) -> None:
        for i in idx:
            self.status[i], self.reasons[i] = "failed", reason
            if exc is not None:
                self.errors[i] = exc
        self.log(f"{self.tag} {self.done}/{self.n_runs} FAILED {self.points[idx[0]].name}: {reason}")
        self.on_done(self.done)

    def finish(self, fut, idx) -> None:
        p = self.points[idx[0]]
        self.done += 1
        elapsed = time.perf_counter() - self.t0
        eta = elapsed / self.done * (self.n_runs - self.done)
        try:
            res = fut.result()
        except mpi_sweep.RemoteCaseError as exc:  # failed on an MPI rank; retried on the next run
            if exc.partial is not None:
                write_point(partial_file(self.directory, p), p, exc.partial)
            self.fail(idx, exc.reason, exc)
            return
        except Exception as exc:  # reported; retried on the next run
            self.fail(idx, one_line(exc), exc)
            return
        path = case_file(self.directory, p)
        write_point(path, p, res, sweep_backend=self.backend)
        stored, why = check_point(path, p)
        if stored is None:
            self.fail(idx, f"the stored file does not verify: {why}")
            return
        for i in idx:
            self.results[i], self.status[i] = stored, "computed"
        on = f", {res.provenance['worker']}" if "worker" in res.provenance else ""
        self.log(f"{self.tag} {self.done}/{self.n_runs} {p.name}: {result_line(res)} "
                 f"({res.timings.get('total', float('nan')):.1f} s, {res.dofs if res.dofs is not None else '?'} dofs{on})"
                 f"  elapsed {elapsed:.0f} s, ETA {eta:.0f} s")
        self.on_done(self.done)

"""Resumable FEM sweeps: one checksummed HDF5 file per case, written atomically.

A point is a CoatedPlateCase with StaticSettings (static indentation) or DynamicSettings (impact) and the
discretisation resolved from them (meshing.sizing); it is identified by a hash of the three and of the solver
sources (`coatimpact.runs.provenance.source_hash`), so a change to the FEM code, or to the sizes a run gets,
redoes the case, and an edit to the reduced models or the reports does not. A sweep that is interrupted and
restarted loads the finished files and runs only the rest; a file that is unreadable, truncated, fails its
checksum, is incomplete or belongs to other inputs or code is redone. Points with the same inputs run once. A
diverged impact keeps its partial history in `case_<key>.partial.h5` (attribute complete = False). Cases run on a backend (below) with a progress line and an ETA.

`run_sweep` returns a SweepOutcome: the list of results in point order (None = failed) plus which cases were
reused, computed or failed (with the reason) and a one-line summary. This module is the sweeps' public face: the
points, the outcome, the case files, the case a worker solves (`solve_point`; on an MPI rank `solve_point_mpi`)
and the driver. The backends that run the cases are modules of their own, and so is the process plumbing they
share (coatimpact.runs.processes).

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
- "auto": "mpi" when this process is the root of `python -m mpi4py.futures` with at least one worker rank,
  else "local". MPI processes started without mpi4py.futures (`mpiexec -n 4 coatimpact calibrate`) would
  each run the whole sweep: "auto" and "mpi" refuse that with SweepError (saying how to launch).

Importing this module under `python -m mpi4py.futures` initialises PETSc on MPI.COMM_SELF (it imports
coatimpact.runs.mpi_sweep, whose docstring says why); a script run that way must import it before it imports
dolfinx or petsc4py.PETSc. The drivers (calibration.run, verification.fig4) do.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
import platform
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.runs import mpi_sweep, provenance
from coatimpact.runs.pool import run_local
from coatimpact.runs.progress import count_progress
from coatimpact.runs.records import StoredImpact, StoredIndentation, load_run
from coatimpact.runs.store import read_record, temporary_path, write_record

try:
    import fcntl
except ImportError:  # non-POSIX: no folder lock
    fcntl = None

#: Sweep backends (see the module docstring).
BACKENDS = ("auto", "local", "mpi")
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


class SweepError(RuntimeError):
    """A sweep that could not produce results; `failures` lists (label, reason)."""

    def __init__(self, message: str, failures: list[tuple[str, str]] = ()):
        super().__init__(message)
        self.failures = list(failures)


class SweepBusy(RuntimeError):
    """Another process is running a sweep in the same folder."""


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


def solve_point_mpi(point: SweepPoint, code: str) -> dict:
    """MPI worker rank: solve_point on this rank alone (COMM_SELF), nothing written here. A failure comes back
    as RemoteCaseError with its reason and any partial history; the result names the rank and host."""
    mpi_sweep.use_petsc_comm_self()
    where = f"rank {mpi_sweep.mpi_rank()} on {platform.node()}"
    mine = provenance.source_hash()
    if mine != code:
        raise mpi_sweep.RemoteCaseError(f"SweepError: {where} has other solver sources than the sweep's root "
                                        f"(worker {mine[:12]}, root {code[:12]}): every rank must run the same "
                                        "checkout", None, where)
    partial: list[dict] = []
    try:
        out = solve_point(point, None, code, on_partial=partial.append)
    except Exception as exc:  # noqa: BLE001  (any failure of the case is reported, like a local one)
        raise mpi_sweep.RemoteCaseError(one_line(exc), partial[-1] if partial else None, where) from None
    out["attrs"]["worker"] = where
    return out


def dynamic_record(run) -> dict:
    return dict(arrays=dict(run.history), attrs=dict(scalars=run.scalars, info=run.info, dofs=run.info["dofs"],
                                                     timings=run.info["timings"]))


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
    n = max(1, min(LOCAL_WORKERS if workers is None else workers, n_runs))
    return n, f"in a local pool of {n} worker{'s' if n > 1 else ''}"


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

    Local backend: raises KeyboardInterrupt (SIGINT) or coatimpact.runs.pool.SweepTerminated (SIGTERM, exit
    status 143) after a clean stop. Raises SweepBusy if another sweep runs in the same folder, SweepError if the
    backend cannot run here (see resolve_backend)."""
    kind = resolve_backend(backend)
    if kind == "mpi":
        mpi_sweep.use_petsc_comm_self()    # before the store imports the FEM stack (library versions)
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
                (mpi_sweep.run_mpi if kind == "mpi" else run_local)(rec, size)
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

    def task(self, idx) -> tuple:
        """What a backend submits for the run of the points `idx`: the worker function and its arguments, as
        (function, *arguments). Locally the worker writes a diverged impact's partial history itself; on MPI it
        sends it back and `finish` writes it here."""
        p = self.points[idx[0]]
        if self.backend == "mpi":
            return solve_point_mpi, p, self.code
        return solve_point, p, str(partial_file(self.directory, p)), self.code

    def remove_temporaries(self) -> None:
        """Remove the temporary files of this sweep's case files (a stopped run's half-written ones)."""
        _remove_temporaries(self.directory, self.points)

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
        except mpi_sweep.RemoteCaseError as exc:  # failed on an MPI rank; retried on the next run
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

"""Resumable FEM sweeps: one checksummed HDF5 file per case, written atomically.

A point is a CoatedPlateCase with StaticSettings (static indentation) or DynamicSettings (impact); it is
identified by a hash of both and of the solver sources (store.source_hash), so a change to the FEM code redoes
the case. A sweep that is interrupted and restarted loads the finished files and runs only the rest; a file that
is unreadable, truncated, fails its checksum, is incomplete or belongs to other inputs or code is redone. Points
with the same inputs run once. A diverged impact keeps its partial history in `case_<key>.partial.h5`
(attribute complete = False). Cases run in a process pool (spawn; default: both cores) with a progress line and
an ETA.

Workers die with the parent, even on SIGKILL (Linux PR_SET_PDEATHSIG, plus a thread that watches the parent
pid). SIGINT / SIGTERM during a sweep: the finished results are kept, pending cases are cancelled, the workers
are killed, temporary files are removed, one line is logged, and KeyboardInterrupt (uncaught: Python ends as
killed by SIGINT, shell status 130) or SweepTerminated (a SystemExit(143)) is raised. A rerun resumes.

`run_sweep` returns a SweepOutcome: the list of results in point order (None = failed) plus which cases were
reused, computed or failed (with the reason) and a one-line summary.
"""
from __future__ import annotations

import contextlib
import ctypes
import hashlib
import json
import os
import signal
import sys
import threading
import time
from collections.abc import Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

from analytic.case import CoatedPlateCase
from verification import store
from verification.store import provenance, read_record, temporary_path, write_record

try:
    import fcntl
except ImportError:  # non-POSIX: no folder lock
    fcntl = None

#: Exit status of a process stopped by SIGTERM during a sweep (128 + 15).
SIGTERM_EXIT_CODE = 128 + signal.SIGTERM
#: How often (s) a worker's fallback watchdog checks that its parent is alive.
PARENT_POLL_INTERVAL = 0.5


@dataclass(frozen=True)
class SweepPoint:
    case: CoatedPlateCase
    settings: object          # fem.static.StaticSettings or fem.dynamic.DynamicSettings
    label: str = ""

    @property
    def kind(self) -> str:
        return type(self.settings).__name__

    def key(self) -> str:
        # the settings classes have different fields, so case + settings + solver code identify the run
        blob = json.dumps({"case": self.case.as_dict(), "settings": self.settings.as_dict(),
                           "code": store.source_hash()}, sort_keys=True, default=str)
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


def _short_revision(rev) -> str:
    rev = str(rev)
    base, plus, rest = rev.partition("+")
    return (base[:12] if len(base) == 40 else base) + plus + rest


class SweepOutcome(Sequence):
    """The results of a sweep in the order of its points (None = failed), as a read-only list, plus:

    status[i]   "reused" (loaded from the store), "computed" (run now) or "failed"
    failures    [(label, reason)] in point order; reason = "ExceptionType: first line of the message"
    reused      labels of the points loaded from the store; computed: labels of the points run now
    revisions   label -> code_revision of the stored run (reused and computed points)
    all_failed  True if the sweep has points and every one failed
    summary()   one line, e.g. "sweep runs: 12 cases, 8 reused (revision abc123), 3 computed, 1 FAILED: a: reason"
    """

    def __init__(self, directory: str | Path, points: list[SweepPoint], results: list[dict | None],
                 status: list[str], reasons: dict[int, str]):
        if not (len(points) == len(results) == len(status)):
            raise ValueError("points, results and status must have the same length")
        self.directory = Path(directory)
        self.points = list(points)
        self.results = list(results)
        self.status = list(status)
        self._reasons = dict(reasons)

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
        revs = sorted({_short_revision(self.revisions[label]) for label in self.reused})
        reused = f"{len(self.reused)} reused" + (f" (revision{'s' if len(revs) > 1 else ''} {', '.join(revs)})"
                                                 if revs else "")
        failed = f"{len(self.failures)} FAILED: {details}" if self.failures else "0 failed"
        return f"sweep {name}: {n} cases, {reused}, {len(self.computed)} computed, {failed}"

    def raise_if_all_failed(self) -> "SweepOutcome":
        """Raise SweepError(summary line) if every point failed; otherwise return the outcome."""
        if self.all_failed:
            raise SweepError(self.summary(), self.failures)
        return self


def case_file(directory: Path, point: SweepPoint) -> Path:
    return Path(directory) / f"case_{point.key()}.h5"


def partial_file(directory: Path, point: SweepPoint) -> Path:
    return Path(directory) / f"case_{point.key()}.partial.h5"


def check_point(path: Path, point: SweepPoint | None = None) -> tuple[dict | None, str]:
    """(stored result, "ok") or (None, why it is not accepted). With `point`, the file must be for its inputs
    and for the current solver code."""
    expect = None if point is None else {"key": point.key(), "code_source_hash": store.source_hash()}
    return read_record(path, expect)


def load_point(path: Path, point: SweepPoint | None = None) -> dict | None:
    """The stored result (datasets and attributes), or None if missing, unreadable, corrupt (checksum),
    incomplete, or for other inputs or other solver code."""
    return check_point(path, point)[0]


def load_partial(directory: Path, point: SweepPoint) -> dict | None:
    """The partial history a diverged impact of `point` left (`case_<key>.partial.h5`, complete = False), if any."""
    expect = {"key": point.key(), "code_source_hash": store.source_hash()}
    return read_record(partial_file(directory, point), expect, allow_incomplete=True)[0]


def write_point(path: Path, point: SweepPoint, result: dict, complete: bool = True) -> None:
    """Write a result ({"arrays": ..., "attrs": ...}) with the point's inputs and provenance, atomically."""
    write_record(path, result["arrays"],
                 {"key": point.key(), "label": point.label, "kind": point.kind, "case": point.case.as_dict(),
                  "settings": point.settings.as_dict(), **result["attrs"], **provenance()}, complete)


def solve_point(point: SweepPoint, partial_path: str | None = None, code: str | None = None) -> dict:
    """Worker: one FEM run -> plain dict of arrays and metadata (picklable). `code`: the source hash the parent
    keyed the point with; a worker that imported other sources refuses to run (its result would be mislabelled)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from fem.dynamic import DynamicSettings, solve_impact
    from fem.static import solve_indentation
    mine = store.source_hash()   # the sources as this worker imported them
    if code is not None and mine != code:
        raise SweepError(f"the solver sources changed after the sweep's process hashed them (worker {mine[:12]}, "
                         f"sweep {code[:12]}); rerun in a new process")
    if isinstance(point.settings, DynamicSettings):
        def keep(run):
            if partial_path:
                write_point(Path(partial_path), point, dynamic_record(run), complete=False)
        out = dynamic_record(solve_impact(point.case, point.settings, on_partial=keep))
    else:
        out = solve_indentation(point.case, point.settings).record()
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


# --- the sweep ---------------------------------------------------------------------------------------------

def run_sweep(points: list[SweepPoint], directory: str | Path, workers: int = 2, log=print) -> SweepOutcome:
    """Run (or resume) a sweep into `directory`; returns a SweepOutcome (the stored results in the order of
    `points`, None = failed, plus reused / computed / failures and a summary line, which is also logged).

    Raises KeyboardInterrupt (SIGINT) or SweepTerminated (SIGTERM, exit status 143) after a clean stop, and
    SweepBusy if another sweep runs in the same folder."""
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
        keys = {p.key() for p in points}
        stale = sum(1 for f in directory.glob("case_*.h5") if not f.name.endswith(".partial.h5")
                    and f.stem[len("case_"):] not in keys)
        todo = sum(len(v) for v in runs.values())
        log(f"{tag} {len(points)} cases, {len(points) - todo} already done, {todo} to run"
            + (f" ({stale} case files of other inputs or older solver code are ignored)" if stale else ""))
        if runs:
            _run_pool(points, directory, runs, workers, log, tag, results, status, reasons)
    outcome = SweepOutcome(directory, points, results, status, reasons)
    log(outcome.summary())
    return outcome


def _run_pool(points, directory, runs, workers, log, tag, results, status, reasons) -> None:
    t0, done, n_runs = time.perf_counter(), 0, len(runs)
    parent_code = store.source_hash()

    def fail(idx, reason):
        for i in idx:
            status[i], reasons[i] = "failed", reason

    def finish(fut, idx):
        nonlocal done
        p = points[idx[0]]
        done += 1
        elapsed = time.perf_counter() - t0
        eta = elapsed / done * (n_runs - done)
        try:
            res = fut.result()
        except Exception as exc:  # reported; retried on the next run
            fail(idx, one_line(exc))
            log(f"{tag} {done}/{n_runs} FAILED {p.name}: {reasons[idx[0]]}")
            return
        path = case_file(directory, p)
        write_point(path, p, res)
        stored, why = check_point(path, p)
        if stored is None:
            fail(idx, f"the stored file does not verify: {why}")
            log(f"{tag} {done}/{n_runs} FAILED {p.name}: {reasons[idx[0]]}")
            return
        for i in idx:
            results[i], status[i] = stored, "computed"
        attrs = res["attrs"]
        summary = (f"gamma = {attrs['gamma_final']:.4f}" if "gamma_final" in attrs
                   else f"e = {attrs.get('scalars', {}).get('restitution', float('nan')):.4f}")
        log(f"{tag} {done}/{n_runs} {p.name}: {summary} "
            f"({attrs.get('timings', {}).get('total', float('nan')):.1f} s, {attrs.get('dofs', '?')} dofs)  "
            f"elapsed {elapsed:.0f} s, ETA {eta:.0f} s")

    store.library_versions()     # import (and so initialise) the FEM stack before installing the handlers
    with _StopSignals() as stop:
        received = stop.received
        pool = ProcessPoolExecutor(max_workers=max(1, min(workers, n_runs)), mp_context=get_context("spawn"),
                                   initializer=_worker_init, initargs=(os.getpid(),))
        try:
            futures = {}
            for idx in runs.values():
                if received:
                    break
                p = points[idx[0]]
                futures[pool.submit(solve_point, p, str(partial_file(directory, p)), parent_code)] = idx
            pending = set(futures)
            while pending and not received:
                finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                for fut in finished:
                    # finished work is stored even if a signal came meanwhile; a worker that died with the
                    # signal (Ctrl-C reaches the whole process group) is not a failed case
                    if received and (fut.cancelled() or fut.exception() is not None):
                        continue
                    finish(fut, futures[fut])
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
        message = (f"{tag} interrupted by {name}: {stored}/{len(points)} cases stored "
                   f"({sum(s == 'computed' for s in status)} computed in this run), "
                   f"{len(points) - stored} not stored; rerun the same command to resume")
        log(message)
    if signum == signal.SIGINT:
        # exactly KeyboardInterrupt (not a subclass): uncaught, Python then ends as killed by SIGINT (status 130)
        raise KeyboardInterrupt(message)
    raise SweepTerminated(message)

"""A sweep's cases in a local process pool (the "local" backend of coatimpact.runs.sweep.run_sweep, its default), or
one after another in this process (`run_inline`, the "inline" backend).

`run_local` runs the cases in a process pool (spawn) on this machine, `size` processes. Workers die with the
parent, even on SIGKILL (coatimpact.runs.processes: Linux PR_SET_PDEATHSIG, plus a thread that watches the parent
pid). SIGINT / SIGTERM during a sweep: the finished results are kept, pending cases are cancelled, the workers are
killed, temporary files are removed, one line is logged, and KeyboardInterrupt (uncaught: Python ends as killed by
SIGINT, shell status 130) or `SweepTerminated` (a SystemExit(143)) is raised. A rerun resumes. Started inside an
MPI job, the pool's workers are started without the launcher's variables (PMI_*, ...), so each initialises MPI as
a singleton instead of failing to join the job.
"""
from __future__ import annotations

import os
import signal
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from multiprocessing import get_context

from coatimpact.runs import provenance
from coatimpact.runs.processes import StopSignals, kill_pool, without_launcher_env, worker_init

#: Exit status of a process stopped by SIGTERM during a sweep (128 + 15).
SIGTERM_EXIT_CODE = 128 + signal.SIGTERM


class SweepTerminated(SystemExit):
    """SIGTERM during a sweep (finished cases are stored; a rerun resumes). Exit status 143."""

    def __init__(self, message: str):
        super().__init__(SIGTERM_EXIT_CODE)
        self.message = message

    def __str__(self) -> str:
        return self.message


def run_local(rec, size: int) -> None:
    """The cases in a pool of `size` spawned worker processes, stopped cleanly by SIGINT / SIGTERM (module
    docstring). `rec`: the sweep's recorder (coatimpact.runs.sweep), which names each run's task (`rec.task`),
    stores what comes back (`rec.finish`) and removes the temporaries of a stopped run (`rec.remove_temporaries`)."""
    points, results, status = rec.points, rec.results, rec.status
    provenance.library_versions()     # import (and so initialise) the FEM stack before installing the handlers
    with StopSignals() as stop:
        received = stop.received
        pool = ProcessPoolExecutor(max_workers=size, mp_context=get_context("spawn"),
                                   initializer=worker_init, initargs=(os.getpid(),))
        try:
            futures = {}
            with without_launcher_env():       # the workers start during the submissions
                for idx in rec.runs.values():
                    if received:
                        break
                    futures[pool.submit(*rec.task(idx))] = idx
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
            kill_pool(pool)
            rec.remove_temporaries()
            raise
        if not received:
            pool.shutdown(wait=True)
            return
        kill_pool(pool)
        rec.remove_temporaries()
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


def run_inline(rec, size: int = 1) -> None:
    """The cases one after another in this process (`size` is ignored): each run by the task `rec.task` names,
    inside `rec.case_progress` (its bar, whose callback goes to the solver), and handed to `rec.finish` as a
    finished future, as a pool's would be (a case's exception kept with its traceback). No signal handlers of its
    own: Ctrl-C raises KeyboardInterrupt from the running case; the cases finished before it are stored, the
    temporaries removed."""
    try:
        for idx in rec.runs.values():
            fn, *args = rec.task(idx)
            fut = Future()
            try:
                with rec.case_progress(idx) as bar:
                    result = fn(*args, progress=bar)
            except Exception as exc:  # noqa: BLE001  (a failed case, reported as a worker's would be)
                fut.set_exception(exc)
            else:
                fut.set_result(result)
            rec.finish(fut, idx)
    except BaseException:
        rec.remove_temporaries()
        raise

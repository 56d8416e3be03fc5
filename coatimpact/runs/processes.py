"""Process plumbing of the sweeps: children that do not outlive their parent, stop signals that only record
themselves, and a child's environment outside an MPI launcher's job.

- `set_parent_death_signal`, `watch_parent`: a process ends with its parent, even on SIGKILL (Linux
  PR_SET_PDEATHSIG, and a thread watching the parent pid where that is unavailable); `worker_init` sets both up
  in a local pool's worker (coatimpact.runs.pool), and bench/'s timing children use the first as `preexec_fn`;
- `kill_pool`: a process pool's workers killed and reaped;
- `StopSignals`: within, SIGINT / SIGTERM are recorded, not acted on (the local pool stops cleanly after them);
- `without_launcher_env`: within, os.environ holds none of the variables an MPI launcher gives its ranks, so a
  process started meanwhile initialises MPI as a singleton instead of joining the launcher's job.
"""
from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor

#: How often (s) a worker's fallback watchdog checks that its parent is alive.
PARENT_POLL_INTERVAL = 0.5
#: Prefixes of the variables an MPI launcher sets for its ranks (MPICH hydra, Slurm PMI/PMI2/PMIx, Open MPI).
LAUNCHER_ENV_PREFIXES = ("PMI_", "PMI2_", "PMIX_", "HYDI_", "MPI_LOCALNRANKS", "MPI_LOCALRANKID",
                         "OMPI_COMM_WORLD_", "OMPI_UNIVERSE_SIZE", "OMPI_FIRST_RANKS")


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


def worker_init(parent_pid: int) -> None:
    """A local pool worker's initializer: interrupts ignored, and the worker dies with `parent_pid`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # the parent decides what an interrupt means
    set_parent_death_signal(signal.SIGKILL)
    if os.getppid() != parent_pid:                 # the parent died before the death signal was set
        os._exit(1)
    watch_parent(parent_pid)


def kill_pool(pool: ProcessPoolExecutor) -> None:
    """Kill the worker processes of a concurrent.futures.ProcessPoolExecutor, cancel its pending work and reap
    the workers (at most 5 s each)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for p in procs:
        with contextlib.suppress(Exception):
            p.kill()
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        with contextlib.suppress(Exception):
            p.join(timeout=5)


# --- stop signals ------------------------------------------------------------------------------------------

class StopSignals:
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


# --- the MPI launcher's environment ------------------------------------------------------------------------

def launched_by_mpi() -> bool:
    """Whether an MPI launcher started this process (its variables are set)."""
    return any(k.startswith(LAUNCHER_ENV_PREFIXES) for k in os.environ)


@contextlib.contextmanager
def without_launcher_env():
    """Within: os.environ without the variables an MPI launcher gives its ranks (nothing changes outside an MPI
    job). A local pool worker started meanwhile would otherwise join the launcher's job as a duplicate rank when
    the FEM stack initialises MPI (MPICH: "PMI_Init returned -1", a broken pool); without them it is a singleton."""
    saved = {k: os.environ.pop(k) for k in list(os.environ) if k.startswith(LAUNCHER_ENV_PREFIXES)}
    try:
        yield
    finally:
        os.environ.update(saved)

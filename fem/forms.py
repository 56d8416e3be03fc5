"""Compiling UFL forms: the project's one way to dolfinx's JIT, with its options and under its lock.

- A cold JIT cache shared by several processes (a sweep's workers on a fresh machine): the project's processes
  compile one at a time, under one advisory lock in the cache folder (below). Whoever else waits for a form in
  compilation (a parallel run's other ranks, another program on the same cache) waits in FFCx: `timeout`
  one-second polls (10 by default), then the case fails; a logarithmic-strain tangent takes longer than that to
  compile on a loaded 2-core machine, so the wait here is JIT_TIMEOUT.
- An interrupted compilation (Ctrl-C, SIGTERM, a killed sweep) leaves FFCx's placeholder `<module>.c` without its
  `<module>.c.cached`, and every later process needing that form would wait JIT_TIMEOUT for a compilation that
  never ends. The lock is a `flock`, which the system releases when its holder dies (SIGKILL included); whoever
  holds it knows no other project process is compiling, and first moves such placeholders aside as FFCx does with
  a failed compilation (`.c.failed`). In a parallel run only rank 0 compiles (dolfinx's `mpi_jit_decorator`), so
  only rank 0 takes the lock.
- Python's recursion limit: UFL's derivative passes recurse once per level of the expression tree; the deepest
  forms here (the logarithmic-strain models, `fem.elasticity`) need about 420 frames. A RecursionError raised
  inside UFL carries UFL expressions as its frames' arguments, and a traceback printer formatting their repr can
  take minutes and gigabytes, so it is replaced by a short error without those frames.
"""
from __future__ import annotations

import fcntl
import sys
from contextlib import contextmanager
from pathlib import Path

#: Seconds a process waits for another one's compilation of the same form (FFCx's `timeout`).
JIT_TIMEOUT = 600
JIT_OPTIONS = {"timeout": JIT_TIMEOUT}


def jit_options(extra: dict | None = None) -> dict:
    """The project's JIT options, updated with `extra` (e.g. a cache_dir)."""
    return {**JIT_OPTIONS, **(extra or {})}


#: The lock file in the JIT cache folder.
LOCK_NAME = "coatimpact-jit.lock"


def stale_placeholders(cache_dir: Path) -> list[Path]:
    """FFCx's placeholders without a finished compilation (`<module>.c` and no `<module>.c.cached`)."""
    return sorted(c for c in Path(cache_dir).glob("*.c") if not c.with_suffix(".c.cached").exists())


@contextmanager
def jit_lock(cache_dir: Path, rank: int = 0):
    """Hold the cache folder's compilation lock (rank 0 only) after moving the stale placeholders aside."""
    if rank != 0:
        yield
        return
    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    with open(cache_dir / LOCK_NAME, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            for c in stale_placeholders(cache_dir):
                c.replace(c.with_suffix(".c.failed"))
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _mesh_comm(ufl_object):
    """The communicator of the first mesh in a UFL form, expression or (nested) list of them; None without one."""
    import ufl
    if ufl_object is None:
        return None
    if isinstance(ufl_object, (list, tuple)):
        return next((c for c in map(_mesh_comm, ufl_object) if c is not None), None)
    domains = ufl_object.ufl_domains() if isinstance(ufl_object, ufl.Form) else ufl.domain.extract_domains(ufl_object)
    return next((d.ufl_cargo().comm for d in domains if d.ufl_cargo() is not None), None)


@contextmanager
def compiling(ufl_object, extra_jit_options: dict | None = None):
    """The project's JIT options (updated with `extra_jit_options`), yielded under the cache folder's lock: the
    context for every call that compiles `ufl_object` (a form, an expression, a list of them)."""
    from dolfinx import jit
    options = jit_options(extra_jit_options)
    comm = _mesh_comm(ufl_object)
    with jit_lock(jit.get_options(options)["cache_dir"], comm.rank if comm is not None else 0):
        yield options


def compile_form(form, what: str = "form", kinematics: str | None = None, extra_jit_options: dict | None = None):
    """dolfinx.fem.form(form) with the project's JIT options (updated with `extra_jit_options`: the tests compile in
    a fresh cache_dir, where a warm cache would skip UFL's processing), under the cache folder's lock; a
    RuntimeError of one line if UFL runs out of stack."""
    from dolfinx import fem
    try:
        with compiling(form, extra_jit_options) as options:
            return fem.form(form, jit_options=options)
    except RecursionError:
        pass
    model = f" of kinematics {kinematics!r}" if kinematics else ""
    raise RuntimeError(f"compiling the {what} form{model} exceeded Python's recursion limit "
                       f"({sys.getrecursionlimit()} frames); call it from a shallower stack or raise the limit "
                       f"(sys.setrecursionlimit)") from None


def compile_expression(expr, points):
    """dolfinx.fem.Expression(expr, points) with the project's JIT options, under the cache folder's lock."""
    from dolfinx import fem
    with compiling(expr) as options:
        return fem.Expression(expr, points, jit_options=options)

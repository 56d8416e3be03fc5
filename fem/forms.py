"""Compiling UFL forms: the project's one call to dolfinx.fem.form, with its JIT options.

- A cold JIT cache shared by several processes (a sweep's workers on a fresh machine): the first process to
  need a form compiles it, the others wait for it. FFCx waits `timeout` one-second polls (10 by default) and then
  fails the case; a logarithmic-strain tangent takes longer than that to compile on a loaded 2-core machine, so
  the wait here is JIT_TIMEOUT.
- Python's recursion limit: UFL's derivative passes recurse once per level of the expression tree; the deepest
  forms here (the logarithmic-strain models, `fem.elasticity`) need about 420 frames. A RecursionError raised
  inside UFL carries UFL expressions as its frames' arguments, and a traceback printer formatting their repr can
  take minutes and gigabytes, so it is replaced by a short error without those frames.
"""
from __future__ import annotations

import sys

#: Seconds a process waits for another one's compilation of the same form (FFCx's `timeout`).
JIT_TIMEOUT = 600
JIT_OPTIONS = {"timeout": JIT_TIMEOUT}


def jit_options(extra: dict | None = None) -> dict:
    """The project's JIT options, updated with `extra` (e.g. a cache_dir)."""
    return {**JIT_OPTIONS, **(extra or {})}


def compile_form(form, what: str = "form", kinematics: str | None = None, extra_jit_options: dict | None = None):
    """dolfinx.fem.form(form) with the project's JIT options (updated with `extra_jit_options`: the tests compile in
    a fresh cache_dir, where a warm cache would skip UFL's processing); a RuntimeError of one line if UFL runs out
    of stack."""
    from dolfinx import fem
    try:
        return fem.form(form, jit_options=jit_options(extra_jit_options))
    except RecursionError:
        pass
    model = f" of kinematics {kinematics!r}" if kinematics else ""
    raise RuntimeError(f"compiling the {what} form{model} exceeded Python's recursion limit "
                       f"({sys.getrecursionlimit()} frames); call it from a shallower stack or raise the limit "
                       f"(sys.setrecursionlimit)") from None


def compile_expression(expr, points):
    """dolfinx.fem.Expression(expr, points) with the project's JIT options."""
    from dolfinx import fem
    return fem.Expression(expr, points, jit_options=jit_options())

"""Progress bars for the long jobs (rich): FEM time steps and load steps, sweep cases with an ETA.

On a terminal a bar is drawn on stderr; when stderr is not a terminal (CI logs, pipes) nothing is drawn,
as rich does by default, so logs stay quiet. Each helper is a context manager yielding the callback the
solvers take (`fem.dynamic.solve_impact(progress=...)`, `fem.static.solve_indentation(progress=...)`).
"""
from __future__ import annotations

import contextlib

from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from coatimpact.meshing.sizing import theory_scales


def console() -> Console:
    return Console(stderr=True)


def _progress(*columns) -> Progress:
    c = console()
    return Progress(TextColumn("{task.description}"), BarColumn(), *columns, TimeElapsedColumn(),
                    TextColumn("ETA"), TimeRemainingColumn(), console=c, disable=not c.is_terminal, transient=False)


@contextlib.contextmanager
def impact_progress(description: str, case, settings):
    """A bar over simulated time for one impact: the total is the predicted end (contact duration of the
    model's scales times (1 + tail_factor)); the callback takes (t [s], contact force [N])."""
    tt = settings.time_scale or theory_scales(case)["tt"]
    total = tt * (1.0 + settings.tail_factor)
    with _progress(TextColumn("t = {task.fields[t_us]:.3g} us, F = {task.fields[force]:.3g} N")) as bar:
        task = bar.add_task(escape(description), total=total, t_us=0.0, force=0.0)

        def update(t, force):
            bar.update(task, completed=min(t, total), t_us=t * 1e6, force=force)
        yield update
        bar.update(task, completed=total)


@contextlib.contextmanager
def count_progress(description: str, total: int):
    """A bar over `total` items (load steps, sweep cases); the callback takes the number done so far."""
    with _progress(MofNCompleteColumn()) as bar:
        task = bar.add_task(escape(description), total=total)

        def update(done: int):
            bar.update(task, completed=done)
        yield update

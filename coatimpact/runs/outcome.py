"""A sweep's outcome (coatimpact.runs.sweep.run_sweep): its stored records in point order and the runs they load
into, which cases were reused, computed or failed and why, and its one-line summary; the sweep's error type.

`SweepOutcome.run(point)` is the point's stored run as the solver's own type (coatimpact.fem.results: an ImpactRun
or an IndentationResult, `from_record` of its record), found by its store key.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from coatimpact.fem.results import ImpactRun, IndentationResult, load_run
from coatimpact.runs import provenance


class SweepError(RuntimeError):
    """A sweep that could not produce results; `failures` lists (label, reason)."""

    def __init__(self, message: str, failures: list[tuple[str, str]] = ()):
        super().__init__(message)
        self.failures = list(failures)


def one_line(exc: BaseException, limit: int = 300) -> str:
    """`Type: first line of the message` (at most `limit` characters)."""
    text = str(exc).strip()
    line = text.splitlines()[0] if text else ""
    out = f"{type(exc).__name__}: {line}" if line else type(exc).__name__
    return out if len(out) <= limit else out[:limit - 3] + "..."


class SweepOutcome(Sequence):
    """The results of a sweep in the order of its points (coatimpact.runs.sweep.SweepPoint; None = failed): each
    point's stored record (coatimpact.runs.store.read_record), as a read-only list, plus:

    status[i]   "reused" (loaded from the store), "computed" (run now) or "failed"
    failures    [(label, reason)] in point order; reason = "ExceptionType: first line of the message"
    errors      index -> the exception a failed case raised (inline: with its traceback; raise_first_failure)
    reused      labels of the points loaded from the store; computed: labels of the points run now
    revisions   label -> code_revision of the stored run (reused and computed points)
    all_failed  True if the sweep has points and every one failed
    backend     "local", "mpi" or "inline": where the cases of this run were (or would have been) computed
    summary()   one line, e.g. "sweep runs: 12 cases, 8 reused (revision abc123), 3 computed, 1 FAILED: a: reason"
    run(point)  the stored run of a point (coatimpact.fem.results: ImpactRun or IndentationResult), found by its
                store key; stored(i): of the i-th point; runs(): all of them, in point order
    """

    def __init__(self, directory: str | Path, points: list, results: list[dict | None],
                 status: list[str], reasons: dict[int, str], backend: str = "local", errors: dict | None = None):
        if not (len(points) == len(results) == len(status)):
            raise ValueError("points, results and status must have the same length")
        self.directory = Path(directory)
        self.backend = backend
        self.points = list(points)
        self.results = list(results)
        self.status = list(status)
        self._reasons = dict(reasons)
        self.errors = dict(errors or {})
        self._index: dict[str, int] | None = None     # store key -> the first point with it (`run`)
        self._typed: dict[int, ImpactRun | IndentationResult] = {}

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

    def stored(self, i: int) -> ImpactRun | IndentationResult | None:
        """The stored run of the i-th point (coatimpact.fem.results.load_run of its record), None if it failed."""
        if self.results[i] is None:
            return None
        if i not in self._typed:
            self._typed[i] = load_run(self.results[i])
        return self._typed[i]

    def runs(self) -> list[ImpactRun | IndentationResult | None]:
        """The stored runs in the order of the points (None = failed)."""
        return [self.stored(i) for i in range(len(self.results))]

    def run(self, point) -> ImpactRun | IndentationResult | None:
        """The stored run of `point`, found by its store key (its case and settings, and the solver code), None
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

    def raise_first_failure(self) -> "SweepOutcome":
        """Raise the exception of the first failed point as its case raised it (`errors`), or SweepError(summary
        line) for a failure without one (a stored file that did not verify); otherwise return the outcome."""
        failed = [i for i, s in enumerate(self.status) if s == "failed"]
        if failed and failed[0] in self.errors:
            raise self.errors[failed[0]]
        if failed:
            raise SweepError(self.summary(), self.failures)
        return self

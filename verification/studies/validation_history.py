"""The validation set's history: every modelling or FEM change, evaluated on the frozen set as it stands.

The set (analytic/data/validation_set.json) is frozen; what changes is the code: a reduced model's physics, the plate
table, the FEM's mesh. Each change is recorded, after it is made, by the validation study's run on the whole set:

    coatimpact study validation --preset quick --record "what changed"

appends one entry to analytic/data/validation_history.json (committed with the change): the code revision, the
preset, how many runs the FEM had, every model's summary per quantity (points counted, within the unified target,
median and largest |error|) and, per point, the unified model's error and the FEM's finest value per quantity. The
study's report shows the history and, for the run it reports, what moved since the last entry of its preset: the
unified model's counts, and the points whose unified error or FEM value moved most (`moves`). So a change is judged
by what it did at every point, and no term is chosen by its score alone.
"""
from __future__ import annotations

import datetime as dt
import json
from pathlib import Path

import numpy as np

from coatimpact.runs.text import md_table

#: The committed history (package data beside the frozen set).
HISTORY = Path(__file__).resolve().parents[2] / "analytic" / "data" / "validation_history.json"
#: Points listed per quantity in the moves since the last entry.
MOVES_LISTED = 3


def tolerance(quantity: str, targets: dict) -> float:
    return targets["unified_restitution_tolerance" if quantity == "restitution" else "unified_relative_tolerance"]


def entry(rows: list[dict], targets: dict, quantities, preset: str, change: str, revision: str, runs: str) -> dict:
    """One history entry from the study's rows (validation.point_row): the summary of every model and, per point, the
    unified model's error and the FEM's finest value per quantity (None where missing or not counted)."""
    summary = {}
    for model in targets["models"]:
        summary[model] = {}
        for q in quantities:
            errs = [abs(r["errors"][model][q]) for r in rows
                    if r.get("errors") and r["errors"][model] is not None and r["counts"][q]]
            summary[model][q] = dict(counted=len(errs), within=int(sum(e <= tolerance(q, targets) for e in errs)),
                                     median=float(np.median(errs)) if errs else None,
                                     largest=float(max(errs)) if errs else None)
    points = {}
    for r in rows:
        if r.get("fem") is None:
            continue
        unified = (r.get("errors") or {}).get("unified")
        points[r["label"]] = {q: dict(fem=r["fem"][q]["value"],
                                      unified=None if unified is None or not r["counts"][q] else unified[q])
                              for q in quantities}
    return dict(change=change, code_revision=revision, date=dt.datetime.now(dt.timezone.utc).isoformat(),
                preset=preset, runs=runs, summary=summary, points=points)


def load(path: Path = HISTORY) -> dict:
    """The history file, or an empty history."""
    if not path.exists():
        return dict(description=__doc__.strip().splitlines()[0], entries=[])
    return json.loads(path.read_text())


def append(new: dict, path: Path = HISTORY) -> None:
    """Append an entry to the history file (written atomically)."""
    data = load(path)
    data["entries"].append(new)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    tmp.replace(path)


def last_of(history: dict, preset: str) -> dict | None:
    """The last entry of the preset, or None."""
    same = [e for e in history["entries"] if e["preset"] == preset]
    return same[-1] if same else None


def fmt(quantity: str, value: float | None) -> str:
    if value is None:
        return "-"
    return f"{value:.4f}" if quantity == "restitution" else f"{100 * value:.2f} %"


def history_lines(history: dict, quantities) -> list[str]:
    """The history table: per entry, the unified model's within-target count and largest |error| per quantity."""
    rows = []
    for e in history["entries"]:
        s = e["summary"]["unified"]
        revision = e["code_revision"][:12] + (" *" if e.get("revision_note") else "")
        rows.append((e["date"][:10], revision, e["preset"], e["runs"], e["change"],
                     *(f"{s[q]['within']}/{s[q]['counted']}, {fmt(q, s[q]['largest'])}" for q in quantities)))
    if not rows:
        return ["No entry yet."]
    notes = sorted({e["revision_note"] for e in history["entries"] if e.get("revision_note")})
    return [md_table(rows, ["date", "revision", "preset", "FEM runs", "change",
                            *(f"unified {q}: within / counted, largest |error|" for q in quantities)]),
            *(["", *(f"\\* The revision was {n}." for n in notes)] if notes else [])]


def moves(current: dict, previous: dict, quantities) -> list[str]:
    """What moved from `previous` to `current` (two entries of one preset): the unified model's counts per quantity,
    and per quantity the MOVES_LISTED points whose unified error moved most and those whose FEM value did."""
    lines = [f"Since the last recorded entry of this preset ({previous['code_revision'][:12]}, "
             f"{previous['date'][:10]}: {previous['change']}):", ""]
    rows = []
    for q in quantities:
        now, before = current["summary"]["unified"][q], previous["summary"]["unified"][q]
        du, df = [], []
        for label, p in current["points"].items():
            old = previous["points"].get(label, {}).get(q)
            if old is None:
                continue
            if p[q]["unified"] is not None and old["unified"] is not None:
                du.append((abs(p[q]["unified"] - old["unified"]), label, old["unified"], p[q]["unified"]))
            df.append((abs(p[q]["fem"] / old["fem"] - 1), label))
        du.sort(reverse=True)
        df.sort(reverse=True)
        rows.append((q, f"{before['within']}/{before['counted']} -> {now['within']}/{now['counted']}",
                     "; ".join(f"{lab}: {fmt(q, a)} -> {fmt(q, b)}" for _, lab, a, b in du[:MOVES_LISTED]) or "-",
                     f"{100 * df[0][0]:.3f} % ({df[0][1]})" if df else "-",
                     f"{100 * float(np.median([d for d, _ in df])):.3f} %" if df else "-"))
    return lines + [md_table(rows, ["quantity", "unified within target", "largest moves of the unified error",
                                    "largest FEM move", "median FEM move"])]

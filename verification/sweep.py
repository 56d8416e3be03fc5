"""Resumable FEM sweeps: one HDF5 file per case, written atomically.

A point is a CoatedPlateCase with StaticSettings (static indentation) or
DynamicSettings (impact); it is identified by a hash of both. A sweep that is
interrupted and restarted loads the finished files and runs only the rest; a file
that is unreadable, incomplete or belongs to other inputs is redone. A diverged
impact keeps its partial history in `case_<key>.partial.h5` (attribute
complete = False). Cases run in a process pool (default: both cores) with a progress
line and an ETA.
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

import h5py
import numpy as np

from analytic.case import CoatedPlateCase
from verification.store import provenance, write_attrs


@dataclass(frozen=True)
class SweepPoint:
    case: CoatedPlateCase
    settings: object          # fem.static.StaticSettings or fem.dynamic.DynamicSettings
    label: str = ""

    @property
    def kind(self) -> str:
        return type(self.settings).__name__

    def key(self) -> str:
        # the settings classes have different fields, so case + settings identify the run
        blob = json.dumps({"case": self.case.as_dict(), "settings": self.settings.as_dict()}, sort_keys=True,
                          default=str)
        return hashlib.sha1(blob.encode()).hexdigest()[:16]


def case_file(directory: Path, point: SweepPoint) -> Path:
    return Path(directory) / f"case_{point.key()}.h5"


def load_point(path: Path, point: SweepPoint | None = None) -> dict | None:
    """The stored result (datasets and attributes), or None if missing, unreadable, incomplete or for other inputs."""
    try:
        with h5py.File(path, "r") as f:
            if not f.attrs.get("complete", False):
                return None
            if point is not None and f.attrs.get("key") != point.key():
                return None
            out = {k: f[k][()] for k in f.keys()}
            for k in f.attrs.keys():
                v = f.attrs[k]
                if isinstance(v, str) and v[:1] in "{[":
                    try:
                        v = json.loads(v)
                    except json.JSONDecodeError:
                        pass
                out[k] = v
            return out
    except (OSError, KeyError):
        return None


def solve_point(point: SweepPoint, partial_path: str | None = None) -> dict:
    """Worker: one FEM run -> plain dict of arrays and metadata (picklable)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from fem.dynamic import DynamicSettings, solve_impact
    from fem.static import solve_indentation
    if isinstance(point.settings, DynamicSettings):
        def keep(run):
            if partial_path:
                write_point(Path(partial_path), point, dynamic_record(run), complete=False)
        return dynamic_record(solve_impact(point.case, point.settings, on_partial=keep))
    return solve_indentation(point.case, point.settings).record()


def dynamic_record(run) -> dict:
    return dict(arrays=dict(run.history), attrs=dict(scalars=run.scalars, info=run.info, dofs=run.info["dofs"],
                                                     timings=run.info["timings"]))


def write_point(path: Path, point: SweepPoint, result: dict, complete: bool = True) -> None:
    """Write to a temporary file, then rename: a killed run never leaves a half-written case file."""
    tmp = path.with_suffix(".tmp")
    with h5py.File(tmp, "w") as f:
        for k, v in result["arrays"].items():
            f.create_dataset(k, data=np.asarray(v))
        write_attrs(f, {"key": point.key(), "label": point.label, "kind": point.kind, "case": point.case.as_dict(),
                        "settings": point.settings.as_dict(), **result["attrs"], **provenance()})
        f.attrs["complete"] = complete
    os.replace(tmp, path)


def run_sweep(points: list[SweepPoint], directory: str | Path, workers: int = 2, log=print) -> list[dict | None]:
    """Run (or resume) a sweep; returns the stored results in the order of `points` (None = failed)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    results: list[dict | None] = [load_point(case_file(directory, p), p) for p in points]
    todo = [i for i, r in enumerate(results) if r is None]
    log(f"[sweep {directory.name}] {len(points)} cases, {len(points) - len(todo)} already done, {len(todo)} to run")
    if not todo:
        return results
    t0, done = time.perf_counter(), 0
    with ProcessPoolExecutor(max_workers=max(1, min(workers, len(todo))), mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(solve_point, points[i],
                               str(case_file(directory, points[i]).with_suffix(".partial.h5"))): i for i in todo}
        for fut in as_completed(futures):
            i = futures[fut]
            done += 1
            elapsed = time.perf_counter() - t0
            eta = elapsed / done * (len(todo) - done)
            try:
                res = fut.result()
            except Exception as exc:  # reported; retried on the next run
                log(f"[sweep {directory.name}] {done}/{len(todo)} FAILED {points[i].label}: {exc}")
                continue
            write_point(case_file(directory, points[i]), points[i], res)
            results[i] = load_point(case_file(directory, points[i]), points[i])
            summary = (f"gamma = {res['attrs']['gamma_final']:.4f}" if "gamma_final" in res["attrs"]
                       else f"e = {res['attrs']['scalars'].get('restitution', float('nan')):.4f}")
            log(f"[sweep {directory.name}] {done}/{len(todo)} {points[i].label}: {summary} "
                f"({res['attrs']['timings']['total']:.1f} s, {res['attrs']['dofs']} dofs)  "
                f"elapsed {elapsed:.0f} s, ETA {eta:.0f} s")
    return results

"""Resumable static FEM sweeps: one HDF5 file per case, written atomically.

A case is identified by a hash of its CoatedPlateCase and StaticSettings. A sweep
that is interrupted and restarted loads the finished files and runs only the rest;
a file that is unreadable, incomplete or belongs to other inputs is redone. Cases
run in a process pool (default: both cores), with a progress line and an ETA.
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
from fem.static import StaticSettings
from verification.store import provenance, write_attrs


@dataclass(frozen=True)
class SweepPoint:
    case: CoatedPlateCase
    settings: StaticSettings
    label: str = ""

    def key(self) -> str:
        blob = json.dumps({"case": self.case.as_dict(), "settings": self.settings.as_dict()}, sort_keys=True)
        return hashlib.sha1(blob.encode()).hexdigest()[:16]


def case_file(directory: Path, point: SweepPoint) -> Path:
    return Path(directory) / f"case_{point.key()}.h5"


def load_point(path: Path, point: SweepPoint | None = None) -> dict | None:
    """The stored result, or None if missing, unreadable, incomplete or for other inputs."""
    try:
        with h5py.File(path, "r") as f:
            if not f.attrs.get("complete", False):
                return None
            if point is not None and f.attrs.get("key") != point.key():
                return None
            out = {k: f[k][()] for k in f.keys()}
            out.update({k: f.attrs[k] for k in f.attrs.keys()})
            return out
    except (OSError, KeyError):
        return None


def solve_point(point: SweepPoint) -> dict:
    """Worker: one static FEM run -> plain dict (picklable)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from fem.static import solve_indentation
    r = solve_indentation(point.case, point.settings)
    return dict(depth=r.depth, force_contact=r.force_contact, force_reaction=r.force_reaction,
                contact_radius=r.contact_radius, gamma=r.gamma, newton_iterations=r.newton_iterations,
                mesh_info=r.mesh_info, timings=r.timings, dofs=r.dofs)


def write_point(path: Path, point: SweepPoint, result: dict) -> None:
    """Write to a temporary file, then rename: a killed run never leaves a half-written case file."""
    tmp = path.with_suffix(".tmp")
    with h5py.File(tmp, "w") as f:
        for k in ("depth", "force_contact", "force_reaction", "contact_radius", "gamma", "newton_iterations"):
            f.create_dataset(k, data=np.asarray(result[k]))
        write_attrs(f, {"key": point.key(), "label": point.label, "case": point.case.as_dict(),
                        "settings": point.settings.as_dict(), "mesh": result["mesh_info"],
                        "timings": result["timings"], "dofs": result["dofs"],
                        "gamma_final": float(result["gamma"][-1]), **provenance()})
        f.attrs["complete"] = True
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
    ctx = get_context("spawn")
    with ProcessPoolExecutor(max_workers=max(1, workers), mp_context=ctx) as pool:
        futures = {pool.submit(solve_point, points[i]): i for i in todo}
        for fut in as_completed(futures):
            i = futures[fut]
            done += 1
            elapsed = time.perf_counter() - t0
            eta = elapsed / done * (len(todo) - done)
            try:
                res = fut.result()
            except Exception as exc:  # a failed case is reported and left to be retried on the next run
                log(f"[sweep {directory.name}] {done}/{len(todo)} FAILED {points[i].label}: {exc}")
                continue
            write_point(case_file(directory, points[i]), points[i], res)
            results[i] = load_point(case_file(directory, points[i]), points[i])
            log(f"[sweep {directory.name}] {done}/{len(todo)} {points[i].label}: gamma = {res['gamma'][-1]:.4f} "
                f"({res['timings']['total']:.1f} s, {res['dofs']} dofs)  elapsed {elapsed:.0f} s, ETA {eta:.0f} s")
    return results

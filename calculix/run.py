"""Running CalculiX: `ccx` as a subprocess on a written deck, its output collected.

`run_ccx` writes a deck (`coatimpact.calculix.options.Deck`) to a folder, runs ccx there on one thread (its thread
variables CCX_THREADS_ENV set to 1), raises CcxError on a non-zero exit or an *ERROR line of its log, and returns
the parsed .dat with the wall time, the increments and the iterations (`CcxRun`). Each run leaves a record
(name.run.json: the deck's sha256, time, increments), so that `reuse=True` reads a previous run of the identical
deck back instead of running ccx again. ccx is $CCX, else `ccx` on the PATH (`ccx_command`).
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from .errors import CcxError
from .parse import parse_dat, parse_sta

#: The environment variables of ccx's threads (`run_ccx` sets each to 1).
CCX_THREADS_ENV = ("OMP_NUM_THREADS", "CCX_NPROC_EQUATION_SOLVER", "CCX_NPROC_STIFFNESS", "CCX_NPROC_RESULTS")


def ccx_command() -> str | None:
    """The ccx executable: $CCX, else `ccx` on the PATH (Debian: apt-get install calculix-ccx)."""
    return os.environ.get("CCX") or shutil.which("ccx")


def ccx_version(exe: str) -> str:
    """The version ccx -v prints (the whole output where it names none)."""
    out = subprocess.run([exe, "-v"], capture_output=True, text=True, timeout=60).stdout
    m = re.search(r"Version\s+(\S+)", out)
    return m.group(1) if m else out.strip()


@dataclass
class CcxRun:
    """One ccx run: its name and folder, its wall time [s], the parsed .dat (`parse_dat`), its converged increments
    and their iterations (`parse_sta`)."""
    name: str
    workdir: Path
    seconds: float
    dat: dict
    increments: int
    iterations: int


def run_ccx(deck, workdir, name: str, exe: str | None = None, timeout: float | None = None,
            reuse: bool = False) -> CcxRun:
    """Write `deck` to workdir/name.inp, run ccx there (one thread) and parse name.dat. With reuse=True a previous
    run of the identical deck (same text, recorded in name.run.json with its time and increments) is read instead."""
    workdir = Path(workdir)
    record = workdir / f"{name}.run.json"
    digest = hashlib.sha256(deck.text.encode()).hexdigest()
    if reuse and record.exists() and (workdir / f"{name}.dat").exists():
        rec = json.loads(record.read_text())
        if rec.get("sha256") == digest:
            return CcxRun(name, workdir, rec["seconds"], parse_dat((workdir / f"{name}.dat").read_text()),
                          rec["increments"], rec["iterations"])
    exe = exe or ccx_command()
    if exe is None:
        raise CcxError("ccx not found: install it (apt-get install -y calculix-ccx) or set $CCX")
    workdir.mkdir(parents=True, exist_ok=True)
    record.unlink(missing_ok=True)
    deck.write(workdir / f"{name}.inp")
    env = dict(os.environ, **{k: "1" for k in CCX_THREADS_ENV})
    t0 = time.perf_counter()
    with open(workdir / f"{name}.log", "w") as log:
        proc = subprocess.run([exe, "-i", name], cwd=workdir, stdout=log, stderr=subprocess.STDOUT, env=env,
                              timeout=timeout)
    seconds = time.perf_counter() - t0
    log_text = (workdir / f"{name}.log").read_text(errors="replace")
    errors = [ln.strip() for ln in log_text.splitlines() if "*ERROR" in ln]
    if proc.returncode != 0 or errors:
        raise CcxError(f"ccx {name}: exit {proc.returncode}; " + ("; ".join(errors[:5]) or log_text[-500:]))
    sta = workdir / f"{name}.sta"
    incs, its = parse_sta(sta.read_text()) if sta.exists() else (0, 0)
    (workdir / f"{name}.12d").unlink(missing_ok=True)      # ccx's expansion bookkeeping (large, not needed)
    record.write_text(json.dumps(dict(sha256=digest, seconds=seconds, increments=incs, iterations=its)))
    return CcxRun(name, workdir, seconds, parse_dat((workdir / f"{name}.dat").read_text()), incs, its)

"""Wall time of `make test` as a fresh machine sees it: a clean clone, a cold JIT cache (prints a table).

    python bench/bench_test_suite.py [--warm] [--keep-venv]

The clone is made from this checkout's HEAD into a scratch folder; `make test` there builds its own venv from
requirements.lock (timed apart: "venv") and runs the suite with XDG_CACHE_HOME pointing to an empty folder, so
dolfinx/FFCx compile every form ("cold JIT cache"). --warm adds a second run of the suite in the same clone,
with the cache the first run filled. The target for the cold suite on 2 cores is 10 min; it is shown beside the
measurement, not asserted (a shared machine is slower: the 1-min load average at the start is printed).
"""
from __future__ import annotations

import argparse
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from coatimpact.runs.processes import set_parent_death_signal  # a child dies with this process (SIGKILL)

REPO = Path(__file__).resolve().parents[1]
TARGET_COLD_SUITE = 600.0     # [s], 2 cores


def timed(cmd: list[str], cwd: Path, env: dict) -> dict:
    """One command: wall [s], CPU of its children [s], exit code, pytest's closing line (if any)."""
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, preexec_fn=set_parent_death_signal)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    closing = [ln for ln in p.stdout.splitlines() if re.search(r"\d+ (passed|failed)", ln)]
    return dict(wall=wall, cpu=(after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
                load=load, exit=p.returncode, summary=closing[-1].strip("= ") if closing else ("ok" if p.returncode == 0 else
                                                                            p.stderr.strip()[-300:]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--warm", action="store_true", help="also time a second run with the filled JIT cache")
    ap.add_argument("--keep-venv", action="store_true", help="keep the scratch clone (printed)")
    args = ap.parse_args(argv)
    scratch = Path(tempfile.mkdtemp(prefix="coatimpact-bench-suite-"))
    clone, cache = scratch / "clone", scratch / "cache"
    cache.mkdir()
    subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True)
    revision = subprocess.run(["git", "-C", str(clone), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                              text=True).stdout.strip()
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    env.update(OMP_NUM_THREADS="1", XDG_CACHE_HOME=str(cache))
    rows = [("venv (make venv, from requirements.lock)", timed(["make", "venv"], clone, env), None),
            ("make test, cold JIT cache", timed(["make", "test"], clone, env), TARGET_COLD_SUITE)]
    if args.warm:
        rows.append(("make test, warm JIT cache", timed(["make", "test"], clone, env), None))
    print(f"make test from a clean clone of {revision}, {os.cpu_count()} CPUs")
    print(f"{'step':44s}{'wall s':>9s}{'cpu s':>9s}{'load':>6s}{'exit':>6s}  {'target':14s} result")
    for name, r, target in rows:
        verdict = "-" if target is None else f"<= {target / 60:.0f} min: {'met' if r['wall'] <= target else 'MISSED'}"
        print(f"{name:44s}{r['wall']:9.1f}{r['cpu']:9.1f}{r['load']:6.2f}{r['exit']:6d}  {verdict:14s} {r['summary']}")
    if args.keep_venv:
        print(f"clone kept in {clone}")
    else:
        shutil.rmtree(scratch, ignore_errors=True)
    return 0 if all(r["exit"] == 0 for _, r, _ in rows) else 1


if __name__ == "__main__":
    sys.exit(main())

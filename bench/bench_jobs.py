"""Wall time of the jobs a user runs, timed as the commands themselves (prints a table, writes
results/bench/jobs.json; `make findings` puts the table into the timings block of the manual's jobs page,
docs/jobs.md).

    python bench/bench_jobs.py [--full] [--only NAME-SUBSTRING ...] [--page docs/jobs.md]

Default rows: predict, fem-check (quick), verify-fig4 --quick, calibrate --quick. --full adds the default
verify-fig4 (small strain and neo-Hookean + sphere gap), fem-check at the default resolution, the full
calibration with and without the setting sweep and the validation study at its quick and default presets; the wall-time targets (a quiet 2-core machine)
are shown beside those rows (TARGETS), not asserted. Each job runs in a fresh scratch folder (nothing
reused from results/). The load average at the start of each row is printed: on a shared machine a row measured
under load is slower than on a quiet one. `--page FILE` only rewrites FILE's timings block from the JSON. `--only S` times only the rows whose
name contains S and keeps the other rows of the JSON (which must be from the same revision).
"""
from __future__ import annotations

import datetime as dt
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from coatimpact.runs.processes import set_parent_death_signal  # a child dies with this process (SIGKILL)

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "results" / "bench" / "jobs.json"
CLI = str(Path(sys.executable).with_name("coatimpact"))
ROWS = [
    ("coatimpact predict --preset table-a2:0.6", ["predict", "--preset", "table-a2:0.6"]),
    ("coatimpact fem-check --preset table-a2:0.6 (quick)", ["fem-check", "--preset", "table-a2:0.6"]),
    ("coatimpact verify-fig4 --quick", ["verify-fig4", "--quick", "--out", "{tmp}/fig4"]),
    ("coatimpact calibrate --quick", ["calibrate", "--quick", "--out", "{tmp}/calibration"]),
]
FULL_ROWS = [
    ("coatimpact fem-check --preset table-a2:0.6 --resolution default",
     ["fem-check", "--preset", "table-a2:0.6", "--resolution", "default"]),
    ("coatimpact verify-fig4 (default resolution)", ["verify-fig4", "--out", "{tmp}/fig4"]),
    ("coatimpact verify-fig4 --kinematics neo-hookean --gap sphere (default resolution)",
     ["verify-fig4", "--kinematics", "neo-hookean", "--gap", "sphere", "--out", "{tmp}/fig4"]),
    ("coatimpact calibrate --skip-setting-sweep (three gamma1 sweeps, gamma2, sensitivity)",
     ["calibrate", "--skip-setting-sweep", "--out", "{tmp}/calibration"]),
    ("coatimpact calibrate (make calibrate-gamma: also the film model x plate thickness sweep)",
     ["calibrate", "--out", "{tmp}/calibration"]),
    ("coatimpact study validation --preset quick --workers 2",
     ["study", "validation", "--preset", "quick", "--workers", "2", "--out", "{tmp}/validation"]),
    ("coatimpact study validation (default preset) --workers 2",
     ["study", "validation", "--workers", "2", "--out", "{tmp}/validation"]),
]
#: Wall-time targets [s] (a quiet 2-core machine), by row name; shown beside the measurement, not asserted.
TARGETS = {"coatimpact verify-fig4 --kinematics neo-hookean --gap sphere (default resolution)": 300.0,
           "coatimpact calibrate --skip-setting-sweep (three gamma1 sweeps, gamma2, sensitivity)": 360.0,
           "coatimpact study validation --preset quick --workers 2": 180.0,
           "coatimpact study validation (default preset) --workers 2": 1800.0}
BEGIN, END = "<!-- timings:start -->", "<!-- timings:end -->"


def revision() -> str:
    try:
        return subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def time_job(argv: list[str]) -> dict:
    with tempfile.TemporaryDirectory(prefix="coatimpact-bench-") as tmp:
        args = [a.replace("{tmp}", tmp) for a in argv]
        load = os.getloadavg()[0]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        p = subprocess.run([CLI, *args], cwd=tmp, capture_output=True, text=True,
                           env=dict(os.environ, OMP_NUM_THREADS="1", MPLBACKEND="Agg"),
                           preexec_fn=set_parent_death_signal)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return dict(wall=wall, cpu=cpu, load=load, exit=p.returncode,
                error=None if p.returncode == 0 else (p.stderr.strip().splitlines() or ["?"])[-1])


def table(data: dict) -> list[str]:
    lines = [f"Measured by `make bench` (`bench/bench_jobs.py`) at revision {data['revision']} on {data['date'][:10]}, "
             f"{data['cpus']} CPUs ({data['machine']}); CPU time includes the worker processes. Load = the 1-min load "
             "average when the job started (above the CPU count the machine was shared and the time is pessimistic).",
             "", "| job | wall time | CPU time | load | exit | target (wall) |", "|---|---|---|---|---|---|"]
    for r in data["rows"]:
        wall = f"{r['wall']:.1f} s" if r["wall"] < 120 else f"{r['wall'] / 60:.1f} min"
        target = TARGETS.get(r["job"])
        met = "-" if target is None else (f"<= {target / 60:g} min: " + ("met" if r["wall"] <= target and r["exit"] == 0
                                                                        else "NOT met"))
        lines.append(f"| `{r['job']}` | {wall} | {r['cpu']:.1f} s | {r['load']:.2f} | "
                     + ("0" if r["exit"] == 0 else f"{r['exit']} ({r['error']})") + f" | {met} |")
    return lines


def write_page(page: Path, data: dict | None) -> None:
    """Rewrite the timings block of `page` (docs/jobs.md) from `data` (the JSON), or say that there is none yet."""
    text = page.read_text()
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{page}: no {BEGIN} ... {END} block")
    body = table(data) if data else [f"No job timings yet: run `make bench` (it writes {OUT.relative_to(REPO)})."]
    head, rest = text.split(BEGIN, 1)
    page.write_text(head + BEGIN + "\n" + "\n".join(body) + "\n" + END + rest.split(END, 1)[1])


def main(argv: list[str]) -> int:
    if "--page" in argv:
        page = Path(argv[argv.index("--page") + 1])
        write_page(page, json.loads(OUT.read_text()) if OUT.exists() else None)
        return 0
    rows = ROWS + (FULL_ROWS if "--full" in argv else [])
    data = dict(revision=revision(), date=dt.datetime.now(dt.timezone.utc).isoformat(), cpus=os.cpu_count(),
                machine=f"{platform.node()}, {platform.processor() or platform.machine()}", rows=[])
    only = [argv[i + 1] for i, a in enumerate(argv) if a == "--only"]
    if only:   # time only the rows whose name contains one of these; the other rows of the JSON are kept
        rows = [r for r in ROWS + FULL_ROWS if any(o in r[0] for o in only)]
        if OUT.exists():
            old = json.loads(OUT.read_text())
            if old.get("revision") != data["revision"]:
                raise SystemExit(f"--only: {OUT} is from revision {old.get('revision')}, not {data['revision']}: "
                                 "rerun all rows")
            names = {r[0] for r in rows}
            kept = [r for r in old["rows"] if r["job"] not in names and r["job"] in {n for n, _ in ROWS + FULL_ROWS}]
            data["rows"] = kept
    print(f"{'job':62s}{'wall s':>9s}{'cpu s':>9s}{'load':>7s}{'exit':>6s}")
    for name, args in rows:
        r = dict(job=name, **time_job(args))
        data["rows"].append(r)
        print(f"{name:62s}{r['wall']:9.1f}{r['cpu']:9.1f}{r['load']:7.2f}{r['exit']:6d}", flush=True)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(data, indent=2) + "\n")
    print(f"wrote {OUT}")
    return 1 if any(r["exit"] for r in data["rows"]) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

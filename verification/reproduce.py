"""`make reproduce`: every job of the project, then one page for a reviewer.

Jobs, in order: the entries of verification.registry.REGISTRY (each a verification.protocol.Study: its command,
output folder, summary file, inputs from earlier jobs and presets), each run as a subprocess `python -m coatimpact
<subcommand> --out OUT ...` of this interpreter, the same command line as the `coatimpact` script; its output
streamed with a prefix and kept in <results>/logs/<job>.log:
  analytic        coatimpact figures-analytic        Figs. 3, 5, 7, 10, A4-A7 (theory), claims.md, Table A2
  calibration     coatimpact calibrate [--quick]     Figs. 2, A3, the gamma refit
  fig4            coatimpact verify-fig4 [--quick]   Figs. 4, A5, 7, 8b, 9, 10 with the FEM
  fig6 ... fig13  coatimpact study <name>            Figs. 6 (a, b), 8a, 7/10/A6/A7 (lambda sweep), 11, 12, Conclusion (2), 13
  model_errors    coatimpact study model_errors      the three impact models vs FEM over (V0, h2), lambda sweep
  identify        coatimpact study identify          Sec. 3.6: the film thickness from the FEM's d_m (and e), no FEM run
  validation      coatimpact study validation        every impact model on the frozen validation set (beyond the paper)
  identify_lab    coatimpact study identify_lab      Sec. 3.6: the film from designed drop tests on validation cases
  unified         coatimpact unified                 one contact law and the unified impact model vs the Fig. 12 FEM
Each job writes its figures and claim rows (claim, where in the paper, paper value, ours, computed verdict,
evidence file, paper figure) to its summary file (coatimpact.runs.summary); this module reads only those. Then
<results>/table1.md (Table 1 evaluated) and <results>/index.md + index.html (verification.page; the same claims):
the counts of each verdict, one card per paper figure, the claims grouped by figure or section with the failing
ones first, every figure with its caption and settings, the run times: each job's measured wall time and the
measured total against the budget of its preset (`make reproduce QUICK=1` at most 10 min, the full run at most
60 min), as a computed verdict; with Chromium on PATH, a screenshot of the page's top (<results>/index.png).

Presets: default (the full run), quick (`make reproduce QUICK=1`: the jobs' quick presets) and coarse (the
studies' test preset). A job runs at the presets its entry declares (Study.presets: calibration and fig4 have
no coarse one and are skipped at coarse unless named with --jobs, when they run their quick one). The exit code
is 1 if any job failed (the page is still written, with the failed jobs marked).
"""
from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from coatimpact.runs.job import job_main
from coatimpact.verification.page import Page, render_html, render_md, screenshot, unresolved
from coatimpact.verification.registry import REGISTRY
from coatimpact.meshing.sizing import LADDERS
from coatimpact.runs.summary import SUMMARY_FILE, read_summary

#: Wall-time budgets [s] of a whole `make reproduce` on this 2-core machine: QUICK=1 at most 10 min, the
#: full (default) run at most 60 min. The coarse preset (tests) has none.
BUDGET = {"quick": 600.0, "default": 3600.0}
BUDGET_COMMAND = {"quick": "make reproduce QUICK=1", "default": "make reproduce"}


def budget_verdict(preset: str, jobs: list, total: float, all_names) -> tuple[str, bool | None]:
    """The measured total wall time against the preset's budget (BUDGET), as (sentence, within): within is True or
    False when the comparison is valid, None when it is not: no budget for the preset, the index rebuilt without
    running the jobs, only some of the preset's jobs run (the budget is for the whole run), or a job that failed
    (its time says nothing about a complete run)."""
    minutes = total / 60.0
    if preset not in BUDGET:
        return f"{LADDERS[preset].label}: no wall-time budget for this preset (measured total {minutes:.1f} min).", None
    budget = BUDGET[preset]
    head = f"{LADDERS[preset].label} ({BUDGET_COMMAND[preset]}) budget {budget / 60:.0f} min"
    ran = [j for j in jobs if j.code is not None]
    if not ran:
        return f"{head}: not measured (the index was rebuilt from existing outputs, no job ran).", None
    names = {j.name for j in ran}
    missing = [n for n in all_names if n not in names]
    if missing:
        return (f"{head}: total {minutes:.1f} min for {len(names)} of {len(list(all_names))} jobs (not run: "
                f"{', '.join(missing)}): not comparable with the budget of the whole run.", None)
    failed = [j.name for j in ran if j.code != 0]
    if failed:
        return (f"{head}: total {minutes:.1f} min, but {len(failed)} job(s) failed ({', '.join(failed)}): not "
                "conclusive.", None)
    if total <= budget:
        return f"{head}: total {minutes:.1f} min: within the budget ({100 * total / budget:.0f} % of it).", True
    return (f"{head}: total {minutes:.1f} min: OVER the budget by {(total - budget) / 60:.1f} min "
            f"({100 * total / budget:.0f} % of it).", False)


@dataclass
class Job:
    """One job of a `make reproduce` run: its registry entry at the preset (jobs_for: command, folder, summary file,
    expected time, presets) and what running it measured (status, wall time, exit code)."""
    name: str
    subcommand: list[str]                 # the `coatimpact` subcommand that runs it (coatimpact.cli)
    out: Path
    args: list = field(default_factory=list)
    status: str = "not run"
    wall: float = 0.0
    code: int | None = None
    summary_name: str = SUMMARY_FILE      # the job's summary file in `out` (coatimpact.runs.summary)
    expected: float | None = None         # its expected wall time [s] at the preset (the ETA), None: unknown
    presets: tuple[str, ...] = ()         # the presets it has a run of its own at (Study.presets)

    @property
    def summary(self) -> Path:
        return self.out / self.summary_name

    def command(self) -> list[str]:
        """`python -m coatimpact <subcommand> --out OUT ...` with this interpreter (the `coatimpact` script's CLI)."""
        return [sys.executable, "-m", "coatimpact", *self.subcommand, "--out", str(self.out), *self.args]

    def command_text(self) -> str:
        """The command as a user types it: `coatimpact <subcommand> --out OUT ...`."""
        return " ".join(["coatimpact", *self.command()[3:]])


def jobs_for(preset: str, results: Path, workers: int) -> list[Job]:
    """The jobs of the registry (verification.registry) at a preset, in its order, each with its command, output
    folder, summary file and expected time (left-out studies are not jobs of `make reproduce`)."""
    return [Job(e.name, list(e.subcommand), e.out(preset, results),
                e.arguments(preset, workers, e.inputs(preset, results)), summary_name=e.summary_name(preset),
                expected=e.expected.get(preset), presets=e.presets) for e in REGISTRY if not e.left_out]


def default_names(preset: str, jobs: list[Job]) -> list[str]:
    """The jobs run when --jobs names none: those with a run of their own at the preset (Study.presets)."""
    return [j.name for j in jobs if preset in j.presets]


def run_job(job: Job, log_dir: Path, index: int, total: int, t_start: float, eta: float) -> None:
    log_dir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    print(f"[reproduce {index}/{total}] {job.name}: {job.command_text()}  (elapsed "
          f"{time.perf_counter() - t_start:.0f} s, ETA {eta:.0f} s)", flush=True)
    t0 = time.perf_counter()
    with open(log_dir / f"{job.name}.log", "w") as log:
        proc = subprocess.Popen(job.command(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                                bufsize=1)
        try:
            for line in proc.stdout:
                log.write(line)
                if line.startswith("[sweep") or "FAILED" in line or "Error" in line or "error:" in line:
                    print(f"  {job.name}| {line.rstrip()}", flush=True)
            job.code = proc.wait()
        except BaseException:
            proc.terminate()
            proc.wait()
            raise
    job.wall = time.perf_counter() - t0
    job.status = "ok" if job.code == 0 else f"FAILED (exit code {job.code})"
    print(f"[reproduce {index}/{total}] {job.name}: {job.status} in {job.wall:.0f} s", flush=True)


# --- what each job hands over: its summary file ------------------------------------------------------------

def job_summary(job: Job) -> dict:
    """A job's figures, claims and settings, from its summary file (coatimpact.runs.summary); each claim's evidence
    as a path under the job's folder. A job that wrote none has no figures and no claims."""
    s = read_summary(job.summary) or dict(title=job.name, figures=[], claims=[], settings="")
    for c in s["claims"]:
        c["evidence"] = str(job.out / c["evidence"])
    return s


# --- Table 1 evaluated -----------------------------------------------------------------------------------------

def table1_markdown() -> str:
    """Table 1's quantities for two cases (the Fig. 9 deep case and the Fig. 11 shallow one), both columns, the
    closed fits against the ODEs (Eqs. 15, 10)."""
    from coatimpact.analytic.case import table_a1_case
    from coatimpact.verification.studies.common import quiet_predict
    lines = ["# Table 1 evaluated (Table A1 materials, R = 0.9 mm, 2h1 = 0.1 mm, h2 = 0.3 mm)", "",
             "Deep column: Eqs. 19, 14, 23, 2, 36, 43, 54, 55; shallow column: Table 1's starred fits (Hertz). 'ODE': the "
             "adaptive solution of Eq. 15 (deep) or Eq. 10 (shallow) at the same lambda.", ""]
    for v0, name in ((54.398, "Fig. 9 case (V0 = 54.398 m/s)"), (0.2, "Fig. 11 case (V0 = 0.2 m/s)")):
        p = quiet_predict(table_a1_case(0.3e-3, v0))
        rows = []
        for label, key, unit, f in (("lambda", "lam", "", 1), ("T [us]", "T", "", 1e6),
                                    ("delta_m [um]", "max_depth", "", 1e6), ("F_m [N]", "max_force", "", 1),
                                    ("t_t [us]", "contact_duration", "", 1e6), ("e", "restitution", "", 1)):
            cols = []
            for m in ("deep", "shallow"):
                q = p[m]
                if key in ("lam", "T"):
                    cols += [f"{q[key] * f:.5g}", ""]
                else:
                    cols += [f"{q[key + '_fit'] * f:.5g}", f"{q[key + '_ode'] * f:.5g}"]
            rows.append((label, *cols))
        lines += [f"## {name}: regime {p['regime']} (V_cr = {p['critical_velocity']:.4g} m/s, delta_cr = "
                  f"{p['critical_depth'] * 1e6:.4g} um)", "",
                  "| quantity | deep (Table 1) | deep ODE | shallow (Table 1) | shallow ODE |", "|---|---|---|---|---|"]
        lines += ["| " + " | ".join(r) + " |" for r in rows] + [""]
    return "\n".join(lines) + "\n"


# --- the page --------------------------------------------------------------------------------------------------

def rel_link(path: str | Path, root: Path) -> str:
    p = Path(path)
    try:
        return p.resolve().relative_to(root.resolve()).as_posix()
    except ValueError:
        return os.path.relpath(p.resolve(), root.resolve())


def run_rows(jobs: list[Job], summaries: dict, results: Path, total: float) -> tuple[list, list]:
    """The run-time table (header, rows): each job's measured wall time beside its expected one (its registry
    entry's, Study.expected, at the preset), the total."""
    header = ["job", "what", "output", "wall time [s] (measured)", "expected [s] (ETA table)", "status"]
    rows = [(j.name, summaries[j.name]["title"], ("link", rel_link(j.out, results) + "/", rel_link(j.out, results) + "/"),
             f"{j.wall:.0f}" if j.code is not None else "-", f"{j.expected:.0f}" if j.expected is not None else "-",
             j.status) for j in jobs]
    rows.append(("total", "elapsed, all jobs run in this invocation", "", f"{total:.0f}",
                 f"{sum(j.expected or 0 for j in jobs):.0f}", ""))
    return header, rows


def page_claims(jobs: list[Job], summaries: dict, results: Path) -> list[dict]:
    """Every job's claim rows with its name and the evidence file relative to the page (None when missing)."""
    out = []
    for j in jobs:
        for c in summaries[j.name]["claims"]:
            ev = Path(c["evidence"])
            out.append(dict(c, job=j.name, href=rel_link(ev, results) if ev.exists() else None))
    return out


def page_pictures(jobs: list[Job], summaries: dict, results: Path) -> list[dict]:
    """Every job's figures that exist, with the job's name, title and settings and the file relative to the page."""
    out = []
    for j in jobs:
        s = summaries[j.name]
        out += [dict(f, job=j.name, title=s["title"], settings=s.get("settings", ""),
                     src=rel_link(j.out / f["file"], results)) for f in s["figures"] if (j.out / f["file"]).exists()]
    return out


def index_page(jobs: list[Job], summaries: dict, preset: str, results: Path, total: float,
               timing: str | None = None) -> Page:
    """The page (verification.page) of these jobs' summaries. `timing`: the budget verdict (budget_verdict)."""
    from coatimpact.runs.provenance import stamp
    prov = stamp()
    command = BUDGET_COMMAND.get(preset, f"coatimpact reproduce --preset {preset}")
    a2 = results / "analytic" / "table_a2.md"
    tables = [("Table 1 evaluated (deep and shallow columns, fits vs ODE)", ("link", "table1.md", "table1.md")),
              ("Table A2 recomputed (lambda of every row by Eq. 19)",
               ("link", "analytic/table_a2.md", "analytic/table_a2.md") if a2.exists() else "not run")]
    return Page(title="coatimpact: the paper reproduced (Pan et al., IJSS 2023)",
                meta=f"Preset: {LADDERS[preset].label}. Code revision {prov['code_revision']}, {prov['date'][:19]}. "
                     f"Total wall time {total:.0f} s. Command: {command}.",
                claims=page_claims(jobs, summaries, results), pictures=page_pictures(jobs, summaries, results),
                runs=run_rows(jobs, summaries, results, total), tables=tables, timing=timing)


def write_index(jobs: list[Job], preset: str, results: Path, total: float, timing: str | None = None
                ) -> tuple[Path, Path]:
    """Write table1.md, index.md and index.html (the same claims) into `results`; returns (index.md, index.html)."""
    (results / "table1.md").write_text(table1_markdown())
    summaries = {j.name: job_summary(j) for j in jobs}
    page = index_page(jobs, summaries, preset, results, total, timing)
    md, htm = results / "index.md", results / "index.html"
    md.write_text(render_md(page))
    htm.write_text(render_html(page))
    return md, htm


def add_arguments(ap) -> None:
    """The options of `coatimpact reproduce`."""
    ap.add_argument("--results", type=Path, default=Path("results"))
    ap.add_argument("--preset", choices=tuple(LADDERS), default="default")
    ap.add_argument("--quick", action="store_true", help="same as --preset quick")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--jobs", default=None, help="comma-separated job names (default: every job with a run of its "
                                                  "own at the preset, the presets of its registry entry)")
    ap.add_argument("--index-only", action="store_true", help="rebuild index.md/html from the existing outputs")


def main(argv=None) -> int:
    """The job on a parser of its own (tests); the command line is `coatimpact reproduce`."""
    return job_main(sys.modules[__name__], argv)


def run(args, ap) -> int:
    """Run the job with parsed options; `ap` (its parser) reports option conflicts."""
    preset = "quick" if args.quick else args.preset
    results = args.results
    results.mkdir(parents=True, exist_ok=True)
    every = jobs_for(preset, results, args.workers)
    names = [n.strip() for n in args.jobs.split(",")] if args.jobs else default_names(preset, every)
    unknown = set(names) - {j.name for j in every}
    if unknown:
        ap.error(f"unknown job(s) {sorted(unknown)}; jobs: {[j.name for j in every]}")
    jobs = [j for j in every if j.name in names]
    t0 = time.perf_counter()
    if not args.index_only:
        for i, job in enumerate(jobs, 1):
            eta = sum(60 if j.expected is None else j.expected for j in jobs[i - 1:])
            run_job(job, results / "logs", i, len(jobs), t0, eta)
    else:
        for job in jobs:
            job.status = "(not rerun)"
    total = time.perf_counter() - t0
    timing, _ = budget_verdict(preset, jobs, total, [j.name for j in every])
    md, htm = write_index(jobs, preset, results, total, timing)
    failed = [j for j in jobs if j.code not in (0, None)]
    print(f"[reproduce] wrote {md} and {htm}; {len(jobs)} jobs in {total:.0f} s"
          + (f"; FAILED: {', '.join(j.name for j in failed)}" if failed else "") + f"\n[reproduce] {timing}", flush=True)
    for line in unresolved(htm.read_text(), results):
        print(f"[reproduce] page: {line}", flush=True)
    shot = screenshot(htm, results / "index.png")
    print(f"[reproduce] {f'screenshot of the page top: {shot}' if shot else 'no screenshot (chromium not found)'}",
          flush=True)
    return 1 if failed else 0

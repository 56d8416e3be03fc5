"""`make reproduce`: every job of the project, then one page for a reviewer.

Jobs, in order (each a subprocess, its output streamed with a prefix and kept in <results>/logs/<job>.log):
  analytic      verification.figures_analytic      Figs. 3, 5, 7, 10, A4-A7 (theory), claims.md, Table A2
  calibration   calibration.run [--quick]          Figs. 2, A3, the gamma refit
  fig4          verification.fig4 [--quick]        Figs. 4, A5, 7, 8b, 9, 10 with the FEM
  fig6 ... fig13  verification.studies.*           Figs. 6 (a, b), 8a, 7/10/A6/A7 (lambda sweep), 11, 12, Conclusion (2), 13
  model_errors    verification.studies.model_errors  the three impact models vs FEM over (V0, h2), lambda sweep
Then <results>/table1.md (Table 1 evaluated) and <results>/index.md + index.html (the same content): every
figure with its caption and settings, one table of every claim (claim, where in the paper, paper value, ours,
verdict, evidence file), the run times: each job's measured wall time and the measured total against the budget
of its preset (`make reproduce QUICK=1` at most 10 min, the full run at most 60 min), as a computed verdict.

Presets: default (the full run), quick (`make reproduce QUICK=1`: the jobs' quick presets) and coarse (the
studies' test preset; calibration and fig4 have none and are skipped unless named with --jobs). The exit code
is 1 if any job failed (the page is still written, with the failed jobs marked).
"""
from __future__ import annotations

import argparse
import html
import json
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from coatimpact.verification.studies import STUDIES
from coatimpact.verification.studies.common import PRESETS, cell, out_folder

#: Wall times [s] per job measured on the shared 2-core machine (workers = 1, load average 5-7), for the ETA only;
#: calibration and fig4 are estimates (fig8a's time when it had to compute verify-fig4's runs itself); fig6 with its
#: bare-plate panel (b): 125-139 s default, 22 s quick, 10-15 s coarse, measured at load average ~4.
EXPECTED = {
    "default": dict(analytic=27, calibration=900, fig4=450, fig6=140, fig8a=20, lambda_sweep=800, fig11=180,
                    fig12=325, conclusion2=242, fig13=10, model_errors=300, unified=900),
    "quick": dict(analytic=27, calibration=120, fig4=110, fig6=30, fig8a=15, lambda_sweep=70, fig11=49, fig12=64,
                  conclusion2=33, fig13=14, model_errors=90, unified=60),
    "coarse": dict(analytic=20, calibration=120, fig4=150, fig6=20, fig8a=15, lambda_sweep=25, fig11=20, fig12=25,
                   conclusion2=25, fig13=10, model_errors=30, unified=40),
}
EXISTING = ("analytic", "calibration", "fig4")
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
        return f"{PRESETS[preset]['label']}: no wall-time budget for this preset (measured total {minutes:.1f} min).", None
    budget = BUDGET[preset]
    head = f"{PRESETS[preset]['label']} ({BUDGET_COMMAND[preset]}) budget {budget / 60:.0f} min"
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
    name: str
    module: str
    out: Path
    args: list = field(default_factory=list)
    status: str = "not run"
    wall: float = 0.0
    code: int | None = None

    def command(self) -> list[str]:
        return [sys.executable, "-m", self.module, "--out", str(self.out), *self.args]


def jobs_for(preset: str, results: Path, workers: int) -> list[Job]:
    q = ["--quick"] if preset != "default" else []
    fig4 = results / ("fig4" if preset == "default" else "fig4-quick")
    jobs = [Job("analytic", "coatimpact.verification.figures_analytic", results / "analytic"),
            Job("calibration", "coatimpact.calibration.run", results / "calibration", [*q, "--workers", str(workers)]),
            Job("fig4", "coatimpact.verification.fig4", fig4, [*q, "--workers", str(workers)])]
    for name in STUDIES:
        args = ["--preset", preset, "--workers", str(workers)]
        if name == "fig8a" and preset != "coarse":
            args += ["--fig4-runs", str(fig4 / "runs")]
        if name == "lambda_sweep":
            args += ["--seed", str(fig4 / "runs"), "--seed", str(out_folder("fig8a", preset, results) / "runs")]
        if name == "fig13":
            args += ["--fig12", str(out_folder("fig12", preset, results) / "summary.json")]
        jobs.append(Job(name, f"coatimpact.verification.studies.{name}", out_folder(name, preset, results), args))
    # the unified contact law and impact model (its quick fit unless default); it reuses the Fig. 12 runs
    f12 = "coarse" if preset == "coarse" else preset
    jobs.append(Job("unified", "coatimpact.verification.unified", out_folder("unified", preset, results),
                    [*(["--quick"] if preset != "default" else []), "--workers", str(workers), "--fig12-preset", f12,
                     "--fig12-out", str(out_folder("fig12", f12, results))]))
    return jobs


def run_job(job: Job, log_dir: Path, index: int, total: int, t_start: float, eta: float) -> None:
    log_dir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    print(f"[reproduce {index}/{total}] {job.name}: {' '.join(job.command()[1:])}  (elapsed "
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


# --- the claims of the existing jobs, read from their outputs ------------------------------------------------

def table_rows(text: str, heading: str) -> list[list[str]]:
    """The rows of the first markdown table after `heading` (cells split on ' | ', so '|' inside a cell
    without spaces around it survives)."""
    i = text.find(heading)
    if i < 0:
        return []
    rows, started = [], False
    for line in text[i:].splitlines()[1:]:
        if line.startswith("|"):
            started = True
            if set(line.replace("|", "").strip()) <= {"-"}:
                continue
            rows.append([c.strip() for c in line.strip().strip("|").split(" | ")])
        elif started:
            break
    return rows[1:]


def analytic_claims(out: Path) -> list[dict]:
    path = out / "claims.md"
    if not path.exists():
        return []
    claims = []
    for c in table_rows(path.read_text(), "# The paper's FEM-free claims"):
        if len(c) >= 5:
            claims.append(dict(claim=c[0], where=c[1], paper=c[2], ours=" | ".join(c[3:-1]), verdict=c[-1],
                               evidence=str(path)))
    return claims


def fig4_claims(out: Path) -> list[dict]:
    path = out / "report.md"
    if not path.exists():
        return []
    text = path.read_text()
    claims = []
    for c in table_rows(text, "## The paper's HAM error claims"):
        if len(c) == 5:
            claims.append(dict(claim=f"HAM {c[1][4:]} order: d_m error below {c[3]} (lambda = {c[0]}, vs the ODE)",
                               where="Sec. 3.1, Fig. 4", paper=f"< {c[3]}", ours=c[2], verdict=c[4], evidence=str(path)))
    verdict = text[text.find("## Verdict"):text.find("## Cases")] if "## Verdict" in text else ""
    for line in verdict.splitlines():
        if line.startswith("- "):
            name = line[2:].split(":")[0]
            claims.append(dict(claim=f"Fig. 4: the FEM's {name} against the theory (ODE, Eq. 15)", where="Sec. 3.1, Fig. 4",
                               paper="'agrees' (no number)", ours=line[2:].split(":", 1)[1].strip(),
                               verdict="measured (no number claimed)", evidence=str(path)))
    return claims


def calibration_claims(out: Path, preset: str) -> list[dict]:
    path = out / ("report.md" if preset == "default" else "report_quick.md")
    if not path.exists():
        return []
    text = path.read_text()
    claims = []
    m = re.search(r"Trend \(App\. A2: (.*?)\), on our FEM points: (.*?): (holds|does not hold)\.", text)
    if m:
        claims.append(dict(claim=f"App. A2: {m.group(1)} (on our static FEM points)", where="App. A2, Fig. A3(a)",
                           paper="tends to 1", ours=m.group(2), verdict="holds" if m.group(3) == "holds" else "FAILS",
                           evidence=str(path)))
    m = re.search(r"paper's fit reproduces our FEM within its own fitting error \((.*?)\) for: (.*?)\. Mean", text, re.S)
    if m:
        reproduced = [s.strip() for s in m.group(2).split(",")] if m.group(2).strip() != "no setting" else []
        claims.append(dict(claim="Eq. 63 (the paper's gamma1 fit) reproduces the static FEM within its fitting error "
                                 "(COD 0.9965)", where="App. A2, Fig. A3(a)", paper="COD 0.9965",
                           ours="reproduced for: " + (", ".join(reproduced) or "no setting"),
                           verdict="holds" if reproduced else "FAILS", evidence=str(path)))
    m = re.search(r"COD = ([0-9.]+) \(paper: 0\.9999\)", text)
    if m:
        claims.append(dict(claim="Eq. 64 (gamma2) fits the static FEM", where="App. A2, Fig. A3(b)", paper="COD 0.9999",
                           ours=f"refit COD {m.group(1)}", verdict="measured (no number claimed)", evidence=str(path)))
    return claims


EXISTING_FIGURES = {
    "analytic": (("fig3.png", "Fig. 3: d_m against lambda, ODE vs Eq. 23, and its relative error"),
                 ("fig5.png", "Fig. 5: relative error of the HAM orders 0-2 in d_m"),
                 ("figA4.png", "Fig. A4: power series, small-parameter expansion and HAM (lambda = 0.6)"),
                 ("figA5.png", "Fig. A5: contact force histories (analytic)"),
                 ("figA6.png", "Fig. A6: F_m against lambda (analytic)"),
                 ("figA7.png", "Fig. A7: t_t, t_c, t_r, eta against lambda (analytic)"),
                 ("fig7.png", "Fig. 7: I_t against lambda (analytic)"),
                 ("fig10.png", "Fig. 10: xi and e against lambda (analytic)")),
    "calibration": (("fig2.png", "Fig. 2: static F-delta of the FEM against Hertz, Conway and Eq. 2"),
                    ("figA3.png", "Fig. A3: gamma1 and gamma2 refitted to the static FEM")),
    "fig4": (("fig4.png", "Fig. 4: contact depth by HAM 0-2, the ODE, RK4 and the FEM (lambda = 0.1, 0.3, 0.6, 1.2)"),
             ("figA5_fem.png", "Fig. A5 layout: contact force with the FEM"),
             ("fig7_8_10_fem.png", "Figs. 7, 10(b) with the FEM points of the Fig. 4 cases, Fig. 8(b)"),
             ("fig9.png", "Fig. 9: plate deflection at r = 1, 2, 4 mm (lambda = 0.6)")),
}
EXISTING_SETTINGS = {"analytic": "analytic: DOP853 (rtol 1e-12), RK4, HAM by Clenshaw-Curtis (192 nodes)",
                     "calibration": "static FEM; mesh and penalty evidence in each figure's title and report*.md",
                     "fig4": "dynamic FEM; settings and convergence in each figure's title and report.md"}


def job_summary(job: Job, preset: str) -> dict:
    """figures, claims and settings of a job, from its summary.json (studies) or its outputs (existing jobs)."""
    if job.name in EXISTING:
        figs = [dict(file=f, caption=c) for f, c in EXISTING_FIGURES[job.name] if (job.out / f).exists()]
        claims = {"analytic": lambda: analytic_claims(job.out), "fig4": lambda: fig4_claims(job.out),
                  "calibration": lambda: calibration_claims(job.out, preset)}[job.name]()
        return dict(title={"analytic": "Analytic figures and claims", "calibration": "gamma calibration (static FEM)",
                           "fig4": "Fig. 4 verification (dynamic FEM)"}[job.name], figures=figs, claims=claims,
                    settings=EXISTING_SETTINGS[job.name])
    path = job.out / "summary.json"
    if not path.exists():
        return dict(title=job.name, figures=[], claims=[], settings="")
    s = json.loads(path.read_text())
    for c in s["claims"]:
        c["evidence"] = str(job.out / c.get("evidence", "report.md"))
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


def blocks(jobs: list[Job], summaries: dict, preset: str, results: Path, total: float,
           timing: str | None = None) -> list:
    """The page as blocks: ("h1"|"h2"|"h3"|"p", text), ("table", header, rows), ("img", src, caption);
    a table cell is text or ("link", text, href). `timing`: the budget verdict (budget_verdict)."""
    from coatimpact.verification.store import provenance
    prov = provenance()
    expected = EXPECTED.get(preset, {})
    out = [("h1", "coatimpact: the paper reproduced (Pan et al., IJSS 2023)"),
           ("p", f"Preset: {PRESETS[preset]['label']}. Code revision {prov['code_revision']}, {prov['date'][:19]}. Total "
                 f"wall time {total:.0f} s. Command: "
                 + {"default": "make reproduce", "quick": "make reproduce QUICK=1"}.get(
                     preset, f"python -m coatimpact.verification.reproduce --preset {preset}") + "."),
           ("h2", "Run times")]
    if timing:
        out.append(("p", f"Wall-time budget: {timing}"))
    out += [("table", ["job", "what", "output", "wall time [s] (measured)", "expected [s] (ETA table)", "status"],
             [(j.name, summaries[j.name]["title"], ("link", rel_link(j.out, results) + "/", rel_link(j.out, results) + "/"),
               f"{j.wall:.0f}" if j.code is not None else "-", f"{expected[j.name]:.0f}" if j.name in expected else "-",
               j.status) for j in jobs] + [("total", "elapsed, all jobs run in this invocation", "", f"{total:.0f}",
                                            f"{sum(expected.get(j.name, 0) for j in jobs):.0f}", "")])]
    rows = []
    for j in jobs:
        for c in summaries[j.name]["claims"]:
            ev = c["evidence"]
            rows.append((c["claim"], c["where"], c["paper"], c["ours"], c["verdict"],
                         ("link", rel_link(ev, results), rel_link(ev, results)) if Path(ev).exists() else "missing"))
    counts = {v: sum(r[4] == v for r in rows) for v in sorted({r[4] for r in rows})}
    out += [("h2", "Claims"),
            ("p", f"{len(rows)} claims: " + ", ".join(f"{n} {v}" for v, n in counts.items())
                  + ". Verdicts are computed from the numbers in the evidence file."),
            ("table", ["claim", "where", "paper", "ours", "verdict", "evidence"], rows),
            ("h2", "Tables"),
            ("table", ["table", "file"], [("Table 1 evaluated (deep and shallow columns, fits vs ODE)",
                                           ("link", "table1.md", "table1.md")),
                                          ("Table A2 recomputed (lambda of every row by Eq. 19)",
                                           ("link", "analytic/table_a2.md", "analytic/table_a2.md")
                                           if (results / "analytic" / "table_a2.md").exists() else "not run")]),
            ("h2", "Figures")]
    for j in jobs:
        s = summaries[j.name]
        if not s["figures"]:
            continue
        out.append(("h3", f"{s['title']} ({j.name})"))
        if s.get("settings"):
            out.append(("p", f"Settings: {s['settings']}"))
        for f in s["figures"]:
            src = rel_link(j.out / f["file"], results)
            out.append(("img", src, f["caption"]))
    return out


def inline_md(c) -> str:
    if isinstance(c, tuple) and c[0] == "link":
        return f"[{cell(c[1])}]({c[2]})"
    return cell(c)


def inline_html(c) -> str:
    if isinstance(c, tuple) and c[0] == "link":
        return f'<a href="{html.escape(c[2])}">{html.escape(c[1])}</a>'
    text = html.escape(str(c))
    return f"<b>{text}</b>" if text in ("holds", "FAILS") else text


def render_md(bl) -> str:
    lines = []
    for b in bl:
        kind = b[0]
        if kind in ("h1", "h2", "h3"):
            lines += [{"h1": "#", "h2": "##", "h3": "###"}[kind] + " " + b[1], ""]
        elif kind == "p":
            lines += [b[1], ""]
        elif kind == "table":
            lines += ["| " + " | ".join(b[1]) + " |", "|" + "---|" * len(b[1])]
            lines += ["| " + " | ".join(inline_md(c) for c in r) + " |" for r in b[2]] + [""]
        elif kind == "img":
            lines += [f"![{cell(b[2][:80])}]({b[1]})", "", f"*{b[2]}*", ""]
    return "\n".join(lines)


def render_html(bl) -> str:
    body = []
    for b in bl:
        kind = b[0]
        if kind in ("h1", "h2", "h3"):
            body.append(f"<{kind}>{html.escape(b[1])}</{kind}>")
        elif kind == "p":
            body.append(f"<p>{html.escape(b[1])}</p>")
        elif kind == "table":
            head = "".join(f"<th>{html.escape(h)}</th>" for h in b[1])
            rows = "".join("<tr>" + "".join(f"<td>{inline_html(c)}</td>" for c in r) + "</tr>" for r in b[2])
            body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
        elif kind == "img":
            body.append(f'<figure><img src="{html.escape(b[1])}" alt="{html.escape(b[2][:80])}">'
                        f"<figcaption>{html.escape(b[2])}</figcaption></figure>")
    style = ("body{font-family:sans-serif;max-width:1400px;margin:auto;padding:1em}table{border-collapse:collapse;"
             "font-size:0.85em}td,th{border:1px solid #ccc;padding:3px 6px;vertical-align:top}img{max-width:100%}"
             "figcaption{font-size:0.85em;color:#333;margin-bottom:1.5em}")
    return ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>coatimpact: reproduction</title>"
            f"<style>{style}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


def write_index(jobs: list[Job], preset: str, results: Path, total: float, timing: str | None = None
                ) -> tuple[Path, Path]:
    (results / "table1.md").write_text(table1_markdown())
    summaries = {j.name: job_summary(j, preset) for j in jobs}
    bl = blocks(jobs, summaries, preset, results, total, timing)
    md, htm = results / "index.md", results / "index.html"
    md.write_text(render_md(bl))
    htm.write_text(render_html(bl))
    return md, htm


def add_arguments(ap) -> None:
    """The options of this job (`python -m` and `coatimpact <job>` share them)."""
    ap.add_argument("--results", type=Path, default=Path("results"))
    ap.add_argument("--preset", choices=tuple(PRESETS), default="default")
    ap.add_argument("--quick", action="store_true", help="same as --preset quick")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--jobs", default=None, help="comma-separated job names (default: all; coarse: all but "
                                                  "calibration and fig4)")
    ap.add_argument("--index-only", action="store_true", help="rebuild index.md/html from the existing outputs")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(ap)
    return run(ap.parse_args(argv), ap)


def run(args, ap) -> int:
    """Run the job with parsed options; `ap` (its parser) reports option conflicts."""
    preset = "quick" if args.quick else args.preset
    results = args.results
    results.mkdir(parents=True, exist_ok=True)
    every = jobs_for(preset, results, args.workers)
    names = ([n.strip() for n in args.jobs.split(",")] if args.jobs else
             [j.name for j in every if preset != "coarse" or j.name not in ("calibration", "fig4")])
    unknown = set(names) - {j.name for j in every}
    if unknown:
        ap.error(f"unknown job(s) {sorted(unknown)}; jobs: {[j.name for j in every]}")
    jobs = [j for j in every if j.name in names]
    t0 = time.perf_counter()
    if not args.index_only:
        expected = EXPECTED[preset]
        for i, job in enumerate(jobs, 1):
            eta = sum(expected.get(j.name, 60) for j in jobs[i - 1:])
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
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

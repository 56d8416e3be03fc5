"""The one file every job hands to `make reproduce`: `<out>/summary.json`.

Its fields: study (the job's name), title, command, preset, settings (one line: the model and discretisation),
figures (each {file, caption, figure}), claims (each a claim row, below), failures, data (numbers other jobs read),
wall_time, code_revision and date.

A claim row has the fields of CLAIM_FIELDS:
  claim     the paper's statement, as tested;
  where     where the paper makes it ("Sec. 3.1, Fig. 4", "App. A2", "beyond the paper; Fig. 12");
  paper     the paper's number ('agrees' when it gives none);
  ours      our number, as the job computed it;
  verdict   the job's computed verdict: one of VERDICTS (`verdict`, the one function every job calls; a job says
            which verdict a claim without its number gets: MEASURED, or NOT_AVAILABLE where its runs failed);
  evidence  the file of the job's folder that holds the numbers (report.md, claims.md, ...);
  figure    the paper figures the claim is about (["Fig. 4"], ["Fig. A6", "Fig. 7"], or [] for none), read from
            `where` by paper_figures unless the job gives them.
A claim without a figure belongs to its section (section_of(where)). A figure entry's `figure` is read from the
start of its caption (caption_figures) unless the job gives it.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from coatimpact.runs.provenance import stamp

CLAIM_FIELDS = ("claim", "where", "paper", "ours", "verdict", "evidence", "figure")
SUMMARY_FILE = "summary.json"

#: The verdicts: the claim holds, fails, is measured against no number of the paper, or could not be computed
#: (the runs it needs failed).
HOLDS, FAILS, MEASURED, NOT_AVAILABLE = "holds", "FAILS", "measured (no number claimed)", "not available"
#: A claim whose inputs the paper does not give (e.g. the literature experiments of Fig. 13).
NOT_CHECKABLE = "not checkable here"
VERDICTS = (FAILS, NOT_AVAILABLE, MEASURED, HOLDS, NOT_CHECKABLE)


def verdict(ok: bool | None, none: str = MEASURED) -> str:
    """HOLDS for True, FAILS for False, `none` (MEASURED or NOT_AVAILABLE) for None."""
    return none if ok is None else HOLDS if ok else FAILS

# "Fig. 4", "Figs. 7, 10(b)", "Fig. A3a", "Figs. A6, A7, 7", "Figs. 7/10/A6/A7", "Figs. 4 and 12"
_ONE = r"A?\d+(?:\([a-z]\)|[a-z](?![a-z]))?"          # 8, 8(b), 8b, A3, A3a
_LIST = re.compile(rf"\bFigs?\.\s*({_ONE}(?:\s*(?:,|/|and)\s*{_ONE})*)")
_LABEL = re.compile(r"A?\d+")


def figure_label(number: str) -> str:
    """'4' -> 'Fig. 4', 'A6' -> 'Fig. A6'."""
    return f"Fig. {number}"


def paper_figures(text: str) -> list[str]:
    """The paper figures named in `text`, in order, each once, panels dropped: 'Sec. 3.2, Fig. 8(b)' ->
    ['Fig. 8']; 'App. A4, Figs. A6, A7, 7' -> ['Fig. A6', 'Fig. A7', 'Fig. 7']; 'Sec. 2.2' -> []."""
    out = []
    for m in _LIST.finditer(text):
        for number in _LABEL.findall(m.group(1)):
            label = figure_label(number)
            if label not in out:
                out.append(label)
    return out


def caption_figures(caption: str) -> list[str]:
    """The paper figures a picture shows: those named at the very start of its caption ('Fig. 8(a) layout: ... the
    Fig. 4 cases' -> ['Fig. 8']); none when the caption does not start with one."""
    m = _LIST.match(caption.lstrip())
    return paper_figures(m.group(0)) if m else []


def section_of(where: str) -> str:
    """The section a claim belongs to: the first part of `where` ('App. A4 / Sec. 3.2-3.3' -> 'App. A4',
    'Table 1 (Zener), Sec. 3.3' -> 'Table 1', 'Conclusion (2), Sec. 3.3' -> 'Conclusion (2)', 'beyond the paper;
    Eq. 2' -> 'beyond the paper')."""
    first = re.split(r"[,;]| / ", where, maxsplit=1)[0]
    return re.sub(r"\s*\((?!\d+\))[^)]*\)\s*$", "", first).strip() or "elsewhere"


def claim_row(claim: str, where: str, paper: str, ours: str, verdict: str, evidence: str = "report.md",
              figure: list[str] | str | None = None) -> dict:
    """One claim row (CLAIM_FIELDS); `figure` defaults to the figures named in `where`; a single label is
    accepted for one figure."""
    if figure is None:
        figure = paper_figures(where)
    elif isinstance(figure, str):
        figure = [figure]
    return dict(claim=claim, where=where, paper=paper, ours=ours, verdict=verdict, evidence=evidence,
                figure=list(figure))


def figure_entry(file: str, caption: str, figure: list[str] | str | None = None) -> dict:
    """One figure of a job: its file (in the job's folder), caption and the paper figures it shows."""
    if figure is None:
        figure = caption_figures(caption)
    elif isinstance(figure, str):
        figure = [figure]
    return dict(file=file, caption=caption, figure=list(figure))


@dataclass(frozen=True)
class JobHeading:
    """Which job a summary file is of: its study (the job's name), title, the command that runs it and its preset."""
    study: str
    title: str
    command: str
    preset: str


def write_summary(out: str | Path, job: JobHeading, figures=(), claims=(), settings: str = "",
                  name: str = SUMMARY_FILE, **extra) -> Path:
    """Write `<out>/<name>` (summary.json): the job's heading, the claims as claim rows and the figures as figure
    entries (a row or entry without its `figure` gets it from `where` or the caption), the code revision and the
    date of this invocation; `extra`: wall_time, failures, data, ... Returns the path."""
    prov = stamp()
    extra = dict(dict(code_revision=prov["code_revision"], date=prov["date"]), **extra)
    path = Path(out) / name
    body = dict(study=job.study, title=job.title, command=job.command, preset=job.preset,
                figures=[figure_entry(**f) for f in figures], claims=[claim_row(**c) for c in claims],
                settings=settings, **extra)
    path.write_text(json.dumps(body, indent=1, default=str) + "\n")
    return path


def read_summary(path: str | Path) -> dict | None:
    """A summary file's content, its figures and claims completed as write_summary completes them (files
    written before a field existed); None when there is no such file."""
    path = Path(path)
    if not path.is_file():
        return None
    s = json.loads(path.read_text())
    s["figures"] = [figure_entry(**f) for f in s.get("figures", [])]
    s["claims"] = [claim_row(**c) for c in s.get("claims", [])]
    return s


def write_findings(out: str | Path, job: str, command: str, statements: list[str], preset: str | None = None) -> Path:
    """Write `<out>/findings.json` for one job; `preset` (the studies' presets) is recorded when given, and the
    findings page (docs/findings.md) shows only default-preset findings (verification.findings.render)."""
    path = Path(out) / "findings.json"
    prov = stamp()
    data = dict(job=job, command=command, statements=list(statements), code_revision=prov["code_revision"],
                date=prov["date"])
    if preset is not None:
        data["preset"] = preset
    path.write_text(json.dumps(data, indent=1) + "\n")
    return path

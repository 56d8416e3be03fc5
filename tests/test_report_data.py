"""A job's report is data (coatimpact.runs.report): a title and named sections, rendered to markdown by one function.

A study's report is built without markdown and checked by its section names; Summary.write places the failed runs
first and the wall time last and writes what the one renderer gives; the claims section is the claim rows' table;
no module of verification/ or calibration/ looks up or inserts a report line by its text or position.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from coatimpact.runs.report import Report, Section, render

ROOT = Path(__file__).resolve().parents[1]


def test_a_section_renders_its_heading_by_its_style():
    assert Section("Claims", ["x", ""]).markdown_lines() == ["## Claims", "", "x", ""]
    assert Section("Sub", ["y"], heading="###").markdown_lines() == ["### Sub", "", "y"]
    assert Section("FEM runs that failed", ["- a: b", ""], heading="bold").markdown_lines() == [
        "**FEM runs that failed:**", "", "- a: b", ""]
    assert Section("Overview", ["text", ""], heading="").markdown_lines() == ["text", ""]
    with pytest.raises(ValueError):
        Section("x", heading="#")


def test_a_report_is_frozen_and_places_sections_by_name():
    doc = Report("T", (Section("A", ["a", ""]), None, Section("Outputs", ["o"])))
    assert doc.names() == ("A", "Outputs")                     # None: a section the job has not got
    with pytest.raises(AttributeError):
        doc.title = "U"
    placed = doc.placed([Section("B", ["b", ""]), None], before="Outputs").placed([Section("F", ["f"])], first=True)
    assert placed.names() == ("F", "A", "B", "Outputs")
    assert doc.names() == ("A", "Outputs")                     # the original is unchanged
    assert render(placed) == "# T\n\n## F\n\nf\n## A\n\na\n\n## B\n\nb\n\n## Outputs\n\no\n"
    assert placed.section("B").lines == ("b", "")
    with pytest.raises(KeyError):
        placed.section("C")


def _old_write(lines: list[str], failures, wall_line: str) -> str:
    """What Summary.write wrote before reports were data: the failures inserted after line 1, the wall time
    appended."""
    lines = list(lines)
    if failures:
        lines[1:1] = ["", "**FEM runs that failed:**", ""] + [f"- {a}: {b}" for a, b in failures]
    lines += ["", wall_line, ""]
    return "\n".join(lines) + "\n"


def test_summary_write_places_the_failures_first_and_the_wall_time_last(tmp_path, capsys):
    from coatimpact.verification.studies.common import Summary
    summary = Summary("demo", "Demo", "coatimpact study demo", "coarse", tmp_path)
    summary.claim("a claim", "Sec. 1", "1", "1.0", "HOLDS")
    summary.failures = [("run a", "diverged"), ("run b", "killed")]
    doc = Report("Demo -- coarse preset", (Section("Overview", ["Intro.", ""], heading=""),
                                            summary.claims_section(), Section("Points", ["table", ""])))
    assert summary.write(doc) == 1
    text = (tmp_path / "report.md").read_text()
    wall = next(line for line in text.splitlines() if line.startswith("Wall time of this invocation"))
    assert text == _old_write(doc.markdown_lines(), summary.failures, wall)
    assert text.startswith("# Demo -- coarse preset\n\n**FEM runs that failed:**\n\n- run a: diverged\n- run b: killed"
                           "\n\nIntro.\n")
    assert capsys.readouterr().out.startswith(text)            # printed as written


def test_a_study_report_is_sections_built_from_its_data(tmp_path):
    """fig13 (analytic, no FEM): its report's sections, its claims section from the claim rows, and report.md the
    rendering of that report with the wall time closing it."""
    from coatimpact.verification.studies import fig13
    from coatimpact.verification.studies.common import Summary
    summary = Summary(fig13.NAME, "Fig. 13: regime map", "coatimpact study fig13", "coarse", tmp_path)
    d = fig13.compute()
    doc = fig13.report(d, summary, None)
    assert isinstance(doc, Report)
    assert doc.title == "Fig. 13: regime map (analytic) -- coarse preset"
    assert doc.names() == ("Overview", "Claims", "Bounds against h2 (2h1 = 0.1 mm, R = 0.9 mm, Table A1) [m/s]")
    claims = doc.section("Claims")
    assert claims.lines[0] == summary.claim_lines()[0]
    assert [c["claim"] for c in summary.claims][0] in claims.lines[0]
    assert summary.write(doc) == 0
    text = (tmp_path / "report.md").read_text()
    body, closing = text.rsplit("\n\nWall time of this invocation: ", 1)
    assert body + "\n" == render(doc)
    assert re.fullmatch(r"\d+ s \(preset coarse\)\.\n\n", closing)


def test_fig4_places_its_sections_by_name():
    """verify-fig4's report names the sections the job places others before (the chain, the fields)."""
    from coatimpact.verification import fig4_report
    doc = Report("Fig. 4", (fig4_report.failures_section([("x", "failed")]), Section(fig4_report.CASES, ["- c", ""]),
                            Section(fig4_report.OUTPUTS, ["files"])))
    doc = doc.placed([Section("The chain", ["t", ""])], before=fig4_report.CASES)
    assert doc.names() == ("FEM runs that failed", "The chain", "Cases", "Outputs")
    assert render(doc).endswith("## Outputs\n\nfiles\n")


#: A report line looked up by its text, or lines inserted at a position of a list of report lines.
ANCHORS = (re.compile(r"\.index\(\s*f?[\"']#"), re.compile(r"\[\s*(\w+)\s*:\s*\1\s*\]\s*="),
           re.compile(r"lines\.insert\("))
#: The job report writers: their headings are section names, never markdown literals.
REPORT_WRITERS = (*sorted((ROOT / "verification" / "studies").glob("*.py")),
                  *(ROOT / "verification" / f for f in ("fig4.py", "fig4_report.py", "chain.py", "unified.py",
                                                        "unified_report.py", "figures_analytic.py")),
                  *(ROOT / "calibration" / f for f in ("run.py", "report.py", "plate_kernel.py")))


def test_no_report_line_is_looked_up_or_inserted_by_text():
    hits = [f"{path.relative_to(ROOT)}:{n}: {line.strip()}"
            for folder in ("verification", "calibration") for path in sorted((ROOT / folder).rglob("*.py"))
            for n, line in enumerate(path.read_text().splitlines(), 1) if any(p.search(line) for p in ANCHORS)]
    assert not hits, "report lines found by text or inserted at a position:\n" + "\n".join(hits)


def test_report_writers_name_their_sections():
    heading = re.compile(r"f?[\"']#{2,} ")
    hits = [f"{path.relative_to(ROOT)}:{n}: {line.strip()}" for path in REPORT_WRITERS
            for n, line in enumerate(path.read_text().splitlines(), 1) if heading.search(line)]
    assert not hits, "markdown headings written as text instead of Section names:\n" + "\n".join(hits)

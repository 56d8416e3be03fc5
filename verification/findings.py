"""What the project found, as computed statements: each job writes `findings.json` beside its report, and the
"What we found" section of the manual's findings page (docs/findings.md, between its markers) is rendered from
those files (`make findings`), never typed.

A findings file holds the job's name, the command that made it, its provenance (code revision, date) and a
list of one-line markdown statements built from the same numbers as the job's report.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from coatimpact.runs.job import job_main
from coatimpact.runs.provenance import short_revision
from coatimpact.verification.registry import REPRODUCED, STUDIES

START, END = "<!-- findings:start -->", "<!-- findings:end -->"
#: The page that holds the section (relative to the repository, where `make findings` runs).
PAGE = "docs/findings.md"

#: The jobs whose findings the findings page shows, in order: (folder under results/, make target). The paper's
#: studies (verification.registry.STUDIES, Figs. 6, 8a, 11, 12, 13, the lambda sweep, Conclusion (2)) are shown from their
#: default-preset folders results/<name> (`make reproduce` writes them; verification.studies.common.out_folder).
SOURCES = (("analytic", "make figures-analytic"), ("calibration", "make calibrate-gamma"),
           ("fig4", "make verify-fig4")) + tuple(
    (name, "make reproduce" if name in REPRODUCED else f"coatimpact study {name}") for name in STUDIES) + (
    ("unified", "make unified"),
    ("fig4-abaqus-nlgeom-sphere", "make verify-fig4 KINEMATICS=abaqus-nlgeom GAP=sphere"),
    ("lambda_sweep-abaqus-nlgeom-sphere", "make lambda-sweep KINEMATICS=abaqus-nlgeom GAP=sphere"))


def render_source(results: str | Path, folder: str, command: str) -> list[str]:
    """The lines of one source's block: its header and statements, or the line saying why it is not shown."""
    path = Path(results) / folder / "findings.json"
    if not path.exists():
        return [f"*`{command}`: not run yet (no `{path}`).*", ""]
    f = json.loads(path.read_text())
    if f.get("preset", "default") != "default":
        return [f"*`{command}`: `{path}` comes from the {f['preset']} preset, not the default resolution: not "
                "shown (rerun at the default preset).*", ""]
    return ([f"**{f['job']}** (`{f['command']}`, revision {short_revision(f['code_revision'])}, {f['date'][:10]}):", ""]
            + [f"- {s}" for s in f["statements"]] + [""])


def render(results: str | Path = "results") -> str:
    """The findings section: every available findings file, with where it came from. A missing file, or one
    written at another preset than the default (a study run with --preset quick/coarse into results/<name>), is
    a line saying so, never a silent gap."""
    lines = [START, ""]
    for folder, command in SOURCES:
        lines += render_source(results, folder, command)
    return "\n".join(lines + [END])


def source_blocks(section: str, appended_ok: bool = False) -> list[list[str]]:
    """A rendered section split into its sources' blocks (each starts with a header or a 'not shown' line).
    `appended_ok`: the section may lack the blocks of the last sources of SOURCES (added since it was rendered)."""
    body = section.split("\n")[2:-1]
    blocks: list[list[str]] = []
    for line in body:
        if line.startswith("**") or line.startswith("*`"):
            blocks.append([])
        blocks[-1].append(line)
    if len(blocks) > len(SOURCES) or (len(blocks) < len(SOURCES) and not appended_ok):
        raise ValueError(f"the findings section has {len(blocks)} blocks, not one per source ({len(SOURCES)})")
    return blocks


def rerender_sources(section: str, results: str | Path, folders: list[str]) -> str:
    """The section with only the blocks of `folders` rendered anew from results/; the others kept as they are
    (each keeps the revision and date of the run that made it); a source added to SOURCES since the section was
    rendered gets its block."""
    blocks = source_blocks(section, appended_ok=True)
    blocks += [[] for _ in SOURCES[len(blocks):]]
    for i, (folder, command) in enumerate(SOURCES):
        if folder in folders or not blocks[i]:
            blocks[i] = render_source(results, folder, command)
    return "\n".join([START, ""] + [line for b in blocks for line in b] + [END])


def replace_section(text: str, section: str) -> str:
    if START not in text or END not in text:
        raise ValueError(f"the page has no findings markers {START} ... {END}")
    a, b = text.index(START), text.index(END) + len(END)
    return text[:a] + section + text[b:]


def add_arguments(ap) -> None:
    """The options of `coatimpact findings`."""
    ap.add_argument("--results", default="results")
    ap.add_argument("--page", default=PAGE, help=f"the page whose findings section is rewritten (default: {PAGE})")
    ap.add_argument("--only", nargs="+", choices=[f for f, _ in SOURCES], metavar="SOURCE",
                    help="re-render only these sources' blocks and keep the others as they are")


def main(argv=None) -> int:
    """The renderer on a parser of its own (tests); the command line is `coatimpact findings`."""
    return job_main(sys.modules[__name__], argv)


def run(args, ap) -> int:
    """Rewrite the page's findings section (all sources, or those of --only); `ap`, its parser, is not needed."""
    page = Path(args.page)
    text = page.read_text()
    if args.only:
        old = text[text.index(START):text.index(END) + len(END)] if START in text and END in text else ""
        section = rerender_sources(old, args.results, args.only) if old else render(args.results)
    else:
        section = render(args.results)
    page.write_text(replace_section(text, section))
    print(f"updated the findings section of {page} from {args.results}/*/findings.json"
          + (f" (only {', '.join(args.only)})" if args.only else ""))
    return 0

"""One way in: every job is a `coatimpact` subcommand (coatimpact.cli), and the Makefile, the manual and
`make reproduce` run the jobs through it.

- every command a Makefile recipe runs with the venv's Python is pip, pytest or a bench/ script; every other is the
  `coatimpact` script with one of its subcommands (`study` with one of verification.registry.STUDIES);
- each job row of docs/jobs.md (make target, command) is that make target's `coatimpact` command;
- no `python -m coatimpact.<module>` is left in the Makefile, the README or docs/ (the generated block of
  docs/findings.md excepted: each of its headers is the command recorded in the findings file of a run made
  before the studies were subcommands, rewritten by `make findings` after a rerun);
- no module of the package has a `__main__` block but the CLI's own (coatimpact/cli.py, coatimpact/__main__.py);
- every driver module of the CLI (coatimpact.cli.DRIVERS, the studies) defines add_arguments and run;
- `make reproduce` (verification.reproduce) starts its jobs as `python -m coatimpact <subcommand>`.
The `--help` of every subcommand is run by tests/test_readme.py.
"""
import ast
import re
import shlex
from pathlib import Path

import pytest

from coatimpact.cli import DRIVERS, ORDER, STUDY
from coatimpact.verification.registry import STUDIES, entry

ROOT = Path(__file__).resolve().parents[1]
MAKEFILE = ROOT / "Makefile"
PAGES = (ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")))
FINDINGS_START, FINDINGS_END = "<!-- findings:start -->", "<!-- findings:end -->"


def recipes() -> dict[str, list[str]]:
    """Makefile target -> its recipe lines (continuations joined), for the rules whose target is a plain name."""
    out, target = {}, None
    text = MAKEFILE.read_text().replace("\\\n", " ")
    for line in text.splitlines():
        m = re.match(r"^([a-z][\w -]*):(?!=)", line)
        if m:
            names = m.group(1).split()
            target = names
            for name in names:
                out.setdefault(name, [])
        elif line.startswith("\t") and target:
            for name in target:
                out[name].append(line.strip().lstrip("@"))
        elif line.strip() and not line.startswith("#"):
            target = None
    return out


def cli_subcommand(line: str) -> list[str] | None:
    """The words after `$(CLI)` of a recipe line (the `coatimpact` script), or None."""
    if "$(CLI)" not in line:
        return None
    return shlex.split(line.split("$(CLI)", 1)[1])


def test_the_makefile_is_read():
    r = recipes()
    assert {"test", "figures-analytic", "calibrate-gamma", "verify-fig4", "lambda-sweep", "reproduce", "unified",
            "crosscheck-calculix", "findings", "bench"} <= set(r)
    assert r["findings"] == r["readme-findings"]


def test_every_makefile_command_is_a_coatimpact_subcommand_or_a_bench_script():
    bad = []
    for target, lines in recipes().items():
        for line in lines:
            for m in re.finditer(r"\$\(PY\)\s+(\S+)(?:\s+(\S+))?", line):
                first, second = m.groups()
                if not ((first == "-m" and second in ("pip", "pytest")) or re.fullmatch(r"bench/\w+\.py", first)):
                    bad.append(f"{target}: $(PY) {first} {second or ''}")
            words = cli_subcommand(line)
            if words is not None:
                if not words or words[0] not in ORDER:
                    bad.append(f"{target}: $(CLI) {' '.join(words)}: not a subcommand")
                elif words[0] == STUDY and (len(words) < 2 or words[1] not in STUDIES):
                    bad.append(f"{target}: $(CLI) {' '.join(words)}: not a study")
            if re.search(r"-m coatimpact\b", line):
                bad.append(f"{target}: {line}")
    assert not bad, "\n".join(bad)


def job_rows() -> list[tuple[str, str]]:
    """docs/jobs.md's table: (make target, its command) of every row whose command is a `coatimpact` one."""
    rows = []
    for line in (ROOT / "docs" / "jobs.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 3 and cells[0].startswith("`make "):
            target = re.match(r"`make ([\w-]+)`", cells[0]).group(1)
            command = re.match(r"`([^`]+)`", cells[1]).group(1)
            if command.startswith("coatimpact "):
                rows.append((target, command))
    return rows


def test_each_job_of_the_jobs_page_is_its_make_targets_coatimpact_command():
    rows, r = job_rows(), recipes()
    assert {t for t, _ in rows} >= {"figures-analytic", "calibrate-gamma", "verify-fig4", "lambda-sweep", "reproduce",
                                    "unified", "crosscheck-calculix", "findings"}
    bad = []
    for target, command in rows:
        words = command.split()[1:]
        run = [cli_subcommand(line) for line in r[target] if cli_subcommand(line) is not None]
        if not any(w[:len(words)] == words for w in run):
            bad.append(f"make {target}: the page says `{command}`, the Makefile runs {run}")
    assert not bad, "\n".join(bad)


def page_text(page: Path) -> str:
    """A page of the manual without the generated findings block (docs/findings.md's, between its markers)."""
    text = page.read_text()
    if FINDINGS_START in text and FINDINGS_END in text:
        text = text[:text.index(FINDINGS_START)] + text[text.index(FINDINGS_END):]
    return text


@pytest.mark.parametrize("path", [MAKEFILE, *PAGES], ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_python_dash_m_coatimpact_module_in_the_makefile_or_the_manual(path):
    found = [line.strip() for line in page_text(path).splitlines() if re.search(r"python3? -m coatimpact\.", line)]
    assert not found, "\n".join(found)


def module_files() -> list[Path]:
    return sorted(p for folder in ("coatimpact", "analytic", "meshing", "calculix", "fem", "calibration",
                                   "verification")
                  for p in (ROOT / folder).rglob("*.py"))


def has_main_block(path: Path) -> bool:
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.If) and "__main__" in ast.unparse(node.test) and "__name__" in ast.unparse(node.test):
            return True
    return False


def test_no_module_but_the_cli_is_an_entry_point():
    entry = {p.relative_to(ROOT).as_posix() for p in module_files() if has_main_block(p)}
    assert entry == {"coatimpact/cli.py"}
    assert (ROOT / "coatimpact" / "__main__.py").exists()
    assert not (ROOT / "analytic" / "cli.py").exists()


def defined(module: str) -> set[str]:
    """The module-level functions of a package module, by its import name (read with ast)."""
    parts = module.split(".")[1:]
    path = ROOT / Path(*parts).with_suffix(".py")
    return {n.name for n in ast.parse(path.read_text()).body if isinstance(n, ast.FunctionDef)}


def test_every_driver_module_has_add_arguments_and_run():
    modules = [d.module for d in DRIVERS.values()] + [f"coatimpact.verification.studies.{s}" for s in STUDIES]
    missing = [m for m in modules if not {"add_arguments", "run"} <= defined(m)]
    assert not missing, missing
    assert set(DRIVERS) | {"predict", "fem-check", "export", "show", STUDY} == set(ORDER)
    assert all(entry(name).about for name in STUDIES)


def test_make_reproduce_runs_its_jobs_through_the_cli(tmp_path):
    from coatimpact.verification.reproduce import jobs_for
    for preset in ("coarse", "quick", "default"):
        for job in jobs_for(preset, tmp_path, 1):
            cmd = job.command()
            assert cmd[1:3] == ["-m", "coatimpact"] and cmd[3] in ORDER, cmd
            assert cmd[3] != STUDY or cmd[4] in STUDIES, cmd
            assert job.command_text().startswith(f"coatimpact {cmd[3]} "), job.command_text()

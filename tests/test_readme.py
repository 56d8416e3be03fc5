"""The manual (README.md and the pages of docs/) is tested: every example in it runs, and its links resolve.

The pages are read in manual order: README.md first, then docs/*.md by name (PAGES); the examples of all pages
form one sequence in that order.
- every `$ coatimpact ...` line of a ```console block runs (the installed console script, in a scratch folder,
  in manual order, so `show` reads what `fem-check --out` stored) and exits 0;
- a ```toml block whose first line is `# <name>` is the case file of that name, written first (before any
  command, whichever page holds it), and must load;
- every ```python block runs;
- every subcommand's `--help` works and shows an example;
- the README links every page of docs/, the index docs/README.md links every other page, and every relative link
  of every page resolves to a file (or folder) of the repository (anchors are not checked).
Each command's output is then checked for one thing it must contain (not for the numbers, which other tests own).
"""
import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from coatimpact.cli import ORDER
from coatimpact.verification.registry import STUDIES

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: The pages of the manual, in manual order: the README, then docs/ by name.
PAGES = (README, *sorted((ROOT / "docs").glob("*.md")))
SCRIPT = Path(sys.executable).with_name("coatimpact")
#: Every subcommand of `coatimpact` (coatimpact.cli.ORDER), and every study of `coatimpact study`.
SUBCOMMANDS = ORDER
STUDY_COMMANDS = tuple(f"study {name}" for name in STUDIES)


def blocks(kind: str) -> list[str]:
    """The ```kind blocks of every page, in manual order."""
    return [b for page in PAGES for b in re.findall(rf"^```{kind}\n(.*?)^```", page.read_text(), flags=re.S | re.M)]


def console_commands() -> list[list[str]]:
    cmds = []
    for block in blocks("console"):
        text = block.replace("\\\n", " ")
        cmds += [shlex.split(line[2:]) for line in text.splitlines() if line.startswith("$ ")]
    return cmds


def run(argv, cwd):
    assert argv[0] == "coatimpact", argv
    p = subprocess.run([str(SCRIPT), *argv[1:]], cwd=cwd, capture_output=True, text=True, timeout=900,
                       env={"OMP_NUM_THREADS": "1", "PATH": str(SCRIPT.parent) + ":/usr/bin:/bin"})
    assert p.returncode == 0, f"{shlex.join(argv)} -> {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p


def test_readme_has_the_examples_the_manual_promises():
    cmds = console_commands()
    assert {c[1] for c in cmds if len(c) > 1} >= {"predict", "fem-check", "show", "export", "--version"}
    assert any("--json" in c for c in cmds) and any("--case" in c for c in cmds) and any("--preset" in c for c in cmds)
    assert blocks("python") and blocks("toml")


def write_named_blocks(folder: Path) -> None:
    """Every ```toml and ```csv block whose first line is `# <name>` as the file <name> in `folder`."""
    for kind in ("toml", "csv"):
        for block in blocks(kind):
            name = block.splitlines()[0].lstrip("# ").strip()
            (folder / name).write_text(block)


@pytest.mark.fem
def test_every_readme_example_runs(tmp_path):
    write_named_blocks(tmp_path)
    checked = [argv for page in OUTPUT_PAGES for argv, _ in shown_examples(page)]    # run and compared there
    for argv in console_commands():
        if argv in checked:
            continue
        p = run(argv, tmp_path)
        if "--json" in argv:
            json.loads(p.stdout)
        if argv[1] == "predict":
            assert "regime:" in p.stdout or '"regime"' in p.stdout
        if argv[1] == "fem-check":
            assert "observed" in p.stdout or "order" in p.stdout
            out = tmp_path / argv[argv.index("--out") + 1]
            assert len(list(out.glob("case_*.h5"))) == 3
            if "--fields" in argv:
                assert len(list((out / "fields").iterdir())) == 3
        if argv[1] == "show":
            assert p.stdout.count("made by:") == 3
        if argv[1] == "export":
            assert (tmp_path / argv[argv.index("--out") + 1]).stat().st_size > 0
    for block in blocks("python"):
        p = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        e, d_m = (float(x) for x in p.stdout.split())
        assert 0 < e < 1 and 0 < d_m < 1e-4


#: The pages whose console examples show the commands' output (no FEM run in them): every shown line must be a
#: line the command prints now (same_printed_line), in order.
OUTPUT_PAGES = ("identify-a-film.md", "experiment-design.md")
#: A number as printed (sign, digits, decimals, exponent).
NUMBER = re.compile(r"[-+]?\d+(?:\.(\d+))?(?:[eE]([-+]?\d+))?")


def same_printed_line(shown: str, printed: str) -> bool:
    """The same words, and every number the same to one unit of the last digit the page shows: a value that moved
    by round-off (another CPU, another BLAS) may round the other way, a changed result moves more. A number of one
    significant digit (a count, a label, an input such as 0.2 m/s) must be the same."""
    if NUMBER.sub("#", shown).split() != NUMBER.sub("#", printed).split():
        return False
    for a, b in zip(NUMBER.finditer(shown), NUMBER.finditer(printed)):
        digits = re.sub(r"[eE].*|[-+.]", "", a.group(0)).lstrip("0")
        unit = 10.0 ** (int(a.group(2) or 0) - len(a.group(1) or "")) if len(digits) > 1 else 0.0
        if abs(float(a.group(0)) - float(b.group(0))) > 1.001 * unit + 1e-12 * abs(float(a.group(0))):
            return False
    return True


def shown_examples(page: str) -> list[tuple[list[str], list[str]]]:
    """(argv, the output lines shown under it) of every command of the page's ```console blocks."""
    out = []
    for block in re.findall(r"^```console\n(.*?)^```", (ROOT / "docs" / page).read_text(), flags=re.S | re.M):
        for chunk in re.split(r"^(?=\$ )", block.replace("\\\n", " "), flags=re.M):
            if chunk.startswith("$ "):
                first, *rest = chunk.splitlines()
                out.append((shlex.split(first[2:]), [line for line in rest if line.strip()]))
    return out


@pytest.mark.parametrize("page", OUTPUT_PAGES)
def test_the_output_a_page_shows_is_what_its_commands_print(page, tmp_path):
    # Against the commands themselves, run now: the page's numbers are theirs, not typed
    write_named_blocks(tmp_path)
    examples = shown_examples(page)
    assert examples and any(shown for _, shown in examples), page
    for argv, shown in examples:
        printed = run(argv, tmp_path).stdout.splitlines()
        it = iter(printed)
        missing = [line for line in shown if not any(same_printed_line(line, p) for p in it)]
        assert not missing, f"{shlex.join(argv)}: shown but not printed (to its last digit, in order): {missing}\n" \
            "printed:\n" + \
            "\n".join(printed)


def test_the_worked_example_identifies_the_true_film(tmp_path):
    # Against the FEM's true film of the example's drop tests (its measurement file says it): inside the intervals
    write_named_blocks(tmp_path)
    (csv,) = [b for b in blocks("csv") if "true film" in b]
    line = csv.split("true film:")[1].splitlines()[0]
    truth = {k: float(v) for k, v in re.findall(r"(film_\w+) = (\S+)", line)}
    (argv,) = [a for a, _ in shown_examples("identify-a-film.md") if a[1] == "identify"]
    intervals = json.loads(run(argv + ["--json"], tmp_path).stdout)["identification"]["intervals"]
    assert set(truth) == {"film_thickness", "film_youngs_modulus"}
    for name, value in truth.items():
        lo, hi = intervals[name]
        assert lo <= value <= hi, (name, value, lo, hi)


def test_case_file_of_the_readme_loads_and_overrides_its_preset(tmp_path):
    import coatimpact
    (block,) = [b for b in blocks("toml") if b.startswith("# my_plate.toml")]
    f = tmp_path / "case.toml"
    f.write_text(block)
    case = coatimpact.load_case(f)
    base = coatimpact.preset("table-a2:0.6")
    assert case.film_youngs_modulus == 2.0e9 and case.impact_velocity == 40.0
    assert case.with_(film_youngs_modulus=base.film_youngs_modulus, impact_velocity=base.impact_velocity) == base


@pytest.mark.parametrize("command", SUBCOMMANDS + STUDY_COMMANDS)
def test_every_subcommand_help_works_and_has_an_example(command):
    p = subprocess.run([str(SCRIPT), *command.split(), "--help"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "example:" in p.stdout and f"coatimpact {command}" in p.stdout.split("example:")[1]


def test_study_help_lists_every_study():
    p = subprocess.run([str(SCRIPT), "study", "--help"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    listed = p.stdout.split("positional arguments:")[1].split("options:")[0]
    assert all(re.search(rf"^    {name}\b", listed, flags=re.M) for name in STUDIES), listed


def test_bad_preset_exits_2_with_the_valid_names():
    p = subprocess.run([str(SCRIPT), "predict", "--preset", "table-a2:0.61"], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2 and p.stdout == ""
    assert len(p.stderr.splitlines()) == 1 and "table-a2:0.60" in p.stderr and "fig11" in p.stderr


def test_version_is_the_installed_one():
    from importlib.metadata import version
    p = subprocess.run([str(SCRIPT), "--version"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and p.stdout.strip() == f"coatimpact {version('coatimpact')}"


def repository_paths() -> set[str]:
    """The files of the repository (tracked, or new and not ignored) and their folders, relative to ROOT; without
    git, every file below ROOT."""
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "--cached", "--others", "--exclude-standard"],
                             capture_output=True, text=True, check=True).stdout.split("\n")
        files = [f for f in out if f and (ROOT / f).exists()]
    except (OSError, subprocess.CalledProcessError):
        files = [p.relative_to(ROOT).as_posix() for p in ROOT.rglob("*") if p.is_file()]
    return set(files) | {parent.as_posix() for f in files for parent in Path(f).parents if parent != Path(".")}


def links(page: Path) -> list[str]:
    """The targets of the markdown links and images of a page, outside code blocks and code spans."""
    text = re.sub(r"^```.*?^```", "", page.read_text(), flags=re.S | re.M)
    text = re.sub(r"`[^`\n]*`", "", text)
    return re.findall(r"\[[^\]\n]*\]\(([^)\s]+)\)", text)


def local_target(page: Path, target: str) -> str | None:
    """A relative link's file, relative to ROOT (its anchor dropped); None for an external link or a bare anchor."""
    if re.match(r"^[a-z][a-z0-9+.-]*:", target, flags=re.I) or target.startswith("#"):
        return None
    path = (page.parent / target.split("#", 1)[0]).resolve()
    return path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else f"(outside) {path}"


def test_every_link_of_the_manual_resolves_to_a_file_of_the_repository():
    known, bad = repository_paths(), []
    for page in PAGES:
        for target in links(page):
            rel = local_target(page, target)
            if rel is not None and rel not in known:
                bad.append(f"{page.relative_to(ROOT)}: ({target}) -> {rel}")
    assert not bad, "\n".join(bad)


def test_the_readme_and_the_index_link_every_page_of_the_manual():
    pages = {p.relative_to(ROOT).as_posix() for p in PAGES if p != README}
    assert {"docs/README.md", "docs/ERRATA.md", "docs/findings.md", "docs/jobs.md"} <= pages
    linked = {local_target(README, t) for t in links(README)}
    assert pages <= linked, f"README.md does not link {sorted(pages - linked)}"
    index = ROOT / "docs" / "README.md"
    linked = {local_target(index, t) for t in links(index)}
    assert pages - {"docs/README.md"} <= linked, f"docs/README.md does not link {sorted(pages - linked)}"


def test_the_readme_gives_the_test_command_ci_runs_and_the_reproduce_command():
    # .ci/run runs `make test`, the README's test command; the README's first code block names both commands
    first = re.search(r"^```\w*\n(.*?)^```", README.read_text(), flags=re.S | re.M).group(1)
    commands = [line.split("#")[0].strip() for line in first.splitlines()]
    assert "make test" in commands and "make reproduce" in commands
    assert re.search(r"^make test\b", (ROOT / ".ci" / "run").read_text(), flags=re.M)


def test_every_file_the_layout_page_names_exists():
    # docs/layout.md's table: each row's folder exists, and every file the row names (`name.py`, `data.json`) is in
    # that folder (or below it); the package column names packages of pyproject.toml
    import tomllib
    packages = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    rows = [[cell.strip() for cell in line.strip().strip("|").split("|")]
            for line in (ROOT / "docs" / "layout.md").read_text().splitlines() if line.startswith("| `")]
    assert len(rows) >= 8
    bad = []
    for folder_cell, package_cell, contents in rows:
        folders = [ROOT / f for f in re.findall(r"`([^`]+)`", folder_cell)]
        bad += [f"no {f.relative_to(ROOT)}" for f in folders if not f.exists()]
        bad += [f"no package {p}" for p in re.findall(r"`([^`]+)`", package_cell) if p not in packages]
        for name in re.findall(r"`([\w./-]+\.(?:py|json|md))`", contents):
            if not any((f / name).exists() or any(f.rglob(name)) for f in folders if f.is_dir()):
                bad.append(f"{folder_cell}: no {name}")
    assert not bad, "\n".join(bad)

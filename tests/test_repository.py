"""The repository stands alone: its files speak of the project and the paper only.

A clone has nothing beside it (no sibling folder with a copy of the paper) and no issue tracker: no file of the
package, its tests, docs (every page of the manual, docs/*.md), README or Makefile may point outside the repository
or cite tracker numbers. The paper's
slips the code follows are in docs/ERRATA.md.
"""
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = ("analytic", "fem", "meshing", "calibration", "verification", "coatimpact", "bench", "tests", "docs")
FILES = ("README.md", "Makefile", "docs/*.md")
#: Built from pieces, so that this file does not match itself.
OUTSIDE = "../" + "shar" + "ed"
TRACKER = re.compile(r"\b" + "issue" + r"s? ?#?\d+\b|\b" + "issue" + r"-\d+", re.IGNORECASE)


def repository_files() -> list[Path]:
    """The files git tracks (and new files it does not ignore) in FOLDERS and FILES; without git, every file there
    but caches."""
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "--cached", "--others", "--exclude-standard",
                              "--", *FOLDERS, *FILES], capture_output=True, text=True, check=True).stdout
        paths = [ROOT / line for line in out.splitlines() if line]
    except (OSError, subprocess.CalledProcessError):
        paths = [p for f in FOLDERS for p in (ROOT / f).rglob("*")] + [p for f in FILES for p in ROOT.glob(f)]
    return sorted(p for p in paths if p.is_file() and "__pycache__" not in p.parts)


def test_the_repository_lists_its_own_files():
    files = repository_files()
    names = {p.relative_to(ROOT).as_posix() for p in files}
    assert {"README.md", "Makefile", "docs/ERRATA.md", "tests/test_repository.py"} <= names
    assert {p.relative_to(ROOT).as_posix() for p in (ROOT / "docs").glob("*.md")} <= names


def test_no_file_points_outside_the_repository_or_to_tracker_numbers():
    bad = []
    for path in repository_files():
        text = path.read_text(errors="ignore")
        for n, line in enumerate(text.splitlines(), 1):
            if OUTSIDE in line or TRACKER.search(line):
                bad.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()[:100]}")
    assert not bad, "\n".join(bad[:20])


def test_the_tracker_pattern_catches_what_it_should():
    for text in ("see iss" + "ue 8", "Iss" + "ue 12, item 3", "the iss" + "ue-9 studies", "Iss" + "ues 3 and 4",
                 "iss" + "ue #10"):
        assert TRACKER.search(text), text
    for text in ("validity.issue(findings)", "tiss" + "ue 3", "no issues here"):
        assert not TRACKER.search(text), text


def test_the_errata_are_the_projects_and_the_readme_points_to_them():
    errata = (ROOT / "docs" / "ERRATA.md").read_text()
    assert "Int. J. Solids Struct" in errata and "112250" in errata
    assert "HALF thicknesses" in errata and "| Eq. (1) |" in errata
    assert "docs/ERRATA.md" in (ROOT / "README.md").read_text()

"""The findings page (docs/findings.md) is generated from the jobs' findings files, never typed; so is the jobs page's
timings block (docs/jobs.md), and `make findings` (also `make readme-findings`) writes both."""
import json
import re
from pathlib import Path

import pytest

from coatimpact.runs.report import Report
from coatimpact.runs.summary import write_findings
from coatimpact.verification.findings import END, PAGE, START, render, replace_section

ROOT = Path(__file__).resolve().parents[1]
FINDINGS_PAGE = ROOT / PAGE


def page_section() -> str:
    text = FINDINGS_PAGE.read_text()
    assert START in text and END in text, f"{PAGE} lost its generated findings markers"
    return text[text.index(START):text.index(END) + len(END)]


def test_the_generated_blocks_live_in_the_pages_the_generators_write():
    # the findings section is in docs/findings.md (the renderer's default page), the timings block in docs/jobs.md;
    # the README holds neither, and the Makefile's findings target (also named readme-findings) writes both pages
    import importlib.util
    spec = importlib.util.spec_from_file_location("bench_jobs", ROOT / "bench" / "bench_jobs.py")
    bench_jobs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench_jobs)
    assert PAGE == "docs/findings.md"
    jobs = (ROOT / "docs" / "jobs.md").read_text()
    assert jobs.count(bench_jobs.BEGIN) == 1 and jobs.count(bench_jobs.END) == 1
    readme = (ROOT / "README.md").read_text()
    assert START not in readme and bench_jobs.BEGIN not in readme
    assert "docs/findings.md" in readme
    makefile = (ROOT / "Makefile").read_text()
    assert "\nfindings readme-findings: $(STAMP)\n" in makefile
    assert "$(CLI) findings --results results --page docs/findings.md" in makefile
    assert "bench/bench_jobs.py --page docs/jobs.md" in makefile


def test_the_renderer_rewrites_a_copy_of_the_page_and_nothing_else(tmp_path):
    # the command line on a copy of docs/findings.md: only the section between the markers changes
    from coatimpact.verification.findings import main
    copy = tmp_path / "findings.md"
    copy.write_text(FINDINGS_PAGE.read_text())
    (tmp_path / "results" / "analytic").mkdir(parents=True)
    write_findings(tmp_path / "results" / "analytic", "Analytic (fake)", "make figures-analytic",
                   ["z = 3.00 -> **holds**"])
    assert main(["--results", str(tmp_path / "results"), "--page", str(copy)]) == 0
    old, new = FINDINGS_PAGE.read_text(), copy.read_text()
    assert new.startswith(old[:old.index(START)]) and new.endswith(old[old.index(END):])
    assert "- z = 3.00 -> **holds**" in new and "z = 3.00" not in old


def test_render_and_replace_round_trip(tmp_path):
    (tmp_path / "analytic").mkdir()
    write_findings(tmp_path / "analytic", "Analytic", "make figures-analytic", ["x = 1.00 -> **holds**"])
    section = render(tmp_path)
    assert "x = 1.00 -> **holds**" in section and "`make verify-fig4`: not run yet" in section
    text = replace_section(f"intro\n{START}\nold typed text\n{END}\nrest\n", section)
    assert "old typed text" not in text and text.startswith("intro\n") and text.endswith("rest\n")
    with pytest.raises(ValueError, match="markers"):
        replace_section("no markers here", section)


#: A number as printed in a statement: sign, digits, decimals, exponent.
NUMBER = re.compile(r"[-+]?\d+(?:\.(\d+))?(?:[eE]([-+]?\d+))?")


def last_digit_unit(token: str) -> float:
    """One unit of the last printed digit of a number token: 1e-4 for '1.3104', 1e-16 for '6.2e-15'."""
    m = NUMBER.fullmatch(token)
    decimals = len(m.group(1) or "")
    return 10.0 ** (int(m.group(2) or 0) - decimals)


def same_at_printed_precision(printed: str, fresh: str) -> bool:
    """The two statements have the same words and each pair of numbers differs by at most one unit of the last
    printed digit (a value on a rounding boundary may print either way; round-off changes no more)."""
    if NUMBER.sub("#", printed) != NUMBER.sub("#", fresh):
        return False
    pairs = zip((m.group(0) for m in NUMBER.finditer(printed)), (m.group(0) for m in NUMBER.finditer(fresh)))
    return all(abs(float(a) - float(b)) <= 1.000001 * last_digit_unit(a) for a, b in pairs)


def test_printed_precision_comparison():
    assert same_at_printed_precision("F_m = 1.3104 -> **holds**", "F_m = 1.3105 -> **holds**")
    assert not same_at_printed_precision("F_m = 1.3104 -> **holds**", "F_m = 1.3106 -> **holds**")
    assert not same_at_printed_precision("F_m = 1.3104 -> **holds**", "F_m = 1.3104 -> **FAILS**")
    assert same_at_printed_precision("max 6.2e-15", "max 6.3e-15")
    assert not same_at_printed_precision("max 6.2e-15", "max 5.3e-15")
    assert same_at_printed_precision("at lambda = 0.3, 20 points", "at lambda = 0.3, 20 points")


def test_page_analytic_findings_match_a_fresh_computation():
    # recompute every analytic claim now; each statement must stand on the findings page as computed, to the precision
    # it prints (round-off-level figures are printed as bounds, verification.claims.below)
    from coatimpact.verification.claims import claims
    from coatimpact.verification.figures_analytic import analytic_findings
    printed = [line[2:] for line in page_section().splitlines() if line.startswith("- ")]
    fresh = analytic_findings(claims())
    missing = [s for s in fresh if not any(same_at_printed_precision(p, s) for p in printed)]
    assert not missing, f"{PAGE} findings are stale (run `make findings`): " + "; ".join(missing[:3])


#: A rendered line: a statement, a header naming the command that made the file (a make target, a `coatimpact`
#: subcommand, or the `python -m coatimpact...` of a file written before the studies were subcommands), or a note on
#: a missing / non-default source naming its make target or subcommand.
GENERATED = re.compile(r"^(- |\*\*.+\*\* \(`(make |coatimpact |python -m coatimpact\.)|\*`(make |coatimpact ))")


def assert_generated(section: str) -> None:
    body = section.split("\n")[1:-1]
    for line in filter(None, (x.strip() for x in body)):
        assert GENERATED.match(line), line


def test_page_findings_section_has_no_hand_typed_lines():
    # every non-empty line inside the markers is a rendered header, a rendered statement or a 'not run' note
    assert_generated(page_section())


def test_every_study_is_a_findings_source_at_its_default_folder():
    # Against verification.registry.STUDIES and common.out_folder (where `make reproduce` writes a study's default
    # run): every study is a source of the findings block, read from results/<name>, after the three existing jobs;
    # then the unified report (make unified) and the Abaqus-equivalent film model's Fig. 4 and lambda sweep, read
    # from the folders verify-fig4 and the sweep name (verification.folders: results/<job>-<kinematics>-<gap>)
    from coatimpact.verification.findings import SOURCES
    from coatimpact.verification.folders import fig4_out, model_suffix
    from coatimpact.verification.registry import STUDIES
    from coatimpact.verification.studies.common import out_folder
    folders = [f for f, _ in SOURCES]
    assert folders[:3] == ["analytic", "calibration", fig4_out(False).name]
    assert folders[3:3 + len(STUDIES)] == list(STUDIES)
    suffix = model_suffix("abaqus-nlgeom", "sphere")
    assert folders[3 + len(STUDIES):] == ["unified", fig4_out(False, "abaqus-nlgeom", "sphere").name,
                                          f"lambda_sweep{suffix}"]
    for name in STUDIES:
        assert out_folder(name, "default", "results") == Path("results") / name


def make_fig4_folder(quick: bool, kinematics: str, gap: str, side_by_side: bool = False) -> Path:
    """The folder `make verify-fig4` writes with these variables: its recipe as make expands it (make -n), parsed
    by the coatimpact CLI; verify-fig4 names the folder when the recipe gives no --out (fig4.output_folder)."""
    import shlex
    import subprocess
    from coatimpact.cli import build_parser, words_of
    from coatimpact.verification.fig4 import output_folder
    # (PYTHON given: make need not probe for an interpreter; the recipe does not use it)
    variables = [f"QUICK={int(quick)}", f"KINEMATICS={kinematics}", f"GAP={gap}", f"SIDE_BY_SIDE={int(side_by_side)}",
                 "PYTHON=python3"]
    out = subprocess.run(["make", "-n", "--no-print-directory", "-C", str(ROOT), "verify-fig4", *variables],
                         capture_output=True, text=True, check=True).stdout
    lines = [line for line in out.splitlines() if "coatimpact verify-fig4" in line]
    assert len(lines) == 1, out
    argv = shlex.split(lines[0].split("coatimpact", 1)[1])
    return output_folder(build_parser(words_of(argv)).parse_args(argv))


@pytest.mark.parametrize("quick", (False, True))
def test_make_verify_fig4_and_the_lambda_sweeps_seeds_name_the_same_folder(quick):
    # For every film model (fem.elasticity.KINEMATICS x fem.contact.GAPS; small/sphere included) and both of
    # verify-fig4's presets: the folder the Makefile's verify-fig4 target writes (its recipe as make expands it) is
    # the lambda sweep's default seed of the same preset and film model; the default film model's is results/fig4
    # (docs/jobs.md, the findings page), every other names its model (small/sphere too), and SIDE_BY_SIDE=1 adds
    # -side-by-side (docs/jobs.md: results/fig4-side-by-side/)
    from coatimpact.fem.contact import GAPS
    from coatimpact.fem.elasticity import KINEMATICS
    from coatimpact.verification.studies.lambda_sweep import default_seeds
    preset = "quick" if quick else "default"
    base = "results/fig4" + ("-quick" if quick else "")
    folders = {}
    for kinematics in KINEMATICS:
        for gap in GAPS:
            folders[kinematics, gap] = make_fig4_folder(quick, kinematics, gap)
            assert folders[kinematics, gap] == default_seeds(preset, kinematics, gap)[0].parent
    assert folders["small", "paraboloid"] == Path(base)
    assert folders["small", "sphere"] == Path(base + "-small-sphere")
    assert folders["abaqus-nlgeom", "sphere"] == Path(base + "-abaqus-nlgeom-sphere")
    assert len(set(folders.values())) == len(folders)
    assert make_fig4_folder(quick, "small", "paraboloid", side_by_side=True) == Path(base + "-side-by-side")


def test_render_shows_study_findings_and_names_every_missing_or_non_default_source(tmp_path):
    # Against fake findings files written into a temporary results folder (never the page's): a default-preset
    # study's statements appear under its header in SOURCES order; every other source has a 'not run yet' line
    # naming its file; a study file from a non-default preset is named and not shown; every line is generated.
    from coatimpact.verification.findings import SOURCES
    from coatimpact.verification.studies.common import Summary
    (tmp_path / "fig6").mkdir()
    write_findings(tmp_path / "fig6", "Fig. 6 (fake test file)", "coatimpact study fig6",
                   ["fake fig6 statement -> **holds**"], preset="default")
    # a coarse run written into the default folder, through the studies' own Summary.write
    out = tmp_path / "fig12"
    out.mkdir()
    summ = Summary("fig12", "Fig. 12 (fake test file)", "coatimpact study fig12", "coarse", out)
    summ.claim("fake fig12 claim", "Fig. 12", "x", "y", "holds")
    assert summ.write(Report("fake")) == 0
    assert json.loads((out / "findings.json").read_text())["preset"] == "coarse"
    section = render(tmp_path)
    assert_generated(section)
    assert "- fake fig6 statement -> **holds**" in section
    assert "**Fig. 6 (fake test file)** (`coatimpact study fig6`, revision" in section
    assert "fake fig12 claim" not in section
    assert f"`{tmp_path / 'fig12' / 'findings.json'}` comes from the coarse preset" in section
    for folder, command in SOURCES:
        if folder not in ("fig6", "fig12"):
            assert f"*`{command}`: not run yet (no `{tmp_path / folder / 'findings.json'}`).*" in section, folder
    # SOURCES order: fig4's note, then fig6's header, then fig8a's note
    at = [section.index(marker) for marker in (f"{tmp_path / 'fig4'}", "**Fig. 6 (fake test file)**",
                                               f"{tmp_path / 'fig8a'}")]
    assert at == sorted(at)


@pytest.mark.fem
@pytest.mark.full
def test_page_fig4_findings_match_a_fresh_default_run(tmp_path):
    # make test-full: rerun verify-fig4 at the default resolution; its statements must stand on the findings page
    from coatimpact.verification.fig4 import main
    assert main(["--out", str(tmp_path)]) == 0
    statements = json.loads((tmp_path / "findings.json").read_text())["statements"]
    section = page_section()
    missing = [s for s in statements if f"- {s}" not in section]
    assert not missing, f"{PAGE} fig4 findings are stale (make verify-fig4 findings): " + "; ".join(missing[:3])


def test_rerendering_one_source_keeps_the_other_blocks(tmp_path):
    # the page's own section re-rendered with no source is itself; re-rendering the analytic source from a fake
    # findings file replaces that block only
    from coatimpact.verification.findings import rerender_sources, source_blocks
    section = page_section()
    assert rerender_sources(section, tmp_path, []) == section
    (tmp_path / "analytic").mkdir()
    write_findings(tmp_path / "analytic", "Analytic (fake)", "make figures-analytic", ["y = 2.00 -> **holds**"])
    new = rerender_sources(section, tmp_path, ["analytic"])
    old_blocks, new_blocks = source_blocks(section), source_blocks(new)
    assert "- y = 2.00 -> **holds**" in new_blocks[0] and new_blocks[1:] == old_blocks[1:]

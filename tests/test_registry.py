"""What a job of `make reproduce` must provide: every entry of verification.registry.REGISTRY is a
verification.protocol.Study, declares consistent presets and expected times, reads only outputs of jobs before it,
writes into the folder verification.folders' rules give it; every study module of verification/studies/ is
registered, and verification.reproduce builds its jobs from the registry alone."""
import ast
from pathlib import Path

import pytest

from coatimpact.meshing.sizing import LADDERS
from coatimpact.runs.summary import SUMMARY_FILE
from coatimpact.verification.folders import fig4_out, job_folder
from coatimpact.verification.protocol import PRESETS, Study, is_study
from coatimpact.verification.registry import REGISTRY, REPRODUCED, STUDIES, entry

ROOT = Path(__file__).resolve().parents[1]
STUDIES_DIR = ROOT / "verification" / "studies"
RESULTS = Path("results")


def test_every_entry_is_a_study_with_a_unique_name_and_a_description():
    assert all(isinstance(e, Study) for e in REGISTRY)
    names = [e.name for e in REGISTRY]
    assert len(set(names)) == len(names), names
    for e in REGISTRY:
        assert e.about.strip() and "\n" not in e.about, e.name
        assert e.subcommand and all(isinstance(w, str) and w for w in e.subcommand), e.name
        assert entry(e.name) is e
    with pytest.raises(KeyError):
        entry("no-such-job")


def test_presets_and_expected_times_are_consistent():
    # the project's presets are meshing.sizing's; a job declares at least one, has an expected time at each, and
    # names no unknown preset; every time is positive
    assert set(PRESETS) == set(LADDERS)
    for e in REGISTRY:
        assert e.presets and set(e.presets) <= set(PRESETS), e.name
        assert set(e.presets) <= set(e.expected) <= set(PRESETS), e.name
        assert all(t > 0 for t in e.expected.values()), e.name
    # the jobs without a coarse run of their own are the FEM-heavy ones the coarse test preset skips
    assert [e.name for e in REGISTRY if "coarse" not in e.presets] == ["calibration", "fig4"]


@pytest.mark.parametrize("preset", PRESETS)
def test_inputs_come_from_earlier_jobs_output_folders(preset):
    # an input '<job>' or '<job>/<path>' names a job earlier in the order, and is that job's folder (or a file in
    # it) at the same preset; each input is given to its command after the option that takes it
    order = [e.name for e in REGISTRY]
    for i, e in enumerate(REGISTRY):
        inputs = e.inputs(preset, RESULTS)
        args = e.arguments(preset, 2, inputs)
        for key, path in inputs.items():
            job, _, rest = key.partition("/")
            assert job in order[:i], (e.name, key)
            folder = entry(job).out(preset, RESULTS)
            assert path == (folder / rest if rest else folder), (e.name, key, path)
            assert str(path) in args, (e.name, key, args)


@pytest.mark.parametrize("preset", PRESETS)
def test_output_folders_follow_the_folder_rules(preset):
    # the studies and unified: results/<name>[-<preset>] (verification.folders.job_folder, what the studies'
    # common.out_folder gives); verify-fig4: fig4_out; calibration and the analytic figures: one folder
    from coatimpact.verification.studies.common import out_folder
    for e in REGISTRY:
        if is_study(e) or e.name == "unified":
            assert e.out(preset, RESULTS) == job_folder(e.name, preset, RESULTS) == out_folder(e.name, preset,
                                                                                               RESULTS)
    assert entry("fig4").out(preset, RESULTS) == fig4_out(preset != "default", root=RESULTS)
    assert entry("calibration").out(preset, RESULTS) == RESULTS / "calibration"
    assert entry("analytic").out(preset, RESULTS) == RESULTS / "analytic"
    # the summary file: summary.json, calibration's summary_quick.json at its quick run (calibration.report)
    for e in REGISTRY:
        quick_calibration = e.name == "calibration" and preset != "default"
        assert e.summary_name(preset) == ("summary_quick.json" if quick_calibration else SUMMARY_FILE)


def test_command_is_subcommand_out_then_arguments():
    for preset in PRESETS:
        for e in REGISTRY:
            cmd = e.command(preset, RESULTS, 3)
            n = len(e.subcommand)
            assert tuple(cmd[:n]) == e.subcommand and cmd[n:n + 2] == ["--out", str(e.out(preset, RESULTS))]
            assert cmd[n + 2:] == e.arguments(preset, 3, e.inputs(preset, RESULTS))
            if is_study(e):
                assert cmd[n + 2:n + 6] == ["--preset", preset, "--workers", "3"], cmd


def study_modules() -> set[str]:
    """The modules of verification/studies/ that are jobs (they define add_arguments and run, read with ast)."""
    out = set()
    for path in STUDIES_DIR.glob("*.py"):
        defined = {n.name for n in ast.parse(path.read_text()).body if isinstance(n, ast.FunctionDef)}
        if {"add_arguments", "run"} <= defined:
            out.add(path.stem)
    return out


def test_every_study_module_is_registered_and_every_study_has_a_module():
    assert study_modules() == set(STUDIES)
    assert STUDIES == tuple(e.name for e in REGISTRY if e.subcommand == ("study", e.name))
    assert set(REPRODUCED) <= set(STUDIES)
    assert all(e.left_out == "" or is_study(e) for e in REGISTRY)       # only a study may run alone only


def test_reproduce_builds_its_jobs_from_the_registry(tmp_path):
    # verification.reproduce.jobs_for: one job per entry that is not left out, in the registry's order, with the
    # entry's command, folder, summary file and expected time; by default the jobs of the preset's entries run
    from coatimpact.verification.reproduce import default_names, jobs_for
    for preset in PRESETS:
        jobs = jobs_for(preset, tmp_path, 2)
        entries = [e for e in REGISTRY if not e.left_out]
        assert [j.name for j in jobs] == [e.name for e in entries]
        for j, e in zip(jobs, entries):
            assert j.command()[3:] == e.command(preset, tmp_path, 2)
            assert j.summary == e.out(preset, tmp_path) / e.summary_name(preset)
            assert j.expected == e.expected.get(preset)
        assert default_names(preset, jobs) == [e.name for e in entries if preset in e.presets]
    text = (ROOT / "verification" / "reproduce.py").read_text()
    assert "if name ==" not in text and "EXPECTED" not in text

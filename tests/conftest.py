"""Shared test data.

The FEM tests import the FEM stack directly: if dolfinx/gmsh fail to import, collection fails and
`make test` (and CI) exit non-zero. Nothing is skipped for a missing stack.
"""
import pytest

#: `coatimpact` options of Table A2's lambda = 0.6 case (Table A1 materials, h2 = 0.3 mm, V0 = 54.398 m/s).
LAMBDA06_OPTIONS = ["--sphere-radius", "0.9e-3", "--sphere-density", "2500", "--film-thickness", "1e-4",
                    "--film-youngs-modulus", "4e9", "--film-poisson-ratio", "0.21", "--film-density", "1200",
                    "--plate-thickness", "6e-4", "--plate-youngs-modulus", "72e9", "--plate-poisson-ratio", "0.21",
                    "--plate-density", "2500", "--impact-velocity", "54.398"]


#: Examples tried by the property tests (tests/test_properties.py), printed at the end of the run.
HYPOTHESIS_COUNTS = {"valid": 0, "invalid": 0}


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    import sys
    # the order of the run (the header that pytest-randomly writes it in is hidden by -q)
    seed = getattr(config.option, "randomly_seed", None)
    if config.pluginmanager.has_plugin("randomly") and seed is not None:
        terminalreporter.write_line(f"test order: random, replay with -p randomly --randomly-seed={seed}")
    elif getattr(config.option, "reverse", False):
        terminalreporter.write_line("test order: reversed")
    else:
        terminalreporter.write_line("test order: as collected")
    store = sys.modules.get("test_store")
    if store is not None and getattr(store, "CORRUPTIONS_TRIED", 0):
        terminalreporter.write_line(f"hypothesis: {store.CORRUPTIONS_TRIED} corrupted case files tried, "
                                    f"{store.CORRUPTIONS_REJECTED} refused, the rest loaded identical")
    if any(HYPOTHESIS_COUNTS.values()):
        terminalreporter.write_line(f"hypothesis: {HYPOTHESIS_COUNTS['valid']} valid cases, "
                                    f"{HYPOTHESIS_COUNTS['invalid']} invalid inputs tried")


@pytest.fixture(scope="module")
def without_the_recommenders_table(tmp_path_factory):
    """The recommender pointed at no table for a module: its findings (a case outside the validation set's region,
    tests/test_recommend.py) are left out of tests about the models' own validity domain."""
    mp = pytest.MonkeyPatch()
    mp.setenv("COATIMPACT_MODEL_ERRORS", str(tmp_path_factory.mktemp("no_table") / "none.json"))
    yield
    mp.undo()

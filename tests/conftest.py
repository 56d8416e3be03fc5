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


def same_value(a, b) -> bool:
    """a == b, arrays bit for bit (dtype and shape too), NaN equal to NaN, dataclasses, dicts and lists item by item."""
    import dataclasses
    import math

    import numpy as np
    if isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape and \
            np.array_equal(a, b, equal_nan=b.dtype.kind in "fc")
    if dataclasses.is_dataclass(b) and not isinstance(b, type):
        return type(a) is type(b) and all(same_value(getattr(a, f.name), getattr(b, f.name))
                                          for f in dataclasses.fields(b))
    if isinstance(b, dict):
        return isinstance(a, dict) and set(a) == set(b) and all(same_value(a[k], b[k]) for k in b)
    if isinstance(b, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b))
    if isinstance(b, float) and math.isnan(b):
        return isinstance(a, float) and math.isnan(a)
    return a == b


def assert_same_run(got, want) -> None:
    """Two runs of coatimpact.fem.results / fem.kernel_run field by field (`same_value`)."""
    import dataclasses
    assert type(got) is type(want)
    for f in dataclasses.fields(want):
        assert same_value(getattr(got, f.name), getattr(want, f.name)), f.name


@pytest.fixture
def record_round_trip(tmp_path):
    """check(run): a run (coatimpact.fem.results: ImpactRun, IndentationResult) goes to its record and back exactly,
    in memory (`from_record(to_record())` equals it) and through the run store (the record written, read back,
    loaded and written again has the same content checksum, datasets and attributes, as the first); returns the run
    loaded from the store."""
    import dataclasses
    import json

    import h5py
    import numpy as np

    from coatimpact.runs.store import content_checksum, read_record, write_record

    def write(run, name):
        record = run.to_record()
        complete = record.pop("complete")
        arrays = {k: v for k, v in record.items() if isinstance(v, np.ndarray)}
        path = write_record(tmp_path / name, arrays, {k: v for k, v in record.items() if k not in arrays}, complete)
        with h5py.File(path, "r") as f:
            return path, content_checksum(f)

    def check(run):
        assert_same_run(type(run).from_record(run.to_record()), run)
        first, digest = write(run, "first.h5")
        stored, why = read_record(first, allow_incomplete=True)
        assert stored is not None, why
        loaded = type(run).from_record(stored)
        assert write(loaded, "second.h5")[1] == digest
        # the arrays, the case and the scalars come back bit for bit, the plain dicts as their JSON (tuples as lists)
        plain = {f.name: getattr(run, f.name) for f in dataclasses.fields(run)
                 if isinstance(getattr(run, f.name), dict) and f.name != "history"}
        assert_same_run(dataclasses.replace(loaded, **plain), run)
        for name, value in plain.items():
            assert same_value(getattr(loaded, name), json.loads(json.dumps(value, default=str))), name
        assert_same_run(type(run).from_record(loaded.to_record()), loaded)
        return loaded
    return check

"""The run store: a truncated, corrupt, edited, foreign or stale case file is never accepted (no FEM needed).

CORRUPTIONS_TRIED counts the corrupted files the property test fed to load_point in this session and
CORRUPTIONS_REJECTED those it refused (every other one loaded identical to the original).
"""
import hashlib
from dataclasses import asdict, dataclass, replace

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from coatimpact.calibration.cases import static_case
from coatimpact.fem.results import IndentationResult
from coatimpact.meshing.coated_plate import MeshSettings
from coatimpact.meshing.discretisation import StaticDiscretisation
from coatimpact.runs import provenance
from coatimpact.runs.store import (CHECKSUM_ATTR, FILE_MAGIC, USERBLOCK_SIZE, content_checksum, read_record,
                                temporary_path, write_record)
from coatimpact.runs.sweep import (SweepPoint, case_file, check_point, load_partial, load_point, partial_file,
                                write_point)
from conftest import assert_same_run

CORRUPTIONS_TRIED = 0
CORRUPTIONS_REJECTED = 0


@dataclass(frozen=True)
class FakeSettings:
    contact_size: float = 2e-5
    load_steps: int = 3

    def as_dict(self):
        return asdict(self)


#: The fake runs' mesh, given (a FakeSettings has nothing to resolve one from).
GRID = StaticDiscretisation(MeshSettings(contact_size=2e-5, contact_radius=1e-4, far_size=1e-4), 6e-3)
POINT = SweepPoint(static_case(18, 4), FakeSettings(), "E2/E1=18 R/2h1=4", GRID)
DEPTH = np.array([1e-6, 2e-6, 4e-6])
#: What solve_point returns for a static run (an IndentationResult), with made-up numbers.
RESULT = IndentationResult(POINT.case, POINT.settings.as_dict(), GRID.as_dict(), DEPTH, 3.0 * DEPTH ** 1.5,
                           3.0 * DEPTH ** 1.5, np.sqrt(2 * 4e-4 * DEPTH), np.array([0.97, 0.98, 0.99]),
                           np.array([3, 4, 4]), {"cells": 1234, "min_edge": 1e-6, "worst_aspect": 1.7},
                           {"total": 1.25}, 6252)
#: Its datasets.
ARRAYS = {k: v for k, v in RESULT.to_record().items() if isinstance(v, np.ndarray)}


def assert_identical(got: dict, want: dict) -> None:
    assert sorted(got) == sorted(want)
    for k, v in want.items():
        if isinstance(v, np.ndarray):
            assert got[k].dtype == v.dtype and got[k].shape == v.shape and np.array_equal(got[k], v), k
        else:
            assert type(got[k]) is type(v) and got[k] == v, k


def resign(path) -> None:
    """Recompute the file checksum in the user block, as write_record does (to test the layers behind it)."""
    raw = bytearray(path.read_bytes())
    digest = hashlib.sha256(raw[USERBLOCK_SIZE:]).hexdigest().encode()
    raw[:USERBLOCK_SIZE] = (FILE_MAGIC + digest + b"\n").ljust(USERBLOCK_SIZE, b"\0")
    path.write_bytes(bytes(raw))


@pytest.fixture(scope="module")
def original(tmp_path_factory):
    """(file bytes, loaded result, scratch folder) of one valid case file."""
    folder = tmp_path_factory.mktemp("store")
    path = case_file(folder, POINT)
    write_point(path, POINT, RESULT)
    loaded = load_point(path, POINT)
    # independent expectation: what went in comes out, with the inputs and the provenance
    for k, v in ARRAYS.items():
        assert loaded[k].dtype == v.dtype and np.array_equal(loaded[k], v)
    assert loaded["mesh"] == RESULT.mesh_info and loaded["gamma_final"] == 0.99 and loaded["dofs"] == 6252
    assert loaded["key"] == POINT.key() and loaded["label"] == POINT.label and loaded["kind"] == "StaticSettings"
    assert loaded["case"] == POINT.case.as_dict() and loaded["settings"] == POINT.settings.as_dict()
    assert loaded["code_source_hash"] == provenance.source_hash() and loaded["code_revision"]
    assert bool(loaded["complete"]) is True and CHECKSUM_ATTR not in loaded
    assert not temporary_path(path).exists()
    # the record is the run's (IndentationResult.to_record), stamped with the point's key and label and provenance
    back = IndentationResult.from_record(loaded)
    assert (back.key, back.label, back.provenance["code_revision"]) == (POINT.key(), POINT.label, loaded["code_revision"])
    assert_same_run(replace(back, key="", label="", provenance={}), RESULT)
    return path.read_bytes(), loaded, folder


@settings(max_examples=600, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_a_corrupted_case_file_is_refused_or_loads_identical(original, data):
    global CORRUPTIONS_TRIED, CORRUPTIONS_REJECTED
    raw, want, folder = original
    damaged = bytearray(raw)
    kind = data.draw(st.sampled_from(["truncate", "flip", "zero block"]), label="kind")
    if kind == "truncate":
        damaged = damaged[:data.draw(st.integers(0, len(raw) - 1), label="length")]
    elif kind == "flip":
        for _ in range(data.draw(st.integers(1, 8), label="flips")):
            damaged[data.draw(st.integers(0, len(raw) - 1), label="offset")] ^= data.draw(st.integers(1, 255))
    else:   # a block that never reached the disk
        start = data.draw(st.integers(0, len(raw) - 1), label="offset")
        end = min(len(raw), start + data.draw(st.integers(1, 4096), label="size"))
        damaged[start:end] = bytes(end - start)
    path = folder / "damaged.h5"
    path.write_bytes(bytes(damaged))
    got = load_point(path, POINT)
    CORRUPTIONS_TRIED += 1
    if got is None:
        CORRUPTIONS_REJECTED += 1
    else:
        assert_identical(got, want)


def test_a_flip_in_the_unused_padding_is_harmless(original, tmp_path):
    raw, want, _ = original
    damaged = bytearray(raw)
    damaged[USERBLOCK_SIZE - 1] ^= 0xFF          # after the checksum line of the user block
    path = tmp_path / "padding.h5"
    path.write_bytes(bytes(damaged))
    assert_identical(load_point(path, POINT), want)


def test_a_flipped_data_byte_that_hdf5_reads_silently_is_refused(original, tmp_path):
    raw, want, _ = original
    path = tmp_path / "flipped.h5"
    path.write_bytes(raw)
    with h5py.File(path, "r") as f:
        offset = f["gamma"].id.get_offset()       # raw data of a contiguous dataset
    damaged = bytearray(raw)
    damaged[offset + 7] ^= 0x01                   # the first value's sign/exponent byte
    path.write_bytes(bytes(damaged))
    with h5py.File(path, "r") as f:               # HDF5 itself notices nothing
        assert f["gamma"][0] != want["gamma"][0]
    assert check_point(path, POINT) == (None, "file checksum mismatch (truncated or corrupt file)")
    resign(path)                                  # even with a matching file checksum, the content one fails
    assert check_point(path, POINT) == (None, "content checksum mismatch (corrupt or modified file)")


def test_files_of_other_inputs_or_other_solver_code_are_not_accepted(original, tmp_path, monkeypatch):
    raw, want, _ = original
    path = tmp_path / "case.h5"
    path.write_bytes(raw)
    other = SweepPoint(static_case(30, 4), FakeSettings(), POINT.label, GRID)
    assert other.key() != POINT.key()
    res, why = check_point(path, other)
    assert res is None and why.startswith("key differs")
    assert_identical(load_point(path), want)      # without a point: no inputs to compare with
    # a consistent file (both checksums right) whose provenance names other solver code
    with h5py.File(path, "r+") as f:
        f.attrs["code_source_hash"] = "f" * 64
        f.attrs[CHECKSUM_ATTR] = content_checksum(f)
    resign(path)
    res, why = check_point(path, POINT)
    assert res is None and why.startswith("code_source_hash differs")
    assert load_point(path)["code_source_hash"] == "f" * 64    # the file itself is sound
    # edited solver code: the key, hence the file name, changes, and the old file is refused
    path.write_bytes(raw)
    monkeypatch.setattr(provenance, "source_hash", lambda: "e" * 64)
    assert case_file(tmp_path, POINT).name != path.name
    res, why = check_point(path, POINT)
    assert res is None and why.startswith("key differs")


def test_a_partial_history_is_kept_apart_and_never_loaded_as_a_result(tmp_path):
    path = partial_file(tmp_path, POINT)
    write_point(path, POINT, replace(RESULT, complete=False))      # as a diverged impact leaves its history
    assert path.name == f"case_{POINT.key()}.partial.h5" and not case_file(tmp_path, POINT).exists()
    assert check_point(path, POINT) == (None, "incomplete record (complete = False)")
    kept = load_partial(tmp_path, POINT)
    assert bool(kept["complete"]) is False and np.array_equal(kept["gamma"], RESULT.gamma)
    assert load_partial(tmp_path, SweepPoint(static_case(30, 4), FakeSettings(), discretisation=GRID)) is None


def test_incomplete_and_unsigned_records_are_refused(tmp_path):
    partial = write_record(tmp_path / "case_x.partial.h5", ARRAYS, {"key": "x"}, complete=False)
    assert read_record(partial) == (None, "incomplete record (complete = False)")
    plain = tmp_path / "plain.h5"                 # an HDF5 file not written by write_record
    with h5py.File(plain, "w") as f:
        f["gamma"] = [1.0]
        f.attrs["complete"] = True
    assert read_record(plain)[0] is None and read_record(plain)[1].startswith("no file checksum")
    assert read_record(tmp_path / "missing.h5") == (None, "no file")


def test_content_checksum_covers_names_dtypes_values_and_attributes(tmp_path):
    def checksum(arrays, attrs):
        path = write_record(tmp_path / "r.h5", arrays, attrs)
        with h5py.File(path, "r") as f:
            assert f.attrs[CHECKSUM_ATTR] == content_checksum(f)
            return content_checksum(f)

    a = {"x": np.arange(3.0), "n": np.array([1, 2], dtype=np.int64)}
    base = checksum(a, {"label": "a", "mesh": {"cells": 3}})
    assert checksum(dict(reversed(a.items())), {"mesh": {"cells": 3}, "label": "a"}) == base   # order: irrelevant
    assert checksum({**a, "n": a["n"].astype(np.int32)}, {"label": "a", "mesh": {"cells": 3}}) != base
    assert checksum({"y": a["x"], "n": a["n"]}, {"label": "a", "mesh": {"cells": 3}}) != base
    assert checksum({**a, "x": np.array([0.0, 1.0, 2.0 + 1e-15])}, {"label": "a", "mesh": {"cells": 3}}) != base
    assert checksum(a, {"label": "b", "mesh": {"cells": 3}}) != base
    assert checksum(a, {"label": "a", "mesh": {"cells": 4}}) != base


def test_a_failed_write_leaves_no_file(tmp_path):
    path = tmp_path / "case_y.h5"

    class Unstorable:
        def __array__(self, dtype=None, copy=None):
            raise RuntimeError("cannot convert")

    with pytest.raises(RuntimeError, match="cannot convert"):
        write_record(path, {"ok": np.ones(2), "bad": Unstorable()}, {})
    assert list(tmp_path.iterdir()) == []


def test_the_run_key_covers_the_code_the_solver_runs(tmp_path):
    # A copy of the repository's sources. An added function in the reduced models, the sizing rule, the deck writer,
    # the plate kernel or any verification module keeps the solver hash (stored runs stay valid: the sizes those
    # choose enter the key as numbers, SweepPoint.key); the same edit to the impact's solver, its contact, the
    # condensed Newton or the mesh generator changes it. The plate kernel's runs have a key of their own.
    import shutil
    repo = tmp_path / "repo"
    for folder in ("analytic", "meshing", "calculix", "fem", "calibration", "verification", "coatimpact"):
        shutil.copytree(provenance.REPO / folder, repo / folder, ignore=shutil.ignore_patterns("__pycache__"))
    files = provenance.solver_sources(repo)
    assert {"fem/dynamic.py", "fem/static.py", "fem/contact.py", "analytic/case.py", "meshing/coated_plate.py",
            "meshing/discretisation.py"} <= set(files)
    assert not any(f.startswith(("verification/", "calibration/", "coatimpact/")) for f in files)
    assert not {"meshing/sizing.py", "analytic/model.py", "fem/plate_kernel.py"} & set(files)

    def hashes():
        return (provenance.source_hash.__wrapped__(repo),
                provenance.source_hash.__wrapped__(repo, provenance.PLATE_KERNEL_ROOTS))

    def edited(rel):
        (repo / rel).write_text((repo / rel).read_text() + "\n\ndef an_added_function():\n    return 1\n")
        return hashes()

    base = hashes()
    untouched = ("analytic/unified.py", "analytic/unified_plate.py", "analytic/plate_response.py",
                 "analytic/recommend.py", "analytic/identify.py", "analytic/model.py", "analytic/fits.py",
                 "meshing/sizing.py", "calculix/deck.py", "calculix/sphere_deck.py", "analytic/case_args.py",
                 "coatimpact/cli.py",
                 *sorted(p.relative_to(repo).as_posix() for p in (repo / "verification").rglob("*.py")))
    for rel in untouched:
        assert edited(rel) == base, rel
    kernel = edited("fem/plate_kernel.py")
    assert kernel[0] == base[0] and kernel[1] != base[1]
    # the result types: the impact's and the indentation's in the solvers' key, the step response's in its own only
    kernel_run = edited("fem/kernel_run.py")
    assert kernel_run[0] == base[0] and kernel_run[1] != kernel[1]
    results = edited("fem/results.py")
    assert results[0] != base[0] and results[1] == kernel_run[1]
    before = results
    for rel in ("fem/dynamic.py", "fem/contact.py", "fem/condensed.py", "meshing/coated_plate.py"):
        after = edited(rel)
        assert after[0] != before[0], rel
        before = after
    assert edited("analytic/case.py")[0] != before[0]

"""The validation set is frozen: the committed analytic/data/validation_set.json is what analytic.validation_set makes,
its design points hit their descriptors, the design fills the domain, and the users' pairs cover the materials.

Tolerances: the design's unit points are exact (the same generator and seed under the locked numpy/scipy); a case's
plate thickness comes from a root search to rtol 1e-13 (brentq), so a regenerated case may differ from the frozen one
by round-off only: rel 1e-9 is far above that and far below any change of the design.
"""
import math

import numpy as np
import pytest

from coatimpact.analytic import validation_set as vs
from coatimpact.analytic.case import CoatedPlateCase

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")   # gamma1 extrapolated for a users' pair (E2/E1 > 100)


@pytest.fixture(scope="module")
def frozen():
    return vs.frozen_set()


def test_the_committed_set_is_what_the_generator_makes(frozen):
    made = vs.all_cases()
    assert [p["label"] for p in frozen["points"]] == [label for label, _ in made]
    for p, (_, case) in zip(frozen["points"], made):
        for k, v in case.as_dict().items():
            if v is None:
                assert p["case"][k] is None, (p["label"], k)
            else:
                assert p["case"][k] == pytest.approx(v, rel=1e-9), (p["label"], k)
    assert frozen["targets"] == vs.TARGETS and frozen["fem"] == vs.FEM_SETTINGS
    assert frozen["design"]["seed"] == vs.DESIGN_SEED and frozen["design"]["n"] == vs.N_DESIGN >= 40


def test_each_design_case_has_its_point_lambda_and_velocity_ratio(frozen):
    # lambda (Eq. 17) and V0/V_cr (Eq. 61) recomputed from the frozen case against the design's own values
    units = vs.design_unit_points()
    for u, p in zip(units, (p for p in frozen["points"] if p["part"] == "design")):
        want = vs.scale_point(u)
        got = vs.descriptors(CoatedPlateCase(**p["case"]))
        for name, value in want.items():
            assert got[name] == pytest.approx(value, rel=1e-8), (p["label"], name)
        assert got["outside"] == []


def test_the_design_is_a_latin_hypercube_over_the_domain():
    # one point in each of the N strata of every coordinate (in the log where the range is logarithmic)
    pts = [vs.scale_point(u) for u in vs.design_unit_points()]
    n = len(pts)
    for name, (lo, hi, scale) in vs.DOMAIN.items():
        x = np.array([p[name] for p in pts])
        unit = (np.log(x / lo) / math.log(hi / lo)) if scale == "log" else (x - lo) / (hi - lo)
        assert sorted(np.floor(unit * n).astype(int)) == list(range(n)), name


def test_users_pairs_cover_every_film_plate_and_sphere(frozen):
    pairs = frozen["materials"]["pairs"]
    assert len(pairs) >= 10
    assert {p[0] for p in pairs} == set(vs.FILMS) and {p[1] for p in pairs} == set(vs.PLATES)
    assert {p[2] for p in pairs} == set(vs.SPHERES)
    outside = {p["label"]: p["descriptors"]["outside"] for p in frozen["points"] if p["part"] == "materials"}
    assert len(outside) == len(pairs)


def test_an_unreachable_lambda_is_refused_with_the_point():
    point = dict(vs.scale_point([0.5] * len(vs.DOMAIN)), dissipation_factor=1e6)
    with pytest.raises(ValueError, match="no plate half thickness"):
        vs.case_for(point)

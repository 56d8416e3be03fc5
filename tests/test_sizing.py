"""The sizing rule (meshing.sizing) against what it states, without FEM: each level of a resolution ladder refines
the one before it by REFINEMENT in both the contact element and the time step; the contact element is the
predicted contact radius over CELLS_ACROSS where that is below 2h1/FILM_CELLS; the fine-zone and time-step checks
refuse what lies outside their stated ranges, with a message that names the parameter and the range; the module
stays pure (coatimpact.analytic only, no dolfinx or gmsh)."""
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.table_a2 import table_a2_case
from coatimpact.meshing import sizing
from coatimpact.meshing.sizing import (CALIBRATION_LEVELS, CELLS_ACROSS, FILM_CELLS, LADDERS, MIN_STEPS_PER_CONTACT,
                                       REFINEMENT, WINDOW_LEVELS, ZONE_CELLS, ZONE_FACTOR, Ladder, Level,
                                       check_contact_size, contact_element_size, contact_fields, impact_time_step,
                                       predicted_contact, theory_scales)

ROOT = Path(__file__).resolve().parents[1]
#: A deep case (Table A2, lambda = 0.6) and a shallow one (Fig. 11, V0 = 0.2 m/s < V_cr).
CASES = {"deep": table_a2_case(0.6), "shallow": table_a1_case(0.3e-3, 0.2)}


def time_step(case, fields):
    """dt [s] of a run with these sizing fields (impact_time_step with the default theory scales)."""
    scales = theory_scales(case)
    if fields.get("time_scale") is not None:
        scales["tt"] = fields["time_scale"]
    return impact_time_step(SimpleNamespace(time_step=None, steps_per_contact=fields["steps_per_contact"]), scales, case)


# --- the ladders ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(LADDERS))
def test_each_level_refines_the_one_before_it_by_the_refinement_factor(name):
    ladder = LADDERS[name]
    assert ladder.main in ladder.levels
    for coarse, fine in zip(ladder.levels, ladder.levels[1:]):
        assert coarse.contact_size_factor == REFINEMENT * fine.contact_size_factor
        assert fine.steps_per_contact == REFINEMENT * coarse.steps_per_contact
    # and in the runs the levels size: h and dt of every case change by REFINEMENT from one level to the next
    for case in CASES.values():
        fields = [contact_fields(case, level) for level in ladder.levels]
        for coarse, fine in zip(fields, fields[1:]):
            assert coarse["contact_size"] / fine["contact_size"] == pytest.approx(REFINEMENT, rel=1e-12)
            assert time_step(case, coarse) / time_step(case, fine) == pytest.approx(REFINEMENT, rel=1e-12)


def test_the_presets_share_the_base_element_and_coarse_is_the_quick_ladders_coarsest_level():
    # quick and default end at h0 (m = 1), the default preset with the finer time step; coarse is one quick level
    assert LADDERS["quick"].levels[-1].contact_size_factor == LADDERS["default"].levels[-1].contact_size_factor == 1
    assert LADDERS["default"].levels[-1].steps_per_contact > LADDERS["quick"].levels[-1].steps_per_contact
    assert LADDERS["coarse"].levels == LADDERS["quick"].levels[:1] and LADDERS["coarse"].main == LADDERS["quick"].main
    assert LADDERS["default"].main == LADDERS["default"].levels[-1]
    # the sizes are level x h0, coarse to fine
    for ladder in LADDERS.values():
        assert ladder.sizes(1.0) == tuple((float(m), n) for m, n in ladder.levels)


def test_a_ladder_that_does_not_refine_by_the_factor_is_refused():
    fine = Level(1, 100)
    with pytest.raises(ValueError, match=f"does not refine .* by {REFINEMENT}"):
        Ladder((Level(3 * REFINEMENT, 100 // REFINEMENT), fine), fine, "wrong")
    with pytest.raises(ValueError, match="main level"):
        Ladder((fine.coarser(), fine), Level(7, 700), "wrong")
    assert sizing.refinement_ladder(fine, 3)[0] == fine.coarser().coarser()


def test_the_static_levels_follow_the_same_refinement():
    assert CALIBRATION_LEVELS["quick"].contact_size() == REFINEMENT * CALIBRATION_LEVELS["default"].contact_size()
    assert CALIBRATION_LEVELS["default"].contact_size() == pytest.approx(table_a1_case(0.3e-3, 1.0).film_thickness
                                                                          / FILM_CELLS, rel=1e-12)
    film = 1e-4
    for level in WINDOW_LEVELS.values():
        coarse, middle, fine = level.convergence_cells()
        assert middle == level.cells_across and coarse * REFINEMENT == middle and middle * REFINEMENT == fine
        a_max = 3 * FILM_CELLS * film        # a wide window: a_max/cells sets the element
        assert level.convergence_size(a_max, film, middle) == pytest.approx(level.contact_size(a_max, film), rel=1e-12)
        assert level.convergence_size(a_max, film, coarse) == pytest.approx(REFINEMENT * level.contact_size(a_max, film),
                                                                            rel=1e-12)


# --- the element and the zone ---------------------------------------------------------------------------------

def test_the_contact_element_is_the_contact_radius_over_cells_across_below_the_film_limit():
    film = 1e-4
    small, large = 0.5 * CELLS_ACROSS * film / FILM_CELLS, 2 * CELLS_ACROSS * film / FILM_CELLS
    assert contact_element_size(small, film) == small / CELLS_ACROSS
    assert contact_element_size(large, film) == film / FILM_CELLS
    # the shallow Fig. 11 case resolves its predicted contact radius: h0 = a_min/CELLS_ACROSS at the base level
    case = CASES["shallow"]
    pc = predicted_contact(case)
    assert pc["a_min"] / CELLS_ACROSS < case.film_thickness / FILM_CELLS
    assert contact_fields(case, Level(1, 400))["contact_size"] == pytest.approx(pc["a_min"] / CELLS_ACROSS, rel=1e-12)
    # and the solver's default element (contact_size None) is the theory's a_m over CELLS_ACROSS
    assert sizing.default_contact_size(case) == pytest.approx(theory_scales(case)["a_m"] / CELLS_ACROSS, rel=1e-12)
    # a deep Table A2 case keeps the paper's element 2h1/FILM_CELLS and leaves the zone to the solver's rule
    deep = contact_fields(CASES["deep"], Level(1, 400))
    assert deep == dict(contact_size=CASES["deep"].film_thickness / FILM_CELLS, steps_per_contact=400)


@pytest.mark.parametrize("name", sorted(LADDERS))
def test_every_level_passes_the_zone_check_it_is_sized_for(name):
    for case in CASES.values():
        for level in LADDERS[name].levels:
            f = contact_fields(case, level)
            zone = f.get("contact_zone_radius") or ZONE_FACTOR * theory_scales(case)["a_m"]
            check_contact_size(f["contact_size"], zone, case)


def test_the_zone_check_refuses_a_too_small_zone_naming_the_parameter_and_its_range():
    case, h = CASES["deep"], 1e-5
    check_contact_size(h, ZONE_CELLS * h, case)                  # the edge of the valid range is accepted
    zone = 0.9 * ZONE_CELLS * h
    with pytest.raises(ValueError, match="mesh too coarse for the contact") as err:
        check_contact_size(h, zone, case)
    message = str(err.value)
    assert "contact_size" in message and f"need contact_size <= {zone / ZONE_CELLS:.3g} m" in message
    assert "contact_zone_radius" in message and "\n" not in message


def test_the_time_step_check_refuses_fewer_steps_than_the_minimum_naming_the_parameter_and_its_range():
    case = CASES["deep"]
    scales = theory_scales(case)
    ok = SimpleNamespace(time_step=None, steps_per_contact=MIN_STEPS_PER_CONTACT)
    assert impact_time_step(ok, scales, case) == scales["tt"] / MIN_STEPS_PER_CONTACT
    coarse = SimpleNamespace(time_step=1.5 * scales["tt"] / MIN_STEPS_PER_CONTACT, steps_per_contact=400)
    with pytest.raises(ValueError, match="too coarse") as err:
        impact_time_step(coarse, scales, case)
    assert f"steps_per_contact >= {MIN_STEPS_PER_CONTACT}" in str(err.value) and "time_step <=" in str(err.value)


# --- purity -----------------------------------------------------------------------------------------------------

def test_sizing_imports_only_the_theory():
    from coatimpact.runs.provenance import imported_names
    targets = {name for _, name in imported_names(ROOT, "meshing/sizing.py") if name.startswith("coatimpact")}
    outside = {t for t in targets if not t.startswith(("coatimpact.analytic", "coatimpact.meshing.discretisation"))
               and t not in ("coatimpact.meshing.coated_plate", "coatimpact.meshing.coated_plate.MeshSettings")}
    assert not outside, outside
    code = ("import sys, coatimpact.meshing.sizing; "
            "print(sorted(m for m in ('dolfinx', 'gmsh', 'coatimpact.fem', 'coatimpact.runs') if m in sys.modules))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert loaded == "[]"

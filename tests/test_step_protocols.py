"""The step solvers' interfaces (`fem.protocols`) and their speed-ups against the plain computations.

- The step solvers (fem/condensed.py, static.py, dynamic.py, fields.py) ask the contact and the step equations
  for what the Protocols declare: no attribute probing (hasattr/getattr) and no switch on the contact's class
  (isinstance) is left there (an AST scan), and the contact, tangent and step-equation classes satisfy the
  Protocols.
- `Tolerance`, the one tolerance type, gives the acceptance numbers of the static and impact solvers.
- Each speed-up, taken by default (a counter says so), against its plain path on a small case:
  (a) the back-substitution from stored columns (`FrozenTangent.COLUMNS`) against a solve per update,
  (b) the mass products carried through the time steps (`Impact.TRACK_MASS`) against three products per step,
  (c) the compliance by MUMPS's selected inverse through libpetsc (`DirectSolver.SELECTED_INVERSE`) against one
      dense multi-right-hand-side solve.
Coarse presets: test_fem_core.py's coarsest impact (6e-5 m contact elements, t_t/30) for a few time steps, and
test_friction.py's static case (18, 9) at 20 um, three load steps.
"""
import ast
from pathlib import Path

import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)

from coatimpact.analytic.contact import conway_force
from coatimpact.analytic.table_a2 import table_a2_case
from coatimpact.calibration.cases import static_case
from coatimpact.fem.condensed import COLUMN_COST_IN_SOLVES, FrozenTangent
from coatimpact.fem.contact import ContactDofs, NodalContact, SparseTangent
from coatimpact.fem.dynamic import DynamicSettings, Impact
from coatimpact.fem.friction import FrictionalNodalContact
from coatimpact.fem.linalg import DirectSolver
from coatimpact.fem.protocols import (ContactModel, ContactTangent, NodalContactModel, StepEquations,
                                      Tolerance)
from coatimpact.fem.static import Indentation, StaticSettings, solve_load_step
from coatimpact.runs.solve import setup_impact, setup_indentation

FEM = Path(__file__).resolve().parents[1] / "fem"
SOLVER_FILES = ("condensed.py", "static.py", "dynamic.py", "fields.py")
#: Probes and type switches allowed in SOLVER_FILES: (file, the call's source) -> why.
ALLOWED_PROBES = {
    ("fields.py", 'hasattr(v, "as_dict")'): "the field index's meta values (a case, settings, or a plain number or "
                                             "dict), written as JSON: not a solver object",
}
#: test_fem_core.py's coarsest impact (impact_pair) and test_friction.py's static case.
IMPACT = dict(contact_size=6e-5, steps_per_contact=30, radius_safety=1.0)
STATIC = dict(contact_size=2e-5, load_steps=3, max_depth_ratio=0.3)
STEPS = 8


# --- no probing, no switch on the contact class -----------------------------------------------------------------

def probes(path: Path) -> list[str]:
    """The source of every hasattr/getattr/isinstance/callable call in the file."""
    src = path.read_text()
    return [ast.get_source_segment(src, node) for node in ast.walk(ast.parse(src))
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id in ("hasattr", "getattr", "isinstance", "callable")]


def test_the_step_solvers_probe_no_attribute_and_switch_on_no_contact_class():
    found = {(name, call) for name in SOLVER_FILES for call in probes(FEM / name)}
    assert found - set(ALLOWED_PROBES) == set(), "probes left (declare them in fem/protocols.py)"
    assert set(ALLOWED_PROBES) <= found, "an allowed probe is gone: drop it from ALLOWED_PROBES"


def small_contacts():
    """A NodalContact and its FrictionalNodalContact on five top nodes (test_friction.py's set)."""
    node_dofs = np.arange(10).reshape(5, 2)
    dofs = ContactDofs(node_dofs, True, np.array([0]))
    base = NodalContact(np.linspace(0, 4e-5, 5), np.linspace(0, 8e-10, 5), 1e-3, 1e12, "paraboloid", True, dofs)
    return base, FrictionalNodalContact(base, 0.01, 1e-7)


def test_the_nodal_contacts_and_tangents_satisfy_the_protocols():
    base, friction = small_contacts()
    w = np.full(len(base.dofs), -1e-7)
    ev, ev_friction = base.evaluate(w, 1.5e-6), friction.evaluate(w, 1.5e-6)
    for contact, e in ((base, ev), (friction, ev_friction)):
        assert isinstance(contact, NodalContactModel) and contact.kind == "nodal"
        assert isinstance(e.K, ContactTangent) and e.K.active_blocks(e.fs) is not None
    assert base.symmetric and not friction.symmetric
    assert base.convexified(ev) is not None and friction.convexified(ev_friction) is None
    assert base.commit(w, 1.5e-6) is None and friction.commit(w, 1.5e-6) is not None   # friction keeps a history
    tangent = SparseTangent(ev.K.csr())
    assert isinstance(tangent, ContactTangent) and tangent.active_blocks(None) is None


@pytest.mark.fem
def test_the_fem_contacts_and_step_equations_satisfy_the_protocols():
    ind = setup_indentation(static_case(18, 9), StaticSettings(**STATIC))
    assert isinstance(ind.contact, ContactModel) and not isinstance(ind.contact, NodalContactModel)
    assert ind.contact.kind == "gauss" and ind.contact.symmetric and ind.contact.convexified(None) is None
    assert isinstance(ind.stepper.equations, StepEquations)
    assert ind.stepper.equations.remainder_guess(ind.stepper.tangent) is None
    # the schur tolerance: schur_rtol F_c(delta) + atol, absolute (fem.static)
    s, depth = ind.settings, 0.1 * ind.case.film_thickness
    assert ind.tolerance(depth) == Tolerance(s.schur_rtol * float(conway_force(ind.case, depth)) + ind.atol)
    imp = setup_impact(table_a2_case(0.6), DynamicSettings(**IMPACT))
    assert isinstance(imp.equations, StepEquations) and isinstance(imp.contact, NodalContactModel)
    assert imp.tolerance == Tolerance(imp.tolerance.absolute) and imp.tolerance.value(1.0) == imp.tolerance


def test_tolerance_is_absolute_or_relative_to_the_first_residual():
    absolute, snes = Tolerance(2e-3), Tolerance(2e-3, relative=1e-9)
    assert absolute.value() == absolute.value(1e9) == 2e-3
    assert absolute == 2e-3 and snes != absolute and snes != 2e-3     # an absolute tolerance is its number [N]
    assert snes.value(1e3) == 2e-3 and snes.value(1e7) == pytest.approx(1e-2, rel=1e-15)
    with pytest.raises(ValueError, match="relative"):
        snes.value()                       # a linear bulk's single update has no start residual
    # the texts of fem.static's error messages
    assert absolute.describe() == "2.000e-03 N"
    assert snes.describe() == "max(1e-09 x initial residual, 2.000e-03 N)"


# --- the speed-ups against their plain paths -------------------------------------------------------------------

def impact_steps(kinematics="small", gap="paraboloid", steps=STEPS):
    """The first `steps` time steps of the lambda = 0.6 impact: (Impact, the states)."""
    imp = setup_impact(table_a2_case(0.6), DynamicSettings(kinematics=kinematics, gap=gap, **IMPACT))
    state, states = imp.initial_state(), []
    for k in range(1, steps + 1):
        state, _ = imp.advance(state, k * imp.dt)
        states.append(state)
    return imp, states


def sphere_agreement(imp, fast, plain) -> float:
    """max |s_fast - s_plain| / (V0 dt) over the steps, asserted within the solver tolerance's bound: each step's
    ||R|| <= newton_tol m_s V0/dt fixes its sphere displacement to newton_tol V0 dt (fem.dynamic), and through the
    HHT recursion the errors of k steps add up to at most ~k^2 times that (tests/test_kinematics.py), for each of
    the two solutions."""
    k = np.arange(1, len(fast) + 1)
    ds = np.abs(np.array([a.s - b.s for a, b in zip(fast, plain)]))
    assert np.all(ds <= 2 * k**2 * imp.settings.newton_tol * imp.v0 * imp.dt)
    assert all(a.contact.F > 0 for a in fast)                  # the steps are in contact
    return float(np.max(ds) / (imp.v0 * imp.dt))


def record_back_substitutions(monkeypatch) -> list:
    """Wrap FrozenTangent.back: each call appends (tangent, its refresh count, the loaded contact DOFs, whether it
    took the columns)."""
    calls, back = [], FrozenTangent.back

    def recorded(self, fC):
        key, products = self.refreshes + self.refused, self.back_products
        out = back(self, fC)
        calls.append((self, key, np.nonzero(fC)[0], self.back_products > products))
        return out
    monkeypatch.setattr(FrozenTangent, "back", recorded)
    return calls


def replay_column_rule(calls, tangent) -> int:
    """Replay the counted ski rental (FrozenTangent, "auto") on the recorded calls of `tangent`, from the loaded DOFs
    and refreshes alone: assert it takes the path the run took at every call; the number of stored columns it ends
    with."""
    stored, key, rent = set(), None, 0
    for owner, refreshes, loaded, took_columns in calls:
        if owner is not tangent or len(loaded) == 0:
            continue
        if refreshes != key:      # a refresh (accepted or refused) drops the columns and the solves' count
            stored, key, rent = set(), refreshes, 0
        missing = len(set(loaded.tolist()) - stored)
        columns = missing == 0 or rent >= COLUMN_COST_IN_SOLVES * missing
        assert took_columns == columns
        if columns:
            stored |= set(loaded.tolist())
        else:
            rent += 1
    return len(stored)


@pytest.mark.fem
def test_back_substitution_from_columns_equals_a_solve_per_update(monkeypatch):
    # (a) linear bulk: "all" columns at once, every back-substitution a product; nonlinear bulk: "auto", columns
    # bought by counts (FrozenTangent: after COLUMN_COST_IN_SOLVES solves per missing column since the last refresh)
    for model in (("small", "paraboloid"), ("neo-hookean", "sphere")):
        monkeypatch.setattr(FrozenTangent, "COLUMNS", True)
        calls = record_back_substitutions(monkeypatch)
        imp, fast = impact_steps(*model)
        tangent = imp.stepper.tangent
        counts = (tangent.back_products, tangent.back_solves)
        if model[0] == "small":
            assert counts[0] == len(calls) > 0 and counts[1] == 0
        else:     # the rule's outcome: both paths taken, and the columns stored at the end are those it buys
            assert counts[0] > 0 and counts[1] > 0
            assert tangent.have.sum() == replay_column_rule(calls, tangent) > 0
        monkeypatch.setattr(FrozenTangent, "COLUMNS", False)
        imp_plain, plain = impact_steps(*model)
        assert imp_plain.stepper.tangent.back_products == 0 and imp_plain.stepper.tangent.back_solves > 0
        print(f"\n{model[0]}: columns vs solves, max |ds| = {sphere_agreement(imp, fast, plain):.1e} V0 dt "
              f"(products, solves by default: {counts})")


@pytest.mark.fem
def test_mass_products_carried_through_the_steps_equal_three_products_per_step(monkeypatch):
    # (b) a linear bulk with the condensed step: (M U, M V, M A) carried, f_int from the step's load
    imp, fast = impact_steps()
    assert imp.track_mass and imp.tracked_steps == STEPS
    monkeypatch.setattr(Impact, "TRACK_MASS", False)
    imp_plain, plain = impact_steps()
    assert not imp_plain.track_mass and imp_plain.tracked_steps == 0
    err = sphere_agreement(imp, fast, plain)
    fint = max(np.abs(a.fint - b.fint).max() for a, b in zip(fast, plain)) / np.abs(plain[-1].fint).max()
    print(f"\ncarried mass products vs three products: max |ds| = {err:.1e} V0 dt, max |d f_int| = {fint:.1e} "
          "of max |f_int|")


def static_forces(settings) -> tuple[np.ndarray, np.ndarray, Indentation]:
    """(contact forces, tolerances) [N] of the accepted load steps, and the Indentation."""
    ind = setup_indentation(static_case(18, 9), settings)
    states, forces, tols = [(np.zeros(ind.problem.ndof), 0.0)], [], []
    for target in settings.max_depth(ind.case) * np.arange(1, settings.load_steps + 1) / settings.load_steps:
        depth, _, _, U = solve_load_step(ind, states, target)
        forces.append(ind.measure(U, depth)["fc"])
        tols.append(ind.tolerance(depth).value())
        states = [states[-1], (U, depth)]
    return np.array(forces), np.array(tols), ind


@pytest.mark.fem
def test_compliance_by_selected_inverse_equals_the_dense_solve_in_a_run(monkeypatch):
    # (c) the schur indentation computes S = (A^-1)_CC once: by the selected inverse (default) or densely
    settings = StaticSettings(**STATIC)
    fast, tol, ind = static_forces(settings)
    assert ind.stepper.tangent.solver.selected_inverses == 1
    monkeypatch.setattr(DirectSolver, "SELECTED_INVERSE", False)
    plain, _, ind_plain = static_forces(settings)
    assert ind_plain.stepper.tangent.solver.selected_inverses == 0
    # each load step is accepted at ||R|| <= tol = schur_rtol F_c(delta) + atol [N] (fem.static), a bound on the
    # force imbalance of each solution: the two contact forces differ by at most the two tolerances
    diff = np.abs(fast - plain)
    assert np.all(diff <= 2 * tol)
    print(f"\nselected inverse vs dense: max |dF| = {diff.max():.1e} N = {np.max(diff / tol):.1e} tol")

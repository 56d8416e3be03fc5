"""The shared FEM core: one penetration, two contact discretisations, the condensed solvers
against the reference Newton solvers, the direct-solver pieces, and the impact sizing from the theory.

Coarse presets (CI). References are independent: finite differences, dense solves, the reference
solvers (PETSc SNES static, full Newton dynamic), the closed-form sizing formulas, and for the shallow
impact the static FEM's contact law in Zener's plate ODE.
"""
import math

import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.contact import hertz_force
from coatimpact.analytic.fits import max_depth_eq23, shallow_max_depth
from coatimpact.analytic.ode import SHALLOW, solve_reference
from coatimpact.analytic.plate import (dissipation_factor, shallow_dissipation_factor, shallow_time_scale,
                            time_scale, zener_alpha_eq7)
from coatimpact.analytic.table_a2 import table_a2_case
from coatimpact.calibration.cases import static_case
from coatimpact.fem.contact import GAPS, NodalContact, penetration, ufl_penetration
from coatimpact.fem.dynamic import DynamicSettings
from coatimpact.fem.forms import compile_expression
from coatimpact.runs.solve import run_impact
from coatimpact.meshing.sizing import impact_mesh_settings
from coatimpact.fem.static import StaticSettings
from coatimpact.runs.solve import run_indentation

pytestmark = pytest.mark.fem
R = 0.9e-3


# --- the penetration, defined once -------------------------------------------------------------------

@pytest.mark.parametrize("gap", GAPS)
@pytest.mark.parametrize("finite", (False, True))
def test_nodal_penetration_derivatives_match_finite_differences(gap, finite):
    # NodalContact differentiates `penetration` with second-order jets; central differences are the reference.
    rng = np.random.default_rng(3)
    r = np.linspace(1e-5, 3e-4, 12)
    ur, uz, s = rng.normal(0, 1e-6, 12), rng.normal(-1e-5, 1e-5, 12), 2e-5
    nodes = NodalContact(r, np.ones(12), R, 1.0, gap, finite)
    p, dr, dz, hrr, hrz, hzz = nodes.penetration(ur, uz, s)
    e = 1e-9
    pr = lambda a, b: nodes.penetration(a, b, s)[0]   # noqa: E731
    fd_dr = (pr(ur + e, uz) - pr(ur - e, uz)) / (2 * e)
    fd_dz = (pr(ur, uz + e) - pr(ur, uz - e)) / (2 * e)
    assert np.allclose(dr, fd_dr, rtol=1e-6, atol=1e-9) and np.allclose(dz, fd_dz, rtol=1e-6, atol=1e-9)
    d = lambda i, a, b: nodes.penetration(a, b, s)[i]   # noqa: E731
    assert np.allclose(hrr, (d(1, ur + e, uz) - d(1, ur - e, uz)) / (2 * e), rtol=1e-5, atol=1e-3)
    assert np.allclose(hrz, (d(2, ur + e, uz) - d(2, ur - e, uz)) / (2 * e), rtol=1e-5, atol=1e-3)
    assert np.allclose(hzz, (d(2, ur, uz + e) - d(2, ur, uz - e)) / (2 * e), rtol=1e-5, atol=1e-3)
    # and the geometry: the exact sphere's p is the distance to the sphere, the paraboloid's the vertical gap
    X = r + ur if finite else r
    if gap == "sphere":
        assert np.allclose(p, R - np.hypot(X, uz + s - R), rtol=0, atol=1e-18)
    else:
        assert np.allclose(p, uz + s - X**2 / (2 * R), rtol=0, atol=1e-18)


def test_ufl_penetration_is_the_same_function():
    # The Gauss-point contact (UFL) and the nodal contact (numpy) evaluate the same `penetration`.
    import ufl
    from dolfinx import fem, mesh
    from mpi4py import MPI
    msh = mesh.create_rectangle(MPI.COMM_SELF, [[1e-5, -1e-4], [3e-4, 0.0]], [6, 2])
    V = fem.functionspace(msh, ("Lagrange", 2, (2,)))
    u = fem.Function(V)
    u.interpolate(lambda x: np.stack([2e-6 * np.sin(9e3 * x[0]), -1e-5 + 3e-6 * np.cos(7e3 * x[0])]))
    r = ufl.SpatialCoordinate(msh)[0]
    depth = fem.Constant(msh, 2e-5)
    from dolfinx import geometry
    pts = np.array([[5e-5, 0, 0], [1.7e-4, 0, 0], [2.9e-4, 0, 0]])
    tree = geometry.bb_tree(msh, 2)
    coll = geometry.compute_colliding_cells(msh, geometry.compute_collisions_points(tree, pts), pts)
    cells = np.array([coll.links(i)[0] for i in range(3)], dtype=np.int32)
    ref = msh.geometry.x
    vals = u.eval(pts, cells)
    for gap in GAPS:
        for finite in (False, True):
            p, _ = ufl_penetration(u, r, depth, R, gap, finite)
            X = pts[:, 0] + vals[:, 0] if finite else pts[:, 0]
            expect = penetration(X, vals[:, 1] + 2e-5, R, gap, np.sqrt)
            # evaluate the UFL expression at the same physical points by pulling them back to the reference cell
            got = []
            for x, c in zip(pts, cells):
                nodes = ref[msh.geometry.dofmaps[0][c]][:3, :2]
                A = np.column_stack([nodes[1] - nodes[0], nodes[2] - nodes[0]])
                xi = np.linalg.solve(A, x[:2] - nodes[0])
                got.append(compile_expression(p, xi[None, :]).eval(msh, np.array([c], dtype=np.int32)).ravel()[0])
            assert np.allclose(got, expect, rtol=1e-12, atol=1e-16), (gap, finite)


# --- linear algebra ----------------------------------------------------------------------------------

def test_compliance_by_selected_inverse_equals_dense_solve():
    from coatimpact.runs.solve import setup_impact
    imp = setup_impact(table_a2_case(0.6), DynamicSettings(kinematics="neo-hookean", gap="sphere", contact_size=4e-5,
                                                     steps_per_contact=50))
    tangent = imp.stepper.tangent
    dofs = imp.dofs.dofs
    dense = tangent.solver.solve_unit(dofs)[dofs, :]
    assert np.allclose(tangent.S, dense, rtol=1e-10, atol=1e-14 * np.abs(dense).max())
    assert np.allclose(tangent.S, tangent.S.T, rtol=1e-8, atol=1e-12 * np.abs(dense).max())


# --- the two contact discretisations -------------------------------------------------------------------

@pytest.mark.parametrize("kinematics, gap", [("small", "paraboloid"), ("neo-hookean", "sphere")])
def test_gauss_and_nodal_contact_give_the_same_force_curve(kinematics, gap):
    # Static indentation at (E2/E1, R/2h1) = (18, 9), default contact element (0.01 mm): F(delta) of the Gauss-point
    # penalty integral (static default) and of the nodal lumped penalty (impact default) agree to 0.1 %.
    case = static_case(18, 9)
    runs = {c: run_indentation(case, StaticSettings(kinematics=kinematics, gap=gap, contact=c, load_steps=4))
            for c in ("gauss", "nodal")}
    assert np.array_equal(runs["gauss"].depth, runs["nodal"].depth)
    assert np.allclose(runs["nodal"].force_contact, runs["gauss"].force_contact, rtol=1e-3)
    # each is in equilibrium with its own bottom reaction
    for r in runs.values():
        assert np.allclose(r.force_reaction, r.force_contact, rtol=1e-7)


# --- the condensed solvers against the reference Newton solvers ---------------------------------------

@pytest.mark.parametrize("kinematics", ["neo-hookean", "hencky"])
def test_static_condensed_equals_snes(kinematics):
    # Same discrete equations, same force-residual acceptance: gamma(delta) agrees to the solver tolerance.
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    g = {sv: run_indentation(case, StaticSettings(kinematics=kinematics, gap="sphere", solver=sv, contact_size=2e-5,
                                                    load_steps=4, max_depth_ratio=0.3))
         for sv in ("condensed", "snes")}
    assert g["condensed"].mesh_info["solver"] == "condensed" and g["snes"].mesh_info["solver"] == "snes"
    # SNES may bisect a step the condensed solver takes whole: compare the common depths
    common = np.isin(g["snes"].depth, g["condensed"].depth)
    assert common.sum() >= 4
    assert np.allclose(g["condensed"].gamma, g["snes"].gamma[common], rtol=1e-8)
    assert g["condensed"].mesh_info["factorisations"] < np.sum(g["snes"].newton_iterations)


def impact_pair(kinematics, gap, **kw):
    case = table_a2_case(0.6)
    s = dict(kinematics=kinematics, gap=gap, contact_size=6e-5, steps_per_contact=30, radius_safety=1.0,
             tail_factor=0.05, **kw)
    return {sv: run_impact(case, DynamicSettings(solver=sv, **s)) for sv in ("condensed", "newton")}


@pytest.mark.parametrize("kinematics, gap", [("neo-hookean", "sphere"), ("small", "sphere"), ("hencky", "paraboloid")])
def test_dynamic_condensed_equals_full_newton(kinematics, gap):
    runs = impact_pair(kinematics, gap)
    a, b = runs["condensed"], runs["newton"]
    assert a.info["solver"] == "condensed" and b.info["solver"] == "newton"
    for key in ("max_depth_plate", "contact_duration", "restitution", "max_force", "total_impulse"):
        assert a.scalars[key] == pytest.approx(b.scalars[key], rel=1e-6), key
    assert np.max(a.history["newton_residual"]) <= a.info["newton_residual_tolerance"]
    # the contact DOFs never cost a factorisation: far fewer than one per Newton iteration
    assert a.info["factorisations"] < 0.5 * np.sum(b.history["newton_iterations"])


def test_small_strain_schur_and_condensed_are_one_method():
    # For a linear solid "condensed" is the "schur" algorithm (one factorisation per run).
    case = table_a2_case(0.6)
    s = dict(contact_size=4e-5, steps_per_contact=40)
    a = run_impact(case, DynamicSettings(solver="schur", **s))
    b = run_impact(case, DynamicSettings(solver="condensed", **s))
    assert a.info["factorisations"] == b.info["factorisations"] == 1
    for key in ("max_depth_plate", "contact_duration", "restitution"):
        assert a.scalars[key] == pytest.approx(b.scalars[key], rel=1e-12)


def test_settings_are_validated_once_for_both_solvers():
    for cls in (StaticSettings, DynamicSettings):
        with pytest.raises(ValueError, match="kinematics"):
            cls(kinematics="plastic")
        with pytest.raises(ValueError, match="schur"):
            cls(solver="schur", kinematics="neo-hookean")
        with pytest.raises(ValueError, match="penalty_factor"):
            cls(penalty_factor=0.0)
        assert cls(kinematics="hencky").step_solver == "condensed" and cls().step_solver == "schur"
    with pytest.raises(ValueError, match="nodal"):
        StaticSettings(contact="nodal", solver="snes")
    with pytest.raises(ValueError, match="solver"):
        DynamicSettings(solver="snes")


# --- sizes from the theory ------------------------------------------------------------------------------

@pytest.mark.parametrize("lam", [0.1, 0.3, 0.6, 1.2])
def test_deep_cases_keep_their_meshes(lam):
    # The Fig. 4 (Table A2) rows are deep: h = 2h1/10, zone 1.6 sqrt(2 R min(d_m, 0.8 2h1)), outer 2 r_R, dt = t_t/400,
    # all from Eqs. (14), (17), (23), (36), (38) directly.
    from coatimpact.analytic.fits import contact_duration_eq36
    from coatimpact.analytic.waves import minimum_plate_radii
    case = table_a2_case(lam)
    ms, outer, sc = impact_mesh_settings(case, DynamicSettings())
    T, lm = time_scale(case), dissipation_factor(case)
    dm, tt = float(max_depth_eq23(lm)) * T * case.impact_velocity, float(contact_duration_eq36(lm)) * T
    assert sc["regime"] == "deep" and sc["tt"] == pytest.approx(tt, rel=1e-12)
    assert ms.contact_size == pytest.approx(case.film_thickness / 10, rel=1e-12)
    assert ms.contact_radius == pytest.approx(1.6 * math.sqrt(2 * R * min(dm, 0.08e-3)), rel=1e-12)
    assert outer == pytest.approx(max(2 * minimum_plate_radii(case, tt)["r_R"], 3 * ms.contact_radius), rel=1e-12)


def test_shallow_fig11_case_runs_with_sizes_from_the_shallow_model():
    # Fig. 11: V0 = 0.2 m/s < V_cr, 2h1 = 0.1 mm, 2h2 = 0.6 mm. The fine zone and the elements follow the shallow
    # d*_m (Table 1): a_m = sqrt(2 R d_m) ~ 48 um, h = a_m/12 ~ 4 um (2h1/10 would refuse), dt = t*_t/100.
    case = table_a1_case(0.3e-3, 0.2)
    run = run_impact(case, DynamicSettings(steps_per_contact=100))
    lam_s, T_s = shallow_dissipation_factor(case), shallow_time_scale(case)
    a_m = math.sqrt(2 * R * float(shallow_max_depth(lam_s)) * T_s * 0.2)
    info, s = run.info, run.scalars
    assert info["theory"]["regime"] == "shallow"
    assert info["contact_radius_predicted"] == pytest.approx(a_m, rel=1e-12)
    assert info["contact_cells"] == pytest.approx(12.0) and info["mesh"]["contact_size"] < case.film_thickness / 10
    assert s["max_contact_radius"] < a_m and not s["recontact"]
    # Zener's plate (Eq. 10) with the film's contact law F = gamma k_H d^(3/2) measured by the static FEM of the same
    # case at the impact's d_m (the Hertz law of Table 1 has gamma = 1; on its 18x stiffer plate the film is stiffer):
    # T* scales as gamma^(-2/5). The impact's e and t_t agree with that ODE to 2 %.
    st = run_indentation(case, StaticSettings(max_depth_ratio=s["max_depth_plate"] / case.film_thickness,
                                                load_steps=2, contact_size=4e-6, contact_zone_factor=3.0))
    gamma = float(st.force_contact[-1] / hertz_force(case, st.depth[-1]))
    T = T_s * gamma**-0.4
    ode = solve_reference(zener_alpha_eq7(case) * case.sphere_mass / T, SHALLOW, t_max=200.0)
    assert 1.2 < gamma < 1.5
    assert s["contact_duration"] == pytest.approx(ode.contact_duration * T, rel=0.02)
    assert s["restitution"] == pytest.approx(ode.restitution, rel=0.02)
    # and against the shallow ODE with Table 1's Hertz law as it stands: e within 3 %, t_t 10 % shorter (the
    # stiffer film-on-plate contact), the same sign and size as gamma^(-2/5)
    plain = solve_reference(lam_s, SHALLOW, t_max=200.0)
    assert s["restitution"] == pytest.approx(plain.restitution, rel=0.03)
    assert s["contact_duration"] / (plain.contact_duration * T_s) == pytest.approx(gamma**-0.4, rel=0.03)

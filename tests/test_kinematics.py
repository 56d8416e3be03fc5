"""The paper's Abaqus material models as kinematics options (Abaqus-equivalent kinematics).

- "abaqus-nlgeom": Abaqus's linear elastic material under NLGEOM, Cauchy stress sigma = D : ln V, i.e.
  P = J P_hencky pointwise: checked on homogeneous deformations against a numpy hand computation (principal
  stretches of B = F F^T, ln V, D : ln V), and its residual form against J times Hencky's residual density;
- "neo-hookean-abaqus": W = C10 (I1bar - 3) + (J - 1)^2/D1 (C10 = mu/2, D1 = 2/K): its Cauchy stress against
  the closed form sigma = (2 C10/J) dev(Bbar) + (2/D1)(J - 1) I;
- both reduce to small strain at small depth (static gamma), and the energy-based paths refuse the
  non-hyperelastic model with a ValueError naming it.
"""
import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)

from coatimpact.fem.elasticity import (HYPERELASTIC, KINEMATICS, TWO_PI, cauchy_stress, energy_density,
                                       first_piola_kirchhoff, lame, residual_density)
from coatimpact.fem.film_models import hencky_energy
from coatimpact.fem.strain import deformation_gradient, displacement_gradient
from coatimpact.fem.forms import compile_expression, compile_form

pytestmark = pytest.mark.fem

E, NU = 4e9, 0.21
LAM, MU = lame(E, NU)
#: Homogeneous axisymmetric deformations u_r = a r, u_z = b z + d r: F = [[1+a, 0, 0], [d, 1+b, 0], [0, 0, 1+a]].
#: Uniaxial compression with radial stretch (coaxial, J != 1), and the same with a shear d (not coaxial).
DEFORMATIONS = [(0.12, -0.4, 0.0), (0.05, -0.3, 0.15), (-0.02, 0.1, -0.08)]


def hand_F(a, b, d):
    return np.array([[1 + a, 0.0, 0.0], [d, 1 + b, 0.0], [0.0, 0.0, 1 + a]])


def hand_log_stretch(F):
    """ln V = Q diag(ln lambda_i) Q^T from the eigenpairs of B = F F^T = V^2 (numpy)."""
    lam2, Q = np.linalg.eigh(F @ F.T)
    return Q @ np.diag(0.5 * np.log(lam2)) @ Q.T


def hand_D(eps):
    """D : eps = lam tr(eps) I + 2 mu eps (isotropic, the small-strain (E, nu))."""
    return LAM * np.trace(eps) * np.eye(3) + 2 * MU * eps


class OneCell:
    """A one-cell (Q1) mesh of the (r, z) plane away from the axis, carrying an affine displacement exactly."""

    def __init__(self, degree=1, n=1):
        from dolfinx import fem, mesh
        from mpi4py import MPI
        import ufl
        self.mesh = mesh.create_rectangle(MPI.COMM_SELF, [np.array([0.5, -0.5]), np.array([1.5, 0.5])], [n, n],
                                          mesh.CellType.quadrilateral)
        self.V = fem.functionspace(self.mesh, ("Lagrange", degree, (2,)))
        self.u, self.v = fem.Function(self.V), ufl.TestFunction(self.V)
        self.r = ufl.SpatialCoordinate(self.mesh)[0]
        self.lam, self.mu = fem.Constant(self.mesh, LAM), fem.Constant(self.mesh, MU)

    def set_affine(self, a, b, d):
        self.u.interpolate(lambda x: np.vstack([a * x[0], b * x[1] + d * x[0]]))

    def at_centre(self, expr) -> np.ndarray:
        """The 3x3 UFL tensor expr evaluated at the cell centre."""
        e = compile_expression(expr, np.array([[0.5, 0.5]]))
        return np.asarray(e.eval(self.mesh, np.array([0], dtype=np.int32))).reshape(3, 3)

    def stress(self, kind, kinematics):
        f = first_piola_kirchhoff if kind == "P" else cauchy_stress
        return self.at_centre(f(self.u, self.r, self.lam, self.mu, kinematics))


@pytest.fixture(scope="module")
def cell():
    return OneCell()


def test_the_new_kinematics_are_options():
    from coatimpact.fem.elasticity import KINEMATICS as CLI_CHOICES
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.fem.static import StaticSettings
    for k in ("abaqus-nlgeom", "neo-hookean-abaqus"):
        assert k in KINEMATICS and k in CLI_CHOICES
        assert StaticSettings(kinematics=k).step_solver == "condensed"
        assert DynamicSettings(kinematics=k).finite_strain
    assert "abaqus-nlgeom" not in HYPERELASTIC and "neo-hookean-abaqus" in HYPERELASTIC


@pytest.mark.parametrize("a, b, d", DEFORMATIONS)
def test_abaqus_nlgeom_is_J_times_hencky_pointwise(cell, a, b, d):
    # hand: principal stretches, ln V, tau = D : ln V (Hencky's Kirchhoff stress), sigma_abaqus = D : ln V (Cauchy)
    F = hand_F(a, b, d)
    J = np.linalg.det(F)
    assert abs(J - 1) > 0.02
    lnV = hand_log_stretch(F)
    tau = hand_D(lnV)
    P_hencky = tau @ np.linalg.inv(F).T
    P_abaqus = J * tau @ np.linalg.inv(F).T          # J sigma F^-T with sigma = D : ln V
    assert np.allclose(P_abaqus, J * P_hencky, rtol=0, atol=1e-12 * np.abs(P_hencky).max())
    cell.set_affine(a, b, d)
    scale = np.abs(P_hencky).max()
    Ph, Pa = cell.stress("P", "hencky"), cell.stress("P", "abaqus-nlgeom")
    print(f"\n(a, b, d) = {(a, b, d)}: J = {J:.4f}; max |P_ufl - P_hand| / max|P|: hencky "
          f"{np.abs(Ph - P_hencky).max() / scale:.2e}, abaqus-nlgeom {np.abs(Pa - P_abaqus).max() / scale:.2e}; "
          f"max |P_abaqus - J P_hencky| / max|P| {np.abs(Pa - J * Ph).max() / scale:.2e}")
    assert np.abs(Ph - P_hencky).max() <= 1e-10 * scale
    assert np.abs(Pa - P_abaqus).max() <= 1e-10 * scale
    assert np.abs(Pa - J * Ph).max() <= 1e-10 * scale
    # the Cauchy stress of abaqus-nlgeom is D : ln V; Hencky's is D : ln V / J
    assert np.abs(cell.stress("sigma", "abaqus-nlgeom") - tau).max() <= 1e-10 * scale
    assert np.abs(cell.stress("sigma", "hencky") - tau / J).max() <= 1e-10 * scale


@pytest.mark.parametrize("a, b, d", DEFORMATIONS)
def test_abaqus_neo_hookean_cauchy_stress_is_the_closed_form(cell, a, b, d):
    F = hand_F(a, b, d)
    J = np.linalg.det(F)
    C10, D1 = MU / 2, 2 / (LAM + 2 * MU / 3)
    Bbar = J ** (-2 / 3) * F @ F.T
    sigma = 2 * C10 / J * (Bbar - np.trace(Bbar) / 3 * np.eye(3)) + 2 / D1 * (J - 1) * np.eye(3)
    cell.set_affine(a, b, d)
    s = cell.stress("sigma", "neo-hookean-abaqus")
    err = np.abs(s - sigma).max() / np.abs(sigma).max()
    print(f"\n(a, b, d) = {(a, b, d)}: J = {J:.4f}; neo-hookean-abaqus max |sigma_ufl - sigma_closed| / max|sigma| "
          f"{err:.2e}")
    assert err <= 1e-10
    # and P = J sigma F^-T is dW/dF of the energy (the energy path solves with it)
    assert np.allclose(cell.stress("P", "neo-hookean-abaqus"), J * sigma @ np.linalg.inv(F).T, rtol=1e-10,
                       atol=1e-10 * np.abs(sigma).max())


def test_small_strain_stresses_are_the_linear_stress_at_small_strain(cell):
    # every model's Cauchy stress -> D : eps as the strain -> 0 (first order in the strain)
    a, b, d = 1e-6, -2e-6, 1.5e-6
    F = hand_F(a, b, d)
    eps = 0.5 * (F + F.T) - np.eye(3)
    ref = hand_D(eps)
    cell.set_affine(a, b, d)
    for k in KINEMATICS:
        err = np.abs(cell.stress("sigma", k) - ref).max() / np.abs(ref).max()
        assert err < 1e-5, (k, err)


def test_residual_forms_are_the_energy_derivatives_and_J_times_hencky():
    # On a curved (non-affine) field: the stress residual P : grad_axisym(v) of a hyperelastic model is the
    # energy's Gateaux derivative dW[v]; abaqus-nlgeom's residual is int J dW_hencky[v] 2 pi r dx (P = J P_hencky)
    import ufl
    from dolfinx import fem
    c = OneCell(degree=2, n=3)
    c.u.interpolate(lambda x: np.vstack([0.08 * x[0] + 0.03 * x[0] * x[1], -0.3 * x[1] + 0.05 * x[0] ** 2]))
    dx = ufl.Measure("dx", domain=c.mesh, metadata={"quadrature_degree": 6})

    def vec(density):
        return fem.assemble_vector(compile_form(TWO_PI * density * c.r * dx)).array

    for k in ("neo-hookean", "hencky", "neo-hookean-abaqus"):
        by_energy = vec(ufl.derivative(energy_density(c.u, c.r, c.lam, c.mu, k), c.u, c.v))
        by_stress = vec(residual_density(c.u, c.v, c.r, c.lam, c.mu, k))
        assert np.allclose(by_stress, by_energy, rtol=0, atol=1e-11 * np.abs(by_energy).max()), k
    F = deformation_gradient(c.u, c.r)
    j_times = vec(ufl.det(F) * ufl.derivative(hencky_energy(displacement_gradient(c.u, c.r), c.lam, c.mu), c.u, c.v))
    abaqus = vec(residual_density(c.u, c.v, c.r, c.lam, c.mu, "abaqus-nlgeom"))
    assert np.allclose(abaqus, j_times, rtol=0, atol=1e-11 * np.abs(j_times).max())
    hencky = vec(residual_density(c.u, c.v, c.r, c.lam, c.mu, "hencky"))
    assert np.abs(abaqus - hencky).max() > 0.05 * np.abs(hencky).max()     # J is far from 1 here
    # grad_axisym(v) is dF[v]: P : grad_axisym(v) = P : dF[v]
    by_dF = vec(ufl.inner(first_piola_kirchhoff(c.u, c.r, c.lam, c.mu, "hencky"), ufl.derivative(F, c.u, c.v)))
    assert np.allclose(by_dF, hencky, rtol=0, atol=1e-12 * np.abs(hencky).max())


def test_abaqus_nlgeom_tangent_is_the_residual_derivative_and_not_symmetric():
    # K = dR/du against central differences of the assembled residual; K != K^T (no energy)
    import ufl
    from dolfinx import fem
    from dolfinx.fem import petsc as fpetsc
    c = OneCell(degree=2, n=2)
    c.u.interpolate(lambda x: np.vstack([0.06 * x[0] + 0.02 * x[0] * x[1], -0.25 * x[1] + 0.04 * x[0] ** 2]))
    dx = ufl.Measure("dx", domain=c.mesh, metadata={"quadrature_degree": 6})
    R = TWO_PI * residual_density(c.u, c.v, c.r, c.lam, c.mu, "abaqus-nlgeom") * c.r * dx
    Rf, Kf = compile_form(R), compile_form(ufl.derivative(R, c.u, ufl.TrialFunction(c.V)))
    A = fpetsc.assemble_matrix(Kf)
    A.assemble()
    K = A.convert("dense").getDenseArray()
    U0 = c.u.x.array.copy()
    rng = np.random.default_rng(3)
    w = rng.standard_normal(len(U0)) * 1e-3
    h = 1e-4

    def R_at(U):
        c.u.x.array[:] = U
        return fem.assemble_vector(Rf).array.copy()

    fd = (R_at(U0 + h * w) - R_at(U0 - h * w)) / (2 * h)
    assert np.abs(fd - K @ w).max() <= 1e-6 * np.abs(K @ w).max()
    skew = np.abs(K - K.T).max() / np.abs(K).max()
    assert skew > 1e-3


def test_energy_paths_refuse_the_non_hyperelastic_model():
    c = OneCell()
    with pytest.raises(ValueError, match="abaqus-nlgeom"):
        energy_density(c.u, c.r, c.lam, c.mu, "abaqus-nlgeom")


# --- the FEM paths with the new kinematics -------------------------------------------------------------

NEW = ("abaqus-nlgeom", "neo-hookean-abaqus")


def small_depth_gammas(ratio, contact_size, kinematics, **kw):
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.runs.solve import run_indentation
    case = static_case(18, 9)
    return {k: run_indentation(case, StaticSettings(kinematics=k, max_depth_ratio=ratio, load_steps=1,
                                                      contact_size=contact_size, **kw)).gamma_final
            for k in ("small",) + tuple(kinematics)}


def test_new_kinematics_reduce_to_small_strain_at_small_depth():
    # Static gamma at (E2/E1, R/2h1) = (18, 9), paraboloid gap, the same mesh for all models. The finite-strain
    # terms scale with the Hertzian contact strain a/R = sqrt(2 delta/R), not with delta/2h1: at delta/2h1 = 0.01,
    # a/R = 0.047 and the models differ from small strain by ~0.6 % (measured: abaqus-nlgeom +6.46e-3,
    # neo-hookean-abaqus +6.27e-3; ours +7.2e-3 neo-Hookean, +1.34e-2 Hencky), at 0.0025 by 2.4e-3 / 2.2e-3,
    # at delta/2h1 = 1e-4 (a/R = 0.0047) by 4.5e-4 / 4.0e-4: within 1e-3 there (the test's bound). The residual
    # tolerance at 1e-4 sits above the finite-strain residual's round-off floor (~4e-10 N; F ~ 1.7e-4 N).
    g01 = small_depth_gammas(0.01, 1e-5, NEW)
    g0025 = small_depth_gammas(0.0025, 5e-6, NEW)
    g1e4 = small_depth_gammas(1e-4, 1e-6, NEW, residual_atol_factor=1e-4)
    for k in NEW:
        d01, d0025, d1e4 = (g[k] / g["small"] - 1 for g in (g01, g0025, g1e4))
        print(f"\n{k}: gamma/gamma_small - 1 = {d01:+.3e} (delta/2h1 = 0.01), {d0025:+.3e} (0.0025), "
              f"{d1e4:+.3e} (1e-4)")
        assert 0 < d01 < 0.01
        assert 0 < d0025 < 0.6 * d01          # ~ sqrt(delta): sqrt(1/4) = 0.5
        assert abs(d1e4) < 1e-3


def test_abaqus_nlgeom_static_condensed_equals_snes_and_selected_inverse_is_unsymmetric():
    # The condensed path with an LU-factorised nonsymmetric tangent solves the same equations as PETSc SNES;
    # the compliance S = (A^-1)_CC by MUMPS's selected inverse is A^-1's, not its transpose, for K != K^T.
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings, solve_load_step
    from coatimpact.runs.solve import setup_indentation, run_indentation
    case = static_case(18, 9)
    g = {sv: run_indentation(case, StaticSettings(kinematics="abaqus-nlgeom", gap="sphere", solver=sv,
                                                    contact_size=2e-5, load_steps=4, max_depth_ratio=0.3))
         for sv in ("condensed", "snes")}
    common = np.isin(g["snes"].depth, g["condensed"].depth)
    assert common.sum() >= 4
    print(f"\nabaqus-nlgeom condensed vs snes: max |rel diff gamma| "
          f"{np.abs(g['condensed'].gamma / g['snes'].gamma[common] - 1).max():.2e}")
    assert np.allclose(g["condensed"].gamma, g["snes"].gamma[common], rtol=1e-8)
    assert abs(g["condensed"].force_reaction[-1] / g["condensed"].force_contact[-1] - 1) < 1e-6
    ind = setup_indentation(case, StaticSettings(kinematics="abaqus-nlgeom", gap="sphere", contact_size=2e-5,
                                           max_depth_ratio=0.3, load_steps=1))
    _, _, _, U = solve_load_step(ind, [(np.zeros(ind.problem.ndof), 0.0)], 0.3 * case.film_thickness)
    T = ind.stepper.tangent
    assert T.factorisation == "lu" and T.S_inverse is None
    T.refresh(U)
    dense = T.solver.solve_unit(T.dofs)[T.dofs, :]
    scale = np.abs(dense).max()
    assert np.abs(T.S - dense).max() <= 1e-10 * scale
    assert np.abs(dense - dense.T).max() > 1e-3 * scale     # measured 2.7e-2


def test_abaqus_nlgeom_dynamic_condensed_equals_full_newton():
    # As tests/test_fem_core.py's check for the hyperelastic models: the same impact scalars (measured to ~1e-11)
    from coatimpact.analytic.table_a2 import table_a2_case
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.runs.solve import run_impact
    s = dict(kinematics="abaqus-nlgeom", gap="sphere", contact_size=6e-5, steps_per_contact=30, radius_safety=1.0,
             tail_factor=0.05)
    a, b = (run_impact(table_a2_case(0.6), DynamicSettings(solver=sv, **s)) for sv in ("condensed", "newton"))
    for key in ("max_depth_plate", "contact_duration", "restitution", "max_force", "total_impulse", "energy_drift"):
        assert a.scalars[key] == pytest.approx(b.scalars[key], rel=1e-6), key
    # the energy record of a model without a stored energy is the stress work: the balance closes as for Hencky
    assert a.scalars["energy_drift"] < 0.02                   # measured 5.1e-3 (Hencky 6.4e-3, HHT alpha = -0.05)
    assert np.all(np.isfinite(a.history["energy_strain"])) and a.history["energy_strain"].max() > 0


def test_stress_work_equals_the_strain_energy_of_a_hyperelastic_model():
    # The stress work int f_int . dU (trapezoidal over the steps), what an abaqus-nlgeom impact records as its
    # strain energy, against the stored energy Pi_el(U) of Hencky along the same steps.
    from coatimpact.analytic.table_a2 import table_a2_case
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.runs.solve import setup_impact
    imp = setup_impact(table_a2_case(0.6), DynamicSettings(kinematics="hencky", gap="sphere", contact_size=6e-5,
                                                     steps_per_contact=30, radius_safety=1.0))
    state = imp.initial_state()
    energy, work = [], []
    for step in range(1, 16):
        state, _ = imp.advance(state, step * imp.dt)
        energy.append(imp.strain_energy(state))
        imp.problem.hyperelastic = False
        work.append(imp.strain_energy(state))
        imp.problem.hyperelastic = True
    energy, work = np.array(energy), np.array(work)
    err = np.abs(work - energy).max() / energy.max()
    print(f"\nstress work vs Hencky strain energy over 15 steps: max rel diff {err:.2e}")
    assert err < 1e-2
    with pytest.raises(ValueError, match="abaqus-nlgeom"):
        setup_impact(table_a2_case(0.6), DynamicSettings(kinematics="abaqus-nlgeom", gap="sphere", contact_size=6e-5,
                                                   steps_per_contact=30)).problem.strain_energy(state.U)


@pytest.mark.parametrize("lam, level_index, steps", [(0.6, 2, 6), (1.3, 1, 20)])
def test_abaqus_nlgeom_condensed_steps_equal_full_newton(lam, level_index, steps):
    # The first time steps of two impacts of the lambda sweep at the quick preset's levels, by the condensed Newton
    # (LU-factorised bulk, fem.condensed) and by the full Newton ("newton": the exact monolithic tangent with the
    # contact's, no condensation, no contact line search):
    # - lambda = 0.6 on the finest mesh (h = 10 um, t_t/200), its first contact: a dozen top nodes enter the
    #   contact in one step, which the contact Newton's residual-norm search alone does not converge
    #   (fem.condensed.skew_continuation);
    # - lambda = 1.3 (V0 = 91 m/s, 45 % film strain) on the middle mesh (h = 20 um, t_t/100): from step 15 on, the
    #   bulk tangent at the current state has a negative-stiffness mode on the contact DOFs, and the refresh to it
    #   is refused (FrozenTangent.refresh).
    from coatimpact.runs.solve import setup_impact
    from coatimpact.meshing.sizing import LADDERS
    from coatimpact.verification.studies.common import contact_settings
    from coatimpact.verification.studies.lambda_sweep import sweep_case
    case = sweep_case(lam)[0]
    h, n = LADDERS["quick"].levels[level_index]
    runs = {}
    for solver in ("condensed", "newton"):
        imp = setup_impact(case, contact_settings(case, h, n, kinematics="abaqus-nlgeom", gap="sphere", solver=solver))
        state, rows = imp.initial_state(), []
        for k in range(1, steps + 1):
            state, sol = imp.advance(state, k * imp.dt)
            assert sol.residual <= imp.tolerance
            rows.append((state.s, int(np.sum(state.contact.p > 0))))
        runs[solver] = np.array(rows)
        if solver == "condensed":
            refused = imp.stepper.tangent.refused
    a, b = runs["condensed"], runs["newton"]
    assert a[-1, 1] >= 10                                     # measured 19 and 27 nodes in contact at the end
    if lam == 1.3:
        assert refused > 0                                    # measured 6
    assert np.array_equal(a[:, 1], b[:, 1])                  # the same active sets
    # each step's sphere displacement is fixed to newton_tol * V0 dt by ||R|| <= newton_tol m_s V0/dt (fem.dynamic);
    # through the HHT recursion the errors of k steps add up to at most ~k^2 times that (measured: 6e-11 V0 dt at
    # k = 6 and 4e-10 at k = 20, against the bounds 3.6e-9 and 4e-8)
    k = np.arange(1, steps + 1)
    assert np.all(np.abs(a[:, 0] - b[:, 0]) <= k**2 * imp.settings.newton_tol * imp.v0 * imp.dt)


def test_abaqus_nlgeom_impact_at_low_velocity_is_the_small_strain_impact():
    # The lambda = 0.6 case at V0 = 5 m/s (peak film strain eps ~ 0.10, 0.40 at the case's 54 m/s), quick preset's
    # coarse level (sizes from the predicted contact), exact sphere gap, Newmark (alpha = 0: no numerical damping,
    # so the balances below are exact up to the errors named there). Against the small-strain impact on the same
    # mesh and time step, which has the same discretisation errors: abaqus-nlgeom differs from it by the
    # finite-strain terms, O(eps) with an O(1) coefficient, so |relative difference| <= eps (measured 0.15 eps for
    # d_m at eps = 0.10 and 0.40, 0.12 eps for t_t, 0.09 eps for e).
    import dataclasses

    from coatimpact.analytic.table_a2 import table_a2_case
    from coatimpact.runs.solve import run_impact
    from coatimpact.fem.errors import ConvergenceError
    from coatimpact.meshing.sizing import LADDERS
    from coatimpact.verification.studies.common import contact_settings
    case = table_a2_case(0.6).with_(impact_velocity=5.0)
    level, steps = LADDERS["quick"].levels[0]
    settings = {k: contact_settings(case, level, steps, kinematics=k, gap="sphere", alpha=0.0)
                for k in ("small", "abaqus-nlgeom")}
    runs = {k: run_impact(case, s) for k, s in settings.items()}
    small, ab = runs["small"].scalars, runs["abaqus-nlgeom"].scalars
    eps = small["max_film_strain"]
    assert 0.05 < eps < 0.2
    for key in ("max_depth_plate", "contact_duration", "max_force", "restitution"):
        print(f"\n{key}: abaqus-nlgeom/small - 1 = {ab[key] / small[key] - 1:+.3e} (eps = {eps:.3f})")
        assert abs(ab[key] / small[key] - 1) <= eps, key
    assert not ab["recontact"]
    run, m = runs["abaqus-nlgeom"], case.sphere_mass
    h, dt = run.history, run.info["dt"]
    # Newmark's average acceleration keeps the sphere's momentum exactly, m_s (V0 - V_end) = int F dt (trapezoid):
    # up to the residual of each step's sphere equation, <= tol [N], i.e. (steps) tol dt in momentum
    momentum = m * (h["sphere_velocity"][0] - h["sphere_velocity"][-1])
    assert abs(momentum - np.trapezoid(h["contact_force"], h["t"])) <= len(h["t"]) * run.info[
        "newton_residual_tolerance"] * dt
    # and the discrete energy, with the work of every force by the trapezoidal rule: the stress work recorded as
    # abaqus-nlgeom's strain energy is that, the penalty energy is the exact potential, whose trapezoidal error
    # over the contact pulse of n = t_t/dt steps is O((pi/n)^2) (measured 1.3e-3, small strain 1.0e-3; bound 3.9e-3)
    total = h["energy_sphere"] + h["energy_kinetic_solid"] + h["energy_strain"] + h["energy_penalty"]
    energy_error = (np.pi / steps) ** 2
    assert np.max(np.abs(total / total[0] - 1)) <= energy_error
    # restitution: the rebound speed the energy balance leaves at the first separation, to the same error
    t_sep = ab["contact_duration"]
    solid = h["energy_kinetic_solid"] + h["energy_strain"] + h["energy_penalty"]
    e_energy2 = 1 - np.interp(t_sep, h["t"], solid) / h["energy_sphere"][0]
    assert ab["restitution"] ** 2 == pytest.approx(e_energy2, abs=energy_error)
    # a step that cannot converge raises ConvergenceError with its residuals (a short message, no form repr)
    with pytest.raises(ConvergenceError) as err:
        run_impact(case, dataclasses.replace(settings["abaqus-nlgeom"], max_newton=1))
    message = str(err.value)
    assert "did not reach" in message and "residuals" in message and len(message) < 1000
    assert "Form" not in message and "ufl" not in message.lower()


# --- the forms stay shallow enough for Python's recursion limit ----------------------------------------------

#: Frames put on the stack before the forms are compiled: a few hundred, as a deep test runner, a sweep worker or
#: a user's own call chain may hold. UFL's derivative passes recurse once per level of the expression tree
#: (about four frames a level); with the default limit of 1000 frames, what is left must cover the deepest form.
FRAMES_ALREADY_ON_THE_STACK = 300


def _with_frames_on_the_stack(n, call):
    return call() if n == 0 else _with_frames_on_the_stack(n - 1, call)


@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_every_kinematics_compiles_its_forms_under_a_deep_stack(kinematics, tmp_path):
    # The residual and tangent exactly as CoatedPlateProblem builds them (fem.problem.elastic_forms), hoop term
    # included, compiled in a fresh JIT cache folder (a warm cache would skip UFL's processing) with
    # FRAMES_ALREADY_ON_THE_STACK extra frames under the call, at Python's default recursion limit.
    import inspect
    import sys

    import ufl

    from coatimpact.fem.problem import elastic_forms
    assert sys.getrecursionlimit() >= 1000
    c = OneCell(degree=2)
    dx = ufl.Measure("dx", domain=c.mesh, metadata={"quadrature_degree": 4})
    forms = [f for f in elastic_forms(c.u, c.v, ufl.TrialFunction(c.V), c.r, c.lam, c.mu, kinematics, dx)
             if f is not None]
    options = {"cache_dir": str(tmp_path / "jit")}

    def compile_all():
        assert len(inspect.stack(0)) >= FRAMES_ALREADY_ON_THE_STACK
        return [compile_form(f, "test", kinematics, options) for f in forms]

    compiled = _with_frames_on_the_stack(FRAMES_ALREADY_ON_THE_STACK, compile_all)
    assert len(compiled) == (3 if kinematics in HYPERELASTIC else 2)


def test_a_form_too_deep_for_the_stack_raises_a_short_error(tmp_path):
    # With only ~100 frames left, compiling the deepest model's tangent fails; the error is a short RuntimeError
    # naming the form and the kinematics, with no UFL frames (and so no UFL repr) attached.
    import inspect
    import sys

    import ufl

    from coatimpact.fem.problem import elastic_forms
    c = OneCell(degree=2)
    dx = ufl.Measure("dx", domain=c.mesh, metadata={"quadrature_degree": 4})
    _, _, tangent = elastic_forms(c.u, c.v, ufl.TrialFunction(c.V), c.r, c.lam, c.mu, "abaqus-nlgeom", dx)
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(len(inspect.stack(0)) + 100)
    try:
        with pytest.raises(RuntimeError, match="tangent form of kinematics 'abaqus-nlgeom'") as err:
            compile_form(tangent, "tangent", "abaqus-nlgeom", {"cache_dir": str(tmp_path / "jit")})
    finally:
        sys.setrecursionlimit(limit)
    assert len(str(err.value)) < 300
    assert err.value.__cause__ is None and err.value.__context__ is None

"""Static indentation FEM against independent references.

Coarse presets run in CI; the `full` marked ones (make test-full) use finer meshes.
"""
import math

import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)
import dolfinx.fem

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.contact import constrained_modulus_factor, gamma1, hertz_force
from coatimpact.fem.static import CondensedLoadStep, ConvergenceError, StaticSettings
from coatimpact.runs.solve import run_indentation
from coatimpact.analytic.contact import conway_force

pytestmark = pytest.mark.fem


def hertz_block(block_size, contact_size):
    """Homogeneous block (film = plate material), R = 1 mm, delta = 0.01 mm, block L x L."""
    case = table_a1_case(block_size / 2).with_(plate_youngs_modulus=4e9, sphere_radius=1e-3)
    s = StaticSettings(max_depth_ratio=0.1, load_steps=1, outer_radius=block_size, contact_size=contact_size)
    r = run_indentation(case, s)
    return float(r.force_contact[-1] / hertz_force(case, r.depth[-1])) - 1.0, r


def test_hertz_on_a_block_extrapolated_in_block_size():
    # Truncation error of a finite block ~ c/L (measured +0.37 % at L = 20 mm, +0.18 % at 40 mm):
    # extrapolate F(L) = F_inf + c/L from L = 20 and 40 mm and compare with Hertz (0.3 %).
    e20, _ = hertz_block(20e-3, 5e-6)
    e40, r40 = hertz_block(40e-3, 5e-6)
    assert abs(e40) < 0.003
    assert abs(2 * e40 - e20) < 0.003
    assert e20 > e40 > 0  # truncation stiffens: the error decreases with L as expected
    # contact radius a = sqrt(R delta) (Hertz) within one contact element
    assert r40.contact_radius[-1] == pytest.approx(math.sqrt(1e-3 * r40.depth[-1]), abs=5e-6)


def test_contact_force_equals_bottom_reaction(record_round_trip):
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    r = run_indentation(case, StaticSettings(load_steps=4, contact_size=2e-5))
    assert np.allclose(r.force_reaction, r.force_contact, rtol=1e-7)
    # film compression at the axis on a compliant plate: positive, growing with the depth, and below
    # delta/(2h1) (the plate takes part of the depth); recorded for the run store
    ratio = r.film_compression_ratio
    assert len(ratio) == len(r.depth)
    assert np.all(ratio > 0) and np.all(np.diff(ratio) > 0)
    assert np.all(ratio < r.depth / case.film_thickness)
    rec = r.to_record()
    assert np.array_equal(rec["film_compression_ratio"], ratio)
    assert rec["max_film_strain"] == pytest.approx(ratio.max(), rel=1e-12) and ratio.max() < 0.4
    # the solver's result (fem.results.IndentationResult) goes to its record and back exactly; gamma is F/F_Conway
    assert np.array_equal(r.gamma, r.force_contact / conway_force(case, r.depth)) and rec["gamma_final"] == r.gamma[-1]
    assert np.array_equal(r.depth_midplane, r.depth + r.midplane_displacement_axis)
    record_round_trip(r)


def test_thin_layer_on_rigid_base_tends_to_constrained_modulus():
    # R/2h1 = 300, delta/2h1 = 0.05, E2/E1 = 1e4: gamma -> (1-nu1)^2/(1-2nu1) = 1.076 (thin-layer limit).
    case = table_a1_case(0.5e-3).with_(plate_youngs_modulus=4e13, sphere_radius=300 * 1e-4)
    s = StaticSettings(max_depth_ratio=0.05, load_steps=2)
    r = run_indentation(case, s)
    assert r.gamma_final == pytest.approx(constrained_modulus_factor(0.21), rel=0.01)
    # On the rigid base the film takes the whole depth (Eq. 1's assumption): at the axis the compression is
    # delta minus the penalty penetration p0 = q0/k, q0 = gamma E1' delta/(2h1) (thin layer), k = penalty E1'/h,
    # i.e. p0/delta = gamma h/(penalty 2h1) = 0.11 %, and minus the base's own indentation (~F/(2 E2' a) = 0.05 %
    # of delta at E2/E1 = 1e4): 0 < (1 - p0/delta) - compression/delta < 0.1 %.
    h = case.film_thickness / 10
    expected = 1 - r.gamma * h / (s.penalty_factor * case.film_thickness)
    deficit = expected - r.film_compression_ratio * case.film_thickness / r.depth
    assert np.all(deficit > 0) and np.all(deficit < 1e-3), deficit


def test_mesh_and_penalty_convergence_at_18_9():
    # gamma at delta/2h1 = 0.4, (E2/E1, R/2h1) = (18, 9): halving the contact element size and
    # raising the penalty tenfold change gamma by less than 0.5 % (coarse CI pair).
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    base = StaticSettings(contact_size=2e-5, load_steps=4)
    g_coarse = run_indentation(case, base).gamma_final
    g_fine = run_indentation(case, base.__class__(**{**base.as_dict(), "contact_size": 1e-5})).gamma_final
    g_stiff = run_indentation(case, base.__class__(**{**base.as_dict(), "penalty_factor": 1000.0})).gamma_final
    assert abs(g_fine / g_coarse - 1) < 0.005
    assert abs(g_stiff / g_coarse - 1) < 0.005
    # and the small-strain gamma disagrees with the paper's fit (0.996) by more than 5 %: a finding
    assert g_fine < 0.95 * gamma1(18, 9)


def test_finite_strain_models_reduce_to_small_strain_at_small_depth():
    # The finite-strain models differ from small strain by terms of the order of the contact strain
    # a/R ~ sqrt(delta/R): the difference must vanish like sqrt(delta) (measured: Hencky +1.34 % at
    # delta/2h1 = 0.01, +0.53 % at 0.0025; neo-Hookean +0.73 %, +0.29 %).
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)

    def diffs(ratio):
        g = {k: run_indentation(case, StaticSettings(kinematics=k, max_depth_ratio=ratio, load_steps=1,
                                                       contact_size=5e-6)).gamma_final
             for k in ("small", "neo-hookean", "hencky")}
        return np.array([g["neo-hookean"] / g["small"] - 1, g["hencky"] / g["small"] - 1])

    d_small, d_large = diffs(0.0025), diffs(0.01)
    assert np.all(np.abs(d_small) < 0.01)
    assert np.all(np.abs(d_small) < 0.6 * np.abs(d_large))  # sqrt(1/4) = 0.5


def test_bad_input_is_rejected_with_the_cause():
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    with pytest.raises(ValueError, match="too coarse"):
        run_indentation(case, StaticSettings(contact_size=1e-4))
    with pytest.raises(ValueError, match="kinematics"):
        StaticSettings(kinematics="plastic")
    with pytest.raises(ValueError, match="max_depth_ratio"):
        StaticSettings(max_depth_ratio=1.5)


@pytest.mark.full
def test_hertz_full_resolution():
    e40, _ = hertz_block(40e-3, 2.5e-6)
    e60, _ = hertz_block(60e-3, 2.5e-6)
    assert abs(3 * e60 - 2 * e40) < 0.001  # 1/L-extrapolated Hertz error below 0.1 %


@pytest.mark.full
def test_mesh_convergence_full():
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    g = [run_indentation(case, StaticSettings(contact_size=h, load_steps=8)).gamma_final for h in (1e-5, 5e-6)]
    assert abs(g[1] / g[0] - 1) < 0.002


def test_schur_and_snes_solvers_agree():
    # The Schur (contact-DOF) solver and the full SNES Newton solve the same discrete equations.
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    g = {sv: run_indentation(case, StaticSettings(solver=sv, contact_size=2e-5, load_steps=4)).gamma
         for sv in ("schur", "snes")}
    assert np.allclose(g["schur"], g["snes"], rtol=1e-8)
    with pytest.raises(ValueError, match="schur"):
        StaticSettings(solver="schur", kinematics="hencky")


@pytest.mark.full
def test_thin_layer_limit_full():
    case = table_a1_case(0.5e-3).with_(plate_youngs_modulus=4e13, sphere_radius=1000 * 1e-4)
    r = run_indentation(case, StaticSettings(max_depth_ratio=0.05, load_steps=2))
    assert r.gamma_final == pytest.approx(constrained_modulus_factor(0.21), rel=0.003)


def test_tighter_residual_tolerances_do_not_change_gamma():
    # Newton acceptance is on the force residual R of the discrete equilibrium. Both solvers, 100x tighter
    # tolerances (still above the ~1e-10 N round-off floor): gamma changes by < 1e-6. The Schur solver's
    # residual (evaluated by formula, R = f_c(u_C - g) - f_c(u_C)) must be the true ||K u + f_c(u)|| of the
    # field it returns, and below its tolerance.
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    base = dict(contact_size=2e-5, load_steps=4)
    true_res = []
    solve = CondensedLoadStep.solve

    def checked(self, U, depth, tol):
        out = solve(self, U, depth, tol)
        p, contact = self.indentation.problem, self.indentation.contact
        R = p.internal_force(out[3])                                   # K u, Dirichlet rows removed
        p.u.x.array[:] = out[3]
        Rc = dolfinx.fem.assemble_vector(contact.residual_form).array  # the Gauss contact of the whole field
        Rc[p.bc_dofs] = 0.0
        true_res.append((np.linalg.norm(R + Rc), out[2], tol))
        return out

    CondensedLoadStep.solve = checked
    try:
        r = run_indentation(case, StaticSettings(**base))
        tight = run_indentation(case, StaticSettings(schur_rtol=1e-12, residual_atol_factor=1e-11, **base))
    finally:
        CondensedLoadStep.solve = solve
    assert tight.gamma_final == pytest.approx(r.gamma_final, rel=1e-6)
    res = np.array(true_res)
    assert len(res) == 8 and np.all(res[:, 0] <= res[:, 2]) and np.all(res[:, 1] <= res[:, 2])
    assert np.allclose(res[:, 0], res[:, 1], rtol=0.05)            # the formula is the true residual
    tol_default = 1e-10 * conway_force(case, r.depth) + 1e-9 * conway_force(case, 0.4 * case.film_thickness)
    assert np.all(r.newton_residual <= tol_default)
    assert np.all(tight.newton_residual <= 1e-2 * tol_default)     # the tighter level was reached, not skipped
    snes = {k: run_indentation(case, StaticSettings(solver="snes", **base, **kw)).gamma_final
            for k, kw in (("default", {}), ("tight", dict(snes_rtol=1e-11, residual_atol_factor=1e-11)))}
    assert snes["tight"] == pytest.approx(snes["default"], rel=1e-6)


def test_unreachable_residual_tolerance_raises_with_diagnostics():
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    with pytest.raises(ConvergenceError, match=r"residual .* N; tolerance .* N"):
        run_indentation(case, StaticSettings(contact_size=2e-5, load_steps=1, max_depth_ratio=0.1, schur_rtol=1e-16,
                                               residual_atol_factor=0.0, max_newton=8, max_bisections=1))
    with pytest.raises(ValueError, match="schur_rtol"):
        StaticSettings(schur_rtol=0.0)

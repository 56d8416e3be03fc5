"""Dynamic impact FEM against independent references. Coarse presets (CI)."""
import math

import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)

from coatimpact.analytic.case import CoatedPlateCase, table_a1_case
from coatimpact.analytic.contact import hertz_stiffness
from coatimpact.analytic.table_a2 import table_a2_case
from coatimpact.fem.dynamic import DynamicSettings
from coatimpact.runs.solve import run_impact
from coatimpact.fem.static import ConvergenceError, StaticSettings
from coatimpact.runs.solve import run_indentation

pytestmark = pytest.mark.fem
COARSE = dict(contact_size=4e-5, steps_per_contact=100)


def restitution_from_energy(run):
    """sqrt(1 - E_solid(t_sep)/E_0): the rebound speed that energy conservation leaves to the sphere at the
    first separation, from the recorded energies (independent of the velocity history)."""
    h, t_sep = run.history, run.scalars["contact_duration"]
    solid = h["energy_kinetic_solid"] + h["energy_strain"] + h["energy_penalty"]
    return math.sqrt(1 - np.interp(t_sep, h["t"], solid) / h["energy_sphere"][0])


def test_rigid_base_limit_matches_the_conservative_ode_with_the_static_law():
    # Film on a (nearly) rigid, fixed base (lambda -> 0): the impact must follow m_s d'' = -F_static(d),
    # F_static from the static FEM of the same case; e -> 1.
    from scipy.integrate import solve_ivp
    from scipy.interpolate import PchipInterpolator
    case = table_a1_case(0.1e-3, 10.0).with_(plate_youngs_modulus=4e13)
    st = run_indentation(case, StaticSettings(max_depth_ratio=0.35, load_steps=14, contact_size=2e-5))
    F = PchipInterpolator(np.r_[0, st.depth], np.r_[0, st.force_contact])
    m = case.sphere_mass

    def separation(t, y):
        return y[0] if t > 1e-9 else 1.0
    separation.terminal, separation.direction = True, -1
    ode = solve_ivp(lambda t, y: [y[1], -F(max(y[0], 0.0)) / m], (0, 1e-4), [0, 10.0], rtol=1e-10, atol=1e-14,
                    max_step=1e-8, events=[lambda t, y: y[1], separation])
    dm, tt = ode.y_events[0][0][0], ode.t_events[1][0]
    run = run_impact(case, DynamicSettings(contact_size=2e-5, steps_per_contact=100, fixed_bottom=True,
                                             outer_radius=3e-3, alpha=0.0))
    s = run.scalars
    assert s["max_depth_plate"] == pytest.approx(dm, rel=0.005)
    assert s["contact_duration"] == pytest.approx(tt, rel=0.005)
    assert s["restitution"] == pytest.approx(1.0, abs=0.005)
    assert not s["recontact"]


def hertz_impact(contact_size, steps):
    """Low-speed impact on a homogeneous block; returns (run, quasi-static Hertz d_m, t_t)."""
    R, V0 = 1e-3, 1.0
    case = CoatedPlateCase(sphere_radius=R, sphere_density=7800.0, film_thickness=1e-4, film_youngs_modulus=4e9,
                           film_poisson_ratio=0.21, film_density=1200.0, plate_thickness=30e-3,
                           plate_youngs_modulus=4e9, plate_poisson_ratio=0.21, plate_density=1200.0,
                           impact_velocity=V0, gamma=1.0)
    dm = (5 * case.sphere_mass * V0**2 / (4 * hertz_stiffness(case))) ** 0.4
    tt = 3.2145 * dm / (1.0934 * V0)
    run = run_impact(case, DynamicSettings(contact_size=contact_size, contact_zone_radius=1.6 * math.sqrt(R * dm),
                                             outer_radius=30e-3, fixed_bottom=True, time_scale=tt,
                                             steps_per_contact=steps, plate_layers=6))
    return run, dm, tt


def test_hertz_impact_on_a_thick_block():
    # Quasi-static Hertz impact d_m = (5 m V0^2/(4 k_H))^(2/5), t_t = 2.94 d_m / V0 (3.2145 T*); within 2 %.
    run, dm, tt = hertz_impact(8e-6, 100)
    assert run.scalars["max_depth_plate"] == pytest.approx(dm, rel=0.02)
    assert run.scalars["contact_duration"] == pytest.approx(tt, rel=0.02)
    assert run.scalars["time_max_depth_plate"] == pytest.approx(tt / 2, rel=0.02)  # compression time t_c


def test_energy_and_momentum_balance_with_newmark(record_round_trip):
    settings = DynamicSettings(alpha=0.0, **COARSE)
    run = run_impact(table_a2_case(0.6), settings)
    # the solver's result (fem.results.ImpactRun): plain data, its inputs as dicts, to its record and back exactly
    assert run.settings == settings.as_dict() and run.complete and run.dofs == run.info["dofs"] > 0
    record_round_trip(run)
    h = run.history
    total = h["energy_sphere"] + h["energy_kinetic_solid"] + h["energy_strain"] + h["energy_penalty"]
    assert np.max(np.abs(total / total[0] - 1)) < 0.002
    # sphere momentum: m_s (V0 - V_end) = int F dt (trapezoid, exact for Newmark average acceleration)
    m = run.case.sphere_mass
    assert m * (h["sphere_velocity"][0] - h["sphere_velocity"][-1]) == pytest.approx(
        np.trapezoid(h["contact_force"], h["t"]), rel=1e-9)
    # the scalars at the first separation: e^2 = 1 - E_solid(t_sep)/E_0 up to the energy error (< 0.002 E_0,
    # above), and the impulse up to t_sep balances the sphere's momentum change (both interpolated in the
    # last step: an O(dt) mismatch, measured 2e-6)
    s = run.scalars
    assert not s["recontact"] and s["time_recontact"] is None
    assert s["restitution"] ** 2 == pytest.approx(restitution_from_energy(run) ** 2, abs=0.002)
    assert m * v0(run) * (1 + s["restitution"]) == pytest.approx(s["total_impulse"], rel=1e-4)
    assert s["total_impulse_run"] == pytest.approx(np.trapezoid(h["contact_force"], h["t"]), rel=1e-12)


def v0(run):
    return run.history["sphere_velocity"][0]


def test_recontact_is_flagged_and_the_scalars_are_those_of_the_first_separation():
    # A small plate (outer radius 4.5 mm, ~0.5 r_R) springs back within the tail and hits the slow
    # rebounding sphere again (lambda = 1.2, e ~ 0.18): the scalars must be those of the first contact.
    run = run_impact(table_a2_case(1.2), DynamicSettings(outer_radius=4.5e-3, tail_factor=2.0, alpha=0.0, **COARSE))
    s, h = run.scalars, run.history
    t_sep = s["contact_duration"]
    assert s["recontact"] and t_sep < s["time_recontact"] < h["t"][-1]
    assert s["max_force_recontact"] > 0.1 * s["max_force"]
    # the second hit kicks the sphere: the end-of-run e is a different number
    assert s["restitution_end"] > s["restitution"] + 0.1
    assert s["total_impulse_run"] > s["total_impulse"] * 1.1
    # e at the first separation agrees with the energy balance at t_sep; the end-of-run value does not
    e_energy = restitution_from_energy(run)
    assert s["restitution"] ** 2 == pytest.approx(e_energy ** 2, abs=0.002)
    assert abs(s["restitution_end"] ** 2 - e_energy ** 2) > 0.1
    m = run.case.sphere_mass
    assert m * v0(run) * (1 + s["restitution"]) == pytest.approx(s["total_impulse"], rel=1e-4)
    # the first contact's maxima come before the first separation, and the force is gone within 2 steps of it
    assert s["time_max_depth_plate"] < t_sep and s["time_max_force"] < t_sep
    dt = run.info["dt"]
    assert abs(s["time_separation_force"] - t_sep) < 2 * dt and 0 <= s["contact_duration_force"] - t_sep < 2 * dt


def test_time_step_and_mesh_convergence_pair():
    case = table_a2_case(0.6)
    coarse = run_impact(case, DynamicSettings(**COARSE)).scalars
    fine = run_impact(case, DynamicSettings(contact_size=2e-5, steps_per_contact=200)).scalars
    for key in ("max_depth_plate", "contact_duration", "restitution", "max_force"):
        assert fine[key] == pytest.approx(coarse[key], rel=0.005), key
    # the default setting (outer radius 2 r_R, short tail): no re-contact, so the sphere flies freely after the
    # first separation and e there equals the end-of-run e (up to the force of the separation step, ~1e-5)
    for s in (coarse, fine):
        assert not s["recontact"] and s["time_recontact"] is None and s["max_force_recontact"] == 0.0
        assert s["restitution"] == pytest.approx(s["restitution_end"], rel=1e-4)


def test_schur_and_newton_solvers_agree():
    case = table_a2_case(0.6)
    s = dict(contact_size=4e-5, steps_per_contact=40)
    a = run_impact(case, DynamicSettings(solver="schur", **s)).scalars
    b = run_impact(case, DynamicSettings(solver="newton", **s)).scalars
    for key in ("max_depth_plate", "contact_duration", "restitution"):
        assert a[key] == pytest.approx(b[key], rel=1e-9)


def tolerance_pair(case, **settings):
    """Scalars and histories at the default Newton tolerance and at 100x tighter ones."""
    a = run_impact(case, DynamicSettings(**settings))
    b = run_impact(case, DynamicSettings(newton_tol=1e-12, newton_atol_factor=1e-14, **settings))
    return a, b


def check_tolerance_pair(a, b):
    for key in ("max_depth_plate", "contact_duration", "restitution", "max_force"):
        assert b.scalars[key] == pytest.approx(a.scalars[key], rel=1e-6), key
    # every step met its criterion; the tighter one really is 100x tighter and was reached (above round-off)
    ta, tb = a.info["newton_residual_tolerance"], b.info["newton_residual_tolerance"]
    assert tb == pytest.approx(1e-2 * ta, rel=1e-12)
    assert np.max(a.history["newton_residual"]) <= ta and np.max(b.history["newton_residual"]) <= tb
    assert a.info["newton_residual_reference"] == pytest.approx(a.case.sphere_mass * v0(a) / a.info["dt"])


def test_tighter_newton_tolerance_does_not_change_the_impact_schur():
    check_tolerance_pair(*tolerance_pair(table_a2_case(0.6), **COARSE))


def test_tighter_newton_tolerance_does_not_change_the_impact_newton_finite_strain():
    # the full Newton path (neo-Hookean, exact sphere gap), coarsest mesh and time step that run, short tail
    # (solver 'newton' named: finite strain defaults to the condensed solver, tests/test_fem_core.py)
    a, b = tolerance_pair(table_a2_case(0.6), kinematics="neo-hookean", gap="sphere", contact_size=6e-5,
                          steps_per_contact=30, radius_safety=1.0, tail_factor=0.05, solver="newton")
    assert a.info["solver"] == "newton"
    check_tolerance_pair(a, b)
    assert np.mean(b.history["newton_iterations"][1:]) > np.mean(a.history["newton_iterations"][1:])


def test_larger_outer_radius_does_not_change_the_impact():
    case = table_a2_case(0.6)
    a = run_impact(case, DynamicSettings(radius_safety=1.2, **COARSE)).scalars
    b = run_impact(case, DynamicSettings(radius_safety=3.0, **COARSE)).scalars
    for key in ("max_depth_plate", "contact_duration", "restitution"):
        assert a[key] == pytest.approx(b[key], rel=1e-3), key


def test_bad_input_and_divergence_keep_the_partial_history(record_round_trip):
    case = table_a2_case(0.6)
    with pytest.raises(ValueError, match="steps_per_contact"):
        DynamicSettings(steps_per_contact=5)
    with pytest.raises(ValueError, match="too coarse"):
        run_impact(case, DynamicSettings(contact_size=1e-4))
    with pytest.raises(ValueError, match="time step"):
        run_impact(case, DynamicSettings(contact_size=4e-5, time_step=1e-6))
    kept = []
    with pytest.raises(ConvergenceError, match="diverged"):
        run_impact(case, DynamicSettings(solver="newton", max_newton=1, contact_size=4e-5, steps_per_contact=40),
                     on_partial=kept.append)
    assert kept and not kept[0].complete and len(kept[0].history["t"]) >= 1 and kept[0].scalars is None
    assert record_round_trip(kept[-1]).complete is False
    # an unreachable residual tolerance (below the ~1e-9 N round-off floor) fails with the residuals in the message
    with pytest.raises(ConvergenceError, match=r"schur.*did not reach \|\|R\|\| <= .* N in 6 iterations: residuals"):
        run_impact(case, DynamicSettings(newton_tol=1e-16, newton_atol_factor=0.0, max_newton=6, **COARSE))
    with pytest.raises(ValueError, match="newton_tol"):
        DynamicSettings(newton_tol=0.0)


@pytest.mark.full
def test_convergence_pair_at_default_resolution():
    case = table_a2_case(1.2)
    a = run_impact(case, DynamicSettings(contact_size=2e-5, steps_per_contact=200)).scalars
    b = run_impact(case, DynamicSettings(contact_size=1e-5, steps_per_contact=400)).scalars
    for key in ("max_depth_plate", "contact_duration", "restitution", "max_force"):
        assert b[key] == pytest.approx(a[key], rel=0.004), key


@pytest.mark.full
def test_hertz_impact_full():
    run, dm, tt = hertz_impact(4e-6, 300)
    assert run.scalars["max_depth_plate"] == pytest.approx(dm, rel=0.01)
    assert run.scalars["contact_duration"] == pytest.approx(tt, rel=0.01)


# --- the faster paths against the reference paths, computed here ----------------------------------------------

HISTORY_COMPARED = ("sphere_displacement", "sphere_velocity", "contact_force", "top_displacement_axis",
                    "midplane_displacement_axis", "energy_kinetic_solid", "energy_strain", "energy_penalty")


def test_linear_steps_carrying_the_mass_products_equal_the_three_product_steps(monkeypatch):
    # small strain + schur: the states carry (M U, M V, M A) and f_int follows from the step's load (one sparse
    # product per step); the reference computes M U_pred, K U and M V by products (the unaccelerated path)
    from coatimpact.fem.dynamic import Impact
    case, s = table_a2_case(0.6), DynamicSettings(contact_size=4e-5, steps_per_contact=60)
    fast = run_impact(case, s)
    monkeypatch.setattr(Impact, "TRACK_MASS", False)
    ref = run_impact(case, s)
    assert len(fast.history["t"]) == len(ref.history["t"])
    for key in HISTORY_COMPARED:
        a, b = fast.history[key], ref.history[key]
        assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(b)), key
    for key in ("max_depth_plate", "contact_duration", "restitution", "max_force", "energy_drift"):
        assert fast.scalars[key] == pytest.approx(ref.scalars[key], rel=1e-9), key


def test_reduced_contact_newton_direction_equals_the_full_solve():
    # the nodal contact tangent vanishes off the penetrating nodes: the direction from the reduced system equals
    # the one from the full dense system, with and without the sphere row
    from coatimpact.fem.condensed import SphereEquation, newton_direction, reduced_direction
    from coatimpact.fem.contact import ContactEval, NodalTangent
    rng = np.random.default_rng(3)
    nodes, n = 9, 18                                      # two DOFs (u_r, u_z) per node
    partner = np.arange(n) ^ 1
    active = np.repeat(rng.random(nodes) < 0.5, 2)
    active[:2] = True
    diag = np.where(active, rng.random(n) + 0.5, 0.0)
    off = np.where(active, 0.1 * rng.random(n), 0.0)
    off[partner] = off                                     # a symmetric 2x2 block per node
    fs = np.where(active, rng.random(n), 0.0)
    B = rng.random((n, n))
    S = B @ B.T + n * np.eye(n)
    K = NodalTangent(diag, partner, off)
    ev = ContactEval(f=np.zeros(n), K=K, F=1.0, energy=0.0, p=None, fs=fs, Fs=float(fs.sum()))
    g, q, c = rng.standard_normal(n), 0.3, 0.95
    sphere = SphereEquation(mass=2.0, s_pred=0.0, c=c, alpha_force=0.0)
    J = np.zeros((n + 1, n + 1))
    J[:n, :n] = np.eye(n) + c * S @ K.csr().toarray()
    J[:n, n], J[n, :n], J[n, n] = c * S @ fs, c * fs, sphere.mass + c * ev.Fs
    full = np.linalg.solve(J, -np.r_[g, q])
    reduced = reduced_direction(ev, S, c, g, q, sphere)
    assert reduced is not None
    np.testing.assert_allclose(reduced, full, rtol=1e-12, atol=1e-14 * np.max(np.abs(full)))
    np.testing.assert_allclose(newton_direction(ev, S, c, g, q, sphere), full, rtol=1e-12,
                               atol=1e-14 * np.max(np.abs(full)))
    full0 = np.linalg.solve(J[:n, :n], -g)                 # no sphere (a static step)
    np.testing.assert_allclose(reduced_direction(ev, S, c, g, 0.0, None)[:n], full0, rtol=1e-12,
                               atol=1e-14 * np.max(np.abs(full0)))


def test_small_strain_paraboloid_penetration_without_jets_equals_the_jets():
    from coatimpact.fem.contact import Jet, NodalContact, penetration
    rng = np.random.default_rng(5)
    r, R = np.linspace(0, 1e-4, 12), 1e-3
    uz, ur, s = -1e-6 * rng.random(12), 1e-7 * rng.random(12), 2e-6
    fast = NodalContact(r, np.ones(12), R, 1.0, "paraboloid", False).penetration(ur, uz, s)
    X, W = Jet.variables(r, uz + s, active_X=False)
    p = penetration(X, W, R, "paraboloid", Jet.sqrt)
    for a, b in zip(fast, (p.v, *p.g, *p.h)):
        np.testing.assert_allclose(a, b, rtol=1e-15, atol=1e-22)

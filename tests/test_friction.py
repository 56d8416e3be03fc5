"""Coulomb friction of the sphere on the top surface, mu = 0.01 in the paper's Abaqus runs.

The nodal stick/slip return map (`fem.friction`) against a hand computation, its consistent tangent against
finite differences, the history (commit) of a load step, mu = 0 against the frictionless contact (bitwise), and
in the static solver: mu = 0 is today's path, global equilibrium with friction (bottom reaction = the force on the
sphere), the Coulomb bound at every node, and the settings that cannot carry friction refused.
"""
import numpy as np
import pytest

from coatimpact.fem.contact import ContactDofs, NodalContact
from coatimpact.fem.friction import FrictionalNodalContact

R, K = 1e-3, 1e12                     # sphere radius [m], normal penalty [Pa/m]
RADII = np.array([0.0, 1e-5, 2e-5, 3e-5, 4e-5])
WEIGHTS = np.array([0.0, 2e-10, 4e-10, 6e-10, 8e-10])   # w_i [m^2]
DEPTH = 1.5e-6                        # sphere depth s [m]: every node but the axis one penetrates
GAMMA = 1e-7                          # allowable elastic slip gamma_c [m] (Abaqus: 0.005 x a 20 um contact element)


def random_state(dofs, rng):
    return state(dofs, rng.uniform(-3e-7, 3e-7, 5), rng.uniform(-1.5e-7, -0.5e-7, 5))


def contact(gap="paraboloid", finite=True, mu=0.1, elastic_slip=GAMMA):
    n = len(RADII)
    node_dofs = np.arange(2 * n).reshape(n, 2)
    dofs = ContactDofs(node_dofs, True, np.array([0]))          # the axis node's u_r is fixed
    base = NodalContact(RADII, WEIGHTS, R, K, gap, finite, dofs)
    return FrictionalNodalContact(base, mu, elastic_slip), base, dofs


def state(dofs, ur, uz):
    return np.where(dofs.comp == 0, ur[dofs.node], uz[dofs.node])


def hand_paraboloid_small(ur, uz, s, ur0, slip0, mu):
    """numpy by hand: small strain, vertical gap p = W - r^2/(2R), n = e_z, t = e_r; Abaqus's penalty friction:
    stick (shear = mu p g / gamma_c) while |g| <= gamma_c, else slip (shear = mu p sign g)."""
    W = uz + s
    p = W - RADII**2 / (2 * R)
    fN = K * WEIGHTS * np.maximum(p, 0)
    g = (ur - ur0) + slip0                                  # t = (1, 0): g = du_r + e
    stick = np.abs(g) <= GAMMA
    fT = np.where(stick, mu * fN * g / GAMMA, mu * fN * np.sign(g))
    return fN, fT, stick


def test_return_map_against_hand_computation():
    fc, base, dofs = contact("paraboloid", finite=False, mu=0.1)
    assert np.allclose(fc.t, [[1.0] * 5, [0.0] * 5])       # small strain, vertical gap: t = e_r
    s = DEPTH
    # history of a previous step, then the trial state: nodes 1, 2 stick, 3 slips outward, 4 slips inward, 0 (axis)
    # carries no weight; gamma_c = 1e-7 m is the elastic slip
    fc.slip = np.array([0.0, 1e-9, -2e-9, 0.0, 0.0])
    fc.ur0 = np.array([0.0, 1e-8, 0.0, 0.0, 0.0])
    ur = np.array([0.0, 3e-8, 0.0, 5e-7, -5e-7])
    uz = np.array([0.0, -1e-7, -1e-7, -1.2e-7, -1.3e-7])
    ev = fc.evaluate(state(dofs, ur, uz), s)
    fN, fT, stick = hand_paraboloid_small(ur, uz, s, fc.ur0, fc.slip, 0.1)
    assert list(stick[1:]) == [True, True, False, False] and np.all(fN[1:] > 0)
    expect_r, expect_z = fT, fN                              # f = f_N n + f_T t, n = e_z, t = e_r
    f_hand = np.where(dofs.comp == 0, expect_r[dofs.node], expect_z[dofs.node])
    assert np.allclose(ev.f, f_hand, rtol=1e-13, atol=1e-13 * np.abs(f_hand).max())
    assert ev.F == pytest.approx(np.sum(fN), rel=1e-13)
    assert np.all(np.abs(fT) <= 0.1 * fN * (1 + 1e-14))


@pytest.mark.parametrize("elastic_slip", [1e-9, 1e-5])          # every penetrating node slips / sticks
@pytest.mark.parametrize("gap, finite", [("paraboloid", False), ("paraboloid", True), ("sphere", True)])
def test_tangent_is_the_derivative_of_the_forces(gap, finite, elastic_slip):
    fc, base, dofs = contact(gap, finite=finite, mu=0.1, elastic_slip=elastic_slip)
    s = DEPTH
    rng = np.random.default_rng(7)
    ur = rng.uniform(-3e-7, 3e-7, 5)
    uz = rng.uniform(-1.5e-7, -0.5e-7, 5)
    fc.commit(state(dofs, 0.3 * ur, 0.8 * uz), 0.8 * s)      # some history: a previous converged step
    w = state(dofs, ur, uz)
    ev = fc.evaluate(w, s)
    K_an = ev.K.csr().toarray()
    h = 1e-13
    K_fd = np.empty_like(K_an)
    for j in range(len(w)):
        e = np.zeros(len(w))
        e[j] = h
        K_fd[:, j] = (fc.evaluate(w + e, s, tangent=False).f - fc.evaluate(w - e, s, tangent=False).f) / (2 * h)
    assert np.allclose(K_an, K_fd, rtol=1e-5, atol=1e-6 * np.abs(K_an).max())
    fs_fd = (fc.evaluate(w, s + h, tangent=False).f - fc.evaluate(w, s - h, tangent=False).f) / (2 * h)
    assert np.allclose(ev.fs, fs_fd, rtol=1e-5, atol=1e-6 * np.abs(ev.fs).max())
    fr = fc.friction(ur, uz, s)
    active = fr["fN"] > 0
    assert active.sum() == 4
    assert np.all(fr["stick"][active]) if elastic_slip > 1e-6 else not np.any(fr["stick"][active])
    assert np.abs(K_an - K_an.T).max() > 1e-6 * np.abs(K_an).max()     # the shear follows the normal force


def test_commit_keeps_the_force_of_the_accepted_state():
    # the history reproduces the accepted step's tangential forces f_T (stick and slip nodes alike); the tangent t
    # moves to the accepted state, so a second commit there changes nothing
    fc, base, dofs = contact("sphere", finite=True, mu=0.2)
    fc.slip[0] = 0.5 * GAMMA                                 # the axis node is out of contact: forgotten
    rng = np.random.default_rng(1)
    w = random_state(dofs, rng)
    ur, uz = dofs.node_displacements(w)
    fr = fc.commit(w, DEPTH)
    assert np.any(fr["stick"][1:]) and np.any(~fr["stick"][1:]) and fr["fN"][0] == 0 and fc.slip[0] == 0
    assert np.all(np.abs(fc.slip) <= GAMMA)
    again = fc.friction(ur, uz, DEPTH)
    assert np.allclose(again["fT"], fr["fT"], rtol=1e-12, atol=1e-12 * np.abs(fr["fT"]).max())
    assert np.allclose(fc.t, fc.tangent_direction(ur, uz, DEPTH), rtol=0, atol=1e-15)
    before = fc.evaluate(w, DEPTH, tangent=False).f
    fc.commit(w, DEPTH)
    assert np.allclose(fc.evaluate(w, DEPTH, tangent=False).f, before, rtol=1e-12, atol=1e-12 * np.abs(before).max())
    # n . t = 0: the friction force is tangential to the sphere
    _, dX, dW = base.penetration(ur, uz, DEPTH, order=1)
    assert np.allclose(fc.t[0] * dX + fc.t[1] * dW, 0.0, atol=1e-15)


@pytest.mark.parametrize("gap, finite", [("paraboloid", False), ("sphere", True)])
def test_zero_friction_is_the_frictionless_contact_bitwise(gap, finite):
    fc, base, dofs = contact(gap, finite=finite, mu=0.0)
    rng = np.random.default_rng(2)
    for _ in range(5):
        w = random_state(dofs, rng)
        a, b = fc.evaluate(w, DEPTH), base.evaluate(w, DEPTH)
        assert np.array_equal(a.f, b.f) and a.F == b.F
        assert np.array_equal(a.K.csr().toarray(), b.K.csr().toarray())
        fc.commit(w, DEPTH)


# --- in the static solver ------------------------------------------------------------------------------------

@pytest.mark.fem
def test_zero_friction_gives_todays_static_results_exactly(monkeypatch):
    # friction = 0 (the default) takes today's code path: no frictional contact object, the same contact DOFs,
    # bitwise the same gamma. The condensed solvers' "auto" back-substitution chooses between solves and stored
    # columns by measured time, which moves gamma by up to ~1e-13 (schur) / ~1e-9 (condensed) from one run to
    # the next (so does the code before friction, measured); the test pins it to "solve" to compare bitwise.
    import functools
    import coatimpact.fem.static as static
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.runs.solve import setup_indentation, run_indentation
    monkeypatch.setattr(static, "FrozenTangent", functools.partial(static.FrozenTangent, back_substitution="solve"))
    case = static_case(18, 9)
    for kw in (dict(), dict(contact="nodal"), dict(kinematics="neo-hookean", gap="sphere", contact="nodal")):
        base = StaticSettings(contact_size=2e-5, load_steps=3, max_depth_ratio=0.3, **kw)
        zero = StaticSettings(contact_size=2e-5, load_steps=3, max_depth_ratio=0.3, friction=0.0, **kw)
        a, b = run_indentation(case, base), run_indentation(case, zero)
        assert np.array_equal(a.gamma, b.gamma) and np.array_equal(a.force_reaction, b.force_reaction)
        ind = setup_indentation(case, zero)
        assert not isinstance(ind.contact, FrictionalNodalContact)
        assert np.array_equal(ind.dofs.dofs, setup_indentation(case, base).dofs.dofs)


@pytest.mark.fem
def test_forced_zero_friction_path_equals_frictionless_to_the_solver_tolerance(monkeypatch):
    # The frictional contact object itself with mu = 0 (history, commits, the residual-merit contact Newton):
    # the same gamma as the frictionless run to the solver tolerance.
    import coatimpact.fem.static as static
    from coatimpact.calibration.cases import static_case
    from coatimpact.runs.solve import run_indentation
    case = static_case(18, 9)
    s = static.StaticSettings(kinematics="neo-hookean", gap="sphere", contact="nodal", contact_size=2e-5,
                              load_steps=3, max_depth_ratio=0.3)
    ref = run_indentation(case, s)
    made = []

    def frictional(*args, **kw):
        base = NodalContact(*args, **kw)
        if base.dofs is None:
            return base
        made.append(FrictionalNodalContact(base, 0.0, 1e-7))
        return made[-1]

    monkeypatch.setattr(static, "NodalContact", frictional)
    got = run_indentation(case, s)
    assert len(made) == 1 and made[0].commits == 3
    print(f"\nforced mu = 0 path vs frictionless: max |rel diff gamma| {np.abs(got.gamma / ref.gamma - 1).max():.1e}")
    assert np.allclose(got.gamma, ref.gamma, rtol=1e-8)


@pytest.mark.fem
@pytest.mark.parametrize("kinematics, gap", [("small", "paraboloid"), ("neo-hookean", "sphere")])
def test_friction_keeps_global_equilibrium_and_the_coulomb_bound(kinematics, gap):
    # The bottom reaction balances the force on the sphere, friction's vertical part included; every node's
    # tangential force is within mu f_N, and at mu = 0.01 most contact nodes slip.
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings, solve_load_step
    from coatimpact.runs.solve import setup_indentation, run_indentation
    case = static_case(18, 9)
    s = StaticSettings(kinematics=kinematics, gap=gap, contact="nodal", friction=0.01, contact_size=2e-5,
                       load_steps=4, max_depth_ratio=0.4)
    r = run_indentation(case, s)
    assert np.allclose(r.force_reaction, r.force_contact, rtol=1e-6)
    ind = setup_indentation(case, s)
    states = [(np.zeros(ind.problem.ndof), 0.0)]
    for target in s.max_depth(case) * np.arange(1, 5) / 4:
        depth, _, _, U = solve_load_step(ind, states, target)
        w = U[ind.dofs.dofs]
        fr = ind.contact.friction(*ind.dofs.node_displacements(w), depth)
        # the return map clips |phi| <= 1, so |f_T| = |(mu f_N) phi| <= mu f_N holds in floating point too, given
        # f_N >= 0 (no negative lumped weight, the axis node's included)
        assert np.all(fr["fN"] >= 0)
        assert np.all(np.abs(fr["fT"]) <= 0.01 * fr["fN"] * (1 + 1e-12))
        fc = ind.measure(U, depth)["fc"]          # as solve_indentation: measured, then committed
        ind.contact.commit(w, depth)
        states = [states[-1], (U, depth)]
    active = fr["fN"] > 0
    assert np.sum(~fr["stick"] & active) > 0.5 * np.sum(active)
    assert fc == pytest.approx(r.force_contact[-1], rel=1e-7)


def test_settings_that_cannot_carry_friction_are_refused():
    from coatimpact.fem.static import StaticSettings
    with pytest.raises(ValueError, match="friction"):
        StaticSettings(friction=0.01)                               # the Gauss-point contact
    with pytest.raises(ValueError, match="friction"):
        StaticSettings(friction=0.01, contact="gauss", solver="snes")
    with pytest.raises(ValueError, match="snes"):
        StaticSettings(friction=0.01, contact="nodal", solver="snes")
    with pytest.raises(ValueError, match="friction"):
        StaticSettings(friction=-0.1, contact="nodal")
    assert StaticSettings(friction=0.01, contact="nodal").step_solver == "schur"


@pytest.mark.fem
def test_friction_effect_on_gamma_is_small_and_linear_in_mu():
    # At (18, 9), neo-Hookean/sphere, 20 um contact elements, 6 load steps (measured: gamma 1.065102 at mu = 0,
    # +1.232e-3 at mu = 0.01, +2.421e-3 at 0.02; the elastic slip fraction 0.0005 instead of Abaqus's 0.005:
    # +1.231e-3): nearly every contact node slips, so the shear is mu p and its effect is linear in mu.
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.runs.solve import run_indentation
    g = {mu: run_indentation(static_case(18, 9), StaticSettings(kinematics="neo-hookean", gap="sphere",
                                                                   contact="nodal", friction=mu, contact_size=2e-5,
                                                                   load_steps=6, max_depth_ratio=0.4)).gamma_final
         for mu in (0.0, 0.01, 0.02)}
    e1, e2 = g[0.01] / g[0.0] - 1, g[0.02] / g[0.0] - 1
    print(f"\nfriction effect on gamma at (18, 9), neo-hookean/sphere: mu = 0.01 {e1:+.3e}, mu = 0.02 {e2:+.3e}")
    assert 0 < e1 < 5e-3
    assert e2 == pytest.approx(2 * e1, rel=0.05)


# --- the impact (fem.dynamic): one impact with the paper's mu = 0.01 --------------------------------------------

def friction_impacts(solvers, mu, kinematics="small", gap="paraboloid"):
    from coatimpact.analytic.table_a2 import table_a2_case
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.runs.solve import run_impact
    s = dict(contact_size=6e-5, steps_per_contact=30, radius_safety=1.0, tail_factor=0.05, kinematics=kinematics,
             gap=gap)
    return {sv: run_impact(table_a2_case(0.6), DynamicSettings(solver=sv, friction=mu, **s)) for sv in solvers}


@pytest.mark.fem
@pytest.mark.parametrize("kinematics, gap", [("small", "paraboloid"), ("neo-hookean", "sphere")])
def test_impact_with_friction_full_newton_equals_condensed_and_stays_within_mu(kinematics, gap):
    # The same frictional step equations solved by the condensed contact Newton (residual merit, the nonsymmetric
    # friction tangent) and by the full Newton reference (the exact tangent refactorised every iteration) give the
    # same impact to the solver tolerance; friction with mu = 0.01 moves d_m, t_t and e by more than round-off and
    # by less than mu (the tangential force is at most mu times the normal one).
    fr = friction_impacts(("condensed", "newton"), 0.01, kinematics, gap)
    ref = friction_impacts(("condensed",), 0.0, kinematics, gap)["condensed"]
    a, b = fr["condensed"], fr["newton"]
    for key in ("max_depth_plate", "contact_duration", "restitution", "max_force", "total_impulse"):
        assert a.scalars[key] == pytest.approx(b.scalars[key], rel=1e-6), key
    changes = {k: a.scalars[k] / ref.scalars[k] - 1 for k in ("max_depth_plate", "contact_duration", "restitution")}
    print(f"\nmu = 0.01 against frictionless (coarse impact, lambda = 0.6, {kinematics}): "
          + ", ".join(f"{k} {100 * v:+.4f} %" for k, v in changes.items()))
    assert max(abs(v) for v in changes.values()) > 1e-6
    assert all(abs(v) < 0.01 for v in changes.values())

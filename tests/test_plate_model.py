"""The unified model on Mindlin's plate (analytic.plate_response, analytic.unified_plate) against closed forms, its
own limits and the dynamic FEM.

Independent references: uniaxial strain of a thin layer and Boussinesq's half-space (the static layer, P3); Zener's
plate velocity alpha F of Eq. (5) (the plate kernel, P2); the laterally constrained film (the film's tractions, 4)
and Mindlin's bare plate (the laminate without a film); energy conservation of the rigid plate; Zener's Eq. (4)
solved by analytic.unified (the Kirchhoff limit); the dynamic FEM of the coated plate under a load step
(fem.plate_kernel.coated_step_response) with the static FEM of the film on the calibration substrate
(fem.plate_kernel.static_film_compression), and the committed dynamic FEM table (analytic/data/model_errors.json).
"""
import json
import math

import numpy as np
import pytest

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.plate import bending_stiffness_exact, zener_alpha
from coatimpact.analytic.plate_response import (CALIBRATION_SUBSTRATE_DEPTH_RATIO, CALIBRATION_SUBSTRATE_FACTOR,
                                                bare, film_responses, film_tractions, layer_axis_compliance,
                                                mindlin_step_response, tabulated_step_response)
from coatimpact.analytic.unified import conservative_max_depth, solve_unified
from coatimpact.analytic.unified_plate import PlateModelSettings, solve_unified_plate

E2, NU2 = 72e9, 0.21
LAME = E2 * NU2 / ((1 + NU2) * (1 - 2 * NU2)), E2 / (2 * (1 + NU2))
#: The worst case of the lambda sweep (lambda = 1.3, h2 = 0.22 mm, V0 = 91.2 m/s) and a Fig. 12 case.
THIN_FAST = table_a1_case(0.22e-3, 91.2)
FIG12 = table_a1_case(0.3e-3, 3.84, film_youngs_modulus=6e9)


def alpha_exact(case):
    """Zener's alpha of Eq. (5) with the bonded film and plate's exact bending stiffness (the plate model's D)."""
    return zener_alpha(case, bending_stiffness_exact(case))


def test_thin_layer_compresses_in_uniaxial_strain():
    # H << a: u_z(top) = p0 H / (lambda + 2 mu), p0 = 2F/(pi a^2) the parabolic load's centre pressure
    a, H = 0.3e-3, 3e-6
    w = layer_axis_compliance(a, H, E2, NU2)[0]
    assert w / (2.0 / (math.pi * a * a) * H / (LAME[0] + 2 * LAME[1])) == pytest.approx(1.0, abs=1e-3)


def test_thick_layer_is_boussinesq_half_space():
    # H >> a: w(0) = 2 (1 - nu^2)/E int_0^a p dr = 2 (1 - nu^2)/E p0 (2a/3) (Boussinesq); the rigid base at H = 1000 a
    # stiffens it by O(a/H)
    a = 0.3e-3
    p0 = 2.0 / (math.pi * a * a)
    w = layer_axis_compliance(a, 1000 * a, E2, NU2)[0]
    assert w / (2 * (1 - NU2**2) / E2 * p0 * 2 * a / 3) == pytest.approx(1.0, abs=1e-3)


def test_kirchhoff_kernel_of_a_small_load_is_zeners_plate():
    # Zener (Eq. 5): an infinite Kirchhoff plate under a point force moves as U = alpha F t (D: the exact two-layer one)
    t = (np.arange(2000) + 0.5) * 1e-8
    H = mindlin_step_response(FIG12, 1e-6, 1e-8, 2000, shear=False, wavenumbers=2400)
    assert np.max(np.abs(H / (alpha_exact(FIG12) * t) - 1)) < 1e-3


def test_mindlin_plate_moves_at_zeners_velocity_at_long_times():
    # shear and rotary inertia change the early response; at t >> 2h2/c the velocity tends to alpha F (Eq. 5)
    case = table_a1_case(0.15e-3, 1.0)
    H = mindlin_step_response(case, 1e-4, 1e-6, 400, wavenumbers=2400)
    assert (H[399] - H[199]) / 200e-6 / alpha_exact(case) == pytest.approx(1.0, abs=2e-3)


@pytest.mark.parametrize("load_radius", ["following", "maximum"])
@pytest.mark.parametrize("steps", [400, 800])
def test_rigid_plate_conserves_energy(steps, load_radius):
    # no plate response, no split: the law alone, e = 1, whatever the load radius does; velocity Verlet's energy error
    # and so 1 - e and the d_m error are O(dt^2) (bounds that scale so)
    u = solve_unified_plate(FIG12, PlateModelSettings(plate="rigid", steps_per_contact=steps, load_radius=load_radius))
    assert u.restitution == pytest.approx(1.0, abs=1e-6 * (400 / steps) ** 2)
    assert u.max_depth_si / conservative_max_depth(FIG12) - 1 == pytest.approx(0.0, abs=1e-5 * (400 / steps) ** 2)


def test_kirchhoff_plate_without_split_is_zeners_equation():
    # the convolution with Kirchhoff's kernel is Zener's Eq. (4) with the same alpha (Eq. 5, the exact D); what is left
    # is the load's finite radius
    k = solve_unified_plate(FIG12, PlateModelSettings(plate="kirchhoff", compliance_split=False))
    z = solve_unified(FIG12, alpha=alpha_exact(FIG12))
    for name in ("max_depth_si", "contact_duration_si", "max_force_si"):
        assert getattr(k, name) / getattr(z, name) == pytest.approx(1.0, abs=2e-3), name
    assert k.restitution == pytest.approx(z.restitution, abs=1e-3)


def test_a_stiffening_plate_approaches_the_law_on_a_rigid_base():
    # E2 -> infinity through the FEM table and the compliance split (not the rigid switch): every plate compliance
    # and the law's calibration substrate vanish (the law, at the same E2/E1, is the same in both), so the unified
    # model tends to the rigid plate's solution; the gap shrinks at least twofold per decade of E2 (Zener's plate
    # compliance goes as E2^(-1/2), the local ones as 1/E2) and is below 0.2 % at 10^4 E2.
    gaps = []
    for factor in (10.0, 100.0, 1000.0, 10000.0):
        case = FIG12.with_(plate_youngs_modulus=FIG12.plate_youngs_modulus * factor)
        u, rigid = solve_unified_plate(case), solve_unified_plate(case, PlateModelSettings(plate="rigid"))
        assert u.plate == "table"
        gaps.append(max([abs(getattr(u, k) / getattr(rigid, k) - 1) for k in
                         ("max_depth_si", "contact_duration_si", "max_force_si")] + [abs(u.restitution - rigid.restitution)]))
    assert all(b < 0.5 * a for a, b in zip(gaps, gaps[1:])), gaps
    assert gaps[-1] < 2e-3, gaps


def test_a_long_contact_on_a_thin_plate_approaches_zeners_plate():
    # V0 -> 0 on the Fig. 12 plate: the contact lasts ever more plate transit times (t_t c2/2h2) and its radius
    # shrinks against the plate (a/2h2), where Zener's point force on Kirchhoff's plate
    # (Eq. 4, analytic.unified with the exact D) holds: the unified model on the FEM table tends to it, d_m's gap
    # shrinking with V0, every gap below 0.1 % at the slowest.
    gaps = []
    for v0 in (3.84, 0.4, 0.04, 0.004, 0.0004):
        case = FIG12.with_(impact_velocity=v0)
        u, z = solve_unified_plate(case), solve_unified(case, alpha=alpha_exact(case))
        assert u.plate == "table"
        gaps.append([abs(getattr(u, k) / getattr(z, k) - 1) for k in
                     ("max_depth_si", "contact_duration_si", "max_force_si")] + [abs(u.restitution - z.restitution)])
    depth_gaps = [g[0] for g in gaps]
    assert all(b < a for a, b in zip(depth_gaps, depth_gaps[1:])), depth_gaps
    assert max(gaps[-1]) < 1e-3, gaps[-1]


def test_converged_in_time_step_and_wavenumbers():
    fine = solve_unified_plate(THIN_FAST, PlateModelSettings(steps_per_contact=1600, wavenumbers=2400,
                                                             radius_iterations=4))
    u = solve_unified_plate(THIN_FAST)
    for name in ("max_depth_si", "contact_duration_si", "max_force_si"):
        assert getattr(u, name) / getattr(fine, name) == pytest.approx(1.0, abs=1e-3), name
    assert u.restitution == pytest.approx(fine.restitution, abs=1e-4)


def test_a_constant_radius_rule_makes_the_following_load_the_fixed_one(monkeypatch):
    # (M3') with the radius rule replaced by a constant a0, the largest of the K radii at a0 and every radius on one
    # wavenumber grid: the whole force sits on a0 at every step (G_K = F, the other G_k = 0), which is the
    # fixed-radius model (one radius, w = sum_j H(t_n - t_{j-1/2}) dF_j) to round-off: the first pass's forces agree
    # to 1e-15; each later pass's dt = t_t/steps inherits the difference, which the responses' cosine recurrences and
    # the table's time axis amplify to about 1e-9 in the results
    import coatimpact.analytic.unified_plate as up
    a0 = 0.3e-3                       # about the contact's largest radius (a/2h2 = 0.7)
    monkeypatch.setattr(up, "contact_radius", lambda case, law, depth, rule: a0)
    monkeypatch.setattr(up, "TOP_MARGIN", 1.0)
    kernels = up.plate_kernels
    monkeypatch.setattr(up, "plate_kernels", lambda *args: kernels(*args[:7], a0 / 10))
    fixed, following = (up.solve_unified_plate(THIN_FAST, PlateModelSettings(load_radius=r))
                        for r in ("maximum", "following"))
    assert fixed.plate == following.plate == "table"
    for name in ("max_depth_si", "contact_duration_si", "max_force_si", "restitution"):
        assert getattr(following, name) == pytest.approx(getattr(fixed, name), rel=1e-8, abs=0.0), name


@pytest.mark.parametrize("case", [THIN_FAST, FIG12], ids=["lambda=1.3", "fig12"])
def test_converged_in_load_radii(case):
    # the following load's K radii (radius_nodes, default 8, over radius_span = 10): doubling K and tripling the span
    # change the results by less than the bounds (as over the whole development set)
    u = solve_unified_plate(case)
    for kw, bound in ((dict(radius_nodes=16), 5e-4), (dict(radius_nodes=12, radius_span=30.0), 2e-3)):
        v = solve_unified_plate(case, PlateModelSettings(**kw))
        for name in ("max_depth_si", "contact_duration_si", "max_force_si"):
            assert getattr(v, name) / getattr(u, name) == pytest.approx(1.0, abs=bound), (kw, name)
        assert v.restitution == pytest.approx(u.restitution, abs=bound / 2), kw


@pytest.mark.parametrize("m", [0.5, 0.75, 1.0, 1.25])
def test_equivalent_parabola_has_the_centre_compression_of_the_pressure(m):
    # Boussinesq: w(0) = 2 (1 - nu^2)/E int_0^a p dr; p = p0 (1 - r^2/a^2)^m of force F = pi a^2 p0/(m + 1) and the
    # parabola 2F/(pi a_p^2) (1 - r^2/a_p^2) press the centre alike when a_p/a = 4 / (3 (m + 1) int_0^1 (1 - x^2)^m dx)
    from scipy.integrate import quad
    from coatimpact.analytic.unified_plate import equivalent_parabola
    integral = quad(lambda x: (1 - x * x) ** m, 0.0, 1.0)[0]
    assert equivalent_parabola(m) == pytest.approx(4.0 / (3.0 * (m + 1.0) * integral), rel=1e-9)


def _layer_contact(R, H, E, nu, delta, rings=120):
    """(F, int_0^a p dr) of a frictionless paraboloid (radius R) pressed delta into an elastic layer (thickness H,
    E, nu) bonded to a rigid base: uniform pressure on `rings` rings out to 1.8 sqrt(2 R delta), the layer's surface
    displacement by plate_response's Burmister layer, the contact (p >= 0, the gap closed where p > 0) by
    non-negative least squares on the energy's Cholesky factor."""
    from scipy.optimize import nnls
    from scipy.special import j0, j1
    from coatimpact.analytic.plate_response import _layer_families, _pressed_layer
    edges = np.linspace(0.0, 1.8 * math.sqrt(2 * R * delta), rings + 1)
    mid, area = 0.5 * (edges[1:] + edges[:-1]), np.pi * np.diff(edges**2)
    k = np.geomspace(1e-3 / max(H, edges[-1]), 400.0 / (edges[1] - edges[0]), 20000)
    lam, mu, c = _pressed_layer(k, H, E, nu)
    W = np.sum(_layer_families(k, H, 0.0, lam, mu)[1] * c, -1)       # top u_z per unit pressure amplitude
    ring = (edges[None, 1:] * j1(np.outer(k, edges[1:])) - edges[None, :-1] * j1(np.outer(k, edges[:-1]))) / k[:, None]
    A = (j0(np.outer(k, mid)) * (W * np.gradient(np.log(k)) * k * k)[:, None]).T @ ring
    B = area[:, None] * A
    L = np.linalg.cholesky(0.5 * (B + B.T))
    p = nnls(L.T, np.linalg.solve(L, area * (delta - mid**2 / (2 * R))), maxiter=5000)[0]
    return float(np.sum(p * area)), float(np.sum(p) * (edges[1] - edges[0]))


@pytest.mark.parametrize("nu", [0.21, 0.45])
def test_exponent_radius_rule_against_the_layer_contact(nu):
    """The radius rule (M4) against the contact of a paraboloid on a film bonded to a rigid base, from Hertz to the
    thin layer (s = sqrt(R delta)/2h1 from 0.2 to 2): the rule, given the layer's own exponent n = d ln F/d ln delta,
    gives the radius of the parabolic load that presses the centre as the layer's pressure does (4F/(3 pi int p dr))
    within 1.5 %; Conway's sqrt(2 R delta) is more than 10 % too large on the Hertz side."""
    import coatimpact.analytic.unified_plate as up
    R, H, E = 18e-3, 2e-3, 1e9
    case = FIG12.with_(sphere_radius=R)

    class Power:                      # a law of exponent n at the depth it is asked about
        def force_and_stiffness(self, depth):
            return 1.0, n / depth

    for s in (0.2, 0.7, 2.0):
        delta = (s * H) ** 2 / R
        (f1, moment), f2 = _layer_contact(R, H, E, nu, delta), _layer_contact(R, H, E, nu, 1.02 * delta)[0]
        n = math.log(f2 / f1) / math.log(1.02)
        equivalent = 4.0 * f1 / (3.0 * math.pi * moment)
        assert up.contact_radius(case, Power(), delta, "exponent") / equivalent == pytest.approx(1.0, abs=0.015), s
        if s == 0.2:
            assert up.contact_radius(case, Power(), delta, "conway") / equivalent > 1.1


def test_calibration_substrate_is_the_calibrations():
    from coatimpact.calibration import cases
    assert (CALIBRATION_SUBSTRATE_FACTOR, CALIBRATION_SUBSTRATE_DEPTH_RATIO) == (cases.PLATE_DEPTH_FACTOR,
                                                                                cases.DEPTH_RATIO)


def test_film_tractions_of_a_laterally_constrained_film():
    # k 2h1 -> 0: the film passes the pressure on (T_n = 1) and, compressed between the load and the base, carries the
    # in-plane stress nu1/(1 - nu1) sigma_zz; the gradient of its resultant is the base's shear traction, whose order-1
    # transform is k 2h1 nu1/(1 - nu1) per unit pressure (outward). k 2h1 >> 1: the load decays through the film.
    case = THIN_FAST
    H, nu = case.film_thickness, case.film_poisson_ratio
    k = np.array([1e-5, 1e-4, 1e-3]) / H
    normal, shear = film_tractions(case, k)
    assert normal == pytest.approx(1.0, abs=1e-6)
    assert shear / (k * H * nu / (1 - nu)) == pytest.approx(1.0, abs=1e-5)
    far = film_tractions(case, np.array([30.0 / H]))
    assert abs(far[0][0]) < 1e-6 and abs(far[1][0]) < 1e-6


def test_laminate_without_a_film_is_mindlins_bare_plate():
    # no film: B = I1 = 0 decouple the in-plane motion, T_n = 1 and T_s = 0, and the laminate is Mindlin's plate (P1);
    # a film of no thickness does not thicken
    case = bare(THIN_FAST)
    H = mindlin_step_response(case, 1e-4, 1e-8, 600)
    effect, thickening, _ = film_responses(case, 1e-4, 1e-8, 600)
    assert np.max(np.abs(effect)) < 1e-7 * np.max(H) and np.max(np.abs(thickening)) < 1e-7 * np.max(H)


@pytest.mark.fem
@pytest.mark.parametrize("label", ["lambda=0.1", "lambda=0.6", "lambda=1.3"])
def test_film_effect_and_thickening_against_the_fem_of_the_coated_plate(label):
    """The coated plate under the parabolic load step on the film's top, by the dynamic FEM (the bare table's mesh
    and step, the film resolved), means over tau = t c/2h2 in [10, 45] (past the thickness modes' ringing, up to the
    lambda = 1.3 case's force peak and beyond):
    - its midplane against the bare FEM table plus the film's effect (plate_response, 4), within 1 %;
    - its film's compression less the same film's static compression on the calibration substrate (FEM, bottom
      fixed): the film's thickening by the plate's strain (plate_response, 5), within 25 % of the model's (a 1 to 3 %
      part of the compression; the FEM at twice the resolution moves the ratio by a few hundredths)."""
    from coatimpact.analytic.case import conway_contact_radius
    from coatimpact.analytic.plate_response import calibration_substrate_thickness
    from coatimpact.fem.plate_kernel import coated_step_response, static_film_compression
    from coatimpact.verification.studies.model_errors import PACKAGE_TABLE, table_case
    p = next(q for q in json.loads(PACKAGE_TABLE.read_text())["points"] if q["label"] == label)
    case = table_case(p)
    a = conway_contact_radius(case.sphere_radius, p["fem_at_peak"]["film_compression"])
    tau, fem_top, fem_interface, fem_mid = coated_step_response(case, a, 45.0)
    dt = (tau[1] - tau[0]) * case.plate_thickness / math.sqrt(case.plate_youngs_modulus / case.plate_density)
    mid = tabulated_step_response(case, a, dt, len(tau), offset=1.0)[1]
    thickening = film_responses(case, a, dt, len(tau), offset=1.0)[1]
    sel = tau >= 10.0
    assert np.trapezoid(mid[sel], tau[sel]) / np.trapezoid(fem_mid[sel], tau[sel]) == pytest.approx(1.0, abs=0.01)
    calibration = static_film_compression(case.with_(plate_thickness=calibration_substrate_thickness(case)), a)
    fem_thickening = calibration - np.mean((fem_top - fem_interface)[sel])
    assert fem_thickening / np.mean(thickening[sel]) == pytest.approx(1.0, abs=0.25)


@pytest.fixture(scope="module")
def fem_table_errors():
    """{plate: [(point, {d_m, t_t, F_m, e} errors against the FEM})]} over the committed table's 37 points."""
    from coatimpact.verification.studies.model_errors import PACKAGE_TABLE, table_case
    points = json.loads(PACKAGE_TABLE.read_text())["points"]
    assert len(points) == 37
    out = {}
    for plate in ("table", "mindlin"):
        rows = []
        for p in points:
            u = solve_unified_plate(table_case(p), PlateModelSettings(plate=plate))
            assert u.plate == plate
            f = p["fem"]
            rows.append((p, dict(d_m=u.max_depth_si / f["max_depth"] - 1,
                                 t_t=u.contact_duration_si / f["contact_duration"] - 1,
                                 F_m=u.max_force_si / f["max_force"] - 1, e=u.restitution - f["restitution"])))
        out[plate] = rows
    return out


def test_tabulated_plate_against_the_dynamic_fem_table(fem_table_errors):
    """The unified model (FEM-tabulated plate) against every FEM point of the committed table (20 of the (V0, h2)
    map, 17 of the lambda sweep): its target (d_m, t_t and F_m within 2 %, e within 0.02) at every point but the
    lambda sweep's last (lambda = 1.3, beyond Table A2: the thinnest plate at the highest speed), whose F_m misses it
    within the bound stated (the model_errors report splits the miss)."""
    for p, err in fem_table_errors["table"]:
        last = p["source"] == "lambda_sweep" and p["lam"] > 1.275
        bounds = dict(d_m=0.02, t_t=0.02, F_m=0.03 if last else 0.02, e=0.02)
        assert all(abs(err[q]) < b for q, b in bounds.items()), (p["label"], err)


def test_mindlin_plate_against_the_dynamic_fem_table(fem_table_errors):
    """Mindlin's plate misses the target at the thinnest plates and highest speeds of the lambda sweep (the 3D plate's
    midplane and top-minus-midplane responses, which the FEM table holds and Mindlin's theory does not), within the
    bounds stated."""
    errors = [err for _, err in fem_table_errors["mindlin"]]
    assert max(abs(e["d_m"]) for e in errors) < 0.035 and max(abs(e["e"]) for e in errors) < 0.025


@pytest.mark.parametrize("nu2", [0.15, 0.21, 0.25, 0.3, 0.35])
def test_fem_table_moves_at_mindlins_velocity_late(nu2):
    """The FEM table's midplane (bare plate) between tau = 50 and its end against Mindlin's bare plate: the same
    velocity (the far field is a plate's; the 3D near field only shifts it), within 1 %, for each tabulated nu2."""
    from coatimpact.analytic.plate_response import bare, load_kernel_table
    table = load_kernel_table()
    case = bare(table_a1_case(0.3e-3, 1.0, plate_poisson_ratio=nu2))
    assert table.poisson_key(case) is not None, f"the FEM table has no nu2 = {nu2}"
    T, E = case.plate_thickness, case.plate_youngs_modulus
    c = math.sqrt(E / case.plate_density)
    for ratio in (0.05, 0.35, 0.7):
        taus = np.array([50.0, table.tau_max])
        t = taus * T / c
        H = mindlin_step_response(case, ratio * T, t[1] - t[0], 2, offset=t[0] / (t[1] - t[0]), wavenumbers=2400)
        fem = table.responses(case, ratio, taus)[0] / (E * T)
        assert (fem[1] - fem[0]) / (H[1] - H[0]) == pytest.approx(1.0, abs=0.01), ratio


def test_fem_table_interpolates_across_nu2_within_its_stated_error():
    """The table covers nu2 from 0.15 to 0.35 (the validation domain's plates), interpolating between its rows. Its
    committed checks leave each inner row out and interpolate it from the others (a spacing twice the table's): in
    what the unified model predicts (d_m, t_t, F_m, e at four plates) the difference stays below 0.5 % and 0.002;
    pointwise in the responses below 3 % of their largest value (the runs' own ringing at small load radii is of
    that size); and a nu2 between rows gives a response between its neighbours' (monotone in nu2 here)."""
    from coatimpact.analytic.plate_response import bare, load_kernel_table
    table = load_kernel_table()
    assert list(table.poisson_ratios) == [0.15, 0.21, 0.25, 0.3, 0.35]
    rows = table.data["interpolation"]
    assert {r["poisson_ratio"] for r in rows} == {0.21, 0.25, 0.3} and len(rows) == 3 * len(table.radius_ratios)
    assert max(max(r["top"], r["middle"]) for r in rows) < 0.03
    model = table.data["model_interpolation"]["rows"]
    assert {r["poisson_ratio"] for r in model} == {0.21, 0.25, 0.3}
    assert max(max(r["max_depth"], r["contact_duration"], r["max_force"]) for r in model) < 5e-3
    assert max(r["restitution"] for r in model) < 2e-3
    taus = np.array([20.0, 60.0, 100.0])
    at = {nu: table.responses(bare(table_a1_case(0.3e-3, 1.0, plate_poisson_ratio=nu)), 0.5, taus)[0]
          for nu in (0.21, 0.23, 0.25)}
    lo, hi = np.minimum(at[0.21], at[0.25]), np.maximum(at[0.21], at[0.25])
    assert np.all(lo <= at[0.23]) and np.all(at[0.23] <= hi)


def test_fem_table_convergence_evidence():
    """The committed table carries its three-resolution check; every change from the default to the double resolution
    is below 1.5 % (pointwise, where the thickness modes ring) and below 0.5 % from tau = 20 on."""
    from coatimpact.analytic.plate_response import load_kernel_table
    rows = load_kernel_table().data["convergence"]["rows"]
    assert len(rows) >= 6
    assert all(abs(r["last_change"]) < 0.015 for r in rows)
    assert all(abs(r["last_change"]) < 0.005 for r in rows if r["tau"] >= 20)


@pytest.mark.parametrize("kw", [dict(plate="kirchhof"), dict(steps_per_contact=10), dict(max_contact_factor=1.0),
                                dict(load_radius="fixed"), dict(radius_rule="hertz"), dict(radius_nodes=1)])
def test_bad_settings_name_the_parameter(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        PlateModelSettings(**kw)


def test_bad_layer_input_names_the_parameter():
    with pytest.raises(ValueError, match="load_radius"):
        layer_axis_compliance(-1.0, 1e-3, E2, NU2)
    with pytest.raises(ValueError, match="poisson_ratio"):
        layer_axis_compliance(1e-4, 1e-3, E2, 0.5)

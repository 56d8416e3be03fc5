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


@pytest.mark.parametrize("steps", [400, 800])
def test_rigid_plate_conserves_energy(steps):
    # no plate response, no split: the law alone, e = 1; velocity Verlet's energy error and so 1 - e and the d_m error
    # are O(dt^2) (bounds that scale so)
    u = solve_unified_plate(FIG12, PlateModelSettings(plate="rigid", steps_per_contact=steps))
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


@pytest.mark.parametrize("kw", [dict(plate="kirchhof"), dict(steps_per_contact=10), dict(max_contact_factor=1.0)])
def test_bad_settings_name_the_parameter(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        PlateModelSettings(**kw)


def test_bad_layer_input_names_the_parameter():
    with pytest.raises(ValueError, match="load_radius"):
        layer_axis_compliance(-1.0, 1e-3, E2, NU2)
    with pytest.raises(ValueError, match="poisson_ratio"):
        layer_axis_compliance(1e-4, 1e-3, E2, 0.5)

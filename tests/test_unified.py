"""The unified contact law (analytic.unified, Eqs. U1-U4) and the unified impact model (Zener's Eq. 4).

References are independent of the law: Hertz's closed form, Eq. 2 with the FEM's gamma (the committed gamma1
points of analytic/data/gamma_coefficients.json: another FEM run, another mesh), energy conservation, the shallow
ODE (Eq. 10) and one dynamic FEM impact.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.contact import load_coefficients
from coatimpact.analytic.model import predict
from coatimpact.analytic.ode import SHALLOW, solve_reference
from coatimpact.analytic.plate import shallow_dissipation_factor, shallow_time_scale
from coatimpact.analytic.unified import UnifiedLaw, conservative_max_depth, load_law, solve_unified
from coatimpact.analytic.validity import MODELS, ValidityError, ValidityWarning
from coatimpact.calibration.cases import static_case

LAW = load_law()
SETTINGS = sorted(LAW["settings"]) if LAW else []
#: Corners and interior points of the fitted range (E2/E1, R/2h1, nu1), and the Fig. 12 / Fig. 4 cases.
CASES = [(6, 2, 0.21), (6, 100, 0.21), (100, 2, 0.21), (100, 100, 0.21), (12, 9, 0.21), (18, 9, 0.21),
         (30, 20, 0.0), (10, 5, 0.45), (60, 40, 0.35)]


def hertz(case, depth):
    """Hertz's closed form, the film as a half-space: 4/3 E1' R^(1/2) delta^(3/2)."""
    e1 = case.film_youngs_modulus / (1 - case.film_poisson_ratio**2)
    return 4.0 / 3.0 * e1 * math.sqrt(case.sphere_radius) * depth**1.5


def test_the_law_ships_with_its_fit_statistics_and_provenance():
    assert LAW is not None, "analytic/data/unified_law.json is missing"
    assert "small/paraboloid" in LAW["settings"] and not LAW["quick"]
    fit = LAW["settings"]["small/paraboloid"]
    assert fit["statistics_fit"]["cod_phi"] > 0.999
    assert LAW["provenance"]["code_revision"]


@pytest.mark.parametrize("setting", SETTINGS)
@pytest.mark.parametrize("m,r,nu", CASES)
def test_law_reduces_to_hertz_as_delta_goes_to_zero(setting, m, r, nu):
    """F/F_Hertz -> 1: within 1 % once Hertz's contact radius is below 0.5 % of the film thickness."""
    case = static_case(m, r, nu1=nu)
    law = UnifiedLaw(case, setting)
    for s in (0.005, 0.002, 1e-4):
        depth = (s * case.film_thickness) ** 2 / case.sphere_radius
        assert abs(float(law.force(depth)) / hertz(case, depth) - 1) < 0.01
    assert float(law.force(0.0)) == 0.0


def test_at_delta_1e3_the_law_follows_the_fem_not_hertz():
    """The first target 'Hertz to 1 % at delta/2h1 = 1e-3' does not hold for the FEM: the first correction is linear
    in s = sqrt(R delta)/(2h1), s = 0.045 to 0.32 at delta/2h1 = 1e-3 over R/2h1 in [2, 100]. The law
    reproduces the FEM there (to 1 %), and F/F_Hertz there exceeds 1.02 for every fitted case."""
    for c in LAW["fem_points"]["small/paraboloid"]:
        x = np.asarray(c["x"])
        fem = float(np.interp(np.log(1e-3), np.log(x), np.asarray(c["hertz_ratio"])))
        case = static_case(c["modulus_ratio"], c["radius_ratio"], nu1=c["nu1"])
        law = float(UnifiedLaw(case).ratio(1e-3 * case.film_thickness))
        assert abs(law / fem - 1) < 0.01
        assert fem > 1.02


def test_finite_strain_law_is_eq2_with_our_gamma_at_0_4():
    """Eq. 2 with the committed gamma1 (neo-Hookean + sphere gap FEM, 49 points, nu = 0.21): the finite-strain law
    at delta/(2h1) = 0.4 to 1 %."""
    assert "neo-hookean/sphere" in LAW["settings"], "the shipped law file must hold the finite-strain law"
    coef = load_coefficients()
    errs = []
    for p in coef["gamma1_points"]:
        case = static_case(p["modulus_ratio"], p["radius_ratio"])
        g = float(UnifiedLaw(case, "neo-hookean/sphere").gamma(0.4 * case.film_thickness))
        errs.append(abs(g / p["gamma1_fem"] - 1))
    assert max(errs) < 0.01, f"max {100 * max(errs):.2f} %"


@pytest.mark.parametrize("setting", SETTINGS)
def test_law_is_eq2_with_the_fem_gamma_at_0_4_over_the_grid(setting):
    # every case reaches delta/(2h1) = 0.4, except those whose deepest window the law lists as not converged
    unconverged = {c["label"].split(" window ")[0] for c in LAW["settings"][setting].get("not_converged", [])
                   if c["label"].endswith("window 0.4")}
    reached = 0
    for c in LAW["fem_points"][setting]:
        label = f"{setting} E2/E1={c['modulus_ratio']:.4g} R/2h1={c['radius_ratio']:.4g} nu1={c['nu1']:g}"
        if label in unconverged:
            assert c["x"][-1] < 0.4
            continue
        reached += 1
        assert abs(c["x"][-1] - 0.4) < 1e-9
        case = static_case(c["modulus_ratio"], c["radius_ratio"], nu1=c["nu1"])
        law = UnifiedLaw(case, setting)
        gamma_fem = c["hertz_ratio"][-1] / (3 * math.pi / 4 * math.sqrt(c["radius_ratio"] * 0.4))
        assert abs(float(law.gamma(0.4 * case.film_thickness)) / gamma_fem - 1) < 0.01
    assert reached + len(unconverged) == len(LAW["fem_points"][setting])


@pytest.mark.parametrize("setting", SETTINGS)
@pytest.mark.parametrize("m,r,nu", CASES)
def test_law_is_monotone_and_smooth(setting, m, r, nu):
    """dF/d delta > 0 from delta/(2h1) = 1e-7 to 0.8; the exact dF/d delta equals the difference quotient of F;
    d2F/d delta2 (central differences of the exact dF/d delta) has no jump on a fine grid."""
    case = static_case(m, r, nu1=nu)
    law = UnifiedLaw(case, setting)
    d = np.geomspace(1e-7, 0.8, 4000) * case.film_thickness
    k = law.stiffness(d)
    assert np.all(k > 0)
    assert np.all(np.diff(law.force(d)) > 0)
    h = 1e-6 * d
    fd = (law.force(d + h) - law.force(d - h)) / (2 * h)
    assert np.max(np.abs(fd / k - 1)) < 1e-6
    k2 = (law.stiffness(d + h) - law.stiffness(d - h)) / (2 * h)       # d2F/d delta2
    # Hertz part ~ delta^(-1/2): compare delta^(1/2) F'' between neighbours (grid ratio 1.0037)
    g = k2 * np.sqrt(d)
    assert np.all(np.isfinite(g))
    assert np.max(np.abs(np.diff(g)) / np.maximum(np.abs(g[1:]), 1e-30 + np.max(np.abs(g)) * 1e-6)) < 0.02


def test_unified_ode_conserves_energy_without_plate_dissipation():
    """alpha = 0 (lambda = 0): e = 1, xi = 0, I_t = 2 and d_m from int_0^d_m F = m_s V0^2/2."""
    for v0 in (0.05, 1.0, 30.0):
        case = table_a1_case(0.3e-3, v0, film_youngs_modulus=6e9)
        u = solve_unified(case, alpha=0.0)
        assert u.lam == 0.0
        assert abs(u.restitution - 1) < 1e-8 and abs(u.energy_loss) < 2e-8 and abs(u.total_impulse - 2) < 1e-8
        assert abs(u.max_depth_si / conservative_max_depth(case) - 1) < 1e-8
        law = UnifiedLaw(case)
        assert abs(law.work(u.max_depth_si) / (0.5 * case.sphere_mass * v0**2) - 1) < 1e-7


def test_unified_ode_with_the_hertz_law_is_the_shallow_model():
    """With a law whose coefficients vanish (Phi = 1, F = F_H), Zener's Eq. 4 is Eq. 10: the same d_m, t_t, e."""
    fit = LAW["settings"]["small/paraboloid"]
    hertz_only = dict(LAW, settings={"small/paraboloid": dict(fit, theta=(np.full(np.shape(fit["theta"]), -60.0)
                                                                           * np.r_[[1.0], np.zeros(len(fit["features"]) - 1)]
                                                                           ).tolist())})
    case = table_a1_case(0.3e-3, 0.5, film_youngs_modulus=6e9)
    u = solve_unified(case, law=hertz_only)
    ref = solve_reference(shallow_dissipation_factor(case), SHALLOW)
    ts = shallow_time_scale(case)
    assert abs(u.max_depth_si / (ref.max_depth * ts * 0.5) - 1) < 1e-7
    assert abs(u.contact_duration_si / (ref.contact_duration * ts) - 1) < 1e-7
    assert abs(u.restitution - ref.restitution) < 1e-7


def test_predict_gives_the_unified_model_beside_deep_and_shallow():
    import coatimpact
    case = table_a1_case(0.3e-3, 1.0, film_youngs_modulus=6e9)
    assert "unified" in MODELS
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = predict(case)
        p = coatimpact.predict(case, model="unified")
    assert r["unified"]["max_depth_ode"] > 0 and r["deep"]["max_depth_ode"] > 0 and r["shallow"]["max_depth_ode"] > 0
    assert p.max_depth == p.unified["max_depth_ode"] and p.restitution == p.unified["restitution_ode"]
    assert 0 < p.unified["restitution_ode"] < 1


def test_unified_validity_range_is_checked():
    case = table_a1_case(0.3e-3, 1.0, film_youngs_modulus=6e9, plate_youngs_modulus=6e9 * 300)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = predict(case, model="unified")
    names = [f.quantity for f in r["validity"]]
    assert "E2/E1" in names and all(f.model == "unified" for f in r["validity"])
    assert any(isinstance(w.message, ValidityWarning) for w in caught)
    with pytest.raises(ValidityError):
        predict(case, model="unified", strict=True)
    deep = table_a1_case(0.3e-3, 80.0)           # d_m/(2h1) = 0.65: beyond the law's 0.4, still inside the film
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = predict(deep, model="unified")
    assert "d_m/(2h1)" in [f.quantity for f in r["validity"]]


def test_cli_model_unified(capsys):
    from conftest import LAMBDA06_OPTIONS
    from coatimpact.cli import main
    assert main(["predict", *LAMBDA06_OPTIONS, "--impact-velocity", "1.0", "--model", "unified"]) == 0
    out = capsys.readouterr().out
    assert "unified model: one contact law from Hertz to Eq. (2) on the plate's FEM-tabulated response" in out
    assert "unified-zener model: the same law in Zener's Eq. (4)" in out and "no delta_cr switch" in out


@pytest.mark.fem
def test_one_fem_impact_near_v_cr_agrees_with_the_unified_model():
    """The Fig. 12 case at V0 = V_cr (Eq. 61), coarse dynamic FEM (the Fig. 12 study's coarse settings): d_m of the
    unified model within 5 % of the FEM (sphere displacement minus plate-midplane deflection, as Zener's Eq. 4)."""
    from coatimpact.analytic.critical import critical_velocity_eq61
    from coatimpact.runs.solve import run_impact
    from coatimpact.verification.studies.fig12 import fig12_case, settings_for
    vcr = critical_velocity_eq61(fig12_case())
    case = fig12_case(vcr)
    run = run_impact(case, settings_for(case, 4, 50))
    fem = run.scalars["max_depth_plate"]
    u = solve_unified(case)
    assert abs(u.max_depth_si / fem - 1) < 0.05, f"unified {u.max_depth_si:.4e} m, FEM {fem:.4e} m"


@pytest.mark.fem
def test_report_coarse_preset(tmp_path):
    """verification.unified --quick writes the report with the fit table, the figures and the computed verdict."""
    from coatimpact.verification.unified import main
    out = tmp_path / "unified"
    main(["--quick", "--out", str(out), "--fig12-out", str(tmp_path / "fig12")])
    text = (out / "report.md").read_text()
    for head in ("## Fit against the FEM", "## Resolution", "## Limits", "## The unified impact model",
                 "Verdict:"):
        assert head in text
    for fig in ("law_hertz.png", "law_conway.png", "impact_error.png"):
        assert (out / fig).exists()


def test_predict_takes_the_film_model_of_the_law():
    # predict / the API / the command line take the film model (--kinematics/--gap): the unified rows then use the law
    # fitted in that setting (here finite strain with the exact sphere), the paper's deep and shallow rows are
    # unchanged, and a film model without a fitted law is refused with the available ones named.
    import warnings
    from coatimpact import predict as api_predict
    from coatimpact.analytic.model import predict
    from coatimpact.analytic.table_a2 import table_a2_case
    from coatimpact.analytic.unified_plate import solve_unified_plate
    from coatimpact.cli import main
    case = table_a2_case(0.6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        small, large = predict(case), predict(case, film_model="neo-hookean/sphere")
        assert api_predict(case, film_model="neo-hookean/sphere").unified["setting"] == "neo-hookean/sphere"
    assert small["unified"]["setting"] == "small/paraboloid" and large["unified"]["setting"] == "neo-hookean/sphere"
    assert large["unified"]["max_depth_ode"] == solve_unified_plate(case, setting="neo-hookean/sphere").max_depth_si
    assert large["deep"] == small["deep"] and large["shallow"] == small["shallow"]
    with pytest.raises(ValueError, match="film_model.*neo-hookean/sphere.*small/paraboloid"):
        predict(case, film_model="hencky/sphere")
    assert main(["predict", "--preset", "table-a2:0.6", "--kinematics", "hencky"]) == 2


def test_promoting_some_film_models_keeps_the_others_laws():
    # Built by hand: the package data holds two laws; a run that fitted small strain and a third model replaces the
    # first, adds the third, keeps the second with the provenance of the run that fitted it.
    from coatimpact.calibration.unified_fit import merged_law
    same = dict(quick=False, windows=[0.4], load_steps=8, cells_across=4, film_cells=4)
    old = dict(same, settings={"small/paraboloid": "old small", "neo-hookean/sphere": "old nh"},
               fem_points={"small/paraboloid": 1, "neo-hookean/sphere": 2}, runs={"small/paraboloid": 1,
                                                                                 "neo-hookean/sphere": 2},
               provenance="rev old")
    new = dict(same, settings={"small/paraboloid": "new small", "abaqus-nlgeom/sphere": "new ab"},
               fem_points={"small/paraboloid": 3, "abaqus-nlgeom/sphere": 4}, runs={"small/paraboloid": 3,
                                                                                   "abaqus-nlgeom/sphere": 4},
               provenance="rev new")
    out = merged_law(old, new)
    assert out["settings"] == {"small/paraboloid": "new small", "neo-hookean/sphere": "old nh",
                               "abaqus-nlgeom/sphere": "new ab"}
    assert list(out["settings"]) == ["small/paraboloid", "neo-hookean/sphere", "abaqus-nlgeom/sphere"]
    assert out["fem_points"] == {"neo-hookean/sphere": 2, "small/paraboloid": 3, "abaqus-nlgeom/sphere": 4}
    assert out["setting_provenance"] == {"neo-hookean/sphere": "rev old", "small/paraboloid": "rev new",
                                         "abaqus-nlgeom/sphere": "rev new"}
    with pytest.raises(ValueError, match="load_steps"):
        merged_law(dict(old, load_steps=16), new)


def test_a_law_whose_fem_cases_failed_is_kept_out_of_their_poisson_ratios():
    # Built by hand: two of four cases of a finite-strain film fail at nu1 = 0.4 and 0.45; the law's nu1 range ends
    # at the grid's 0.3, the two are listed, and only such listed failures may be promoted.
    from types import SimpleNamespace
    from coatimpact.calibration.unified_fit import promotable, with_unconverged
    pts = [SimpleNamespace(label=f"case {nu}", case=SimpleNamespace(film_poisson_ratio=nu))
           for nu in (0.0, 0.21, 0.4, 0.45)]
    outcome = SimpleNamespace(run=lambda p: None if p.case.film_poisson_ratio >= 0.4 else object(),
                              failures=[("case 0.4", "ConvergenceError: x"), ("case 0.45", "ConvergenceError: y")])
    law = with_unconverged(dict(ranges=dict(nu1=[0.0, 0.45], depth_ratio=[0.0, 0.4])), pts, outcome)
    assert law["ranges"] == dict(nu1=[0.0, 0.3], depth_ratio=[0.0, 0.4])
    assert [c["label"] for c in law["not_converged"]] == ["case 0.4", "case 0.45"]
    data = dict(settings={"x": law})
    assert promotable({"x": (pts, outcome)}, data) == []
    other = SimpleNamespace(failures=[("small case", "ConvergenceError: z")])
    assert promotable({"x": (pts, outcome), "small": ([], other)}, data) == [("small case", "ConvergenceError: z")]


def test_promote_replaces_only_the_film_models_named():
    from types import SimpleNamespace
    from coatimpact.calibration.unified_fit import named_laws
    data = dict(settings={"small/paraboloid": 1, "abaqus-nlgeom/sphere": 2}, fem_points={"small/paraboloid": 1,
                "abaqus-nlgeom/sphere": 2, "holdout": 3}, runs={"small/paraboloid": 1, "abaqus-nlgeom/sphere": 2})
    only = named_laws(data, SimpleNamespace(settings="abaqus-nlgeom/sphere"))
    assert only["settings"] == {"abaqus-nlgeom/sphere": 2} and set(only["fem_points"]) == {"abaqus-nlgeom/sphere"}
    assert named_laws(data, SimpleNamespace(settings=None)) is data

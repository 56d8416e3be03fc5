"""The paper's studies at their coarse preset (verification/studies) and the `make reproduce` page.

Each study runs once (session fixture, outputs in a temporary results folder laid out as reproduce lays it out);
each test checks a PHYSICAL property of its runs against a stated reference, not only that files exist. The
index test rebuilds results/index.md through verification.reproduce (the runs are reused from the store) and
checks that every image and evidence link on the page exists. About 2-3 minutes of FEM in all.
"""
import json
import re

import numpy as np
import pytest

import dolfinx_solver  # noqa: F401,E402  (a missing FEM stack fails the run; it never skips)

from coatimpact.verification.registry import REPRODUCED, STUDIES
from coatimpact.verification.studies.common import out_folder

pytestmark = pytest.mark.fem
PRESET = "coarse"


@pytest.fixture(scope="session")
def results(tmp_path_factory):
    return tmp_path_factory.mktemp("results")


def run_study(name, results, *extra):
    import importlib
    mod = importlib.import_module(f"coatimpact.verification.studies.{name}")
    out = out_folder(name, PRESET, results)
    assert mod.main(["--preset", PRESET, "--out", str(out), *extra]) == 0, f"{name}: an FEM run failed"
    summary = json.loads((out / "summary.json").read_text())
    for f in summary["figures"]:
        assert (out / f["file"]).stat().st_size > 10_000
    return mod, out, summary


@pytest.fixture(scope="session")
def fig6(results):
    mod, out, summary = run_study("fig6", results)
    d = mod.compute(PRESET, out)            # all runs reused from the store
    return d, mod.compare(d)


@pytest.fixture(scope="session")
def fig8a(results):
    mod, out, _ = run_study("fig8a", results)
    return mod.compute(PRESET, out, 1, None)


@pytest.fixture(scope="session")
def lambda_sweep(results):
    mod, out, _ = run_study("lambda_sweep", results)
    return mod.compute(PRESET, out, 1)


@pytest.fixture(scope="session")
def fig11(results):
    mod, out, _ = run_study("fig11", results)
    return mod.compute(PRESET, out, 1)


@pytest.fixture(scope="session")
def fig12(results):
    mod, out, _ = run_study("fig12", results)
    return mod.compute(PRESET, out, 1)


@pytest.fixture(scope="session")
def conclusion2(results):
    mod, out, _ = run_study("conclusion2", results)
    return mod.compute(PRESET, out, 1)


@pytest.fixture(scope="session")
def validation(results):
    mod, out, _ = run_study("validation", results)
    return mod, json.loads((out / "validation.json").read_text())


@pytest.fixture(scope="session")
def identify_lab(results):
    mod, out, _ = run_study("identify_lab", results)
    return mod, json.loads((out / "identify_lab.json").read_text()), out


@pytest.fixture(scope="session")
def model_errors(results, fig12, lambda_sweep):
    mod, out, _ = run_study("model_errors", results)       # the Fig. 12 and lambda-sweep runs are reused
    return mod.compute(PRESET, out, 1), out


# --- settings that follow the contact (no FEM run) --------------------------------------------------------------

def test_contact_settings_resolve_the_predicted_contact_and_keep_verify_fig4_settings_for_deep_cases():
    # Against the solver's own sizing rule (meshing.sizing.impact_mesh_settings refuses h > zone/6, impact_time_step
    # dt > t_t/20): the low-speed cases of Figs. 11 and 12 are accepted at every level and get about a_m/12 per
    # element at the default level;
    # a Table A2 (deep) case gets exactly verify-fig4's settings (same store key).
    from coatimpact.analytic.table_a2 import table_a2_case
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.meshing.sizing import impact_mesh_settings, predicted_contact
    from coatimpact.verification.studies.common import contact_settings
    from coatimpact.verification.studies.fig11 import fig11_case
    from coatimpact.verification.studies.fig12 import fig12_case, velocities
    for case in [fig11_case(), *(fig12_case(float(v)) for v in velocities("default"))]:
        pc = predicted_contact(case)
        for m, n in ((4, 100), (2, 200), (1, 400)):
            s = contact_settings(case, m, n)
            ms, outer, sc = impact_mesh_settings(case, s)
            assert ms.contact_size <= ms.contact_radius / 6
            assert sc["tt"] / s.steps_per_contact <= sc["tt"] / 20
            assert outer > 3 * ms.contact_radius
        s1 = contact_settings(case, 1, 400)
        assert s1.contact_size == pytest.approx(min(case.film_thickness / 10, pc["a_min"] / 12))
        assert s1.contact_size <= pc["a_m"] / 10
    deep = table_a2_case(0.6)
    assert contact_settings(deep, 1, 400) == DynamicSettings(contact_size=1e-5, steps_per_contact=400)


@pytest.mark.parametrize("preset", ["coarse", "quick", "default"])
def test_every_study_point_passes_the_fem_sizing_check(preset, monkeypatch, tmp_path):
    # Against meshing.sizing.impact_mesh_settings, the check that refuses a run ("mesh too coarse for the contact"):
    # every point that a preset would run is accepted (the points are captured before any FEM run).
    import importlib
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.meshing.sizing import impact_mesh_settings

    class Captured(Exception):
        pass

    calls = dict(fig6=lambda m: m.compute(preset, tmp_path), fig8a=lambda m: m.compute(preset, tmp_path, 1, None),
                 lambda_sweep=lambda m: m.compute(preset, tmp_path, 1), fig11=lambda m: m.compute(preset, tmp_path, 1),
                 fig12=lambda m: m.compute(preset, tmp_path, 1), conclusion2=lambda m: m.compute(preset, tmp_path, 1),
                 model_errors=lambda m: m.compute(preset, tmp_path, 1),
                 validation=lambda m: m.compute(preset, tmp_path, 1))
    for name, call in calls.items():
        mod = importlib.import_module(f"coatimpact.verification.studies.{name}")
        got = []

        def fake(points, folder, workers, seeds=()):
            got.extend(points)
            raise Captured

        monkeypatch.setattr(mod, "run_points", fake)
        with pytest.raises(Captured):
            call(mod)
        assert got, name
        for p in got:
            if not isinstance(p.settings, DynamicSettings):
                continue                        # static points (e.g. verify-fig4's gamma check) are no impact runs
            ms, outer, _ = impact_mesh_settings(p.case, p.settings)
            assert ms.contact_size <= ms.contact_radius / 6, (name, p.label)


# --- Fig. 6 ---------------------------------------------------------------------------------------------------

def test_fig6_only_a_plate_smaller_than_r_R_changes_the_impact(fig6):
    # Against the r0 = 1.5 r_P run (largest plate) and the echo times 2 r0/c of Eq. 38's wave speeds: the two
    # runs with r_R <= r0 < r_P agree with it (P and S echoes return during the contact and change nothing), the
    # r0 = 0.5 r_R run differs, and it departs only after its P-wave echo has returned.
    d, c = fig6
    rows = c["coated"]["rows"]
    assert [r["band"] for r in rows] == ["r0 < r_R", "r_R <= r0 < r_S", "r_S <= r0 < r_P", "r0 >= r_P"]
    for r in rows[1:3]:
        assert max(abs(r[k]) for k in ("d_m", "t_t", "e", "history")) < 0.005, r["band"]
        assert r["echo"]["c_P"] < r["run"].scalars.contact_duration     # the P echo came back in contact
    small = rows[0]
    assert abs(small["t_t"]) > 0.03 and small["history"] > 0.05
    assert small["onset"] is not None and small["onset"] > small["echo"]["c_P"]


def test_fig6b_bare_plate_changes_only_below_r_R_and_follows_zener(fig6):
    # Fig. 6(b), the plate without its film. Against the bare plate's own r0 >= r_R runs and against Zener's solution
    # (Eq. 10 with Hertz contact, the shallow ODE at lambda* = 0.6, computed independently of the FEM): the three
    # r0 >= r_R runs agree among themselves within 1 % (d_m, t_t, e and the whole depth history over the first
    # contact); the r0 = 0.5 r_R run differs from the nearest of them by more than 5 % and by more than 10 times
    # their own spread; its history departs only after the P echo 2 r0/c_P has returned (Eq. 38's wave speeds); the
    # largest plate's contact duration is Zener's within 3 % (t_t does not depend on which point's deflection
    # defines delta, d_m does, so d_m is not compared here).
    d, c = fig6
    cb = c["bare"]
    assert d["plates"]["bare"]["theory"]["lam"] == pytest.approx(0.6, rel=1e-9)
    rows = cb["rows"]
    assert [r["band"] for r in rows] == ["r0 < r_R", "r_R <= r0 < r_S", "r_S <= r0 < r_P", "r0 >= r_P"]
    assert all(r.get("run") is not None for r in rows)
    assert cb["spread_above"] < 0.01
    assert cb["small_vs_above"] > max(0.05, 10 * cb["spread_above"])
    small = rows[0]
    assert small["onset"] is not None and small["onset"] > small["echo"]["c_P"]
    assert abs(cb["vs_theory"]["t_t"]) < 0.03


def test_fig6b_bare_case_is_conclusion2s_bare_plate_construction_at_lambda_star_0_6():
    # Against conclusion2.bare_case (the bare plate the Conclusion (2) study runs) and Eq. 38: common.without_film
    # builds the same case; the Fig. 6(b) case keeps the Fig. 6(a) geometry and plate (only the film is gone),
    # has Zener's lambda* = 0.6 and its band radii fall in their bands r0 < r_R < r_S < r_P.
    from coatimpact.verification.studies.common import without_film
    from coatimpact.verification.studies.conclusion2 import bare_case, coated_case
    from coatimpact.verification.studies.fig6 import band_radii, plate_case, theory
    assert without_film(coated_case(5.0)) == bare_case(5.0)
    coated, _ = plate_case("coated")
    bare, _ = plate_case("bare")
    assert bare.film_youngs_modulus == coated.plate_youngs_modulus and bare.film_density == coated.plate_density
    assert bare.plate_thickness + bare.film_thickness == pytest.approx(coated.plate_thickness)
    assert bare.sphere_radius == coated.sphere_radius
    th = theory("bare", bare)
    assert th["lam"] == pytest.approx(0.6, rel=1e-9)
    w, radii = band_radii(bare, th["t_t"])
    edges = (0.0, w["r_R"], w["r_S"], w["r_P"], float("inf"))
    assert all(lo <= r < hi for r, lo, hi in zip(radii, edges, edges[1:]))


# --- Fig. 8a --------------------------------------------------------------------------------------------------

def test_fig8a_sphere_velocity_follows_the_impulse_of_the_force(fig8a):
    # Against the ODE's V/V0 = 1 - I(t) (Eq. 45) and the FEM's own momentum balance: the FEM velocity stays
    # within 0.06 V0 of the ODE's over the contact, the rebound is smaller for the larger lambda, and the sphere
    # velocity at separation equals V0 - I_t/m_s of the FEM force.
    per = fig8a["per"]
    assert per[1.2]["e"]["FEM"] < per[0.1]["e"]["FEM"]
    for lam, it in per.items():
        assert it["err"]["ODE"] < 0.06, lam
        case, s = it["case"], it["fine"].scalars
        assert 1 - s.total_impulse / (case.sphere_mass * case.impact_velocity) == pytest.approx(-s.restitution,
                                                                                                   abs=0.01)


def test_fig8a_uses_verify_fig4_store_keys():
    # Against verification.fig4_cases.fig4_points (the points verify-fig4 runs): every fig8a point is one of them, so
    # the runs are shared through the store.
    from coatimpact.verification.fig4_cases import fig4_points
    from coatimpact.verification.studies.fig8a import fig8_points
    for preset, quick in (("default", False), ("quick", True), ("coarse", True)):
        keys = {p.key() for p in fig4_points(quick)[0]}
        mine = fig8_points(preset)
        assert mine and all(p.key() in keys for p in mine), preset


# --- lambda sweep ---------------------------------------------------------------------------------------------

def test_lambda_sweep_fem_follows_the_ode_and_loses_more_energy_with_lambda(lambda_sweep):
    # Against the ODE of Eq. 15 at each case's lambda (Eq. 17): FEM e within 7 % and I_t within 2 %; e falls
    # monotonically with lambda; the plate-wave loss grows from lambda = 0.1 to 1.3.
    rows = [r for r in lambda_sweep["rows"]]
    assert all("fem" in r for r in rows)
    for r in rows:
        assert r["fem"]["restitution"] == pytest.approx(r["ode"]["restitution"], rel=0.07), r["printed"]
        assert r["fem"]["total_impulse"] == pytest.approx(r["ode"]["total_impulse"], rel=0.02), r["printed"]
    e = [r["fem"]["restitution"] for r in sorted(rows, key=lambda r: r["lam"])]
    assert all(b < a for a, b in zip(e, e[1:]))
    assert rows[-1]["lam"] == pytest.approx(1.30, abs=1e-3)


# --- Fig. 11 --------------------------------------------------------------------------------------------------

def test_fig11_low_speed_contact_is_hertzian_and_sneddon_reproduces_the_deflection(fig11):
    # Against Hertz (the shallow model) and Sneddon's Eq. 48 with the FEM force: the FEM contact radius is
    # sqrt(R d_m) of its own depth within 15 %, the FEM depth is nearer to the shallow (Hertz) prediction than to
    # the deep one, and Eq. 48 gives the plate-midplane deflection at 1, 2, 4 mm within 3 % of its peak.
    s = fig11["fine"].scalars
    R = fig11["case"].sphere_radius
    assert s.max_contact_radius == pytest.approx(np.sqrt(R * s.max_depth_plate), rel=0.15)
    p = fig11["pred"]
    dm = s.max_depth_plate
    assert abs(p["shallow"]["max_depth_fit"] / dm - 1) < abs(p["deep"]["max_depth_fit"] / dm - 1)
    assert all(c["err48"] < 0.03 for c in fig11["curves"])
    assert fig11["curves"][-1]["valley_fem"] >= fig11["curves"][0]["valley_fem"]


# --- Fig. 12 --------------------------------------------------------------------------------------------------

def test_fig12_shallow_model_wins_below_V_cr_and_deep_above(fig12):
    # Against the deep and shallow models of Table 1: at V_cr/20 and V_cr/5 the FEM depth is nearer to Hertz's,
    # at 5 and 20 V_cr nearer to the deep model's; at V_cr/20 the deep model is more than 20 % off (Sec. 3.5).
    rows = fig12["rows"]
    assert all("fem" in r for r in rows)
    vcr = fig12["vcr"]
    for r in rows:
        shallow_better = abs(r["err_shallow"]) < abs(r["err_deep"])
        assert shallow_better == (r["v0"] < vcr), r["v0"]
    assert abs(rows[0]["err_deep"]) > 0.2
    from coatimpact.verification.studies.fig12 import crossings
    xs = crossings(rows)
    assert len(xs) == 1 and vcr / 5 < xs[0] < 5 * vcr


# --- the three impact models over (V0, h2) ----------------------------------------------------------------------

def test_model_map_shallow_below_v_cr_deep_above_and_the_unified_model_between(model_errors):
    # Against the regime rule of Sec. 3.5 (Eq. 61) on a second plate (h2 = 0.6 mm, beside Fig. 12's 0.3 mm): below
    # V_cr the FEM depth is nearer the shallow (Hertz) model's, above it the deep model's; the unified model (one law
    # from Hertz to Eq. 2) is never worse than the model of the wrong regime. The table written for `predict`
    # recommends, for a case AT a validated point, from the errors stored for that point.
    d, out = model_errors
    pts = d["table"]
    assert len(pts) == d["expected"] == 4 and len(d["lam_rows"]) == len(d["lam"]["rows"])
    for p in pts:
        e = {m: abs(p["errors"][m]["max_depth"]) for m in ("deep", "shallow", "unified")}
        if p["velocity_ratio"] < 1:
            assert e["shallow"] < e["deep"], p["label"]
        else:
            assert e["deep"] < e["shallow"], p["label"]
        assert e["unified"] < max(e["deep"], e["shallow"]), p["label"]
    from coatimpact.analytic.recommend import load_table, recommend
    from coatimpact.verification.studies.model_errors import map_case
    table = load_table(out / "model_errors.json")
    p0 = next(p for p in pts if p["plate_half_thickness"] == 0.6e-3 and p["velocity_ratio"] > 1)
    rec = recommend(map_case(0.6e-3, p0["impact_velocity"]), table, k=1)
    assert rec["distance"] == pytest.approx(0.0, abs=1e-9)
    best = min(("deep", "shallow", "unified"), key=lambda m: abs(p0["errors"][m]["max_depth"]))
    assert rec["model"] == best


# --- Conclusion (2) -------------------------------------------------------------------------------------------

def test_conclusion2_energy_loss_exponents_coated_one_third_bare_one_fifth(conclusion2):
    # Against the claimed exponents 1/3 (coated, Eq. 57) and 1/5 (bare, Zener): the fitted log-log slopes of
    # xi = 1 - e^2 over V0 = 2..20 m/s lie in [0.25, 0.40] (coated) and [0.15, 0.25] (bare) at the coarse preset.
    D = conclusion2["data"]
    assert D["coated"]["complete"] and D["bare"]["complete"]
    assert 0.25 <= D["coated"]["b"] <= 0.40
    assert 0.15 <= D["bare"]["b"] <= 0.25
    assert D["coated"]["b"] > D["bare"]["b"]


# --- Fig. 13 (analytic) ---------------------------------------------------------------------------------------

def test_fig13_regime_map_bounds_are_consistent():
    # Against Eqs. 58-61 themselves: at V_cr the deep model's d_m equals delta_cr (Eq. 59); V_cr lies below the
    # calibrated depth bound for the Table A1 plate; a thinner film (larger R/2h1) has a lower V_cr
    # (delta_cr ~ (2h1)^2/R); every Table A2 case is a deep impact and Fig. 11's is shallow.
    from coatimpact.analytic.case import table_a1_case
    from coatimpact.verification.studies.fig13 import bounds, compute, deep_depth
    case = table_a1_case(0.3e-3, 1.0)
    b = bounds(case)
    assert deep_depth(case, b["vcr"]) == pytest.approx(b["dcr"], rel=1e-6)
    assert b["vcr"] < b["v04"] < b["v_film"]
    thick, thin = (bounds(table_a1_case(0.3e-3, 1.0, film_thickness=t)) for t in (0.2e-3, 0.05e-3))
    assert thin["vcr"] < thick["vcr"]
    d = compute()
    assert all(p["v0"] > p["vcr"] for p in d["points"] if p["kind"] == "A2")
    assert all(p["v0"] < p["vcr"] for p in d["points"] if p["kind"] == "fig11")


# --- the validation set ------------------------------------------------------------------------------------------

def test_validation_counts_no_point_without_convergence_evidence(validation):
    # The coarse preset runs two points of the frozen set at one level: the FEM and every model give values, but no
    # point has the two levels that would show its FEM converged, so none counts and the target has no verdict.
    mod, table = validation
    rows = table["rows"]
    assert [r["label"] for r in rows] == list(mod.COARSE_POINTS)
    for r in rows:
        assert 0 < r["fem"]["restitution"]["value"] < 1 and r["fem"]["max_force"]["value"] > 0
        # HHT alpha = -0.05 damps only the step-to-step chatter (fem.dynamic): the sum of the energies moves, but by
        # far less than the 1 - e^2 of the sphere's energy the plate takes
        assert 0 < r["fem_energy_defect"] < 0.01 * (1 - r["fem"]["restitution"]["value"] ** 2)
        assert not any(r["counts"].values()) and all(c["change"] is None for c in r["fem"].values())
        assert set(r["errors"]) == set(table["targets"]["models"])
    assert mod.unified_target(rows, table["targets"]) is None


def test_validation_stored_report_runs_nothing_and_lists_what_is_missing(validation, results, tmp_path):
    # --stored on the coarse run's folder gives the same table without any FEM run; on an empty folder every point
    # is listed as not run (exit 1: runs missing), nothing computed
    mod, table = validation
    out = out_folder("validation", PRESET, results)
    assert mod.main(["--preset", PRESET, "--out", str(out), "--stored"]) == 0
    again = json.loads((out / "validation.json").read_text())
    assert [r["fem"] for r in again["rows"]] == [r["fem"] for r in table["rows"]]
    empty = tmp_path / "empty"
    assert mod.main(["--preset", PRESET, "--out", str(empty), "--stored"]) == 1
    assert not list(empty.rglob("*.h5"))
    assert all(r.get("failed") for r in json.loads((empty / "validation.json").read_text())["rows"])
    assert mod.NOT_STORED in (empty / "report.md").read_text()


def test_validation_convergence_of_a_second_order_sequence():
    # Against the closed form: f(h) = 1 + h^2 at h = 4, 2, 1 (x 0.01) has order 2 and last change (f(1)-f(2))/f(1)
    from coatimpact.verification.studies.validation import fem_convergence
    vals = [1 + (0.01 * h) ** 2 for h in (4, 2, 1)]
    c = fem_convergence(vals)
    assert c["order"] == pytest.approx(2.0, rel=1e-9) and c["change"] == pytest.approx(-3e-4 / vals[-1], rel=1e-9)
    assert fem_convergence(vals[:1]) == dict(value=vals[0], change=None, order=None)


# --- the film from designed drop tests ---------------------------------------------------------------------------

def test_identify_lab_designs_a_hertz_and_a_deep_impact_and_recovers_the_fem_film(identify_lab):
    # Against the physics of the design (one impact below V_cr, Eq. 61, where the Hertz contact depends on E1 alone,
    # one above, where the deep law depends on E1/2h1) and against the FEM's true film: the coarse case's designed
    # velocities straddle V_cr, and the film identified from the FEM's noisy t_t, e and F_m lies within the
    # targets with the truth inside both intervals. One coarse level: no convergence evidence, so nothing counts.
    mod, table, out = identify_lab
    (row,) = table["rows"]
    v_cr = row["descriptors"]["critical_velocity"]
    assert min(row["design"]["velocities"]) < v_cr < max(row["design"]["velocities"])
    draw = row["draws"][0]
    assert draw["refused"] is None and all(draw["inside"].values())
    assert all(abs(draw["error"][u]) <= mod.TARGETS[u] for u in mod.UNKNOWNS)
    assert not row["fem"]["counts"]
    # the lab's files repeat the identification from the command line
    from coatimpact.cli import main
    name = row["label"].replace(" ", "-")
    assert main(["identify", "--case", str(out / "examples" / f"case-{name}.toml"), "--measurements",
                 str(out / "examples" / f"drops-{name}.csv"), "--unknown", "film_thickness", "--unknown",
                 "film_youngs_modulus"]) == 0


# --- make reproduce ---------------------------------------------------------------------------------------------

def test_reproduce_index_links_exist(results, fig6, fig8a, lambda_sweep, fig11, fig12, conclusion2, model_errors,
                                     validation, identify_lab):
    # Against the files on disk: verification.reproduce (coarse preset, the studies' runs reused from the store)
    # writes index.md and index.html with the same claims; every image and every link on the page exists.
    from coatimpact.verification.reproduce import main
    assert main(["--results", str(results), "--preset", PRESET, "--jobs", ",".join(REPRODUCED)]) == 0
    md = (results / "index.md").read_text()
    htm = (results / "index.html").read_text()
    links = re.findall(r"\]\(([^)\s]+)\)", md)
    images = re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", md)
    assert len(images) >= len(REPRODUCED) and len(links) > len(images)
    missing = [link for link in links if not (results / link).exists()]
    assert not missing, missing
    from coatimpact.verification.page import unresolved
    assert not unresolved(htm, results)            # every image, file link and anchor of the page resolves
    assert md.count("| holds |") + md.count("| FAILS |") == htm.count("<b>holds</b>") + htm.count("<b>FAILS</b>")
    assert "## Claims" in md and "## Run times" in md and "## Figures" in md
    for name in STUDIES:
        assert (out_folder(name, PRESET, results) / "findings.json").exists()


def test_reproduce_budget_verdict_from_fake_timings(tmp_path):
    # Against the budgets (QUICK=1 <= 10 min, the full run <= 60 min) with fake measured timings: a complete
    # quick run of 8.3 min is within, 10.5 min is over; a complete default run of 59 min is within; a partial run,
    # a failed job, an index rebuilt without running and the coarse preset give no verdict (None); the verdict is
    # on the page (index.md) beside each job's measured wall time.
    from coatimpact.verification.reproduce import BUDGET, budget_verdict, jobs_for, write_index
    assert BUDGET == {"quick": 600.0, "default": 3600.0}

    def jobs(preset, code=0, wall=1.0):
        every = jobs_for(preset, tmp_path, 1)
        for j in every:
            j.code, j.wall, j.status = code, wall, "ok" if code == 0 else f"FAILED (exit code {code})"
        return every

    quick = jobs("quick")
    names = [j.name for j in quick]
    text, ok = budget_verdict("quick", quick, 8.3 * 60, names)
    assert ok is True and "total 8.3 min: within the budget" in text and "10 min" in text
    text, ok = budget_verdict("quick", quick, 10.5 * 60, names)
    assert ok is False and "OVER the budget by 0.5 min" in text
    full = jobs("default")
    assert budget_verdict("default", full, 59 * 60, [j.name for j in full])[1] is True
    assert budget_verdict("default", full, 61 * 60, [j.name for j in full])[1] is False
    assert budget_verdict("quick", quick[3:], 60.0, names)[1] is None                       # calibration, fig4 missing
    assert "not comparable" in budget_verdict("quick", quick[3:], 60.0, names)[0]
    failed = jobs("quick", code=1)
    assert "not conclusive" in budget_verdict("quick", failed, 60.0, names)[0]
    rebuilt = jobs_for("quick", tmp_path, 1)                                                # code None: not run
    assert "not measured" in budget_verdict("quick", rebuilt, 0.0, names)[0]
    assert budget_verdict("coarse", jobs("coarse"), 60.0, names)[1] is None
    # on the page: the verdict and each job's measured wall time
    for j, wall in zip(quick, range(10, 10 * len(quick) + 1, 10)):
        j.wall = float(wall)
    text, _ = budget_verdict("quick", quick, 498.0, names)
    md, _ = write_index(quick, "quick", tmp_path, 498.0, text)
    page = md.read_text()
    assert f"Wall-time budget: {text}" in page and "total 8.3 min: within the budget" in page
    for j in quick:
        assert re.search(rf"\| {j.name} \|.*\| {j.wall:.0f} \|", page), j.name

"""The claims every job hands to `make reproduce` as data (coatimpact.runs.summary), without FEM.

The rows of the fig4 job and of the calibration are built by their own functions from the numbers the job
computes (the HAM error table and the FEM-vs-theory lines of fig4's report, the fit results of the calibration);
here those functions get small hand-made inputs, and their rows are compared with what each job's report says.
The studies' `Summary` writes the same rows; `make reproduce` reads only the summary files.
"""
import json
from types import SimpleNamespace

import numpy as np
import pytest

from coatimpact.runs.report import Report
from coatimpact.runs.summary import (CLAIM_FIELDS, FAILS, HOLDS, MEASURED, NOT_AVAILABLE, NOT_CHECKABLE, VERDICTS, caption_figures,
                                     JobHeading, claim_row, paper_figures, read_summary, section_of, verdict,
                                     write_summary)


# --- the contract --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("where, figures, section", [
    ("Sec. 3.1, Fig. 4", ["Fig. 4"], "Sec. 3.1"),
    ("Sec. 3.2, Fig. 8(b)", ["Fig. 8"], "Sec. 3.2"),
    ("App. A2, Fig. A3a", ["Fig. A3"], "App. A2"),
    ("App. A4, Figs. A6, A7, 7", ["Fig. A6", "Fig. A7", "Fig. 7"], "App. A4"),
    ("beyond the paper; Figs. 7, 10", ["Fig. 7", "Fig. 10"], "beyond the paper"),
    ("Sec. 3.5, Eq. 61, Fig. 12", ["Fig. 12"], "Sec. 3.5"),
    ("App. A4 / Sec. 3.2-3.3", [], "App. A4"),
    ("Table 1 (Zener), Sec. 3.3", [], "Table 1"),
    ("Conclusion (2), Sec. 3.3, Eq. 57", [], "Conclusion (2)"),
    ("Sec. 2.2", [], "Sec. 2.2"),
])
def test_the_figures_and_the_section_of_a_claim_are_read_from_where(where, figures, section):
    assert paper_figures(where) == figures
    assert section_of(where) == section
    assert claim_row("c", where, "p", "o", HOLDS)["figure"] == figures


def test_a_picture_shows_the_figures_its_caption_starts_with():
    assert caption_figures("Fig. 8(a) layout: sphere velocity (the Fig. 4 cases)") == ["Fig. 8"]
    assert caption_figures("Figs. 7, 10(b) with the FEM points of the Fig. 4 cases") == ["Fig. 7", "Fig. 10"]
    assert caption_figures("Conclusion (2): xi against V0") == []
    assert caption_figures("d_m of the three models against the FEM of Fig. 12") == []


def test_a_claim_row_has_the_contract_fields_and_an_explicit_figure_wins():
    row = claim_row("c", "Sec. 3.1, Fig. 4", "< 1 %", "0.5 %", HOLDS)
    assert tuple(row) == CLAIM_FIELDS and row["evidence"] == "report.md"
    assert claim_row("c", "App. A4, Figs. A6, A7, 7", "p", "o", MEASURED, figure="Fig. 7")["figure"] == ["Fig. 7"]


def test_the_verdict_vocabulary_is_one():
    assert [verdict(True), verdict(False), verdict(None)] == [HOLDS, FAILS, MEASURED]
    assert [verdict(True, NOT_AVAILABLE), verdict(False, NOT_AVAILABLE), verdict(None, NOT_AVAILABLE)] == [
        HOLDS, FAILS, NOT_AVAILABLE]
    assert set(VERDICTS) == {HOLDS, FAILS, MEASURED, NOT_AVAILABLE, NOT_CHECKABLE}


def test_a_claim_without_a_verdict_is_measured_in_claims_md_and_not_available_in_a_study(tmp_path):
    # claims.md: the fits the paper gives no number for are measured
    from coatimpact.verification import claims
    from coatimpact.verification.studies import lambda_sweep
    from coatimpact.verification.studies.common import Summary
    lam = np.linspace(0.0, 1.3, 5)
    keys = ("max_force", "contact_duration", "compression_duration", "total_impulse", "restitution")
    rows = claims._fit_claims({"lam": lam, **{f"{src}_{k}": np.ones_like(lam) for src in ("fit", "ode") for k in keys}})
    assert [r["verdict"] for r in rows[:len(keys)]] == [MEASURED] * len(keys)
    assert rows[len(keys)]["verdict"] == HOLDS
    # a study whose runs failed: its claims are not available
    s = Summary("lambda_sweep", "the lambda sweep", "make reproduce", "coarse", tmp_path)
    lambda_sweep._rebound_claims({"rows": [dict(lam=0.6), dict(lam=1.3)]}, [], s)
    assert [c["verdict"] for c in s.claims] == [NOT_AVAILABLE, NOT_AVAILABLE]


def test_a_summary_file_round_trips_and_an_older_one_gets_its_figures(tmp_path):
    path = write_summary(tmp_path, JobHeading("job", "A job", "make job", "quick"),
                         [dict(file="f.png", caption="Fig. 9: a picture")],
                         [dict(claim="c", where="Sec. 3.2, Fig. 8(a)", paper="p", ours="o", verdict=FAILS)],
                         "h = 1 mm", failures=[], wall_time=1.0)
    s = read_summary(path)
    assert s["claims"] == [claim_row("c", "Sec. 3.2, Fig. 8(a)", "p", "o", FAILS)]
    assert s["figures"] == [dict(file="f.png", caption="Fig. 9: a picture", figure=["Fig. 9"])]
    assert s["settings"] == "h = 1 mm" and s["code_revision"] and s["date"] and s["preset"] == "quick"
    # a file written before the figure field existed
    old = json.loads(path.read_text())
    for c in old["claims"] + old["figures"]:
        del c["figure"]
    path.write_text(json.dumps(old))
    assert read_summary(path)["claims"][0]["figure"] == ["Fig. 8"]
    assert read_summary(tmp_path / "none.json") is None


def test_a_study_summary_writes_claim_rows(tmp_path):
    from coatimpact.verification.studies.common import Summary
    s = Summary("fig99", "Fig. 99: a study", "make reproduce", "coarse", tmp_path)
    s.figure("fig99.png", "Fig. 99 layout: something")
    s.claim("x holds", "Sec. 3.2, Fig. 8(b)", "< 3 %", "2 %", verdict(True, NOT_AVAILABLE))
    s.claim("y", "App. A4, Figs. A6, A7, 7", "-", "1 %", verdict(None, NOT_AVAILABLE), figure=["Fig. 7"])
    assert s.write(Report("Fig. 99")) == 0
    data = read_summary(tmp_path / "summary.json")
    assert [c["figure"] for c in data["claims"]] == [["Fig. 8"], ["Fig. 7"]]
    assert [c["verdict"] for c in data["claims"]] == [HOLDS, NOT_AVAILABLE]
    assert data["figures"][0]["figure"] == ["Fig. 99"]


# --- fig4: from its HAM table and its FEM-vs-theory lines -----------------------------------------------------

def fake_theory(errors):
    """theory(lam)'s entries that ham_error_rows reads: a reference d_m of 1 and HAM orders off by `errors`."""
    return dict(ref_scalars=dict(max_depth=1.0), **{f"ham{n}_scalars": dict(max_depth=1.0 + e)
                                                    for n, e in enumerate(errors)})


def test_fig4_ham_rows_carry_the_bounds_and_computed_verdicts():
    from coatimpact.verification.fig4_compare import HAM_BOUNDS, ham_error_rows
    rows = ham_error_rows(1.2, fake_theory((0.02, -0.0373, 0.001)))
    assert HAM_BOUNDS == (0.039, 0.033, 0.009)
    assert rows == [("1.2", "HAM 0th", "2.00 %", "3.9 %", HOLDS), ("1.2", "HAM 1st", "3.73 %", "3.3 %", FAILS),
                    ("1.2", "HAM 2nd", "0.10 %", "0.9 %", HOLDS)]


def test_fig4_claims_are_its_report_table_and_verdict_lines():
    from coatimpact.verification.fig4_compare import fig4_claims, ham_error_rows
    ham = ham_error_rows(0.1, fake_theory((0.0235, 0.0062, 0.0012)))
    fem = [("d_m", "FEM vs the ODE (Eq. 15 with the paper's gamma) -1.73 % at lambda = 0.1"),
           ("e", "FEM vs the ODE (Eq. 15 with the paper's gamma) ")]            # no FEM run: nothing after it
    claims = fig4_claims(ham, fem)
    assert claims[1] == claim_row("HAM 1st order: d_m error below 3.3 % (lambda = 0.1, vs the ODE)",
                                  "Sec. 3.1, Fig. 4", "< 3.3 %", "0.62 %", HOLDS)
    assert [c["claim"] for c in claims[3:]] == ["Fig. 4: the FEM's d_m against the theory (ODE, Eq. 15)",
                                                "Fig. 4: the FEM's e against the theory (ODE, Eq. 15)"]
    # `ours` is the report's verdict line after "- <quantity>: "; the paper gives no number
    report_lines = [f"- {label}: {text}" for label, text in fem]
    assert [c["ours"] for c in claims[3:]] == [line.split(": ", 1)[1].strip() for line in report_lines]
    assert {c["verdict"] for c in claims[3:]} == {MEASURED} and {c["paper"] for c in claims[3:]} == {"'agrees' (no number)"}
    assert all(c["figure"] == ["Fig. 4"] and c["evidence"] == "report.md" for c in claims)


def test_fig4_fem_lines_compare_the_fem_with_the_ode():
    from coatimpact.analytic.plate import time_scale
    from coatimpact.verification.fig4_cases import fig4_case
    from coatimpact.verification.fig4_compare import fem_theory_lines
    case = fig4_case(0.6)[0]
    th = {0.6: dict(ref_scalars=dict(max_depth=0.8, contact_duration=4.0, restitution=0.5))}
    T, v0 = time_scale(case), case.impact_velocity
    fem = {0.6: SimpleNamespace(max_depth_plate=0.8 * 1.01 * T * v0, contact_duration=4.0 * 0.98 * T, restitution=0.5)}
    lines, dm = fem_theory_lines(fem, {0.6: case}, th)
    assert [label for label, _ in lines] == ["d_m", "t_t", "e"]
    assert lines[0][1].endswith("+1.00 % at lambda = 0.6") and lines[1][1].endswith("-2.00 % at lambda = 0.6")
    assert lines[2][1].endswith("+0.00 % at lambda = 0.6") and dm == [pytest.approx(1.0)]


# --- calibration: from its fit results -----------------------------------------------------------------------

def test_calibration_claims_from_its_fits():
    from coatimpact.calibration.report import TREND_CLAIM, calibration_claims, reproducing_settings
    fits = {("small", "paraboloid"): dict(reproduces_paper=False), ("neo-hookean", "sphere"): dict(reproduces_paper=True)}
    assert reproducing_settings(fits) == ["neo-hookean/sphere"]
    trend = dict(holds=False, text="|gamma1 - 1| grows in 2 of 6 steps up in E2/E1")
    claims = calibration_claims(trend, reproducing_settings(fits), 0.9999812, "report_quick.md")
    assert [c["verdict"] for c in claims] == [FAILS, HOLDS, MEASURED]
    assert claims[0]["claim"] == f"App. A2: {TREND_CLAIM} (on our static FEM points)" and claims[0]["ours"] == trend["text"]
    assert claims[1]["ours"] == "reproduced for: neo-hookean/sphere" and claims[2]["ours"] == "refit COD 0.99998"
    assert [c["figure"] for c in claims] == [["Fig. A3"]] * 3 and {c["evidence"] for c in claims} == {"report_quick.md"}
    # no trend (an incomplete grid) and no setting reproduced
    none = calibration_claims(None, [], 0.5, "report.md")
    assert len(none) == 2 and none[0]["ours"] == "reproduced for: no setting" and none[0]["verdict"] == FAILS


def test_reproduce_reads_each_jobs_summary_file(tmp_path):
    from coatimpact.verification.reproduce import job_summary, jobs_for
    jobs = {j.name: j for j in jobs_for("quick", tmp_path, 1)}
    assert jobs["calibration"].summary == tmp_path / "calibration" / "summary_quick.json"
    assert jobs["fig4"].summary == tmp_path / "fig4-quick" / "summary.json"
    assert {j.name: j for j in jobs_for("default", tmp_path, 1)}["calibration"].summary.name == "summary.json"
    job = jobs["fig4"]
    job.out.mkdir(parents=True)
    write_summary(job.out, JobHeading("fig4", "Fig. 4", "make verify-fig4", "quick"), [],
                  [dict(claim="c", where="Sec. 3.1, Fig. 4", paper="p", ours="o", verdict=HOLDS)])
    s = job_summary(job)
    assert s["claims"][0]["evidence"] == str(job.out / "report.md") and s["title"] == "Fig. 4"
    assert job_summary(jobs["fig6"]) == dict(title="fig6", figures=[], claims=[], settings="")

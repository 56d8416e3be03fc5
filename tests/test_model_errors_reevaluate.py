"""`coatimpact study model_errors --reevaluate TABLE`: the models recomputed against a table's stored FEM values, and
the job's claims from them (no FEM run).

Independent of the study's own code path: one point's unified-model error recomputed here by solve_unified_plate
against the FEM value stored in the committed table, and the target verdict over the map recomputed from the
re-evaluated errors.
"""
import json

import pytest

from coatimpact.analytic.unified_plate import solve_unified_plate
from coatimpact.verification.studies import model_errors


def test_reevaluate_writes_the_table_the_claims_and_the_findings(tmp_path):
    assert model_errors.main(["--reevaluate", str(model_errors.PACKAGE_TABLE), "--out", str(tmp_path)]) == 0
    table = json.loads((tmp_path / "model_errors.json").read_text())
    committed = json.loads(model_errors.PACKAGE_TABLE.read_text())
    assert [p["fem"] for p in table["points"]] == [p["fem"] for p in committed["points"]]     # FEM values kept
    assert "models_reevaluated" in table["provenance"]
    p = next(q for q in table["points"] if q["label"] == "lambda=0.6")
    u = solve_unified_plate(model_errors.table_case(p))
    assert p["errors"]["unified"]["max_depth"] == pytest.approx(u.max_depth_si / p["fem"]["max_depth"] - 1, abs=1e-12)
    summary = json.loads((tmp_path / "summary.json").read_text())
    claim = next(c for c in summary["claims"] if "over the (V0, h2) map: d_m, t_t and F_m" in c["claim"])
    pts = [q for q in table["points"] if q["source"] != "lambda_sweep"]
    meets = all(abs(q["errors"]["unified"][k]) <= model_errors.UNIFIED_TOL
                for q in pts for k in ("max_depth", "contact_duration", "max_force")) and all(
        abs(q["models"]["unified"]["restitution"] - q["fem"]["restitution"]) <= model_errors.RESTITUTION_TOL for q in pts)
    assert claim["verdict"] == ("holds" if meets else "FAILS")
    findings = json.loads((tmp_path / "findings.json").read_text())
    assert "--reevaluate" in findings["command"] and findings["statements"]

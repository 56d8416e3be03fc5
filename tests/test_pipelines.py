"""End-to-end smoke runs of the two main jobs in their QUICK presets (outputs in a temporary folder)."""
import json

import h5py
import pytest
from conftest import LAMBDA06_OPTIONS

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)

pytestmark = pytest.mark.fem


def test_verify_fig4_quick(tmp_path):
    from coatimpact.verification.fig4 import main
    assert main(["--quick", "--out", str(tmp_path)]) == 0
    report = (tmp_path / "report.md").read_text()
    for section in ("## Verdict", "## FEM convergence", "## Which FEM depth", "## Outer radius",
                    "## Friction (mu = 0.01) on one impact"):
        assert section in report
    assert "FEM runs that failed" not in report
    for png in ("fig4.png", "figA5_fem.png", "fig7_8_10_fem.png", "fig9.png"):
        assert (tmp_path / png).stat().st_size > 10_000
    with h5py.File(tmp_path / "fig4.h5") as f:
        assert "lambda_0.6/fem" in f and "code_revision" in f["lambda_0.6/fem"].attrs


def test_calibrate_gamma_quick(tmp_path):
    from coatimpact.calibration.run import main
    assert main(["--quick", "--out", str(tmp_path)]) == 0
    report = (tmp_path / "report_quick.md").read_text()
    assert "## gamma1 fits" in report and "## Sensitivity" in report and "locking check" in report
    coeffs = json.loads((tmp_path / "gamma_coefficients_quick.json").read_text())
    assert len(coeffs["G"]) == 6 and len(coeffs["g"]) == 10 and coeffs["quick"] is True
    assert (tmp_path / "fig2.png").exists() and (tmp_path / "figA3.png").exists()


def test_fem_check_cli(capsys):
    from coatimpact.cli import main
    rc = main(["fem-check", *LAMBDA06_OPTIONS])
    out = capsys.readouterr().out
    assert rc == 0 and "regime: deep" in out and "e [-]" in out and "peak film strain" in out

"""Resumable sweeps: finished cases are skipped, a corrupt case file is detected and redone."""
import pytest

import dolfinx_solver  # noqa: E402,F401  (a missing FEM stack fails the run; it never skips)

from calibration.cases import static_case  # noqa: E402
from fem.static import StaticSettings  # noqa: E402
from verification.sweep import SweepPoint, case_file, load_point, run_sweep  # noqa: E402

pytestmark = pytest.mark.fem


def test_sweep_resumes_and_redoes_a_corrupt_case(tmp_path):
    s = StaticSettings(contact_size=2e-5, load_steps=2, max_depth_ratio=0.2)
    points = [SweepPoint(static_case(18, 4), s, "a"), SweepPoint(static_case(30, 4), s, "b")]
    logs = []
    first = run_sweep(points, tmp_path, workers=1, log=logs.append)
    assert all(r is not None for r in first) and "2 to run" in logs[0]
    assert first[0]["case"]["plate_youngs_modulus"] == pytest.approx(18 * 4e9)
    assert "version_dolfinx" in first[0] and "code_revision" in first[0]
    # interrupted sweep: a truncated file and a foreign file are not accepted
    path = case_file(tmp_path, points[1])
    path.write_bytes(path.read_bytes()[:200])
    assert load_point(path, points[1]) is None
    assert load_point(case_file(tmp_path, points[0]), points[1]) is None
    logs.clear()
    second = run_sweep(points, tmp_path, workers=1, log=logs.append)
    assert "1 already done, 1 to run" in logs[0]
    assert second[1]["gamma_final"] == pytest.approx(first[1]["gamma_final"], rel=1e-10)
    logs.clear()
    run_sweep(points, tmp_path, workers=1, log=logs.append)
    assert "0 to run" in logs[0]

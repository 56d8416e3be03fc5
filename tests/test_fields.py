"""Field output for ParaView (fem.fields) and the pictures (verification.pictures).

The files are read back with meshio (not with the writer's code) and checked against quantities the solvers
compute by other code paths: the contact force (static: the Gauss-point force form of fem.contact; impact: the
nodal sum of NodalContact) against the integral of the written pressure field, and the bottom reaction (the
assembled elastic residual at the bottom DOFs) against the volume integral of the written sigma_zz.
"""
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)
import meshio

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.table_a2 import table_a2_case
from coatimpact.fem.dynamic import DynamicSettings
from coatimpact.runs.solve import run_impact
from coatimpact.fem.fields import FIELDS, field_folder
from coatimpact.fem.static import StaticSettings
from coatimpact.runs.solve import run_indentation

pytestmark = pytest.mark.fem
STATIC = StaticSettings(load_steps=2, contact_size=2e-5)
IMPACT = DynamicSettings(contact_size=4e-5, steps_per_contact=40)


def read(folder):
    """(index, points, triangles, [(t, point data, cell data)]) of a fields folder, by meshio."""
    index = json.loads((folder / "index.json").read_text())
    with meshio.xdmf.TimeSeriesReader(folder / "fields.xdmf") as r:
        points, cells = r.read_points_cells()
        steps = [r.read_data(k) for k in range(r.num_steps)]
    return index, points, cells[0].data, steps


def top_edges(points, tri):
    """The mesh edges on the top surface z = 0 (both ends there)."""
    on_top = np.abs(points[:, 1]) < 1e-12
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    return np.unique(np.sort(e[on_top[e].all(axis=1)], axis=1), axis=0)


def pressure_force(points, tri, q):
    """2 pi int q r dr over the top surface, exact for a field linear on each edge (Simpson on q r)."""
    e = top_edges(points, tri)
    ra, rb, qa, qb = points[e[:, 0], 0], points[e[:, 1], 0], q[e[:, 0]], q[e[:, 1]]
    return 2 * math.pi * np.sum(np.abs(rb - ra) / 6 * (qa * (2 * ra + rb) + qb * (ra + 2 * rb)))


@pytest.fixture(scope="module")
def static_run(tmp_path_factory):
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    folder = tmp_path_factory.mktemp("static") / "fields"
    return case, run_indentation(case, STATIC, fields_dir=folder), folder


@pytest.fixture(scope="module")
def impact_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("impact") / "fields"
    return run_impact(table_a2_case(0.6), IMPACT, fields_dir=folder), folder


def test_field_folder_beside_the_record(tmp_path):
    assert field_folder(tmp_path / "runs" / "case_abc.h5") == tmp_path / "runs" / "fields" / "case_abc"
    with pytest.raises(ValueError, match="h5"):
        field_folder(tmp_path / "case_abc.txt")
    with pytest.raises(ValueError, match="record"):
        field_folder(None)


def test_static_fields_pressure_integral_and_stress(static_run):
    """Final load step: 2 pi int p r dr of the written pressure = the Gauss-point contact force (1e-6), and the
    virtual work of v = (0, z): int sigma_zz dV = z_bottom x bottom reaction (the top surface z = 0 does no work),
    from the written cell averages (sum_c sigma_c |c|, |c| = 2 pi r_centroid area)."""
    case, res, folder = static_run
    index, points, tri, steps = read(folder)
    (t, pd, cd), = steps
    assert set(pd) | set(cd) == set(FIELDS) == set(index["fields"])
    assert index["complete"] and index["times"] == [t] == [res.depth[-1]]
    q = pd["contact_pressure"].ravel()
    err = pressure_force(points, tri, q) / res.force_contact[-1] - 1
    print(f"static: 2 pi int p r dr vs contact force: relative error {err:.2e}")
    assert abs(err) < 1e-6
    x = points[tri, :2]
    area = 0.5 * np.abs((x[:, 1, 0] - x[:, 0, 0]) * (x[:, 2, 1] - x[:, 0, 1])
                        - (x[:, 2, 0] - x[:, 0, 0]) * (x[:, 1, 1] - x[:, 0, 1]))
    volume = 2 * math.pi * area * x[:, :, 0].mean(axis=1)
    z_bottom = -case.film_thickness - case.plate_thickness
    err_s = np.sum(cd["stress_zz"][0].ravel() * volume) / (z_bottom * res.force_reaction[-1]) - 1
    print(f"static: int sigma_zz dV vs z_bottom x reaction: relative error {err_s:.2e}")
    assert abs(err_s) < 1e-6
    # the lumped pressure's support ends at the first vertex beyond the recorded contact radius
    r_last = points[np.unique(top_edges(points, tri)), 0][q[np.unique(top_edges(points, tri))] > 0].max()
    assert res.contact_radius[-1] < r_last <= res.contact_radius[-1] + 1.5 * STATIC.contact_size
    film = cd["material"][0].ravel() == 1
    assert np.all((x[:, :, 1].mean(axis=1) > -case.film_thickness) == film)
    assert np.all(cd["strain_zz"][0].ravel()[film & (x[:, :, 0].mean(axis=1) < 0.5 * res.contact_radius[-1])] < 0)


def test_impact_fields_instants_and_force(impact_run):
    """About 20 instants over the contact plus start, separation and end, increasing, the same in the XDMF and
    the index; at every written instant 2 pi int p r dr = the nodal contact force of the run's history (1e-6 of
    the peak force)."""
    run, folder = impact_run
    index, points, tri, steps = read(folder)
    times = np.array([t for t, _, _ in steps])
    assert np.array_equal(times, index["times"]) and np.all(np.diff(times) > 0)
    events = [i["event"] for i in index["instants"]]
    assert events[0] == "start" and events[-1] == "end" and events.count("separation") == 1
    assert 16 <= events.count("contact") <= 26
    # the separation instant is the step at which the solver detects it (the scalars interpolate within it)
    assert abs(times[events.index("separation")] - run.scalars["contact_duration"]) <= index["dt"]
    h = run.history
    peak = h["contact_force"].max()
    errs = []
    for t, pd, _ in steps:
        k = int(np.argmin(np.abs(h["t"] - t)))
        assert h["t"][k] == pytest.approx(t, rel=1e-12)
        errs.append((pressure_force(points, tri, pd["contact_pressure"].ravel()) - h["contact_force"][k]) / peak)
    k_max = int(np.argmax(index["contact_force"]))
    print(f"impact: {len(times)} instants; pressure integral vs force: max error {np.max(np.abs(errs)):.2e} of the "
          f"peak; at the largest-force instant (t = {times[k_max]:.3e} s) {errs[k_max]:.2e}")
    assert np.max(np.abs(errs)) < 1e-6
    assert np.all(steps[0][1]["displacement"] == 0.0)


def test_log_stretch_is_the_matrix_logarithm():
    """strain_zz of finite strain is (ln V)_zz; fem.fields.log_stretch against scipy's logm of F F^T / 2 for an
    affine (r, z) deformation with shear, at a point (hoop stretch 1 + u_r/r)."""
    import scipy.linalg
    import ufl
    from dolfinx import fem, mesh
    from mpi4py import MPI
    from coatimpact.fem.strain import deformation_gradient
    from coatimpact.fem.fields import log_stretch
    from coatimpact.fem.forms import compile_expression
    msh = mesh.create_rectangle(MPI.COMM_SELF, [[1.0, 0.0], [2.0, 1.0]], [1, 1])
    V = fem.functionspace(msh, ("Lagrange", 1, (2,)))
    u = fem.Function(V)
    G = np.array([[0.3, -0.2], [0.25, -0.35]])
    u.interpolate(lambda x: G @ x[:2])
    r = ufl.SpatialCoordinate(msh)[0]
    expr = compile_expression(log_stretch(deformation_gradient(u, r)), np.array([[1 / 3, 1 / 3]]))
    got = expr.eval(msh, np.array([0], dtype=np.int32)).reshape(3, 3)
    x = msh.geometry.x[msh.geometry.dofmaps[0][0], :2].mean(axis=0)
    F = np.eye(3)
    F[:2, :2] += G
    F[2, 2] = 1 + (G @ x)[0] / x[0]
    assert np.allclose(got, 0.5 * scipy.linalg.logm(F @ F.T).real, atol=1e-12)


def test_pictures_render_off_screen(static_run, impact_run, tmp_path):
    """The contact picture (pyvista off screen on this headless machine) from the files, and the gamma1
    contours from the committed coefficients."""
    from coatimpact.calibration.figures import gamma1_contour
    from coatimpact.verification.pictures import contact_picture, pressure_integral, read_fields
    case, res, folder = static_run
    png, caption = contact_picture(folder, tmp_path / "static.png")
    assert png.stat().st_size > 50_000 and "static indentation" in caption
    assert pressure_integral(read_fields(folder), 0) == pytest.approx(res.force_contact[-1], rel=1e-6)
    run, folder = impact_run
    png, caption = contact_picture(folder, tmp_path / "impact.png")
    assert png.stat().st_size > 50_000 and "impact" in caption and "t = " in caption
    png, text = gamma1_contour(tmp_path / "gamma1.png", caption="test")
    assert png.stat().st_size > 50_000 and "%" in text
    with pytest.raises(ValueError, match="instant"):
        contact_picture(folder, tmp_path / "x.png", instant=1000)


MPI_SCRIPT = textwrap.dedent("""
    import sys
    from mpi4py import MPI
    from coatimpact.analytic.case import table_a1_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.runs.solve import run_indentation
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    run_indentation(case, StaticSettings(load_steps=1, contact_size=4e-5, solver="snes"), comm=MPI.COMM_WORLD,
                      fields_dir=sys.argv[1])
""")


def test_distributed_static_fields_equal_the_serial_ones(tmp_path):
    """`mpiexec -n 2` (distributed mesh, SNES): rank 0 gathers the fields; the files hold the serial run's points,
    cells and values (matched by coordinates) to round-off."""
    case = table_a1_case(0.9e-3).with_(plate_youngs_modulus=18 * 4e9)
    run_indentation(case, StaticSettings(load_steps=1, contact_size=4e-5, solver="snes"),
                      fields_dir=tmp_path / "serial")
    (tmp_path / "job.py").write_text(MPI_SCRIPT)
    cmd = [str(Path(sys.executable).parent / "mpiexec"), "-n", "2", sys.executable, "-m", "mpi4py",
           str(tmp_path / "job.py"), str(tmp_path / "mpi")]
    proc = subprocess.Popen(cmd, env=dict(os.environ, OMP_NUM_THREADS="1"), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=240)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail(f"the MPI job did not finish in 240 s: {proc.communicate()}")
    assert proc.returncode == 0, f"MPI job failed:\n{out}\n{err}"
    (a_idx, a_pts, a_tri, ((_, a_pd, a_cd),)), (b_idx, b_pts, b_tri, ((_, b_pd, b_cd),)) = (
        read(tmp_path / "serial"), read(tmp_path / "mpi"))

    def order(x):
        k = np.round(x[:, :2] * 1e10).astype(np.int64)
        return np.lexsort((k[:, 1], k[:, 0]))
    i, j = order(a_pts), order(b_pts)
    ci, cj = order(a_pts[a_tri].mean(axis=1)), order(b_pts[b_tri].mean(axis=1))
    assert np.allclose(a_pts[i], b_pts[j], rtol=0, atol=1e-15) and len(ci) == len(cj)
    assert np.allclose(a_pts[a_tri].mean(axis=1)[ci], b_pts[b_tri].mean(axis=1)[cj], rtol=0, atol=1e-15)
    for name in ("displacement", "contact_pressure"):
        scale = np.abs(a_pd[name]).max()
        assert np.abs(a_pd[name][i] - b_pd[name][j]).max() <= 1e-10 * scale, name
    for name in ("von_mises", "stress_zz", "strain_zz", "material"):
        va, vb = a_cd[name][0].ravel()[ci], b_cd[name][0].ravel()[cj]
        assert np.abs(va - vb).max() <= 1e-10 * np.abs(va).max(), name
    assert pressure_force(b_pts, b_tri, b_pd["contact_pressure"].ravel()) == pytest.approx(
        b_idx["contact_force"][0], rel=1e-6)

"""One static case on a distributed mesh (MPI.COMM_WORLD, `mpiexec -n 2`) gives the serial run's answer.

The case: calibration.cases.static_case(18, 9), the SNES path (`StaticSettings(solver="snes")`, the one that runs
distributed: `fem.static` module docstring), contact element 0.015 mm, 4 load steps to delta = 0.4 (2h1). It is
solved here in this process on MPI.COMM_SELF and in a subprocess

    .venv/bin/mpiexec -n 2 .venv/bin/python -m mpi4py <script> <out.json>

on MPI.COMM_WORLD: Gmsh meshes on rank 0, dolfinx partitions the mesh (at this size both ranks own part of the
contact zone and of the fixed bottom, so the contact force, the reaction and the contact radius are sums and
gathers over the ranks), SNES + MUMPS solve in parallel. `python -m mpi4py` aborts every rank when one raises,
so a failure ends the job instead of leaving the other rank waiting; the job runs in its own process group and
is killed with it on a time-out. Asserted: gamma at every load step equal to 1e-8 (relative), the contact force
and the bottom reaction to 1e-8, the contact radius and the axis film strain to 1e-8, the same DOFs and mesh;
and, in the MPI job, the condensed solvers ("auto", "schur", "condensed") refused with a ValueError naming
StaticSettings.solver. About 10 s.
"""
import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from coatimpact.calibration.cases import static_case
from coatimpact.fem.static import StaticSettings
from coatimpact.runs.solve import run_indentation
from coatimpact.runs.provenance import REPO

pytestmark = pytest.mark.fem

MPIEXEC = Path(sys.executable).parent / "mpiexec"
RANKS = 2
PAIR = (18, 9)
SETTINGS = dict(solver="snes", contact_size=1.5e-5, load_steps=4)
TIMEOUT = 240     # s, the MPI job (about 5 s alone on the machine)
SCRIPT = textwrap.dedent('''
    import json, sys
    from mpi4py import MPI
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.runs.solve import run_indentation

    comm = MPI.COMM_WORLD
    case = static_case(*json.loads(sys.argv[2]))
    options = json.loads(sys.argv[3])
    refused = {}
    for solver in ("auto", "schur", "condensed"):
        try:
            run_indentation(case, StaticSettings(**dict(options, solver=solver)), comm=comm)
        except ValueError as exc:
            refused[solver] = str(exc)
    r = run_indentation(case, StaticSettings(**options), comm=comm)
    # every rank holds the same result: compare them here
    same = comm.allgather(r.gamma.tolist()) == [r.gamma.tolist()] * comm.size
    if comm.rank == 0:
        out = dict(ranks=comm.size, same_on_all_ranks=same, gamma=r.gamma.tolist(), fc=r.force_contact.tolist(),
                   fr=r.force_reaction.tolist(), a=r.contact_radius.tolist(), film=r.film_compression_ratio.tolist(),
                   depth=r.depth.tolist(), dofs=r.dofs, mesh=r.mesh_info, refused=refused)
        with open(sys.argv[1], "w") as f:
            json.dump(out, f)
''')


def run_mpi(tmp_path: Path) -> dict:
    script, out = tmp_path / "distributed_case.py", tmp_path / "distributed_case.json"
    script.write_text(SCRIPT)
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    cmd = [str(MPIEXEC), "-n", str(RANKS), sys.executable, "-m", "mpi4py", str(script), str(out),
           json.dumps(PAIR), json.dumps(SETTINGS)]
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)      # mpiexec and its ranks
        stdout, stderr = proc.communicate()
        pytest.fail(f"the MPI job did not finish in {TIMEOUT} s:\n{stdout}\n{stderr}")
    assert proc.returncode == 0 and out.exists(), f"MPI job failed (exit {proc.returncode}):\n{stdout}\n{stderr}"
    return json.loads(out.read_text())


def test_distributed_static_case_matches_serial(tmp_path):
    serial = run_indentation(static_case(*PAIR), StaticSettings(**SETTINGS))
    dist = run_mpi(tmp_path)

    assert dist["ranks"] == RANKS and dist["mesh"]["mpi_processes"] == RANKS
    assert dist["same_on_all_ranks"]
    assert dist["dofs"] == serial.dofs
    for key in ("cells", "vertices", "contact_dofs"):
        assert dist["mesh"][key] == serial.mesh_info[key], key
    np.testing.assert_array_equal(dist["depth"], serial.depth)
    gamma = np.array(dist["gamma"])
    rel = np.abs(gamma / serial.gamma - 1)
    print(f"\ngamma serial {serial.gamma}\ngamma mpi -n {RANKS} {gamma}\nmax relative difference {rel.max():.2e}")
    np.testing.assert_allclose(gamma, serial.gamma, rtol=1e-8, atol=0)
    np.testing.assert_allclose(dist["fc"], serial.force_contact, rtol=1e-8, atol=0)
    np.testing.assert_allclose(dist["fr"], serial.force_reaction, rtol=1e-8, atol=0)
    np.testing.assert_allclose(dist["a"], serial.contact_radius, rtol=1e-8, atol=0)
    np.testing.assert_allclose(dist["film"], serial.film_compression_ratio, rtol=1e-8, atol=0)

    assert set(dist["refused"]) == {"auto", "schur", "condensed"}, dist["refused"]
    for solver, message in dist["refused"].items():
        assert "StaticSettings.solver" in message and "solver='snes'" in message, (solver, message)

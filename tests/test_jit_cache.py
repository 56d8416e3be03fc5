"""A compilation killed half-way does not block the next process that needs the same form.

FFCx marks a compilation in progress by its placeholder `<module>.c` and its end by `<module>.c.cached`; a process
killed in between leaves the placeholder, and another process needing that form would wait for it (FFCx's
`timeout`, the project's JIT_TIMEOUT = 600 s) and then fail. Here a child process starts compiling a form in a
fresh cache folder, stops inside the C compilation (FFCx's own placeholder written), and is killed with SIGKILL;
this process then compiles the same form in that folder with FFCx's wait cut to 5 s: without the lock's clean-up
it would time out.
"""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from coatimpact.fem.forms import LOCK_NAME, stale_placeholders

pytestmark = pytest.mark.fem

FORM = '''
import dolfinx_solver  # noqa: F401
import dolfinx, ufl
from mpi4py import MPI
mesh = dolfinx.mesh.create_unit_square(MPI.COMM_SELF, 2, 2)
u = dolfinx.fem.Function(dolfinx.fem.functionspace(mesh, ("Lagrange", 2)))
form = (u ** 3 + ufl.sin(u)) * ufl.dx
'''

CHILD = FORM + '''
import sys, time
import ffcx.codegeneration.jit as ffcx_jit
from coatimpact.fem.forms import compile_form

def stuck(*args, **kwargs):             # in the C compilation step: the placeholder exists, .c.cached does not
    print("compiling", flush=True)
    time.sleep(600)

ffcx_jit._compile_objects = stuck
compile_form(form, extra_jit_options={"cache_dir": sys.argv[1]})
'''


def test_a_compilation_killed_half_way_does_not_block_the_next(tmp_path):
    cache = tmp_path / "jit"
    child = subprocess.Popen([sys.executable, "-c", textwrap.dedent(CHILD), str(cache)], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, start_new_session=True,
                             env={**os.environ, "OMP_NUM_THREADS": "1"})
    try:
        line = child.stdout.readline()
        assert line.strip() == "compiling", line + child.stdout.read()
        placeholders = stale_placeholders(cache)
        assert len(placeholders) == 1, sorted(p.name for p in cache.iterdir())
    finally:
        os.killpg(child.pid, signal.SIGKILL)
        child.wait(timeout=30)
    assert stale_placeholders(cache) == placeholders          # the kill left FFCx's placeholder behind

    namespace = {}
    exec(textwrap.dedent(FORM), namespace)
    from coatimpact.fem.forms import compile_form
    t0 = time.monotonic()
    compiled = compile_form(namespace["form"], extra_jit_options={"cache_dir": str(cache), "timeout": 5})
    assert compiled is not None and time.monotonic() - t0 < 120
    assert stale_placeholders(cache) == []
    assert placeholders[0].with_suffix(".c.cached").exists()       # the same module, compiled this time
    assert placeholders[0].with_suffix(".c.failed").exists()       # the killed one's placeholder, set aside
    assert (cache / LOCK_NAME).exists()

"""`make bench` leaves nothing running: each timing subprocess of bench/ dies with the bench process.

The children are started with `preexec_fn=set_parent_death_signal` (Linux PR_SET_PDEATHSIG, as the sweep workers):
checked in the source of every bench script, and by killing a parent that started a child that way.
"""
import ast
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "bench"


def subprocess_calls(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in ("run", "Popen")
                and isinstance(node.func.value, ast.Name) and node.func.value.id == "subprocess"):
            yield node


def test_every_long_bench_subprocess_dies_with_its_parent():
    # every subprocess of bench/ but the short `git` queries sets the parent-death signal
    missing = []
    for path in sorted(BENCH.glob("*.py")):
        for call in subprocess_calls(path):
            if "git" in ast.unparse(call.args[0]) if call.args else False:
                continue
            if not any(k.arg == "preexec_fn" and ast.unparse(k.value) == "set_parent_death_signal" for k in call.keywords):
                missing.append(f"{path.name}:{call.lineno}")
    assert not missing, f"subprocesses that would outlive the bench process: {missing}"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_a_child_started_that_way_dies_when_its_parent_is_killed(tmp_path):
    pid_file = tmp_path / "child.pid"
    parent = subprocess.Popen([sys.executable, "-c", (
        "import subprocess, sys, time\n"
        "from coatimpact.runs.processes import set_parent_death_signal\n"
        "c = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(120)'], "
        "preexec_fn=set_parent_death_signal)\n"
        f"open({str(pid_file)!r}, 'w').write(str(c.pid))\n"
        "time.sleep(120)\n")])
    deadline = time.monotonic() + 60
    while not (pid_file.exists() and pid_file.read_text()) and time.monotonic() < deadline:
        time.sleep(0.05)
    child = int(pid_file.read_text())
    parent.send_signal(signal.SIGKILL)
    parent.wait(timeout=30)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            return
        with open(f"/proc/{child}/stat") as f:     # a zombie (reaped by init later) has ended too
            if f.read().split(")")[-1].split()[0] == "Z":
                return
        time.sleep(0.05)
    os.kill(child, signal.SIGKILL)
    pytest.fail("the child outlived its killed parent")

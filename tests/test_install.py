"""`pip install .` (not editable) into a fresh venv, then the console script from another folder.

The fresh venv gets the project venv's third-party packages (numpy, scipy, h5py, matplotlib,
setuptools, pip) through a path line in a .pth file: a path line only appends that folder to
sys.path, it does not run the .pth files inside it, so the project venv's editable-install finder
(which maps `coatimpact` to the working tree) stays out. Installed, the project claims the one import name
`coatimpact`: `import fem` (or analytic, meshing, ...) must fail there. The project itself is installed from a copy
of the working tree with --no-deps --no-build-isolation (offline, no build in the repository).
"""
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from conftest import LAMBDA06_OPTIONS

REPO = Path(__file__).resolve().parents[1]
FOLDERS = ("coatimpact", "analytic", "meshing", "calculix", "fem", "calibration", "verification")  # package-dir


def run(cmd, cwd, env, timeout=300):
    p = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert p.returncode == 0, f"{cmd} -> {p.returncode}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}"
    return p


def test_installed_package_runs_from_another_folder(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    for f in ("pyproject.toml", "README.md"):
        shutil.copy2(REPO / f, src / f)
    for pkg in FOLDERS:
        shutil.copytree(REPO / pkg, src / pkg, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    py = venv / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV",
                                                             "COATIMPACT_GAMMA_COEFFICIENTS")}
    env.update(OMP_NUM_THREADS="1", PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_CACHE_DIR="1")
    site = Path(run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp_path, env)
                .stdout.strip())
    (site / "project_venv.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")

    # before the install: `coatimpact` must not be importable (the editable finder did not leak in)
    probe = subprocess.run([py, "-c", "import coatimpact"], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert probe.returncode != 0 and "ModuleNotFoundError" in probe.stderr

    run([py, "-m", "pip", "install", "--no-deps", "--no-build-isolation", "--quiet", str(src)], tmp_path, env)
    shutil.rmtree(src)   # the installed copy must not depend on the source folder

    where = run([py, "-c", "import coatimpact, coatimpact.analytic.contact as c; print(coatimpact.__file__); "
                           "print(c.DEFAULT_COEFFICIENTS)"], tmp_path, env).stdout.split()
    assert Path(where[0]).is_relative_to(site) and Path(where[1]).is_relative_to(site)
    assert Path(where[1]).is_file()                                  # the package data was installed
    # one import name: no top-level fem, analytic, meshing, calibration or verification was installed
    for name in FOLDERS[1:]:
        probe = subprocess.run([py, "-c", f"import {name}"], cwd=tmp_path, env=env, capture_output=True, text=True)
        assert probe.returncode != 0 and "ModuleNotFoundError" in probe.stderr, name
    assert sorted(p.name for p in site.iterdir() if p.is_dir() and not p.name.endswith(("-info", "__pycache__"))) \
        == ["coatimpact"]
    # the Python API of the manual (docs/python-api.md)
    api = run([py, "-c", "import coatimpact; case = coatimpact.preset('table-a2:0.6'); "
                         "print(coatimpact.predict(case).restitution)"], tmp_path, env)
    assert 0.0 < float(api.stdout.split()[-1]) < 1.0

    opts = list(LAMBDA06_OPTIONS)
    opts[opts.index("--film-poisson-ratio") + 1] = "0.3"
    script = venv / "bin" / "coatimpact"
    p = run([script, "predict", *opts], tmp_path, env)
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("gamma source:")]
    assert len(line) == 1 and str(site) in line[0]
    gamma2 = float(re.search(r"gamma2 = ([0-9.]+)", line[0]).group(1))
    assert abs(gamma2 - 1.0) > 1e-3          # Eq. (64) at nu1 = 0.3 from the installed coefficients
    assert "regime: deep" in p.stdout


def canonical(name: str) -> str:
    """A distribution name in PEP 503's normal form (case, '-', '_', '.' folded)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def locked_versions() -> dict[str, str]:
    """name -> version of every line `name==version` of requirements.lock (`make lock`)."""
    out = {}
    for line in (REPO / "requirements.lock").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, sep, version = line.partition("==")
            assert sep, f"requirements.lock: {line!r} is not pinned with =="
            out[canonical(name)] = version.strip()
    return out


def test_the_venv_holds_exactly_the_locked_versions():
    # The Makefile's venv installs with the lock as constraints: every locked package at its version, and no
    # package that the lock does not name (a dependency resolved afresh would show up here).
    # only the venv's site-packages: once imported, setuptools puts its vendored copies (their own dist-info, other
    # versions) on sys.path, and a plain distributions() would see them after any test that imported it
    import importlib.metadata as md
    site = sorted({sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]})
    installed = {canonical(d.metadata["Name"]): d.version for d in md.distributions(path=site)}
    installed.pop("coatimpact", None)
    lock = locked_versions()
    assert {"numpy", "scipy", "dolfinx-solver-real", "gmsh", "pytest", "pip", "setuptools"} <= set(lock)
    differ = {n: (installed.get(n), v) for n, v in lock.items() if installed.get(n) != v}
    extra = sorted(set(installed) - set(lock))
    assert not differ, f"installed vs locked versions differ (run `make clean test`): {differ}"
    assert not extra, f"installed but not in requirements.lock (run `make lock`): {extra}"


def test_pyproject_pins_agree_with_the_lock():
    # every version pyproject.toml pins is the lock's version of that package
    import tomllib
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    specs = project["dependencies"] + [d for group in project["optional-dependencies"].values() for d in group]
    lock = locked_versions()
    for spec in specs:
        name, _, version = spec.partition("==")
        assert lock.get(canonical(name)) == version, f"pyproject {spec!r} vs lock {lock.get(canonical(name))!r}"

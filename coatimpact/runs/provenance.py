"""Provenance of a run: the code revision, the solver sources' hash (the code part of a run's key), the library
versions, the host and the date.

- `source_hash()`: sha256 of the solver sources (the modules an impact or an indentation executes, SOLVER_ROOTS,
  and the project modules they import, recursively: `solver_sources`), the code identity that goes into a run's
  cache key (`coatimpact.runs.sweep.SweepPoint.key`) and into its provenance. The run's sizes are not computed by
  that code: they are resolved beforehand (meshing.sizing, from the theory) and enter the key as numbers
  (meshing.discretisation), so the reduced models, the sizing rule, the deck writers, a report, a CLI help text
  or a study do not enter it; `source_hash(roots=PLATE_KERNEL_ROOTS)` is the same for the plate's step response
  (fem.plate_kernel, the key of calibration.plate_kernel's runs);
- `provenance(**extra)`: the attributes every stored result carries (`coatimpact.runs.store`, the jobs'
  findings files).

The repository's folders are subpackages of one import name (`module_name`, `module_file`): `fem/static.py` is
`coatimpact.fem.static`, `coatimpact/runs/store.py` is `coatimpact.runs.store`.
"""
from __future__ import annotations

import ast
import datetime as _dt
import functools
import hashlib
import platform
import subprocess
from pathlib import Path

import h5py
import numpy as np

REPO = Path(__file__).resolve().parents[2]
#: The modules an impact (fem.dynamic) or a static indentation (fem.static) executes: they, and the project modules
#: they import (`solver_sources`), identify the solver code (the cache key of a run includes it). fem/__init__.py
#: runs on the way in (it loads the PETSc wheel).
SOLVER_ROOTS = ("fem/__init__.py", "fem/dynamic.py", "fem/static.py")
#: Likewise for the plate's step response under a load step (fem.plate_kernel: calibration.plate_kernel's runs).
PLATE_KERNEL_ROOTS = ("fem/__init__.py", "fem/plate_kernel.py")
#: The import name; its subpackages are the repository's top-level folders (pyproject.toml's package-dir).
PROJECT = "coatimpact"


def code_revision() -> str:
    """The git revision of the repository, with "+dirty" if tracked files differ from it ("unknown" without git)."""
    try:
        rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True,
                             check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout.strip()
        return rev + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


#: Hex digits of a revision as reports show it (`short_revision`).
SHORT_REVISION_DIGITS = 12


def short_revision(revision: str) -> str:
    """A revision as reports show it: a full (40-digit) git hash cut to SHORT_REVISION_DIGITS, its mark ("+dirty")
    kept; anything else ("unknown", an already short hash) as it is."""
    base, plus, mark = str(revision).partition("+")
    return (base[:SHORT_REVISION_DIGITS] if len(base) == 40 else base) + plus + mark


def module_name(rel: str) -> tuple[str, str]:
    """(dotted module name, its package) of a repository file: 'fem/static.py' -> ('coatimpact.fem.static',
    'coatimpact.fem'); 'fem/__init__.py' -> ('coatimpact.fem', 'coatimpact.fem')."""
    parts = rel[:-3].split("/")
    parts = parts[1:] if parts[0] == PROJECT else parts
    if parts[-1] == "__init__":
        name = ".".join([PROJECT, *parts[:-1]])
        return name, name
    return ".".join([PROJECT, *parts]), ".".join([PROJECT, *parts[:-1]])


def module_file(repo: Path, name: str) -> str | None:
    """The repository file of a dotted project module name, or None (not a module: a function or class)."""
    parts = name.split(".")[1:]
    if not parts:
        return f"{PROJECT}/__init__.py"
    for folder in (Path(*parts), Path(PROJECT, *parts)):     # a subpackage folder, or a module of the front
        for cand in (folder.with_suffix(".py"), folder / "__init__.py"):
            if (repo / cand).is_file():
                return cand.as_posix()
    return None


def imported_names(repo: Path, rel: str) -> list[tuple[int, str]]:
    """(line, dotted name) of every name that the repository file `rel` imports, module- or function-level,
    relative imports resolved against its package; `from package import name` gives both `package` and
    `package.name` (the name may be a module)."""
    _, package = module_name(rel)
    names = []
    for node in ast.walk(ast.parse((repo / rel).read_bytes())):
        if isinstance(node, ast.Import):
            names.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            names.append((node.lineno, module))
            names.extend((node.lineno, f"{module}.{a.name}") for a in node.names)      # `from package import module`
    return names


def is_project_name(name: str) -> bool:
    """Whether a dotted name lies in the project (`coatimpact` or below it)."""
    return name == PROJECT or name.startswith(PROJECT + ".")


def imported_project_modules(repo: Path, rel: str) -> set[str]:
    """Files of the project modules that `rel` imports (module- or function-level, absolute or relative)."""
    files = {module_file(repo, n) for _, n in imported_names(repo, rel) if is_project_name(n)}
    return {f for f in files if f is not None}


def solver_sources(repo: Path = REPO, roots: tuple[str, ...] = SOLVER_ROOTS) -> list[str]:
    """The files `roots` and every project module they import, module- or function-level, recursively (the case,
    the contact force, the mesh generator), sorted. The parent packages' __init__ files that Python runs on the way
    are not followed: `coatimpact/__init__.py` is the API front, not the solver."""
    todo = list(roots)
    seen: set[str] = set()
    while todo:
        rel = todo.pop()
        if rel not in seen:
            seen.add(rel)
            todo.extend(imported_project_modules(repo, rel) - seen)
    return sorted(seen)


@functools.cache
def source_hash(repo: Path = REPO, roots: tuple[str, ...] = SOLVER_ROOTS) -> str:
    """sha256 (hex) over the path and text of every solver source (`solver_sources` of `roots`) of the repository
    at `repo`, in sorted path order. Computed once per process: any change to the solver code changes it."""
    missing = [r for r in roots if not (repo / r).is_file()]
    if missing:
        raise RuntimeError(f"solver sources {', '.join(missing)} not found in {repo}")
    files = solver_sources(repo, roots)
    h = hashlib.sha256()
    for rel in files:
        data = (repo / rel).read_bytes()
        h.update(f"{rel}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


def library_versions() -> dict:
    """Versions of Python and of the numerical libraries (and of the FEM stack, where it is installed)."""
    import scipy
    versions = {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
                "h5py": h5py.__version__}
    try:  # FEM stack, if present
        import dolfinx_solver  # noqa: F401  (must precede dolfinx)
        import dolfinx
        from petsc4py import PETSc
        import gmsh
        versions.update(dolfinx=dolfinx.__version__, petsc=".".join(map(str, PETSc.Sys.getVersion())),
                        gmsh=gmsh.__version__)
    except ImportError:
        pass
    return versions


def stamp() -> dict:
    """Code revision and date (UTC): what a job's summary and findings record (no solver hash, no FEM imports)."""
    return {"code_revision": code_revision(), "date": _dt.datetime.now(_dt.timezone.utc).isoformat()}


def provenance(**extra) -> dict:
    """Code revision, solver source hash, date, host and library versions (`version_<name>`), plus `extra`."""
    s = stamp()
    out = {"code_revision": s["code_revision"], "code_source_hash": source_hash(), "date": s["date"],
           "host": platform.node(), **{f"version_{k}": v for k, v in library_versions().items()}}
    out.update(extra)
    return out

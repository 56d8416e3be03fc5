"""HDF5 results with provenance (inputs, settings, code revision, library versions, date)."""
from __future__ import annotations

import datetime as _dt
import json
import platform
import subprocess
from pathlib import Path

import h5py
import numpy as np

REPO = Path(__file__).resolve().parents[1]


def code_revision() -> str:
    try:
        rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True,
                             check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout.strip()
        return rev + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def library_versions() -> dict:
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


def provenance(**extra) -> dict:
    out = {"code_revision": code_revision(), "date": _dt.datetime.now(_dt.timezone.utc).isoformat(),
           "host": platform.node(), **{f"version_{k}": v for k, v in library_versions().items()}}
    out.update(extra)
    return out


def write_attrs(obj, attrs: dict) -> None:
    for k, v in attrs.items():
        if v is None:
            v = "None"
        elif isinstance(v, (dict, list, tuple)) and not (isinstance(v, (list, tuple)) and v and
                                                       all(isinstance(x, (int, float)) for x in v)):
            v = json.dumps(v, default=str)
        obj.attrs[k] = v


def write_group(path: str | Path, name: str, arrays: dict, attrs: dict, mode: str = "a") -> None:
    """Write one group `name` (replacing it) with datasets and attributes, plus provenance."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(path, mode) as f:
        if name in f:
            del f[name]
        g = f.create_group(name)
        for k, v in arrays.items():
            g.create_dataset(k, data=np.asarray(v))
        write_attrs(g, {**attrs, **provenance()})
        g.attrs["complete"] = True

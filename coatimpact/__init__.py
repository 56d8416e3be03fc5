"""coatimpact: the impact model of a rigid sphere on a coated plate (Pan, Peng, Liu, Wei, IJSS 2023), its
recalibration and its FEM verification.

The Python API in three lines::

    import coatimpact
    case = coatimpact.preset("table-a2:0.6")          # or coatimpact.load_case("case.toml"), CoatedPlateCase(...)
    coatimpact.predict(case).restitution               # e of the model that applies (V0 against V_cr, Eq. 61)

Installed, the project has this one import name. Its subpackages are the repository's top-level folders (the
package-dir mapping of pyproject.toml), except `coatimpact.runs`, which lies in this folder:

- `coatimpact.analytic` is `analytic/`: the paper's theory (numpy/scipy only);
- `coatimpact.meshing` is `meshing/`: the Gmsh mesh, the sizes of a run, the CalculiX/Abaqus deck;
- `coatimpact.fem` is `fem/`: the dolfinx solvers;
- `coatimpact.runs` is `coatimpact/runs/`: the run store, sweeps, provenance (the run key), progress bars;
- `coatimpact.calibration` is `calibration/`: the gamma sweeps and refits;
- `coatimpact.verification` is `verification/`: figures, reports, claim checks, the paper's studies.

Each imports only those above it in this list (tests/test_architecture.py). The command line is `coatimpact`
(`coatimpact --help`).
"""
from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version as _version

from .analytic.case import CoatedPlateCase
from .analytic.presets import case_file_text, load_case, preset, preset_names
from .prediction import Prediction, predict

try:
    __version__ = _version("coatimpact")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = ["CoatedPlateCase", "Prediction", "case_file_text", "load_case", "predict", "preset", "preset_names",
           "__version__"]

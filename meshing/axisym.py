"""Compatibility alias of `meshing.coated_plate` (the module's former name); import from there."""
from .coated_plate import *  # noqa: F401,F403
from .coated_plate import (AXIS, BOTTOM, FILM, INTERFACE, OUTER, PLATE, TOP, MeshSettings,  # noqa: F401
                           build_gmsh_model, create_mesh, quality_summary, write_xdmf)

"""Gmsh meshes of the axisymmetric (r, z) coated plate."""

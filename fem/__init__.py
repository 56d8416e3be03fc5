"""dolfinx solvers for the axisymmetric coated-plate problems.

`dolfinx_solver` (the PyPI wheel's loader) must be imported before dolfinx.
"""
import dolfinx_solver  # noqa: F401

"""dolfinx solvers for the axisymmetric coated-plate problems (Appendix A1 of the paper).

Layout: `film_models` (the film and plate models, one `FilmModel` entry each in `FILM_MODELS`), `strain` (the
axisymmetric kinematics), `elasticity` (stored energies W(u), and the stress of "abaqus-nlgeom", which has none,
by a model's name), `contact` (the
sphere's penetration and the penalty contact, Gauss-point or nodal), `friction` (nodal Coulomb friction, static),
`problem` (mesh, space, materials, forms, supports: one set-up for both solvers), `settings` (shared settings
and their validation), `linalg` (MUMPS factorisations),
`condensed` (Newton with the contact condensed onto the contact DOFs), `static` (indentation,
Fig. 2), `dynamic` (impact, Fig. 4), `impact_scalars` (the impact's scalars from its histories), `results` (what
the solvers return and the run store keeps: ImpactRun, IndentationResult) and `kernel_run` (the plate's step
response, KernelRun), both plain numpy.
`dolfinx_solver` (the PyPI wheel's loader) must be imported before dolfinx: it is, here, where it is installed;
where it is not, the numpy-only modules (`results`, `kernel_run`) still import (a stored run loads without the FEM
stack) and the solver modules fail on their own import of dolfinx.
"""
try:
    import dolfinx_solver  # noqa: F401
except ModuleNotFoundError as exc:  # no FEM stack: only the numpy-only modules can be used
    if exc.name != "dolfinx_solver":
        raise

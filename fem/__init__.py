"""dolfinx solvers for the axisymmetric coated-plate problems (Appendix A1 of the paper).

Layout: `film_models` (the film and plate models, one `FilmModel` entry each in `FILM_MODELS`), `strain` (the
axisymmetric kinematics), `elasticity` (stored energies W(u), and the stress of "abaqus-nlgeom", which has none,
by a model's name), `contact` (the
sphere's penetration and the penalty contact, Gauss-point or nodal), `friction` (nodal Coulomb friction, static),
`problem` (mesh, space, materials, forms, supports: one set-up for both solvers), `settings` (shared settings
and their validation), `linalg` (MUMPS factorisations),
`condensed` (Newton with the contact condensed onto the contact DOFs), `static` (indentation,
Fig. 2), `dynamic` (impact, Fig. 4), `impact_scalars` (the impact's scalars from its histories).
`dolfinx_solver` (the PyPI wheel's loader) must be imported before dolfinx.
"""
import dolfinx_solver  # noqa: F401

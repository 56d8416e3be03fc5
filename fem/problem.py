"""The discrete coated plate, one set-up for the static and the dynamic solver (Appendix A1).

The Gmsh mesh of `meshing.coated_plate` (film on plate, perfect bond), the vector Lagrange space
P_k for u = (u_r, u_z), the DG0 material fields (lambda, mu, rho) of the film and the plate, and
the forms of the elastic energy Pi_el = int W(u) 2 pi r dx (`fem.elasticity`): its residual
R_el = dPi_el/du and tangent K = dR_el/du, the mass M = int rho u.v 2 pi r dx (impact only). A model
without a stored energy ("abaqus-nlgeom") has R_el = int P(u) : grad_axisym(v) 2 pi r dx and
its Gateaux derivative K (not symmetric); its `energy_form` is None and `strain_energy` refuses it.
Supports are Dirichlet conditions on named boundaries: "axis" (u_r = 0), "bottom" and "outer"
(u = 0). The top-surface nodes carry their lumped weights w_i = int phi_i 2 pi r ds (the nodal
contact, `fem.contact`). Everything else (contact, load or time stepping) belongs to the solvers.

Distributed meshes: `comm` (default MPI.COMM_SELF, a serial problem: what sweeps and the dynamic solver use)
may be a larger communicator, e.g. MPI.COMM_WORLD under `mpiexec -n N`; Gmsh then meshes on rank 0 and dolfinx
partitions the mesh (`meshing.coated_plate.create_mesh`). A DOF vector U is then this rank's part of the field,
owned DOFs first and ghosts after (`u.x.array`, length `ndof`); `internal_force` returns its owned and ghost
entries complete (assembled over the ranks), `top` holds the top nodes this rank owns, `owned_sum` and
`gather` reduce over the ranks, `Probe` evaluates on the rank that holds the point. Every rank must call
these methods in the same order (they are collective). In serial all of this is the serial code.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.meshing.coated_plate import AXIS, BOTTOM, FILM, OUTER, PLATE, TOP, MeshSettings, create_mesh, quality_summary
from .forms import compile_form
from .elasticity import TWO_PI, energy_density, lame, residual_density
from .film_models import film_model

SUPPORTS = {"axis": (AXIS, (0,)), "bottom": (BOTTOM, (0, 1)), "outer": (OUTER, (0, 1))}


@dataclass(frozen=True)
class TopSurface:
    """Top-surface nodes sorted by radius: global (u_r, u_z) DOFs, reference radius [m], weight w_i [m^2]."""
    node_dofs: np.ndarray
    r: np.ndarray
    weight: np.ndarray

    def within(self, radius: float) -> "TopSurface":
        keep = self.r <= radius
        return TopSurface(self.node_dofs[keep], self.r[keep], self.weight[keep])


class Probe:
    """Point evaluation of the displacement at fixed reference points."""

    def __init__(self, problem: "CoatedPlateProblem", points):
        from dolfinx import geometry
        msh = problem.mesh
        self.problem = problem
        self.points = np.array([[p[0], p[1], 0.0] for p in points], dtype=float)
        tree = geometry.bb_tree(msh, msh.topology.dim)
        coll = geometry.compute_colliding_cells(msh, geometry.compute_collisions_points(tree, self.points), self.points)
        self.owner = None                    # serial: this rank evaluates every point
        cells = [coll.links(i)[0] if len(coll.links(i)) else -1 for i in range(len(self.points))]
        self.cells = np.array(cells, dtype=np.int32)
        found = self.cells >= 0
        if problem.comm.size > 1:            # each point is evaluated on the lowest rank whose cells hold it
            held = np.array(problem.comm.allgather(found))            # (ranks, points)
            found = held.any(axis=0)
            self.owner = np.where(found, held.argmax(axis=0), -1)
        if not np.all(found):
            i = int(np.argmin(found))
            raise ValueError(f"probe point {self.points[i, :2]} lies outside the mesh "
                             f"(outer radius {problem.outer_radius:.3g} m)")

    def __call__(self, U: np.ndarray) -> np.ndarray:
        """(u_r, u_z) at the points, shape (n, 2)."""
        self.problem.u.x.array[:] = U
        if self.owner is None:
            return self.problem.u.eval(self.points, self.cells)
        out = np.zeros((len(self.points), 2))
        mine = self.owner == self.problem.comm.rank
        if np.any(mine):
            out[mine] = self.problem.u.eval(self.points[mine], self.cells[mine])
        return self.problem.comm.allreduce(out)


def elastic_forms(u, v, du, r, lam, mu, kinematics: str, dx):
    """UFL (energy, residual, tangent) of the elastic body: Pi_el = int W(u) 2 pi r dx, R_el = dPi_el/du[v] and
    K = dR_el/du[du] for a hyperelastic model; for "abaqus-nlgeom" (no stored energy) energy is None and
    R_el = int P : grad_axisym(v) 2 pi r dx (`fem.elasticity`)."""
    import ufl
    if film_model(kinematics).hyperelastic:
        energy = TWO_PI * energy_density(u, r, lam, mu, kinematics) * r * dx
        residual = ufl.derivative(energy, u, v)
    else:
        energy = None
        residual = TWO_PI * residual_density(u, v, r, lam, mu, kinematics) * r * dx
    return energy, residual, ufl.derivative(residual, u, du)


@dataclass(frozen=True)
class ElasticModel:
    """The discrete elastic body: the Lagrange degree of the displacement, the kinematics (`fem.film_models`) and the
    quadrature degree of its forms."""
    degree: int
    kinematics: str
    quadrature_degree: int

    @classmethod
    def of(cls, settings) -> "ElasticModel":
        """The elastic model of a solver's settings (fem.static.StaticSettings, fem.dynamic.DynamicSettings)."""
        return cls(settings.degree, settings.kinematics, settings.quadrature_degree)


class CoatedPlateProblem:
    """Mesh, space, materials, elastic forms and supports of one case (module docstring)."""

    def __init__(self, case: CoatedPlateCase, mesh_settings: MeshSettings, outer_radius: float, body: ElasticModel,
                 supports=("bottom", "axis"), mass: bool = False, comm=None):
        import ufl
        from dolfinx import fem
        from mpi4py import MPI
        degree, kinematics, quadrature_degree = body.degree, body.kinematics, body.quadrature_degree
        t0 = time.perf_counter()
        self.case, self.mesh_settings, self.outer_radius = case, mesh_settings, outer_radius
        self.kinematics, self.supports = kinematics, tuple(supports)
        md = create_mesh(case.film_thickness, case.plate_thickness, outer_radius, mesh_settings,
                         comm=MPI.COMM_SELF if comm is None else comm)
        self.mesh, self.cell_tags, self.facet_tags = md.mesh, md.cell_tags, md.facet_tags
        self.comm = self.mesh.comm
        self.mesh_time = time.perf_counter() - t0

        self.V = fem.functionspace(self.mesh, ("Lagrange", degree, (2,)))
        self.lam, self.mu, self.rho = self.material_fields()
        self.u, self.v, self.du = fem.Function(self.V), ufl.TestFunction(self.V), ufl.TrialFunction(self.V)
        self.r = ufl.SpatialCoordinate(self.mesh)[0]
        self.dx = ufl.Measure("dx", domain=self.mesh, metadata={"quadrature_degree": quadrature_degree})
        self.film_model = film_model(kinematics)            # fem.film_models.FILM_MODELS[kinematics]
        self.hyperelastic = self.film_model.hyperelastic
        self.energy, self.residual, self.tangent = elastic_forms(self.u, self.v, self.du, self.r, self.lam, self.mu,
                                                                 kinematics, self.dx)
        self.energy_form = compile_form(self.energy, "energy", kinematics) if self.energy is not None else None
        self.residual_form = compile_form(self.residual, "residual", kinematics)
        self.tangent_form = compile_form(self.tangent, "tangent", kinematics)
        self.mass_form = compile_form(TWO_PI * self.rho * ufl.inner(self.du, self.v) * self.r * self.dx, "mass") if mass else None

        self.bcs = [self.dirichlet(name) for name in self.supports]
        self.bc_dofs = np.unique(np.concatenate([b.dof_indices()[0] for b in self.bcs])).astype(np.int32)
        imap, bs = self.V.dofmap.index_map, self.V.dofmap.index_map_bs
        self.n_owned = imap.size_local * bs                   # this rank's owned DOFs: U[:n_owned]
        self.ndof = len(self.u.x.array)                       # owned + ghost DOFs (= n_owned in serial)
        self.ndof_global = imap.size_global * bs              # the whole problem's DOFs
        self.top = self.top_surface()

    @property
    def linear(self) -> bool:
        """The elastic residual is linear in u (small strain)."""
        return not self.film_model.finite_strain

    @property
    def symmetric_tangent(self) -> bool:
        """K = dR_el/du is symmetric (the film model's `symmetric_tangent`: the hyperelastic models);
        "abaqus-nlgeom"'s is not (LU, not LDL^T)."""
        return self.film_model.symmetric_tangent

    def material_fields(self):
        """DG0 fields (lambda, mu, rho) of the film and the plate."""
        from dolfinx import fem
        Q = fem.functionspace(self.mesh, ("DG", 0))
        lam, mu, rho = fem.Function(Q), fem.Function(Q), fem.Function(Q)
        c = self.case
        for tag, (E, nu, density) in ((FILM, (c.film_youngs_modulus, c.film_poisson_ratio, c.film_density)),
                                      (PLATE, (c.plate_youngs_modulus, c.plate_poisson_ratio, c.plate_density))):
            cells = self.cell_tags.find(tag)
            lam.x.array[cells], mu.x.array[cells] = lame(E, nu)
            rho.x.array[cells] = density
        return lam, mu, rho

    def dirichlet(self, name: str):
        from dolfinx import fem
        tag, comps = SUPPORTS[name]
        facets = self.facet_tags.find(tag)
        if comps == (0, 1):
            return fem.dirichletbc(np.zeros(2), fem.locate_dofs_topological(self.V, 1, facets), self.V)
        return fem.dirichletbc(0.0, fem.locate_dofs_topological(self.V.sub(comps[0]), 1, facets), self.V.sub(comps[0]))

    def facet_dofs(self, tag: int, component: int) -> np.ndarray:
        from dolfinx import fem
        return fem.locate_dofs_topological(self.V.sub(component), 1, self.facet_tags.find(tag))

    def top_surface(self) -> TopSurface:
        import ufl
        from dolfinx import fem
        ds = ufl.Measure("ds", domain=self.mesh, subdomain_data=self.facet_tags, metadata={"quadrature_degree": 4})
        wv = fem.assemble_vector(compile_form(TWO_PI * self.v[1] * self.r * ds(TOP), "top weight"))
        if self.comm.size > 1:
            from dolfinx import la
            wv.scatter_reverse(la.InsertMode.add)           # the owners' weights complete
        # A lumped weight is >= 0. The axis node's is 0 (for P2, int phi r ds vanishes exactly there) and comes out
        # as +-1e-17 of the others: a negative one would give that node a tensile contact force.
        w = np.maximum(wv.array, 0.0)
        z = self.facet_dofs(TOP, 1)
        z = z[z < self.n_owned]                             # the top nodes this rank owns (all in serial)
        r = self.V.tabulate_dof_coordinates()[z // 2, 0]
        order = np.argsort(r)
        z, r = z[order], r[order]
        return TopSurface(np.stack([z - 1, z], axis=1), r.copy(), w[z].copy())

    # --- evaluations at a DOF vector U ---------------------------------------------------------------
    def internal_force(self, U: np.ndarray, bc_rows_zero: bool = True) -> np.ndarray:
        """f_int(U) = R_el(U) [N], the Dirichlet rows set to 0 (or kept: the support reactions)."""
        from dolfinx import fem
        self.u.x.array[:] = U
        if self.comm.size > 1:
            b = self.assemble_distributed(self.residual_form)
        else:
            b = np.zeros(self.ndof)
            fem.assemble_vector(b, self.residual_form)
        if bc_rows_zero:
            b[self.bc_dofs] = 0.0
        return b

    def assemble_distributed(self, form) -> np.ndarray:
        """The vector of a linear form on this rank's owned and ghost DOFs, summed over the ranks (every entry
        complete: scatter_reverse adds the ghosts' contributions to their owners, scatter_forward copies back)."""
        from dolfinx import fem, la
        vec = la.vector(self.V.dofmap.index_map, self.V.dofmap.index_map_bs)
        fem.assemble_vector(vec.array, form)
        vec.scatter_reverse(la.InsertMode.add)
        vec.scatter_forward()
        return vec.array

    def owned_sum(self, b: np.ndarray, dofs: np.ndarray) -> float:
        """sum of b over the local DOFs `dofs` that this rank owns, summed over the ranks (each DOF counted once)."""
        dofs = np.asarray(dofs)
        if self.comm.size == 1:
            return float(np.sum(b[dofs]))
        return float(self.comm.allreduce(float(np.sum(b[dofs[dofs < self.n_owned]]))))

    def gather(self, values: np.ndarray) -> np.ndarray:
        """The per-rank arrays `values` concatenated in rank order, on every rank (itself in serial)."""
        if self.comm.size == 1:
            return values
        return np.concatenate(self.comm.allgather(np.asarray(values)))

    def strain_energy(self, U: np.ndarray) -> float:
        """Pi_el(U) [J]; ValueError for a model without a stored energy (kinematics "abaqus-nlgeom")."""
        from dolfinx import fem
        if self.energy_form is None:
            raise ValueError(f"kinematics {self.kinematics!r} is not hyperelastic: it has no strain energy (the stress "
                             "work along the path is what an impact records for it, fem.dynamic)")
        self.u.x.array[:] = U
        return float(fem.assemble_scalar(self.energy_form))

    def assemble_tangent(self, U: np.ndarray, A=None):
        """K(U) (Dirichlet rows and columns replaced by the identity), into A if given (same pattern)."""
        from dolfinx.fem import petsc as fpetsc
        self.u.x.array[:] = U
        if A is None:
            A = fpetsc.assemble_matrix(self.tangent_form, bcs=self.bcs)
        else:
            A.zeroEntries()
            fpetsc.assemble_matrix(A, self.tangent_form, bcs=self.bcs)
        A.assemble()
        return A

    def assemble_mass(self):
        """M (Dirichlet rows and columns zero)."""
        from dolfinx.fem import petsc as fpetsc
        M = fpetsc.assemble_matrix(self.mass_form, bcs=self.bcs, diag=0.0)
        M.assemble()
        return M

    def probe(self, points) -> Probe:
        return Probe(self, points)

    def info(self) -> dict:
        """Mesh quality and settings (what the results record)."""
        return quality_summary(self.mesh) | self.mesh_settings.as_dict()


def to_scipy(A):
    """A serial PETSc AIJ matrix as a scipy CSR matrix (for fast products in numpy)."""
    import scipy.sparse as sp
    ai, aj, av = A.getValuesCSR()
    return sp.csr_matrix((av, aj, ai), shape=A.getSize())

"""Static indentation of the coated plate by a rigid sphere (Appendix A1, A2; Fig. 2).

Axisymmetric, frictionless penalty contact, displacement control of the sphere
depth delta up to `max_depth_ratio` * 2h1 (0.4 in Appendix A2) in load steps, Newton
(PETSc SNES) with the converged reason checked and the step halved on failure.
Bottom fixed, axis u_r = 0, outer edge traction free.

The contact force is computed two ways: the contact integral
F = int k <p> dp/d(delta) 2 pi r ds and the reaction at the fixed bottom (sum of the
elastic residual over the bottom u_z DOFs). gamma(delta) = F / (pi E1' R delta^2/(2h1)),
the ratio of Eq. (2) to Eq. (1).

Two step solvers give the same discrete solution (same UFL forms):
- "snes": PETSc Newton on the whole problem (any kinematics and gap);
- "schur" (small strain + paraboloid gap, the default there): the solid is linear and the
  load comes only from the contact, so u = -K^-1 P f_c(u_C) with u_C the top-surface u_z
  DOFs of the fine zone. K is factorised once, the compliance S = (K^-1)_CC is formed by
  one multi-right-hand-side solve, and each load step is a small dense semismooth Newton
  on u_C + S f_c(u_C) = 0, followed by one back-substitution for the full field.

Acceptance of a load step (R = R_el + R_c, the residual of the discrete equilibrium in
force units [N], Dirichlet rows removed; F_c = Conway's force, Eq. 1):
- "snes": PETSc's test ||R|| <= max(snes_rtol ||R_0||, residual_atol_factor F_c(delta_max)),
  R_0 the residual of the step's predicted state; snes_stol = 0, so a small update alone
  never counts; the converged reason is checked (reason <= 0, e.g. DIVERGED_MAX_IT or
  DIVERGED_LINE_SEARCH, halves the load increment);
- "schur": ||R|| <= schur_rtol F_c(delta) + residual_atol_factor F_c(delta_max), evaluated
  for the field it returns: u = -K^-1 P f_c(u_C) has top DOFs u_C - g, g = u_C + S f_c(u_C),
  so R = f_c(u_C - g) - f_c(u_C) exactly (zero off the contact DOFs; checked against the
  assembled K u + f_c(u) in the tests). A residual in force units rather than g in metres: the
  penalty turns a displacement error g_i into a force error k w_i g_i (k w_i ~ 1e8 N/m per node
  at the default mesh), so only a force tolerance bounds the error of gamma = F/F_c. Not met
  in max_newton iterations: the load increment is halved, as for SNES.
Either way a step that fails after max_bisections halvings raises ConvergenceError with the
residual, the tolerance and the iterations; the final residual of every accepted step is
recorded (`IndentationResult.newton_residual`).

The film strain at the axis is recorded per step: film_compression_ratio =
(u_z(interface) - u_z(top)) / (2h1) at r = 0 (on a rigid base it equals delta/(2h1) up to
the penalty penetration, Eq. 1's assumption of a film compressed by the whole depth).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, asdict, field

import numpy as np

from analytic.case import CoatedPlateCase
from analytic.contact import conway_force
from meshing.axisym import AXIS, BOTTOM, FILM, PLATE, TOP, MeshSettings, create_mesh, quality_summary
from .linalg import compliance, mumps_lu
from .contact_nodal import NodalContact
from .axisym import GAPS, KINEMATICS, TWO_PI, energy_density, lame, penetration, positive_part


@dataclass(frozen=True)
class StaticSettings:
    """Model and solver settings of one static indentation run (all recorded with the results).

    A load step is accepted on the residual R of the discrete equilibrium in force units (module
    docstring): SNES ||R|| <= max(snes_rtol ||R_0||, residual_atol_factor F_c(delta_max)); Schur
    ||R|| <= schur_rtol F_c(delta) + residual_atol_factor F_c(delta_max); F_c of Eq. (1). Not met in
    max_newton iterations: the increment is halved (max_bisections times), then ConvergenceError.
    """
    kinematics: str = "small"          # "small", "neo-hookean", "hencky"
    gap: str = "paraboloid"            # "paraboloid" (vertical gap) or "sphere" (exact distance)
    degree: int = 2                    # Lagrange degree of the displacement
    max_depth_ratio: float = 0.4       # delta_max / (2h1)
    load_steps: int = 8
    outer_radius: float = 6e-3         # Appendix A1: 6 mm
    contact_size: float | None = None  # element size in the contact zone; None: 2h1/10 (the paper's 0.01 mm)
    contact_zone_factor: float = 1.5   # fine zone radius / a_max, a_max = sqrt(2 R delta_max)
    far_size_factor: float = 0.2       # far element size / (plate thickness + film thickness)
    growth: float = 0.3
    penalty_factor: float = 100.0      # k = penalty_factor * E1' / contact_size  [Pa/m]
    quadrature_degree: int = 4
    contact_quadrature_degree: int = 6
    snes_rtol: float = 1e-9            # SNES: ||R|| <= snes_rtol ||R_0|| (R_0: the step's predicted state) ...
    residual_atol_factor: float = 1e-9 # ... or ||R|| <= residual_atol_factor * F_c(delta_max) [N] (both solvers)
    schur_rtol: float = 1e-10          # Schur: ||R|| <= schur_rtol * F_c(delta) + the absolute tolerance above
    max_newton: int = 30
    max_bisections: int = 6
    solver: str = "auto"               # "snes" (any model), "schur" (small strain + paraboloid), "auto"

    def __post_init__(self):
        if self.kinematics not in KINEMATICS:
            raise ValueError(f"kinematics must be one of {KINEMATICS}, got {self.kinematics!r}")
        if self.gap not in GAPS:
            raise ValueError(f"gap must be one of {GAPS}, got {self.gap!r}")
        if self.degree not in (1, 2, 3):
            raise ValueError(f"degree must be 1, 2 or 3, got {self.degree}")
        if not 0 < self.max_depth_ratio <= 0.8:
            raise ValueError(f"max_depth_ratio must lie in (0, 0.8], got {self.max_depth_ratio}")
        if self.load_steps < 1:
            raise ValueError(f"load_steps must be >= 1, got {self.load_steps}")
        if not self.penalty_factor > 0:
            raise ValueError(f"penalty_factor must be > 0, got {self.penalty_factor}")
        if self.solver not in ("auto", "snes", "schur"):
            raise ValueError(f"solver must be 'auto', 'snes' or 'schur', got {self.solver!r}")
        if self.solver == "schur" and (self.kinematics, self.gap) != ("small", "paraboloid"):
            raise ValueError("solver 'schur' needs kinematics='small' and gap='paraboloid' (a linear solid)")
        if not (self.snes_rtol > 0 and self.schur_rtol > 0 and self.residual_atol_factor >= 0):
            raise ValueError(f"need snes_rtol > 0, schur_rtol > 0, residual_atol_factor >= 0; got {self.snes_rtol}, "
                             f"{self.schur_rtol}, {self.residual_atol_factor}")

    @property
    def use_schur(self) -> bool:
        return self.solver == "schur" or (self.solver == "auto" and (self.kinematics, self.gap) == ("small", "paraboloid"))

    def mesh_settings(self, case: CoatedPlateCase) -> MeshSettings:
        h = self.contact_size or case.film_thickness / 10
        dmax = self.max_depth_ratio * case.film_thickness
        a_max = math.sqrt(2 * case.sphere_radius * dmax)
        far = max(h, self.far_size_factor * (case.plate_thickness + case.film_thickness))
        return MeshSettings(contact_size=h, contact_radius=self.contact_zone_factor * a_max, far_size=far,
                            growth=self.growth)

    def as_dict(self):
        return asdict(self)


class ConvergenceError(RuntimeError):
    """A load step did not converge even after bisection (message carries the diagnostics)."""


@dataclass
class IndentationResult:
    case: CoatedPlateCase
    settings: StaticSettings
    depth: np.ndarray            # delta [m]
    force_contact: np.ndarray    # contact integral [N]
    force_reaction: np.ndarray   # bottom reaction [N]
    contact_radius: np.ndarray   # [m]
    newton_iterations: np.ndarray
    mesh_info: dict
    timings: dict = field(default_factory=dict)
    dofs: int = 0
    film_compression_ratio: np.ndarray | None = None  # (u_z(interface) - u_z(top)) / (2h1) at r = 0 [-]
    newton_residual: np.ndarray | None = None         # ||R|| of the accepted state of each step [N]

    @property
    def max_film_strain(self) -> float:
        """Largest film compression at the axis over the steps, a fraction of 2h1."""
        return float(np.max(self.film_compression_ratio)) if self.film_compression_ratio is not None else float("nan")

    @property
    def gamma(self) -> np.ndarray:
        """gamma(delta) = F / F_conway (Eq. 2 over Eq. 1)."""
        return self.force_contact / conway_force(self.case, self.depth)

    @property
    def gamma_final(self) -> float:
        return float(self.gamma[-1])

    def record(self) -> dict:
        """The run as plain arrays and attributes (what the run store writes to HDF5)."""
        arrays = dict(depth=self.depth, force_contact=self.force_contact, force_reaction=self.force_reaction,
                      contact_radius=self.contact_radius, gamma=self.gamma, newton_iterations=self.newton_iterations)
        attrs = dict(mesh=self.mesh_info, timings=self.timings, dofs=self.dofs, gamma_final=self.gamma_final)
        if self.film_compression_ratio is not None:
            arrays["film_compression_ratio"] = self.film_compression_ratio
            attrs["max_film_strain"] = self.max_film_strain
        if self.newton_residual is not None:
            arrays["newton_residual"] = self.newton_residual
        return dict(arrays=arrays, attrs=attrs)


def material_fields(V0, cell_tags, case: CoatedPlateCase):
    """DG0 fields (lambda, mu) for the film and the plate."""
    from dolfinx import fem
    lam_f, mu_f = fem.Function(V0), fem.Function(V0)
    for tag, (E, nu) in ((FILM, (case.film_youngs_modulus, case.film_poisson_ratio)),
                         (PLATE, (case.plate_youngs_modulus, case.plate_poisson_ratio))):
        cells = cell_tags.find(tag)
        lam, mu = lame(E, nu)
        lam_f.x.array[cells] = lam
        mu_f.x.array[cells] = mu
    return lam_f, mu_f


def solve_indentation(case: CoatedPlateCase, settings: StaticSettings = StaticSettings(),
                      progress=None) -> IndentationResult:
    """Static F-delta curve of the sphere pressed into the coated plate (Appendix A1/A2)."""
    import ufl
    from dolfinx import fem, geometry
    from dolfinx.fem.petsc import NonlinearProblem
    from mpi4py import MPI
    from petsc4py import PETSc

    t0 = time.perf_counter()
    ms = settings.mesh_settings(case)
    md = create_mesh(case.film_thickness, case.plate_thickness, settings.outer_radius, ms, comm=MPI.COMM_SELF)
    msh, cell_tags, facet_tags = md.mesh, md.cell_tags, md.facet_tags
    dmax = settings.max_depth_ratio * case.film_thickness
    a_max = math.sqrt(2 * case.sphere_radius * dmax)
    if ms.contact_size > a_max / 4:
        raise ValueError(f"mesh too coarse for the contact: contact_size {ms.contact_size:.3g} m > a_max/4 "
                         f"= {a_max / 4:.3g} m (a_max = sqrt(2 R delta_max)) for the case R = {case.sphere_radius:.3g} m, "
                         f"2h1 = {case.film_thickness:.3g} m, E2/E1 = {case.modulus_ratio:.3g}; reduce "
                         "StaticSettings.contact_size")
    t_mesh = time.perf_counter() - t0

    V = fem.functionspace(msh, ("Lagrange", settings.degree, (2,)))
    lam_f, mu_f = material_fields(fem.functionspace(msh, ("DG", 0)), cell_tags, case)
    u, v, du = fem.Function(V), ufl.TestFunction(V), ufl.TrialFunction(V)
    x = ufl.SpatialCoordinate(msh)
    r = x[0]
    depth = fem.Constant(msh, 0.0)
    k_pen = settings.penalty_factor * case.film_effective_modulus / ms.contact_size
    kc = fem.Constant(msh, k_pen)
    dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": settings.quadrature_degree})
    ds = ufl.Measure("ds", domain=msh, subdomain_data=facet_tags,
                     metadata={"quadrature_degree": settings.contact_quadrature_degree})
    W = energy_density(u, r, lam_f, mu_f, settings.kinematics)
    p, dp_ddepth = penetration(u, r, depth, case.sphere_radius, settings.gap, settings.kinematics)
    pp = positive_part(p)
    Pi_el = TWO_PI * W * r * dx
    Pi_c = TWO_PI * 0.5 * kc * pp**2 * r * ds(TOP)
    R_el = ufl.derivative(Pi_el, u, v)
    R = R_el + ufl.derivative(Pi_c, u, v)
    J = ufl.derivative(R, u, du)

    fdim = msh.topology.dim - 1
    bottom = facet_tags.find(BOTTOM)
    axis = facet_tags.find(AXIS)
    top = facet_tags.find(TOP)
    bc_bottom = fem.dirichletbc(np.zeros(2, dtype=PETSc.ScalarType), fem.locate_dofs_topological(V, fdim, bottom), V)
    bc_axis = fem.dirichletbc(PETSc.ScalarType(0), fem.locate_dofs_topological(V.sub(0), fdim, axis), V.sub(0))
    bottom_z = fem.locate_dofs_topological(V.sub(1), fdim, bottom)
    top_z = fem.locate_dofs_topological(V.sub(1), fdim, top)
    coords = V.tabulate_dof_coordinates()
    top_nodes = np.unique(top_z // 2)
    top_nodes = top_nodes[np.argsort(coords[top_nodes, 0])]

    # probes for the film compression at the axis: top (0, 0) and film/plate interface (0, -2h1)
    probe_pts = np.array([[0.0, 0.0, 0.0], [0.0, -case.film_thickness, 0.0]])
    tree = geometry.bb_tree(msh, msh.topology.dim)
    coll = geometry.compute_colliding_cells(msh, geometry.compute_collisions_points(tree, probe_pts), probe_pts)
    probe_cells = np.array([coll.links(i)[0] for i in range(len(probe_pts))], dtype=np.int32)

    f_scale = float(conway_force(case, dmax))
    atol = settings.residual_atol_factor * f_scale
    opts = {"snes_type": "newtonls", "snes_linesearch_type": "basic", "snes_rtol": settings.snes_rtol,
            "snes_atol": atol, "snes_stol": 0.0, "snes_max_it": settings.max_newton,
            "ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}
    contact_force = fem.form(TWO_PI * kc * pp * dp_ddepth * r * ds(TOP))
    reaction_form = fem.form(R_el)
    if settings.use_schur:
        step_solver = SchurContact(V, u, R_el, ufl.derivative(Pi_c, u, v), du, [bc_bottom, bc_axis], top_z, coords,
                                   ms.contact_radius, settings)
    else:
        problem = NonlinearProblem(R, u, petsc_options_prefix="coatimpact_static_", bcs=[bc_bottom, bc_axis], J=J,
                                   petsc_options=opts)
        step_solver = SnesStep(problem)

    # the gap at the top nodes (for the contact radius): same formulas as the dynamic nodal contact
    nodes = NodalContact(coords[top_nodes, 0].copy(), np.zeros(len(top_nodes)), case.sphere_radius, k_pen,
                         settings.gap, settings.kinematics != "small")

    targets = dmax * np.arange(1, settings.load_steps + 1) / settings.load_steps
    out = {k: [] for k in ("depth", "fc", "fr", "a", "its", "film", "res")}
    u_prev = u.x.array.copy()
    u_prev2, d_prev2 = None, None
    d_prev = 0.0
    t_solve = 0.0
    i = 0
    while i < len(targets):
        d_target = targets[i]
        for attempt in range(settings.max_bisections + 1):
            # linear predictor from the last two converged states
            if u_prev2 is not None:
                s = (d_target - d_prev) / (d_prev - d_prev2)
                u.x.array[:] = u_prev + s * (u_prev - u_prev2)
            else:
                u.x.array[:] = u_prev
            depth.value = d_target
            tol = settings.schur_rtol * float(conway_force(case, d_target)) + atol  # (Schur; SNES has its own test)
            ts = time.perf_counter()
            reason, its, fnorm = step_solver.solve(tol)
            t_solve += time.perf_counter() - ts
            bad = reason <= 0 or not np.all(np.isfinite(u.x.array))
            if not bad:
                break
            # halve the increment
            d_target = 0.5 * (d_prev + d_target)
        else:
            raise ConvergenceError(
                f"static indentation did not converge: case {case}, settings {settings}, at depth "
                f"{depth.value:.4e} m after {settings.max_bisections} bisections (reason {reason}, "
                f"{its} iterations, residual {fnorm:.3e} N; tolerance "
                + (f"{tol:.3e} N)" if settings.use_schur else
                   f"max({settings.snes_rtol:g} x initial residual, {atol:.3e} N))"))
        if d_target < targets[i]:
            targets = np.insert(targets, i, d_target)
        fc = float(fem.assemble_scalar(contact_force))
        fr_vec = fem.assemble_vector(reaction_form)
        fr = float(np.sum(fr_vec.array[bottom_z]))
        a = nodes.contact_radius(u.x.array[2 * top_nodes], u.x.array[2 * top_nodes + 1], depth.value)
        uz_top, uz_interface = u.eval(probe_pts, probe_cells)[:, 1]
        film = (uz_interface - uz_top) / case.film_thickness
        for k, val in zip(("depth", "fc", "fr", "a", "its", "film", "res"), (d_target, fc, fr, a, its, film, fnorm)):
            out[k].append(val)
        if progress:
            progress(d_target, fc)
        u_prev2, d_prev2 = u_prev.copy(), d_prev
        u_prev, d_prev = u.x.array.copy(), d_target
        i += 1
    if out["a"][-1] > ms.contact_radius:
        raise ValueError(f"contact radius {out['a'][-1]:.3g} m left the fine mesh zone ({ms.contact_radius:.3g} m); "
                         "increase contact_zone_factor")
    info = quality_summary(msh)
    info.update(ms.as_dict())
    info["penalty_stiffness"] = k_pen
    info["solver"] = "schur" if settings.use_schur else "snes"
    if settings.use_schur:
        info["contact_dofs"] = len(step_solver.C)
        t_solve += step_solver.setup_time
    return IndentationResult(case, settings, np.array(out["depth"]), np.array(out["fc"]), np.array(out["fr"]),
                             np.array(out["a"]), np.array(out["its"]), info,
                             dict(mesh=t_mesh, solve=t_solve, total=time.perf_counter() - t0),
                             dofs=V.dofmap.index_map.size_local * 2, film_compression_ratio=np.array(out["film"]),
                             newton_residual=np.array(out["res"]))


class SnesStep:
    """One load step by PETSc SNES; returns (converged reason, iterations, residual norm [N]).

    Convergence is PETSc's (snes_rtol relative to the initial residual, snes_atol, snes_stol = 0);
    the caller rejects reason <= 0. The `tol` of the Schur solver is not used."""

    def __init__(self, problem):
        self.problem = problem

    def solve(self, tol=None):
        self.problem.solve()
        snes = self.problem.solver
        return snes.getConvergedReason(), snes.getIterationNumber(), snes.getFunctionNorm()


class SchurContact:
    """One load step of the linear solid by semismooth Newton on the contact DOFs only (see module doc)."""

    def __init__(self, V, u, R_el, R_c, du, bcs, top_z, coords, zone_radius, settings):
        import ufl
        from dolfinx import fem
        from dolfinx.fem import petsc as fpetsc
        t0 = time.perf_counter()
        self.u, self.settings = u, settings
        self.fem, self.fpetsc = fem, fpetsc
        K = fpetsc.assemble_matrix(fem.form(ufl.derivative(R_el, u, du)), bcs=bcs)
        K.assemble()
        self.ksp = mumps_lu(K)
        self.K = K
        self.C = np.sort(top_z[coords[top_z // 2, 0] <= zone_radius]).astype(np.int32)
        self.outside = np.setdiff1d(top_z, self.C)
        self.S = compliance(self.ksp, K.getSize()[0], self.C)
        self.Rc_form = fem.form(R_c)
        self.Jc_form = fem.form(ufl.derivative(R_c, u, du))
        self.Jc = fpetsc.create_matrix(self.Jc_form)
        self.setup_time = time.perf_counter() - t0

    def contact(self, uC, matrix=True):
        """The contact residual vector (and its C x C Jacobian) of the field that is u_C on the contact DOFs and 0
        elsewhere (the contact term depends on the top-surface u_z only)."""
        arr = self.u.x.array
        arr[:] = 0.0
        arr[self.C] = uC
        b = self.fpetsc.assemble_vector(self.Rc_form)
        f = b.array.copy()
        b.destroy()
        if not matrix:
            return f
        self.Jc.zeroEntries()
        self.fpetsc.assemble_matrix(self.Jc, self.Jc_form)
        self.Jc.assemble()
        return f, self.Jc.getValues(self.C, self.C)

    def solve(self, tol):
        """Semismooth Newton on g(u_C) = u_C + S f_c(u_C) = 0, accepted when the residual of the back-substituted
        field, ||f_c(u_C - g) - f_c(u_C)|| [N], is <= tol; returns (reason 1 or -1, Newton updates, residual)."""
        s, C = self.settings, self.C
        uC = self.u.x.array[C].copy()       # the caller's predictor
        for its in range(s.max_newton + 1):
            f, Jcc = self.contact(uC)
            if np.any(f[self.outside] != 0.0):
                raise ValueError("the contact reached the edge of the fine zone; increase contact_zone_factor")
            g = uC + self.S @ f[C]
            res = np.linalg.norm(self.contact(uC - g, matrix=False)[C] - f[C])
            if res <= tol:
                break
            if its == s.max_newton:
                return -1, its, res
            uC = uC + np.linalg.solve(np.eye(len(C)) + self.S @ Jcc, -g)
        rhs = self.K.createVecRight()
        rhs.array[:] = 0.0
        rhs.array[C] = -f[C]
        x = self.K.createVecRight()
        self.ksp.solve(rhs, x)
        self.u.x.array[:] = x.array
        return 1, its, res

"""Implicit dynamic FEM of a rigid sphere impacting the coated plate (Appendix A1, Fig. 4).

Axisymmetric film + plate (plate bottom free, outer edge fixed as in the paper, axis
u_r = 0), rigid sphere of mass m_s with initial velocity V0 (downward displacement s),
frictionless nodal penalty contact (`fem.contact_nodal`). Time integration: HHT-alpha
(alpha = 0 is Newmark average acceleration, which conserves energy; the default
alpha = -0.05 damps the step-to-step chatter of the penalty force while changing the
impact scalars by < 0.01 %). The sphere and the solid are solved monolithically: each
Newton step eliminates the sphere unknown by a Schur complement.

Two solvers give the same discrete solution:
- "schur" (small strain + paraboloid gap): the solid is linear, so
  A = M/(beta dt^2) + (1 + alpha) K is factorised once per run and only the
  contact-zone DOFs and the sphere are solved each step (dense, semismooth Newton);
- "newton" (any kinematics and gap): full Newton with the tangent re-factorised.

The paper's "contact depth" has several FEM counterparts; all are recorded:
- depth_plate: sphere displacement minus the plate-midplane deflection at the axis
  (delta = x_s - U of Zener's Eq. 4, the theory's definition; used for comparison),
- film_compression: u_z(interface) - u_z(top) at the axis,
- depth_from_force: sqrt(F/k), k of Eq. (11).

First separation and re-contact (`impact_scalars`). The contact ends, as in the theory
(delta = x_s - U = 0, Eqs. 4 and 36), at the first zero of depth_plate after its peak,
interpolated linearly between the two steps that bracket it: t_sep = contact_duration (t_t).
The discrete contact force drops to zero within a step or two of t_sep (the force follows
the top-surface penetration, depth_plate the plate midplane; the step at which the force
vanishes is `contact_duration_force`, the interpolated zero of the largest nodal penetration
`time_separation_force`). The scalars of the paper's Figs. 4, 7, 10 are read at this first
separation: e = -v_s(t_sep)/V0 (Eq. 53's restitution, v_s interpolated linearly), I_t = the
integral of F up to t_sep (Eq. 43), t_c and the maxima over the first contact only. A later
force above round-off (> 1e-9 F_max), e.g. the plate springing back after the edge
reflection, is a re-contact: flagged (`recontact`, `time_recontact`, `max_force_recontact`),
never merged into the first impact; the end-of-run values are kept beside
(`restitution_end`, `total_impulse_run`). The run itself stops tail_factor * t_t after the
first step with the force gone and depth_plate <= 0 (the same separation).

Newton acceptance (both solvers, every step): the residual of the monolithic step
equations in force units, R = (R_u, R_s) with R_u = M (u - u_pred)/(beta dt^2) +
(1 + alpha)(f_int + f_c)(u) - alpha (f_int + f_c)(u_n) (bc rows removed) and R_s the sphere's
m_s (s - s_pred)/(beta dt^2) + (1 + alpha) F - alpha F_n, must satisfy
    ||R||_2 <= newton_tol * m_s V0 / dt + newton_atol_factor * F_c(delta = 0.4 * 2h1)
(F_c: Conway's force, Eq. 1). m_s V0/dt is the force that stops the sphere in one step, so
newton_tol bounds the error of the step's sphere displacement increment relative to V0 dt
(delta s ~ beta dt^2 ||R|| / m_s). The "schur" path evaluates R exactly for the field that
it returns (u = y - (1 + alpha) A^-1 f_c(u_C) has u_C' = u_C - g, so R_u = (1 + alpha)
(f_c(u_C - g) - f_c(u_C)) on the contact DOFs and 0 elsewhere); the "newton" path assembles R.
A step that does not meet it in max_newton iterations raises ConvergenceError.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from analytic.case import CoatedPlateCase
from analytic.contact import conway_force, deep_stiffness
from analytic.fits import contact_duration_eq36
from analytic.plate import time_scale
from analytic.waves import minimum_plate_radii
from meshing.axisym import AXIS, BOTTOM, FILM, OUTER, PLATE, TOP, MeshSettings, create_mesh, quality_summary
from .axisym import GAPS, KINEMATICS, TWO_PI, energy_density, lame
from .contact_nodal import NodalContact
from .linalg import compliance, mumps_lu
from .static import ConvergenceError


#: A contact force below this fraction of the run's peak force is round-off (an axis node's weight is ~0).
FORCE_ROUNDOFF_RTOL = 1e-9


@dataclass(frozen=True)
class DynamicSettings:
    """Model, mesh and time-integration settings of one impact run (recorded with the results).

    Newton acceptance (see the module docstring): a step is accepted when the residual of the step
    equations (force units, sphere and solid together) satisfies
    ||R||_2 <= newton_tol * m_s V0 / dt + newton_atol_factor * F_c(0.4 * 2h1); otherwise the Newton
    iteration continues, up to max_newton updates, then ConvergenceError. The final ||R|| [N] and the
    number of updates of every step are in the history (`newton_residual`, `newton_iterations`).
    """
    kinematics: str = "small"
    gap: str = "paraboloid"
    degree: int = 2
    solver: str = "auto"                 # "auto" (schur when possible), "schur", "newton"
    contact_size: float | None = None    # None: 2h1/10 (the paper's 0.01 mm)
    contact_zone_factor: float = 1.6     # fine zone radius / a_max (a_max from the theory's d_m)
    plate_layers: int = 4                # elements through the plate thickness (far field)
    growth: float = 0.3
    radius_safety: float = 2.0           # outer radius = radius_safety * r_R (Eq. 38, theory's t_t)
    outer_radius: float | None = None    # explicit outer radius [m] (overrides radius_safety)
    steps_per_contact: int = 400         # dt = t_t(theory) / steps_per_contact
    tail_factor: float = 0.25            # run until separation + tail_factor * t_t
    alpha: float = -0.05                 # HHT-alpha in [-1/3, 0]; 0 = Newmark average acceleration
    penalty_factor: float = 100.0        # k = penalty_factor * E1' / contact_size
    quadrature_degree: int = 4
    newton_tol: float = 1e-10            # residual tolerance relative to m_s V0 / dt (class docstring)
    newton_atol_factor: float = 1e-12    # absolute residual tolerance / F_c(delta = 0.4 * 2h1), Eq. (1)
    max_newton: int = 40
    fixed_bottom: bool = False           # clamp the plate bottom (rigid-base limit, lambda -> 0)
    probe_radii: tuple = ()              # plate-midplane deflection probes [m] (Fig. 9)
    max_time_factor: float = 3.0         # abort if no separation before max_time_factor * t_t
    time_step: float | None = None       # explicit dt [s] (overrides steps_per_contact)
    contact_zone_radius: float | None = None  # explicit fine-zone radius [m] (overrides contact_zone_factor)
    time_scale: float | None = None      # explicit contact-duration scale [s] replacing the theory's t_t
                                         # (for cases outside the deep theory, e.g. Hertz on a block)

    def __post_init__(self):
        if self.kinematics not in KINEMATICS:
            raise ValueError(f"kinematics must be one of {KINEMATICS}, got {self.kinematics!r}")
        if self.gap not in GAPS:
            raise ValueError(f"gap must be one of {GAPS}, got {self.gap!r}")
        if self.solver not in ("auto", "schur", "newton"):
            raise ValueError(f"solver must be 'auto', 'schur' or 'newton', got {self.solver!r}")
        if self.solver == "schur" and (self.kinematics, self.gap) != ("small", "paraboloid"):
            raise ValueError("solver 'schur' needs kinematics='small' and gap='paraboloid' (a linear solid)")
        if not -1.0 / 3.0 <= self.alpha <= 0.0:
            raise ValueError(f"alpha (HHT) must lie in [-1/3, 0], got {self.alpha}")
        if self.steps_per_contact < 20:
            raise ValueError(f"steps_per_contact must be >= 20 to resolve the contact, got {self.steps_per_contact}")
        if self.plate_layers < 1:
            raise ValueError(f"plate_layers must be >= 1, got {self.plate_layers}")
        if not (self.newton_tol > 0 and self.newton_atol_factor >= 0 and self.max_newton >= 1):
            raise ValueError(f"need newton_tol > 0, newton_atol_factor >= 0, max_newton >= 1; got {self.newton_tol}, "
                             f"{self.newton_atol_factor}, {self.max_newton}")

    @property
    def use_schur(self) -> bool:
        return self.solver == "schur" or (self.solver == "auto" and (self.kinematics, self.gap) == ("small", "paraboloid"))

    def as_dict(self):
        return asdict(self)


@dataclass
class ImpactRun:
    """Time histories (SI) and scalars of one FEM impact run.

    history: per step t, sphere displacement/velocity, contact force and radius, axis probes (top,
    interface, midplane), midplane probes, energies, max_penetration (largest penetration of the
    force-carrying top nodes [m]: the force is > 0 iff it is > 0), newton_iterations (updates) and
    newton_residual (||R|| of the accepted state [N]). scalars: `impact_scalars`. info: mesh, dt,
    newton_residual_reference (m_s V0/dt [N]) and newton_residual_tolerance [N], timings, ..."""
    case: CoatedPlateCase
    settings: DynamicSettings
    history: dict
    scalars: dict
    info: dict = field(default_factory=dict)
    complete: bool = True


def theory_scales(case: CoatedPlateCase, gamma: float | None = None) -> dict:
    """T (Eq. 14), the theory's t_t (Eq. 36) and d_m (Eq. 23) and r_R (Eq. 38): the run's time and length scales."""
    from analytic.fits import max_depth_eq23
    from analytic.plate import dissipation_factor
    lam = dissipation_factor(case, gamma)
    T = time_scale(case, gamma)
    tt = float(contact_duration_eq36(lam)) * T
    dm = float(max_depth_eq23(lam)) * T * case.require_velocity()
    return dict(lam=lam, T=T, tt=tt, dm=dm, r_R=minimum_plate_radii(case, tt)["r_R"])


def impact_mesh_settings(case: CoatedPlateCase, settings: DynamicSettings):
    """(MeshSettings, outer radius, theory scales) of an impact run: the fine zone from the theory's d_m
    (Eq. 23), the outer radius from r_R (Eq. 38) times the safety factor."""
    sc = theory_scales(case)
    if settings.time_scale is not None:
        sc["tt"] = settings.time_scale
    dm_est = min(sc["dm"], 0.8 * case.film_thickness)
    a_max = math.sqrt(2 * case.sphere_radius * dm_est)
    zone = settings.contact_zone_radius or settings.contact_zone_factor * a_max
    h = settings.contact_size or case.film_thickness / 10
    if h > zone / 6:
        raise ValueError(f"mesh too coarse for the contact: contact_size {h:.3g} m > (fine-zone radius {zone:.3g} m)/6 "
                         f"for the case R = {case.sphere_radius:.3g} m, 2h1 = {case.film_thickness:.3g} m, "
                         f"2h2 = {case.plate_thickness:.3g} m, V0 = {case.impact_velocity:.3g} m/s; reduce contact_size")
    outer = settings.outer_radius or settings.radius_safety * sc["r_R"]
    outer = max(outer, 3 * zone)
    far = max(h, case.plate_thickness / settings.plate_layers)
    return MeshSettings(contact_size=h, contact_radius=zone, far_size=far, growth=settings.growth), outer, sc


def solve_impact(case: CoatedPlateCase, settings: DynamicSettings = DynamicSettings(), progress=None,
                 on_partial=None) -> ImpactRun:
    """Run one impact. On a diverged step the partial history is passed to `on_partial(run)` (marked
    incomplete) before ConvergenceError is raised."""
    import ufl
    from dolfinx import fem, geometry
    from dolfinx.fem import petsc as fpetsc
    from mpi4py import MPI
    from petsc4py import PETSc

    t_start = time.perf_counter()
    v0 = case.require_velocity()
    ms, outer, sc = impact_mesh_settings(case, settings)
    zone, h = ms.contact_radius, ms.contact_size
    md = create_mesh(case.film_thickness, case.plate_thickness, outer, ms, comm=MPI.COMM_SELF)
    msh, cell_tags, facet_tags = md.mesh, md.cell_tags, md.facet_tags
    t_mesh = time.perf_counter() - t_start

    dt = settings.time_step or sc["tt"] / settings.steps_per_contact
    if dt > sc["tt"] / 20:
        raise ValueError(f"time step {dt:.3g} s too coarse for the contact duration {sc['tt']:.3g} s of the case "
                         f"V0 = {case.impact_velocity:.3g} m/s, 2h2 = {case.plate_thickness:.3g} m (need <= t_t/20)")
    alpha = settings.alpha
    beta, gam = (1 - alpha) ** 2 / 4, (1 - 2 * alpha) / 2

    V = fem.functionspace(msh, ("Lagrange", settings.degree, (2,)))
    Q = fem.functionspace(msh, ("DG", 0))
    lam_f, mu_f, rho_f = fem.Function(Q), fem.Function(Q), fem.Function(Q)
    for tag, (E, nu, rho) in ((FILM, (case.film_youngs_modulus, case.film_poisson_ratio, case.film_density)),
                              (PLATE, (case.plate_youngs_modulus, case.plate_poisson_ratio, case.plate_density))):
        cells = cell_tags.find(tag)
        lam_f.x.array[cells], mu_f.x.array[cells] = lame(E, nu)
        rho_f.x.array[cells] = rho
    u = fem.Function(V)
    v_, du = ufl.TestFunction(V), ufl.TrialFunction(V)
    r = ufl.SpatialCoordinate(msh)[0]
    dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": settings.quadrature_degree})
    ds = ufl.Measure("ds", domain=msh, subdomain_data=facet_tags, metadata={"quadrature_degree": 4})
    Pi_el = TWO_PI * energy_density(u, r, lam_f, mu_f, settings.kinematics) * r * dx
    R_el = ufl.derivative(Pi_el, u, v_)
    K_form = fem.form(ufl.derivative(R_el, u, du))
    R_form = fem.form(R_el)
    E_form = fem.form(Pi_el)
    M_form = fem.form(TWO_PI * rho_f * ufl.inner(du, v_) * r * dx)

    fdim = msh.topology.dim - 1
    bcs = [fem.dirichletbc(PETSc.ScalarType(0), fem.locate_dofs_topological(V.sub(0), fdim, facet_tags.find(AXIS)),
                           V.sub(0)),
           fem.dirichletbc(np.zeros(2), fem.locate_dofs_topological(V, fdim, facet_tags.find(OUTER)), V)]
    if settings.fixed_bottom:
        bcs.append(fem.dirichletbc(np.zeros(2), fem.locate_dofs_topological(V, fdim, facet_tags.find(BOTTOM)), V))
    bc_dofs = np.unique(np.concatenate([b.dof_indices()[0] for b in bcs]))

    # top-surface nodes and their weights w_i = int phi_i 2 pi r ds
    wvec = fem.assemble_vector(fem.form(TWO_PI * v_[1] * r * ds(TOP))).array
    top_z = fem.locate_dofs_topological(V.sub(1), fdim, facet_tags.find(TOP))
    coords = V.tabulate_dof_coordinates()
    top_z = top_z[coords[top_z // 2, 0] <= ms.contact_radius]          # candidate contact zone
    top_z = top_z[np.argsort(coords[top_z // 2, 0])]
    top_r_dofs = top_z - 1
    k_pen = settings.penalty_factor * case.film_effective_modulus / h
    contact = NodalContact(coords[top_z // 2, 0].copy(), wvec[top_z].copy(), case.sphere_radius, k_pen,
                           settings.gap, settings.kinematics != "small")
    # the nodes that carry force (the axis node's weight int phi 2 pi r ds is 0): F > 0 iff one of them penetrates
    loaded = wvec[top_z] > 1e-9 * wvec[top_z].max()

    # probes: axis top, interface, plate midplane; plate midplane at probe radii
    z_int, z_mid = -case.film_thickness, -case.film_thickness - case.h2
    probe_pts = np.array([[0, 0, 0], [0, z_int, 0], [0, z_mid, 0]] + [[rp, z_mid, 0] for rp in settings.probe_radii],
                         dtype=float)
    tree = geometry.bb_tree(msh, msh.topology.dim)
    coll = geometry.compute_colliding_cells(msh, geometry.compute_collisions_points(tree, probe_pts), probe_pts)
    probe_cells = []
    for i in range(len(probe_pts)):
        links = coll.links(i)
        if len(links) == 0:
            raise ValueError(f"probe point {probe_pts[i, :2]} lies outside the mesh (outer radius {outer:.3g} m)")
        probe_cells.append(links[0])
    probe_cells = np.array(probe_cells, dtype=np.int32)

    M = fpetsc.assemble_matrix(M_form, bcs=bcs, diag=0.0)
    M.assemble()
    m_s = case.sphere_mass
    # Newton acceptance: ||R|| <= newton_tol * m_s V0/dt + newton_atol_factor * F_c(0.4 * 2h1)  [N]
    residual_ref = m_s * v0 / dt
    residual_tol = (settings.newton_tol * residual_ref
                    + settings.newton_atol_factor * float(conway_force(case, 0.4 * case.film_thickness)))
    ndof = V.dofmap.index_map.size_local * V.dofmap.index_map_bs

    def petsc_vec(arr):
        x = M.createVecRight()
        x.array[:] = arr
        return x

    def mult(A, arr):
        y = A.createVecLeft()
        A.mult(petsc_vec(arr), y)
        return y.array.copy()

    make_ksp = mumps_lu

    def solve(ksp, rhs):
        x = M.createVecRight()
        ksp.solve(petsc_vec(rhs), x)
        if ksp.getConvergedReason() < 0:
            raise ConvergenceError(f"linear solve failed (KSP reason {ksp.getConvergedReason()})")
        return x.array.copy()

    def internal_force(uarr):
        u.x.array[:] = uarr
        b = fpetsc.assemble_vector(R_form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        out = b.array.copy()
        out[bc_dofs] = 0.0
        return out

    # state
    U = np.zeros(ndof)
    Vv = np.zeros(ndof)
    A_ = np.zeros(ndof)
    s, sv, sa = 0.0, v0, 0.0
    fint_n = np.zeros(ndof)
    c_n = contact.forces(U[top_r_dofs], U[top_z], s)
    dof_info = dict(dofs=ndof, contact_dofs=len(top_z))
    t_factor = 0.0

    schur = settings.use_schur
    if schur:
        tf = time.perf_counter()
        K = fpetsc.assemble_matrix(K_form, bcs=bcs)
        K.assemble()
        Aeff = K.copy()
        Aeff.scale(1 + alpha)
        Aeff.axpy(1.0 / (beta * dt**2), M)
        ksp = make_ksp(Aeff)
        S = compliance(ksp, ndof, top_z)
        t_factor = time.perf_counter() - tf
        Ku = lambda arr: mult(K, arr)  # noqa: E731

    hist = {k: [] for k in ("t", "sphere_displacement", "sphere_velocity", "contact_force", "contact_radius",
                            "top_displacement_axis", "interface_displacement_axis", "midplane_displacement_axis",
                            "energy_sphere", "energy_kinetic_solid", "energy_strain", "energy_penalty",
                            "max_penetration", "newton_iterations", "newton_residual")}
    hist["midplane_displacement_probes"] = []

    def record(t, c, its, res):
        u.x.array[:] = U
        vals = u.eval(probe_pts, probe_cells)
        hist["t"].append(t)
        hist["sphere_displacement"].append(s)
        hist["sphere_velocity"].append(sv)
        hist["contact_force"].append(c["F"])
        hist["contact_radius"].append(contact.contact_radius(U[top_r_dofs], U[top_z], s))
        hist["top_displacement_axis"].append(vals[0, 1])
        hist["interface_displacement_axis"].append(vals[1, 1])
        hist["midplane_displacement_axis"].append(vals[2, 1])
        hist["midplane_displacement_probes"].append(vals[3:, 1].copy())
        hist["energy_sphere"].append(0.5 * m_s * sv**2)
        hist["energy_kinetic_solid"].append(0.5 * float(np.dot(Vv, mult(M, Vv))))
        hist["energy_strain"].append(float(fem.assemble_scalar(E_form)))
        hist["energy_penalty"].append(c["energy"])
        hist["max_penetration"].append(float(np.max(c["p"][loaded])))
        hist["newton_iterations"].append(its)
        hist["newton_residual"].append(res)

    def make_run(complete):
        h_arr = {k: np.array(v) for k, v in hist.items()}
        scal = impact_scalars(h_arr, case) if complete else {}
        info = dict(mesh=quality_summary(msh) | ms.as_dict(), outer_radius=outer, dt=dt, beta=beta, gamma_newmark=gam,
                    penalty_stiffness=k_pen, theory=sc, solver="schur" if schur else "newton",
                    newton_residual_reference=residual_ref, newton_residual_tolerance=residual_tol,
                    timings=dict(mesh=t_mesh, factor=t_factor, total=time.perf_counter() - t_start), **dof_info)
        return ImpactRun(case, settings, h_arr, scal, info, complete)

    record(0.0, c_n, 0, 0.0)
    t, step, t_sep = 0.0, 0, None
    in_contact, f_peak = False, 0.0
    t_max = settings.max_time_factor * sc["tt"]
    while True:
        step += 1
        t = step * dt
        U_pred = U + dt * Vv + dt**2 * (0.5 - beta) * A_
        s_pred = s + dt * sv + dt**2 * (0.5 - beta) * sa
        try:
            if schur:
                b0 = mult(M, U_pred) / (beta * dt**2) + alpha * (Ku(U) + assemble_contact(c_n, ndof, top_r_dofs, top_z))
                b0[bc_dofs] = 0.0
                y = solve(ksp, b0)
                Unew, snew, c_new, its, res = schur_step(y, S, lambda rhs: solve(ksp, rhs), top_z, top_r_dofs,
                                                         contact, s, s_pred, m_s, beta, dt, alpha, c_n["F"],
                                                         residual_tol, settings.max_newton)
            else:
                Unew, snew, c_new, its, fint_new, res = newton_step(
                    U, U_pred, s, s_pred, m_s, beta, dt, alpha, fint_n, c_n, contact, top_r_dofs, top_z, internal_force,
                    lambda uarr: assemble_tangent(u, uarr, K_form, M, bcs, beta, dt, alpha, fpetsc), make_ksp, solve,
                    mult, M, bc_dofs, residual_tol, settings.max_newton)
        except ConvergenceError as exc:
            run = make_run(False)
            if on_partial:
                on_partial(run)
            raise ConvergenceError(f"impact step {step} (t = {t:.4e} s) diverged for case {case}: {exc}") from exc
        Anew = (Unew - U_pred) / (beta * dt**2)
        Vv = Vv + dt * ((1 - gam) * A_ + gam * Anew)
        sanew = (snew - s_pred) / (beta * dt**2)
        sv = sv + dt * ((1 - gam) * sa + gam * sanew)
        U, A_, s, sa = Unew, Anew, snew, sanew
        if not schur:
            fint_n = fint_new
        c_n = c_new
        if c_n["active"][-1]:
            raise ValueError(f"the contact reached the edge of the fine zone ({zone:.3g} m) at t = {t:.3e} s; "
                             "increase contact_zone_factor or contact_zone_radius")
        record(t, c_n, its, res)
        if progress and step % 50 == 0:
            progress(t, c_n["F"])
        # separation as in `impact_scalars`: the force is gone (round-off aside) and depth_plate = s - U <= 0
        f_peak = max(f_peak, c_n["F"])
        if c_n["F"] > FORCE_ROUNDOFF_RTOL * f_peak:
            in_contact = True
        elif in_contact and t_sep is None and sv < 0 and s + hist["midplane_displacement_axis"][-1] <= 0:
            t_sep = t
        if t_sep is not None and t >= t_sep + settings.tail_factor * sc["tt"]:
            break
        if t_sep is None and t > t_max:
            run = make_run(False)
            if on_partial:
                on_partial(run)
            raise ConvergenceError(f"no separation before t = {t_max:.3e} s ({settings.max_time_factor} x theory t_t) "
                                   f"for case {case}")
    return make_run(True)


def assemble_contact(c, ndof, r_dofs, z_dofs):
    out = np.zeros(ndof)
    out[r_dofs] += c["fr"]
    out[z_dofs] += c["fz"]
    return out


def schur_step(y, S, solve, top_z, top_r_dofs, contact, s_old, s_pred, m_s, beta, dt, alpha, F_old, tol, max_newton):
    """Solve u_C = y_C - (1+a) S f(u_C, s), m_s (s - s_pred)/(beta dt^2) + (1+a) F - a F_old = 0 by semismooth Newton.

    Acceptance on the residual of the returned state (module docstring): the field
    U = y - (1+a) A^-1 f(u_C) has U_C = u_C - g1, so its step residual is
    R_u = (1+a) (f(u_C - g1) - f(u_C)) on the contact DOFs (0 elsewhere) and
    R_s = m_s (s - s_pred)/(beta dt^2) + (1+a) F(u_C - g1) - a F_old; accepted when
    ||(R_u, R_s)|| <= tol [N]. Returns (U, s, contact forces at U, Newton updates, ||R||)."""
    nC = len(top_z)
    uC = y[top_z].copy()
    s = s_old
    zeros = np.zeros(nC)
    a1 = 1 + alpha
    ms_b = m_s / (beta * dt**2)
    history = []
    for its in range(max_newton + 1):
        c = contact.forces(zeros, uC, s)
        g1 = uC - y[top_z] + a1 * S @ c["fz"]
        cb = contact.forces(zeros, uC - g1, s)           # the contact of the back-substituted field
        norm = math.hypot(np.linalg.norm(a1 * (cb["fz"] - c["fz"])), ms_b * (s - s_pred) + a1 * cb["F"] - alpha * F_old)
        history.append(norm)
        if norm <= tol:
            break
        if its == max_newton:
            raise ConvergenceError(f"contact Newton (schur) did not reach ||R|| <= {tol:.3e} N in {max_newton} "
                                   f"iterations: residuals {', '.join(f'{x:.3e}' for x in history[-6:])} N "
                                   f"(last update |du_C| = {np.linalg.norm(delta[:nC]):.3e} m, |ds| = "
                                   f"{abs(delta[nC]):.3e} m)")
        g2 = ms_b * (s - s_pred) + a1 * c["F"] - alpha * F_old
        d = c["kzz"]
        J = np.empty((nC + 1, nC + 1))
        J[:nC, :nC] = np.eye(nC) + a1 * S * d[None, :]
        J[:nC, nC] = a1 * S @ d
        J[nC, :nC] = a1 * d
        J[nC, nC] = ms_b + a1 * d.sum()
        delta = np.linalg.solve(J, -np.concatenate([g1, [g2]]))
        uC += delta[:nC]
        s += delta[nC]
    rhs = np.zeros_like(y)
    rhs[top_z] = c["fz"]
    U = y - a1 * solve(rhs)
    return U, s, contact.forces(U[top_r_dofs], U[top_z], s), its, norm


def assemble_tangent(u, uarr, K_form, M, bcs, beta, dt, alpha, fpetsc):
    u.x.array[:] = uarr
    K = fpetsc.assemble_matrix(K_form, bcs=bcs)
    K.assemble()
    K.scale(1 + alpha)
    K.axpy(1.0 / (beta * dt**2), M)
    return K


def newton_step(U_old, U_pred, s_old, s_pred, m_s, beta, dt, alpha, fint_old, c_old, contact, r_dofs, z_dofs,
                internal_force, tangent, make_ksp, solve, mult, M, bc_dofs, tol, max_newton):
    """Monolithic Newton for (u, s): the sphere unknown is eliminated by a Schur complement each iteration;
    an update whose residual is not finite (an inverted element) is halved, up to 12 times.

    Accepted when the assembled step residual satisfies ||(R_u, R_s)|| <= tol [N] (module docstring).
    Returns (U, s, contact forces, Newton updates, internal force, ||R||)."""
    from petsc4py import PETSc
    a1 = 1 + alpha
    ms_b = m_s / (beta * dt**2)
    ndof = len(U_pred)
    fc_old = assemble_contact(c_old, ndof, r_dofs, z_dofs)
    bc_set = set(int(x) for x in bc_dofs)

    def residual(U, s):
        fint = internal_force(U)
        c = contact.forces(U[r_dofs], U[z_dofs], s)
        Ru = mult(M, U - U_pred) / (beta * dt**2) + a1 * (fint + assemble_contact(c, ndof, r_dofs, z_dofs)) \
            - alpha * (fint_old + fc_old)
        Ru[bc_dofs] = 0.0
        Rs = ms_b * (s - s_pred) + a1 * c["F"] - alpha * c_old["F"]
        return Ru, Rs, c, fint

    # start from the previous state
    U, s = U_old.copy(), s_old
    Ru, Rs, c, fint = residual(U, s)
    norm = math.hypot(np.linalg.norm(Ru), Rs)
    history = [norm]
    tau, dU, dsph = 1.0, np.zeros(ndof), 0.0
    for its in range(max_newton + 1):
        if norm <= tol:
            return U, s, c, its, fint, norm
        if its == max_newton:
            break
        J = tangent(U)
        for i in np.nonzero(c["p"] > 0)[0]:
            rows = [int(r_dofs[i]), int(z_dofs[i])]
            blk = a1 * np.array([[c["krr"][i], c["krz"][i]], [c["krz"][i], c["kzz"][i]]])
            if rows[0] in bc_set:
                blk[0, :] = 0
                blk[:, 0] = 0
            J.setValues(rows, rows, blk.ravel(), addv=PETSc.InsertMode.ADD_VALUES)
        J.assemble()
        ksp = make_ksp(J)
        Jus = np.zeros(ndof)
        Jus[r_dofs] = a1 * c["krz"]
        Jus[z_dofs] = a1 * c["kzz"]
        Jus[bc_dofs] = 0.0
        Jss = ms_b + a1 * float(np.sum(c["kzz"]))
        x1 = solve(ksp, -Ru)
        x2 = solve(ksp, Jus)
        ksp.destroy()
        J.destroy()
        dsph = (-Rs - Jus @ x1) / (Jss - Jus @ x2)
        dU = x1 - x2 * dsph
        tau = 1.0
        for _ in range(12):
            Ru_t, Rs_t, c_t, fint_t = residual(U + tau * dU, s + tau * dsph)
            if np.all(np.isfinite(Ru_t)) and np.isfinite(Rs_t):
                break
            tau *= 0.5
        else:
            raise ConvergenceError("Newton update gives a non-finite residual even when halved 12 times")
        U, s = U + tau * dU, s + tau * dsph
        Ru, Rs, c, fint = Ru_t, Rs_t, c_t, fint_t
        norm = math.hypot(np.linalg.norm(Ru), Rs)
        history.append(norm)
    raise ConvergenceError(f"Newton did not reach ||R|| <= {tol:.3e} N in {max_newton} iterations: residuals "
                           f"{', '.join(f'{x:.3e}' for x in history[:2] + history[-4:])} N (first, ..., last; "
                           f"last update |du| = {np.linalg.norm(tau * dU):.3e} m, |ds| = {abs(tau * dsph):.3e} m, "
                           f"step length {tau:g})")


def depth_candidates(h: dict, case: CoatedPlateCase) -> dict:
    """The FEM counterparts of the paper's delta [m] (see the module docstring)."""
    return {"depth_plate": h["sphere_displacement"] + h["midplane_displacement_axis"],  # s - downward U
            "film_compression": h["interface_displacement_axis"] - h["top_displacement_axis"],
            "depth_from_force": np.sqrt(np.maximum(h["contact_force"], 0) / deep_stiffness(case))}


def _zero_crossing(t, y, j):
    """Time at which y changes sign between samples j-1 and j (linear interpolation)."""
    if y[j - 1] == y[j]:
        return float(t[j])
    return float(t[j - 1] + (t[j] - t[j - 1]) * y[j - 1] / (y[j - 1] - y[j]))


def impact_scalars(h: dict, case: CoatedPlateCase) -> dict:
    """delta_m, F_m, t_c, t_t, e, I_t of the FIRST contact, the re-contact flag, the depth candidates side by side.

    First separation t_sep = contact_duration: the first zero of depth_plate (delta = x_s - U, Eq. 4)
    after it has become positive (so after the first contact's peak), interpolated. The first contact runs from t = 0 to the first step at or after
    t_sep at which the force is round-off (<= 1e-9 F_max; `contact_duration_force`, the zero of the
    largest nodal penetration interpolated: `time_separation_force`); maxima (delta_m, F_m) and their
    times (t_c = time_max_depth_plate, Eq. 37) are taken over it. At t_sep (linear interpolation):
    restitution e = -v_s(t_sep)/V0, total_impulse = int_0^t_sep F dt (trapezoid). A force above
    round-off after the first contact is a re-contact: recontact = True, time_recontact (None if
    none), max_force_recontact. End-of-run values: restitution_end, total_impulse_run."""
    t, F = h["t"], h["contact_force"]
    v = h["sphere_velocity"]
    depths = depth_candidates(h, case)
    depth_plate, film_comp = depths["depth_plate"], depths["film_compression"]
    f_tol = FORCE_ROUNDOFF_RTOL * float(F.max())
    positive = np.nonzero(depth_plate > 0)[0]
    if positive.size == 0:
        raise ValueError("no contact in the history: depth_plate never positive")
    after = np.nonzero(depth_plate[positive[0]:] <= 0)[0]
    if after.size == 0:
        raise ValueError(f"no separation in the history (depth_plate > 0 up to t = {t[-1]:.4e} s)")
    j1 = positive[0] + after[0]                      # first sample after the first separation
    t_sep = _zero_crossing(t, depth_plate, j1)
    gone = np.nonzero(F[j1:] <= f_tol)[0]
    jF = j1 + gone[0] if gone.size else len(t) - 1   # first sample with the force gone
    first = slice(0, jF + 1)
    out = {}
    for name, d in depths.items():
        j = int(np.argmax(d[first]))
        out[f"max_{name}"] = float(d[j])
        out[f"time_max_{name}"] = float(t[j])
    out["contact_duration"] = t_sep
    out["contact_duration_force"] = float(t[jF])
    pen = h.get("max_penetration")
    crossing = pen is not None and jF > 0 and pen[jF - 1] > 0 >= pen[jF]
    out["time_separation_force"] = _zero_crossing(t, pen, jF) if crossing else float(t[jF])
    out["max_force"] = float(F[first].max())
    out["time_max_force"] = float(t[int(np.argmax(F[first]))])
    ts = np.r_[t[:j1], t_sep]
    out["total_impulse"] = float(np.trapezoid(np.r_[F[:j1], np.interp(t_sep, t, F)], ts))
    out["total_impulse_run"] = float(np.trapezoid(F, t))
    out["restitution"] = float(-np.interp(t_sep, t, v) / v[0])
    out["restitution_end"] = float(-v[-1] / v[0])
    again = np.nonzero(F[jF + 1:] > f_tol)[0]
    out["recontact"] = bool(again.size)
    if again.size:
        jr = jF + 1 + again[0]
        out["time_recontact"] = (_zero_crossing(t, pen, jr) if pen is not None and pen[jr - 1] <= 0 < pen[jr]
                                 else float(t[jr]))
        out["max_force_recontact"] = float(F[jr:].max())
    else:
        out["time_recontact"] = None
        out["max_force_recontact"] = 0.0
    e_tot = h["energy_sphere"] + h["energy_kinetic_solid"] + h["energy_strain"] + h["energy_penalty"]
    out["energy_drift"] = float(np.max(np.abs(e_tot / e_tot[0] - 1)))
    out["max_contact_radius"] = float(h["contact_radius"][first].max())
    out["max_film_strain"] = float(film_comp[first].max() / case.film_thickness)
    return out

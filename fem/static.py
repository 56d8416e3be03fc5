"""Static indentation of the coated plate by a rigid sphere (Appendix A1, A2; Fig. 2).

Axisymmetric, frictionless (by default) penalty contact (`fem.contact`), displacement control of the sphere
depth delta up to `max_depth_ratio` * 2h1 (0.4 in Appendix A2) in load steps; bottom fixed, axis
u_r = 0, outer edge traction free (`fem.problem`). Each load step starts from the linear
extrapolation of the last two converged states; a step that fails is halved (max_bisections).

The contact force is computed two ways: the contact integral F = dPi_c/d delta
(int k <p> dp/d delta 2 pi r ds, or its nodal sum) and the reaction at the fixed bottom (sum of the
elastic residual over the bottom u_z DOFs). gamma(delta) = F / (pi E1' R delta^2/(2h1)), the ratio
of Eq. (2) to Eq. (1).

Step solvers (`StaticSettings.solver`, `fem.settings`), all for the same discrete equations:
- "snes": PETSc Newton on the whole problem (the reference; Gauss-point contact);
- "schur" (small strain + paraboloid gap): the solid is linear, so u = -K^-1 P^T f_c(u_C) with u_C
  the contact DOFs; K is factorised once and each load step is a small dense semismooth Newton
  on u_C (`fem.condensed`);
- "condensed" (any model): the same condensation with the finite-strain bulk tangent frozen and
  refreshed when the iteration slows (`fem.condensed`).
The contact is integrated at Gauss points ("gauss", the default) or lumped at the nodes
("nodal", as in the impact solver); `tests/test_fem_core.py` shows that both give the same F(delta).
Coulomb friction (`StaticSettings.friction` = mu; the paper's Abaqus runs: penalty friction, mu = 0.01)
is a nodal tangential penalty with a stick/slip return map per top node (`fem.friction`), its history carried
from one accepted load step to the next: it needs contact="nodal" and a condensed solver ("schur" or
"condensed", whose contact Newton then searches on the residual norm); SNES is refused. friction = 0 is the
frictionless code path unchanged.

Acceptance of a load step (R = R_el + R_c, the residual of the discrete equilibrium in force
units [N], Dirichlet rows removed; F_c = Conway's force, Eq. 1):
- "snes": PETSc's test ||R|| <= max(snes_rtol ||R_0||, residual_atol_factor F_c(delta_max)),
  R_0 the residual of the step's predicted state; snes_stol = 0, so a small update alone never
  counts; the converged reason is checked (reason <= 0 halves the load increment);
- "schur" (linear solid): ||R|| <= schur_rtol F_c(delta) + residual_atol_factor F_c(delta_max), for the
  field returned (by formula, `fem.condensed`). A residual in force units rather than a
  displacement: the penalty turns a displacement error g_i into a force error k w_i g_i (~1e8 N/m
  per node at the default mesh), so only a force tolerance bounds the error of gamma = F/F_c;
- "condensed" (finite strain): SNES's test on the assembled residual (the finite-strain residual
  has a round-off floor, ~1e-9 N here, below which an absolute test at small depths cannot go).
Not met in max_newton iterations: the load increment is halved.
A step that fails after max_bisections halvings raises ConvergenceError with the residual, the
tolerance and the iterations; the final residual of every accepted step is recorded
(`IndentationResult.newton_residual`).

The film strain at the axis is recorded per step: film_compression_ratio =
(u_z(interface) - u_z(top)) / (2h1) at r = 0 (on a rigid base it equals delta/(2h1) up to the
penalty penetration, Eq. 1's assumption of a film compressed by the whole depth).

Distributed mesh (one large case on several processes): every rank of an MPI job calls
`solve_indentation(case, settings, static_discretisation(case, settings), comm=MPI.COMM_WORLD)`, e.g. in a script run as

    .venv/bin/mpiexec -n 2 .venv/bin/python -m mpi4py my_case.py

(`-m mpi4py`: an exception on one rank aborts the job instead of leaving the others waiting). Gmsh meshes on
rank 0, dolfinx partitions the mesh over `comm`, SNES solves with MUMPS in parallel; the contact force, the
bottom reaction, the contact radius, the axis probes (film strain, midplane) and the DOF count are reduced over
the ranks, so every rank returns the same IndentationResult, with gamma equal to the serial run's to the solver
tolerance (tests/test_distributed.py; speed-up: bench/bench_distributed.py). The condensed solvers ("schur",
"condensed", and "auto", which picks one of them) do serial numpy/scipy linear algebra on the contact DOFs: with
a comm of more than one process they raise ValueError naming StaticSettings.solver. The default comm is
MPI.COMM_SELF (serial), what sweeps use, so their workers are untouched. A distributed solve needs PETSc
initialised on a communicator that holds comm: not inside a sweep worker, where `coatimpact.runs.sweep` initialises
it on MPI.COMM_SELF (`use_petsc_comm_self`, under mpi4py.futures), else ValueError.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.contact import conway_force
from coatimpact.meshing.coated_plate import BOTTOM
from coatimpact.meshing.discretisation import STATIC_ZONE_FACTOR, StaticDiscretisation
from .condensed import CondensedStep, FrozenTangent
from .contact import ContactDofs, GaussContact, NodalContact
from .errors import ConvergenceError
from .friction import FrictionalNodalContact
from .forms import compiling
from .problem import CoatedPlateProblem, ElasticModel
from .protocols import Tolerance
from .results import IndentationResult
from .settings import ModelSettings

__all__ = ["ConvergenceError", "IndentationResult", "StaticSettings", "solve_indentation"]

CONTACTS = ("gauss", "nodal")


@dataclass(frozen=True)
class StaticSettings(ModelSettings):
    """Model and solver settings of one static indentation run (all recorded with the results).

    A load step is accepted on the residual R of the discrete equilibrium in force units (module
    docstring): SNES and condensed ||R|| <= max(snes_rtol ||R_0||, residual_atol_factor F_c(delta_max)); Schur
    ||R|| <= schur_rtol F_c(delta) + residual_atol_factor F_c(delta_max); F_c of Eq. (1). Not met
    in max_newton iterations: the increment is halved (max_bisections times), then ConvergenceError.
    contact_size None: 2h1/FILM_CELLS (meshing.sizing.static_contact_size; the paper's 0.01 mm). The mesh of a run is
    resolved from these by meshing.sizing.static_discretisation and handed to the solver (`solve_indentation`)."""
    REFERENCE: ClassVar[str] = "snes"

    max_depth_ratio: float = 0.4       # delta_max / (2h1)
    load_steps: int = 8
    outer_radius: float = 6e-3         # Appendix A1: 6 mm
    contact_zone_factor: float = STATIC_ZONE_FACTOR   # fine zone radius / a_max, a_max = sqrt(2 R delta_max)
    far_size_factor: float = 0.2       # far element size / (plate thickness + film thickness)
    contact_quadrature_degree: int = 6
    snes_rtol: float = 1e-9            # SNES, condensed: ||R|| <= snes_rtol ||R_0|| (R_0: the step's predicted state) ...
    residual_atol_factor: float = 1e-9 # ... or ||R|| <= residual_atol_factor * F_c(delta_max) [N] (all solvers)
    schur_rtol: float = 1e-10          # Schur: ||R|| <= schur_rtol * F_c(delta) + the absolute tolerance
    max_newton: int = 30
    max_bisections: int = 6
    contact: str = "gauss"             # "gauss" (penalty integral at Gauss points) or "nodal" (lumped), fem.contact
    # friction (ModelSettings.friction, fem.friction) > 0 needs contact="nodal" and a condensed solver

    def __post_init__(self):
        super().__post_init__()
        if not 0 < self.max_depth_ratio <= 0.8:
            raise ValueError(f"max_depth_ratio must lie in (0, 0.8], got {self.max_depth_ratio}")
        if self.load_steps < 1:
            raise ValueError(f"load_steps must be >= 1, got {self.load_steps}")
        if not (self.snes_rtol > 0 and self.schur_rtol > 0 and self.residual_atol_factor >= 0):
            raise ValueError(f"need snes_rtol > 0, schur_rtol > 0, residual_atol_factor >= 0; got {self.snes_rtol}, "
                             f"{self.schur_rtol}, {self.residual_atol_factor}")
        if self.contact not in CONTACTS:
            raise ValueError(f"contact must be one of {CONTACTS}, got {self.contact!r}")
        if self.contact == "nodal" and self.step_solver == "snes":
            raise ValueError("contact 'nodal' needs a condensed solver ('schur' or 'condensed'), not 'snes'")
        if self.friction > 0 and self.contact != "nodal":
            raise ValueError(f"friction = {self.friction:g} is implemented for the nodal contact only (fem.friction, "
                             f"a per-node stick/slip history): set contact='nodal', not {self.contact!r} (the SNES "
                             "path with Gauss-point contact has no friction)")

    def max_depth(self, case: CoatedPlateCase) -> float:
        return self.max_depth_ratio * case.film_thickness


# --- the static problem -----------------------------------------------------------------------------

class StaticEquations:
    """G(U) = f_int(U): the bulk part of the static equilibrium R = f_int + P^T f_c (fem.condensed), a
    `fem.protocols.StepEquations`."""
    c, sphere, start_from_bulk = 1.0, None, False

    def __init__(self, problem: CoatedPlateProblem):
        self.problem, self.linear = problem, problem.linear

    def bulk_residual(self, U):
        return self.problem.internal_force(U)

    def bulk_load(self):
        return None   # no load but the contact

    def tangent(self, U: np.ndarray, A=None):
        """K(U) = d f_int/dU (Dirichlet rows and columns: the identity), into A if given."""
        return self.problem.assemble_tangent(U, A)

    def remainder_guess(self, tangent) -> None:
        """None: load steps are few and far apart, no remainder to carry from one to the next."""
        return None


class Indentation:
    """One case set up for indentation: the coated plate (bottom fixed), the sphere's contact, a step solver."""

    def __init__(self, case: CoatedPlateCase, settings: StaticSettings, discretisation: StaticDiscretisation,
                 comm=None):
        from dolfinx import fem
        self.case, self.settings, self.discretisation = case, settings, discretisation
        self.mesh_settings = ms = discretisation.mesh
        check_comm(settings, comm)
        self.problem = p = CoatedPlateProblem(case, ms, discretisation.outer_radius, ElasticModel.of(settings),
                                              supports=("bottom", "axis"), comm=comm)
        t0 = time.perf_counter()
        self.depth = fem.Constant(p.mesh, 0.0)
        self.penalty = settings.penalty_factor * case.film_effective_modulus / ms.contact_size
        finite = settings.finite_strain
        zone = p.top.within(ms.contact_radius)
        # friction acts tangentially, radially for the vertical gap of small strain too: the top nodes' u_r in C
        self.dofs = ContactDofs(zone.node_dofs, finite or settings.friction > 0, p.bc_dofs)
        # every top node (of all ranks), for the contact radius (the same penetration as the contact)
        self.nodes = NodalContact(p.gather(p.top.r), p.gather(p.top.weight), case.sphere_radius, self.penalty,
                                  settings.gap, finite)
        if settings.contact == "gauss":
            self.contact = GaussContact(p, self.depth, self.penalty, case.sphere_radius, settings.gap, finite,
                                        settings.contact_quadrature_degree, self.dofs)
        else:
            self.contact = NodalContact(zone.r, zone.weight, case.sphere_radius, self.penalty, settings.gap, finite,
                                        self.dofs)
            if settings.friction > 0:
                self.contact = FrictionalNodalContact(self.contact, settings.friction,
                                                      settings.friction_elastic_slip * ms.contact_size)
        # axis probes: top, film/plate interface, plate midplane (Zener's delta = sphere - midplane, Eq. 4)
        self.probe = p.probe([(0.0, 0.0), (0.0, -case.film_thickness),
                              (0.0, -case.film_thickness - 0.5 * case.plate_thickness)])
        self.bottom_z = p.facet_dofs(BOTTOM, 1)
        self.force_scale = float(conway_force(case, settings.max_depth(case)))
        self.atol = settings.residual_atol_factor * self.force_scale
        self.stepper = SnesStep(self) if settings.step_solver == "snes" else CondensedLoadStep(self)
        self.setup_time = time.perf_counter() - t0

    def tolerance(self, depth: float) -> Tolerance:
        """Acceptance [N] (module docstring): "schur" schur_rtol F_c(delta) + atol (absolute); "condensed" (a
        finite-strain solid, whose assembled residual has a round-off floor) SNES's max(snes_rtol ||R_0||, atol),
        relative to the start's ||R_0||; SNES applies that itself."""
        if self.problem.linear:
            return Tolerance(self.settings.schur_rtol * float(conway_force(self.case, depth)) + self.atol)
        return Tolerance(self.atol, relative=self.settings.snes_rtol)

    def contact_force(self, U: np.ndarray, depth: float) -> float:
        return self.contact.sphere_force(U, depth)

    def check_zone(self, U: np.ndarray, depth: float) -> None:
        edge = self.contact.reaches_zone_edge(U, depth)
        if self.problem.comm.size > 1:
            edge = self.problem.comm.allreduce(bool(edge), op=_mpi().LOR)
        if edge:
            raise ValueError("the contact reached the edge of the fine zone; increase contact_zone_factor")

    def measure(self, U: np.ndarray, depth: float) -> dict:
        """Contact force, bottom reaction, contact radius and axis film compression of an accepted state."""
        p = self.problem
        fr = p.owned_sum(p.internal_force(U, bc_rows_zero=False), self.bottom_z)
        ur, uz = p.gather(U[p.top.node_dofs[:, 0]]), p.gather(U[p.top.node_dofs[:, 1]])
        uz_top, uz_interface, uz_mid = self.probe(U)[:, 1]
        return dict(fc=self.contact_force(U, depth), fr=fr, a=self.nodes.contact_radius(ur, uz, depth),
                    film=(uz_interface - uz_top) / self.case.film_thickness, mid=uz_mid)

    def info(self) -> dict:
        info = self.problem.info()
        info["penalty_stiffness"] = self.penalty
        info["solver"] = self.settings.step_solver
        info["contact"] = self.settings.contact
        info["contact_dofs"] = int(self.problem.comm.allreduce(len(self.dofs)))
        if self.problem.comm.size > 1:
            info["mpi_processes"] = self.problem.comm.size
        info.update(self.stepper.info())
        return info


def _mpi():
    from mpi4py import MPI
    return MPI


def check_comm(settings: StaticSettings, comm) -> None:
    """A distributed mesh (comm of more than one process) needs the SNES path and PETSc on a communicator that
    holds comm (module docstring); ValueError otherwise, naming the setting."""
    if comm is None or comm.size == 1:
        return
    if settings.step_solver != "snes":
        raise ValueError(f"StaticSettings.solver = {settings.solver!r} (step solver {settings.step_solver!r}) runs "
                         f"serially only (numpy/scipy on the contact DOFs); a distributed mesh (comm of {comm.size} "
                         "processes) needs solver='snes'")
    from petsc4py import PETSc
    if PETSc.COMM_WORLD.getSize() < comm.size:
        raise ValueError(f"comm has {comm.size} processes but PETSc was initialised on a communicator of "
                         f"{PETSc.COMM_WORLD.getSize()} (MPI.COMM_SELF, e.g. by coatimpact.runs.sweep under "
                         "mpi4py.futures): a distributed solve cannot run inside a sweep worker")


class SnesStep:
    """One load step by PETSc SNES on R = R_el + R_c (Gauss contact); returns (reason, iterations, ||R|| [N], U).

    Convergence is PETSc's (snes_rtol relative to the initial residual, snes_atol, snes_stol = 0); the caller
    rejects reason <= 0."""

    def __init__(self, ind: Indentation):
        import ufl
        from dolfinx.fem.petsc import NonlinearProblem
        s, p = ind.settings, ind.problem
        opts = {"snes_type": "newtonls", "snes_linesearch_type": "basic", "snes_rtol": s.snes_rtol,
                "snes_atol": ind.atol, "snes_stol": 0.0, "snes_max_it": s.max_newton,
                "ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}
        R = p.residual + ind.contact.residual
        self.u = p.u
        with compiling(R) as options:
            self.problem = NonlinearProblem(R, p.u, petsc_options_prefix="coatimpact_static_", bcs=p.bcs,
                                            J=ufl.derivative(R, p.u, p.du), petsc_options=opts,
                                            jit_options=options)

    def solve(self, U: np.ndarray, depth: float, tol: Tolerance):
        self.u.x.array[:] = U
        self.problem.solve()
        snes = self.problem.solver
        return snes.getConvergedReason(), snes.getIterationNumber(), snes.getFunctionNorm(), self.u.x.array.copy()

    def tolerance_text(self, ind: Indentation, tol: Tolerance) -> str:
        return Tolerance(ind.atol, relative=ind.settings.snes_rtol).describe()     # PETSc's own test

    def info(self) -> dict:
        return {}


class CondensedLoadStep:
    """One load step by the condensed Newton (fem.condensed): "schur" for a linear solid, else "condensed"."""

    def __init__(self, ind: Indentation):
        p, s = ind.problem, ind.settings
        self.indentation = ind
        self.equations = StaticEquations(p)
        self.tangent = FrozenTangent(self.equations.tangent, ind.dofs.dofs, np.zeros(p.ndof),
                                     factorisation="cholesky" if p.symmetric_tangent else "lu")
        self.step = CondensedStep(self.tangent, ind.contact, s.max_newton, s.tangent_refresh_rate, s.step_solver)

    def solve(self, U: np.ndarray, depth: float, tol: Tolerance):
        try:
            sol = self.step.solve(self.equations, U, depth, tol)
        except ConvergenceError as exc:
            return -1, exc.iterations, exc.residual, U
        return 1, sol.iterations, sol.residual, sol.U

    def tolerance_text(self, ind: Indentation, tol: Tolerance) -> str:
        return tol.describe()

    def info(self) -> dict:
        return dict(factorisations=self.tangent.solver.factorisations)


# --- the load path ------------------------------------------------------------------------------------

@dataclass
class LoadHistory:
    """The accepted load steps (depth [m] and what `Indentation.measure` returns, iterations, residual)."""
    rows: list = field(default_factory=list)

    def add(self, depth, measured, its, res):
        self.rows.append(dict(depth=depth, its=its, res=res, **measured))

    def array(self, key):
        return np.array([row[key] for row in self.rows])


def solve_load_step(ind: Indentation, states, target: float):
    """Solve at depth `target`, halving the increment on failure; returns (depth, its, residual, U)."""
    s = ind.settings
    (U1, d1), (U0, d0) = states[-1], (states[-2] if len(states) > 1 else (None, None))
    depth = target
    for _ in range(s.max_bisections + 1):
        # linear predictor from the last two converged states
        U = U1 + (depth - d1) / (d1 - d0) * (U1 - U0) if U0 is not None else U1.copy()
        ind.depth.value = depth
        tol = ind.tolerance(depth)
        reason, its, res, U_new = ind.stepper.solve(U, depth, tol)
        finite = bool(np.all(np.isfinite(U_new)))
        if ind.problem.comm.size > 1:        # every rank takes the same branch (SNES's reason is global already)
            finite = ind.problem.comm.allreduce(finite, op=_mpi().LAND)
        if reason > 0 and finite:
            return depth, its, res, U_new
        depth = 0.5 * (d1 + depth)
    raise ConvergenceError(
        f"static indentation did not converge: case {ind.case}, settings {s}, at depth {ind.depth.value:.4e} m after "
        f"{s.max_bisections} bisections (reason {reason}, {its} iterations, residual {res:.3e} N; tolerance "
        f"{ind.stepper.tolerance_text(ind, tol)})")


def solve_indentation(case: CoatedPlateCase, settings: StaticSettings, discretisation: StaticDiscretisation,
                      progress=None, comm=None, fields_dir=None) -> IndentationResult:
    """Static F-delta curve of the sphere pressed into the coated plate (Appendix A1/A2), on the mesh
    `discretisation` (meshing.sizing.static_discretisation of the case and settings).

    fields_dir: write the fields of the final load step there (`fem.fields`; None: none, no cost).

    comm: the MPI communicator the mesh is distributed over (None: MPI.COMM_SELF, serial); more than one process
    needs StaticSettings(solver="snes") and every rank of comm calling this (module docstring)."""
    t0 = time.perf_counter()
    ind = Indentation(case, settings, discretisation, comm)
    t_mesh = ind.problem.mesh_time
    dmax = settings.max_depth(case)
    targets = list(dmax * np.arange(1, settings.load_steps + 1) / settings.load_steps)
    states = [(np.zeros(ind.problem.ndof), 0.0)]
    history = LoadHistory()
    t_solve = ind.setup_time
    while targets:
        ts = time.perf_counter()
        depth, its, res, U = solve_load_step(ind, states, targets[0])
        t_solve += time.perf_counter() - ts
        if depth == targets[0]:
            targets.pop(0)
        ind.check_zone(U, depth)
        history.add(depth, ind.measure(U, depth), its, res)
        ind.contact.commit(U[ind.dofs.dofs], depth)     # the friction history of the next load step (if any)
        if progress:
            progress(depth, history.rows[-1]["fc"])
        states = [states[-1], (U, depth)]
    a = history.array("a")
    if a[-1] > ind.mesh_settings.contact_radius:
        raise ValueError(f"contact radius {a[-1]:.3g} m left the fine mesh zone "
                         f"({ind.mesh_settings.contact_radius:.3g} m); increase contact_zone_factor")
    if fields_dir is not None:
        from .fields import write_static_fields
        write_static_fields(fields_dir, ind, U, depth, history.rows[-1])
    return indentation_result(ind, history, dict(mesh=t_mesh, solve=t_solve, total=time.perf_counter() - t0))


def indentation_result(ind: Indentation, history: LoadHistory, timings: dict) -> IndentationResult:
    """The result (fem.results.IndentationResult) of the accepted load steps `history` of `ind`, with gamma =
    F/F_c at the sphere's depth and at Zener's depth (Eq. 2 over Eq. 1); `timings` [s]."""
    case = ind.case
    depth, force, mid = history.array("depth"), history.array("fc"), history.array("mid")
    depth_midplane = depth + mid
    return IndentationResult(case, ind.settings.as_dict(), ind.discretisation.as_dict(), depth, force,
                             history.array("fr"), history.array("a"), force / conway_force(case, depth),
                             history.array("its"), ind.info(), timings, dofs=ind.problem.ndof_global,
                             film_compression_ratio=history.array("film"), newton_residual=history.array("res"),
                             midplane_displacement_axis=mid, depth_midplane=depth_midplane,
                             gamma_midplane=force / conway_force(case, depth_midplane))

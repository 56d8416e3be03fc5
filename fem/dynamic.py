"""Implicit dynamic FEM of a rigid sphere impacting the coated plate (Appendix A1, Fig. 4).

Axisymmetric film + plate (plate bottom free, outer edge fixed as in the paper, axis u_r = 0;
`fem.problem`), rigid sphere of mass m_s with initial velocity V0 (downward displacement s),
nodal penalty contact (`fem.contact`), frictionless by default (`friction` = mu > 0: the nodal Coulomb
penalty of `fem.friction`, its stick/slip history committed at every accepted time step). Time integration: HHT-alpha (alpha = 0 is
Newmark average acceleration, which conserves energy; the default alpha = -0.05 damps the
step-to-step chatter of the penalty force while changing the impact scalars by < 0.01 %). The
sphere and the solid are solved monolithically.

Sizes: the solver is handed them (`meshing.discretisation.ImpactDiscretisation`: mesh, outer radius, dt, the contact
duration its end criteria scale with) and sizes nothing itself. `meshing.sizing.impact_discretisation` resolves
them from the theory: above the critical velocity V_cr (Eq. 61) the deep model (d_m of Eq. 23, t_t of Eq. 36, T of
Eq. 14), below it the shallow (Hertz/Zener) model of Table 1 (d*_m, t*_t, T*). The fine zone is
contact_zone_factor * a_m, a_m = sqrt(2 R d_m) (d_m capped at DEPTH_CAP * 2h1), its element size
min(2h1/FILM_CELLS, a_m/CELLS_ACROSS) unless given (the constants of meshing.sizing), dt = t_t / steps_per_contact,
the outer radius radius_safety * r_R (Eq. 38) of that t_t.

Step solvers (`DynamicSettings.solver`, `fem.settings`), all for the same step equations:
- "schur" (small strain + paraboloid gap) and "condensed" (any model): the contact DOFs and the
  sphere are condensed out of the step (`fem.condensed`); for small strain A = M/(beta dt^2) +
  (1 + alpha) K is factorised once per run, for finite strain its frozen counterpart is refreshed
  when the iteration slows;
- "newton" (the reference): full Newton, the tangent refactorised every iteration and the sphere
  eliminated by a Schur complement.

The scalars (`fem.impact_scalars`) are read at the first separation (depth_plate = s - U back to
0); the run stops tail_factor * t_t after the first step with the force gone and depth_plate <= 0.

Newton acceptance (every solver, every step): the residual of the monolithic step equations in
force units, R = (R_u, R_s) with R_u = M (u - u_pred)/(beta dt^2) + (1 + alpha)(f_int + f_c)(u)
- alpha (f_int + f_c)(u_n) (bc rows removed) and R_s the sphere's m_s (s - s_pred)/(beta dt^2) +
(1 + alpha) F - alpha F_n, must satisfy
    ||R||_2 <= newton_tol * m_s V0 / dt + newton_atol_factor * F_c(delta = 0.4 * 2h1)
(F_c: Conway's force, Eq. 1). m_s V0/dt is the force that stops the sphere in one step, so
newton_tol bounds the error of the step's sphere displacement increment relative to V0 dt. The
small-strain solvers evaluate R exactly by formula for the field they return (`fem.condensed`),
the others assemble it. A step that does not meet it in max_newton iterations raises
ConvergenceError (the partial history goes to `on_partial` first).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.contact import conway_force
from coatimpact.meshing.discretisation import MIN_STEPS_PER_CONTACT, RADIUS_SAFETY, ZONE_FACTOR, ImpactDiscretisation
from .condensed import CondensedStep, FrozenTangent, SphereEquation, StepSolution
from .contact import ContactDofs, NodalContact
from .errors import ConvergenceError
from .friction import FrictionalNodalContact
from .impact_scalars import FORCE_ROUNDOFF_RTOL, impact_scalars
from .linalg import DirectSolver
from .problem import CoatedPlateProblem, ElasticModel, to_scipy
from .protocols import NodalContactModel, Tolerance
from .results import ImpactRun, RunScalars
from .settings import ModelSettings

@dataclass(frozen=True)
class DynamicSettings(ModelSettings):
    """Model, mesh and time-integration settings of one impact run (recorded with the results).

    Newton acceptance (see the module docstring): a step is accepted when the residual of the step
    equations (force units, sphere and solid together) satisfies
    ||R||_2 <= newton_tol * m_s V0 / dt + newton_atol_factor * F_c(0.4 * 2h1); otherwise the Newton
    iteration continues, up to max_newton updates, then ConvergenceError. The final ||R|| [N] and the
    number of updates of every step are in the history (`newton_residual`, `newton_iterations`).
    contact_size None: min(2h1/FILM_CELLS, a_m/CELLS_ACROSS) (meshing.sizing), a_m = sqrt(2 R d_m) of the predicted d_m.
    The sizing fields are resolved into the run's mesh and dt by meshing.sizing.impact_discretisation."""
    REFERENCE: ClassVar[str] = "newton"

    contact_zone_factor: float = ZONE_FACTOR  # fine zone radius / a_max (a_max from the theory's d_m)
    plate_layers: int = 4                # elements through the plate thickness (far field)
    radius_safety: float = RADIUS_SAFETY  # outer radius = radius_safety * r_R (Eq. 38, theory's t_t)
    outer_radius: float | None = None    # explicit outer radius [m] (overrides radius_safety)
    steps_per_contact: int = 400         # dt = t_t(theory) / steps_per_contact
    tail_factor: float = 0.25            # run until separation + tail_factor * t_t
    alpha: float = -0.05                 # HHT-alpha in [-1/3, 0]; 0 = Newmark average acceleration
    newton_tol: float = 1e-10            # residual tolerance relative to m_s V0 / dt (class docstring)
    newton_atol_factor: float = 1e-12    # absolute residual tolerance / F_c(delta = 0.4 * 2h1), Eq. (1)
    max_newton: int = 40
    fixed_bottom: bool = False           # clamp the plate bottom (rigid-base limit, lambda -> 0)
    probe_radii: tuple = ()              # plate-midplane deflection probes [m] (Fig. 9)
    max_time_factor: float = 3.0         # abort if no separation before max_time_factor * t_t
    time_step: float | None = None       # explicit dt [s] (overrides steps_per_contact)
    contact_zone_radius: float | None = None  # explicit fine-zone radius [m] (overrides contact_zone_factor)
    time_scale: float | None = None      # explicit contact-duration scale [s] replacing the theory's t_t
                                         # (for cases outside the theory, e.g. Hertz on a block)
    # condensed (finite strain): refactorise when ||R_k+1|| > rate ||R_k||. The time steps' remainder guess starts
    # every step near the solution, so fewer refreshes (~0.5 more updates a step) cost less than the static 0.05:
    # measured (lambda = 0.6 neo-Hookean impact) 8-9 % less CPU at h = 0.02 and 0.01 mm, e changed by < 1e-9
    tangent_refresh_rate: float = 0.25

    def __post_init__(self):
        super().__post_init__()
        if not -1.0 / 3.0 <= self.alpha <= 0.0:
            raise ValueError(f"alpha (HHT) must lie in [-1/3, 0], got {self.alpha}")
        if self.steps_per_contact < MIN_STEPS_PER_CONTACT:
            raise ValueError(f"steps_per_contact must be >= {MIN_STEPS_PER_CONTACT} to resolve the contact, "
                             f"got {self.steps_per_contact}")
        if self.plate_layers < 1:
            raise ValueError(f"plate_layers must be >= 1, got {self.plate_layers}")
        if not (self.newton_tol > 0 and self.newton_atol_factor >= 0 and self.max_newton >= 1):
            raise ValueError(f"need newton_tol > 0, newton_atol_factor >= 0, max_newton >= 1; got {self.newton_tol}, "
                             f"{self.newton_atol_factor}, {self.max_newton}")


# --- HHT-alpha ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class HHT:
    """HHT-alpha coefficients: beta = (1 - alpha)^2/4, gamma = (1 - 2 alpha)/2, step dt."""
    alpha: float
    dt: float

    @property
    def beta(self) -> float:
        return (1 - self.alpha) ** 2 / 4

    @property
    def gamma(self) -> float:
        return (1 - 2 * self.alpha) / 2

    def predict(self, x, v, a):
        return x + self.dt * v + self.dt**2 * (0.5 - self.beta) * a

    def correct(self, x_new, x_pred, v, a):
        """(v_new, a_new) from the step's solution."""
        a_new = (x_new - x_pred) / (self.beta * self.dt**2)
        return v + self.dt * ((1 - self.gamma) * a + self.gamma * a_new), a_new


@dataclass(frozen=True)
class ImpactState:
    """Solid (U, V, A) and sphere (s, v, a) at one time, the contact there and f_n = f_int + P^T f_c [N]."""
    t: float
    U: np.ndarray
    V: np.ndarray
    A: np.ndarray
    s: float
    sv: float
    sa: float
    contact: object      # ContactEval at (U, s)
    fint: np.ndarray     # f_int(U), Dirichlet rows 0
    force: np.ndarray    # f_int(U) + P^T f_c(U, s)
    previous: tuple | None = None   # (U, f_int(U)) of the previous step (a nonlinear bulk)
    mass: tuple | None = None       # (M U, M V, M A) of a linear bulk with the condensed solver (ImpactEquations)


class ImpactEquations:
    """The HHT step equations (module docstring) in the form of `fem.condensed`: G(U) = M (U - U_pred)/(beta dt^2)
    + c f_int(U) - alpha f_n, c = 1 + alpha, and the sphere's SphereEquation. `start(state)` sets up one step.

    A linear bulk with the condensed solver carries (M U, M V, M A) in its states (`ImpactState.mass`): they follow
    the HHT update as U, V, A do (linear in them), so the step's load M U_pred costs no product, and f_int(U) = K U
    of the step's solution U = A^-1 (b - c P^T f_C) is (b - M U/(beta dt^2))/c - P^T f_C (`internal_force_linear`):
    one sparse product (M U) per step instead of three, the same numbers to round-off. A
    `fem.protocols.StepEquations`."""
    start_from_bulk = True

    def __init__(self, problem: CoatedPlateProblem, M, hht: HHT, sphere_mass: float, dofs: np.ndarray):
        self.problem, self.hht, self.dofs = problem, hht, dofs
        self.linear = problem.linear
        # the blocked (2x2 per node) mass matrix stores its zero u_r-u_z couplings: dropped, the products halve
        self.M, self.Mcsr = M, to_scipy(M)
        self.Mcsr.eliminate_zeros()
        self.Kcsr = to_scipy(problem.assemble_tangent(np.zeros(problem.ndof))) if self.linear else None
        if self.Kcsr is not None:
            self.Kcsr.eliminate_zeros()
        self.MU_pred, self.load, self.sphere = None, None, None
        self.c = 1 + hht.alpha
        self.mass_b = 1.0 / (hht.beta * hht.dt**2)
        self.sphere_mass = sphere_mass
        self._cache = (None, None)

    def internal_force(self, U: np.ndarray) -> np.ndarray:
        if self.linear:
            f = self.Kcsr @ U
            f[self.problem.bc_dofs] = 0.0
            return f
        if self._cache[0] is not None and np.array_equal(self._cache[0], U):
            return self._cache[1]
        f = self.problem.internal_force(U)
        self._cache = (U.copy(), f)
        return f

    def force(self, fint: np.ndarray, contact) -> np.ndarray:
        """f_int + P^T f_c."""
        f = fint.copy()
        f[self.dofs] += contact.f
        return f

    def start(self, state: ImpactState) -> None:
        h = self.hht
        self.state = state
        self.U_pred = h.predict(state.U, state.V, state.A)
        self.MU_pred = h.predict(*state.mass) if state.mass is not None else None
        self.alpha_force = h.alpha * state.force
        self.sphere = SphereEquation(self.sphere_mass * self.mass_b, h.predict(state.s, state.sv, state.sa), self.c,
                                     h.alpha * state.contact.F)

    def remainder_guess(self, tangent) -> np.ndarray | None:
        """The nonlinear remainder of the frozen bulk model over the last step, c (f_int(U_n) - f_int(U_n-1)) -
        (A0 - M/(beta dt^2)) (U_n - U_n-1): a prediction of this step's (the motion changes little per step),
        so the first modified-Newton update starts near where a fresh tangent would (fem.condensed)."""
        if self.linear or self.state.previous is None:
            return None
        U0, f0 = self.state.previous
        dU = self.state.U - U0
        r = self.c * (self.state.fint - f0) - tangent.multiply(dU) + self.mass_b * (self.Mcsr @ dU)
        r[self.problem.bc_dofs] = 0.0
        return r

    def bulk_residual(self, U: np.ndarray) -> np.ndarray:
        g = self.mass_b * (self.Mcsr @ (U - self.U_pred)) + self.c * self.internal_force(U) - self.alpha_force
        g[self.problem.bc_dofs] = 0.0
        return g

    def bulk_load(self) -> np.ndarray:
        MU = self.MU_pred if self.MU_pred is not None else self.Mcsr @ self.U_pred
        b = self.mass_b * MU + self.alpha_force
        b[self.problem.bc_dofs] = 0.0
        self.load = b
        return b

    def internal_force_linear(self, MU: np.ndarray, fC: np.ndarray) -> np.ndarray:
        """K U of the linear step's solution U = A^-1 (b - c P^T fC) from M U: A U = M U/(beta dt^2) + c K U."""
        f = (self.load - self.mass_b * MU) / self.c
        f[self.dofs] -= fC
        f[self.problem.bc_dofs] = 0.0
        return f

    def tangent(self, U: np.ndarray, A=None):
        """M/(beta dt^2) + (1 + alpha) K(U) (Dirichlet rows: (1 + alpha) on the diagonal), into A if given."""
        from petsc4py import PETSc
        A = self.problem.assemble_tangent(U, A)
        A.scale(self.c)
        A.axpy(self.mass_b, self.M, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        return A


class NewtonImpactStep:
    """The reference step solver: full Newton on (U, s), the exact tangent (with the contact's) refactorised every
    iteration, the sphere eliminated by a Schur complement (two solves); an update with a non-finite residual
    (an inverted element) is halved, up to 12 times."""

    gives_contact_force = False     # StepSolution.contact_force is None

    def __init__(self, eqs: ImpactEquations, contact: NodalContactModel, max_newton: int):
        self.eqs, self.contact, self.max_newton = eqs, contact, max_newton
        self.dofs = eqs.dofs
        self.A, self.solver, self.time = None, None, 0.0

    def residual(self, U, s):
        eqs = self.eqs
        ev = self.contact.evaluate(U[self.dofs], s)
        Ru = eqs.bulk_residual(U)
        Ru[self.dofs] += eqs.c * ev.f
        return Ru, eqs.sphere.residual(s, ev.F), ev

    def factorise(self, U, ev):
        from petsc4py import PETSc
        t0 = time.perf_counter()
        self.A = self.eqs.tangent(U, self.A)
        K, C, c = ev.K.csr(), self.dofs, self.eqs.c
        for i in range(len(C)):
            cols = K.indices[K.indptr[i]:K.indptr[i + 1]]
            if len(cols):
                self.A.setValues([int(C[i])], C[cols], c * K.data[K.indptr[i]:K.indptr[i + 1]],
                                 addv=PETSc.InsertMode.ADD_VALUES)
        self.A.assemble()
        if self.solver is None:
            self.solver = DirectSolver(self.A, "lu")
        else:
            self.solver.refactor()
        self.time += time.perf_counter() - t0

    def solve(self, eqs, U, s, tol: Tolerance) -> StepSolution:
        U = U.copy()
        Ru, Rs, ev = self.residual(U, s)
        norm = math.hypot(np.linalg.norm(Ru), Rs)
        tol = tol.value(norm)
        history, tau, dU, dsph = [norm], 1.0, np.zeros_like(U), 0.0
        for its in range(self.max_newton + 1):
            if norm <= tol:
                return StepSolution(U, s, its, norm)
            if its == self.max_newton:
                break
            self.factorise(U, ev)
            Jus = np.zeros_like(U)
            Jus[self.dofs] = eqs.c * ev.fs
            Jss = eqs.sphere.mass + eqs.c * ev.Fs
            x1, x2 = self.solver.solve(-Ru), self.solver.solve(Jus)
            dsph = (-Rs - Jus @ x1) / (Jss - Jus @ x2)
            dU = x1 - x2 * dsph
            tau = 1.0
            for _ in range(12):
                Ru_t, Rs_t, ev_t = self.residual(U + tau * dU, s + tau * dsph)
                if np.all(np.isfinite(Ru_t)) and np.isfinite(Rs_t):
                    break
                tau *= 0.5
            else:
                raise ConvergenceError("Newton update gives a non-finite residual even when halved 12 times")
            U, s = U + tau * dU, s + tau * dsph
            Ru, Rs, ev = Ru_t, Rs_t, ev_t
            norm = math.hypot(np.linalg.norm(Ru), Rs)
            history.append(norm)
        raise ConvergenceError(f"Newton did not reach ||R|| <= {tol:.3e} N in {self.max_newton} iterations: residuals "
                               f"{', '.join(f'{x:.3e}' for x in history[:2] + history[-4:])} N (first, ..., last; "
                               f"last update |du| = {np.linalg.norm(tau * dU):.3e} m, |ds| = {abs(tau * dsph):.3e} m, "
                               f"step length {tau:g})", history[-1], self.max_newton)

    def info(self):
        return dict(factorisations=self.solver.factorisations if self.solver else 0)


class CondensedImpactStep:
    """The condensed step solver (fem.condensed) for the HHT equations."""
    gives_contact_force = True      # a linear bulk's StepSolution.contact_force is the f_C of its U

    def __init__(self, eqs: ImpactEquations, contact: NodalContactModel, settings: DynamicSettings):
        self.tangent = FrozenTangent(eqs.tangent, eqs.dofs, np.zeros(eqs.problem.ndof),
                                     back_substitution="all" if eqs.linear else "auto",
                                     factorisation="cholesky" if eqs.problem.symmetric_tangent else "lu")
        self.step = CondensedStep(self.tangent, contact, settings.max_newton, settings.tangent_refresh_rate,
                                  settings.step_solver)

    @property
    def time(self):
        return self.tangent.time

    def solve(self, eqs, U, s, tol: Tolerance) -> StepSolution:
        return self.step.solve(eqs, U, s, tol)

    def info(self):
        return dict(factorisations=self.tangent.solver.factorisations)


# --- the run -----------------------------------------------------------------------------------------------

HISTORY_KEYS = ("t", "sphere_displacement", "sphere_velocity", "contact_force", "contact_radius",
                "top_displacement_axis", "interface_displacement_axis", "midplane_displacement_axis",
                "energy_sphere", "energy_kinetic_solid", "energy_strain", "energy_penalty",
                "max_penetration", "newton_iterations", "newton_residual", "midplane_displacement_probes")


class Impact:
    """One case set up for an impact: the plate (axis, outer edge, optionally bottom fixed), the nodal contact of
    the fine zone, the HHT equations, a step solver, the probes and the recorded history."""
    #: carry (M U, M V, M A) for a linear bulk (ImpactEquations, `tracked_bulk_forces`, counted in `tracked_steps`);
    #: False: three sparse products per step (the plain path, the tests' reference)
    TRACK_MASS: ClassVar[bool] = True

    def __init__(self, case: CoatedPlateCase, settings: DynamicSettings, discretisation: ImpactDiscretisation):
        self.case, self.settings, self.discretisation = case, settings, discretisation
        self.v0 = case.require_velocity()
        self.mesh_settings, self.outer_radius = ms, outer = discretisation.mesh, discretisation.outer_radius
        self.scales = discretisation.theory
        self.contact_duration = discretisation.contact_duration
        self.dt = discretisation.time_step
        self.hht = HHT(settings.alpha, self.dt)
        supports = ("axis", "outer") + (("bottom",) if settings.fixed_bottom else ())
        self.problem = p = CoatedPlateProblem(case, ms, outer, ElasticModel.of(settings), supports=supports, mass=True)
        zone = p.top.within(ms.contact_radius)
        self.penalty = settings.penalty_factor * case.film_effective_modulus / ms.contact_size
        # friction acts tangentially (radially for the vertical gap of small strain too): the top nodes' u_r in C
        self.dofs = ContactDofs(zone.node_dofs, settings.finite_strain or settings.friction > 0, p.bc_dofs)
        self.contact = NodalContact(zone.r, zone.weight, case.sphere_radius, self.penalty, settings.gap,
                                    settings.finite_strain, self.dofs)
        if settings.friction > 0:
            self.contact = FrictionalNodalContact(self.contact, settings.friction,
                                                  settings.friction_elastic_slip * ms.contact_size)
        # the nodes that carry force (the axis node's weight int phi 2 pi r ds is 0): F > 0 iff one of them penetrates
        self.loaded = zone.weight > 1e-9 * zone.weight.max()
        z_int, z_mid = -case.film_thickness, -case.film_thickness - case.h2
        self.probe = p.probe([(0, 0), (0, z_int), (0, z_mid)] + [(rp, z_mid) for rp in settings.probe_radii])
        M = p.assemble_mass()
        self.equations = ImpactEquations(p, M, self.hht, case.sphere_mass, self.dofs.dofs)
        # Newton acceptance: ||R|| <= newton_tol * m_s V0/dt + newton_atol_factor * F_c(0.4 * 2h1)  [N]
        self.residual_reference = case.sphere_mass * self.v0 / self.dt
        self.tolerance = Tolerance(settings.newton_tol * self.residual_reference
                                   + settings.newton_atol_factor * float(conway_force(case, 0.4 * case.film_thickness)))
        self.stepper = (NewtonImpactStep(self.equations, self.contact, settings.max_newton)
                        if settings.step_solver == "newton" else CondensedImpactStep(self.equations, self.contact, settings))
        # a linear bulk solved by the condensed step: the states carry (M U, M V, M A) (ImpactEquations)
        self.track_mass = self.TRACK_MASS and self.problem.linear and self.stepper.gives_contact_force
        self.tracked_steps = 0
        self.history = {k: [] for k in HISTORY_KEYS}
        self._stress_work = (0.0, 0.0)   # (t, work [J]) of a model without a stored energy (strain_energy)

    def initial_state(self) -> ImpactState:
        n = self.problem.ndof
        U = np.zeros(n)
        ev = self.contact.evaluate(U[self.dofs.dofs], 0.0)
        fint = self.equations.internal_force(U)
        mass = (np.zeros(n), np.zeros(n), np.zeros(n)) if self.track_mass else None
        return ImpactState(0.0, U, np.zeros(n), np.zeros(n), 0.0, self.v0, 0.0, ev, fint, self.equations.force(fint, ev),
                           mass=mass)

    def advance(self, state: ImpactState, t: float) -> tuple[ImpactState, StepSolution]:
        """One HHT step from `state` to time t."""
        eqs, hht = self.equations, self.hht
        eqs.start(state)
        sol = self.stepper.solve(eqs, state.U, state.s, self.tolerance)
        V, A = hht.correct(sol.U, eqs.U_pred, state.V, state.A)
        sv, sa = hht.correct(sol.s, eqs.sphere.s_pred, state.sv, state.sa)
        ev = self.contact.evaluate(sol.U[self.dofs.dofs], sol.s)
        self.contact.commit(sol.U[self.dofs.dofs], sol.s)     # the friction history of the next time step (if any)
        previous = None if eqs.linear else (state.U, state.fint)
        mass, fint = self.bulk_forces(state, sol)
        return ImpactState(t, sol.U, V, A, sol.s, sv, sa, ev, fint, eqs.force(fint, ev), previous, mass), sol

    def bulk_forces(self, state: ImpactState, sol: StepSolution) -> tuple[tuple | None, np.ndarray]:
        """((M U, M V, M A) or None, f_int(U)) of the step's solution U: `tracked_bulk_forces` when the states carry
        the mass products (TRACK_MASS), else f_int(U) by `ImpactEquations.internal_force` (the plain path)."""
        if state.mass is not None and sol.contact_force is not None:
            return self.tracked_bulk_forces(state, sol)
        return None, self.equations.internal_force(sol.U)

    def tracked_bulk_forces(self, state: ImpactState, sol: StepSolution) -> tuple[tuple, np.ndarray]:
        """A linear bulk (ImpactEquations): M U by one product, M V and M A by the HHT update, f_int(U) from the
        step's load and f_C (`ImpactEquations.internal_force_linear`)."""
        eqs = self.equations
        MU = eqs.Mcsr @ sol.U
        mass = (MU, *self.hht.correct(MU, eqs.MU_pred, state.mass[1], state.mass[2]))
        self.tracked_steps += 1
        return mass, eqs.internal_force_linear(MU, sol.contact_force)

    def strain_energy(self, st: ImpactState) -> float:
        """Pi_el(U) [J]: U.K U/2 for a linear solid (K U = f_int, known), else assembled. A model without a stored
        energy ("abaqus-nlgeom"): the stress work int_0^t f_int . dU (Abaqus's ALLIE), by the trapezoidal
        rule over the steps, accumulated as the states are recorded in time order (path dependent, not a state
        function: the energy balance it enters is the work balance)."""
        if self.problem.linear:
            return 0.5 * float(st.U @ st.fint)
        if not self.problem.hyperelastic:
            t, work = self._stress_work
            if st.t > t and st.previous is not None:
                U0, f0 = st.previous
                work += 0.5 * float((st.fint + f0) @ (st.U - U0))
                self._stress_work = (st.t, work)
            return work
        return self.problem.strain_energy(st.U)

    def record(self, st: ImpactState, its: int, res: float) -> None:
        h, vals = self.history, self.probe(st.U)
        for key, value in (("t", st.t), ("sphere_displacement", st.s), ("sphere_velocity", st.sv),
                           ("contact_force", st.contact.F), ("contact_radius", self.contact.radius_of(st.contact.p)),
                           ("top_displacement_axis", vals[0, 1]), ("interface_displacement_axis", vals[1, 1]),
                           ("midplane_displacement_axis", vals[2, 1]), ("midplane_displacement_probes", vals[3:, 1].copy()),
                           ("energy_sphere", 0.5 * self.case.sphere_mass * st.sv**2),
                           ("energy_kinetic_solid", 0.5 * float(st.V @ (st.mass[1] if st.mass is not None
                                                                        else self.equations.Mcsr @ st.V))),
                           ("energy_strain", self.strain_energy(st)), ("energy_penalty", st.contact.energy),
                           ("max_penetration", float(np.max(st.contact.p[self.loaded]))),
                           ("newton_iterations", its), ("newton_residual", res)):
            h[key].append(value)

    def run_record(self, complete: bool, t_start: float) -> ImpactRun:
        """The run (fem.results.ImpactRun) of the steps recorded so far: its scalars if `complete`, else a diverged
        run's partial history (no scalars); `t_start`: when the run began (perf_counter) for its total time."""
        h = {k: np.array(v) for k, v in self.history.items()}
        sc, ms = self.scales, self.mesh_settings
        info = dict(mesh=self.problem.info(), outer_radius=self.outer_radius, dt=self.dt, beta=self.hht.beta,
                    gamma_newmark=self.hht.gamma, penalty_stiffness=self.penalty, theory=sc,
                    solver=self.settings.step_solver, newton_residual_reference=self.residual_reference,
                    newton_residual_tolerance=self.tolerance.absolute, contact_radius_predicted=sc["a_m"],
                    contact_cells=sc["a_m"] / ms.contact_size,
                    timings=dict(mesh=self.problem.mesh_time, factor=self.stepper.time,
                                 total=time.perf_counter() - t_start),
                    dofs=self.problem.ndof, contact_dofs=len(self.dofs), **self.stepper.info())
        return ImpactRun(self.case, self.settings.as_dict(), self.discretisation.as_dict(), h,
                         RunScalars.of(impact_scalars(h, self.case)) if complete else None, info, complete)


def solve_impact(case: CoatedPlateCase, settings: DynamicSettings, discretisation: ImpactDiscretisation,
                 progress=None, on_partial=None, fields_dir=None) -> ImpactRun:
    """Run one impact on the mesh and time grid `discretisation` (meshing.sizing.impact_discretisation of the case
    and settings). On a diverged step the partial history is passed to `on_partial(run)` (marked
    incomplete) before ConvergenceError is raised. fields_dir: write the fields at ~20 instants of the contact
    there (`fem.fields`; None: none, no cost)."""
    t_start = time.perf_counter()
    imp = Impact(case, settings, discretisation)
    tt, zone = imp.contact_duration, imp.mesh_settings.contact_radius
    state = imp.initial_state()
    imp.record(state, 0, 0.0)
    fields = None
    if fields_dir is not None:
        from .fields import ImpactFields
        fields = ImpactFields(fields_dir, imp, state)
    step, t_sep, in_contact, f_peak = 0, None, False, 0.0

    def fail(message, exc=None):
        run = imp.run_record(False, t_start)
        if fields:
            fields.close()
        if on_partial:
            on_partial(run)
        raise ConvergenceError(message) from exc

    while True:
        step += 1
        try:
            state, sol = imp.advance(state, step * imp.dt)
        except ConvergenceError as exc:
            fail(f"impact step {step} (t = {step * imp.dt:.4e} s) diverged for case {case}: {exc}", exc)
        if state.contact.p[-1] > 0:
            raise ValueError(f"the contact reached the edge of the fine zone ({zone:.3g} m) at t = {state.t:.3e} s; "
                             "increase contact_zone_factor or contact_zone_radius")
        imp.record(state, sol.iterations, sol.residual)
        F = state.contact.F
        if progress and step % 50 == 0:
            progress(state.t, F)
        # separation as in `impact_scalars`: the force is gone (round-off aside) and depth_plate = s - U <= 0
        f_peak = max(f_peak, F)
        if F > FORCE_ROUNDOFF_RTOL * f_peak:
            in_contact = True
        elif in_contact and t_sep is None and state.sv < 0 and state.s + imp.history["midplane_displacement_axis"][-1] <= 0:
            t_sep = state.t
        if fields:
            fields.observe(step, state, t_sep)
        if t_sep is not None and state.t >= t_sep + settings.tail_factor * tt:
            break
        if t_sep is None and state.t > settings.max_time_factor * tt:
            fail(f"no separation before t = {settings.max_time_factor * tt:.3e} s ({settings.max_time_factor} x theory "
                 f"t_t) for case {case}")
    if fields:
        fields.close(state)
    return imp.run_record(True, t_start)

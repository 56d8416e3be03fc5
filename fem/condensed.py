"""Newton with the contact condensed onto the contact DOFs: the step solver of both solvers.

A static load step and an HHT time step (`fem.static`, `fem.dynamic`) both solve, in force units,
    R_u(U, s) = G(U) + c P^T f(P U, s) = 0
    R_s(U, s) = m_b (s - s_pred) + c F(P U, s) - alpha F_n = 0        (impact only)
with G the bulk part (the elastic force, plus inertia and the HHT terms for the impact), f and F
the contact forces on the contact DOFs C and on the sphere (`fem.contact`, P the restriction to
C), c = 1 (static) or 1 + alpha (HHT), s the sphere depth (prescribed in the static problem).

The bulk is linearised with a frozen tangent A0 ~ dG/dU (`FrozenTangent`, factorised once and
refreshed only when the iteration slows down); the contact is solved exactly. For the bulk model
G(U_k) + A0 (U - U_k) the equations reduce to the contact DOFs (a Schur complement),
    u_C = y_C - c S f(u_C, s),   y = U_k - A0^-1 G(U_k),   S = (A0^-1)_CC,
a small dense semismooth Newton problem (`solve_contact`), and then U = y - c A0^-1 P^T f(u_C, s).
- Linear bulk (small strain; the "schur" solvers of fem.static and fem.dynamic): A0 is the exact tangent and
  G(U) = A0 U - b, so one update solves the step and its residual is known by formula: the field
  returned has contact DOFs u_C' = u_C - g, g = u_C - y_C + c S f(u_C), hence
  R_u = c P^T (f(u_C') - f(u_C)) and R_s = m_b (s - s_pred) + c F(u_C') - alpha F_n.
- Nonlinear bulk (finite strain; "condensed"): modified Newton in the bulk, exact Newton in the
  contact; R is assembled at every outer iterate and the update repeated until ||R|| <= tol. When
  ||R_k+1|| > refresh_rate ||R_k||, A0 is refactorised at the current state (an increase of the
  residual rejects the update first). The contact's active set, which makes a full Newton chatter,
  never costs a factorisation. Time steps (`equations.remainder_guess`) add to the first update the
  bulk model's remainder over the previous step, c (f_int(U_n) - f_int(U_n-1)) - (A0 - M/(beta dt^2))
  (U_n - U_n-1): the stale part of A0 times a step changes little from one step to the next, so the
  first update lands about where a fresh tangent would (measured: residual 20x lower).
- Nonsymmetric bulk tangent ("abaqus-nlgeom", LU-factorised): S is not symmetric and the contact problem has no
  energy; `skew_continuation` solves it from the solution with S's symmetric part, which has one. That needs S's
  symmetric part positive definite: a refresh to a tangent without (a negative-stiffness mode of the compressed
  film that only the contact holds) is refused and the previous A0 kept (`FrozenTangent.refresh`).
A step that does not reach ||R|| <= tol in max_newton (outer or contact) iterations raises
ConvergenceError with the residual history.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np
import scipy.linalg

from .contact import ContactEval
from .errors import ConvergenceError
from .linalg import DirectSolver
from .protocols import ContactModel, StepEquations, Tolerance

#: The contact solve inside the outer iteration of a nonlinear bulk stops at this share of the step's tolerance.
CONTACT_TOL_SHARE = 0.5
#: Sufficient decrease of the contact solve's line search.
ARMIJO = 1e-4
#: |Phi change| / |Phi| below which the energy line search of `solve_contact` is at Phi's round-off.
PHI_ROUNDOFF = 1e-9
#: Iterates whose largest residual merit the non-monotone line search of `solve_contact` compares with.
NONMONOTONE_MEMORY = 2
#: The monotone retry of a frictional contact solve gets this many times the iterations (`solve_contact`).
FRICTION_RETRY_FACTOR = 3
#: Price of one column Z_j = A0^-1 e_j (of a multi-right-hand-side solve) in back-substitution solves, in
#: `FrozenTangent`'s counted ski rental (no clock decides). Measured on 1 core, the neo-Hookean impact (lambda = 0.6,
#: 20 um, t_t/200; 1100 back-substitutions): a column of a batch of 26-52 costs 0.24-0.35 solve, but buying earlier
#: pays: CPU time in the back-substitutions 0.95-1.09 s at 0.05, 1.10-1.21 s at 0.15, 1.41 s at 0.3, 1.85-1.90 s
#: at 0.6; at 0.05 the neo-Hookean indentation (18, 9) at 10 um buys a column it then uses once (0.30 s against
#: 0.17-0.23 s with solves only). 0.15: near the fewest back-substitution seconds on the impact, solves only in the
#: static load steps.
COLUMN_COST_IN_SOLVES = 0.15


@dataclass(frozen=True)
class SphereEquation:
    """The sphere's HHT step equation m_b (s - s_pred) + c F - alpha F_n = 0 [N]."""
    mass: float          # m_b = m_s / (beta dt^2) [kg/s^2]
    s_pred: float        # [m]
    c: float             # 1 + alpha
    alpha_force: float   # alpha F_n [N]

    def residual(self, s: float, F: float) -> float:
        return self.mass * (s - self.s_pred) + self.c * F - self.alpha_force


@dataclass(frozen=True)
class ContactSolution:
    w: np.ndarray        # contact DOFs u_C
    s: float             # sphere depth
    contact: ContactEval
    iterations: int      # Newton updates
    residual: float      # ||R|| of the back-substituted state (formula) [N]


@dataclass(frozen=True)
class ContactProblem:
    """The condensed contact equations of one update (module docstring): g = w - yC + c S f(w, s) = 0 on the contact
    DOFs, with yC the bulk model's contact DOFs, S = (A0^-1)_CC, f the contact's forces and c = 1 or 1 + alpha, and
    the sphere's equation when `sphere` is given (an impact step)."""
    yC: np.ndarray
    S: np.ndarray
    contact: ContactModel
    c: float
    sphere: SphereEquation | None = None


@dataclass(frozen=True)
class ContactNewtonOptions:
    """The limits of a contact solve: accepted at ||R|| <= tol [N] within max_newton Newton updates; `label` names
    the step solver in a ConvergenceError."""
    tol: float
    max_newton: int
    label: str = "schur"


def solve_contact(problem: ContactProblem, w, s: float, options: ContactNewtonOptions, S_inverse=None,
                  residual_merit: bool = False, symmetric_part=None) -> ContactSolution:
    """`contact_newton` below; for friction (a nonsymmetric contact) its non-monotone line search first and, if that
    does not converge (the stick/slip kinks can make it cycle), the monotone one with FRICTION_RETRY_FACTOR times the
    iterations, from the same start.

    symmetric_part = (S_sym, S_sym^-1), S_sym = (S + S^T)/2, for a nonsymmetric S and a frictionless contact (the
    LU-factorised bulk of "abaqus-nlgeom", `FrozenTangent.symmetric_part`): `skew_continuation`."""
    if problem.contact.symmetric:
        if symmetric_part is not None:
            return skew_continuation(problem, w, s, options, symmetric_part)
        return contact_newton(problem, w, s, options, S_inverse, residual_merit, memory=1)
    try:
        return contact_newton(problem, w, s, options, S_inverse, residual_merit, memory=NONMONOTONE_MEMORY)
    except ConvergenceError:
        retry = replace(options, max_newton=FRICTION_RETRY_FACTOR * options.max_newton)
        return contact_newton(problem, w, s, retry, S_inverse, residual_merit, memory=1)


def skew_continuation(problem: ContactProblem, w, s: float, options: ContactNewtonOptions,
                      symmetric_part) -> ContactSolution:
    """The contact equations of a nonsymmetric compliance S (no Phi) in two Newton solves, each <= max_newton updates:
    1. those of its symmetric part S_sym, w = yC - c S_sym f(w, s): with a frictionless contact they are the
       stationarity conditions of Phi with S_sym, so the energy line search of `contact_newton` finds the active set
       as it does for a hyperelastic bulk;
    2. those of S itself from there, with the search on the residual norm (residual_merit).
    Why not stage 2 alone: the residual norm is no merit to find the active set with. An update that brings a node
    into contact adds c S k p to g (k the penalty stiffness, p the node's penetration; k S is of the order of
    penalty_factor, the penalty over the bulk's stiffness at the contact), so the update that activates the
    solution's nodes raises |g| many-fold (measured: 1.5e5 at the first contact of the lambda = 0.6 impact at
    h = 10 um) and the Armijo test on |g| accepts only updates that add about one node each: 40 iterations did
    not reach the tolerance there, where the energy search takes 4. S - S_sym is the skew part of (A0^-1)_CC, zero
    at the undeformed state and a few per cent of S at film strains of 40 % (measured: 6 %), so stage 1 leaves
    stage 2 a small perturbation with (nearly) the active set of the solution, which Newton on the residual norm
    converges in a few updates (measured: 2 to 3). The solution and its acceptance test are those of S (stage 2);
    stage 1 only gives the start. If stage 1 does not converge, stage 2 starts from w, s as given."""
    S_sym, S_sym_inverse = symmetric_part
    first = 0
    try:
        pre = contact_newton(replace(problem, S=S_sym), w, s, options, S_sym_inverse, memory=1)
        w, s, first = pre.w, pre.s, pre.iterations
    except ConvergenceError:
        pass
    sol = contact_newton(problem, w, s, options, None, residual_merit=True, memory=1)
    return ContactSolution(sol.w, sol.s, sol.contact, first + sol.iterations, sol.residual)


def contact_newton(problem: ContactProblem, w, s: float, options: ContactNewtonOptions, S_inverse=None,
                   residual_merit: bool = False, memory: int = 1) -> ContactSolution:
    """Semismooth Newton on g = w - yC + c S f(w, s) = 0 (and the sphere equation, if given).

    These are the stationarity conditions of the energy of the bulk model plus the contact,
        Phi(w, s) = 1/2 (w - yC)^T S^-1 (w - yC) + c Pi_c(w, s) [+ m_b (s - s_pred)^2/2 - alpha F_n s],
    whose Hessian times diag(S, 1) is the Newton matrix. An update that does not decrease Phi
    (Armijo) is halved, which stops the cycling of the active set that a plain semismooth Newton can
    fall into; where the curvature of the penetration makes the Newton direction an ascent, the
    contact's convex part (Gauss-Newton) or the preconditioned gradient is used (S_inverse: S^-1;
    without it, full Newton steps). residual_merit (a nonsymmetric S or contact tangent, "abaqus-nlgeom" (from the
    start `skew_continuation` gives) or friction: no Phi exists): the update is halved instead until |(g, q/m_b)|^2
    decreases (Armijo; the semismooth Newton direction descends on it). Accepted when the residual of the
    back-substituted state (module docstring) is <= tol [N]."""
    yC, S, contact, c, sphere = problem.yC, problem.S, problem.contact, problem.c, problem.sphere
    tol, max_newton = options.tol, options.max_newton
    w = np.array(w, dtype=float)
    n = len(w)
    history, delta = [], np.zeros(n + 1)
    if residual_merit:
        S_inverse = None          # no Phi: no energy merit, no descent test on it
    ev = contact.evaluate(w, s)
    phi = merit(w, s, ev, yC, c, sphere, S_inverse)
    merits = []
    for its in range(max_newton + 1):
        g, norm = acceptance_residual(w, s, ev, yC, S, contact, c, sphere)
        q = sphere.residual(s, ev.F) if sphere is not None else 0.0
        history.append(norm)
        if norm <= tol:
            return ContactSolution(w, s, ev, its, norm)
        if its == max_newton:
            break
        delta, slope = descent_direction(problem, ev, g, q, S_inverse)
        if residual_merit:
            merits.append(residual_norm2(g, q, sphere))
            w, s, ev = residual_line_search(problem, w, s, delta, max(merits[-memory:]))
            phi = 0.0
        else:
            w, s, ev, phi = energy_line_search(problem, w, s, delta, phi, slope, norm, S_inverse)
    raise ConvergenceError(f"contact Newton ({options.label}) did not reach ||R|| <= {tol:.3e} N in {max_newton} "
                           f"iterations: residuals {', '.join(f'{x:.3e}' for x in history[-6:])} N (last update "
                           f"|du_C| = {np.linalg.norm(delta[:n]):.3e} m, |ds| = {abs(delta[n]):.3e} m)", history[-1],
                           max_newton)


def descent_direction(problem: ContactProblem, ev, g, q, S_inverse) -> tuple[np.ndarray, float]:
    """The update (du_C, ds) of `contact_newton` at the state whose contact evaluation is ev and residuals (g, q), and
    its slope grad Phi . delta: the semismooth Newton direction; where that is no descent (slope >= 0), the Newton
    direction of the contact's convex part (Gauss-Newton), else the preconditioned gradient -(g, q/m_b)."""
    S, c, sphere = problem.S, problem.c, problem.sphere
    delta = newton_direction(ev, S, c, g, q, sphere)
    slope = descent_slope(S_inverse, g, q, delta)
    convex = problem.contact.convexified(ev) if slope >= 0 else None
    if convex is not None:
        # far from the solution the curvature terms of the penetration can make the tangent indefinite:
        # Gauss-Newton (the contact's convex part, <p> dp dp^T) gives a descent direction
        delta = newton_direction(convex, S, c, g, q, sphere)
        slope = descent_slope(S_inverse, g, q, delta)
    if slope >= 0:    # the preconditioned gradient -(g, q/m_b) always descends
        delta = -np.r_[g, q / sphere.mass if sphere is not None else 0.0]
        slope = descent_slope(S_inverse, g, q, delta)
    return delta, slope


def halving_trials(problem: ContactProblem, w, s: float, delta):
    """The trial states of a halving line search along delta = (du_C, ds): (tau, w + tau du_C, s + tau ds, the
    contact's evaluation there) for tau = 1, 1/2, 1/4, ... (s stays without a sphere equation)."""
    n = len(w)
    tau = 1.0
    while True:
        w_t, s_t = w + tau * delta[:n], (s + tau * delta[n] if problem.sphere is not None else s)
        yield tau, w_t, s_t, problem.contact.evaluate(w_t, s_t)
        tau *= 0.5


def residual_line_search(problem: ContactProblem, w, s: float, delta, reference: float):
    """(w, s, contact evaluation) at w + tau delta, tau = 1, 1/2, ...: the first whose residual merit |(g, q/m_b)|^2
    passes the Armijo test against `reference`, the largest merit of the last `memory` iterates of `contact_newton`
    (or tau < 1e-8)."""
    yC, S, c, sphere = problem.yC, problem.S, problem.c, problem.sphere
    for tau, w_t, s_t, ev_t in halving_trials(problem, w, s, delta):
        q_t = sphere.residual(s_t, ev_t.F) if sphere is not None else 0.0
        m_t = residual_norm2(w_t - yC + c * (S @ ev_t.f), q_t, sphere)
        # memory > 1 (friction): non-monotone Armijo (Grippo, Lampariello and Lucidi 1986), against the
        # largest merit of the last `memory` iterates, since the kinks of the stick/slip switch make the
        # residual of a converging semismooth Newton rise now and then (a monotone search can stall there);
        # memory = 1: monotone, against the current iterate's merit
        if m_t <= (1 - 2 * ARMIJO * tau) * reference or tau < 1e-8:
            return w_t, s_t, ev_t


def energy_line_search(problem: ContactProblem, w, s: float, delta, phi: float, slope: float, norm: float, S_inverse):
    """(w, s, contact evaluation, Phi) at w + tau delta, tau = 1, 1/2, ...: the first that decreases Phi enough
    (Armijo, from Phi = phi with the slope grad Phi . delta), or tau < 1e-8; without S_inverse (no Phi) the full step.
    A full step at Phi's round-off is taken when it halves the acceptance residual `norm`."""
    yC, S, contact, c, sphere = problem.yC, problem.S, problem.contact, problem.c, problem.sphere
    for tau, w_t, s_t, ev_t in halving_trials(problem, w, s, delta):
        phi_t = merit(w_t, s_t, ev_t, yC, c, sphere, S_inverse)
        if S_inverse is None or phi_t - phi <= ARMIJO * tau * slope + 1e-13 * abs(phi) or tau < 1e-8:
            return w_t, s_t, ev_t, phi_t
        if (tau == 1.0 and abs(phi_t - phi) <= PHI_ROUNDOFF * abs(phi)
                and acceptance_residual(w_t, s_t, ev_t, yC, S, contact, c, sphere)[1] <= 0.5 * norm):
            # near the solution Phi's decrease is below its round-off and the test above rejects a converging
            # Newton step (the halved updates then stall, e.g. at the first contact of the lambda = 0.3
            # neo-Hookean impact): the full step is taken when it halves the acceptance residual itself
            return w_t, s_t, ev_t, phi_t


def acceptance_residual(w, s, ev, yC, S, contact, c, sphere) -> tuple[np.ndarray, float]:
    """(g, ||R||) at (w, s) with the contact's evaluation ev there: g = w - yC + c S f(w) and the residual of the
    back-substituted state [N] that `contact_newton` accepts on (its force part c |f(w - g) - f(w)|, and the
    sphere's equation at the force of w - g)."""
    g = w - yC + c * (S @ ev.f)
    back = contact.evaluate(w - g, s, tangent=False)
    norm = c * np.linalg.norm(back.f - ev.f)
    return g, (math.hypot(norm, sphere.residual(s, back.F)) if sphere is not None else norm)


def newton_direction(ev, S, c, g, q, sphere) -> np.ndarray:
    """-J^-1 (g, q), J = [[I + c S K, c S f_s], [c f_s^T, m_b + c F_s]] (the sphere row/column only with a sphere).

    A nodal contact tangent K (and f_s) is zero outside the DOFs of the penetrating nodes a: there the system
    reduces to a's rows, [[I + c S_aa K_aa, c S_aa f_s,a], [c f_s,a^T, m_b + c F_s]] (x_a, ds) = -(g_a, q), and the
    other rows follow, x_i = -g_i - c S_ia (K_aa x_a + f_s,a ds): the same direction, a smaller dense solve."""
    n = len(g)
    reduced = reduced_direction(ev, S, c, g, q, sphere)
    if reduced is not None:
        return reduced
    SK = c * ev.K.right(S)
    SK[np.diag_indices(n)] += 1.0
    if sphere is None:
        return np.r_[np.linalg.solve(SK, -g), 0.0]
    J = np.empty((n + 1, n + 1))
    J[:n, :n] = SK
    J[:n, n] = c * (S @ ev.fs)
    J[n, :n] = c * ev.fs
    J[n, n] = sphere.mass + c * ev.Fs
    return np.linalg.solve(J, -np.r_[g, q])


def reduced_direction(ev, S, c, g, q, sphere) -> np.ndarray | None:
    """`newton_direction` on the DOFs of the penetrating nodes (its docstring); None when it does not apply (a
    tangent without nodal blocks, or no DOF to drop)."""
    n = len(g)
    fs = ev.fs if sphere is not None else None
    blocks = ev.K.active_blocks(fs)
    if blocks is None or len(blocks[0]) == n:
        return None
    a, diag, off, partner = blocks
    k = len(a)
    Sa = S[:, a]
    Saa = Sa[a]
    J = np.empty((k + 1, k + 1))
    J[:k, :k] = c * (Saa * diag + Saa[:, partner] * off)
    J[np.arange(k), np.arange(k)] += 1.0
    if sphere is None:
        xa, ds = (np.linalg.solve(J[:k, :k], -g[a]) if k else np.zeros(0)), 0.0
    else:
        J[:k, k] = c * (Saa @ fs[a])
        J[k, :k] = c * fs[a]
        J[k, k] = sphere.mass + c * ev.Fs
        sol = np.linalg.solve(J, -np.r_[g[a], q])
        xa, ds = sol[:k], sol[k]
    load = diag * xa + off[partner] * xa[partner] if k else np.zeros(0)     # (K x)_a
    if fs is not None and k:
        load = load + fs[a] * ds
    x = -g - c * (Sa @ load) if k else -g.copy()
    x[a] = xa
    return np.r_[x, ds]


def residual_norm2(g, q, sphere) -> float:
    """|g|^2 + (q/m_b)^2 [m^2], the merit of `solve_contact` with residual_merit (q/m_b: the sphere's residual as a
    displacement)."""
    return float(g @ g) + ((q / sphere.mass) ** 2 if sphere is not None else 0.0)


def descent_slope(S_inverse, g, q, delta) -> float:
    """grad Phi . delta (grad Phi = (S^-1 g, q)); -1 (descent assumed) without S_inverse."""
    if S_inverse is None:
        return -1.0
    out = float((S_inverse @ g) @ delta[:len(g)]) + q * delta[-1]
    return out if np.isfinite(out) else 1.0


def merit(w, s, ev, yC, c, sphere, S_inverse) -> float:
    """Phi of `solve_contact` [J] (0 without S_inverse)."""
    if S_inverse is None:
        return 0.0
    d = w - yC
    phi = 0.5 * float(d @ (S_inverse @ d)) + c * ev.energy
    if sphere is not None:
        phi += 0.5 * sphere.mass * (s - sphere.s_pred) ** 2 - sphere.alpha_force * s
    return phi


class FrozenTangent:
    """A0 ~ dG/dU at a reference state, factorised, with S = (A0^-1)_CC; `refresh(U)` refactorises at U.

    factorisation: "cholesky" (LDL^T, a symmetric tangent: hyperelastic models) or "lu" (a nonsymmetric one,
    "abaqus-nlgeom": then S has no energy merit, S_inverse is None, and `solve_contact` starts from the solution with
    S's symmetric part, `symmetric_part` = (S_sym, S_sym^-1), then searches on the residual norm: `skew_continuation`;
    symmetric_part is None for "cholesky", or when S_sym is not positive definite).

    assemble(U, A) fills the PETSc matrix A (or creates it when A is None) with the bulk tangent at U.
    Back-substitution A0^-1 P^T f_C (`back`), from the columns Z_j = A0^-1 e_j of the contact DOFs that carry
    force (f_j != 0), or by a solve:
    - "solve": always a solve;
    - "all": all columns at once (a linear bulk, never refreshed: every update is a product);
    - "auto": columns bought as in ski rental, by counts: solves until their number since the last refresh
      reaches COLUMN_COST_IN_SOLVES times the number of missing columns of the loaded DOFs, then the columns (kept
      until the next refresh). Few updates per factorisation (static load steps) stay with solves, many (time
      steps) move to products; with a column's cost in solves as priced, never more than twice the better of the
      two (the break-even rule of ski rental: Karlin, Manasse, Rudolph, Sleator, Algorithmica 3 (1988) 79-119).
      The choice reads no clock: the same run takes the same path on any machine (the two paths differ at
      round-off).
    The columns are the fast path (`back_by_columns`), the solve the plain one (`back_by_solve`); COLUMNS = False
    makes every FrozenTangent "solve" (S then from `DirectSolver.compliance`, also for "all"). `back_products` and
    `back_solves` count the back-substitutions of each kind, `rent` the solves since the last refresh; `time` is the
    measured time of the factorisations and columns [s] (reported, never decides)."""

    BACK_SUBSTITUTIONS = ("solve", "auto", "all")
    #: Back-substitute from the columns Z as `back_substitution` says; False: always by a solve (the plain path).
    COLUMNS: ClassVar[bool] = True

    def __init__(self, assemble, dofs: np.ndarray, U: np.ndarray, factorisation: str = "cholesky",
                 back_substitution: str = "auto"):
        if back_substitution not in self.BACK_SUBSTITUTIONS:
            raise ValueError(f"back_substitution must be one of {self.BACK_SUBSTITUTIONS}, got {back_substitution!r}")
        if not self.COLUMNS:
            back_substitution = "solve"
        t0 = time.perf_counter()
        self.assemble, self.dofs, self.back_substitution = assemble, dofs, back_substitution
        self.factorisation = factorisation
        self.unit_solutions = back_substitution == "all"
        self.A = assemble(U, None)
        self.solver = DirectSolver(self.A, factorisation)
        self.Z = np.zeros((self.A.getSize()[0], len(dofs) if back_substitution != "solve" else 0), order="F")
        self._x, self._y = self.A.createVecs()
        self._compliance()
        self.reference = np.array(U, dtype=float)    # the state A0 is the tangent at
        self.refreshes, self.refused = 0, 0
        self.back_products, self.back_solves = 0, 0
        self.time = time.perf_counter() - t0

    def _compliance(self):
        self.have = np.zeros(len(self.dofs), dtype=bool)
        self.rent = 0               # back-substitution solves since the last refresh
        if self.unit_solutions:
            self._columns(np.arange(len(self.dofs)))
            self.S = self.Z[self.dofs, :].copy()
        else:
            self.S = self.solver.compliance(self.dofs)
        S_sym = 0.5 * (self.S + self.S.T)
        try:   # S_sym^-1 for the contact solve's merit function (None: S_sym not positive definite, no line search)
            S_sym_inverse = scipy.linalg.cho_solve(scipy.linalg.cho_factor(S_sym), np.eye(len(self.dofs)))
        except np.linalg.LinAlgError:
            S_sym_inverse = None
        if self.factorisation == "lu":
            # a nonsymmetric bulk tangent ("abaqus-nlgeom"): the condensed contact equations are not the
            # stationarity conditions of an energy: no Phi of S; solve_contact starts from the solution of S's
            # symmetric part, which has one (`skew_continuation`), and ends on the residual norm
            self.S_inverse = None
            self.symmetric_part = (S_sym, S_sym_inverse) if S_sym_inverse is not None else None
            return
        self.S_inverse, self.symmetric_part = S_sym_inverse, None

    def _columns(self, idx):
        self.Z[:, idx] = self.solver.solve_unit(self.dofs[idx])
        self.have[idx] = True

    def refresh(self, U: np.ndarray) -> bool:
        """Refactorise A0 at U; True if A0 is now the tangent at U.

        A nonsymmetric tangent ("lu") whose S = (A0^-1)_CC has no positive definite symmetric part, while that of the
        current A0 had one, is refused (False; A0 is refactorised back at its reference state, the `refused` count).
        Such a tangent has a mode of negative stiffness on the contact DOFs (measured: S has a real eigenvalue
        -6 times its largest positive one, in the film of the lambda = 1.3 impact at 45 % strain): the bulk alone
        is unstable there, only the contact holds it. The condensed contact problem w = yC - c S f(w) has no
        energy to find its active set with (`skew_continuation` needs S_sym positive definite), and its Newton
        matrix I + c S K can be singular: the residual-norm search stalls (measured: updates of 4 mm against a
        depth of 50 um). The full Newton, whose tangent has the contact's stiffness, converges there. With the
        previous A0 the condensed problem stays well posed and the modified Newton converges at that tangent's
        rate (`CondensedStep.solve` tries no other refresh in that step) to the same step equations."""
        t0 = time.perf_counter()
        stable = self.symmetric_part is not None
        self.assemble(U, self.A)
        self.solver.refactor()
        self._compliance()
        accepted = self.factorisation != "lu" or self.symmetric_part is not None or not stable
        if accepted:
            self.reference = np.array(U, dtype=float)
            self.refreshes += 1
        else:
            self.assemble(self.reference, self.A)
            self.solver.refactor()
            self._compliance()
            self.refused += 1
        self.time += time.perf_counter() - t0
        return accepted

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """A0^-1 rhs."""
        return self.solver.solve(rhs)

    def back(self, fC: np.ndarray) -> np.ndarray:
        """A0^-1 P^T fC: `back_by_columns` when the columns of the loaded DOFs are there or worth buying (the class
        docstring), else `back_by_solve`."""
        loaded = np.nonzero(fC)[0]
        if len(loaded) == 0:
            return np.zeros(self.Z.shape[0])
        if self.back_substitution != "solve" and self._columns_pay(loaded):
            return self.back_by_columns(fC, loaded)
        return self.back_by_solve(fC)

    def _columns_pay(self, loaded: np.ndarray) -> bool:
        """The counted ski-rental test: no column of the loaded DOFs is missing, or the missing ones' cost,
        COLUMN_COST_IN_SOLVES solves each, is at most the solves since the last refresh (`rent`)."""
        missing = np.count_nonzero(~self.have[loaded])
        return missing == 0 or (self.back_substitution == "auto" and self.rent >= COLUMN_COST_IN_SOLVES * missing)

    def back_by_solve(self, fC: np.ndarray) -> np.ndarray:
        """A0^-1 P^T fC by one solve (the plain path); it adds one to `rent`."""
        rhs = np.zeros(self.A.getSize()[0])
        rhs[self.dofs] = fC
        out = self.solver.solve(rhs)
        self.rent += 1
        self.back_solves += 1
        return out

    def back_by_columns(self, fC: np.ndarray, loaded: np.ndarray) -> np.ndarray:
        """A0^-1 P^T fC = sum_j Z_j f_j over the loaded DOFs j (their missing columns solved first)."""
        missing = loaded[~self.have[loaded]]
        if len(missing):
            t0 = time.perf_counter()
            self._columns(missing)
            self.time += time.perf_counter() - t0
        k = loaded[-1] + 1        # the loaded DOFs are near the axis: a leading block of columns
        self.back_products += 1
        return self.Z[:, :k] @ np.where(self.have[:k], fC[:k], 0.0)

    def multiply(self, x: np.ndarray) -> np.ndarray:
        """A0 x."""
        self._x.array[:] = x
        self.A.mult(self._x, self._y)
        return self._y.array.copy()


@dataclass(frozen=True)
class StepSolution:
    U: np.ndarray
    s: float
    iterations: int      # Newton updates (contact updates for a linear bulk, outer updates otherwise)
    residual: float      # ||R|| of the returned state [N]
    contact_force: np.ndarray | None = None   # linear bulk: the f_C of U = A0^-1 (b - c P^T f_C) (fem.dynamic)


class CondensedStep:
    """One step of the condensed Newton (module docstring) for given step equations (`fem.protocols.StepEquations`)
    and contact (`fem.protocols.ContactModel`)."""

    def __init__(self, tangent: FrozenTangent, contact: ContactModel, max_newton: int, refresh_rate: float,
                 label: str):
        self.tangent, self.contact = tangent, contact
        self.max_newton, self.refresh_rate, self.label = max_newton, refresh_rate, label
        self.dofs = tangent.dofs
        # no energy for the contact solve's line search: a nonsymmetric bulk tangent ("abaqus-nlgeom") or contact
        # tangent (friction, fem.friction)
        self.residual_merit = tangent.factorisation == "lu" or not contact.symmetric

    def residual(self, eqs: StepEquations, U, s, g):
        """||(R_u, R_s)|| at (U, s) given G(U) = g [N]."""
        ev = self.contact.evaluate(U[self.dofs], s, tangent=False)
        R = g.copy()
        R[self.dofs] += eqs.c * ev.f
        norm = float(np.linalg.norm(R))
        return math.hypot(norm, eqs.sphere.residual(s, ev.F)) if eqs.sphere is not None else norm

    def contact_update(self, eqs: StepEquations, y, U, s, tol: float, first=True):
        """The bulk-linearised step with the exact contact: U = y - c A0^-1 P^T f(u_C, s) (module docstring).

        The contact Newton starts from y_C for the first update of an impact step (the inertial prediction),
        else from the current u_C."""
        C = self.dofs
        start = y[C] if eqs.start_from_bulk and first else U[C]
        problem = ContactProblem(y[C], self.tangent.S, self.contact, eqs.c, eqs.sphere)
        sol = solve_contact(problem, start, s, ContactNewtonOptions(tol, self.max_newton, self.label),
                            self.tangent.S_inverse, self.residual_merit, self.tangent.symmetric_part)
        return y - eqs.c * self.tangent.back(sol.contact.f), sol

    def solve(self, eqs: StepEquations, U: np.ndarray, s: float, tol: Tolerance) -> StepSolution:
        """The step's state from the start (U, s) (s: the prescribed depth in a static step). tol: absolute, or
        relative to the start's residual ||R_0|| (a nonlinear bulk only: a linear one's step is one update)."""
        if eqs.linear:
            load = eqs.bulk_load()
            y = self.tangent.solve(load) if load is not None else np.zeros_like(U)
            U, sol = self.contact_update(eqs, y, U, s, tol.value())
            return StepSolution(U, sol.s, sol.iterations, sol.residual, sol.contact.f)
        g = eqs.bulk_residual(U)
        norm = self.residual(eqs, U, s, g)
        tol = tol.value(norm)
        guess = eqs.remainder_guess(self.tangent)
        history, fresh = [norm], False        # fresh: A0 is the tangent at the current U
        stale = False                         # a refresh was refused in this step (FrozenTangent.refresh): no more
        for its in range(self.max_newton + 1):
            if norm <= tol:
                return StepSolution(U, s, its, norm)
            if its == self.max_newton:
                break
            # the first update with the bulk model's remainder predicted from the previous step, if known
            y = U - self.tangent.solve(g + guess if its == 0 and guess is not None else g)
            U_new, sol = self.contact_update(eqs, y, U, s, CONTACT_TOL_SHARE * tol, first=its == 0)
            dU, ds = U_new - U, sol.s - s
            for _ in range(12):   # an update into an inverted element gives a non-finite residual: halve it
                g_new = eqs.bulk_residual(U + dU)
                if np.all(np.isfinite(g_new)):
                    break
                dU, ds = 0.5 * dU, 0.5 * ds
            else:
                raise ConvergenceError(f"{self.label}: the update gives a non-finite residual even when halved 12 times")
            norm_new = self.residual(eqs, U + dU, s + ds, g_new)
            history.append(norm_new)
            if norm_new > norm and not fresh and not stale:   # stale tangent: refactorise where we are and retry
                if self.tangent.refresh(U):
                    fresh = True
                    continue
                stale = True                    # refused: the stale tangent's update is taken
            U, s, g, rate, norm = U + dU, s + ds, g_new, norm_new / norm, norm_new
            fresh = norm > tol and rate > self.refresh_rate and not stale
            if fresh:
                fresh = self.tangent.refresh(U)
                stale = not fresh
        raise ConvergenceError(f"{self.label} Newton did not reach ||R|| <= {tol:.3e} N in {self.max_newton} "
                               f"iterations: residuals {', '.join(f'{x:.3e}' for x in history[:2] + history[-4:])} N "
                               f"(first, ..., last; {self.tangent.refreshes} tangent refreshes, "
                               f"{self.tangent.refused} refused)", history[-1],
                               self.max_newton)

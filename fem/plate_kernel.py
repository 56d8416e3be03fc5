"""The plate's own step response under a distributed load, by the axisymmetric elastodynamic FEM.

The unified model (analytic.unified_plate) needs the displacement at the axis of a plate hit by the contact force. An
infinite plate theory (Mindlin's, analytic.plate_response) is one answer; this module computes the exact linear one
for the bare plate: a homogeneous isotropic plate of thickness 2h2 (modulus E, Poisson ratio nu, density rho), at
rest, under a parabolic pressure p0 (1 - r^2/a^2) of total force F applied as a step at t = 0 on its top surface.
It records the axis displacements of the top surface (the loaded point) and of the midplane (Zener's reference of
the depth, Eq. 4). Both scale as

    w = F / (E 2h2) f(tau; a/2h2, nu),   tau = t c / 2h2,   c = sqrt(E/rho),

so one run per (a/2h2, nu) gives the table analytic.plate_response reads (calibration.plate_kernel writes it).

The plate: the mesh and space of fem.problem (its "film" is a top layer of the plate's own material, 2h2/8 thick,
where the mesh is refined), outer edge fixed at `outer_factor` 2h2 (the P wave's return to the axis, at tau =
2 outer_factor c/c_P, is later than tau_max), axis u_r = 0, bottom free. Small strain, P2, consistent mass.
Time integration: Newmark's average acceleration (beta = 1/4, gamma = 1/2: energy conserving, second order), the
load applied from the first step; A = M/(beta dt^2) + K factorised once (scipy's SuperLU), one solve per step.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.meshing.coated_plate import MeshSettings
from .kernel_run import KernelRun
from .problem import CoatedPlateProblem, ElasticModel, to_scipy

#: The plate of the runs (any values: the results are made dimensionless).
MODULUS, DENSITY, THICKNESS = 72e9, 2500.0, 1e-3


@dataclass(frozen=True)
class KernelSettings:
    """Resolution of one kernel run: elements across the thickness in the fine zone (and at least `radius_cells`
    across the load radius), far-field elements across the thickness, time steps per unit tau, tau_max, the outer
    radius in thicknesses."""
    thickness_cells: int = 16
    radius_cells: int = 8
    far_cells: int = 4
    steps_per_tau: int = 16
    tau_max: float = 100.0
    outer_factor: float = 70.0

    def __post_init__(self):
        for name in ("thickness_cells", "radius_cells", "far_cells", "steps_per_tau"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)!r}")
        if not self.tau_max > 0:
            raise ValueError(f"tau_max must be > 0, got {self.tau_max!r}")
        # P wave out to the edge and back: tau = 2 outer_factor c/c_P, c_P/c <= 1.27 for nu <= 0.35
        if not self.outer_factor > 0.65 * self.tau_max:
            raise ValueError(f"outer_factor must exceed 0.65 tau_max = {0.65 * self.tau_max:g} (no reflection from the "
                             f"edge before tau_max for nu <= 0.35), got {self.outer_factor!r}")

    def refined(self, factor: int) -> "KernelSettings":
        """The same run with `factor` times the elements in each direction and the time steps (a convergence level)."""
        return KernelSettings(self.thickness_cells * factor, self.radius_cells * factor, self.far_cells * factor,
                              self.steps_per_tau * factor, self.tau_max, self.outer_factor)


def bare_plate(poisson_ratio: float) -> CoatedPlateCase:
    """The plate as fem.problem's case: a top layer 2h2/8 thick and the rest, both of the plate's material."""
    t = THICKNESS
    return CoatedPlateCase(sphere_radius=t, sphere_density=DENSITY, film_thickness=t / 8, film_youngs_modulus=MODULUS,
                           film_poisson_ratio=poisson_ratio, film_density=DENSITY, plate_thickness=7 * t / 8,
                           plate_youngs_modulus=MODULUS, plate_poisson_ratio=poisson_ratio, plate_density=DENSITY)


def load_vector(problem: CoatedPlateProblem, load_radius: float) -> np.ndarray:
    """Nodal forces of the parabolic pressure on the top nodes' lumped weights, scaled to a total of 1 N downward."""
    top = problem.top
    p = np.clip(1.0 - (top.r / load_radius) ** 2, 0.0, None)
    f = np.zeros(problem.ndof)
    f[top.node_dofs[:, 1]] = -p * top.weight
    f[problem.bc_dofs] = 0.0
    return f / -f.sum()                      # the lumped weights' quadrature error is not a force error


def _step_history(problem: CoatedPlateProblem, load_radius: float, dt: float, steps: int, probes) -> np.ndarray:
    """The downward displacement at `probes` [(r, z)] after each of `steps` Newmark steps (module docstring) of the
    unit parabolic load step of radius `load_radius` on the top surface, shape (steps, len(probes)) [m/N]."""
    from scipy.sparse.linalg import splu
    K = to_scipy(problem.assemble_tangent(np.zeros(problem.ndof)))
    M = to_scipy(problem.assemble_mass())
    beta, gamma = 0.25, 0.5
    solver = splu((M / (beta * dt * dt) + K).tocsc())
    f = load_vector(problem, load_radius)
    probe = problem.probe(probes)
    U, V, A = (np.zeros(problem.ndof) for _ in range(3))
    w = np.zeros((steps, len(probes)))
    for i in range(steps):
        U_new = solver.solve(f + M @ (U / (beta * dt * dt) + V / (beta * dt) + (0.5 / beta - 1.0) * A))
        A_new = (U_new - U) / (beta * dt * dt) - V / (beta * dt) - (0.5 / beta - 1.0) * A
        V, U, A = V + dt * ((1.0 - gamma) * A + gamma * A_new), U_new, A_new
        w[i] = -probe(U)[:, 1]
    return w


def plate_step_response(radius_ratio: float, poisson_ratio: float,
                        settings: KernelSettings = KernelSettings()) -> KernelRun:
    """The bare plate's axis response to a parabolic load step of radius a = radius_ratio 2h2 (module docstring), as
    a fem.kernel_run.KernelRun."""
    if not (radius_ratio > 0 and -1.0 < poisson_ratio < 0.5):
        raise ValueError(f"need radius_ratio > 0 and poisson_ratio in (-1, 0.5); got {radius_ratio!r}, {poisson_ratio!r}")
    t0 = time.perf_counter()
    T, a, s = THICKNESS, radius_ratio * THICKNESS, settings
    mesh = MeshSettings(contact_size=min(a / s.radius_cells, T / s.thickness_cells), contact_radius=1.5 * a,
                        far_size=T / s.far_cells, growth=0.25)
    problem = CoatedPlateProblem(bare_plate(poisson_ratio), mesh, s.outer_factor * T, ElasticModel(2, "small", 4),
                                 supports=("outer", "axis"), mass=True)
    n = int(math.ceil(s.tau_max * s.steps_per_tau))
    w = _step_history(problem, a, T / math.sqrt(MODULUS / DENSITY) / s.steps_per_tau, n, [(0.0, 0.0), (0.0, -T / 2)])
    scale = MODULUS * T                      # w E 2h2 / F, F = 1 N
    info = dict(dofs=int(problem.ndof), steps=n, contact_size=mesh.contact_size, far_size=mesh.far_size,
                outer_radius=s.outer_factor * T, wall_time=time.perf_counter() - t0)
    return KernelRun(radius_ratio, poisson_ratio, asdict(settings), (np.arange(1, n + 1)) / s.steps_per_tau,
                     w[:, 0] * scale, w[:, 1] * scale, info)


def coated_mesh(case: CoatedPlateCase, load_radius: float, settings: KernelSettings) -> MeshSettings:
    """The mesh of the coated-plate runs: the bare table's (`settings`) with the film resolved by 4 elements."""
    s, T = settings, case.plate_thickness
    return MeshSettings(contact_size=min(load_radius / s.radius_cells, T / s.thickness_cells, case.film_thickness / 4),
                        contact_radius=1.5 * load_radius, far_size=T / s.far_cells, growth=0.25)


def coated_step_response(case: CoatedPlateCase, load_radius: float, tau_max: float,
                         settings: KernelSettings = KernelSettings()) -> tuple[np.ndarray, ...]:
    """(tau, top, interface, midplane): the coated plate's axis displacements [m/N] at the film's top, at the
    film-plate interface and at the plate's midplane under the parabolic load step of radius `load_radius` on the
    film's top, at tau = t c/2h2 (c of the plate) after each step up to `tau_max`; the mesh of `settings` with the
    film resolved by 4 elements (the check of analytic.plate_response's film effect and film thickening, its items 4
    and 5)."""
    if not (load_radius > 0 and tau_max > 0):
        raise ValueError(f"need load_radius > 0 and tau_max > 0; got {load_radius!r}, {tau_max!r}")
    T, H1, s = case.plate_thickness, case.film_thickness, settings
    outer = (0.61 * tau_max + 5.0) * T         # no reflection from the edge before tau_max (KernelSettings)
    problem = CoatedPlateProblem(case, coated_mesh(case, load_radius, s), outer, ElasticModel(2, "small", 4),
                                 supports=("outer", "axis"), mass=True)
    n = int(math.ceil(tau_max * s.steps_per_tau))
    dt = T / math.sqrt(case.plate_youngs_modulus / case.plate_density) / s.steps_per_tau
    w = _step_history(problem, load_radius, dt, n, [(0.0, 0.0), (0.0, -H1), (0.0, -H1 - case.h2)])
    return np.arange(1, n + 1) / s.steps_per_tau, w[:, 0], w[:, 1], w[:, 2]


def static_film_compression(case: CoatedPlateCase, load_radius: float,
                            settings: KernelSettings = KernelSettings()) -> float:
    """The film's static compression at the axis [m/N] (its top minus the interface) under the parabolic load of
    radius `load_radius` on its top, the case's plate with its bottom fixed (the calibration substrate's film when the
    case's plate is that substrate, analytic.plate_response.calibration_substrate_thickness); coated_mesh."""
    from scipy.sparse.linalg import spsolve
    if not load_radius > 0:
        raise ValueError(f"need load_radius > 0; got {load_radius!r}")
    T, H1 = case.plate_thickness, case.film_thickness
    problem = CoatedPlateProblem(case, coated_mesh(case, load_radius, settings), max(10.0 * T, 20.0 * load_radius),
                                 ElasticModel(2, "small", 4), supports=("bottom", "axis"))
    U = spsolve(to_scipy(problem.assemble_tangent(np.zeros(problem.ndof))).tocsc(), load_vector(problem, load_radius))
    w = -problem.probe([(0.0, 0.0), (0.0, -H1)])(U)[:, 1]
    return float(w[0] - w[1])

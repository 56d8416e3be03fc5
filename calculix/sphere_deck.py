"""The impact as a ccx 2.20 deck with an elastic sphere: the deck of the CalculiX impact cross-check.

ccx 2.20 runs the rigid-sphere impact deck (`coatimpact.calculix.deck.impact_deck`) but ignores the contact of a
rigid body in *DYNAMIC: its contact force did not decelerate the rigid sphere. `elastic_sphere_impact_deck` writes
the impact of fem.dynamic.solve_impact instead with the sphere an elastic CAX4 body (ElasticSphereDeck: E = 1000 E2,
density such that its mass is m_s; its mesh `coatimpact.calculix.sphere_mesh`), on the plate's mesh and time step of
the dolfinx run, and

- its initial velocity through a nodal surface (*SURFACE, TYPE=NODE: ccx ignores it on CAX nodes otherwise);
- one decoupled C3D8 brick whose kinetic energy fixes the scale of ccx's energy-based impact rules (else they cut
  back the first contact increment, which *DYNAMIC, DIRECT turns into a stop);
- the slave surface the film top over the fine zone (the nodes fem.dynamic's nodal contact holds);
- the plate's axis probes (top, interface, midplane) as nodes and edge weights (`coatimpact.calculix.mesh.axis_probe`).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from coatimpact.meshing.sizing import impact_discretisation
from .blocks import contact_lines, element_order, fmt, heading, id_lines, layer_materials, mesh_block
from .mesh import PlateMesh, axis_probe, plate_mesh
from .options import Deck, DeckOptions, DeckSpec
from .parse import deck_counts, parse_deck
from .sphere_mesh import SphereMesh, revolved_volume, sphere_mesh


@dataclass(frozen=True)
class ElasticSphereDeck:
    """The settings of the ccx impact deck with an elastic sphere (`elastic_sphere_impact_deck`), the ones the dolfinx
    run (fem.dynamic.DynamicSettings) does not have.

    ccx 2.20 ignores the contact of a rigid body in *DYNAMIC: the sphere is an elastic body of modulus
    modulus_factor x E2 (Poisson ratio poisson_ratio), meshed with CAX4 quadrilaterals (Gmsh, recombined), its
    element size surface_factor x the plate's contact element along its contact arc (the arc over the fine zone,
    the master surface), growing at `growth` per unit distance to far_factor x R; its density makes its mass m_s.
    The decoupled brick (one C3D8, no contact, no boundary condition, moving at V0 along x) carries
    brick_energy_factor x the sphere's kinetic energy (brick_distance_factor x the outer radius away from the
    axis): it fixes the energy scale of ccx's impact increment rules. total_time None: time_factor x the theory's
    t_t, else that (both rounded up to whole increments)."""
    modulus_factor: float = 1000.0
    poisson_ratio: float = 0.21
    surface_factor: float = 0.5
    far_factor: float = 0.125
    growth: float = 0.3
    brick_energy_factor: float = 1e6
    brick_distance_factor: float = 2.0
    time_factor: float = 1.5
    total_time: float | None = None

    def __post_init__(self):
        for name in ("modulus_factor", "surface_factor", "far_factor", "growth", "brick_energy_factor",
                     "brick_distance_factor", "time_factor"):
            if not getattr(self, name) > 0:
                raise ValueError(f"ElasticSphereDeck.{name} must be > 0, got {getattr(self, name)!r}")
        if not -1.0 < self.poisson_ratio < 0.5:
            raise ValueError(f"ElasticSphereDeck.poisson_ratio must lie in (-1, 0.5), got {self.poisson_ratio}")
        if self.total_time is not None and not self.total_time > 0:
            raise ValueError(f"ElasticSphereDeck.total_time must be > 0 (or None), got {self.total_time}")

    def as_dict(self):
        return asdict(self)



@dataclass(frozen=True)
class _ImpactParts:
    """What the impact deck's writers share: the case, the dolfinx run's sizes, the deck's settings, the meshes."""
    case: object
    mesh_settings: object
    outer_radius: float
    sphere_deck: ElasticSphereDeck
    opts: DeckOptions
    plate: PlateMesh
    sphere: SphereMesh


def _sphere_material(parts: _ImpactParts) -> tuple[list[str], dict]:
    """The sphere's *MATERIAL (modulus_factor x E2, its density such that the meshed sphere's mass is m_s) and the
    decoupled brick's; returns (lines, the numbers in SI)."""
    case, sd, U = parts.case, parts.sphere_deck, parts.opts.scale
    volume = revolved_volume(parts.sphere.points, parts.sphere.quads)
    density = case.sphere_mass / volume
    modulus = sd.modulus_factor * case.plate_youngs_modulus
    side = case.sphere_radius
    brick_mass = sd.brick_energy_factor * case.sphere_mass / parts.opts.sector_factor   # same speed V0: energy ratio
    brick_density = brick_mass / side**3
    lines = [f"** the sphere: elastic, E = {sd.modulus_factor:g} x E2, its density makes its mass m_s = "
             f"{case.sphere_mass:.6e} kg (meshed volume {volume:.6e} m^3; ccx's 2 degree sector holds 1/180 of it)",
             "*MATERIAL, NAME=SPHERE", "*ELASTIC", f"{fmt(modulus * U['stress'])}, {sd.poisson_ratio}",
             "*DENSITY", fmt(density * U["density"]),
             "*MATERIAL, NAME=BRICK", "*ELASTIC", f"{fmt(case.plate_youngs_modulus * U['stress'])}, 0.3",
             "*DENSITY", fmt(brick_density * U["density"])]
    return lines, dict(sphere_volume=volume, sphere_density=density, sphere_modulus=modulus,
                       sphere_mass_deck=density * volume, brick_side=side, brick_mass=brick_mass)


def _brick_lines(parts: _ImpactParts, node0: int, element: int) -> list[str]:
    """One C3D8 brick (side R, nodes node0 + 1 ... node0 + 8, element `element`), brick_distance_factor x the outer
    radius from the axis: no contact, no boundary condition (its initial velocity is in the step's data)."""
    L = parts.opts.scale["length"]
    side = parts.case.sphere_radius
    x0 = parts.sphere_deck.brick_distance_factor * parts.outer_radius
    corners = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
    out = ["** a decoupled brick (no contact, no boundary condition, constant velocity): its kinetic energy fixes the",
           "** energy scale of ccx's impact increment rules (else they cut the first contact increment back)",
           "*NODE, NSET=BRICK_NODES"]
    out += [f"{node0 + i + 1}, {fmt(L * (x0 + side * a))}, {fmt(L * side * b)}, {fmt(L * side * c)}"
            for i, (a, b, c) in enumerate(corners)]
    out += ["*ELEMENT, TYPE=C3D8, ELSET=BRICK", f"{element}, " + ", ".join(str(node0 + i + 1) for i in range(8))]
    return out


def _zone_faces(parts: _ImpactParts) -> list:
    """The film-top faces within the fine zone (r <= contact_radius at both corners): the slave surface, the nodes
    that fem.dynamic's nodal contact holds."""
    mesh, zone = parts.plate, parts.mesh_settings.contact_radius * (1 + 1e-9)
    out = []
    for e, label in mesh.top_faces:
        k = int(label[1]) - 1
        a, b = mesh.cells[e, k], mesh.cells[e, (k + 1) % 3]
        if mesh.points[a, 0] <= zone and mesh.points[b, 0] <= zone:
            out.append((e, label))
    return out


def _impact_sets(parts: _ImpactParts, ids: dict, probes: dict) -> list[str]:
    """Node sets (sphere centre and axis, the plate's axis probes), the surfaces (slave: the film top in the fine
    zone; master: the sphere's contact arc; the sphere's nodal surface that makes ccx apply its initial velocity)."""
    s0, e0 = ids["band_node0"] + 1, ids["band_elem0"] + 1
    probe_nodes = sorted({int(n) for nodes, _ in probes.values() for n in nodes})
    L = ["*NSET, NSET=SPHERE_CENTRE", str(s0 + parts.sphere.centre),
         "*NSET, NSET=SPHERE_AXIS", *id_lines(s0 + parts.sphere.axis),
         "*NSET, NSET=AXIS_PROBE", *id_lines(probe_nodes)]
    L += ["** slave: the film top within the fine zone", "*SURFACE, NAME=TOP_SURFACE, TYPE=ELEMENT"]
    L += [f"{e + 1}, {s}" for e, s in _zone_faces(parts)]
    L += ["** master: the sphere's contact arc", "*SURFACE, NAME=SPHERE_SURFACE, TYPE=ELEMENT"]
    L += [f"{e0 + e}, {s}" for e, s in parts.sphere.faces]
    L += ["** ccx 2.20 applies an initial velocity to axisymmetric nodes only if they are in a nodal surface",
          "*SURFACE, NAME=SPHERE_VELOCITY, TYPE=NODE", "SPHERE_NODES"]
    return L


def _impact_probes(parts: _ImpactParts) -> dict:
    """The plate's axis probes of fem.dynamic (top z = 0, interface z = -2h1, midplane z = -2h1 - h2) as
    (1-based nodes, weights) of `axis_probe`."""
    c = parts.case
    out = {}
    for name, z in (("top", 0.0), ("interface", -c.film_thickness), ("midplane", -c.film_thickness - c.h2)):
        nodes, weights = axis_probe(parts.plate, z)
        out[name] = (nodes + 1, weights)
    return out


def _elastic_impact_step(parts: _ImpactParts, time_step: float, total_time: float, alpha: float) -> list[str]:
    """The supports (axis u_r = 0 for the plate and the sphere, the outer edge fixed), the initial velocities (the
    sphere V0 downwards, the brick V0 along x) and the implicit HHT step in fixed increments, with its output: the
    sphere centre's U and V, the axis probes' U, the contact pair's total force (CF)."""
    U, v0 = parts.opts.scale, parts.case.require_velocity()
    vel = v0 * U["length"] / U["time"]
    L = ["*BOUNDARY", "AXIS, 1, 1, 0.0", "OUTER, 1, 2, 0.0", "SPHERE_AXIS, 1, 1, 0.0",
         "*INITIAL CONDITIONS, TYPE=VELOCITY", f"SPHERE_NODES, 2, {fmt(-vel)}", f"BRICK_NODES, 1, {fmt(vel)}"]
    L += ["*STEP, INC=1000000",
          f"** implicit HHT, alpha = {alpha}, fixed increments dt = {time_step:.6e} s (the dolfinx run's)",
          f"*DYNAMIC, ALPHA={alpha}, DIRECT", f"{time_step * U['time']:.10e}, {total_time * U['time']:.10e}",
          "*NODE PRINT, NSET=SPHERE_CENTRE", "U, V", "*NODE PRINT, NSET=AXIS_PROBE", "U",
          "*CONTACT PRINT, SLAVE=TOP_SURFACE, MASTER=SPHERE_SURFACE", "CF", "*END STEP"]
    return L


def _impact_length(case, dt: float, sphere_deck: ElasticSphereDeck, tt: float) -> float:
    """The step's length [s]: sphere_deck.total_time or time_factor x t_t, rounded up to whole increments dt."""
    total = sphere_deck.total_time if sphere_deck.total_time is not None else sphere_deck.time_factor * tt
    return dt * math.ceil(total / dt - 1e-9)


def elastic_sphere_impact_deck(case, settings, sphere_deck: ElasticSphereDeck = ElasticSphereDeck(),
                               opts: DeckOptions = DeckOptions(field_output=False)) -> Deck:
    """The impact of fem.dynamic.solve_impact(case, settings) as a ccx 2.20 deck with an elastic sphere
    (ElasticSphereDeck): the plate's Gmsh mesh, outer radius and dt of `meshing.sizing` (impact_discretisation) as
    solve_impact is handed them, CAX6 for P2 (CAX3 for P1), the sphere CAX4, frictionless
    surface-to-surface penalty contact k = penalty_factor E1'/h, *DYNAMIC, DIRECT with the run's HHT alpha. Small
    strain only (no NLGEOM): the dolfinx run's kinematics must be "small", its friction 0."""
    if opts.dialect != "ccx" or opts.nlgeom or opts.material != "elastic":
        raise ValueError("the elastic-sphere impact deck is a small-strain ccx deck: need DeckOptions(dialect='ccx', "
                         "nlgeom=False, material='elastic')")
    if settings.kinematics != "small" or settings.friction > 0 or settings.fixed_bottom:
        raise ValueError("the elastic-sphere impact deck models a frictionless small-strain run with the plate bottom "
                         f"free; got kinematics={settings.kinematics!r}, friction={settings.friction}, "
                         f"fixed_bottom={settings.fixed_bottom}")
    grid = impact_discretisation(case, settings)
    ms, outer, dt = grid.mesh, grid.outer_radius, grid.time_step
    total = _impact_length(case, dt, sphere_deck, grid.contact_duration)
    h = ms.contact_size
    sphere = sphere_mesh(case.sphere_radius, ms.contact_radius, sphere_deck.surface_factor * h,
                         sphere_deck.far_factor * case.sphere_radius, sphere_deck.growth)
    plate = plate_mesh(case.film_thickness, case.plate_thickness, outer, ms, order=element_order(settings.degree))
    parts = _ImpactParts(case, ms, outer, sphere_deck, opts, plate, sphere)
    block, ids = mesh_block(plate, sphere.points, sphere.quads, np.zeros((0, 2)), opts.scale["length"])
    probes = _impact_probes(parts)
    penalty = settings.penalty_factor * case.film_effective_modulus / h
    spec = DeckSpec("impact", ms, outer, order=element_order(settings.degree), penalty_factor=settings.penalty_factor,
                    time_step=dt, total_time=total, alpha=settings.alpha, fixed_bottom=False,
                    title=f"impact of an elastic sphere, V0 = {case.impact_velocity} m/s")
    materials, numbers = _sphere_material(parts)
    node0, element = ids["band_node0"] + len(sphere.points), ids["band_elem0"] + len(sphere.quads) + 1
    L = heading(case, spec, opts) + [f"** sphere deck: {sphere_deck.as_dict()}", block.rstrip("\n")]
    L += _brick_lines(parts, node0, element) + _impact_sets(parts, ids, probes) + layer_materials(case, opts)
    L += materials + ["*SOLID SECTION, ELSET=FILM, MATERIAL=FILM", "*SOLID SECTION, ELSET=PLATE, MATERIAL=PLATE",
                      "*SOLID SECTION, ELSET=SPHERE, MATERIAL=SPHERE", "*SOLID SECTION, ELSET=BRICK, MATERIAL=BRICK"]
    L += contact_lines(case, opts, penalty) + _elastic_impact_step(parts, dt, total, settings.alpha)
    text = "\n".join(L) + "\n"
    counts = deck_counts(parse_deck(text))
    counts.update(nodes_plate=len(plate.points), elements_plate=len(plate.cells), top_faces=len(_zone_faces(parts)),
                  sphere_faces=len(sphere.faces))
    model = dict(penalty=penalty, order=plate.order, mesh_settings=ms.as_dict(), outer_radius=outer,
                 sector_factor=opts.sector_factor, penalty_factor=settings.penalty_factor, units=opts.units,
                 scale=dict(opts.scale), time_step=dt, total_time=total, alpha=settings.alpha,
                 velocity=case.impact_velocity, sphere_mass=case.sphere_mass, theory_tt=grid.contact_duration,
                 probes={k: (n.tolist(), w.tolist()) for k, (n, w) in probes.items()},
                 sphere_centre=ids["band_node0"] + 1 + sphere.centre, sphere_deck=sphere_deck.as_dict(), **numbers)
    return Deck(text, "impact", opts, model["sphere_centre"], counts, model)

"""The coated-plate models with a rigid sphere as Abaqus/CalculiX input decks (`.inp`), so that another code reruns
our setup.

The deck carries the same model as the dolfinx runs (fem.static, fem.dynamic):

- geometry and mesh: the Gmsh model of `meshing` built with the same MeshSettings and outer radius
  as the dolfinx run, second order (CAX6) for our P2 displacement or first order (CAX3) for P1
  (`coatimpact.calculix.mesh`);
- materials per region (FILM, PLATE): *ELASTIC (E, nu) or, for finite strain, *HYPERELASTIC,
  NEO HOOKE in Abaqus's form W = C10 (I1bar - 3) + (J - 1)^2 / D1, C10 = mu/2, D1 = 2/K;
- the rigid sphere: a thin band of CAX4 elements whose lower edge is the sphere surface (or the
  paraboloid z = r^2 / 2R, the vertical gap of our default), tied into a rigid body (*RIGID BODY)
  with its reference node at the sphere centre. Its lower edge is the master surface of a
  frictionless (optionally mu = 0.01, App. A1) *CONTACT PAIR with the film top as the slave;
- contact law: our penalty, pressure = k * overclosure with k = penalty_factor E1' / contact_size
  (*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR), or the paper's HARD contact;
- static step (App. A1/A2): bottom fixed, axis u_r = 0, the reference node pushed to
  delta = max_depth_ratio * 2h1 in load_steps fixed increments, its reaction printed;
- impact step (App. A1): outer edge fixed, the sphere's mass on the reference node (*MASS), initial
  velocity V0 downwards, implicit HHT (*DYNAMIC, ALPHA) with fixed increments dt.

The dialects ("ccx", "abaqus") are `coatimpact.calculix.options.DeckOptions`'s. The static deck is cross-checked
against dolfinx (verification/crosscheck_calculix.py); ccx 2.20 runs the rigid-sphere impact deck (`impact_deck`)
but its contact force did not decelerate the rigid sphere there (the deck's comments). The impact cross-check uses
`coatimpact.calculix.sphere_deck.elastic_sphere_impact_deck` instead.
"""
from __future__ import annotations

import math

import numpy as np

from coatimpact.meshing.sizing import impact_discretisation, static_discretisation
from .blocks import concentrated, contact_lines, element_order, fmt, heading, layer_materials, mesh_block
from .mesh import PlateMesh, plate_mesh, rigid_band
from .options import Deck, DeckOptions, DeckSpec
from .parse import deck_counts, parse_deck


def _materials(case, opts: DeckOptions, sphere_density: float) -> list[str]:
    """*MATERIAL blocks of the film, the plate and the rigid band (in the deck's units)."""
    out = layer_materials(case, opts)
    # the rigid band: any stiffness (the rigid body overrides it), a negligible density (the mass is on *MASS)
    S, D = opts.scale["stress"], opts.scale["density"]
    out += ["*MATERIAL, NAME=RIGID_BAND", "*ELASTIC", f"{fmt(1e3 * case.plate_youngs_modulus * S)}, 0.3",
            "*DENSITY", fmt(sphere_density * D)]
    return out



def _rigid_surface(case, spec: DeckSpec, opts: DeckOptions) -> tuple[float, np.ndarray, np.ndarray]:
    """The rigid band's cap radius (opts.cap_factor x the fine zone, at most 0.95 R for a sphere), its points and
    quads (`rigid_band`, segments of opts.segment_factor x the contact element size)."""
    h = spec.mesh_settings.contact_size
    R = case.sphere_radius
    cap = opts.cap_factor * spec.mesh_settings.contact_radius
    if opts.rigid_shape == "sphere":
        cap = min(cap, 0.95 * R)
    band_pts, band_quads = rigid_band(R, cap, opts.segment_factor * h, 0.0, opts.rigid_shape)
    return cap, band_pts, band_quads



def _model_lines(case, opts: DeckOptions, mesh: PlateMesh, ref: int, rot: int, penalty: float) -> list[str]:
    """The node sets of the rigid body, the contact surfaces, the materials and sections, the rigid body and the
    contact pair."""
    L = ["*NSET, NSET=REFNODE", str(ref)]
    if opts.dialect == "ccx":
        L += ["*NSET, NSET=ROTNODE", str(rot)]
    L += ["*SURFACE, NAME=TOP_SURFACE, TYPE=ELEMENT"] + [f"{e + 1}, {s}" for e, s in mesh.top_faces]
    L += ["*SURFACE, NAME=SPHERE_SURFACE, TYPE=ELEMENT", "SPHERE, S1"]
    sphere_density = opts.cap_density_factor * case.sphere_density
    L += _materials(case, opts, sphere_density)
    L += ["*SOLID SECTION, ELSET=FILM, MATERIAL=FILM", "*SOLID SECTION, ELSET=PLATE, MATERIAL=PLATE",
          "*SOLID SECTION, ELSET=SPHERE, MATERIAL=RIGID_BAND"]
    if opts.dialect == "ccx":
        L += ["*RIGID BODY, ELSET=SPHERE, REF NODE=%d, ROT NODE=%d" % (ref, rot)]
    else:
        L += ["*RIGID BODY, ELSET=SPHERE, REF NODE=%d" % ref]
    L += contact_lines(case, opts, penalty)
    return L


def _boundary_lines(kind: str, fixed_bottom: bool, opts: DeckOptions) -> list[str]:
    """The boundary conditions of the model (the sphere's own are in the step): the axis, the bottom when fixed, the
    outer edge of an impact, the reference node's radial (and ccx's out-of-plane) freedom."""
    L = ["*BOUNDARY", "AXIS, 1, 1, 0.0"]
    if fixed_bottom:
        L += ["BOTTOM, 1, 2, 0.0"]
    if kind == "impact":
        L += ["OUTER, 1, 2, 0.0"]
    L += ["REFNODE, 1, 1, 0.0"]
    if opts.dialect == "ccx":
        L += ["** ccx works in 3D: the reference node's out-of-plane translation and the rotation node are fixed",
              "REFNODE, 3, 3, 0.0", "ROTNODE, 1, 3, 0.0"]
    else:
        L += ["REFNODE, 6, 6, 0.0"]
    return L


def _nlgeom(opts: DeckOptions) -> str:
    """The *STEP parameter of finite strain in the deck's dialect ("" without it)."""
    nl = ", NLGEOM" if opts.nlgeom else ""
    if opts.nlgeom and opts.dialect == "abaqus":
        nl = ", NLGEOM=YES"
    return nl


def _static_step(spec: DeckSpec, opts: DeckOptions, model: dict) -> list[str]:
    """The displacement-controlled step of a static deck (the final depth in load_steps fixed increments); adds
    depth, load_steps and the depths to `model`."""
    nl, U, depth, load_steps = _nlgeom(opts), opts.scale, spec.depth, spec.load_steps
    if depth is None:
        raise ValueError("a static deck needs the final depth")
    inc = 1.0 / load_steps
    model.update(depth=depth, load_steps=load_steps,
                 depths=[depth * (i + 1) / load_steps for i in range(load_steps)])
    return [f"*STEP{nl}, INC=1000",
            f"** displacement control: the reference node to delta = {depth:.6e} m in {load_steps} fixed increments",
            "*STATIC, DIRECT", f"{inc:.10g}, 1.0",
            "*BOUNDARY", f"REFNODE, 2, 2, {fmt(-depth * U['length'])}"]


def _impact_step(case, spec: DeckSpec, opts: DeckOptions, ref: int, mass_element: int, model: dict) -> list[str]:
    """The sphere's point mass (element `mass_element` on the reference node) and initial velocity, and the implicit
    HHT step of an impact deck; adds the step's numbers to `model`."""
    nl, U, sector, kappa = _nlgeom(opts), opts.scale, opts.sector_factor, concentrated(opts)
    time_step, total_time, alpha = spec.time_step, spec.total_time, spec.alpha
    v0 = case.require_velocity()
    if time_step is None or total_time is None:
        raise ValueError("an impact deck needs time_step and total_time")
    mass = case.sphere_mass / sector
    model.update(time_step=time_step, total_time=total_time, alpha=alpha, velocity=v0, mass_in_deck=mass,
                 sphere_mass=case.sphere_mass)
    # the point mass and the initial velocity are model data: they go before the step
    step_lines = ["*ELEMENT, TYPE=MASS, ELSET=SPHERE_MASS", f"{mass_element}, {ref}",
                  f"** the sphere's mass m_s = {case.sphere_mass:.6e} kg as the {kappa}",
                  "*MASS, ELSET=SPHERE_MASS", fmt(mass * U["mass"])]
    if opts.dialect == "ccx":
        step_lines += ["** ccx 2.20: an initial velocity on axisymmetric nodes needs them declared as a",
                       "** nodal surface (*SURFACE, TYPE=NODE); here that surface makes ccx stop (the rigid",
                       "** body's MPC and an SPC on the axis node), so the velocity is given to the reference",
                       "** node, on which the band's nodes depend. Measured with ccx 2.20: this deck runs, but",
                       "** the contact force does not decelerate the sphere (see",
                       "** verification/crosscheck_calculix.py); the static decks are the cross-checked ones."]
    vel = -v0 * U["length"] / U["time"]
    step_lines += ["*INITIAL CONDITIONS, TYPE=VELOCITY", f"SPHERE_NODES, 2, {fmt(vel)}",
                   f"REFNODE, 2, {fmt(vel)}"]
    return step_lines + [f"*STEP{nl}, INC=1000000",
                         f"** implicit HHT, alpha = {alpha}, fixed increments dt = {time_step:.6e} s",
                         f"*DYNAMIC, ALPHA={alpha}, DIRECT",
                         f"{time_step * U['time']:.10e}, {total_time * U['time']:.10e}"]


def _output_lines(kind: str, opts: DeckOptions, fixed_bottom: bool) -> list[str]:
    """The printed and file output of the step: the sphere's displacement and reaction (ccx: the total force on the
    rigid band and the contact pair's), the support's total reaction, the fields; *END STEP."""
    L = ["** the sphere: displacement and reaction of the reference node", "*NODE PRINT, NSET=REFNODE", "U, RF"]
    if kind == "impact":
        L += ["*NODE PRINT, NSET=REFNODE", "V"]
    if opts.dialect == "ccx":
        L += ["** ccx prints no reaction at a rigid body's reference node (its MPC forces are not summed there): the",
              "** contact force is the total nodal force on the rigid band's nodes, and the contact pair's own CF",
              "*NODE PRINT, NSET=SPHERE_NODES, TOTALS=ONLY", "RF",
              "*CONTACT PRINT, SLAVE=TOP_SURFACE, MASTER=SPHERE_SURFACE", "CF"]
    totals = "ONLY" if opts.dialect == "ccx" else "YES"
    L += [f"*NODE PRINT, NSET={'BOTTOM' if fixed_bottom else 'OUTER'}, TOTALS={totals}", "RF"]
    if opts.field_output:
        L += ["*NODE FILE", "U", "*EL FILE", "S, E"]
    L += ["*END STEP"]
    return L


def build_deck(case, spec: DeckSpec, opts: DeckOptions) -> Deck:
    """The deck of a static indentation (spec.kind = "static": depth, load_steps) or an impact (spec.kind = "impact":
    time_step, total_time, alpha). The mesh settings, outer radius, penalty factor and element order are the
    dolfinx run's."""
    kind = spec.kind
    if kind not in ("static", "impact"):
        raise ValueError(f"kind must be 'static' or 'impact', got {kind!r}")
    mesh = plate_mesh(case.film_thickness, case.plate_thickness, spec.outer_radius, spec.mesh_settings,
                      order=spec.order)
    cap, band_pts, band_quads = _rigid_surface(case, spec, opts)
    R = case.sphere_radius
    extra = np.array([[0.0, R], [0.0, R]])      # reference node at the sphere centre, rotation node (ccx)
    U = opts.scale
    block, ids = mesh_block(mesh, band_pts, band_quads, extra, U["length"])
    ref, rot = ids["extra_node0"] + 1, ids["extra_node0"] + 2
    e_next = ids["band_elem0"] + len(band_quads) + 1
    penalty = spec.penalty_factor * case.film_effective_modulus / spec.mesh_settings.contact_size
    L = heading(case, spec, opts)
    L.append(block.rstrip("\n"))
    L += _model_lines(case, opts, mesh, ref, rot, penalty)
    # boundary conditions of the model (the sphere's in the step)
    fixed_bottom = (kind == "static") if spec.fixed_bottom is None else spec.fixed_bottom
    L += _boundary_lines(kind, fixed_bottom, opts)
    model = dict(penalty=penalty, cap_radius=cap, rigid_segments=len(band_quads), order=spec.order,
                 mesh_settings=spec.mesh_settings.as_dict(), outer_radius=spec.outer_radius,
                 sector_factor=opts.sector_factor, penalty_factor=spec.penalty_factor, fixed_bottom=fixed_bottom,
                 units=opts.units, scale=dict(U))
    if kind == "static":
        L += _static_step(spec, opts, model)
    else:
        L += _impact_step(case, spec, opts, ref, e_next, model)
    L += _output_lines(kind, opts, fixed_bottom)
    text = "\n".join(L) + "\n"
    counts = deck_counts(parse_deck(text))
    counts["nodes_plate"], counts["elements_plate"] = len(mesh.points), len(mesh.cells)
    counts["top_faces"] = len(mesh.top_faces)
    return Deck(text, kind, opts, ref, counts, model)


# ---------------------------------------------------------------------------------------------------------------
# the deck from the dolfinx settings


def static_deck(case, settings, opts: DeckOptions = DeckOptions()) -> Deck:
    """The static indentation of fem.static.solve_indentation(case, settings) as a deck (`settings`: its
    fem.static.StaticSettings)."""
    s = settings
    grid = static_discretisation(case, s)
    spec = DeckSpec("static", grid.mesh, grid.outer_radius, order=element_order(s.degree),
                    penalty_factor=s.penalty_factor, depth=s.max_depth_ratio * case.film_thickness,
                    load_steps=s.load_steps, title=f"static indentation, {s.kinematics} kinematics in dolfinx")
    return build_deck(case, spec, opts)


def impact_deck(case, settings, opts: DeckOptions = DeckOptions()) -> Deck:
    """The impact of fem.dynamic.solve_impact(case, settings) as a deck (`settings`: its fem.dynamic.DynamicSettings;
    mesh, outer radius and dt by `meshing.sizing` from the theory's scales, with its refusals, as there; the step
    lasts opts.impact_time_factor x the theory's t_t)."""
    s = settings
    grid = impact_discretisation(case, s)
    ms, outer, dt = grid.mesh, grid.outer_radius, grid.time_step
    total = opts.impact_time_factor * grid.contact_duration
    total = dt * math.ceil(total / dt)
    spec = DeckSpec("impact", ms, outer, order=element_order(s.degree), penalty_factor=s.penalty_factor,
                    time_step=dt, total_time=total, alpha=s.alpha, fixed_bottom=s.fixed_bottom,
                    title=f"impact, V0 = {case.impact_velocity} m/s")
    return build_deck(case, spec, opts)

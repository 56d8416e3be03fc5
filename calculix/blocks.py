"""The parts of a deck's text that both deck writers share: numbers and ids, the mesh, materials, contact, heading.

The nodes and elements are written by meshio (`mesh_block`; its Abaqus writer names a 6-node triangle CPE6 and a
4-node quad CAX4P: renamed to CAX6/CAX4); the rest of the deck is written around them. The film and the plate are
*ELASTIC (E, nu) or, for finite strain, *HYPERELASTIC, NEO HOOKE in Abaqus's form W = C10 (I1bar - 3) +
(J - 1)^2 / D1, C10 = mu/2, D1 = 2/K (`layer_materials`). The contact law is our penalty, pressure = k * overclosure
with k = penalty_factor E1' / contact_size (*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR), or the paper's HARD
contact, frictionless or with Coulomb friction (App. A1: mu = 0.01), the film top the slave (`contact_lines`).
"""
from __future__ import annotations

import os
import tempfile

import numpy as np

from .mesh import FILM, PLATE, PlateMesh
from .options import DeckOptions, DeckSpec


def fmt(x: float) -> str:
    """A real number as the deck writes it (11 significant digits)."""
    return f"{x:.10e}"


def id_lines(values, per_line=8):
    """Ids as data lines of a set, `per_line` to a line."""
    vals = [str(v) for v in values]
    return [", ".join(vals[i:i + per_line]) for i in range(0, len(vals), per_line)]


def mesh_block(mesh: PlateMesh, band_points, band_quads, extra_points, length: float = 1.0) -> tuple[str, dict]:
    """*NODE, *ELEMENT, *NSET, *ELSET of the plate, the rigid band and the extra (reference) nodes, written by
    meshio; returns (text, ids) with the 0-based offsets of the band nodes/elements and the extra nodes."""
    import meshio
    n_plate, e_plate = len(mesh.points), len(mesh.cells)
    points = length * np.vstack([mesh.points, band_points, extra_points])
    tri = "triangle6" if mesh.order == 2 else "triangle"
    band_nodes = np.arange(n_plate, n_plate + len(band_points))
    cells = [(tri, mesh.cells), ("quad", band_quads + n_plate)]
    cell_sets = {"FILM": [np.flatnonzero(mesh.region == FILM), np.array([], dtype=int)],
                 "PLATE": [np.flatnonzero(mesh.region == PLATE), np.array([], dtype=int)],
                 "SPHERE": [np.array([], dtype=int), np.arange(len(band_quads))]}
    point_sets = dict(mesh.node_sets)
    point_sets["SPHERE_NODES"] = band_nodes
    m = meshio.Mesh(points, cells, cell_sets=cell_sets, point_sets=point_sets)
    with tempfile.TemporaryDirectory() as tmp:     # meshio's writer opens a path
        p = os.path.join(tmp, "mesh.inp")
        meshio.write(p, m, file_format="abaqus", float_fmt=".12e")
        with open(p) as fh:
            text = fh.read()
    # drop meshio's *HEADING (the deck has its own) and name the elements as Abaqus's axisymmetric ones
    names = {"CPE6": "CAX6", "R3D3": "CAX3", "CAX4P": "CAX4"}
    out = []
    for line in text[text.index("*NODE"):].splitlines():
        if line.upper().startswith("*ELEMENT, TYPE="):
            t = line.split("=", 1)[1].strip()
            line = f"*ELEMENT, TYPE={names.get(t, t)}"
        out.append(line)
    ids = dict(band_node0=n_plate, band_elem0=e_plate, extra_node0=n_plate + len(band_points))
    return "\n".join(out) + "\n", ids


def layer_materials(case, opts: DeckOptions) -> list[str]:
    """*MATERIAL blocks of the film and the plate (in the deck's units)."""
    S, D = opts.scale["stress"], opts.scale["density"]
    out = []
    for name, E, nu, rho in (("FILM", case.film_youngs_modulus, case.film_poisson_ratio, case.film_density),
                             ("PLATE", case.plate_youngs_modulus, case.plate_poisson_ratio, case.plate_density)):
        out += [f"*MATERIAL, NAME={name}"]
        if opts.material == "elastic":
            out += ["*ELASTIC", f"{fmt(E * S)}, {nu}"]
        else:
            mu, K = E / (2 * (1 + nu)), E / (3 * (1 - 2 * nu))
            out += [f"** neo-Hooke (Abaqus form): C10 = mu/2, D1 = 2/K; mu = {mu:.6e} Pa, K = {K:.6e} Pa",
                    "*HYPERELASTIC, NEO HOOKE", f"{fmt(mu / 2 * S)}, {fmt(2 / (K * S))}"]
        out += ["*DENSITY", fmt(rho * D)]
    return out


def contact_lines(case, opts: DeckOptions, penalty: float) -> list[str]:
    """Surface interaction and the contact pair (slave: film top, master: rigid surface); penalty in Pa/m."""
    k = opts.scale["stress"] / opts.scale["length"]
    out = ["*SURFACE INTERACTION, NAME=FILM_SPHERE"]
    if opts.contact == "penalty":
        out += [f"** penalty as in dolfinx: pressure = k * overclosure, k = {penalty:.6e} Pa/m",
                "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR", fmt(penalty * k)]
    else:
        out += ["*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=HARD"]
    if opts.friction > 0:
        if opts.dialect == "ccx":
            slope = opts.stick_slope if opts.stick_slope is not None else penalty
            out += ["** ccx: mu, stick slope [Pa/m] (Abaqus: mu only, tangential penalty)", "*FRICTION",
                    f"{opts.friction}, {fmt(slope * k)}"]
        else:
            out += ["*FRICTION", f"{opts.friction}"]
    pair = opts.contact_type.upper()
    out += [f"*CONTACT PAIR, INTERACTION=FILM_SPHERE, TYPE={pair}", "TOP_SURFACE, SPHERE_SURFACE"]
    return out


def concentrated(opts: DeckOptions) -> str:
    """What a concentrated value (the point mass, a printed reaction) of the deck is: the ring total, or its 2 degree
    sector in ccx."""
    return "ring total / 180 (the 2 degree sector)" if opts.dialect == "ccx" else "ring total (2 pi)"


def heading(case, spec: DeckSpec, opts: DeckOptions) -> list[str]:
    """*HEADING and the comments that record the case, the mesh and the options (SI)."""
    kind, title, order, U, kappa = spec.kind, spec.title, spec.order, opts.scale, concentrated(opts)
    mesh_settings, outer_radius = spec.mesh_settings, spec.outer_radius
    return ["*HEADING", f"coatimpact {kind} deck ({opts.dialect}): {title or 'coated plate, rigid sphere'}",
            f"** Axisymmetric (x = r, y = z), units {U['text']}. Written by coatimpact.calculix (coatimpact export).",
            f"** case (SI): {case.as_dict()}",
            f"** mesh (SI): {mesh_settings.as_dict()}, outer radius {outer_radius:.6e} m, element order {order}",
            f"** options: {opts.as_dict()}",
            f"** concentrated values (point mass, printed reactions) are the {kappa}"]


def element_order(degree: int) -> int:
    """Element order of the deck for the dolfinx Lagrange degree: P1 -> CAX3, P2 -> CAX6 (no cubic CAX exists)."""
    if degree not in (1, 2):
        raise ValueError(f"the deck has CAX3 (P1) or CAX6 (P2) elements; degree {degree} has no Abaqus counterpart")
    return degree

"""The meshes of a deck as arrays: the coated plate's Gmsh mesh in Abaqus's node order, the rigid sphere's band.

- `plate_mesh`: the Gmsh model of `meshing.coated_plate`, built with the same MeshSettings and outer radius as the
  dolfinx run, at element order 2 (6-node triangles, CAX6: our P2 displacement) or 1 (CAX3: P1). The linear mesh
  is the one dolfinx gets (Gmsh is deterministic), and the midside nodes of the straight-edged CAX6 are the P2
  nodes: the same discrete space. Abaqus axisymmetric convention: x = r, y = z (the symmetry axis), node ordering
  counter-clockwise; the facet groups become node sets (FACET_SETS), the film top's edges the faces of a surface;
- `rigid_band`: the rigid sphere as a thin band of CAX4 elements whose lower edge is the sphere surface (or the
  paraboloid z = r^2 / 2R, the vertical gap of our default);
- `axis_probe`: the nodes and weights that give the displacement at a point of the axis, as dolfinx evaluates it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from coatimpact.meshing import coated_plate as _plate_mesh   # the Gmsh model of the coated plate
from .options import RIGID_SHAPES

FILM, PLATE = _plate_mesh.FILM, _plate_mesh.PLATE
TOP, AXIS, BOTTOM, OUTER, INTERFACE = (_plate_mesh.TOP, _plate_mesh.AXIS, _plate_mesh.BOTTOM, _plate_mesh.OUTER,
                                       _plate_mesh.INTERFACE)
FACET_SETS = {TOP: "TOP", AXIS: "AXIS", BOTTOM: "BOTTOM", OUTER: "OUTER", INTERFACE: "INTERFACE"}


@dataclass
class PlateMesh:
    """The coated-plate mesh as arrays (0-based node indices).

    points (N, 2) in (r, z); cells (E, 3 or 6) counter-clockwise, Gmsh/Abaqus node order (corners,
    then the midsides of edges 1-2, 2-3, 3-1); region (E,) FILM or PLATE; node_sets: facet group name
    -> node indices; top_faces: (element index, face label 'S1'..'S3') of the edges on the top surface."""
    points: np.ndarray
    cells: np.ndarray
    region: np.ndarray
    node_sets: dict
    top_faces: list = field(default_factory=list)

    @property
    def order(self) -> int:
        return 2 if self.cells.shape[1] == 6 else 1


def plate_mesh(film_thickness: float, plate_thickness: float, outer_radius: float, settings,
               order: int = 2) -> PlateMesh:
    """The Gmsh mesh of `meshing` (same MeshSettings as dolfinx) at element order 1 or 2, as arrays."""
    import gmsh
    if order not in (1, 2):
        raise ValueError(f"order must be 1 (CAX3) or 2 (CAX6), got {order}")
    with _plate_mesh.gmsh_session():
        _plate_mesh.build_gmsh_model(film_thickness, plate_thickness, outer_radius, replace(settings, order=order))
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        index = {int(t): i for i, t in enumerate(tags)}
        points = xyz.reshape(-1, 3)[:, :2].copy()
        etype = 9 if order == 2 else 2           # Gmsh: 9 = 6-node triangle, 2 = 3-node triangle
        nper = 6 if order == 2 else 3
        cells, region = [], []
        for tag in (FILM, PLATE):
            for ent in gmsh.model.getEntitiesForPhysicalGroup(2, tag):
                nodes = gmsh.model.mesh.getElementsByType(etype, ent)[1]
                conn = np.array([index[int(n)] for n in nodes], dtype=np.int64).reshape(-1, nper)
                cells.append(conn)
                region.append(np.full(len(conn), tag))
        node_sets = {}
        for tag, name in FACET_SETS.items():
            nodes = gmsh.model.mesh.getNodesForPhysicalGroup(1, tag)[0]
            node_sets[name] = np.unique([index[int(n)] for n in nodes])
    # keep only the nodes the cells use (Gmsh may list unconnected geometry points), in Gmsh's order
    cells, region = np.concatenate(cells), np.concatenate(region)
    used = np.unique(cells)
    renumber = -np.ones(len(points), dtype=np.int64)
    renumber[used] = np.arange(len(used))
    points, cells = points[used], renumber[cells]
    node_sets = {k: np.sort(renumber[v][renumber[v] >= 0]) for k, v in node_sets.items()}
    cells = _counter_clockwise(points, cells)
    mesh = PlateMesh(points, cells, region, node_sets)
    mesh.top_faces = _faces_on(mesh, node_sets["TOP"])
    return mesh


def _counter_clockwise(points, cells):
    """Reorder clockwise triangles (negative signed area in the (r, z) plane) to counter-clockwise."""
    p = points[cells[:, :3]]
    a, b = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area2 = a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]
    cw = area2 < 0
    out = cells.copy()
    if cells.shape[1] == 6:       # corners 0 2 1, midsides of 0-2 (old 5), 2-1 (old 4), 1-0 (old 3)
        out[cw] = cells[cw][:, [0, 2, 1, 5, 4, 3]]
    else:
        out[cw] = cells[cw][:, [0, 2, 1]]
    return out


def _faces_on(mesh: PlateMesh, nodes) -> list:
    """(element index, 'S1'|'S2'|'S3') of the triangle edges whose two corners lie in `nodes` (a straight
    boundary line: two corners on it make the edge). Abaqus face Sk joins corners k and k+1."""
    on = np.zeros(len(mesh.points), dtype=bool)
    on[nodes] = True
    faces = []
    for k, (a, b) in enumerate(((0, 1), (1, 2), (2, 0))):
        for e in np.flatnonzero(on[mesh.cells[:, a]] & on[mesh.cells[:, b]]):
            faces.append((int(e), f"S{k + 1}"))
    return sorted(faces)


def rigid_band(sphere_radius: float, cap_radius: float, segment: float, apex_z: float = 0.0, shape: str = "sphere",
               thickness: float | None = None):
    """The rigid sphere's band: (points (2n, 2), quads (n-1, 4) 0-based, counter-clockwise, face S1 on the surface).

    Lower row: n points of the surface z = apex_z + f(r), r in [0, cap_radius], f = R - sqrt(R^2 - r^2) (sphere)
    or r^2 / (2R) (paraboloid), equal arc steps of about `segment`; upper row: the lower one moved
    `thickness` (default 2 segments) towards the sphere centre (sphere) or upwards (paraboloid)."""
    R = sphere_radius
    if shape == "sphere":
        if cap_radius >= R:
            raise ValueError(f"cap radius {cap_radius:.3g} m must be < R = {R:.3g} m")
        theta_max = math.asin(cap_radius / R)
        n = max(2, int(math.ceil(R * theta_max / segment)) + 1)
        theta = np.linspace(0.0, theta_max, n)
        lower = np.column_stack([R * np.sin(theta), apex_z + R - R * np.cos(theta)])
        normal = np.column_stack([-np.sin(theta), np.cos(theta)])          # towards the centre (0, apex_z + R)
    elif shape == "paraboloid":
        # arc length of z = r^2/2R is R/2 (t sqrt(1+t^2) + asinh t), t = r/R: invert on a fine table
        t_tab = np.linspace(0.0, cap_radius / R, 4001)
        s_tab = 0.5 * R * (t_tab * np.sqrt(1 + t_tab**2) + np.arcsinh(t_tab))
        n = max(2, int(math.ceil(s_tab[-1] / segment)) + 1)
        r = R * np.interp(np.linspace(0.0, s_tab[-1], n), s_tab, t_tab)
        lower = np.column_stack([r, apex_z + r**2 / (2 * R)])
        normal = np.column_stack([np.zeros(n), np.ones(n)])
    else:
        raise ValueError(f"shape must be one of {RIGID_SHAPES}, got {shape!r}")
    t = thickness if thickness is not None else 2 * segment
    upper = lower + t * normal
    upper[0, 0] = 0.0
    points = np.vstack([lower, upper])
    i = np.arange(n - 1)
    quads = np.column_stack([i, i + 1, n + i + 1, n + i])
    return points, quads



def axis_probe(mesh: PlateMesh, z: float) -> tuple[np.ndarray, np.ndarray]:
    """(nodes, weights) that give the displacement at (0, z) from the axis nodes: the Lagrange interpolation on the
    axis edge that holds z (its 3 nodes for CAX6, 2 for CAX3): the trace of the P2 (P1) field on that edge, which
    is what dolfinx evaluates there."""
    axis = mesh.node_sets["AXIS"]
    axis = axis[np.argsort(mesh.points[axis, 1])]
    zs = mesh.points[axis, 1]
    if not zs[0] - 1e-12 <= z <= zs[-1] + 1e-12:
        raise ValueError(f"z = {z!r} m lies outside the axis [{zs[0]:.4g}, {zs[-1]:.4g}] m")
    step = mesh.order                                  # corner to corner along the sorted axis nodes
    k = min(int(np.searchsorted(zs[::step], z, side="right")) - 1, (len(zs) - 1) // step - 1)
    nodes = axis[step * k: step * k + step + 1]
    zn = mesh.points[nodes, 1]
    weights = np.array([np.prod([(z - zn[j]) / (zn[i] - zn[j]) for j in range(len(zn)) if j != i])
                        for i in range(len(zn))])
    return nodes, weights

"""The elastic sphere of the impact deck as a CAX4 mesh (Gmsh), and the volume it revolves to.

ccx 2.20 ignores the contact of a rigid body in *DYNAMIC, so the impact cross-check's sphere is an elastic body
(`coatimpact.calculix.sphere_deck`): `sphere_mesh` meshes its half disc with quadrilaterals, fine along the
contact arc (the master surface) and coarse away from it; `revolved_volume` (Pappus) gives the meshed sphere's
volume, from which the deck's density makes its mass m_s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coatimpact.meshing import coated_plate as _plate_mesh   # its Gmsh session


@dataclass
class SphereMesh:
    """The elastic sphere's CAX4 mesh (r, z; 0-based): the bottom pole at the origin, the centre at (0, R).
    quads counter-clockwise; axis: the nodes on r = 0; centre: the centre node; faces: (quad, 'S1'..'S4') on the
    contact arc."""
    points: np.ndarray
    quads: np.ndarray
    axis: np.ndarray
    centre: int
    faces: list


def _sphere_geometry(gmsh, R: float, cap: float) -> int:
    """The half disc r >= 0 of radius R centred at (0, R), its boundary arc split at the cap radius (the contact
    arc) and at the equator, the axis split at the centre; returns the contact arc's curve tag."""
    occ = gmsh.model.occ
    theta = math.asin(cap / R)
    pole, centre, top = occ.addPoint(0, 0, 0), occ.addPoint(0, R, 0), occ.addPoint(0, 2 * R, 0)
    cap_point = occ.addPoint(R * math.sin(theta), R - R * math.cos(theta), 0)
    equator = occ.addPoint(R, R, 0)
    arc = occ.addCircleArc(pole, centre, cap_point)
    curves = [arc, occ.addCircleArc(cap_point, centre, equator), occ.addCircleArc(equator, centre, top),
              occ.addLine(top, centre), occ.addLine(centre, pole)]
    occ.addPlaneSurface([occ.addCurveLoop(curves)])
    occ.synchronize()
    return arc


def _sphere_size_field(gmsh, arc: int, size: float, far: float, growth: float) -> None:
    """Element size `size` within 2 sizes of the contact arc, growing at `growth` per unit distance up to `far`."""
    f = gmsh.model.mesh.field
    d = f.add("Distance")
    f.setNumbers(d, "CurvesList", [arc])
    f.setNumber(d, "Sampling", 400)
    t = f.add("Threshold")
    for key, value in (("InField", d), ("SizeMin", size), ("SizeMax", far), ("DistMin", 2 * size),
                       ("DistMax", 2 * size + (far - size) / growth)):
        f.setNumber(t, key, value)
    f.setAsBackgroundMesh(t)
    for key, value in (("Mesh.MeshSizeExtendFromBoundary", 0), ("Mesh.MeshSizeFromPoints", 0),
                       ("Mesh.MeshSizeFromCurvature", 0), ("Mesh.Algorithm", 8), ("Mesh.RecombineAll", 1),
                       ("Mesh.RecombinationAlgorithm", 1)):
        gmsh.option.setNumber(key, value)


def sphere_mesh(sphere_radius: float, cap_radius: float, size: float, far_size: float,
                growth: float = 0.3) -> SphereMesh:
    """The elastic sphere's CAX4 mesh (SphereMesh): the half disc of radius R (a full sphere when revolved), element
    size `size` along the contact arc r <= cap_radius, growing to far_size; all quadrilaterals (Gmsh's Blossom
    recombination; where it leaves a triangle, the mesh of twice the sizes subdivided into quadrilaterals, Gmsh's
    Mesh.SubdivisionAlgorithm 1, which halves them again; a triangle left after that raises)."""
    import gmsh
    if not 0 < cap_radius < sphere_radius:
        raise ValueError(f"cap_radius must lie in (0, R = {sphere_radius:.3g} m), got {cap_radius!r}")
    if not 0 < size <= far_size:
        raise ValueError(f"need 0 < size <= far_size, got size {size!r}, far_size {far_size!r}")
    with _plate_mesh.gmsh_session():
        arc = _sphere_geometry(gmsh, sphere_radius, cap_radius)
        _sphere_size_field(gmsh, arc, size, far_size, growth)
        gmsh.model.mesh.generate(2)
        types = gmsh.model.mesh.getElements(2)[0]
        if list(types) != [3]:          # Blossom left a triangle: subdivide a mesh of twice the sizes
            gmsh.model.mesh.clear()
            _sphere_size_field(gmsh, arc, 2 * size, 2 * far_size, growth)
            gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)
            try:
                gmsh.model.mesh.generate(2)
            finally:
                gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 0)
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        types, _, conn = gmsh.model.mesh.getElements(2)
        if list(types) != [3]:
            raise RuntimeError(f"the sphere mesh is not all quadrilaterals (Gmsh element types {list(types)})")
        arc_nodes = gmsh.model.mesh.getNodes(1, arc, includeBoundary=True)[0]
    index = {int(t): i for i, t in enumerate(tags)}
    points = xyz.reshape(-1, 3)[:, :2].copy()
    quads = np.array([index[int(n)] for n in conn[0]], dtype=np.int64).reshape(-1, 4)
    quads = _quads_counter_clockwise(points, quads)
    on_arc = np.zeros(len(points), dtype=bool)
    on_arc[[index[int(n)] for n in arc_nodes]] = True
    faces = sorted((int(e), f"S{k + 1}") for k in range(4)
                   for e in np.flatnonzero(on_arc[quads[:, k]] & on_arc[quads[:, (k + 1) % 4]]))
    tol = 1e-9 * sphere_radius
    axis = np.flatnonzero(np.abs(points[:, 0]) < tol)
    centre = int(np.argmin(np.hypot(points[:, 0], points[:, 1] - sphere_radius)))
    return SphereMesh(points, quads, axis, centre, faces)


def _quads_counter_clockwise(points, quads):
    """Reverse the quadrilaterals of negative signed area in the (r, z) plane (shoelace formula)."""
    p = points[quads]
    area2 = np.sum(p[:, :, 0] * np.roll(p[:, :, 1], -1, axis=1) - np.roll(p[:, :, 0], -1, axis=1) * p[:, :, 1], axis=1)
    out = quads.copy()
    out[area2 < 0] = quads[area2 < 0][:, ::-1]
    return out


def revolved_volume(points, quads) -> float:
    """The volume [m^3] of the straight-edged quadrilaterals revolved about r = 0: sum 2 pi A_e r_e (Pappus), A_e and
    the centroid r_e of each polygon by the shoelace formulas."""
    p = points[quads]
    x, y = p[:, :, 0], p[:, :, 1]
    xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
    cross = x * yn - xn * y
    # 2 pi A r_c = 2 pi (1/6) sum (x_i + x_i+1) cross_i
    return float(2 * math.pi * np.sum((x + xn) * cross) / 6.0)

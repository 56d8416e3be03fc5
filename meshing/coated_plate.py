"""Axisymmetric (r, z) mesh of a film bonded to a plate (Gmsh Python API).

Geometry: film z in [-2h1, 0] on top of the plate z in [-2h1 - plate_thickness, -2h1],
r in [0, outer_radius]. The film and the plate share the interface nodes (perfect
bond, the paper's tie constraint). The rigid sphere is analytic (no mesh); its apex
touches the top surface z = 0 at r = 0.

Physical groups (cells): FILM, PLATE; (facets): TOP, AXIS, BOTTOM, OUTER, INTERFACE.
Element size: `contact_size` within `contact_radius` of the axis near the top, growing
linearly with the distance from the contact zone at rate `growth` up to `far_size`;
in the film never more than film_thickness / film_layers (so the film is resolved
everywhere).

Far field (`structured_radius`, optional): beyond r = structured_radius the film and the plate
are meshed in structured layers (film_layers through the film, ceil(plate_thickness / far_size)
through the plate, quadrilaterals split into triangles). Their radial length starts at the film's
element and grows by the factor 1 + growth per column up to far_aspect * far_size, then stays.
There the plate only bends and carries its flexural wave, and the film rides on it. The
unstructured mesh would keep the lateral size at the through-thickness size out to the outer
radius: that is 10^5 - 10^6 unknowns where the contact is long and the plate wide.
Without it (None) the whole mesh is unstructured, as above.
"""
from __future__ import annotations

import contextlib

from dataclasses import dataclass, asdict

import numpy as np

FILM, PLATE = 1, 2
TOP, AXIS, BOTTOM, OUTER, INTERFACE = 10, 11, 12, 13, 14


@dataclass(frozen=True)
class MeshSettings:
    """Element sizes [m] and grading of the axisymmetric mesh."""
    contact_size: float          # element size in the contact zone
    contact_radius: float        # radius of the fine zone around the axis (about 1.5 a_max)
    far_size: float              # largest element size
    growth: float = 0.25         # size increase per unit distance from the fine zone
    film_layers: int = 2         # minimum number of elements through the film away from the contact
    order: int = 1               # geometric order of the Gmsh mesh (straight edges suffice here)
    structured_radius: float | None = None   # structured layers beyond this radius (module docstring)
    far_aspect: float = 8.0      # radial length / through-thickness size of the structured far-field elements

    def __post_init__(self):
        for name in ("contact_size", "contact_radius", "far_size", "growth"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"MeshSettings.{name} must be > 0, got {v!r}")
        if self.far_size < self.contact_size:
            raise ValueError(f"far_size ({self.far_size}) must be >= contact_size ({self.contact_size})")
        if self.film_layers < 1:
            raise ValueError(f"film_layers must be >= 1, got {self.film_layers}")
        if self.structured_radius is not None:
            if not (np.isfinite(self.structured_radius) and self.structured_radius > self.contact_radius):
                raise ValueError(f"MeshSettings.structured_radius must exceed contact_radius ({self.contact_radius}), "
                                 f"got {self.structured_radius!r}")
            if not (np.isfinite(self.far_aspect) and self.far_aspect >= 1):
                raise ValueError(f"MeshSettings.far_aspect must be >= 1, got {self.far_aspect!r}")

    def as_dict(self):
        return asdict(self)


def _physical_groups(gmsh, t1: float, t2: float, outer_radius: float, eps: float) -> None:
    """The physical groups of the synchronised model: the film and plate surfaces (FILM, PLATE) and the curves of
    TOP, INTERFACE, BOTTOM, AXIS and OUTER, told apart by their end points (within eps)."""
    surfaces = gmsh.model.getEntities(2)
    film_s = [s for _, s in surfaces if gmsh.model.occ.getCenterOfMass(2, s)[1] > -t1]
    plate_s = [s for _, s in surfaces if gmsh.model.occ.getCenterOfMass(2, s)[1] < -t1]
    gmsh.model.addPhysicalGroup(2, film_s, FILM, "film")
    gmsh.model.addPhysicalGroup(2, plate_s, PLATE, "plate")
    groups = {TOP: [], AXIS: [], BOTTOM: [], OUTER: [], INTERFACE: []}
    for _, c in gmsh.model.getEntities(1):
        ends = [gmsh.model.getValue(0, p, []) for _, p in gmsh.model.getBoundary([(1, c)], oriented=False)]
        (x0, y0, _), (x1, y1, _) = ends
        if abs(y0) < eps and abs(y1) < eps:
            groups[TOP].append(c)
        elif abs(y0 + t1) < eps and abs(y1 + t1) < eps:
            groups[INTERFACE].append(c)
        elif abs(y0 + t1 + t2) < eps and abs(y1 + t1 + t2) < eps:
            groups[BOTTOM].append(c)
        elif abs(x0) < eps and abs(x1) < eps:
            groups[AXIS].append(c)
        elif abs(x0 - outer_radius) < eps and abs(x1 - outer_radius) < eps:
            groups[OUTER].append(c)
    names = {TOP: "top", AXIS: "axis", BOTTOM: "bottom", OUTER: "outer", INTERFACE: "interface"}
    for tag, curves in groups.items():
        gmsh.model.addPhysicalGroup(1, curves, tag, names[tag])


def _size_fields(gmsh, t1: float, outer_radius: float, eps: float, settings: MeshSettings) -> None:
    """The background size field (module docstring): contact_size in the fine zone growing at `growth` up to
    far_size, at most film_thickness / film_layers in the film; the mesh sizes come from it alone."""
    s = settings
    film_size = max(s.contact_size, t1 / s.film_layers)
    field = gmsh.model.mesh.field
    dist = field.add("MathEval")
    # distance from the fine zone [0, contact_radius] x [-(t1 + contact_radius/2), 0]
    zf = t1 + 0.5 * s.contact_radius
    d_expr = f"Sqrt(Max(x - {s.contact_radius}, 0)^2 + Max(-{zf} - y, 0)^2)"
    field.setString(dist, "F", f"Min({s.far_size}, {s.contact_size} + {s.growth}*{d_expr})")
    film_field = field.add("Box")
    field.setNumber(film_field, "VIn", film_size)
    field.setNumber(film_field, "VOut", s.far_size)
    field.setNumber(film_field, "XMin", -1.0)
    field.setNumber(film_field, "XMax", outer_radius * 2)
    field.setNumber(film_field, "YMin", -t1 - eps)
    field.setNumber(film_field, "YMax", 1.0)
    both = field.add("Min")
    field.setNumbers(both, "FieldsList", [dist, film_field])
    field.setAsBackgroundMesh(both)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.Algorithm", 6)


def radial_columns(start: float, stop: float, first: float, ratio: float, largest: float) -> list[tuple[float, int, float]]:
    """The structured far field's radial segments over [start, stop]: [(end radius, columns, progression)]: a
    graded one whose columns grow from `first` by `ratio` until `largest`, then a uniform one of columns
    about `largest`; one segment where the graded columns already reach `stop`."""
    length = stop - start
    graded = int(np.ceil(np.log(largest / first) / np.log(ratio))) if largest > first else 0
    graded_length = first * (ratio ** graded - 1) / (ratio - 1) if graded else 0.0
    if graded_length >= length:
        n = max(1, int(np.ceil(np.log(1 + length * (ratio - 1) / first) / np.log(ratio))))
        return [(stop, n, ratio)]
    segments = [(start + graded_length, graded, ratio)] if graded else []
    return segments + [(stop, max(1, int(np.ceil((length - graded_length) / largest))), 1.0)]


def _structured_far_field(gmsh, t1: float, t2: float, outer_radius: float, eps: float, settings: MeshSettings,
                          breaks: list[tuple[float, int, float]]) -> None:
    """Transfinite layers in every surface beyond settings.structured_radius (module docstring): the radial
    curves of segment i get its columns (progression towards larger r), the vertical ones film_layers in the
    film and ceil(t2/far_size) in the plate."""
    s = settings
    plate_layers = max(1, int(np.ceil(t2 / s.far_size - 1e-9)))
    starts = [s.structured_radius] + [r for r, _, _ in breaks[:-1]]
    mesh = gmsh.model.mesh
    for _, c in gmsh.model.getEntities(1):
        lo, hi = gmsh.model.getParametrizationBounds(1, c)
        (x0, y0, _), (x1, y1, _) = (gmsh.model.getValue(1, c, [lo[0]]), gmsh.model.getValue(1, c, [hi[0]]))
        if abs(y0 - y1) < eps:                                   # radial curve
            for r0, (r1, n, q) in zip(starts, breaks):
                if min(x0, x1) > r0 - eps and max(x0, x1) < r1 + eps:
                    mesh.setTransfiniteCurve(c, n + 1, "Progression", q if x1 > x0 else 1 / q)
        elif min(x0, x1) > s.structured_radius - eps:           # vertical curve at or beyond structured_radius
            layers = s.film_layers if min(y0, y1) > -t1 - eps else plate_layers
            mesh.setTransfiniteCurve(c, layers + 1)
    for _, f in gmsh.model.getEntities(2):
        if gmsh.model.occ.getCenterOfMass(2, f)[0] > s.structured_radius:
            mesh.setTransfiniteSurface(f)


def build_gmsh_model(film_thickness: float, plate_thickness: float, outer_radius: float, settings: MeshSettings):
    """Create the Gmsh model (gmsh must be initialised); returns the gmsh module."""
    import gmsh
    if outer_radius <= settings.contact_radius:
        raise ValueError(f"outer_radius ({outer_radius}) must exceed the fine zone radius ({settings.contact_radius})")
    s = settings
    structured = s.structured_radius is not None and s.structured_radius < outer_radius
    gmsh.model.add("coated_plate")
    occ = gmsh.model.occ
    t1, t2 = film_thickness, plate_thickness
    breaks = []
    if structured:
        first = max(s.contact_size, t1 / s.film_layers)
        breaks = radial_columns(s.structured_radius, outer_radius, first, 1 + s.growth,
                                max(first, s.far_aspect * s.far_size))
    edges = [0.0, s.structured_radius] + [r for r, _, _ in breaks[:-1]] + [outer_radius] if structured \
        else [0.0, outer_radius]
    pieces = []
    for r0, r1 in zip(edges, edges[1:]):
        pieces += [(2, occ.addRectangle(r0, -t1, 0.0, r1 - r0, t1)), (2, occ.addRectangle(r0, -t1 - t2, 0.0, r1 - r0, t2))]
    occ.fragment(pieces[:1], pieces[1:])
    occ.synchronize()

    eps = 1e-9 * max(outer_radius, t1 + t2)
    _physical_groups(gmsh, t1, t2, outer_radius, eps)
    _size_fields(gmsh, t1, outer_radius, eps, settings)
    if structured:
        _structured_far_field(gmsh, t1, t2, outer_radius, eps, settings, breaks)
    gmsh.model.mesh.generate(2)
    gmsh.model.mesh.setOrder(settings.order)
    return gmsh


def create_mesh(film_thickness: float, plate_thickness: float, outer_radius: float, settings: MeshSettings,
                comm=None, msh_file: str | None = None):
    """dolfinx MeshData (mesh, cell_tags, facet_tags) of the coated plate; optionally also writes a .msh
    file that ParaView/Gmsh can open.

    `comm` (default MPI.COMM_SELF: a serial mesh, what sweeps use): the communicator the mesh is distributed
    over. Gmsh meshes on rank 0 of `comm` only (the same mesh as a serial run) and
    `dolfinx.io.gmsh.model_to_mesh(model, comm, 0, gdim=2)` partitions it; every rank of `comm` must call this.
    An error while meshing on rank 0 is raised on every rank (no rank is left waiting)."""
    import gmsh
    from mpi4py import MPI
    import dolfinx_solver  # noqa: F401  (must precede dolfinx)
    from dolfinx.io import gmsh as gmshio
    comm = comm or MPI.COMM_SELF
    if outer_radius <= settings.contact_radius:   # checked on every rank (build_gmsh_model runs on rank 0 only)
        raise ValueError(f"outer_radius ({outer_radius}) must exceed the fine zone radius ({settings.contact_radius})")
    root = comm.rank == 0
    with gmsh_session(active=root):
        error = None
        if root:
            try:
                build_gmsh_model(film_thickness, plate_thickness, outer_radius, settings)
                if msh_file:
                    gmsh.write(str(msh_file))
            except Exception as exc:  # noqa: BLE001  (re-raised below, on every rank)
                error = exc
        if comm.size > 1:
            failed = comm.bcast(None if error is None else f"{type(error).__name__}: {error}", root=0)
            if failed is not None and error is None:
                raise RuntimeError(f"meshing failed on rank 0 of the mesh communicator: {failed}")
        if error is not None:
            raise error
        return gmshio.model_to_mesh(gmsh.model if root else None, comm, 0, gdim=2)


@contextlib.contextmanager
def gmsh_session(active: bool = True):
    """A clean Gmsh model for the block: Gmsh initialised if it is not (and finalised after, then), quiet, any
    previous model removed before and the block's model removed after. active=False (an MPI rank that does not
    mesh): nothing."""
    import gmsh
    if not active:
        yield
        return
    initialised = gmsh.isInitialized()
    if not initialised:
        gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        if gmsh.model.list():
            gmsh.model.remove()
        yield
    finally:
        gmsh.model.remove()
        if not initialised:
            gmsh.finalize()


def quality_summary(mesh) -> dict:
    """Element count, smallest/largest edge length and worst aspect ratio (longest edge / inradius-based).

    For a distributed mesh: over the cells each rank owns, reduced over `mesh.comm` (the whole mesh's numbers)."""
    x = mesh.geometry.x[:, :2]
    # geometry dofs coincide with vertices for a P1 geometry
    dm = mesh.geometry.dofmaps[0]
    gd = dm.reshape(-1, dm.shape[1])[:, :3]
    comm = mesh.comm
    if comm.size > 1:
        from mpi4py import MPI
        gd = gd[:mesh.topology.index_map(mesh.topology.dim).size_local]      # owned cells only
        q = quality_summary_of(x[gd], 0)
        cells = comm.allreduce(q["cells"])
        return dict(cells=cells, vertices=int(mesh.geometry.index_map().size_global),
                    min_edge=comm.allreduce(q["min_edge"], op=MPI.MIN),
                    max_edge=comm.allreduce(q["max_edge"], op=MPI.MAX),
                    worst_aspect=comm.allreduce(q["worst_aspect"], op=MPI.MAX),
                    mean_aspect=comm.allreduce(q["mean_aspect"] * q["cells"]) / cells)
    return quality_summary_of(x[gd], int(x.shape[0]))


def quality_summary_of(p: np.ndarray, vertices: int) -> dict:
    """quality_summary of the triangles with vertex coordinates p (cells, 3, 2)."""
    if len(p) == 0:
        return dict(cells=0, vertices=vertices, min_edge=float("inf"), max_edge=0.0, worst_aspect=0.0,
                    mean_aspect=0.0)
    e = np.stack([np.linalg.norm(p[:, 1] - p[:, 0], axis=1), np.linalg.norm(p[:, 2] - p[:, 1], axis=1),
                  np.linalg.norm(p[:, 0] - p[:, 2], axis=1)], axis=1)
    a, b = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = 0.5 * np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    inradius = 2 * area / e.sum(axis=1)
    aspect = e.max(axis=1) / (2 * np.sqrt(3) * inradius)  # 1 for an equilateral triangle
    return dict(cells=int(len(p)), vertices=vertices, min_edge=float(e.min()), max_edge=float(e.max()),
                worst_aspect=float(aspect.max()), mean_aspect=float(aspect.mean()))


def write_xdmf(mesh_data, path) -> None:
    """Write the mesh with its cell and facet tags to XDMF (opens in ParaView)."""
    from dolfinx.io import XDMFFile
    msh = mesh_data.mesh
    msh.topology.create_connectivity(msh.topology.dim - 1, msh.topology.dim)
    with XDMFFile(msh.comm, str(path), "w") as f:
        f.write_mesh(msh)
        f.write_meshtags(mesh_data.cell_tags, msh.geometry)
        f.write_meshtags(mesh_data.facet_tags, msh.geometry)

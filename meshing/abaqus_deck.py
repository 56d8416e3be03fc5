"""The coated-plate models as Abaqus/CalculiX input decks (`.inp`), so that another code reruns our setup.

The deck carries the same model as the dolfinx runs (fem.static, fem.dynamic):

- geometry and mesh: the Gmsh model of `meshing` built with the same MeshSettings and outer radius
  as the dolfinx run, second order (6-node triangles, CAX6) for our P2 displacement or first order
  (CAX3) for P1. The linear mesh is the one dolfinx gets (Gmsh is deterministic), and the midside
  nodes of the straight-edged CAX6 are the P2 nodes: the same discrete space. Abaqus axisymmetric
  convention: x = r, y = z (the symmetry axis), node ordering counter-clockwise;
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

Two dialects, because the codes differ in a few places (each difference is a comment in the deck):

- "ccx" (CalculiX 2.20, runnable here): ccx expands axisymmetric elements into a 2 degree sector,
  so concentrated values (the point mass, printed reactions) are per 2 degrees: the deck writes
  m_s / 180 and total force = 180 x the printed reaction. The rigid body has a rotation node
  (ROT NODE), fixed. *FRICTION takes a stick slope. ccx prints no reaction at a rigid body's
  reference node: the deck also prints the total force on the rigid band's nodes and the contact
  pair's CF. Deck units mm, N, MPa (see UNITS: ccx's absolute Jacobian threshold). The static deck is
  cross-checked against dolfinx (verification/crosscheck_calculix.py); ccx 2.20 runs the rigid-sphere
  impact deck (`impact_deck`) but its contact force did not decelerate the rigid sphere there (the
  deck's comments). The impact cross-check uses `elastic_sphere_impact_deck` instead: the sphere an
  elastic CAX4 body (ElasticSphereDeck: E = 1000 E2, density such that its mass is m_s), its initial
  velocity through a nodal surface (*SURFACE, TYPE=NODE: ccx ignores it on CAX nodes otherwise), one
  decoupled C3D8 brick whose kinetic energy fixes the scale of ccx's energy-based impact rules (else
  they cut back the first contact increment, which *DYNAMIC, DIRECT turns into a stop), the slave
  surface the film top over the fine zone, the plate's axis probes as nodes and edge weights
  (`axis_probe`);
- "abaqus": concentrated values per full ring (2 pi), the total: m_s itself; no ROT NODE (DOF 6 of
  the reference node fixed), *FRICTION with mu only. Not run here (no Abaqus licence).

The nodes and elements are written by meshio (its Abaqus writer names a 6-node triangle CPE6 and a
4-node quad CAX4P: renamed to CAX6/CAX4); the rest of the deck is written around them.
`parse_deck` reads any deck back as keyword blocks (for tests and the runner).
"""
from __future__ import annotations

import math
import os
import tempfile
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from coatimpact.meshing import coated_plate as _plate_mesh   # the Gmsh model of the coated plate
from coatimpact.meshing.sizing import impact_discretisation, static_discretisation

FILM, PLATE = _plate_mesh.FILM, _plate_mesh.PLATE
TOP, AXIS, BOTTOM, OUTER, INTERFACE = (_plate_mesh.TOP, _plate_mesh.AXIS, _plate_mesh.BOTTOM, _plate_mesh.OUTER,
                                       _plate_mesh.INTERFACE)
FACET_SETS = {TOP: "TOP", AXIS: "AXIS", BOTTOM: "BOTTOM", OUTER: "OUTER", INTERFACE: "INTERFACE"}

#: ccx models an axisymmetric part as a 2 degree sector: a concentrated value of the sector times this is the ring's.
CCX_SECTOR_FACTOR = 180.0

DIALECTS = ("ccx", "abaqus")
MATERIALS = ("elastic", "neo-hooke")
CONTACT_LAWS = ("penalty", "hard")
CONTACT_TYPES = ("surface to surface", "node to surface")
RIGID_SHAPES = ("sphere", "paraboloid")

#: Unit systems of the deck: the factor that turns an SI value into the deck's. "mm" (mm, N, MPa, t/mm^3, s) is
#: Abaqus's usual system and keeps element volumes far above ccx's absolute Jacobian threshold (1e-20 in the
#: deck's units: in SI, the 2 degree sector of a 1 um element at the axis falls below it); forces stay in N.
UNITS = {"mm": dict(length=1e3, stress=1e-6, density=1e-12, mass=1e-3, time=1.0, force=1.0,
                    text="mm, N, MPa, t/mm^3, s"),
         "si": dict(length=1.0, stress=1.0, density=1.0, mass=1.0, time=1.0, force=1.0, text="m, N, Pa, kg/m^3, s")}


@dataclass(frozen=True)
class DeckOptions:
    """How the model is written (what the dolfinx settings do not say)."""
    dialect: str = "ccx"                    # "ccx" (CalculiX 2.20) or "abaqus" (module docstring)
    nlgeom: bool = False                    # *STEP, NLGEOM (finite strain); pair it with material="neo-hooke" in ccx
    material: str = "elastic"               # "elastic" (*ELASTIC) or "neo-hooke" (*HYPERELASTIC, NEO HOOKE)
    friction: float = 0.0                   # Coulomb mu; App. A1 uses 0.01 (0: frictionless, no *FRICTION)
    stick_slope: float | None = None        # ccx's *FRICTION stick slope [Pa/m]; None: the normal penalty slope
    contact: str = "penalty"                # "penalty" (pressure = k overclosure, ours) or "hard" (the paper's; ccx
                                            # 2.20 makes it a soft penalty: F(0.4 2h1) 14 % below ours at
                                            # R/2h1 = 30, E2/E1 = 15, h = 2h1/2.5)
    contact_type: str = "surface to surface"  # or "node to surface" (Abaqus; ccx 2.20 crashed on it, SIGSEGV)
    rigid_shape: str = "sphere"             # the rigid surface: "sphere" or "paraboloid" (z = r^2 / 2R)
    segment_factor: float = 0.25            # rigid-surface segment length / contact element size
    cap_factor: float = 1.0                 # rigid-surface radius / fine-zone radius (at most 0.95 R for a sphere)
    cap_density_factor: float = 1e-6        # density of the rigid band / rho_s (its mass is on the *MASS node)
    impact_time_factor: float = 1.3         # impact step length / the theory's contact duration t_t
    units: str = "mm"                       # UNITS: "mm" (mm, N, MPa, t/mm^3, s) or "si"
    field_output: bool = True               # *NODE FILE / *EL FILE (U, S, E) besides the printed sphere force

    def __post_init__(self):
        for name, value, allowed in (("dialect", self.dialect, DIALECTS), ("material", self.material, MATERIALS),
                                     ("contact", self.contact, CONTACT_LAWS),
                                     ("contact_type", self.contact_type, CONTACT_TYPES),
                                     ("rigid_shape", self.rigid_shape, RIGID_SHAPES),
                                     ("units", self.units, tuple(UNITS))):
            if value not in allowed:
                raise ValueError(f"DeckOptions.{name} must be one of {allowed}, got {value!r}")
        if self.friction < 0:
            raise ValueError(f"friction must be >= 0, got {self.friction}")
        if not (0 < self.segment_factor <= 1 and self.cap_factor > 0 and self.impact_time_factor > 0):
            raise ValueError("need 0 < segment_factor <= 1, cap_factor > 0, impact_time_factor > 0")

    @property
    def sector_factor(self) -> float:
        """Ring total / value in the deck for concentrated quantities (180 for ccx's 2 degree sector, 1 for Abaqus)."""
        return CCX_SECTOR_FACTOR if self.dialect == "ccx" else 1.0

    @property
    def scale(self) -> dict:
        """SI -> deck factors (UNITS)."""
        return UNITS[self.units]

    def as_dict(self):
        return asdict(self)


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


# ---------------------------------------------------------------------------------------------------------------
# the deck


@dataclass
class Deck:
    """A written deck: its text and what a runner needs to read the results (1-based Abaqus ids)."""
    text: str
    kind: str                 # "static" or "impact"
    options: DeckOptions
    ref_node: int             # the rigid sphere's reference node
    counts: dict              # nodes, elements per type, node/element sets and surfaces (sizes)
    model: dict               # the model's numbers (depth, increments, penalty, mesh settings, ...)

    def write(self, path) -> str:
        path = os.fspath(path)
        os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
        with open(path, "w") as fh:
            fh.write(self.text)
        return path


def _fmt(x: float) -> str:
    return f"{x:.10e}"


def _lines(values, per_line=8):
    vals = [str(v) for v in values]
    return [", ".join(vals[i:i + per_line]) for i in range(0, len(vals), per_line)]


def _mesh_block(mesh: PlateMesh, band_points, band_quads, extra_points, length: float = 1.0) -> tuple[str, dict]:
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


def _materials(case, opts: DeckOptions, sphere_density: float) -> list[str]:
    """*MATERIAL blocks of the film, the plate and the rigid band (in the deck's units)."""
    out = _layer_materials(case, opts)
    # the rigid band: any stiffness (the rigid body overrides it), a negligible density (the mass is on *MASS)
    S, D = opts.scale["stress"], opts.scale["density"]
    out += ["*MATERIAL, NAME=RIGID_BAND", "*ELASTIC", f"{_fmt(1e3 * case.plate_youngs_modulus * S)}, 0.3",
            "*DENSITY", _fmt(sphere_density * D)]
    return out


def _layer_materials(case, opts: DeckOptions) -> list[str]:
    """*MATERIAL blocks of the film and the plate (in the deck's units)."""
    S, D = opts.scale["stress"], opts.scale["density"]
    out = []
    for name, E, nu, rho in (("FILM", case.film_youngs_modulus, case.film_poisson_ratio, case.film_density),
                             ("PLATE", case.plate_youngs_modulus, case.plate_poisson_ratio, case.plate_density)):
        out += [f"*MATERIAL, NAME={name}"]
        if opts.material == "elastic":
            out += ["*ELASTIC", f"{_fmt(E * S)}, {nu}"]
        else:
            mu, K = E / (2 * (1 + nu)), E / (3 * (1 - 2 * nu))
            out += [f"** neo-Hooke (Abaqus form): C10 = mu/2, D1 = 2/K; mu = {mu:.6e} Pa, K = {K:.6e} Pa",
                    "*HYPERELASTIC, NEO HOOKE", f"{_fmt(mu / 2 * S)}, {_fmt(2 / (K * S))}"]
        out += ["*DENSITY", _fmt(rho * D)]
    return out


def _contact(case, opts: DeckOptions, penalty: float) -> list[str]:
    """Surface interaction and the contact pair (slave: film top, master: rigid surface); penalty in Pa/m."""
    k = opts.scale["stress"] / opts.scale["length"]
    out = ["*SURFACE INTERACTION, NAME=FILM_SPHERE"]
    if opts.contact == "penalty":
        out += [f"** penalty as in dolfinx: pressure = k * overclosure, k = {penalty:.6e} Pa/m",
                "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR", _fmt(penalty * k)]
    else:
        out += ["*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=HARD"]
    if opts.friction > 0:
        if opts.dialect == "ccx":
            slope = opts.stick_slope if opts.stick_slope is not None else penalty
            out += ["** ccx: mu, stick slope [Pa/m] (Abaqus: mu only, tangential penalty)", "*FRICTION",
                    f"{opts.friction}, {_fmt(slope * k)}"]
        else:
            out += ["*FRICTION", f"{opts.friction}"]
    pair = opts.contact_type.upper()
    out += [f"*CONTACT PAIR, INTERACTION=FILM_SPHERE, TYPE={pair}", "TOP_SURFACE, SPHERE_SURFACE"]
    return out


@dataclass(frozen=True)
class DeckSpec:
    """What a deck models, as the dolfinx run has it: the kind ("static": the final depth and load_steps;
    "impact": time_step, total_time and the HHT alpha), the mesh (mesh_settings, outer_radius and the element order),
    the contact penalty (penalty_factor E1'/h), the supports (fixed_bottom; None: fixed for "static", free for
    "impact") and a title for the heading."""
    kind: str
    mesh_settings: object
    outer_radius: float
    order: int = 2
    penalty_factor: float = 100.0
    depth: float | None = None
    load_steps: int = 8
    time_step: float | None = None
    total_time: float | None = None
    alpha: float = -0.05
    fixed_bottom: bool | None = None
    title: str = ""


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


def _concentrated(opts: DeckOptions) -> str:
    """What a concentrated value (the point mass, a printed reaction) of the deck is: the ring total, or its 2 degree
    sector in ccx."""
    return "ring total / 180 (the 2 degree sector)" if opts.dialect == "ccx" else "ring total (2 pi)"


def _heading(case, spec: DeckSpec, opts: DeckOptions) -> list[str]:
    """*HEADING and the comments that record the case, the mesh and the options (SI)."""
    kind, title, order, U, kappa = spec.kind, spec.title, spec.order, opts.scale, _concentrated(opts)
    mesh_settings, outer_radius = spec.mesh_settings, spec.outer_radius
    return ["*HEADING", f"coatimpact {kind} deck ({opts.dialect}): {title or 'coated plate, rigid sphere'}",
            f"** Axisymmetric (x = r, y = z), units {U['text']}. Written by meshing/abaqus_deck.py (coatimpact export).",
            f"** case (SI): {case.as_dict()}",
            f"** mesh (SI): {mesh_settings.as_dict()}, outer radius {outer_radius:.6e} m, element order {order}",
            f"** options: {opts.as_dict()}",
            f"** concentrated values (point mass, printed reactions) are the {kappa}"]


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
    L += _contact(case, opts, penalty)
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
            "*BOUNDARY", f"REFNODE, 2, 2, {_fmt(-depth * U['length'])}"]


def _impact_step(case, spec: DeckSpec, opts: DeckOptions, ref: int, mass_element: int, model: dict) -> list[str]:
    """The sphere's point mass (element `mass_element` on the reference node) and initial velocity, and the implicit
    HHT step of an impact deck; adds the step's numbers to `model`."""
    nl, U, sector, kappa = _nlgeom(opts), opts.scale, opts.sector_factor, _concentrated(opts)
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
                  "*MASS, ELSET=SPHERE_MASS", _fmt(mass * U["mass"])]
    if opts.dialect == "ccx":
        step_lines += ["** ccx 2.20: an initial velocity on axisymmetric nodes needs them declared as a",
                       "** nodal surface (*SURFACE, TYPE=NODE); here that surface makes ccx stop (the rigid",
                       "** body's MPC and an SPC on the axis node), so the velocity is given to the reference",
                       "** node, on which the band's nodes depend. Measured with ccx 2.20: this deck runs, but",
                       "** the contact force does not decelerate the sphere (see",
                       "** verification/crosscheck_calculix.py); the static decks are the cross-checked ones."]
    vel = -v0 * U["length"] / U["time"]
    step_lines += ["*INITIAL CONDITIONS, TYPE=VELOCITY", f"SPHERE_NODES, 2, {_fmt(vel)}",
                   f"REFNODE, 2, {_fmt(vel)}"]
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
    block, ids = _mesh_block(mesh, band_pts, band_quads, extra, U["length"])
    ref, rot = ids["extra_node0"] + 1, ids["extra_node0"] + 2
    e_next = ids["band_elem0"] + len(band_quads) + 1
    penalty = spec.penalty_factor * case.film_effective_modulus / spec.mesh_settings.contact_size
    L = _heading(case, spec, opts)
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


def _order(degree: int) -> int:
    """Element order of the deck for the dolfinx Lagrange degree: P1 -> CAX3, P2 -> CAX6 (no cubic CAX exists)."""
    if degree not in (1, 2):
        raise ValueError(f"the deck has CAX3 (P1) or CAX6 (P2) elements; degree {degree} has no Abaqus counterpart")
    return degree


def static_deck(case, settings, opts: DeckOptions = DeckOptions()) -> Deck:
    """The static indentation of fem.static.solve_indentation(case, settings) as a deck (`settings`: its
    fem.static.StaticSettings)."""
    s = settings
    grid = static_discretisation(case, s)
    spec = DeckSpec("static", grid.mesh, grid.outer_radius, order=_order(s.degree),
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
    spec = DeckSpec("impact", ms, outer, order=_order(s.degree), penalty_factor=s.penalty_factor, time_step=dt,
                    total_time=total, alpha=s.alpha, fixed_bottom=s.fixed_bottom,
                    title=f"impact, V0 = {case.impact_velocity} m/s")
    return build_deck(case, spec, opts)


# ---------------------------------------------------------------------------------------------------------------
# reading a deck back


def parse_deck(text: str) -> list[tuple[str, dict, list[list[str]]]]:
    """The keyword blocks of a deck: [(KEYWORD, {PARAM: value or None}, [data line fields]), ...], comments
    (**) skipped, keywords and parameter names upper-cased."""
    blocks = []
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            parts = [p.strip() for p in line[1:].split(",")]
            params = {}
            for p in parts[1:]:
                if not p:
                    continue
                k, _, v = p.partition("=")
                params[k.strip().upper()] = v.strip() if _ else None
            blocks.append((parts[0].upper(), params, []))
        elif blocks:
            blocks[-1][2].append([f.strip() for f in line.split(",") if f.strip()])
    return blocks


def deck_counts(blocks) -> dict:
    """Node and element counts, node/element set and surface sizes of parsed blocks (sets by explicit ids or,
    for element surfaces, by entries)."""
    nodes, elements, nsets, elsets, surfaces = 0, {}, {}, {}, {}
    for key, params, data in blocks:
        if key == "NODE":
            nodes += len(data)
        elif key == "ELEMENT":
            t = params.get("TYPE")
            elements[t] = elements.get(t, 0) + len(data)
            if "ELSET" in params:
                elsets[params["ELSET"]] = elsets.get(params["ELSET"], 0) + len(data)
        elif key == "NSET":
            nsets[params["NSET"]] = nsets.get(params["NSET"], 0) + sum(len(d) for d in data)
        elif key == "ELSET":
            elsets[params["ELSET"]] = elsets.get(params["ELSET"], 0) + sum(len(d) for d in data)
        elif key == "SURFACE":
            surfaces[params["NAME"]] = len(data)
    return dict(nodes=nodes, elements=elements, nsets=nsets, elsets=elsets, surfaces=surfaces)


# ---------------------------------------------------------------------------------------------------------------
# the impact cross-check deck: an elastic sphere (ccx 2.20)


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
             "*MATERIAL, NAME=SPHERE", "*ELASTIC", f"{_fmt(modulus * U['stress'])}, {sd.poisson_ratio}",
             "*DENSITY", _fmt(density * U["density"]),
             "*MATERIAL, NAME=BRICK", "*ELASTIC", f"{_fmt(case.plate_youngs_modulus * U['stress'])}, 0.3",
             "*DENSITY", _fmt(brick_density * U["density"])]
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
    out += [f"{node0 + i + 1}, {_fmt(L * (x0 + side * a))}, {_fmt(L * side * b)}, {_fmt(L * side * c)}"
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
         "*NSET, NSET=SPHERE_AXIS", *_lines(s0 + parts.sphere.axis),
         "*NSET, NSET=AXIS_PROBE", *_lines(probe_nodes)]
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
         "*INITIAL CONDITIONS, TYPE=VELOCITY", f"SPHERE_NODES, 2, {_fmt(-vel)}", f"BRICK_NODES, 1, {_fmt(vel)}"]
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
    plate = plate_mesh(case.film_thickness, case.plate_thickness, outer, ms, order=_order(settings.degree))
    parts = _ImpactParts(case, ms, outer, sphere_deck, opts, plate, sphere)
    block, ids = _mesh_block(plate, sphere.points, sphere.quads, np.zeros((0, 2)), opts.scale["length"])
    probes = _impact_probes(parts)
    penalty = settings.penalty_factor * case.film_effective_modulus / h
    spec = DeckSpec("impact", ms, outer, order=_order(settings.degree), penalty_factor=settings.penalty_factor,
                    time_step=dt, total_time=total, alpha=settings.alpha, fixed_bottom=False,
                    title=f"impact of an elastic sphere, V0 = {case.impact_velocity} m/s")
    materials, numbers = _sphere_material(parts)
    node0, element = ids["band_node0"] + len(sphere.points), ids["band_elem0"] + len(sphere.quads) + 1
    L = _heading(case, spec, opts) + [f"** sphere deck: {sphere_deck.as_dict()}", block.rstrip("\n")]
    L += _brick_lines(parts, node0, element) + _impact_sets(parts, ids, probes) + _layer_materials(case, opts)
    L += materials + ["*SOLID SECTION, ELSET=FILM, MATERIAL=FILM", "*SOLID SECTION, ELSET=PLATE, MATERIAL=PLATE",
                      "*SOLID SECTION, ELSET=SPHERE, MATERIAL=SPHERE", "*SOLID SECTION, ELSET=BRICK, MATERIAL=BRICK"]
    L += _contact(case, opts, penalty) + _elastic_impact_step(parts, dt, total, settings.alpha)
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

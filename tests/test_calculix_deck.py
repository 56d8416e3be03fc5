"""The CalculiX/Abaqus deck writers (coatimpact.calculix) and the ccx .dat reader, without ccx.

The deck must carry the dolfinx model: the same mesh (node, element, set counts and coordinates against
the dolfinx P2 space on the same Gmsh mesh), the materials, the penalty, the load. ccx itself runs under
`make crosscheck-calculix` (verification/crosscheck_calculix.py, with its Hertz check).
"""

import numpy as np
import pytest

import gmsh  # noqa: F401  (a missing FEM stack fails the run; it never skips)

from coatimpact.calculix.deck import impact_deck, static_deck
from coatimpact.calculix.mesh import AXIS, BOTTOM, FILM, PLATE, TOP, PlateMesh, axis_probe, rigid_band
from coatimpact.calculix.options import CCX_SECTOR_FACTOR, DeckOptions
from coatimpact.calculix.parse import deck_counts, parse_deck
from coatimpact.calculix.sphere_deck import ElasticSphereDeck, elastic_sphere_impact_deck
from coatimpact.calculix.sphere_mesh import revolved_volume, sphere_mesh
from coatimpact.calibration.cases import static_case
from coatimpact.fem.static import StaticSettings
from coatimpact.meshing import coated_plate as _plate_mesh
from coatimpact.meshing.sizing import Level, static_discretisation

pytestmark = pytest.mark.fem

CASE = static_case(15, 30)                                   # E2/E1 = 15, R/2h1 = 30
SETTINGS = StaticSettings(contact_size=CASE.film_thickness / 2.5)
GRID = static_discretisation(CASE, SETTINGS)                 # the mesh both the deck and solve_indentation get


@pytest.fixture(scope="module")
def deck():
    return static_deck(CASE, SETTINGS, DeckOptions())


@pytest.fixture(scope="module")
def blocks(deck):
    return parse_deck(deck.text)


def block(blocks, key, **params):
    """The data of the blocks with this keyword (and parameters), concatenated."""
    rows = []
    for k, p, data in blocks:
        if k == key and all(p.get(a.upper()) == v for a, v in params.items()):
            rows += data
    return rows


@pytest.fixture(scope="module")
def dolfinx_mesh():
    """The dolfinx side: the P2 node coordinates, cell count and facet-node counts of solve_indentation's mesh."""
    from mpi4py import MPI
    import dolfinx_solver  # noqa: F401
    from dolfinx import fem
    md = _plate_mesh.create_mesh(CASE.film_thickness, CASE.plate_thickness, GRID.outer_radius, GRID.mesh,
                                 comm=MPI.COMM_SELF)
    V = fem.functionspace(md.mesh, ("Lagrange", SETTINGS.degree))
    fdim = md.mesh.topology.dim - 1
    nodes = {name: len(fem.locate_dofs_topological(V, fdim, md.facet_tags.find(tag)))
             for name, tag in (("AXIS", AXIS), ("BOTTOM", BOTTOM), ("TOP", TOP))}
    return dict(x=V.tabulate_dof_coordinates()[:, :2], cells=md.mesh.topology.index_map(2).size_local,
                film=len(md.cell_tags.find(FILM)), plate=len(md.cell_tags.find(PLATE)), nodes=nodes,
                top_facets=len(md.facet_tags.find(TOP)))


def test_deck_mesh_is_the_dolfinx_mesh(deck, blocks, dolfinx_mesh):
    c = deck_counts(blocks)
    d = dolfinx_mesh
    assert c["elements"]["CAX6"] == d["cells"]
    assert c["elsets"]["FILM"] == d["film"] and c["elsets"]["PLATE"] == d["plate"]
    assert deck.counts["nodes_plate"] == len(d["x"])
    # all nodes: the plate's P2 nodes, the rigid band's two rows, the reference and rotation nodes
    assert c["nodes"] == len(d["x"]) + c["nsets"]["SPHERE_NODES"] + 2
    for name, n in d["nodes"].items():
        assert c["nsets"][name] == n, name
    assert c["surfaces"]["TOP_SURFACE"] == d["top_facets"] == deck.counts["top_faces"]
    # the same coordinates (the deck is in mm)
    x = np.array([[float(v) for v in row[1:3]] for row in block(blocks, "NODE")])[:deck.counts["nodes_plate"]] / 1e3
    key = lambda a: np.round(a / CASE.film_thickness, 6)  # noqa: E731
    got, want = key(x), key(d["x"])
    assert np.array_equal(got[np.lexsort(got.T)], want[np.lexsort(want.T)])


def test_deck_parses_with_meshio(deck, tmp_path):
    import meshio
    from meshio.abaqus import _abaqus
    path = deck.write(tmp_path / "static.inp")
    names = {"CAX6": "triangle6", "CAX4": "quad", "CAX3": "triangle"}
    added = [k for k in names if k not in _abaqus.abaqus_to_meshio_type]
    _abaqus.abaqus_to_meshio_type.update({k: names[k] for k in added})
    try:
        m = meshio.read(path, file_format="abaqus")
    finally:
        for k in added:
            del _abaqus.abaqus_to_meshio_type[k]
    assert len(m.points) == deck.counts["nodes"]
    sizes = {b.type: len(b.data) for b in m.cells}
    assert sizes == {"triangle6": deck.counts["elements"]["CAX6"], "quad": deck.counts["elements"]["CAX4"]}
    assert len(m.point_sets["AXIS"]) == deck.counts["nsets"]["AXIS"]


def test_elements_counter_clockwise(blocks):
    nodes = {int(r[0]): (float(r[1]), float(r[2])) for r in block(blocks, "NODE")}
    for etype in ("CAX6", "CAX4"):
        conn = np.array([[int(v) for v in r[1:4]] for r in block(blocks, "ELEMENT", type=etype)])
        p = np.array([[nodes[n] for n in row] for row in conn])
        area2 = ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                 - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
        assert np.all(area2 > 0), etype


def test_deck_model_data(deck, blocks):
    """Materials (MPa), penalty (MPa/mm), boundary conditions and the displacement control (mm)."""
    mats = [(p["NAME"], i) for i, (k, p, _) in enumerate(blocks) if k == "MATERIAL"]
    assert [n for n, _ in mats] == ["FILM", "PLATE", "RIGID_BAND"]
    film_elastic = blocks[mats[0][1] + 1]
    assert film_elastic[0] == "ELASTIC"
    assert float(film_elastic[2][0][0]) == pytest.approx(CASE.film_youngs_modulus * 1e-6)
    assert float(film_elastic[2][0][1]) == pytest.approx(CASE.film_poisson_ratio)
    assert float(blocks[mats[1][1] + 1][2][0][0]) == pytest.approx(CASE.plate_youngs_modulus * 1e-6)
    k = SETTINGS.penalty_factor * CASE.film_effective_modulus / SETTINGS.contact_size
    assert float(block(blocks, "SURFACE BEHAVIOR")[0][0]) == pytest.approx(k * 1e-9)
    assert block(blocks, "CONTACT PAIR") == [["TOP_SURFACE", "SPHERE_SURFACE"]]
    assert not block(blocks, "FRICTION")
    bcs = block(blocks, "BOUNDARY")
    assert ["AXIS", "1", "1", "0.0"] in bcs and ["BOTTOM", "1", "2", "0.0"] in bcs
    assert not any(r[0] == "OUTER" for r in bcs)
    depth = SETTINGS.max_depth_ratio * CASE.film_thickness
    ref = [r for r in bcs if r[:3] == ["REFNODE", "2", "2"]]
    assert len(ref) == 1 and float(ref[0][3]) == pytest.approx(-depth * 1e3)
    assert block(blocks, "STATIC") == [[f"{1 / SETTINGS.load_steps:.10g}", "1.0"]]
    assert deck.model["depths"][-1] == pytest.approx(depth)
    assert any(k == "RIGID BODY" and p.get("REF NODE") == str(deck.ref_node) for k, p, _ in blocks)


def test_options_friction_nlgeom_neo_hooke():
    b = parse_deck(static_deck(CASE, SETTINGS, DeckOptions(friction=0.01, nlgeom=True, material="neo-hooke")).text)
    assert float(block(b, "FRICTION")[0][0]) == 0.01
    assert any(k == "STEP" and "NLGEOM" in p for k, p, _ in b)
    nh = block(b, "HYPERELASTIC")
    E, nu = CASE.film_youngs_modulus, CASE.film_poisson_ratio
    mu, K = E / (2 * (1 + nu)), E / (3 * (1 - 2 * nu))
    assert float(nh[0][0]) == pytest.approx(mu / 2 * 1e-6) and float(nh[0][1]) == pytest.approx(2 / (K * 1e-6))
    abq = parse_deck(static_deck(CASE, SETTINGS, DeckOptions(friction=0.01, dialect="abaqus")).text)
    assert block(abq, "FRICTION") == [["0.01"]]                 # Abaqus: mu only
    assert not any(k == "NSET" and p["NSET"] == "ROTNODE" for k, p, _ in abq)


def test_linear_elements():
    from mpi4py import MPI
    import dolfinx_solver  # noqa: F401
    d = static_deck(CASE, StaticSettings(contact_size=CASE.film_thickness / 2.5, degree=1))
    md = _plate_mesh.create_mesh(CASE.film_thickness, CASE.plate_thickness, GRID.outer_radius, GRID.mesh,
                                 comm=MPI.COMM_SELF)
    assert d.counts["elements"]["CAX3"] == md.mesh.topology.index_map(2).size_local
    assert d.counts["nodes_plate"] == md.mesh.topology.index_map(0).size_local


def test_rigid_band_on_the_surface():
    R = 1e-3
    for shape, f in (("sphere", lambda r: R - np.sqrt(R**2 - r**2)), ("paraboloid", lambda r: r**2 / (2 * R))):
        pts, quads = rigid_band(R, 0.3e-3, 5e-6, 0.0, shape)
        n = len(quads) + 1
        lower = pts[:n]
        assert lower[0, 0] == 0 and lower[-1, 0] == pytest.approx(0.3e-3)
        assert np.allclose(lower[:, 1], f(lower[:, 0]), atol=1e-15)
        seg = np.linalg.norm(np.diff(lower, axis=0), axis=1)
        assert seg.max() <= 5e-6 * 1.001


def test_impact_deck():
    from coatimpact.analytic.case import table_a1_case
    from coatimpact.fem.dynamic import DynamicSettings
    case = table_a1_case(0.3e-3, 54.398)
    s = DynamicSettings(contact_size=case.film_thickness / 2.5, steps_per_contact=50)
    for dialect, factor in (("ccx", CCX_SECTOR_FACTOR), ("abaqus", 1.0)):
        d = impact_deck(case, s, DeckOptions(dialect=dialect))
        b = parse_deck(d.text)
        assert float(block(b, "MASS")[0][0]) == pytest.approx(case.sphere_mass / factor * 1e-3)   # tonnes
        assert d.counts["elements"]["MASS"] == 1
        dt, total = (float(v) for v in block(b, "DYNAMIC")[0])
        assert dt == pytest.approx(d.model["time_step"]) and total >= 1.3 * dt * 50 * 0.99
        assert ["REFNODE", "2", f"{-case.impact_velocity * 1e3:.10e}"] in block(b, "INITIAL CONDITIONS")
        bcs = block(b, "BOUNDARY")
        assert ["OUTER", "1", "2", "0.0"] in bcs and not any(r[0] == "BOTTOM" for r in bcs)


DAT = """
 displacements (vx,vy,vz) for set REFNODE and time  0.5000000E+00

      3433  0.000000E+00 -2.000000E-02  0.000000E+00

 total force (fx,fy,fz) for set SPHERE_NODES and time  0.5000000E+00

        4.238430E-02 -7.141785E-01  6.775523E-18

 total force (fx,fy,fz) for set BOTTOM and time  0.5000000E+00

       -3.858945E-01  7.141785E-01 -3.678071E-16

 statistics for slave set TOP_SURFACE, master set SPHERE_SURFACE and time  0.5000000E+00

   total surface force (fx,fy,fz) and moment about the origin (mx,my,mz)

    4.238430E-02 -7.141785E-01  6.775523E-18  3.3E-22 -8.8E-23 -1.1E-05

   center of gravity and mean normal

    6.910838E-05 -2.611323E-05  1.462381E-23 -3.408272E-01  9.325815E-01 -1.228383E-17
"""


def test_dat_reader_and_scaling():
    from coatimpact.calculix.parse import parse_dat
    from coatimpact.calculix.results import static_curve
    from coatimpact.calculix.run import CcxRun
    dat = parse_dat(DAT)
    run = CcxRun("x", None, 0.0, dat, 1, 1)

    class Fake:
        model = dict(scale=dict(length=1e3, force=1.0), sector_factor=CCX_SECTOR_FACTOR)

    c = static_curve(run, Fake)
    assert c["depth"] == pytest.approx([2e-5])                      # mm -> m
    assert c["force"] == pytest.approx([180 * 0.7141785])           # the 2 degree sector -> the ring
    assert c["force_bottom"] == pytest.approx(c["force"]) and c["force_cf"] == pytest.approx(c["force"])


def test_cli_export(tmp_path, capsys):
    from conftest import LAMBDA06_OPTIONS
    from coatimpact.cli import main
    out = tmp_path / "deck" / "static.inp"
    assert main(["export", *LAMBDA06_OPTIONS, "--kind", "static", "--out", str(out),
                 "--contact-size", "4e-5"]) == 0
    text = out.read_text()
    assert "*CONTACT PAIR" in text and "TYPE=CAX6" in text
    assert "wrote" in capsys.readouterr().out
    assert main(["export", *LAMBDA06_OPTIONS, "--kind", "static", "--out", str(out), "--friction", "-1"]) == 2


# --- the impact deck with an elastic sphere (the ccx impact cross-check) ------------------------------------------



def _impact_setup(v0=8.6, level=Level(4, 25), **fields):
    """A coarse Fig. 12 impact (E1 = 6 GPa, 2h1 = 0.1 mm, 2h2 = 0.6 mm, R = 0.9 mm) and its dolfinx settings."""
    from coatimpact.verification.crosscheck_compare import impact_case, impact_settings
    case = impact_case(v0)
    s = impact_settings(case, level)
    return case, (replace_settings(s, **fields) if fields else s)


def replace_settings(s, **fields):
    from dataclasses import replace
    return replace(s, **fields)


@pytest.fixture(scope="module")
def impact():
    case, s = _impact_setup()
    d = elastic_sphere_impact_deck(case, s)
    return case, s, d, parse_deck(d.text)


def _nodes(blocks):
    return {int(r[0]): np.array([float(v) for v in r[1:]]) for r in block(blocks, "NODE")}


def _material_value(blocks, name, key):
    i = next(i for i, (k, p, _) in enumerate(blocks) if k == "MATERIAL" and p["NAME"] == name)
    j = next(j for j in range(i + 1, len(blocks)) if blocks[j][0] == key)
    return [float(v) for v in blocks[j][2][0]]


def test_impact_deck_sphere_mass_is_the_case_mass(impact):
    """The deck's sphere (its CAX4 elements revolved, times the deck's density) weighs m_s; the mesh is a sphere."""
    case, _, d, b = impact
    nodes = _nodes(b)
    quads = np.array([[int(v) for v in r[1:5]] for r in block(b, "ELEMENT", type="CAX4")])
    volume = 0.0
    for q in quads:                                   # each quad as two triangles: 2 pi A r_centroid (Pappus)
        p = np.array([nodes[n][:2] for n in q]) / 1e3
        for tri in (p[[0, 1, 2]], p[[0, 2, 3]]):
            area = 0.5 * ((tri[1, 0] - tri[0, 0]) * (tri[2, 1] - tri[0, 1])
                          - (tri[2, 0] - tri[0, 0]) * (tri[1, 1] - tri[0, 1]))
            assert area > 0
            volume += 2 * np.pi * area * tri[:, 0].mean()
    density = _material_value(b, "SPHERE", "DENSITY")[0] * 1e12          # t/mm^3 -> kg/m^3
    assert density * volume == pytest.approx(case.sphere_mass, rel=1e-9)
    # an inscribed polygon of chords <= far_factor R: each face lies within R (1 - cos(theta/2)) of the sphere
    sag = 3 * ElasticSphereDeck().far_factor**2 / 8
    assert volume == pytest.approx(4 / 3 * np.pi * case.sphere_radius**3, rel=sag)
    assert _material_value(b, "SPHERE", "ELASTIC")[0] == pytest.approx(1e3 * case.plate_youngs_modulus * 1e-6)


def test_impact_deck_initial_velocity_through_a_nodal_surface(impact):
    case, _, d, b = impact
    ic = block(b, "INITIAL CONDITIONS", type="VELOCITY")
    assert ["SPHERE_NODES", "2", f"{-case.impact_velocity * 1e3:.10e}"] in ic
    assert any(k == "SURFACE" and p.get("TYPE") == "NODE" and data == [["SPHERE_NODES"]] for k, p, data in b)
    sphere_nodes = {int(v) for r in block(b, "NSET", nset="SPHERE_NODES") for v in r}
    used = {int(v) for r in block(b, "ELEMENT", type="CAX4") for v in r[1:]}
    assert used == sphere_nodes


def test_impact_deck_brick_is_decoupled(impact):
    """The C3D8 brick shares no node with another element, has no support, no contact, and carries much more
    kinetic energy than the sphere's 2 degree sector."""
    case, _, d, b = impact
    brick = [int(v) for v in block(b, "ELEMENT", type="C3D8")[0][1:]]
    others = {int(v) for t in ("CAX6", "CAX4") for r in block(b, "ELEMENT", type=t) for v in r[1:]}
    assert len(set(brick)) == 8 and not set(brick) & others
    assert not any(r[0] in ("BRICK_NODES", *map(str, brick)) for r in block(b, "BOUNDARY"))
    names = {r[0] for k, p, data in b if k == "SURFACE" for r in data}
    assert "BRICK" not in names and not {str(n) for n in brick} & names
    nodes = _nodes(b)
    x = np.array([nodes[n] for n in brick]) / 1e3
    assert x[:, 0].min() > 1.5 * d.model["outer_radius"]                     # far from the model
    volume = np.prod(x.max(axis=0) - x.min(axis=0))
    v_brick = float(next(r for r in block(b, "INITIAL CONDITIONS") if r[0] == "BRICK_NODES")[2]) / 1e3
    brick_energy = 0.5 * _material_value(b, "BRICK", "DENSITY")[0] * 1e12 * volume * v_brick**2
    sphere_energy = 0.5 * case.sphere_mass / CCX_SECTOR_FACTOR * case.impact_velocity**2
    assert brick_energy > 1e3 * sphere_energy


def test_impact_deck_same_mesh_and_time_step_as_solve_impact(impact):
    """The dt of the *DYNAMIC step and the CAX6 count are those of fem.dynamic's Impact for the same settings."""
    from coatimpact.runs.solve import setup_impact
    case, s, d, b = impact
    imp = setup_impact(case, s)
    dt, total = (float(v) for v in block(b, "DYNAMIC")[0])
    assert dt == pytest.approx(imp.dt, rel=1e-9)
    assert total / dt == pytest.approx(round(total / dt), abs=1e-6)
    assert d.counts["elements"]["CAX6"] == imp.problem.mesh.topology.index_map(2).size_local
    assert any(k == "DYNAMIC" and "DIRECT" in p and float(p["ALPHA"]) == s.alpha for k, p, _ in b)
    k = s.penalty_factor * case.film_effective_modulus / s.contact_size
    assert float(block(b, "SURFACE BEHAVIOR")[0][0]) == pytest.approx(k * 1e-9)


def test_impact_deck_refuses_what_it_does_not_model():
    case, s = _impact_setup()
    for fields in (dict(kinematics="neo-hookean"), dict(friction=0.01), dict(fixed_bottom=True)):
        with pytest.raises(ValueError, match="elastic-sphere impact deck"):
            elastic_sphere_impact_deck(case, replace_settings(s, **fields))
    with pytest.raises(ValueError, match="brick_energy_factor"):
        ElasticSphereDeck(brick_energy_factor=0)


def test_sphere_mesh_and_revolved_volume():
    R = 1e-3
    m = sphere_mesh(R, 0.2e-3, 5e-6, R / 8)
    assert np.allclose(m.points[m.centre], [0, R])
    assert np.all(np.abs(m.points[m.axis, 0]) < 1e-15)
    # the contact faces lie on the sphere's lower arc, r <= the cap radius
    face_nodes = np.array([m.quads[e][[int(f[1]) - 1, int(f[1]) % 4]] for e, f in m.faces]).ravel()
    p = m.points[face_nodes]
    assert np.allclose(np.hypot(p[:, 0], p[:, 1] - R), R) and p[:, 0].max() == pytest.approx(0.2e-3)
    # a rectangle a <= r <= b, 0 <= z <= h revolved: pi (b^2 - a^2) h
    pts = np.array([[1.0, 0.0], [3.0, 0.0], [3.0, 2.0], [1.0, 2.0]])
    assert revolved_volume(pts, np.array([[0, 1, 2, 3]])) == pytest.approx(np.pi * (9 - 1) * 2)
    assert revolved_volume(m.points, m.quads) == pytest.approx(4 / 3 * np.pi * R**3, rel=3 / 8 / 8**2)


def test_sphere_mesh_all_quadrilaterals_where_blossom_leaves_a_triangle():
    """Design 07 of the validation set: Blossom's recombination of its sphere leaves a triangle; the subdivided mesh of
    twice the sizes is all quadrilaterals, still a sphere (its revolved volume) with its contact faces on the arc."""
    from dataclasses import replace
    from coatimpact.analytic.case import CoatedPlateCase
    from coatimpact.analytic.validation_set import frozen_set
    from coatimpact.verification.studies.validation import settings_for
    frozen = frozen_set()
    point = next(p for p in frozen["points"] if p["label"] == "design 07")
    case = CoatedPlateCase(**point["case"])
    settings = replace(settings_for(case, (2, 100), frozen["fem"]), gap="sphere")
    deck = elastic_sphere_impact_deck(case, settings, ElasticSphereDeck(total_time=1e-3))
    assert deck.counts["elements"]["CAX4"] > 0 and deck.counts["sphere_faces"] > 0
    R = case.sphere_radius
    m = sphere_mesh(R, 0.2 * R, R / 200, R / 8)
    assert revolved_volume(m.points, m.quads) == pytest.approx(4 / 3 * np.pi * R**3, rel=3 / 8 / 8**2)


def test_axis_probe_is_the_edge_interpolation():
    """On a P2 axis (corner, midside, corner, ...) the weights reproduce a quadratic in z exactly."""
    z = np.array([0.0, -0.5, -1.0, -1.75, -2.5, -2.75, -3.0])
    pts = np.column_stack([np.zeros_like(z), z])
    mesh = PlateMesh(pts, np.zeros((0, 6), dtype=int), np.zeros(0), {"AXIS": np.arange(len(z))})
    for zq in (0.0, -0.3, -1.0, -2.2, -3.0):
        nodes, w = axis_probe(mesh, zq)
        u = 2 * z**2 - z + 1
        assert w.sum() == pytest.approx(1.0)
        assert u[nodes] @ w == pytest.approx(2 * zq**2 - zq + 1)
    with pytest.raises(ValueError, match="outside the axis"):
        axis_probe(mesh, 0.1)


IMPACT_DAT = """
 displacements (vx,vy,vz) for set SPHERE_CENTRE and time  0.1000000E-06

        7  0.000000E+00 -1.000000E-03  0.000000E+00

 velocities (vx,vy,vz) for set SPHERE_CENTRE and time  0.1000000E-06

        7  0.000000E+00 -8.000000E+03  0.000000E+00

 displacements (vx,vy,vz) for set AXIS_PROBE and time  0.1000000E-06

         1  0.000000E+00 -2.000000E-04  0.000000E+00
         2  0.000000E+00 -4.000000E-04  0.000000E+00

 statistics for slave set TOP_SURFACE, master set SPHERE_SURFACE and time  0.1000000E-06

   total surface force (fx,fy,fz) and moment about the origin (mx,my,mz)

    1.000000E-03 -5.000000E-02  0.000000E+00  0.0E+00  0.0E+00  0.0E+00
"""


def test_impact_history_reader():
    """Signs (s, v_s downwards positive; u_z as printed), units (mm -> m) and the sector (x 180), t = 0 prepended."""
    from coatimpact.calculix.parse import parse_dat
    from coatimpact.calculix.results import impact_history
    from coatimpact.calculix.run import CcxRun

    class Fake:
        model = dict(scale=dict(length=1e3, time=1.0, force=1.0), sector_factor=CCX_SECTOR_FACTOR, velocity=8.6,
                     sphere_mass=1e-5, sphere_centre=7,
                     probes=dict(top=([1], [1.0]), interface=([2], [1.0]), midplane=([1, 2], [0.25, 0.75])))

    h = impact_history(CcxRun("x", None, 0.0, parse_dat(IMPACT_DAT), 1, 1), Fake)
    assert h["t"] == pytest.approx([0.0, 1e-7])
    assert h["sphere_displacement"] == pytest.approx([0.0, 1e-6])
    assert h["sphere_velocity"] == pytest.approx([8.6, 8.0])
    assert h["midplane_displacement_axis"] == pytest.approx([0.0, -(0.25 * 2e-7 + 0.75 * 4e-7)])
    assert h["contact_force"] == pytest.approx([0.0, 180 * 0.05])


@pytest.mark.full
def test_ccx_impact_short_run(tmp_path):
    """ccx runs the deck: a coarse V0 = 8.6 m/s impact on a small plate for 8 increments; the sphere is pressed
    (force > 0) and decelerated, by the impulse of the printed force (momentum balance of the sphere, to the
    increments' trapezoid rule)."""
    from coatimpact.calculix.results import impact_history
    from coatimpact.calculix.run import ccx_command, run_ccx
    if ccx_command() is None:
        pytest.skip("ccx not installed (apt-get install -y calculix-ccx)")
    case, s = _impact_setup(outer_radius=1.5e-3)
    dt = elastic_sphere_impact_deck(case, s).model["time_step"]
    d = elastic_sphere_impact_deck(case, s, ElasticSphereDeck(total_time=8 * dt))
    h = impact_history(run_ccx(d, tmp_path, "impact"), d)
    assert len(h["t"]) == 9 and h["contact_force"][-1] > 0
    impulse = np.trapezoid(h["contact_force"], h["t"])
    dv = case.impact_velocity - h["sphere_velocity"][-1]
    assert dv > 0
    assert case.sphere_mass * dv == pytest.approx(impulse, rel=0.1)


def test_impact_differences_and_verdicts():
    """Relative differences for d_m, t_t, F_m, absolute for e, against the stated targets (F_m: none)."""
    from coatimpact.verification.crosscheck_compare import (IMPACT_DEPTH_RTOL, IMPACT_RESTITUTION_ATOL,
                                                             impact_differences)
    ours = dict(max_depth_plate=1e-5, contact_duration=6e-6, restitution=0.5, max_force=30.0)
    ccx = dict(max_depth_plate=1e-5 * (1 + 2 * IMPACT_DEPTH_RTOL), contact_duration=6e-6 * 0.995,
               restitution=0.5 - 0.8 * IMPACT_RESTITUTION_ATOL, max_force=33.0)
    d = impact_differences(ccx, ours)
    assert d["d_m"][0] == pytest.approx(2 * IMPACT_DEPTH_RTOL) and d["d_m"][2] is False
    assert d["t_t"][0] == pytest.approx(-0.005) and d["t_t"][2] is True
    assert d["e"][0] == pytest.approx(-0.8 * IMPACT_RESTITUTION_ATOL) and d["e"][2] is True
    assert d["F_m"] == (pytest.approx(0.1), None, None)

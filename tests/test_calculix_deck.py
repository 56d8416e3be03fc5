"""The CalculiX/Abaqus deck writer (meshing.abaqus_deck) and the ccx .dat reader, without ccx.

The deck must carry the dolfinx model: the same mesh (node, element, set counts and coordinates against
the dolfinx P2 space on the same Gmsh mesh), the materials, the penalty, the load. ccx itself runs under
`make crosscheck-calculix` (verification/crosscheck_calculix.py, with its Hertz check).
"""

import numpy as np
import pytest

import gmsh  # noqa: E402,F401  (a missing FEM stack fails the run; it never skips)

from coatimpact.calibration.cases import static_case  # noqa: E402
from coatimpact.meshing.abaqus_deck import (AXIS, BOTTOM, CCX_SECTOR_FACTOR, FILM, PLATE, TOP, DeckOptions,  # noqa: E402
                                 deck_counts, impact_deck, parse_deck, rigid_band, static_deck)
from coatimpact.meshing.abaqus_deck import _plate_mesh  # noqa: E402  (meshing.coated_plate)
from coatimpact.fem.static import StaticSettings  # noqa: E402

pytestmark = pytest.mark.fem

CASE = static_case(15, 30)                                   # E2/E1 = 15, R/2h1 = 30
SETTINGS = StaticSettings(contact_size=CASE.film_thickness / 2.5)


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
    md = _plate_mesh.create_mesh(CASE.film_thickness, CASE.plate_thickness, SETTINGS.outer_radius,
                                 SETTINGS.mesh_settings(CASE), comm=MPI.COMM_SELF)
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
    md = _plate_mesh.create_mesh(CASE.film_thickness, CASE.plate_thickness, SETTINGS.outer_radius,
                                 SETTINGS.mesh_settings(CASE), comm=MPI.COMM_SELF)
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
    from coatimpact.verification.crosscheck_calculix import CcxRun, parse_dat, static_curve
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

"""The structured far field of the impact mesh (meshing.coated_plate, structured_radius): its layers and columns,
and an impact on it against the same impact on the unstructured mesh."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (must precede dolfinx; a missing FEM stack fails the run)

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.validation_set import frozen_set
from coatimpact.meshing.coated_plate import MeshSettings, create_mesh, radial_columns
from coatimpact.meshing.sizing import impact_discretisation


def test_radial_columns_fill_the_span_growing_then_uniform():
    start, stop, first, ratio, largest = 0.01, 0.5, 5e-5, 1.3, 4e-3
    segments = radial_columns(start, stop, first, ratio, largest)
    assert segments[-1][0] == stop and len(segments) == 2
    (r_graded, n_graded, q), (_, n_uniform, q_uniform) = segments
    assert q == ratio and q_uniform == 1.0
    assert r_graded - start == pytest.approx(first * (ratio ** n_graded - 1) / (ratio - 1), rel=1e-12)
    assert first * ratio ** (n_graded - 1) < largest <= first * ratio ** n_graded      # the last graded column
    assert (stop - r_graded) / n_uniform <= largest
    short = radial_columns(start, start + 1e-3, first, ratio, largest)                 # never reaches `largest`
    assert len(short) == 1 and short[0][0] == start + 1e-3


def structured_case():
    """Design 02 of the validation set (a short contact, a plate 9 contact radii wide: cheap)."""
    point = next(p for p in frozen_set()["points"] if p["label"] == "design 02")
    return CoatedPlateCase(**point["case"])


def test_far_field_layers_and_boundaries():
    t1, t2, outer = 1e-4, 1e-3, 0.2
    ms = MeshSettings(contact_size=1e-5, contact_radius=2e-4, far_size=t2 / 4, growth=0.3, structured_radius=6e-3)
    md = create_mesh(t1, t2, outer, ms)
    x = md.mesh.geometry.x
    cells = md.mesh.geometry.dofmaps[0][:, :3]
    centre = x[cells].mean(axis=1)
    far = centre[:, 0] > 0.05
    # through the thickness at r > structured_radius: film_layers in the film, 2h2/far_size in the plate (nodes at
    # the layer boundaries only)
    levels = np.unique(np.round(x[x[:, 0] > 0.05, 1] / 1e-9)) * 1e-9      # ascending, bottom to top
    assert len(levels) == 4 + ms.film_layers + 1
    assert np.allclose(np.diff(levels)[:4], t2 / 4, rtol=1e-6) and np.allclose(np.diff(levels)[4:], t1 / 2, rtol=1e-6)
    # radial lengths there at most far_aspect * far_size; the whole mesh far below the unstructured one's
    edges = np.abs(x[cells][:, [0, 1, 2], 0] - x[cells][:, [1, 2, 0], 0]).max(axis=1)
    assert edges[far].max() <= ms.far_aspect * ms.far_size * (1 + 1e-9)
    unstructured = create_mesh(t1, t2, outer, dataclasses.replace(ms, structured_radius=None))
    assert len(cells) < 0.25 * unstructured.mesh.topology.index_map(2).size_local
    # the top surface still runs from the axis to the outer radius
    top = md.facet_tags.find(10)
    fx = md.mesh.geometry.x
    md.mesh.topology.create_connectivity(1, 0)
    verts = md.mesh.topology.connectivity(1, 0)
    length = sum(abs(fx[verts.links(f)[0], 0] - fx[verts.links(f)[1], 0]) for f in top)
    assert length == pytest.approx(outer, rel=1e-9)


def test_impact_on_the_structured_far_field_matches_the_unstructured_mesh():
    """The same impact (design 02, coarse level) on the structured far field and on the unstructured mesh of the
    same through-thickness sizes: within 0.5 % in d_m, t_t, F_m and 0.002 in e. The bound is that of the far field's
    own discretisation: doubling its layers moves F_m by about 0.3 % (measured at the validation set's points)."""
    from coatimpact.fem.dynamic import solve_impact
    from coatimpact.verification.studies.validation import settings_for
    case = structured_case()
    fem = frozen_set()["fem"]
    settings = settings_for(case, (4, 50), fem)
    grid = impact_discretisation(case, settings)
    assert grid.mesh.structured_radius is not None and grid.mesh.structured_radius < grid.outer_radius
    unstructured = dataclasses.replace(grid, mesh=dataclasses.replace(grid.mesh, structured_radius=None))
    a, b = (solve_impact(case, settings, g).scalars for g in (grid, unstructured))
    for q in ("max_depth_plate", "contact_duration", "max_force"):
        assert a[q] == pytest.approx(b[q], rel=5e-3), q
    assert a["restitution"] == pytest.approx(b["restitution"], abs=2e-3)

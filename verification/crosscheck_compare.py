"""The comparisons of the CalculiX cross-check: one point's F(delta) in ccx and dolfinx, the Hertz deck, one impact.

- `compare`: the static deck of (case, settings, opts) (coatimpact.calculix.deck.static_deck: the same Gmsh mesh,
  CAX6 = our P2, the same penalty law and load steps as fem.static.solve_indentation) in ccx beside dolfinx's
  solve_indentation(case, settings), at every load step;
- `hertz_check`: a rigid sphere on a thick homogeneous block (`hertz_case`) in ccx and dolfinx against Hertz's
  F = 4/3 E1' R^1/2 delta^3/2 (analytic.contact.hertz_force), to HERTZ_RTOL;
- `compare_impact_case`: fem.dynamic.solve_impact first, then the elastic-sphere ccx deck of the same case and
  settings (coatimpact.calculix.sphere_deck.elastic_sphere_impact_deck) over the dolfinx run's time span; both
  histories through fem.impact_scalars.impact_scalars, their differences against the targets (`impact_differences`:
  d_m and t_t within IMPACT_DEPTH_RTOL and IMPACT_DURATION_RTOL, e within IMPACT_RESTITUTION_ATOL, F_m stated);
  `compare_impact` at the Fig. 12 case (`impact_case`, `impact_settings`), `validation_corners` the validation set's
  points it also runs at.

The tolerances of the verdicts are this module's; the report (verification.crosscheck_report) states them.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from coatimpact.calculix.results import impact_history, static_curve
from coatimpact.calculix.run import run_ccx

#: tolerances of the verdicts
SMALL_STRAIN_RTOL = 0.02      # ccx vs dolfinx, small strain, at every load step
HERTZ_RTOL = 0.01             # ccx vs Hertz at the Hertz deck's final depth
IMPACT_DEPTH_RTOL = 0.01      # impact: ccx vs dolfinx, d_m (relative)
IMPACT_DURATION_RTOL = 0.01   # impact: t_t (relative)
IMPACT_RESTITUTION_ATOL = 0.005  # impact: e (absolute)
#: the impact runs' absolute Newton tolerance / F_c(0.4 2h1) (fem.dynamic.DynamicSettings.newton_atol_factor): at
#: dt = t_t/50, V0 = 0.86 m/s the default 1e-12 lies below the condensed contact Newton's round-off floor (~1e-8 N:
#: the step did not converge); 1e-9 x 284 N bounds the residual to ~3e-7 N, ~1e-7 of F_m, far below the 1 % targets
IMPACT_NEWTON_ATOL_FACTOR = 1e-9


def dolfinx_curve(case, settings) -> dict:
    """dolfinx's F(delta) of solve_indentation(case, settings) (runs.solve.run_indentation) with its wall time [s],
    mesh cells, dofs and step solver."""
    from coatimpact.runs.solve import run_indentation
    t0 = time.perf_counter()
    r = run_indentation(case, settings)
    return dict(depth=r.depth, force=r.force_contact, force_reaction=r.force_reaction, seconds=time.perf_counter() - t0,
                cells=r.mesh_info["cells"], dofs=r.dofs, solver=r.mesh_info["solver"])


def compare(case, settings, opts, workdir, name, reuse: bool = False) -> dict:
    """One point: the ccx deck of (case, settings, opts) and dolfinx's solve_indentation(case, settings)."""
    from coatimpact.calculix.deck import static_deck
    deck = static_deck(case, settings, opts)
    run = run_ccx(deck, workdir, name, reuse=reuse)
    c = static_curve(run, deck)
    d = dolfinx_curve(case, settings)
    # the deck's load steps; dolfinx may have inserted bisection steps between them
    k = [int(np.argmin(np.abs(d["depth"] - x))) for x in c["depth"]]
    if not np.allclose(d["depth"][k], c["depth"], rtol=1e-6, atol=0):
        raise RuntimeError(f"{name}: the load steps differ (ccx {c['depth']}, dolfinx {d['depth']})")
    f_dolfinx = d["force"][k]
    diff = c["force"] / f_dolfinx - 1
    return dict(name=name, case=case, settings=settings, options=opts, deck_counts=deck.counts, deck_model=deck.model,
                depth=c["depth"], force_ccx=c["force"], force_dolfinx=f_dolfinx, difference=diff,
                same_mesh=bool(deck.counts["elements"].get("CAX6", deck.counts["elements"].get("CAX3")) == d["cells"]),
                ccx_self_check=float(np.nanmax(np.abs(np.r_[c["force_bottom"], c["force_cf"]] /
                                                      np.r_[c["force"], c["force"]] - 1))),
                ccx_seconds=run.seconds, ccx_increments=run.increments, ccx_iterations=run.iterations,
                dolfinx_seconds=d["seconds"], dolfinx_cells=d["cells"], dolfinx_dofs=d["dofs"],
                dolfinx_solver=d["solver"])


def hertz_case(radius_ratio: float = 20.0, depth_ratio: float = 0.01, block_factor: float = 250.0):
    """A rigid sphere on a thick homogeneous block: film and plate both E1 = 4 GPa, nu = 0.21; R = radius_ratio 2h1,
    block thickness block_factor * a_max (a_max = sqrt(2 R delta_max)), outer radius 3x that. Returns
    (case, StaticSettings). block_factor = 250 makes the block thick against the contact (a/H <= 1/250, H the
    block thickness), so that Hertz, the half-space's law, is the reference; what the finite block and the mesh
    still add to Hertz is measured, not assumed: dolfinx solves the same block (the report's 'dolfinx / Hertz - 1'
    column), beside ccx."""
    from coatimpact.calibration.cases import FILM_MODULUS, FILM_THICKNESS, static_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.meshing.sizing import hertz_check_contact_size, window_radius
    base = static_case(1.0, radius_ratio)
    a_max = window_radius(base, depth_ratio)
    case = base.with_(plate_thickness=block_factor * a_max - FILM_THICKNESS, plate_youngs_modulus=FILM_MODULUS)
    # the forces are ~0.25 N: an absolute residual tolerance of 1e-7 F_c(delta_max) (the default 1e-9 lies
    # below the finite-strain-capable solvers' round-off floor here) still bounds F to 1e-6
    s = StaticSettings(max_depth_ratio=depth_ratio, load_steps=4,
                       contact_size=hertz_check_contact_size(base, depth_ratio), outer_radius=3 * block_factor * a_max,
                       gap="sphere", residual_atol_factor=1e-7)
    return case, s


def hertz_check(workdir, name="hertz", reuse: bool = False) -> dict:
    from coatimpact.analytic.contact import hertz_force
    from coatimpact.calculix.deck import static_deck
    from coatimpact.calculix.options import DeckOptions
    case, s = hertz_case()
    deck = static_deck(case, s, DeckOptions(rigid_shape="sphere", field_output=False))
    run = run_ccx(deck, workdir, name, reuse=reuse)
    c = static_curve(run, deck)
    d = dolfinx_curve(case, s)
    fh = hertz_force(case, c["depth"])
    return dict(case=case, settings=s, depth=c["depth"], force_ccx=c["force"], force_dolfinx=d["force"], hertz=fh,
                diff_ccx=c["force"] / fh - 1, diff_dolfinx=d["force"] / fh - 1, ccx_seconds=run.seconds,
                dolfinx_seconds=d["seconds"], deck_counts=deck.counts,
                a_over_R=math.sqrt(2 * case.sphere_radius * c["depth"][-1]) / case.sphere_radius,
                passed=bool(abs(c["force"][-1] / fh[-1] - 1) <= HERTZ_RTOL))



# ---------------------------------------------------------------------------------------------------------------
# the impact: an elastic sphere in ccx beside solve_impact's rigid sphere, on the same mesh and time step


def impact_case(v0: float):
    """The Fig. 12 case (E1 = 6 GPa, E2 = 72 GPa, 2h1 = 0.1 mm, 2h2 = 0.6 mm, R = 0.9 mm) at V0 [m/s]."""
    from coatimpact.verification.studies.fig12 import fig12_case
    return fig12_case(v0)


def impact_settings(case, level):
    """solve_impact's settings of the cross-check: small strain, the sphere gap (the ccx sphere is a sphere), mesh,
    fine zone and time step by meshing.sizing.contact_fields at `level` (a meshing.sizing.Level), the Newton
    residual's absolute part IMPACT_NEWTON_ATOL_FACTOR x F_c(0.4 2h1)."""
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.meshing.sizing import contact_fields
    return DynamicSettings(gap="sphere", newton_atol_factor=IMPACT_NEWTON_ATOL_FACTOR, **contact_fields(case, level))


def sphere_compliance_effect(case, sphere_deck) -> float:
    """The elastic sphere's own effect on d_m, estimated by Hertz's impact of two elastic bodies (Johnson, Contact
    Mechanics, 1985, Sec. 11.4: d_m = (15 m V0^2 / (16 E* R^1/2))^(2/5), 1/E* = 1/E1' + 1/Es'): d_m(elastic
    sphere) / d_m(rigid sphere) - 1 = (1 + E1'/Es')^(2/5) - 1, E' = E/(1 - nu^2)."""
    e_film = case.film_effective_modulus
    e_sphere = sphere_deck.modulus_factor * case.plate_youngs_modulus / (1 - sphere_deck.poisson_ratio ** 2)
    return (1 + e_film / e_sphere) ** 0.4 - 1


#: the impact scalars compared: (key of ImpactScalars, label, unit factor, unit, target, "rel" or "abs")
IMPACT_SCALARS = (("max_depth_plate", "d_m", 1e6, "um", IMPACT_DEPTH_RTOL, "rel"),
                  ("contact_duration", "t_t", 1e6, "us", IMPACT_DURATION_RTOL, "rel"),
                  ("restitution", "e", 1.0, "", IMPACT_RESTITUTION_ATOL, "abs"),
                  ("max_force", "F_m", 1.0, "N", None, "rel"))


def impact_differences(ccx: dict, ours: dict) -> dict:
    """{label: (difference, target or None, within or None)} of IMPACT_SCALARS: relative (ccx/ours - 1) or absolute
    (ccx - ours) as each row says; F_m has no target (stated)."""
    out = {}
    for key, label, _, _, target, kind in IMPACT_SCALARS:
        d = ccx[key] / ours[key] - 1 if kind == "rel" else ccx[key] - ours[key]
        out[label] = (float(d), target, None if target is None else bool(abs(d) <= target))
    return out


def dolfinx_impact(case, settings):
    """solve_impact(case, settings) on one thread and its wall time [s] (mesh included)."""
    from coatimpact.runs.solve import run_impact
    t0 = time.perf_counter()
    run = run_impact(case, settings)
    return run, time.perf_counter() - t0


def compare_impact(v0: float, level, workdir, sphere_deck=None, reuse: bool = False) -> dict:
    """One impact of the Fig. 12 case at V0 (`impact_case`, `impact_settings` at `level`): `compare_impact_case`."""
    case = impact_case(v0)
    return dict(compare_impact_case(case, impact_settings(case, level), f"impact_V{v0:g}", workdir, sphere_deck,
                                    reuse), v0=v0, level=tuple(level))


def compare_impact_case(case, settings, name: str, workdir, sphere_deck=None, reuse: bool = False) -> dict:
    """One impact: solve_impact first (its end time is the ccx step's length, so both codes run the same time span
    in the same increments), then the elastic-sphere ccx deck of the same case and settings; the scalars of both by
    fem.impact_scalars.impact_scalars."""
    from dataclasses import replace
    from coatimpact.calculix.sphere_deck import ElasticSphereDeck, elastic_sphere_impact_deck
    from coatimpact.fem.impact_scalars import impact_scalars
    ours, seconds = dolfinx_impact(case, settings)
    sd = replace(sphere_deck or ElasticSphereDeck(), total_time=float(ours.history["t"][-1]))
    deck = elastic_sphere_impact_deck(case, settings, sd)
    run = run_ccx(deck, workdir, name, reuse=reuse)
    h = impact_history(run, deck)
    ccx = impact_scalars(h, case).as_dict()
    mine = ours.scalars
    return dict(name=name, case=case, settings=settings, sphere_deck=sd,
                ccx=ccx, dolfinx=mine, differences=impact_differences(ccx, mine),
                same_mesh=bool(deck.counts["elements"].get("CAX6") == ours.info["mesh"]["cells"]),
                same_time_step=bool(math.isclose(deck.model["time_step"], ours.info["dt"], rel_tol=1e-12)),
                dt=ours.info["dt"], increments_dolfinx=len(ours.history["t"]) - 1, ccx_seconds=run.seconds,
                ccx_increments=run.increments, ccx_iterations=run.iterations, dolfinx_seconds=seconds,
                deck_counts=deck.counts, deck_model={k: v for k, v in deck.model.items() if k != "probes"},
                compliance=sphere_compliance_effect(case, sd), regime=ours.info["theory"]["regime"],
                history_ccx=h, history_dolfinx={k: ours.history[k] for k in h if k in ours.history})


#: The validation set's descriptors whose extremes (the design points at the smallest and largest value) are the
#: corner points the impact cross-check runs (`validation_corners`).
CORNER_DESCRIPTORS = ("modulus_ratio", "radius_ratio", "dissipation_factor")


def validation_corners(frozen: dict) -> list[dict]:
    """The design points of the frozen set at the smallest and largest value of each of CORNER_DESCRIPTORS, each
    once, in that order."""
    design = [p for p in frozen["points"] if p["part"] == "design"]
    out = []
    for key in CORNER_DESCRIPTORS:
        for p in (min(design, key=lambda q: q["descriptors"][key]), max(design, key=lambda q: q["descriptors"][key])):
            if p not in out:
                out.append(p)
    return out


#: The FEM spread table (analytic.fem_spread.DEFAULT_TABLE), written by `crosscheck-calculix --validation --promote`.
SPREAD_TABLE = Path(__file__).resolve().parents[1] / "analytic" / "data" / "fem_spread.json"
#: The cross-check's scalar of each quantity of analytic.fem_spread (d_m: the depth into the plate's surface).
SPREAD_FIELDS = {"contact_duration": "contact_duration", "restitution": "restitution",
                 "max_depth": "max_depth_plate", "max_force": "max_force"}


def spread_table(corners: list, ccx: str, ccx_version: str) -> dict:
    """The validation corners' impacts in the schema of analytic.fem_spread: at each, both codes' scalars (SI) and
    their spread (Eq. M2), with the case, its descriptors, the level and the settings that ran."""
    from coatimpact.analytic.fem_spread import spread_of
    from coatimpact.runs.provenance import code_revision
    points = []
    for r in corners:
        ccx_values = {q: float(r["ccx"][f]) for q, f in SPREAD_FIELDS.items()}
        ours = {q: float(r["dolfinx"][f]) for q, f in SPREAD_FIELDS.items()}
        points.append(dict(label=r["label"], case=asdict(r["case"]), descriptors=r["descriptors"],
                           level=list(r["level"]), gap=r["settings"].gap, dt=r["dt"],
                           mesh_cells=r["deck_counts"]["elements"].get("CAX6"), same_mesh=r["same_mesh"],
                           same_time_step=r["same_time_step"], ccx=ccx_values, dolfinx=ours,
                           spread=spread_of(ccx_values, ours)))
    return dict(description=f"the FEM's code-to-code spread: CalculiX ({ccx_version}) against dolfinx on the same "
                            f"mesh, time step and sphere gap at {len(points)} corner points of the frozen validation "
                            "set",
                provenance=dict(code_revision=code_revision(), ccx=ccx, ccx_version=ccx_version,
                                command="coatimpact crosscheck-calculix --validation --promote"),
                points=points)

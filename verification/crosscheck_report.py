"""The report of the CalculiX cross-check (report.md): the tables, the verdicts and the settings of the comparisons.

`write_report` writes the sections of the comparisons that ran (verification.crosscheck_compare): the two codes
and the one discrete model they solve, small strain (F at every load step, the verdict per point against
SMALL_STRAIN_RTOL and where the two contact models differ), finite strain (stated, not judged), the Hertz deck, the
impact (the scalars of IMPACT_SCALARS in both codes with their verdicts), the validation set's corners (the
FEM-to-FEM spread beside the unified model's error there), the wall times of both codes side by side, and the
settings of every run.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from coatimpact.calculix.options import CCX_SECTOR_FACTOR
from .crosscheck_compare import (CORNER_DESCRIPTORS, HERTZ_RTOL, IMPACT_DEPTH_RTOL, IMPACT_DURATION_RTOL,
                                 IMPACT_RESTITUTION_ATOL, IMPACT_SCALARS, SMALL_STRAIN_RTOL, impact_case)


def _settings_line(s) -> str:
    h = s.contact_size or "None (2h1/10)"
    return (f"{s.kinematics} kinematics, {s.gap} gap, P{s.degree}, contact element {h} m, "
            f"penalty {s.penalty_factor:g} E1'/h, {s.load_steps} load steps to delta = {s.max_depth_ratio} 2h1, "
            f"outer radius {s.outer_radius} m")


def _table(rows, runs_label) -> list[str]:
    out = [f"| point (R/2h1, E2/E1) | {runs_label} | delta/2h1 | F ccx [N] | F dolfinx [N] | difference |",
           "|---|---|---|---|---|---|"]
    for r in rows:
        t1 = r["case"].film_thickness
        for k in range(len(r["depth"])):
            out.append(f"| ({r['case'].radius_ratio:g}, {r['case'].modulus_ratio:g}) | {r['label']} | "
                       f"{r['depth'][k] / t1:.3f} | {r['force_ccx'][k]:.5g} | {r['force_dolfinx'][k]:.5g} | "
                       f"{100 * r['difference'][k]:+.2f} % |")
    return out


def _intro_lines(meta: dict, static: list = ()) -> list[str]:
    """The report's heading: the two codes and the one discrete model they solve (the static one's, with the
    penalty of the `static` comparisons' settings, when there are any)."""
    head = ["# CalculiX beside dolfinx: static indentation and impact", "",
            f"ccx {meta['ccx_version']} ({meta['ccx']}), one thread; dolfinx (fem.static.solve_indentation, "
            "fem.dynamic.solve_impact), one thread. Written by "
            "`make crosscheck-calculix` (verification/crosscheck_calculix.py; the impact part with IMPACT=1); decks "
            "in `decks/`.", ""]
    if not static:
        return head
    penalty = " or ".join(sorted({f"{r['settings'].penalty_factor:g}" for r in static}))
    return head + [
            "Static indentation: both codes solve the same discrete model: the same Gmsh mesh (CAX6 = our P2 triangles; node and element "
            f"counts checked below), the same penalty law (pressure = k overclosure, k = {penalty} E1'/h: ccx *SURFACE "
            "BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR), the same load steps (ccx: *STATIC, DIRECT, fixed increments), "
            "bottom fixed, axis u_r = 0. ccx: surface-to-surface contact, slave the film top, master a rigid band "
            "(*RIGID BODY) whose lower edge is the sphere (or the paraboloid z = r^2/2R); deck units mm, N, MPa; the "
            f"total force is {CCX_SECTOR_FACTOR:g} x ccx's printed (sector) force on the rigid band. F dolfinx is the "
            "contact integral.", ""]


def _small_strain_lines(small: list) -> list[str]:
    """The small-strain comparisons: F at every load step, the verdict per point against SMALL_STRAIN_RTOL, and
    where the two contact models differ, with a/R per point."""
    L = []
    worst = max(float(np.max(np.abs(r["difference"]))) for r in small)
    L += ["## Small strain", "",
          f"ccx *ELASTIC without NLGEOM; dolfinx \"small\" kinematics. Tolerance {100 * SMALL_STRAIN_RTOL:g} % at "
          "every load step.", ""]
    L += _table(small, "rigid surface / dolfinx gap")
    L += ["", "| point | surface | largest \\|difference\\| | verdict | ccx time [s] | ccx increments / iterations | "
              "dolfinx time [s] | triangles (ccx = dolfinx) | ccx self-check |", "|---|---|---|---|---|---|---|---|---|"]
    for r in small:
        m = float(np.max(np.abs(r["difference"])))
        L.append(f"| ({r['case'].radius_ratio:g}, {r['case'].modulus_ratio:g}) | {r['label']} | {100 * m:.2f} % | "
                 f"{'within' if m <= SMALL_STRAIN_RTOL else 'OUTSIDE'} {100 * SMALL_STRAIN_RTOL:g} % | "
                 f"{r['ccx_seconds']:.0f} | {r['ccx_increments']} / {r['ccx_iterations']} | "
                 f"{r['dolfinx_seconds']:.1f} | {r['dolfinx_cells']} ({'same' if r['same_mesh'] else 'DIFFERENT'}) | "
                 f"{100 * r['ccx_self_check']:.1e} % |")
    n_in = sum(float(np.max(np.abs(r["difference"]))) <= SMALL_STRAIN_RTOL for r in small)
    L += ["", f"{n_in} of {len(small)} comparisons within {100 * SMALL_STRAIN_RTOL:g} %; the largest difference "
              f"is {100 * worst:.2f} %. The same mesh in both codes: "
              f"{'yes, at every point' if all(r['same_mesh'] for r in small) else 'NO (see the table)'}.", "",
          "ccx self-check: the largest relative difference between the force on the rigid band, the plate "
          "bottom's total reaction and the contact pair's total force (CF), over the steps.", "",
          "Where the two models differ: ccx's contact search works on the deformed surface (x + u) and presses "
          "along the rigid surface's normal, also without NLGEOM; dolfinx's small-strain contact takes the "
          "reference radius and a vertical force (fem.contact.penetration). That difference grows with a/R "
          "(a the contact radius), given per point below; the finite-strain section compares the two codes "
          "with the same contact kinematics.", ""]
    L += ["| point | a/R at delta_max (sqrt(2 R delta)/R) |", "|---|---|"]
    seen = set()
    for r in small:
        c = r["case"]
        if (c.radius_ratio, c.modulus_ratio) in seen:
            continue
        seen.add((c.radius_ratio, c.modulus_ratio))
        L.append(f"| ({c.radius_ratio:g}, {c.modulus_ratio:g}) | "
                 f"{math.sqrt(2 * c.sphere_radius * r['depth'][-1]) / c.sphere_radius:.3f} |")
    return L


def _finite_strain_lines(finite: list, small: list) -> list[str]:
    """The finite-strain comparisons (stated, not judged), and the first load step of each beside its
    small-strain comparison with the sphere."""
    L = []
    L += ["", "## Finite strain (stated, not judged)", "",
          "ccx NLGEOM with *HYPERELASTIC, NEO HOOKE (Abaqus's form, C10 = mu/2, D1 = 2/K); dolfinx "
          "\"neo-hookean\" (mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2) with the sphere gap on the current "
          "radius. The laws agree at small strain only; at small depth the difference is the codes', at "
          "delta/2h1 = 0.4 mostly the laws'.", ""]
    L += _table(finite, "ccx / dolfinx law")
    pairs = [(f, next((r for r in small if r["case"] == f["case"] and r["options"].rigid_shape == "sphere"), None))
             for f in finite]
    pairs = [(f, r) for f, r in pairs if r is not None]
    if pairs:
        L += ["", "The contact kinematics at the first load step (small material strain): small strain against "
                  "finite strain, both codes with the sphere. At finite strain dolfinx also evaluates the gap at "
                  "the current radius r + u_r with the force along the sphere's normal, as ccx does at both.", "",
              "| point | delta/2h1 | small strain: ccx/dolfinx - 1 | finite strain: ccx/dolfinx - 1 |",
              "|---|---|---|---|"]
        for f, r in pairs:
            L.append(f"| ({f['case'].radius_ratio:g}, {f['case'].modulus_ratio:g}) | "
                     f"{f['depth'][0] / f['case'].film_thickness:.3f} | {100 * r['difference'][0]:+.2f} % | "
                     f"{100 * f['difference'][0]:+.2f} % |")
    return L


def _hertz_lines(hertz: dict) -> list[str]:
    """The Hertz deck: ccx and dolfinx against Hertz at every depth, the verdict at the last one (HERTZ_RTOL)."""
    L = []
    c = hertz["case"]
    L += ["", "## Hertz", "",
          f"Rigid sphere R = {c.sphere_radius * 1e3:g} mm on a homogeneous block (film and plate E = "
          f"{c.film_youngs_modulus / 1e9:g} GPa, nu = {c.film_poisson_ratio}), block thickness "
          f"{(c.plate_thickness + c.film_thickness) * 1e3:.3g} mm, outer radius "
          f"{hertz['settings'].outer_radius * 1e3:.3g} mm, "
          f"contact element {hertz['settings'].contact_size * 1e6:.3g} um, a/R = {hertz['a_over_R']:.3f} at the "
          f"last depth; {hertz['deck_counts']['elements'].get('CAX6', 0)} CAX6 elements. Hertz: "
          "F = 4/3 E1' R^1/2 delta^3/2 (the half-space); what the finite block and the mesh add to it is the "
          "'dolfinx / Hertz - 1' column (the same block, hertz_case).", "",
          "| delta [um] | F ccx [N] | F dolfinx [N] | F Hertz [N] | ccx / Hertz - 1 | dolfinx / Hertz - 1 |",
          "|---|---|---|---|---|---|"]
    for k in range(len(hertz["depth"])):
        h = {key: hertz[key][k] for key in ("depth", "force_ccx", "force_dolfinx", "hertz", "diff_ccx", "diff_dolfinx")}
        L.append(f"| {h['depth'] * 1e6:.3f} | {h['force_ccx']:.5g} | {h['force_dolfinx']:.5g} | {h['hertz']:.5g} | "
                 f"{100 * h['diff_ccx']:+.2f} % | {100 * h['diff_dolfinx']:+.2f} % |")
    L += ["", f"Verdict at the last depth: ccx {'matches' if hertz['passed'] else 'does NOT match'} Hertz within "
              f"{100 * HERTZ_RTOL:g} % ({100 * hertz['diff_ccx'][-1]:+.2f} %); ccx {hertz['ccx_seconds']:.0f} s."]
    return L


def _impact_value(r: dict, key: str, factor: float) -> str:
    return f"{r['ccx'][key] * factor:.5g} / {r['dolfinx'][key] * factor:.5g}"


def _impact_rows(impact: list) -> list[str]:
    """One row per speed: each scalar of IMPACT_SCALARS in both codes, its difference and verdict."""
    head = "| V0 [m/s] | regime |"
    for _, label, _, unit, target, kind in IMPACT_SCALARS:
        head += f" {label} ccx / dolfinx{f' [{unit}]' if unit else ''} | {label} {'ccx/dolfinx - 1' if kind == 'rel' else 'ccx - dolfinx'} |"
    L = [head, "|---|---|" + "---|---|" * len(IMPACT_SCALARS)]
    for r in impact:
        row = f"| {r['v0']:g} | {r['regime']} |"
        for key, label, factor, _, target, kind in IMPACT_SCALARS:
            d, _, ok = r["differences"][label]
            text = f"{100 * d:+.2f} %" if kind == "rel" else f"{d:+.4f}"
            verdict = "" if ok is None else (" within" if ok else " OUTSIDE")
            row += f" {_impact_value(r, key, factor)} | {text}{verdict} |"
        L.append(row)
    return L


def _impact_lines(impact: list, failures: list) -> list[str]:
    """The impact cross-check: the model of each code, the scalars with their verdicts, the counts and the sphere's
    compliance estimate."""
    targets = (f"d_m within {100 * IMPACT_DEPTH_RTOL:g} %, t_t within {100 * IMPACT_DURATION_RTOL:g} %, e within "
               f"{IMPACT_RESTITUTION_ATOL:g}")
    levels = sorted({(r["level"][0], r["level"][1]) for r in impact})
    level_text = "; ".join(f"contact element {m:g} h0 (meshing.sizing), dt = t_t/{n}" for m, n in levels)
    c = impact_case(impact[0]["v0"]) if impact else impact_case(1.0)
    penalty = " or ".join(sorted({f"{r['settings'].penalty_factor:g}" for r in impact})) or "n/a"
    L = ["", "## Impact", "",
         f"The Fig. 12 case (E1 = {c.film_youngs_modulus / 1e9:g} GPa, E2 = {c.plate_youngs_modulus / 1e9:g} GPa, "
         f"2h1 = {c.film_thickness * 1e3:g} mm, 2h2 = {c.plate_thickness * 1e3:g} mm, R = {c.sphere_radius * 1e3:g} mm, "
         "Table A1 otherwise), small strain, frictionless, plate bottom free, outer edge fixed. dolfinx: fem.dynamic.solve_impact, rigid "
         f"sphere with the exact sphere gap, nodal penalty k = {penalty} E1'/h. ccx (calculix.sphere_deck."
         "elastic_sphere_impact_deck): the same Gmsh mesh (CAX6), the same dt in fixed increments (*DYNAMIC, DIRECT, "
         "the same HHT alpha) over the same time span (the dolfinx run's), the sphere an elastic body of CAX4 "
         "elements (ccx 2.20 ignores a rigid body's contact in *DYNAMIC), surface-to-surface penalty contact with the "
         "same k, slave the film top over the fine zone. d_m, t_t, e, F_m are read from both histories by the same "
         "function (fem.impact_scalars.impact_scalars): ccx's sphere displacement and velocity are its centre "
         "node's, the plate's axis deflection is interpolated from the axis nodes by the CAX6 edge's shape "
         f"functions, the force is {CCX_SECTOR_FACTOR:g} x the printed contact force (CF).", "",
         f"Resolution (both codes): {level_text or 'none ran'} (the default preset is h0, t_t/400). "
         f"Targets: {targets}; F_m stated.", ""]
    L += _impact_rows(impact) if impact else ["(no impact run completed)"]
    n_in = sum(all(ok is not False for _, _, ok in r["differences"].values()) for r in impact)
    L += ["", f"{n_in} of {len(impact)} speeds within every target"
              + (f"; {len(failures)} impact run(s) failed (below)." if failures else "."), ""]
    L += ["| V0 [m/s] | h [um] | dt [ns] | increments (ccx = dolfinx) | triangles (ccx = dolfinx) | sphere CAX4 | "
          "sphere mass in the deck / m_s - 1 | sphere compliance: Hertz d_m change |", "|---|---|---|---|---|---|---|---|"]
    for r in impact:
        m = r["deck_model"]
        L.append(f"| {r['v0']:g} | {m['mesh_settings']['contact_size'] * 1e6:.3g} | {r['dt'] * 1e9:.4g} | "
                 f"{r['ccx_increments']} / {r['increments_dolfinx']} | {r['deck_counts']['elements']['CAX6']} "
                 f"({'same' if r['same_mesh'] else 'DIFFERENT'}) | {r['deck_counts']['elements']['CAX4']} | "
                 f"{m['sphere_mass_deck'] / m['sphere_mass'] - 1:+.1e} | {100 * r['compliance']:+.4f} % |")
    if impact:
        sd = impact[0]["sphere_deck"]
        L += ["", f"The ccx sphere: E = {sd.modulus_factor:g} E2, nu = {sd.poisson_ratio}, its density such that its "
                  "mass is m_s; its own compliance changes d_m by the last column (Hertz, two elastic bodies: "
                  "(1 + E1'/Es')^(2/5) - 1), far below the targets. A decoupled C3D8 brick (no contact, no support, "
                  f"kinetic energy {sd.brick_energy_factor:g} x the sphere's) fixes the energy scale of ccx's impact "
                  "increment rules; the sphere's initial velocity is applied through a nodal surface (ccx ignores it "
                  "on CAX nodes otherwise)."]
    return L


def _wall_time_lines(small: list, finite: list, hertz: dict | None, impact: list) -> list[str]:
    """The wall time of each code for the same run, side by side (one thread each)."""
    L = ["", "## Wall times (same run, same mesh, one thread each)", "",
         "| run | ccx [s] | dolfinx [s] | ccx / dolfinx |", "|---|---|---|---|"]
    runs = [(r["name"], r["ccx_seconds"], r["dolfinx_seconds"]) for r in small + finite + impact]
    if hertz:
        runs.append(("hertz", hertz["ccx_seconds"], hertz["dolfinx_seconds"]))
    for name, c, d in runs:
        L.append(f"| {name} | {c:.1f} | {d:.1f} | {c / d:.2g} |")
    return L


def _closing_lines(small: list, finite: list, hertz: dict | None, meta: dict) -> list[str]:
    """The settings of every comparison and the run times."""
    L = []
    L += ["", "## Settings", ""]
    shown = ("nlgeom", "material", "rigid_shape", "contact", "contact_type", "friction")
    for r in small + finite:
        opts = {k: v for k, v in r["options"].as_dict().items() if k in shown}
        L.append(f"- {r['name']}: dolfinx {_settings_line(r['settings'])}, step solver {r['dolfinx_solver']}; "
                 f"ccx deck options {opts}, deck {r['deck_counts']['nodes']} nodes, elements "
                 f"{r['deck_counts']['elements']}, penalty {r['deck_model']['penalty']:.4e} Pa/m")
    for r in meta.get("impact_runs", []):
        L.append(f"- {r['name']}: dolfinx {r['settings']}; ccx sphere deck {r['sphere_deck'].as_dict()}, deck "
                 f"{r['deck_counts']['nodes']} nodes, elements {r['deck_counts']['elements']}, penalty "
                 f"{r['deck_model']['penalty']:.4e} Pa/m, level (element factor, steps per t_t) {r['level']}")
    ccx_total = sum(r["ccx_seconds"] for r in small + finite + meta.get("impact_runs", []))
    ccx_total += hertz["ccx_seconds"] if hertz else 0.0
    prov = meta.get("provenance", {})
    if prov:
        L += ["", f"Code revision {prov.get('code_revision')}, {prov.get('date')}, host {prov.get('host')}; "
                  f"dolfinx {prov.get('version_dolfinx')}, gmsh {prov.get('version_gmsh')}; ccx {meta['ccx_version']}."]
    L += ["", f"ccx time in all {ccx_total:.0f} s; this run took {meta['seconds']:.0f} s"
              + (" (ccx results read back from the previous run of the identical decks, --reuse; the ccx times are "
                 "that run's)." if meta.get("reuse") else ".")]
    return L


def _validation_lines(rows: list, failures: list) -> list[str]:
    """The impact at the validation corners: each scalar's ccx - dolfinx spread beside the unified model's error at
    the point (analytic/data/validation_errors.json: against the dynamic FEM with the paraboloid gap, the set's
    finest level)."""
    from coatimpact.analytic.recommend import load_table
    table = load_table() or {"points": []}
    unified = {p["label"]: (p["errors"].get("unified") or {}) for p in table["points"]}
    keys = {"d_m": "max_depth", "t_t": "contact_duration", "e": "restitution", "F_m": "max_force"}
    head = "| point | E2/E1 | R/2h1 | lambda | V0/V_cr |"
    for _, label, _, _, _, kind in IMPACT_SCALARS:
        head += f" {label}: ccx {'/dolfinx - 1' if kind == 'rel' else '- dolfinx'} | {label}: unified model's error |"
    L = ["", "## Impact at the validation set's corners", "",
         "The design points of the frozen validation set at the extremes of " + ", ".join(CORNER_DESCRIPTORS)
         + " (validation_corners), with the set's FEM settings (verification.studies.validation.settings_for) at "
         "the level " + (", ".join(sorted({str(tuple(r["level"])) for r in rows})) or "-") + " and the exact "
         "sphere gap in both codes; everything else as in the impact above. The FEM-to-FEM spread stands beside the "
         "unified model's error at the same point (" + (table.get("description") or "no validation table") + "), "
         "which is against dolfinx with the paraboloid gap at the set's finest level.", "",
         head, "|---|---|---|---|---|" + "---|---|" * len(IMPACT_SCALARS)]
    for r in rows:
        ds = r["descriptors"]
        row = (f"| {r['label']} | {ds['modulus_ratio']:.3g} | {ds['radius_ratio']:.3g} | {ds['dissipation_factor']:.3g} "
               f"| {ds['velocity_ratio']:.3g} |")
        for _, label, _, _, _, kind in IMPACT_SCALARS:
            d, _, ok = r["differences"][label]
            u = unified.get(r["label"], {}).get(keys[label])
            fmt = (lambda v: f"{100 * v:+.2f} %") if kind == "rel" else (lambda v: f"{v:+.4f}")
            row += f" {fmt(d)}{'' if ok is None else (' within' if ok else ' OUTSIDE')} | {'-' if u is None else fmt(u)} |"
        L.append(row)
    n_in = sum(all(ok is not False for _, _, ok in r["differences"].values()) for r in rows)
    L += ["", f"{n_in} of {len(rows)} corner points within every target of the impact cross-check"
          + (f"; {len(failures)} run(s) failed." if failures else "."), ""]
    return L


def write_report(out: Path, small: list, finite: list, hertz: dict | None, meta: dict, impact: list = (),
                 corners: list = ()) -> Path:
    """Write report.md of the comparisons (`compare`, `hertz_check`, `compare_impact`, the validation corners);
    returns its path."""
    impact = list(impact)
    meta = dict(meta, impact_runs=impact)
    L = _intro_lines(meta, [*small, *finite, *([hertz] if hertz else [])])
    if small:
        L += _small_strain_lines(small)
    if finite:
        L += _finite_strain_lines(finite, small)
    if hertz:
        L += _hertz_lines(hertz)
    if meta.get("impact_requested"):
        L += _impact_lines(impact, [f for f in meta["failures"] if f.startswith("impact V0")])
    if meta.get("validation_requested"):
        L += _validation_lines(list(corners), [f for f in meta["failures"] if f.startswith("impact at")])
    L += _wall_time_lines(small, finite, hertz, impact)
    L += _closing_lines(small, finite, hertz, meta)
    path = out / "report.md"
    path.write_text("\n".join(L) + "\n")
    return path

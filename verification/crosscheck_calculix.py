"""`make crosscheck-calculix`: the static indentation in CalculiX (ccx) beside dolfinx, on the same mesh.

For each gamma point (E2/E1, R/2h1) the deck of calculix.deck (same Gmsh mesh, CAX6 = our P2, same
penalty law and load steps as fem.static.solve_indentation) runs in ccx, and F(delta) is compared with
dolfinx at every load step:

- small strain (the required part): ccx's *ELASTIC without NLGEOM against dolfinx's "small" kinematics,
  once with the rigid surface a sphere (dolfinx gap="sphere") and once the paraboloid z = r^2/2R
  (dolfinx gap="paraboloid", the calibration's default);
- finite strain (--finite): ccx NLGEOM with *HYPERELASTIC, NEO HOOKE (Abaqus's form) against dolfinx's
  "neo-hookean" with the sphere gap. The two neo-Hookean laws share mu and K at small strain only, so the
  difference is stated, not judged.
- a Hertz deck (rigid sphere on a thick homogeneous block: film and plate of the film's material) against
  Hertz's F = 4/3 E1' R^1/2 delta^3/2 (analytic.contact.hertz_force), to 1 %.

How ccx's numbers are read (its .dat file): the deck is in mm, N, MPa; ccx expands axisymmetric elements
into a 2 degree sector, so the total force is 180 x the printed one. The contact force is the total
nodal force on the rigid band (ccx prints no reaction at a rigid body's reference node); the plate
bottom's total reaction and the contact pair's own total force (CF) are checked against it.

The impact (--impact, `make crosscheck-calculix IMPACT=1`; --impact-only without the static part): the Fig. 12
case (E1 = 6 GPa, 2h1 = 0.1 mm, 2h2 = 0.6 mm, R = 0.9 mm) at V0 = 0.1, 0.86 and 8.6 m/s. fem.dynamic.solve_impact
(small strain, the sphere gap) runs first on the mesh and time step of meshing.sizing.contact_fields at
--impact-size-factor x h0 and t_t/--impact-steps; ccx then runs calculix.sphere_deck.elastic_sphere_impact_deck of
the same case and settings (the same Gmsh mesh in CAX6, the same dt in fixed increments, the same HHT alpha) over
the dolfinx run's time span, with the sphere an elastic body (ccx 2.20 ignores a rigid body's contact in
*DYNAMIC). Both histories go through fem.impact_scalars.impact_scalars; d_m and t_t must agree within
IMPACT_DEPTH_RTOL and IMPACT_DURATION_RTOL, e within IMPACT_RESTITUTION_ATOL, F_m is stated. The wall time of each
code for each run (static and impact) is tabulated side by side; the impact histories of both codes go to
impact_histories.h5.

The validation set's corners (--validation, `make crosscheck-calculix VALIDATION=1`; alone:
`--impact-only --impact-velocities '' --validation`): the same impact comparison at the design points of the frozen
validation set at the extremes of E2/E1, R/2h1 and lambda (`validation_corners`), with the set's FEM settings at
--validation-level and the sphere gap; the spread of the two codes stands beside the unified model's error at the
point (analytic/data/validation_errors.json).

Verdicts are computed from the numbers (the tolerance is stated beside each). This module is the job: its options,
the points it runs and the files it writes; the comparisons are verification.crosscheck_compare's, the report
verification.crosscheck_report's, the decks, ccx's run and the reading of its results coatimpact.calculix's.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from coatimpact.calculix.run import ccx_command, ccx_version
from coatimpact.runs.job import job_main
from coatimpact.runs.text import jsonable
from .crosscheck_compare import (IMPACT_NEWTON_ATOL_FACTOR, compare, compare_impact, compare_impact_case,
                                 hertz_check, validation_corners)
from .crosscheck_report import write_report

#: the impact cross-check's speeds [m/s] (the Fig. 12 case): below, near and above V_cr (Eq. 61)
IMPACT_VELOCITIES = (0.1, 0.86, 8.6)
#: the gamma points: Fig. 2's four (R/2h1, E2/E1) pairs (calibration.cases.FIG2_PAIRS) and App. A2's (9, 18)
EXTRA_PAIRS = ((9, 18),)
#: the dolfinx film model of the finite-strain comparison; its deck (material, NLGEOM) is its FILM_MODELS entry's
FINITE_MODEL = "neo-hookean"


def add_arguments(p) -> None:
    """The options of `coatimpact crosscheck-calculix` (--quick: contact element 2h1/5, the sphere runs only)."""
    p.add_argument("--out", default="results/crosscheck_calculix")
    p.add_argument("--contact-size-factor", type=float, default=10.0,
                   help="contact element h = 2h1 / factor (both codes; default 10, the paper's 0.01 mm)")
    p.add_argument("--points", default=None,
                   help="R/2h1:E2/E1 pairs, comma separated, run with the sphere (default: Fig. 2's four and 9:18)")
    p.add_argument("--paraboloid-points", default="2:6,9:18",
                   help="pairs also run with the paraboloid surface / dolfinx's default paraboloid gap ('' for none)")
    p.add_argument("--finite-points", default="2:6,9:18",
                   help="pairs also run at finite strain: ccx NLGEOM + NEO HOOKE, dolfinx neo-hookean ('' for none)")
    p.add_argument("--no-hertz", action="store_true")
    p.add_argument("--reuse", action="store_true",
                   help="read the ccx results of identical decks from a previous run (dolfinx always runs)")
    p.add_argument("--quick", action="store_true",
                   help="coarse: contact element 2h1/5, the sphere runs only (no paraboloid, no finite strain)")
    p.add_argument("--impact", action="store_true",
                   help="also the impact (the Fig. 12 case at --impact-velocities; minutes per ccx run)")
    p.add_argument("--impact-only", action="store_true", help="the impact part alone (no static point, no Hertz)")
    p.add_argument("--impact-velocities", default=",".join(f"{v:g}" for v in IMPACT_VELOCITIES),
                   help="V0 [m/s] of the impact runs, comma separated")
    p.add_argument("--impact-size-factor", type=float, default=1.0,
                   help="the impact's contact element / h0 of meshing.sizing (1: the default mesh)")
    p.add_argument("--validation", action="store_true",
                   help="also the impact at the validation set's corner points (VALIDATION_CORNERS: the design points "
                        "at the extremes of E2/E1, R/2h1 and lambda), with the set's FEM settings and the sphere gap; "
                        "the spread beside the unified model's error there")
    p.add_argument("--promote", action="store_true",
                   help="with --validation: write the corners' spread to analytic/data/fem_spread.json, the table "
                        "identify and design add to the model's error (analytic.fem_spread, Eq. M3)")
    p.add_argument("--validation-level", default="2,100",
                   help="the set's level (contact element factor, steps per t_t) of those runs (default 2,100: the "
                        "quick preset's middle one)")
    p.add_argument("--impact-steps", type=int, default=100,
                   help="time steps per predicted contact duration, both codes (meshing.sizing's default preset: "
                        "400; 100 keeps a ccx run to minutes)")


def _pair_list(text: str) -> list[tuple[float, ...]]:
    """The pairs of "R/2h1:E2/E1,R/2h1:E2/E1,..." as [(R/2h1, E2/E1), ...]."""
    return [tuple(float(v) for v in item.split(":")) for item in text.split(",") if item.strip()]


def _runs(args) -> list[tuple[tuple[float, ...], str]]:
    """The comparisons to run: ((R/2h1, E2/E1), "sphere" | "paraboloid" | "finite"), in that order."""
    from coatimpact.calibration.cases import FIG2_PAIRS
    pairs = _pair_list(args.points) if args.points else [tuple(map(float, p)) for p in tuple(FIG2_PAIRS) + EXTRA_PAIRS]
    runs = [(pr, "sphere") for pr in pairs] + [(pr, "paraboloid") for pr in _pair_list(args.paraboloid_points)]
    runs += [(pr, "finite") for pr in _pair_list(args.finite_points)]
    return runs


def _point(rr: float, mr: float, what: str, contact_size_factor: float):
    """(case, StaticSettings, DeckOptions, name) of one comparison (`_runs`)."""
    from coatimpact.calculix.options import DeckOptions
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.film_models import FILM_MODELS
    from coatimpact.fem.static import StaticSettings
    case = static_case(mr, rr)
    h = case.film_thickness / contact_size_factor
    name = f"static_R{rr:g}_E{mr:g}_{what}"
    model = FILM_MODELS[FINITE_MODEL if what == "finite" else "small"]
    gap = model.default_gap if what == "finite" else what
    s = StaticSettings(kinematics=model.name, gap=gap, contact_size=h)
    opts = DeckOptions(rigid_shape=gap, nlgeom=model.deck_nlgeom, material=model.deck_material, field_output=False)
    return case, s, opts, name


def _compare_points(runs: list, args, decks: Path) -> tuple[list, list, list]:
    """`compare` at each of `runs`: the small-strain results, the finite-strain ones and the failures (a failed
    point is reported, the others still run)."""
    small, finite, failures = [], [], []
    for (rr, mr), what in runs:
        case, s, opts, name = _point(rr, mr, what, args.contact_size_factor)
        try:
            r = compare(case, s, opts, decks, name, reuse=args.reuse)
        except Exception as exc:  # a failed point is reported, the others still run
            failures.append(f"{name}: {exc}")
            print(f"FAILED {name}: {exc}", file=sys.stderr, flush=True)
            continue
        if what == "finite":
            r["label"] = "NLGEOM NEO HOOKE / neo-hookean, sphere"
            finite.append(r)
        else:
            r["label"] = f"{what} / {what}"
            small.append(r)
        print(f"{name}: ccx/dolfinx - 1 = {np.array2string(100 * r['difference'], precision=2)} % "
              f"(ccx {r['ccx_seconds']:.0f} s, dolfinx {r['dolfinx_seconds']:.0f} s)", flush=True)
    return small, finite, failures


def _hertz_point(args, decks: Path, failures: list):
    """`hertz_check` unless --no-hertz (None then, or when it fails: the failure is added to `failures`)."""
    hertz = None
    if not args.no_hertz:
        try:
            hertz = hertz_check(decks, reuse=args.reuse)
            print(f"hertz: ccx/Hertz - 1 = {100 * hertz['diff_ccx'][-1]:+.2f} %, dolfinx/Hertz - 1 = "
                  f"{100 * hertz['diff_dolfinx'][-1]:+.2f} %", flush=True)
        except Exception as exc:
            failures.append(f"hertz: {exc}")
            print(f"FAILED hertz: {exc}", file=sys.stderr)
    return hertz


def main(argv=None) -> int:
    """The cross-check on a parser of its own (tests); the command line is `coatimpact crosscheck-calculix`."""
    return job_main(sys.modules[__name__], argv)


def _impact_points(args, decks: Path, failures: list) -> list:
    """`compare_impact` at each of --impact-velocities (none without --impact/--impact-only); a failed speed is
    added to `failures`, the others still run."""
    from coatimpact.meshing.sizing import Level
    if not (args.impact or args.impact_only):
        return []
    level = Level(args.impact_size_factor, args.impact_steps)
    out = []
    for v0 in (float(v) for v in args.impact_velocities.split(",") if v.strip()):
        try:
            r = compare_impact(v0, level, decks, reuse=args.reuse)
        except Exception as exc:  # a failed speed is reported, the others still run
            failures.append(f"impact V0 = {v0:g} m/s: {exc}")
            print(f"FAILED impact V0 = {v0:g}: {exc}", file=sys.stderr, flush=True)
            continue
        out.append(r)
        diffs = ", ".join(f"{k} {d:+.4f}" for k, (d, _, _) in r["differences"].items())
        print(f"impact V0 = {v0:g}: {diffs} (ccx {r['ccx_seconds']:.0f} s, dolfinx {r['dolfinx_seconds']:.0f} s)",
              flush=True)
    return out


def _validation_points(args, decks: Path, failures: list) -> list:
    """`compare_impact_case` at each validation corner (none without --validation): the set's frozen FEM settings
    (verification.studies.validation.settings_for) at --validation-level with the exact sphere gap (ccx's sphere is a
    sphere) and the cross-check's Newton tolerance; a failed point is added to `failures`."""
    from dataclasses import replace
    from coatimpact.analytic.case import CoatedPlateCase
    from coatimpact.analytic.validation_set import frozen_set
    from coatimpact.verification.studies.validation import settings_for
    if not args.validation:
        return []
    frozen = frozen_set()
    level = tuple(int(v) for v in args.validation_level.split(","))
    out = []
    for p in validation_corners(frozen):
        case = CoatedPlateCase(**p["case"])
        settings = replace(settings_for(case, level, frozen["fem"]), gap="sphere",
                           newton_atol_factor=IMPACT_NEWTON_ATOL_FACTOR)
        name = "validation_" + p["label"].replace(" ", "_")
        try:
            r = compare_impact_case(case, settings, name, decks, reuse=args.reuse)
        except Exception as exc:  # a failed point is reported, the others still run
            failures.append(f"impact at {p['label']}: {exc}")
            print(f"FAILED impact at {p['label']}: {exc}", file=sys.stderr, flush=True)
            continue
        out.append(dict(r, label=p["label"], descriptors=p["descriptors"], level=level))
        diffs = ", ".join(f"{k} {d:+.4f}" for k, (d, _, _) in r["differences"].items())
        print(f"impact at {p['label']}: {diffs} (ccx {r['ccx_seconds']:.0f} s, dolfinx {r['dolfinx_seconds']:.0f} s)",
              flush=True)
    return out


def write_histories(path: Path, impact: list) -> Path:
    """The impact histories of both codes (SI) to an HDF5 file: /<run name>/<code>/<key>."""
    import h5py
    with h5py.File(path, "w") as f:
        for r in impact:
            for code in ("ccx", "dolfinx"):
                g = f.create_group(f"{r['name']}/{code}")
                for key, values in r[f"history_{code}"].items():
                    g.create_dataset(key, data=np.asarray(values, dtype=float))
    return path


def promote_spread(corners: list, failures: list, meta: dict) -> None:
    """Write the corners' spread table (crosscheck_compare.spread_table) to analytic/data/fem_spread.json, or refuse
    (SystemExit 2) where a corner failed or none ran."""
    from coatimpact.verification.crosscheck_compare import SPREAD_TABLE, spread_table
    bad = [f for f in failures if f.startswith("impact at ")]
    if not corners or bad:
        print(f"crosscheck-calculix --promote: {len(bad)} corner run(s) failed, {len(corners)} ran; promote a "
              "complete --validation run", file=sys.stderr)
        raise SystemExit(2)
    SPREAD_TABLE.write_text(json.dumps(jsonable(spread_table(corners, meta["ccx"], meta["ccx_version"])), indent=1)
                            + "\n")
    print(f"wrote {SPREAD_TABLE}")


def run(args, ap) -> int:
    """The cross-check with parsed options (add_arguments); `ap`, its parser, reports a bad combination."""
    if args.promote and not args.validation:
        ap.error("--promote: only with --validation (the corners' impacts are what it promotes)")
    if args.quick:
        args.contact_size_factor, args.paraboloid_points, args.finite_points = 5.0, "", ""
    exe = ccx_command()
    if exe is None:
        print("crosscheck-calculix: ccx not found (apt-get install -y calculix-ccx, or set $CCX)", file=sys.stderr)
        return 2
    out = Path(args.out)
    decks = out / "decks"
    decks.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    static_runs = [] if args.impact_only else _runs(args)
    small, finite, failures = _compare_points(static_runs, args, decks)
    hertz = None if args.impact_only else _hertz_point(args, decks, failures)
    impact = _impact_points(args, decks, failures)
    corners = _validation_points(args, decks, failures)
    from coatimpact.runs.provenance import provenance
    meta = dict(ccx=exe, ccx_version=ccx_version(exe), seconds=time.perf_counter() - t0, failures=failures,
                reuse=args.reuse, contact_size_factor=args.contact_size_factor,
                impact_requested=bool((args.impact or args.impact_only) and args.impact_velocities.strip()),
                provenance=provenance(),
                impact_level=[args.impact_size_factor, args.impact_steps], validation_requested=bool(args.validation))
    path = write_report(out, small, finite, hertz, meta, impact, corners)
    if failures:
        with open(path, "a") as fh:
            fh.write("\n## Failed runs\n\n" + "\n".join(f"- {f}" for f in failures) + "\n")
    if impact or corners:
        write_histories(out / "impact_histories.h5", [*impact, *corners])
    if args.promote:
        promote_spread(corners, failures, meta)
    summary = [{k: v for k, v in r.items() if not k.startswith("history_")} for r in impact]
    corner_summary = [{k: v for k, v in r.items() if not k.startswith("history_")} for r in corners]
    (out / "results.json").write_text(json.dumps(jsonable(dict(small=small, finite=finite, hertz=hertz, impact=summary,
                                                               validation=corner_summary, meta=meta),
                                                          keep_nonfinite=True), indent=1, default=str))
    print(f"report: {path}")
    # the exit code: failed runs or the Hertz check (a test); the small-strain and impact verdicts are in the report
    return 0 if (not failures and (hertz is None or hertz["passed"])) else 1

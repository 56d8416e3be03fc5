"""`coatimpact`: one command line for every job of the project.

  predict              the model's answer for one coated plate (deep, Eq. 2 / Eq. 15; shallow, Hertz / Eq. 10; unified)
  identify             the film (2h1 and/or E1) from measured impact quantities, with a confidence interval
  design               which impacts to run (velocities, quantities) to identify a film's 2h1 and E1
  fem-check            the prediction plus dynamic FEM runs at three resolutions, with the observed order
  export               the FEM model as a CalculiX/Abaqus .inp deck
  show                 the summary of a stored run (an FEM run record .h5, or a folder of them)
  figures-analytic     the paper's analytic figures, their data and the claim tables (make figures-analytic)
  calibrate            the static FEM sweeps and the gamma1/gamma2 refit (Appendix A2; make calibrate-gamma)
  verify-fig4          the Fig. 4 cases: HAM, ODE and FEM (make verify-fig4)
  study NAME           one of the paper's studies by FEM (verification/studies; `coatimpact study --help` lists them)
  unified              one contact law from Hertz to deep, the unified impact model against the FEM (make unified)
  unified-fit          the unified contact law's fit to static FEM curves alone (--promote: the package data)
  plate-kernel         the plate's step response under a distributed load by FEM, the unified model's table
  crosscheck-calculix  static F(delta) and the impact by CalculiX against dolfinx on the same mesh
  reproduce            every job and study -> results/index.md and index.html (make reproduce)
  findings             the findings page's generated block from results/*/findings.json (make findings)
  pictures             a picture of a run's fields near the contact, or of the gamma1 fit

Exit codes: 0 success (validity warnings on stderr as `warning: ...`); 2 bad input, an impossible prediction,
(--strict) a validity warning, or an FEM setup error (e.g. a mesh too coarse for the contact); 1 an FEM run
that failed (e.g. a step that did not converge). Errors are one line `coatimpact: error: ...` on stderr;
--debug shows the traceback.
"""
from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import warnings
from pathlib import Path
from typing import NamedTuple

from coatimpact.analytic.case_args import add_case_arguments, add_film_model_arguments, case_from_args
from coatimpact.analytic.model import predict as model_predict
from coatimpact.analytic.validity import MODELS
from coatimpact.export import add_export_arguments
from coatimpact.runs.text import jsonable


class Driver(NamedTuple):
    """A job that is a whole driver elsewhere: its module (with add_arguments(parser) and run(args, parser) ->
    exit code), its one-line help and an example."""
    module: str
    help: str
    example: str


#: The jobs that are whole drivers elsewhere, by subcommand.
DRIVERS = {
    "figures-analytic": Driver("coatimpact.verification.figures_analytic",
                               "the paper's analytic figures, their data (HDF5) and the claim tables",
                               "coatimpact figures-analytic --out results/analytic"),
    "calibrate": Driver("coatimpact.calibration.run", "static FEM sweeps and the gamma1/gamma2 refit (Appendix A2)",
                        "coatimpact calibrate --quick --out results/calibration-quick"),
    "verify-fig4": Driver("coatimpact.verification.fig4", "Fig. 4 cases: HAM, ODE and FEM, with convergence evidence",
                          "coatimpact verify-fig4 --quick --out results/fig4-quick"),
    "unified": Driver("coatimpact.verification.unified",
                      "one contact law from Hertz to deep (static FEM fit) and the unified impact model against the "
                      "Fig. 12 FEM", "coatimpact unified --quick --out results/unified-quick"),
    "unified-fit": Driver("coatimpact.calibration.unified_fit",
                          "the unified contact law's fit to static FEM curves alone (--promote: replace the package "
                          "data)", "coatimpact unified-fit --quick --out results/unified-quick"),
    "plate-kernel": Driver("coatimpact.calibration.plate_kernel",
                           "the plate's step response under a distributed load by the dynamic FEM, tabulated for the "
                           "unified model (--promote: the package data)",
                           "coatimpact plate-kernel --quick --out results/plate_kernel-quick"),
    "crosscheck-calculix": Driver("coatimpact.verification.crosscheck_calculix",
                                  "static F(delta) by CalculiX (ccx) against dolfinx on the same mesh, and a Hertz "
                                  "check", "coatimpact crosscheck-calculix --quick --out results/crosscheck_calculix-quick"),
    "reproduce": Driver("coatimpact.verification.reproduce", "every job and study -> results/index.md, index.html",
                        "coatimpact reproduce --quick --results results"),
    "findings": Driver("coatimpact.verification.findings",
                       "rewrite the findings page's generated block from results/*/findings.json",
                       "coatimpact findings --results results --page docs/findings.md"),
    "pictures": Driver("coatimpact.verification.pictures",
                       "a picture of a run's fields near the contact, or of the gamma1 fit against the paper's",
                       "coatimpact pictures gamma1 gamma1.png"),
    "identify": Driver("coatimpact.analytic.identify_args",
                       "the film thickness 2h1 (and/or E1) from measured impact quantities, with a confidence interval "
                       "(weighted least squares through the forward model, analytic.identify)",
                       "coatimpact identify --preset fig12 --impact-velocity 3.8 --max-depth 8.07e-6 "
                       "--max-depth-sd 0.08e-6\n"
                       "  coatimpact identify --preset fig12 --impact-velocity 3.8 --max-depth 8.07e-6 "
                       "--max-depth-sd 0.08e-6 --restitution 0.608 --restitution-sd 0.005 --unknown film_thickness "
                       "--unknown film_youngs_modulus --json"),
    "design": Driver("coatimpact.analytic.design_args",
                     "which impacts to run (velocities, measured quantities) to identify a film's 2h1 and E1: the "
                     "expected interval over a prior range, by exhaustive search (analytic.design)",
                     "coatimpact design --preset fig12 --film-youngs-modulus-range 3e9 12e9 --plot design.png"),
}
#: `coatimpact study NAME`: the paper's studies (verification/studies), each a driver like those above.
STUDY = "study"
EXAMPLES = {
    "predict": "coatimpact predict --preset table-a2:0.6 --impact-velocity 30\n"
               "  coatimpact predict --case my_plate.toml --json",
    "fem-check": "coatimpact fem-check --preset table-a2:0.6 --resolution quick --out runs/lambda06",
    "export": "coatimpact export --preset table-a2:0.6 --kind static --out static.inp",
    "show": "coatimpact show runs/lambda06 --json",
    STUDY: "coatimpact study lambda_sweep --preset quick\n"
           "  coatimpact study lambda_sweep --kinematics abaqus-nlgeom --gap sphere",
}
HELP = {
    "predict": "lambda, T, regime, d_m, F_m, t_t, e, r_R of both models",
    "fem-check": "the prediction plus dynamic FEM runs at three resolutions (observed order)",
    "export": "write the static or impact model as a CalculiX/Abaqus .inp deck (calculix.deck)",
    "show": "the summary of a stored FEM run (.h5 record) or of a folder of runs",
    STUDY: "one of the paper's studies by FEM (verification/studies): its runs, figures, report and findings",
}
ORDER = ("predict", "identify", "design", "fem-check", "export", "show", "figures-analytic", "calibrate", "verify-fig4",
         STUDY, "unified", "unified-fit", "plate-kernel", "crosscheck-calculix", "reproduce", "findings", "pictures")


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error: `coatimpact: error: <message> (see `<prog> --help`)`, exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog.split()[0]}: error: {message} (see `{self.prog} --help`)\n")


def parse(parser, argv):
    """parser.parse_args(argv), or the exit code of argparse's own exit (bad option: 2, --help: 0)."""
    try:
        return parser.parse_args(argv), None
    except SystemExit as exc:
        return None, exc.code if isinstance(exc.code, int) else 2


def one_line(text) -> str:
    return " ".join(str(text).split())


def error(message) -> None:
    """The CLI's error line on stderr."""
    print(f"coatimpact: error: {one_line(message)}", file=sys.stderr)


def version() -> str:
    from coatimpact import __version__
    return __version__


class FemStackMissing(RuntimeError):
    pass


def fem_choices(name: str) -> tuple:
    """fem.elasticity.KINEMATICS or fem.contact.GAPS, by name (imports the FEM stack)."""
    try:
        from coatimpact.fem.contact import GAPS
        from coatimpact.fem.elasticity import KINEMATICS
    except ImportError as exc:
        raise FemStackMissing(f"this job needs the FEM stack (pip install 'coatimpact[fem]'): {exc}") from exc
    return {"KINEMATICS": KINEMATICS, "GAPS": GAPS}[name]


def words_of(argv) -> list[str]:
    """The words of argv that are not options: the subcommand first (then, for `study`, the study's name)."""
    return [a for a in argv if not a.startswith("-")]


def build_parser(words=()):
    """The parser; only the named subcommand's options (of `study`: the named study's) are built in full (the
    others would import the FEM stack for nothing: `coatimpact predict` needs numpy and scipy only). `words`:
    words_of(argv)."""
    words = list(words)
    command = words[0] if words else None
    p = Parser(prog="coatimpact", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"coatimpact {version()}")
    sub = p.add_subparsers(dest="command", required=True, metavar="{" + ",".join(ORDER) + "}")
    for name in ORDER:
        driver = DRIVERS.get(name)
        text, example = (driver.help, driver.example) if driver else (HELP[name], EXAMPLES[name])
        sp = sub.add_parser(name, help=text, description=text, epilog=f"example:\n  {example}",
                            formatter_class=argparse.RawDescriptionHelpFormatter)
        if name != command:
            continue
        if name == STUDY:
            add_studies(sp, words[1] if len(words) > 1 else None)
        elif driver is not None:
            add_driver(sp, name, driver.module)
        else:
            ADD[name](sp)
    return p


def add_driver(sp, name: str, module_name: str) -> None:
    """A driver's options (its module's add_arguments) and --debug; its run(args, parser) as the command."""
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise FemStackMissing(f"{name} needs the FEM stack (pip install 'coatimpact[fem]'): {exc}") from exc
    module.add_arguments(sp)
    sp.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sp.set_defaults(run=module.run, parser=sp)


def add_studies(sp, study: str | None) -> None:
    """`coatimpact study NAME`: one subcommand per study of verification.registry (STUDIES, each entry's `about`);
    only the named one's module is imported."""
    from coatimpact.verification.registry import STUDIES, entry
    studies = sp.add_subparsers(dest="study", required=True, metavar="{" + ",".join(STUDIES) + "}")
    for name in STUDIES:
        about = entry(name).about
        st = studies.add_parser(name, help=about, description=about,
                                epilog=f"example:\n  coatimpact study {name} --preset quick",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
        if name == study:
            add_driver(st, f"study {name}", f"coatimpact.verification.studies.{name}")


def add_predict_arguments(sp):
    add_case_arguments(sp)
    add_film_model_arguments(sp)
    sp.add_argument("--json", action="store_true",
                    help="print the prediction as JSON (SI units); on an error, the error as JSON (exit 2)")
    sp.add_argument("--debug", action="store_true", help="show the traceback of an error")


def add_fem_check_arguments(q):
    # the FEM mesh and time step follow the predicted contact (meshing.sizing: LADDERS, contact_fields)
    from coatimpact.meshing.sizing import CELLS_ACROSS, FILM_CELLS, LADDERS
    add_case_arguments(q, default_model="deep")
    sizes = {name: ", ".join("h0" if m == 1 else f"{m:g} h0" for m, _ in LADDERS[name].levels) for name in LADDERS}
    steps = {name: ", ".join(f"t_t/{n}" for _, n in LADDERS[name].levels) for name in LADDERS}
    q.add_argument("--resolution", choices=("quick", "default"), default="quick",
                   help=f"contact element h = {sizes['quick']} (h0 = min(2h1/{FILM_CELLS}, a_m/{CELLS_ACROSS}), a_m "
                        f"the predicted contact radius) with dt = {steps['quick']} (quick) or {steps['default']} "
                        "(default)")
    q.add_argument("--kinematics", choices=fem_choices("KINEMATICS"), default="small",
                   help="fem.elasticity.KINEMATICS")
    q.add_argument("--gap", choices=fem_choices("GAPS"), default="paraboloid", help="fem.contact.GAPS")
    q.add_argument("--out", default=None, metavar="DIR",
                   help="store the runs in DIR (HDF5 records with provenance; a rerun reuses them; `coatimpact show DIR`)")
    q.add_argument("--fields", action="store_true",
                   help="also write displacement, stress, film strain and contact pressure for ParaView "
                        "(DIR/fields/<run>/, needs --out)")
    q.add_argument("--json", action="store_true", help="print the prediction and the FEM runs as JSON")
    q.add_argument("--debug", action="store_true", help="re-raise FEM errors with the traceback")


def add_show_arguments(sp):
    sp.add_argument("path", help="a run record (case_*.h5) or a folder of them (e.g. results/fig4/runs)")
    sp.add_argument("--json", action="store_true", help="print the records' inputs, scalars and provenance as JSON")
    sp.add_argument("--debug", action="store_true", help="show the traceback of an error")


def export(args) -> int:
    """Write the deck of `coatimpact export` (coatimpact.export); prints what was written."""
    from coatimpact.export import write_deck
    try:
        lines = write_deck(args)
    except ImportError as exc:
        error(f"export needs the FEM stack (pip install 'coatimpact[fem]'): {exc}")
        return 2
    except (ValueError, OSError) as exc:
        if args.debug:
            raise
        error(f"export: {exc}")
        return 2
    print("\n".join(lines))
    return 0


def settings_text(s) -> str:
    """The solver settings of a DynamicSettings as printed ('P2, penalty 100 E1'/h, HHT alpha = -0.05')."""
    solver = {"schur": "Schur", "condensed": "condensed Newton", "newton": "Newton"}.get(
        getattr(s, "step_solver", None), "Schur" if s.use_schur else "Newton")
    return (f"{s.kinematics} strain, {s.gap} gap, P{s.degree}, penalty {s.penalty_factor:g} E1'/h, "
            f"HHT alpha = {s.alpha:g}, {solver} solver")


def print_fem(r, runs):
    from coatimpact.runs.convergence import observed_order
    s = runs[-1]["settings"]
    print(f"\nFEM ({settings_text(s)}, outer radius {runs[0]['outer_radius'] * 1e3:.2f} mm); depth = sphere "
          f"displacement - plate midplane deflection at the axis")
    print(f"{'quantity':22s}" + "".join(f"{'h=%.3g mm, t_t/%d' % (x['h'] * 1e3, x['n']):>24s}" for x in runs)
          + f"{'last change':>12s}{'order':>8s}" + "".join(f"{m:>16s}" for m in FEM_MODELS))
    for label, key, ode in FEM_ROWS:
        vals = [x[key] for x in runs]
        c = observed_order(*vals)
        order = "-" if c["order"] is None else f"{c['order']:.2f}"
        models = ["-" if r.get(m) is None else f"{r[m][ode]:.4e}" for m in FEM_MODELS]
        print(f"{label:22s}" + "".join(f"{v:24.4e}" for v in vals)
              + f"{100 * c['change']:+11.3f}%{order:>8s}" + "".join(f"{v:>16s}" for v in models))
    fine = runs[-1]
    print(f"peak film strain {100 * fine['max_film_strain']:.0f} %, energy drift "
          f"{100 * fine['energy_drift']:.3f} %, DOFs {fine['dofs']}"
          + (f"; re-contact at t = {fine['time_recontact']:.3e} s after the first separation"
             if fine.get("recontact") else ""))
    if fine.get("contact_cells") and fine.get("contact_radius"):
        print(f"predicted contact radius a_m = {fine['contact_radius'] * 1e3:.4g} mm: "
              + ", ".join(f"{x['contact_cells']:.1f}" for x in runs) + " elements across it (coarse to fine)")


def print_prediction(case, r):
    print(f"gamma = {r['gamma']:.4f}   alpha = {r['alpha']:.4e} s/kg   D = {r['bending_stiffness']:.4e} N m")
    print(f"gamma source: {r['gamma_source']['text']}")
    print(f"critical depth delta_cr = {r['critical_depth']:.4e} m   critical velocity V_cr = {r['critical_velocity']:.4e} m/s")
    other = "shallow" if r["regime"] == "deep" else "deep"
    print(f"regime: {r['regime']} ({r['regime_reason']}): the {r['regime']} column applies, "
          f"the {other} column (*) is outside its regime")
    heads = {"deep": "deep (Eq. 2)", "shallow": "shallow (Hertz)"}
    heads[other] += " *"
    unis = {name: r.get(name) for name in ("unified", "unified-zener")}
    print(f"{'quantity':28s}{heads['deep']:>16s}{heads['shallow']:>18s}{'unified':>14s}{'unified-zener':>16s}")
    rows = [("lambda [-]", "lam"), ("T [s]", "T"), ("d_m fit [m]", "max_depth_fit"), ("d_m ODE [m]", "max_depth_ode"),
            ("F_m fit [N]", "max_force_fit"), ("F_m ODE [N]", "max_force_ode"),
            ("t_t fit [s]", "contact_duration_fit"), ("t_t ODE [s]", "contact_duration_ode"),
            ("e fit [-]", "restitution_fit"), ("e ODE [-]", "restitution_ode"), ("r_R (Eq. 38) [m]", "rayleigh_radius")]
    for label, key in rows:
        # the unified models have no closed fits: their 'fit' rows are left empty
        u = ["-" if row is None or key.endswith("_fit") else f"{row[key]:.4e}" for row in unis.values()]
        print(f"{label:28s}{r['deep'][key]:16.4e}{r['shallow'][key]:18.4e}{u[0]:>14s}{u[1]:>16s}")
    from coatimpact.analytic.unified import law_path
    plates = {"table": "the plate's FEM-tabulated response", "mindlin": "Mindlin's plate (outside the FEM table)"}
    for name, row in unis.items():
        if row is None:
            print(f"{name} model: not available ({r.get(f'{name}_error', 'no law')})")
            continue
        about = ("the same law in Zener's Eq. (4)" if name == "unified-zener" else
                 f"one contact law from Hertz to Eq. (2) on {plates.get(row['plate'], row['plate'])}, with the "
                 "compliance split")
        print(f"{name} model: {about} ({row['setting']} film, {law_path()}); no regime, no delta_cr switch")
    rec = r.get("recommendation")
    if rec is None or rec.get("model") is None:
        why = rec["reason"] if rec is not None else r.get("recommendation_error", "no table of FEM errors")
        print(f"recommended model: not available ({one_line(why)})")
    else:
        print(f"recommended model: {rec['model']} ({one_line(rec['reason'])})")


def film_model_of(args) -> str | None:
    """The unified law's film model of --kinematics/--gap ('<kinematics>/<gap>'; None without them). fem-check runs
    film models the law was not fitted in: there its prediction uses the default law, and says so."""
    if not getattr(args, "kinematics", None):
        return None
    film = f"{args.kinematics}/{args.gap}"
    if hasattr(args, "resolution"):          # fem-check
        from coatimpact.analytic.unified import load_law
        law = load_law()
        if law is not None and film not in law["settings"]:
            print(f"note: no unified law fitted in {film} ({', '.join(sorted(law['settings']))}): the unified rows "
                  f"use {law.get('default_setting', 'small/paraboloid')}", file=sys.stderr)
            return None
    return film


def predict_from_args(args, failures: list | None = None):
    """(case, prediction), or (None, None) after printing the error for bad input, an impossible
    prediction, a case no model applies to (analytic.validity.check_applicable, check_lambda_limits) or
    (--strict) a validity warning. Warnings are printed one line each on stderr. `failures`, if given, receives
    (case or None, the ValueError) of a failure (for `--json`)."""
    case = None
    try:
        case = case_from_args(args)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            r = model_predict(case, strict=getattr(args, "strict", False), model=getattr(args, "model", "auto"),
                              film_model=film_model_of(args))
    except ValueError as exc:
        error(exc)
        if failures is not None:
            failures.append((case, exc))
        return None, None
    seen = set()
    for w in caught:
        text = one_line(w.message)
        if text not in seen:
            seen.add(text)
            print(f"warning: {text}", file=sys.stderr)
    return case, r


def prediction_json(case, r) -> dict:
    return dict(case=case.as_dict(), prediction=jsonable(r))


def error_json(case, exc) -> dict:
    """The JSON of a failed prediction: the case (None if the input did not make one) and the error, with the
    quantity, value, valid range, source and reason of a ValidityError (analytic.validity)."""
    err = dict(type=type(exc).__name__, message=str(exc))
    if hasattr(exc, "as_dict"):
        err.update({k: v for k, v in exc.as_dict().items() if k != "message"})
    return dict(case=None if case is None else case.as_dict(), error=jsonable(err))


def predict(args) -> int:
    failures = []
    case, r = predict_from_args(args, failures)
    if case is None:
        if args.json and failures:      # the error line is on stderr; stdout still carries JSON
            print(json.dumps(error_json(*failures[0]), indent=2))
        return 2
    if args.json:
        print(json.dumps(prediction_json(case, r), indent=2))
    else:
        print_prediction(case, r)
    return 0


def fem_settings(case, resolution: str, kinematics: str, gap: str) -> list:
    """The DynamicSettings of the resolution ladder's levels, coarse to fine (h and dt refined together by
    REFINEMENT), sized from the predicted contact radius and duration, deep or shallow (meshing.sizing:
    LADDERS, contact_fields)."""
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.meshing.sizing import LADDERS, contact_fields
    return [DynamicSettings(**contact_fields(case, level), kinematics=kinematics, gap=gap)
            for level in LADDERS[resolution].levels]


def fem_check(case, resolution: str, kinematics: str, gap: str, out: str | None = None,
              fields: bool = False) -> list[dict]:
    """Run the three resolutions as a sweep (coatimpact.runs.sweep.run_sweep, in this process, a progress bar per
    run) into the store `out` (a rerun reuses its valid stored runs; None: a temporary store, removed after); each
    run's scalars with h, n (steps per contact), its DynamicSettings, DOFs and outer radius and its record's path
    (None without `out`). A failed run raises its own error (ValueError: a setup the sizing or the solver refused;
    fem.errors.ConvergenceError) after the others have run."""
    import contextlib
    import tempfile
    from coatimpact.runs.progress import impact_progress
    from coatimpact.runs.sweep import SweepPoint, case_file, run_sweep
    settings = fem_settings(case, resolution, kinematics, gap)
    points = [SweepPoint(case, s, f"h={s.contact_size:.4g} n={s.steps_per_contact}") for s in settings]

    def bar(i, point):
        return impact_progress(f"FEM {i + 1}/{len(points)}: {point.label}", point.case, point.settings)
    store = contextlib.nullcontext(out) if out else tempfile.TemporaryDirectory(prefix="fem-check-")
    with store as folder:
        outcome = run_sweep(points, folder, log=lambda line: None, backend="inline", progress=bar, fields=fields)
    outcome.raise_first_failure()
    runs = []
    for s, point in zip(settings, points):
        run = outcome.run(point)
        runs.append(dict(h=s.contact_size, n=s.steps_per_contact, settings=s, **run.scalars.as_dict(),
                         dofs=run.dofs, outer_radius=run.info["outer_radius"],
                         contact_cells=run.info.get("contact_cells"), contact_radius=run.info.get("contact_radius_predicted"),
                         record=str(case_file(Path(out), point)) if out else None))
    return runs


def fem_check_command(args) -> int:
    case, r = predict_from_args(args)
    if case is None:
        return 2
    if args.fields and not args.out:
        error("fem-check: --fields needs --out DIR (the fields go to DIR/fields/)")
        return 2
    if not args.json:
        print_prediction(case, r)
    from coatimpact.fem.errors import ConvergenceError
    try:
        runs = fem_check(case, args.resolution, args.kinematics, args.gap, args.out, args.fields)
    except ConvergenceError as exc:
        if args.debug:
            raise
        error(f"FEM did not converge: {exc}")
        return 1
    except ValueError as exc:
        if args.debug:
            raise
        error(f"FEM setup: {exc}")
        return 2
    if args.json:
        from coatimpact.runs.convergence import observed_order
        conv = {k: observed_order(*[x[k] for x in runs]) for k in FEM_QUANTITIES}
        print(json.dumps(dict(**prediction_json(case, r), fem_runs=jsonable(runs), convergence=jsonable(conv)),
                         indent=2))
    else:
        print_fem(r, runs)
    return 0


#: The FEM scalars fem-check compares with the ODEs (key of the run, key of the prediction, label).
FEM_ROWS = (("d_m [m]", "max_depth_plate", "max_depth_ode"), ("F_m [N]", "max_force", "max_force_ode"),
            ("t_t [s]", "contact_duration", "contact_duration_ode"), ("e [-]", "restitution", "restitution_ode"))
FEM_QUANTITIES = tuple(k for _, k, _ in FEM_ROWS)
#: The models fem-check prints beside the FEM (their ODE or time-stepped values; '-' where a model failed).
FEM_MODELS = MODELS


def show(args) -> int:
    from coatimpact.verification.show import records_in, summary_lines
    recs = records_in(Path(args.path))
    if args.json:
        print(json.dumps(jsonable([dict(path=str(p), **rec) for p, rec in recs]), indent=2))
    else:
        print("\n".join(summary_lines(recs)))
    return 0


ADD = {"predict": add_predict_arguments, "fem-check": add_fem_check_arguments, "export": add_export_arguments,
       "show": add_show_arguments}
RUN = {"predict": predict, "fem-check": fem_check_command, "export": export, "show": show}


def main(argv=None) -> int:
    # the jobs write their figures to files: matplotlib's file backend unless the user chose one (before any job
    # module imports pyplot)
    os.environ.setdefault("MPLBACKEND", "Agg")
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args, code = parse(build_parser(words_of(argv)), argv)
    except FemStackMissing as exc:
        error(exc)
        return 2
    if args is None:
        return code
    name = f"{STUDY} {args.study}" if args.command == STUDY else args.command
    try:
        if hasattr(args, "run"):
            return int(args.run(args, args.parser) or 0)
        return RUN[args.command](args)
    except KeyboardInterrupt:
        error("interrupted")
        return 130
    except (ValueError, OSError, RuntimeError) as exc:
        if getattr(args, "debug", False):
            raise
        error(f"{name}: {exc}")
        return 2 if isinstance(exc, (ValueError, OSError)) else 1
    except Exception as exc:  # noqa: BLE001  (a bug: still one line, the traceback with --debug)
        if getattr(args, "debug", False):
            raise
        error(f"{name}: internal error {type(exc).__name__}: {exc} (rerun with --debug for the traceback)")
        return 1


if __name__ == "__main__":
    sys.exit(main())

"""`coatimpact identify`: the film (its thickness 2h1 and/or its modulus E1) from measured impact quantities.

The case options (analytic.case_args: --preset NAME, --case FILE.toml, the CoatedPlateCase fields) give the known
sphere, plate, film Poisson ratio and density and V0; an unknown's own option (--film-thickness,
--film-youngs-modulus), or the preset's or case file's value, is its starting value, else the geometric centre of
the forward model's valid range. Each measured quantity is an option with its standard uncertainty (SI units:
--max-depth 8.1e-6 --max-depth-sd 1e-7). The estimates, their intervals (Gauss' linearised propagation through the
forward model, analytic.identify: the measurement noise and the model's own measured error, Eq. I3) and the method
are printed. `--measurements FILE.csv` reads any number of impacts instead (analytic.measurement_file: one row per
quantity per impact, impact_velocity,quantity,value,standard_uncertainty), all fitted jointly. A refusal (analytic.identify.Undecidable: the data
cannot decide) is one error line with the reason, exit code 2. Where the forward model is extrapolated at the
estimate a `warning:` line says so (--strict: a refusal).
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict

from .case_args import add_case_arguments, add_forward_model_arguments, case_from_args
from .forward import FORWARD_MODELS, QUANTITIES, SYMBOLS, UNITS, UNKNOWNS
from .identify import (MAX_MODEL_SHARE, MAX_RELATIVE_HALF_WIDTH, IdentifyOptions, Measurement, Undecidable,
                       centred_start, identify)
from .measurement_file import COLUMNS, read_measurements

#: The option of each measured quantity (its standard uncertainty: the same with -sd) and its unit.
OPTIONS = {q: "--" + q.replace("_", "-") for q in QUANTITIES}
NAMES = {"contact_duration": "contact duration t_t", "restitution": "coefficient of restitution e",
         "max_depth": "maximum depth d_m (sphere minus plate mid-plane deflection)", "max_force": "maximum force F_m"}


def add_arguments(parser) -> None:
    """The case (analytic.case_args), the forward model, the measured quantities with their sd, the unknowns."""
    add_case_arguments(parser, default_model="unified")
    # the case arguments' --model and --strict, redefined for identify (a group that resolves the conflict)
    g = parser.add_argument_group("the identification", conflict_handler="resolve")
    add_forward_model_arguments(g, FORWARD_MODELS, "refuse (exit 2) also where the forward model is extrapolated at "
                                "the estimate or an interval reaches beyond its valid range")
    g.add_argument("--unknown", action="append", choices=UNKNOWNS, default=None,
                   help="an unknown (repeatable; default film_thickness = 2h1); the other film properties are known "
                        "(the case's)")
    g.add_argument("--confidence", type=float, default=0.95, help="of the interval (default 0.95)")
    g.add_argument("--monte-carlo", type=int, default=0, metavar="N",
                   help="also check the interval by N re-identifications of measurements drawn from N(value, C), C the noise and the model error (Eq. I3)")
    g.add_argument("--seed", type=int, default=0, help="of the Monte Carlo draws (default 0)")
    g.add_argument("--no-fem-spread", action="store_true",
                   help="leave the FEM's code-to-code spread (analytic.fem_spread: CalculiX against dolfinx at the "
                        "validation set's corners) out of the model's error (Eq. M3): the error against one FEM code")
    g.add_argument("--no-model-error", action="store_true",
                   help="leave the forward model's measured error (analytic.model_error, from the validation set) out "
                        "of the covariance: the interval then carries the measurement noise only")
    g.add_argument("--max-half-width", type=float, default=MAX_RELATIVE_HALF_WIDTH, metavar="FRACTION",
                   help="refuse where an interval's half-width exceeds this fraction of its estimate (default "
                        f"{MAX_RELATIVE_HALF_WIDTH:g}; a lab's target, e.g. 0.05)")
    g.add_argument("--max-model-share", type=float, default=MAX_MODEL_SHARE, metavar="FRACTION",
                   help="refuse where the model's own error makes more than this share of an unknown's variance "
                        f"(default {MAX_MODEL_SHARE:g}; 1 never refuses for it)")
    parser.add_argument("--measurements", metavar="FILE.csv", default=None,
                        help="the measurements of one or several impacts, one row per quantity per impact, columns "
                             f"{','.join(COLUMNS)} (SI units); instead of the quantity options")
    m = parser.add_argument_group("measured impact quantities (SI units), each with its standard uncertainty")
    for q, flag in OPTIONS.items():
        m.add_argument(flag, type=float, default=None, metavar="VALUE", help=f"{NAMES[q]} [{UNITS[q] or '-'}]")
        m.add_argument(f"{flag}-sd", type=float, default=None, metavar="SD",
                       help=f"its standard uncertainty [{UNITS[q] or '-'}]")
    parser.add_argument("--json", action="store_true", help="print the identification (or the refusal) as JSON")


def measurements_from_args(args) -> list[Measurement]:
    """The measurements of --measurements FILE, or the Measurement of each quantity option given; a ValueError names
    the option of a value without its sd (or the reverse) or of a bad value, or the file's line and column."""
    given = [OPTIONS[q] for q in OPTIONS if getattr(args, q) is not None or getattr(args, f"{q}_sd") is not None]
    if args.measurements:
        if given:
            raise ValueError(f"--measurements and {', '.join(given)} exclude each other (the file holds every "
                             "measured quantity)")
        return read_measurements(args.measurements)
    out = []
    for q, flag in OPTIONS.items():
        value, sd = getattr(args, q), getattr(args, f"{q}_sd")
        if value is None and sd is None:
            continue
        if value is None or sd is None:
            raise ValueError(f"{flag} and {flag}-sd go together (a measured value and its standard uncertainty)")
        try:
            out.append(Measurement(q, value, sd))
        except ValueError as exc:
            raise ValueError(f"{flag} / {flag}-sd: {exc}") from None
    return out


def start_case(args, unknowns: tuple):
    """The case of the options; an unknown that neither its option nor a preset/case file gives starts at the
    geometric centre of the forward model's valid range (analytic.identify.centred_start)."""
    ns = argparse.Namespace(**vars(args))
    free = [] if (args.preset or args.case) else [u for u in unknowns if getattr(args, u) is None]
    for u in free:
        setattr(ns, u, 1.0)                     # a placeholder, replaced below
    case = case_from_args(ns)
    return centred_start(case, free, args.model, film_model_of(args)) if free else case


def film_model_of(args) -> str | None:
    """The unified law's film model of --kinematics/--gap (None: the default law; the deep model has none)."""
    film = f"{args.kinematics}/{args.gap}"
    return None if args.model == "deep" and film == "small/paraboloid" else film


def quantity_text(name: str, value: float, digits: int = 5) -> str:
    """'d_m = 8.1e-06 m' (the symbol, the value, its unit)."""
    return f"{SYMBOLS[name]} = {value:.{digits}g}" + (f" {UNITS[name]}" if UNITS[name] else "")


def data_text(r, measurements) -> str:
    """The measured data, each with its sd (and its impact velocity when there are several impacts)."""
    several = len(set(r.velocities)) > 1
    return ", ".join(f"{quantity_text(m.quantity, m.value)} (sd {m.standard_uncertainty:.3g}"
                     + (f", V0 = {v:.4g} m/s)" if several else ")") for m, v in zip(measurements, r.velocities))


def result_lines(r, measurements) -> list[str]:
    """The identification as printed: the data, the estimates with their intervals, the forward model at the
    estimate, the residuals, the sensitivities, the model's error and the method."""
    lines = [f"identified by the {r.model} model from {data_text(r, measurements)}:"]
    for u in r.unknowns:
        lo, hi = r.intervals[u]
        lines.append(f"  {quantity_text(u, r.estimates[u])}   {100 * r.confidence:g} % interval "
                     f"[{lo:.5g}, {hi:.5g}] {UNITS[u]} (half-width {100 * r.relative_half_width(u):.3g} % of the "
                     f"estimate){'  ON THE BOUND of the valid range' if u in r.at_bound else ''}")
        if r.monte_carlo is not None:
            mlo, mhi = r.monte_carlo.intervals[u]
            lines.append(f"     Monte Carlo ({r.monte_carlo.samples} samples, {r.monte_carlo.failed} failed): "
                         f"[{mlo:.5g}, {mhi:.5g}] {UNITS[u]}")
    for v, values in r.forward_by_velocity.items():
        lines.append(f"forward model at the estimate (V0 = {v:.4g} m/s): "
                     + ", ".join(quantity_text(q, x) for q, x in values.items()))
    lines.append("whitened residuals L^-1 (model - measured): " + ", ".join(
        f"{label.replace(q, SYMBOLS[q], 1)} {v:+.3g}" for (label, v), q in zip(r.residuals.items(), r.quantities))
                 + f"; chi^2 = {r.chi_square:.3g} ({r.degrees_of_freedom} degrees of freedom)")
    lines.append("sensitivities: " + ", ".join(
        f"d ln {label.replace(q, SYMBOLS[q], 1)}/d ln {SYMBOLS[u]} = {r.sensitivities[i, j]:.4g}"
        for i, (label, q) in enumerate(zip(r.labels, r.quantities)) for j, u in enumerate(r.unknowns))
                 + (f"; condition number {r.condition_number:.3g}" if len(r.unknowns) > 1 else ""))
    for text in r.model_error:
        lines.append(f"model error at {text}")
    if r.model_error:
        lines.append("share of the variance from the model's error: "
                     + ", ".join(f"{SYMBOLS[u]} {100 * s:.3g} %" for u, s in r.model_share.items()))
    lines.append(f"method: {r.method}")
    return lines


def refuse(args, case, measurements, exc: Undecidable) -> int:
    """The refusal: JSON on stdout with --json, one error line with the reason on stderr; exit code 2."""
    if args.json:
        print(json.dumps(dict(case=case.as_dict(), measurements=[asdict(m) for m in measurements],
                              refused=exc.as_dict()), indent=2))
    print(f"coatimpact: error: identify refused: {' '.join(str(exc).split())}", file=sys.stderr)
    return 2


def run(args, parser) -> int:
    """Identify the unknowns from the measured quantities of the options; the exit code (2: a refusal)."""
    measurements = measurements_from_args(args)
    unknowns = tuple(dict.fromkeys(args.unknown or ("film_thickness",)))
    case = start_case(args, unknowns)
    try:
        options = IdentifyOptions(confidence=args.confidence, monte_carlo=args.monte_carlo, seed=args.seed,
                                  film_model=film_model_of(args), model_error=not args.no_model_error,
                                  fem_spread=not args.no_fem_spread,
                                  max_half_width=args.max_half_width, max_model_share=args.max_model_share)
        r = identify(case, measurements, unknowns, model=args.model, options=options)
    except Undecidable as exc:
        return refuse(args, case, measurements, exc)
    for w in r.warnings:
        print(f"warning: {w}", file=sys.stderr)
    if args.strict and r.warnings:
        return refuse(args, case, measurements, Undecidable(", ".join(unknowns), "--strict: " + "; ".join(r.warnings)))
    if args.json:
        print(json.dumps(dict(case=case.as_dict(), measurements=[asdict(m) for m in measurements],
                              identification=r.as_dict()), indent=2))
    else:
        print("\n".join(result_lines(r, measurements)))
    return 0

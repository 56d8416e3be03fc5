"""`coatimpact identify`: the film (its thickness 2h1 and/or its modulus E1) from measured impact quantities.

The case options (analytic.case_args: --preset NAME, --case FILE.toml, the CoatedPlateCase fields) give the known
sphere, plate, film Poisson ratio and density and V0; an unknown's own option (--film-thickness,
--film-youngs-modulus), or the preset's or case file's value, is its starting value, else the geometric centre of
the forward model's valid range. Each measured quantity is an option with its standard uncertainty (SI units:
--max-depth 8.1e-6 --max-depth-sd 1e-7). The estimates, their intervals (Gauss' linearised propagation through the
forward model, analytic.identify) and the method are printed; a refusal (analytic.identify.Undecidable: the data
cannot decide) is one error line with the reason, exit code 2. Where the forward model is extrapolated at the
estimate a `warning:` line says so (--strict: a refusal).
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict

from .case_args import add_case_arguments, case_from_args
from .identify import (FORWARD_MODELS, QUANTITIES, SYMBOLS, UNKNOWNS, Measurement, Undecidable, centred_start,
                       identify)

#: The option of each measured quantity (its standard uncertainty: the same with -sd) and its unit.
OPTIONS = {q: "--" + q.replace("_", "-") for q in QUANTITIES}
UNITS = {"contact_duration": "s", "restitution": "", "max_depth": "m", "max_force": "N", "film_thickness": "m",
         "film_youngs_modulus": "Pa"}
NAMES = {"contact_duration": "contact duration t_t", "restitution": "coefficient of restitution e",
         "max_depth": "maximum depth d_m (sphere minus plate mid-plane deflection)", "max_force": "maximum force F_m"}


def add_arguments(parser) -> None:
    """The case (analytic.case_args), the forward model, the measured quantities with their sd, the unknowns."""
    add_case_arguments(parser, default_model="unified")
    # the case arguments' --model and --strict, redefined for identify (a group that resolves the conflict)
    g = parser.add_argument_group("the identification", conflict_handler="resolve")
    g.add_argument("--model", choices=tuple(FORWARD_MODELS), default="unified",
                   help="the forward model (analytic.identify.FORWARD_MODELS; default: unified)")
    g.add_argument("--strict", action="store_true",
                   help="refuse (exit 2) also where the forward model is extrapolated at the estimate or an interval "
                        "reaches beyond its valid range")
    g.add_argument("--kinematics", default="small",
                   help="the film's kinematics the unified law was fitted in: small (default) or neo-hookean "
                        "(finite strain)")
    g.add_argument("--gap", default="paraboloid",
                   help="the contact gap of that fit: paraboloid (default, with small) or sphere (with neo-hookean)")
    g.add_argument("--unknown", action="append", choices=UNKNOWNS, default=None,
                   help="an unknown (repeatable; default film_thickness = 2h1); the other film properties are known "
                        "(the case's)")
    g.add_argument("--confidence", type=float, default=0.95, help="of the interval (default 0.95)")
    g.add_argument("--monte-carlo", type=int, default=0, metavar="N",
                   help="also check the interval by N re-identifications of measurements drawn from N(value, sd^2)")
    g.add_argument("--seed", type=int, default=0, help="of the Monte Carlo draws (default 0)")
    m = parser.add_argument_group("measured impact quantities (SI units), each with its standard uncertainty")
    for q, flag in OPTIONS.items():
        m.add_argument(flag, type=float, default=None, metavar="VALUE", help=f"{NAMES[q]} [{UNITS[q] or '-'}]")
        m.add_argument(f"{flag}-sd", type=float, default=None, metavar="SD",
                       help=f"its standard uncertainty [{UNITS[q] or '-'}]")
    parser.add_argument("--json", action="store_true", help="print the identification (or the refusal) as JSON")


def measurements_from_args(args) -> list[Measurement]:
    """The Measurement of each quantity given; a ValueError names the option of a value without its sd (or the
    reverse) or of a bad value."""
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


def result_lines(r, measurements) -> list[str]:
    """The identification as printed: the data, the estimates with their intervals, the forward model at the
    estimate, the residuals, the sensitivities and the method."""
    data = ", ".join(f"{quantity_text(m.quantity, m.value)} (sd {m.standard_uncertainty:.3g})" for m in measurements)
    lines = [f"identified by the {r.model} model from {data}:"]
    for u in r.unknowns:
        lo, hi = r.intervals[u]
        lines.append(f"  {quantity_text(u, r.estimates[u])}   {100 * r.confidence:g} % interval "
                     f"[{lo:.5g}, {hi:.5g}] {UNITS[u]} (half-width {100 * r.relative_half_width(u):.3g} % of the "
                     f"estimate){'  ON THE BOUND of the valid range' if u in r.at_bound else ''}")
        if r.monte_carlo is not None:
            mlo, mhi = r.monte_carlo.intervals[u]
            lines.append(f"     Monte Carlo ({r.monte_carlo.samples} samples, {r.monte_carlo.failed} failed): "
                         f"[{mlo:.5g}, {mhi:.5g}] {UNITS[u]}")
    lines.append("forward model at the estimate: " + ", ".join(quantity_text(q, v) for q, v in r.forward.items()))
    lines.append("residuals (model - measured)/sd: " + ", ".join(f"{SYMBOLS[q]} {v:+.3g}" for q, v in
                                                                  r.residuals.items())
                 + f"; chi^2 = {r.chi_square:.3g} ({r.degrees_of_freedom} degrees of freedom)")
    lines.append("sensitivities: " + ", ".join(f"d ln {SYMBOLS[q]}/d ln {SYMBOLS[u]} = {r.sensitivities[i, j]:.4g}"
                                               for i, q in enumerate(r.quantities) for j, u in enumerate(r.unknowns))
                 + (f"; condition number {r.condition_number:.3g}" if len(r.unknowns) > 1 else ""))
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
        r = identify(case, measurements, unknowns, model=args.model, confidence=args.confidence,
                     monte_carlo=args.monte_carlo, seed=args.seed, film_model=film_model_of(args))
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

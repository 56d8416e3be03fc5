"""`coatimpact design`: which impacts to run, and what to measure at each, to identify a film's 2h1 and E1.

The case options (analytic.case_args: --preset NAME, --case FILE.toml, the CoatedPlateCase fields) give the known
sphere, plate, film Poisson ratio and density; the film's prior ranges are --film-thickness-range and
--film-youngs-modulus-range (default: a factor 2 either side of the case's 2h1 and E1, within the forward model's
valid range); each instrument is --instrument QUANTITY SD [relative|absolute]. The design of each number of impacts
(analytic.design: the velocities, the quantities, the expected sd of ln 2h1 and ln E1 and the interval's
half-width) is printed as a table (--json: as JSON), --plot draws the two-impact map. A bad input is one error
line, exit code 2.
"""
from __future__ import annotations

import argparse
import json
import math
import sys

from .case_args import add_case_arguments, add_forward_model_arguments, case_from_args
from .design import DEFAULT_INSTRUMENTS, DesignOptions, Instrument, Prior, check_prior, design_experiment
from .design_text import design_lines, plot_design
from .forward import FORWARD_MODELS, QUANTITIES, UNKNOWNS, forward_model, parameter_bounds
from .identify_args import film_model_of

#: The default prior: this factor either side of the case's film values.
PRIOR_FACTOR = 2.0
#: The instruments' kinds.
KINDS = ("relative", "absolute")


def add_arguments(parser) -> None:
    """The case (analytic.case_args), the film's prior, the instruments, the candidate velocities, the forward
    model, the output."""
    add_case_arguments(parser, default_model="unified")
    g = parser.add_argument_group("the design", conflict_handler="resolve")
    add_forward_model_arguments(g, FORWARD_MODELS, "exit 2 when the design has notes (a dropped velocity, a model "
                                "error read outside the validated region, a number of impacts without a design)")
    g.add_argument("--film-thickness-range", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                   help=f"the prior range of 2h1 [m] (default: a factor {PRIOR_FACTOR:g} either side of the case's "
                        "film thickness, within the forward model's valid range)")
    g.add_argument("--film-youngs-modulus-range", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                   help=f"the prior range of E1 [Pa] (default: a factor {PRIOR_FACTOR:g} either side of the case's "
                        "film modulus, within the forward model's valid range)")
    g.add_argument("--prior-samples", type=int, default=3, metavar="N",
                   help="prior samples per axis, a log grid over the box (default 3: its corners, edge midpoints and "
                        "centre)")
    text = ", ".join(f"{i.quantity} {i.sd:g} {'relative' if i.relative else 'absolute'}" for i in DEFAULT_INSTRUMENTS)
    g.add_argument("--instrument", action="append", nargs="+", default=None, metavar="QUANTITY SD [KIND]",
                   help=f"a measured quantity ({', '.join(QUANTITIES)}), its standard uncertainty and its kind, "
                        f"relative (to the value; the default but for restitution) or absolute (SI units; the "
                        f"default for restitution); repeatable (default: {text})")
    g.add_argument("--impacts", type=int, nargs="+", default=[2, 3, 4], metavar="N",
                   help="the numbers of impacts to design (default 2 3 4)")
    g.add_argument("--velocities", type=float, nargs="+", default=None, metavar="V0",
                   help="the candidate impact velocities [m/s] (default: --velocity-count of them log-spaced over "
                        "--velocity-span x V_cr, Eq. 61, at the prior's centre)")
    g.add_argument("--velocity-span", type=float, nargs=2, default=[1 / 20, 20], metavar=("LO", "HI"),
                   help="the candidates' span in multiples of V_cr (default 0.05 20)")
    g.add_argument("--velocity-count", type=int, default=13, metavar="N", help="the candidates (default 13)")
    g.add_argument("--no-fem-spread", action="store_true",
                   help="leave the FEM's code-to-code spread (analytic.fem_spread: CalculiX against dolfinx at the "
                        "validation set's corners) out of the model's error (Eq. M3): the error against one FEM code")
    g.add_argument("--no-model-error", action="store_true",
                   help="the measurement noise alone (default: plus the forward model's measured error, Eq. I3)")
    g.add_argument("--confidence", type=float, default=0.95, help="of the expected interval (default 0.95)")
    parser.add_argument("--json", action="store_true", help="print the design as JSON")
    parser.add_argument("--plot", default=None, metavar="FILE.png",
                        help="draw the worst sd of ln 2h1 over the velocity pairs and of one impact")


def instrument_of(words: list) -> Instrument:
    """An Instrument of --instrument QUANTITY SD [relative|absolute] (a ValueError names the option)."""
    if not 2 <= len(words) <= 3:
        raise ValueError(f"--instrument takes QUANTITY SD [relative|absolute], got {' '.join(words)!r}")
    quantity, sd, *kind = words
    kind = kind[0] if kind else ("absolute" if quantity == "restitution" else "relative")
    if kind not in KINDS:
        raise ValueError(f"--instrument {quantity}: the kind must be relative or absolute, got {kind!r}")
    try:
        return Instrument(quantity, float(sd), kind == "relative")
    except ValueError as exc:
        raise ValueError(f"--instrument: {exc}") from None


def case_of(args):
    """The known case of the options, without V0 (the design's); a film value that neither its option nor a
    preset/case file gives is the geometric centre of its range option (the prior's, which the design uses)."""
    ns = argparse.Namespace(**vars(args))
    if not (args.preset or args.case):
        for u in UNKNOWNS:
            given = getattr(args, f"{u}_range")
            if getattr(args, u) is None and given is not None and all(v > 0 for v in given):
                setattr(ns, u, math.sqrt(given[0] * given[1]))
    return case_from_args(ns).with_(impact_velocity=None)


def prior_of(args, case) -> Prior:
    """The Prior of the range options, checked against the forward model's valid range (analytic.design.check_prior);
    a range not given is a factor PRIOR_FACTOR either side of the case's value, clipped to that valid range
    (parameter_bounds). A ValueError names the option."""
    ranges = forward_model(args.model, film_model_of(args)).ranges()
    out = {}
    for u in UNKNOWNS:
        given = getattr(args, f"{u}_range")
        if given is None:
            lo, hi = parameter_bounds(case, u, ranges)
            given = (max(getattr(case, u) / PRIOR_FACTOR, lo), min(getattr(case, u) * PRIOR_FACTOR, hi))
        out[u] = tuple(given)
    try:
        prior = Prior(out["film_thickness"], out["film_youngs_modulus"], args.prior_samples)
        check_prior(case, prior, ranges, args.model)
    except ValueError as exc:
        flag = next((f"--{u.replace('_', '-')}-range" for u in UNKNOWNS if f"prior {u}" in str(exc)),
                    "--prior-samples" if "samples" in str(exc) else "--film-poisson-ratio")
        raise ValueError(f"{flag}: {exc}") from None
    return prior


def run(args, parser) -> int:
    """Design the experiment of the options; print the table (or JSON), draw the plot; the exit code."""
    case = case_of(args)
    instruments = tuple(instrument_of(w) for w in args.instrument) if args.instrument else DEFAULT_INSTRUMENTS
    options = DesignOptions(impacts=tuple(args.impacts), velocities=tuple(args.velocities) if args.velocities else None,
                            velocity_count=args.velocity_count, velocity_span=tuple(args.velocity_span),
                            model=args.model, film_model=film_model_of(args), model_error=not args.no_model_error,
                            fem_spread=not args.no_fem_spread, confidence=args.confidence)
    ed = design_experiment(case, prior_of(args, case), instruments, options)
    if args.plot:
        plot_design(ed, args.plot)
    if args.json:
        print(json.dumps(ed.as_dict(), indent=2))
    else:
        print("\n".join(design_lines(ed)))
        if args.plot:
            print(f"wrote {args.plot}")
    if args.strict and ed.notes:
        print(f"coatimpact: error: design: --strict: {len(ed.notes)} notes: {'; '.join(ed.notes)}", file=sys.stderr)
        return 2
    return 0

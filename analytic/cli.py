"""`coatimpact predict`: the model's answer for one coated plate (SI units).

Exit codes: 0 success (validity warnings printed on stderr as `warning: ...`), 2 bad input,
an impossible prediction, a case no model of the paper applies to (the error names the quantity, its valid
range and why: analytic.validity.check_applicable, check_lambda_limits), or (with --strict) any validity
warning: one line `coatimpact: error: ...` on stderr.
"""
from __future__ import annotations

import argparse
import sys
import warnings

from .case import CoatedPlateCase, check_poisson, check_positive
from .model import predict
from .presets import load_case, preset
from .validity import MODELS


CASE_ARGUMENTS = (
    ("--sphere-radius", "R [m]"), ("--sphere-density", "rho_s [kg/m^3]"),
    ("--film-thickness", "2h1, FULL film thickness [m]"), ("--film-youngs-modulus", "E1 [Pa]"),
    ("--film-poisson-ratio", "nu1 [-]"), ("--film-density", "rho1 [kg/m^3]"),
    ("--plate-thickness", "2h2, FULL plate thickness [m]"), ("--plate-youngs-modulus", "E2 [Pa]"),
    ("--plate-poisson-ratio", "nu2 [-]"), ("--plate-density", "rho2 [kg/m^3]"), ("--impact-velocity", "V0 [m/s]"),
)


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error: `coatimpact: error: <message> (see `<prog> --help`)`, exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog.split()[0]}: error: {message} (see `{self.prog} --help`)\n")


def _option_type(field: str, check):
    """An argparse type: float(text), then the CoatedPlateCase check of `field` (case.check_positive/check_poisson)."""
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{field} must be a number, got {text!r}") from None
        try:
            check(field, value)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        return value
    parse.__name__ = field
    return parse


def _preset_type(text):
    """An argparse type: the preset's name, checked (a bad name lists the valid ones)."""
    try:
        preset(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def add_case_arguments(parser, default_model: str = "auto"):
    """The case: --preset NAME or --case FILE.toml, then the CoatedPlateCase fields as SI-unit options that
    override them (all eleven are needed without a preset or case file); the gamma override, --strict, --model."""
    c = parser.add_argument_group("the case (SI units; the options override --preset / --case)")
    c.add_argument("--preset", type=_preset_type, default=None, metavar="NAME",
                   help="a named case: table-a2:<lambda> (a Table A2 row, e.g. table-a2:0.60), fig9, fig11, fig12")
    c.add_argument("--case", default=None, metavar="FILE.toml",
                   help="a case file: table [case] with the CoatedPlateCase fields in SI units (preset = ... allowed)")
    for flag, text in CASE_ARGUMENTS:
        field = flag[2:].replace("-", "_")
        check = check_poisson if field.endswith("poisson_ratio") else check_positive
        c.add_argument(flag, type=_option_type(field, check), default=None, help=text)
    c.add_argument("--gamma", type=_option_type("gamma", check_positive), default=None,
                   help="override gamma of Eq. (2) (then Eqs. 63, 64 are not used)")
    parser.add_argument("--strict", action="store_true",
                        help="treat a validity warning (outside the model's validity domain) as an error (exit 2)")
    parser.add_argument("--model", choices=("auto", *MODELS), default=default_model,
                        help="the model whose numbers are used, for the validity checks: auto = the one that applies "
                             f"(V0 against V_cr, Eq. 61) (default: {default_model})")


def case_from_args(args) -> CoatedPlateCase:
    """The case of --preset / --case with the field options on top (a ValueError names what is missing)."""
    values = {}
    if getattr(args, "case", None):
        values = load_case(args.case).as_dict()
    if getattr(args, "preset", None):
        if values:
            raise ValueError("give --preset or --case, not both (a case file can start from a preset: preset = ...)")
        values = preset(args.preset).as_dict()
    values = {k: v for k, v in values.items() if v is not None}
    for flag, _ in CASE_ARGUMENTS + (("--gamma", ""),):
        field = flag[2:].replace("-", "_")
        if getattr(args, field, None) is not None:
            values[field] = getattr(args, field)
    missing = [flag for flag, _ in CASE_ARGUMENTS if flag[2:].replace("-", "_") not in values
               and flag != "--impact-velocity"]
    if missing:
        raise ValueError(f"the case is incomplete: give --preset NAME, --case FILE.toml, or {', '.join(missing)}")
    return CoatedPlateCase(**values)


def build_parser():
    p = Parser(prog="coatimpact", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    add_case_arguments(sub.add_parser("predict", help="lambda, T, regime, d_m, F_m, t_t, e, r_R of both models"))
    return p


def print_prediction(case, r):
    print(f"gamma = {r['gamma']:.4f}   alpha = {r['alpha']:.4e} s/kg   D = {r['bending_stiffness']:.4e} N m")
    print(f"gamma source: {r['gamma_source']['text']}")
    print(f"critical depth delta_cr = {r['critical_depth']:.4e} m   critical velocity V_cr = {r['critical_velocity']:.4e} m/s")
    other = "shallow" if r["regime"] == "deep" else "deep"
    print(f"regime: {r['regime']} ({r['regime_reason']}): the {r['regime']} column applies, "
          f"the {other} column (*) is outside its regime")
    heads = {"deep": "deep (Eq. 2)", "shallow": "shallow (Hertz)"}
    heads[other] += " *"
    uni = r.get("unified")
    print(f"{'quantity':28s}{heads['deep']:>16s}{heads['shallow']:>18s}{'unified (Eq. U1)':>18s}")
    rows = [("lambda [-]", "lam"), ("T [s]", "T"), ("d_m fit [m]", "max_depth_fit"), ("d_m ODE [m]", "max_depth_ode"),
            ("F_m fit [N]", "max_force_fit"), ("F_m ODE [N]", "max_force_ode"),
            ("t_t fit [s]", "contact_duration_fit"), ("t_t ODE [s]", "contact_duration_ode"),
            ("e fit [-]", "restitution_fit"), ("e ODE [-]", "restitution_ode"), ("r_R (Eq. 38) [m]", "rayleigh_radius")]
    for label, key in rows:
        # the unified model has no closed fits: its 'fit' rows are left empty
        u = "-" if uni is None or key.endswith("_fit") else f"{uni[key]:.4e}"
        print(f"{label:28s}{r['deep'][key]:16.4e}{r['shallow'][key]:18.4e}{u:>18s}")
    if uni is None:
        print(f"unified model: not available ({r.get('unified_error', 'no law')})")
    else:
        from .unified import law_path
        print(f"unified model: Zener's Eq. (4) with one contact law from Hertz to Eq. (2) ({uni['setting']} film, "
              f"{law_path()}); no regime, no delta_cr switch")
    rec = r.get("recommendation")
    if rec is None or rec.get("model") is None:
        why = rec["reason"] if rec is not None else r.get("recommendation_error", "no table of FEM errors")
        print(f"recommended model: not available ({one_line(why)})")
    else:
        print(f"recommended model: {rec['model']} ({one_line(rec['reason'])})")


def one_line(text) -> str:
    return " ".join(str(text).split())


def error(message) -> None:
    """The CLI's error line on stderr."""
    print(f"coatimpact: error: {one_line(message)}", file=sys.stderr)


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
            r = predict(case, strict=getattr(args, "strict", False), model=getattr(args, "model", "auto"))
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


def parse(parser, argv):
    """parser.parse_args(argv), or the exit code of argparse's own exit (bad option: 2, --help: 0)."""
    try:
        return parser.parse_args(argv), None
    except SystemExit as exc:
        return None, exc.code if isinstance(exc.code, int) else 2


def main(argv=None):
    args, code = parse(build_parser(), argv)
    if args is None:
        return code
    case, r = predict_from_args(args)
    if case is None:
        return 2
    print_prediction(case, r)
    return 0


if __name__ == "__main__":
    sys.exit(main())

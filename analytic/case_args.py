"""The case of a command line: the options that give a CoatedPlateCase (SI units) and the case they give.

`add_case_arguments` adds --preset NAME or --case FILE.toml, the eleven CoatedPlateCase fields as options that
override them, the gamma override, --strict and --model to a parser; `case_from_args` builds the case from the
parsed options. Each field option is checked as it is parsed (case.check_positive, check_poisson), so a bad value
is an argparse error naming the option. `coatimpact predict`, `fem-check` and `export` (coatimpact.cli) use them.
"""
from __future__ import annotations

import argparse

from .case import CoatedPlateCase, check_poisson, check_positive
from .presets import load_case, preset
from .validity import MODELS


CASE_ARGUMENTS = (
    ("--sphere-radius", "R [m]"), ("--sphere-density", "rho_s [kg/m^3]"),
    ("--film-thickness", "2h1, FULL film thickness [m]"), ("--film-youngs-modulus", "E1 [Pa]"),
    ("--film-poisson-ratio", "nu1 [-]"), ("--film-density", "rho1 [kg/m^3]"),
    ("--plate-thickness", "2h2, FULL plate thickness [m]"), ("--plate-youngs-modulus", "E2 [Pa]"),
    ("--plate-poisson-ratio", "nu2 [-]"), ("--plate-density", "rho2 [kg/m^3]"), ("--impact-velocity", "V0 [m/s]"),
)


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


def add_film_model_arguments(group) -> None:
    """--kinematics/--gap: the film model the unified law was fitted in (analytic/data/unified_law.json lists the
    fits), for the commands that evaluate the unified models."""
    group.add_argument("--kinematics", default="small",
                       help="the film's kinematics the unified law was fitted in: small (default) or neo-hookean "
                            "(finite strain; analytic/data/unified_law.json lists the fits)")
    group.add_argument("--gap", default="paraboloid",
                       help="the contact gap of that fit: paraboloid (default, with small) or sphere (with "
                            "neo-hookean)")


def add_forward_model_arguments(group, models, strict_help: str) -> None:
    """--model (one of `models`, default unified), --strict (`strict_help`) and the film model
    (add_film_model_arguments): the forward model of identify and design."""
    group.add_argument("--model", choices=tuple(models), default="unified",
                       help="the forward model (analytic.forward.FORWARD_MODELS; default: unified)")
    group.add_argument("--strict", action="store_true", help=strict_help)
    add_film_model_arguments(group)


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

"""`coatimpact predict`: the model's answer for one coated plate (SI units)."""
from __future__ import annotations

import argparse
import sys

from .case import CoatedPlateCase
from .model import predict


CASE_ARGUMENTS = (
    ("--sphere-radius", "R [m]"), ("--sphere-density", "rho_s [kg/m^3]"),
    ("--film-thickness", "2h1, FULL film thickness [m]"), ("--film-youngs-modulus", "E1 [Pa]"),
    ("--film-poisson-ratio", "nu1 [-]"), ("--film-density", "rho1 [kg/m^3]"),
    ("--plate-thickness", "2h2, FULL plate thickness [m]"), ("--plate-youngs-modulus", "E2 [Pa]"),
    ("--plate-poisson-ratio", "nu2 [-]"), ("--plate-density", "rho2 [kg/m^3]"), ("--impact-velocity", "V0 [m/s]"),
)


def add_case_arguments(parser):
    """The CoatedPlateCase fields as required SI-unit options (plus an optional gamma override)."""
    for flag, text in CASE_ARGUMENTS:
        parser.add_argument(flag, type=float, required=True, help=text)
    parser.add_argument("--gamma", type=float, default=None, help="override gamma of Eq. (2)")


def case_from_args(args) -> CoatedPlateCase:
    return CoatedPlateCase(**{flag[2:].replace("-", "_"): getattr(args, flag[2:].replace("-", "_"))
                              for flag, _ in CASE_ARGUMENTS}, gamma=args.gamma)


def build_parser():
    p = argparse.ArgumentParser(prog="coatimpact", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    add_case_arguments(sub.add_parser("predict", help="lambda, T, regime, d_m, F_m, t_t, e, r_R of both models"))
    return p


def print_prediction(case, r):
    print(f"gamma = {r['gamma']:.4f}   alpha = {r['alpha']:.4e} s/kg   D = {r['bending_stiffness']:.4e} N m")
    print(f"critical depth delta_cr = {r['critical_depth']:.4e} m   critical velocity V_cr = {r['critical_velocity']:.4e} m/s")
    print(f"regime: {r['regime']} (V0 = {case.impact_velocity:g} m/s)")
    print(f"{'quantity':28s}{'deep (Eq. 2)':>16s}{'shallow (Hertz)':>18s}")
    rows = [("lambda [-]", "lam"), ("T [s]", "T"), ("d_m fit [m]", "max_depth_fit"), ("d_m ODE [m]", "max_depth_ode"),
            ("F_m fit [N]", "max_force_fit"), ("F_m ODE [N]", "max_force_ode"),
            ("t_t fit [s]", "contact_duration_fit"), ("t_t ODE [s]", "contact_duration_ode"),
            ("e fit [-]", "restitution_fit"), ("e ODE [-]", "restitution_ode"), ("r_R (Eq. 38) [m]", "rayleigh_radius")]
    for label, key in rows:
        print(f"{label:28s}{r['deep'][key]:16.4e}{r['shallow'][key]:18.4e}")


def predict_from_args(args):
    """(case, prediction), or (None, None) after printing the error for bad input."""
    try:
        case = case_from_args(args)
        return case, predict(case)
    except ValueError as exc:
        print(f"coatimpact: error: {exc}", file=sys.stderr)
        return None, None


def main(argv=None):
    case, r = predict_from_args(build_parser().parse_args(argv))
    if case is None:
        return 2
    print_prediction(case, r)
    return 0


if __name__ == "__main__":
    sys.exit(main())

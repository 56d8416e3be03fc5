"""`coatimpact predict`: the model's answer for one coated plate (SI units)."""
from __future__ import annotations

import argparse
import sys

from .case import CoatedPlateCase
from .model import predict


def build_parser():
    p = argparse.ArgumentParser(prog="coatimpact", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    q = sub.add_parser("predict", help="lambda, T, regime, d_m, F_m, t_t, e, r_R of the deep and shallow models")
    q.add_argument("--sphere-radius", type=float, required=True, help="R [m]")
    q.add_argument("--sphere-density", type=float, required=True, help="rho_s [kg/m^3]")
    q.add_argument("--film-thickness", type=float, required=True, help="2h1, FULL film thickness [m]")
    q.add_argument("--film-youngs-modulus", type=float, required=True, help="E1 [Pa]")
    q.add_argument("--film-poisson-ratio", type=float, required=True, help="nu1 [-]")
    q.add_argument("--film-density", type=float, required=True, help="rho1 [kg/m^3]")
    q.add_argument("--plate-thickness", type=float, required=True, help="2h2, FULL plate thickness [m]")
    q.add_argument("--plate-youngs-modulus", type=float, required=True, help="E2 [Pa]")
    q.add_argument("--plate-poisson-ratio", type=float, required=True, help="nu2 [-]")
    q.add_argument("--plate-density", type=float, required=True, help="rho2 [kg/m^3]")
    q.add_argument("--impact-velocity", type=float, required=True, help="V0 [m/s]")
    q.add_argument("--gamma", type=float, default=None, help="override gamma of Eq. (2)")
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    fields = {k: v for k, v in vars(args).items() if k != "command"}
    try:
        case = CoatedPlateCase(**fields)
        r = predict(case)
    except ValueError as exc:
        print(f"coatimpact: error: {exc}", file=sys.stderr)
        return 2
    print(f"gamma = {r['gamma']:.4f}   alpha = {r['alpha']:.4e} s/kg   D = {r['bending_stiffness']:.4e} N m")
    print(f"critical depth delta_cr = {r['critical_depth']:.4e} m   critical velocity V_cr = {r['critical_velocity']:.4e} m/s")
    print(f"regime: {r['regime']} (V0 = {case.impact_velocity:g} m/s)")
    print(f"{'quantity':28s}{'deep (Eq. 2)':>16s}{'shallow (Hertz)':>18s}")
    rows = [("lambda [-]", "lam", 1), ("T [s]", "T", 1), ("d_m fit [m]", "max_depth_fit", 1),
            ("d_m ODE [m]", "max_depth_ode", 1), ("F_m fit [N]", "max_force_fit", 1),
            ("F_m ODE [N]", "max_force_ode", 1), ("t_t fit [s]", "contact_duration_fit", 1),
            ("t_t ODE [s]", "contact_duration_ode", 1), ("e fit [-]", "restitution_fit", 1),
            ("e ODE [-]", "restitution_ode", 1), ("r_R (Eq. 38) [m]", "rayleigh_radius", 1)]
    for label, key, _ in rows:
        print(f"{label:28s}{r['deep'][key]:16.4e}{r['shallow'][key]:18.4e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""`coatimpact`: the model's answer for one coated plate (`predict`) and an FEM check of it (`fem-check`)."""
from __future__ import annotations

import argparse
import sys

from analytic.cli import add_case_arguments, predict_from_args, print_prediction


def build_parser():
    p = argparse.ArgumentParser(prog="coatimpact", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    add_case_arguments(sub.add_parser("predict", help="lambda, T, regime, d_m, F_m, t_t, e, r_R of both models"))
    q = sub.add_parser("fem-check", help="the prediction plus a dynamic FEM run at two resolutions (convergence pair)")
    add_case_arguments(q)
    q.add_argument("--resolution", choices=("quick", "default"), default="quick",
                   help="quick: h = 2h1/2.5 and 2h1/5 with t_t/100, t_t/200; default: 2h1/5, 2h1/10 with t_t/200, t_t/400")
    q.add_argument("--kinematics", default="small", help="small, neo-hookean or hencky")
    q.add_argument("--gap", default="paraboloid", help="paraboloid or sphere")
    return p


def fem_check(case, resolution: str, kinematics: str, gap: str) -> list[dict]:
    from fem.dynamic import DynamicSettings, solve_impact
    t1 = case.film_thickness
    pairs = ((t1 / 2.5, 100), (t1 / 5, 200)) if resolution == "quick" else ((t1 / 5, 200), (t1 / 10, 400))
    runs = []
    for h, n in pairs:
        run = solve_impact(case, DynamicSettings(contact_size=h, steps_per_contact=n, kinematics=kinematics, gap=gap))
        runs.append(dict(h=h, n=n, **run.scalars, dofs=run.info["dofs"], outer_radius=run.info["outer_radius"]))
    return runs


def main(argv=None):
    args = build_parser().parse_args(argv)
    case, r = predict_from_args(args)
    if case is None:
        return 2
    print_prediction(case, r)
    if args.command == "fem-check":
        runs = fem_check(case, args.resolution, args.kinematics, args.gap)
        print(f"\nFEM ({args.kinematics} strain, {args.gap} gap, P2, penalty 100 E1'/h, HHT alpha = -0.05, "
              f"outer radius {runs[0]['outer_radius'] * 1e3:.2f} mm); depth = sphere displacement - plate midplane "
              f"deflection at the axis")
        print(f"{'quantity':22s}" + "".join(f"{'h=%.3g mm, t_t/%d' % (x['h'] * 1e3, x['n']):>24s}" for x in runs)
              + f"{'change':>10s}{'deep ODE':>14s}{'shallow ODE':>14s}")
        for label, key, ode in (("d_m [m]", "max_depth_plate", "max_depth_ode"), ("F_m [N]", "max_force", "max_force_ode"),
                                ("t_t [s]", "contact_duration", "contact_duration_ode"),
                                ("e [-]", "restitution", "restitution_ode")):
            a, b = runs[0][key], runs[1][key]
            print(f"{label:22s}{a:24.4e}{b:24.4e}{100 * (b / a - 1):+9.2f}%{r['deep'][ode]:14.4e}{r['shallow'][ode]:14.4e}")
        print(f"peak film strain {100 * runs[1]['max_film_strain']:.0f} %, energy drift "
              f"{100 * runs[1]['energy_drift']:.3f} %, DOFs {runs[1]['dofs']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

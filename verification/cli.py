"""`coatimpact`: the model's answer for one coated plate (`predict`) and an FEM check of it (`fem-check`).

Exit codes: 0 success (validity warnings printed on stderr as `warning: ...`); 2 bad input, an
impossible prediction, (--strict) a validity warning, or an FEM setup error (e.g. a mesh too coarse
for the contact); 1 an FEM step that did not converge. Errors are one line `coatimpact: error: ...`
on stderr (--debug re-raises them with the traceback).
"""
from __future__ import annotations

import argparse
import sys

from analytic.cli import Parser, add_case_arguments, error, parse, predict_from_args, print_prediction
from verification.convergence import observed_order


class FemChoices:
    """The valid values of an fem.axisym tuple (KINEMATICS, GAPS), imported only when argparse checks them,
    so that `coatimpact predict` does not need the FEM stack."""

    def __init__(self, name: str):
        self.name = name

    def _values(self):
        try:
            import fem.axisym
        except ImportError as exc:
            raise FemStackMissing(f"fem-check needs the FEM stack (pip install 'coatimpact[fem]'): {exc}") from exc
        return getattr(fem.axisym, self.name)

    def __contains__(self, value):
        return value in self._values()

    def __iter__(self):
        return iter(self._values())


class FemStackMissing(RuntimeError):
    pass


def build_parser():
    p = Parser(prog="coatimpact", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    add_case_arguments(sub.add_parser("predict", help="lambda, T, regime, d_m, F_m, t_t, e, r_R of both models"))
    q = sub.add_parser("fem-check", help="the prediction plus dynamic FEM runs at three resolutions (observed order)")
    # the FEM mesh and time step are sized from the deep model's d_m and t_t (fem.dynamic.theory_scales)
    add_case_arguments(q, default_model="deep")
    q.add_argument("--resolution", choices=("quick", "default"), default="quick",
                   help="contact element h = 2h1/2.5, 2h1/5, 2h1/10 with dt = t_t/50, t_t/100, t_t/200 (quick) or "
                        "t_t/100, t_t/200, t_t/400 (default)")
    q.add_argument("--kinematics", choices=FemChoices("KINEMATICS"), default="small", metavar="{small,neo-hookean,hencky}",
                   help="fem.axisym.KINEMATICS")
    q.add_argument("--gap", choices=FemChoices("GAPS"), default="paraboloid", metavar="{paraboloid,sphere}",
                   help="fem.axisym.GAPS")
    q.add_argument("--debug", action="store_true", help="re-raise FEM errors with the traceback")
    return p


def fem_settings(case, resolution: str, kinematics: str, gap: str) -> list:
    """The DynamicSettings of the three resolutions (coarse to fine, h and dt refined by 2 together)."""
    from fem.dynamic import DynamicSettings
    t1 = case.film_thickness
    steps = (50, 100, 200) if resolution == "quick" else (100, 200, 400)
    return [DynamicSettings(contact_size=t1 / f, steps_per_contact=n, kinematics=kinematics, gap=gap)
            for f, n in zip((2.5, 5.0, 10.0), steps)]


def fem_check(case, resolution: str, kinematics: str, gap: str) -> list[dict]:
    """Run the three resolutions; each run's scalars with h, n (steps per contact), its DynamicSettings, DOFs and outer radius."""
    from fem.dynamic import solve_impact
    runs = []
    for s in fem_settings(case, resolution, kinematics, gap):
        run = solve_impact(case, s)
        runs.append(dict(h=s.contact_size, n=s.steps_per_contact, settings=run.settings, **run.scalars,
                         dofs=run.info["dofs"], outer_radius=run.info["outer_radius"]))
    return runs


def settings_text(s) -> str:
    """The solver settings of a DynamicSettings as printed ('P2, penalty 100 E1'/h, HHT alpha = -0.05')."""
    solver = "Schur" if s.use_schur else "Newton"
    return (f"{s.kinematics} strain, {s.gap} gap, P{s.degree}, penalty {s.penalty_factor:g} E1'/h, "
            f"HHT alpha = {s.alpha:g}, {solver} solver")


def print_fem(r, runs):
    s = runs[-1]["settings"]
    print(f"\nFEM ({settings_text(s)}, outer radius {runs[0]['outer_radius'] * 1e3:.2f} mm); depth = sphere "
          f"displacement - plate midplane deflection at the axis")
    print(f"{'quantity':22s}" + "".join(f"{'h=%.3g mm, t_t/%d' % (x['h'] * 1e3, x['n']):>24s}" for x in runs)
          + f"{'last change':>12s}{'order':>8s}{'deep ODE':>14s}{'shallow ODE':>14s}")
    for label, key, ode in (("d_m [m]", "max_depth_plate", "max_depth_ode"), ("F_m [N]", "max_force", "max_force_ode"),
                            ("t_t [s]", "contact_duration", "contact_duration_ode"),
                            ("e [-]", "restitution", "restitution_ode")):
        vals = [x[key] for x in runs]
        c = observed_order(*vals)
        order = "-" if c["order"] is None else f"{c['order']:.2f}"
        print(f"{label:22s}" + "".join(f"{v:24.4e}" for v in vals)
              + f"{100 * c['change']:+11.3f}%{order:>8s}{r['deep'][ode]:14.4e}{r['shallow'][ode]:14.4e}")
    fine = runs[-1]
    print(f"peak film strain {100 * fine['max_film_strain']:.0f} %, energy drift "
          f"{100 * fine['energy_drift']:.3f} %, DOFs {fine['dofs']}"
          + (f"; re-contact at t = {fine['time_recontact']:.3e} s after the first separation"
             if fine.get("recontact") else ""))


def main(argv=None):
    try:
        args, code = parse(build_parser(), argv)
    except FemStackMissing as exc:
        error(exc)
        return 2
    if args is None:
        return code
    case, r = predict_from_args(args)
    if case is None:
        return 2
    print_prediction(case, r)
    if args.command == "fem-check":
        try:
            from fem.static import ConvergenceError
        except ImportError as exc:
            error(f"fem-check needs the FEM stack (pip install 'coatimpact[fem]'): {exc}")
            return 2
        try:
            runs = fem_check(case, args.resolution, args.kinematics, args.gap)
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
        print_fem(r, runs)
    return 0


if __name__ == "__main__":
    sys.exit(main())

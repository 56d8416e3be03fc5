"""`coatimpact`: the model's answer for one coated plate (`predict`), an FEM check of it (`fem-check`) and the
FEM model as a CalculiX/Abaqus input deck (`export`).

Exit codes: 0 success (validity warnings printed on stderr as `warning: ...`); 2 bad input, an
impossible prediction, (--strict) a validity warning, or an FEM setup error (e.g. a mesh too coarse
for the contact); 1 an FEM step that did not converge. Errors are one line `coatimpact: error: ...`
on stderr (--debug re-raises them with the traceback).
"""
from __future__ import annotations

import argparse
import os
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
                   help="contact element h = 4 h0, 2 h0, h0 (h0 = min(2h1/10, a_m/12), a_m the predicted contact "
                        "radius) with dt = t_t/50, t_t/100, t_t/200 (quick) or t_t/100, t_t/200, t_t/400 (default)")
    q.add_argument("--kinematics", choices=FemChoices("KINEMATICS"), default="small", metavar="{small,neo-hookean,hencky}",
                   help="fem.axisym.KINEMATICS")
    q.add_argument("--gap", choices=FemChoices("GAPS"), default="paraboloid", metavar="{paraboloid,sphere}",
                   help="fem.axisym.GAPS")
    q.add_argument("--debug", action="store_true", help="re-raise FEM errors with the traceback")
    add_export_arguments(sub.add_parser(
        "export", help="write the static or impact model as a CalculiX/Abaqus .inp deck (meshing.abaqus_deck)"))
    return p


def add_export_arguments(e):
    """`coatimpact export`: the case, the dolfinx settings the deck mirrors, and how the deck is written."""
    add_case_arguments(e)
    e.add_argument("--kind", choices=("static", "impact"), default="static",
                   help="static indentation (fem.static; bottom fixed) or impact (fem.dynamic; outer edge fixed)")
    e.add_argument("--out", required=True, metavar="FILE.inp", help="the deck to write")
    e.add_argument("--debug", action="store_true", help="re-raise errors with the traceback")
    g = e.add_argument_group("FEM settings mirrored from fem.static.StaticSettings / fem.dynamic.DynamicSettings")
    g.add_argument("--degree", type=int, choices=(1, 2), default=2, help="1: CAX3, 2: CAX6 (our P2)")
    g.add_argument("--contact-size", type=float, default=None, help="contact element size [m] (default 2h1/10)")
    g.add_argument("--penalty-factor", type=float, default=100.0, help="k = factor E1'/h [Pa/m]")
    g.add_argument("--outer-radius", type=float, default=None,
                   help="plate radius [m] (static default 6 mm; impact default radius_safety x r_R)")
    g.add_argument("--max-depth-ratio", type=float, default=0.4, help="static: delta_max / 2h1")
    g.add_argument("--load-steps", type=int, default=8, help="static: fixed increments to delta_max")
    g.add_argument("--steps-per-contact", type=int, default=400, help="impact: dt = t_t(theory) / this")
    g.add_argument("--alpha", type=float, default=-0.05, help="impact: HHT alpha")
    g.add_argument("--fixed-bottom", action="store_true", help="impact: clamp the plate bottom too")
    d = e.add_argument_group("deck (meshing.abaqus_deck.DeckOptions)")
    d.add_argument("--dialect", choices=("ccx", "abaqus"), default="ccx",
                   help="ccx: concentrated values per 2 degree sector (x 1/180), ROT NODE; abaqus: per full ring")
    d.add_argument("--nlgeom", action="store_true", help="*STEP, NLGEOM (use with --material neo-hooke in ccx)")
    d.add_argument("--material", choices=("elastic", "neo-hooke"), default="elastic",
                   help="*ELASTIC or *HYPERELASTIC, NEO HOOKE (C10 = mu/2, D1 = 2/K)")
    d.add_argument("--friction", type=float, default=0.0, help="Coulomb mu (App. A1: 0.01); 0 = frictionless")
    d.add_argument("--contact", choices=("penalty", "hard"), default="penalty",
                   help="penalty: pressure = k overclosure as in dolfinx; hard: the paper's")
    d.add_argument("--contact-type", choices=("surface to surface", "node to surface"), default="surface to surface")
    d.add_argument("--rigid-shape", choices=("sphere", "paraboloid"), default="sphere",
                   help="the rigid surface: the sphere, or z = r^2/2R (dolfinx's default paraboloid gap)")
    d.add_argument("--units", choices=("mm", "si"), default="mm", help="mm, N, MPa, t/mm^3, s (default) or SI")


def export(args) -> int:
    """Write the deck of `coatimpact export`; prints what was written."""
    from analytic.cli import case_from_args
    try:
        from meshing.abaqus_deck import DeckOptions, impact_deck, static_deck
        from fem.static import StaticSettings
        from fem.dynamic import DynamicSettings
    except ImportError as exc:
        error(f"export needs the FEM stack (pip install 'coatimpact[fem]'): {exc}")
        return 2
    try:
        case = case_from_args(args)
        opts = DeckOptions(dialect=args.dialect, nlgeom=args.nlgeom, material=args.material, friction=args.friction,
                           contact=args.contact, contact_type=args.contact_type, rigid_shape=args.rigid_shape,
                           units=args.units)
        if args.kind == "static":
            s = StaticSettings(degree=args.degree, contact_size=args.contact_size, penalty_factor=args.penalty_factor,
                               max_depth_ratio=args.max_depth_ratio, load_steps=args.load_steps,
                               outer_radius=args.outer_radius or StaticSettings.outer_radius)
            deck = static_deck(case, s, opts)
        else:
            s = DynamicSettings(degree=args.degree, contact_size=args.contact_size, penalty_factor=args.penalty_factor,
                                steps_per_contact=args.steps_per_contact, alpha=args.alpha,
                                fixed_bottom=args.fixed_bottom, outer_radius=args.outer_radius)
            deck = impact_deck(case, s, opts)
        path = deck.write(args.out)
    except (ValueError, OSError) as exc:
        if args.debug:
            raise
        error(f"export: {exc}")
        return 2
    c, m = deck.counts, deck.model
    print(f"wrote {path}: {args.kind} deck ({opts.dialect}), units {opts.scale['text']}")
    print(f"nodes {c['nodes']}, elements {c['elements']}, top faces {c['top_faces']}, node sets "
          + ", ".join(f"{k} {v}" for k, v in c["nsets"].items()))
    print(f"mesh {m['mesh_settings']}, outer radius {m['outer_radius']:.4g} m, penalty {m['penalty']:.4e} Pa/m")
    if args.kind == "static":
        print(f"reference node {deck.ref_node} pushed to delta = {m['depth']:.4g} m in {m['load_steps']} increments")
    else:
        print(f"dt = {m['time_step']:.4g} s, step {m['total_time']:.4g} s, sphere mass {m['sphere_mass']:.4g} kg "
              f"(deck: {m['mass_in_deck']:.4g} kg = ring total / {m['sector_factor']:g}), V0 = {m['velocity']:g} m/s")
    if opts.dialect == "ccx":
        print("ccx: the total force is 180 x the printed one (2 degree sector); run: ccx -i "
              + os.path.splitext(os.path.basename(path))[0])
    return 0


def fem_settings(case, resolution: str, kinematics: str, gap: str) -> list:
    """The DynamicSettings of the three resolutions (coarse to fine, h and dt refined by 2 together)."""
    from fem.dynamic import DynamicSettings, default_contact_size
    h = default_contact_size(case)   # min(2h1/10, a_m/12): follows the predicted contact radius
    steps = (50, 100, 200) if resolution == "quick" else (100, 200, 400)
    return [DynamicSettings(contact_size=h * f, steps_per_contact=n, kinematics=kinematics, gap=gap)
            for f, n in zip((4.0, 2.0, 1.0), steps)]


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
    solver = {"schur": "Schur", "condensed": "condensed Newton", "newton": "Newton"}.get(
        getattr(s, "step_solver", None), "Schur" if s.use_schur else "Newton")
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
    if args.command == "export":
        return export(args)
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

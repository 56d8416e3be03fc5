"""`coatimpact export`: the project's FEM model of one case as a CalculiX/Abaqus .inp deck (coatimpact.calculix).

The deck mirrors the dolfinx run of the same settings: fem.static.StaticSettings (the indentation of Appendix A2,
plate bottom fixed) or fem.dynamic.DynamicSettings (the impact, outer edge fixed), with the deck's own options
(calculix.options.DeckOptions: dialect, NLGEOM, material, friction, contact, rigid surface, units).
"""
from __future__ import annotations

import os

from coatimpact.analytic.case_args import add_case_arguments, case_from_args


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
    d = e.add_argument_group("deck (calculix.options.DeckOptions)")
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


def settings_of(args):
    """The StaticSettings or DynamicSettings of the parsed options (--kind)."""
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.fem.static import StaticSettings
    if args.kind == "static":
        return StaticSettings(degree=args.degree, contact_size=args.contact_size, penalty_factor=args.penalty_factor,
                              max_depth_ratio=args.max_depth_ratio, load_steps=args.load_steps,
                              outer_radius=args.outer_radius or StaticSettings.outer_radius)
    return DynamicSettings(degree=args.degree, contact_size=args.contact_size, penalty_factor=args.penalty_factor,
                           steps_per_contact=args.steps_per_contact, alpha=args.alpha,
                           fixed_bottom=args.fixed_bottom, outer_radius=args.outer_radius)


def write_deck(args) -> list[str]:
    """Write the deck of `coatimpact export` from its parsed options; the lines that say what was written.
    ImportError without the FEM stack; ValueError / OSError for a bad case, setting or path."""
    from coatimpact.calculix.deck import DeckOptions, impact_deck, static_deck
    case = case_from_args(args)
    opts = DeckOptions(dialect=args.dialect, nlgeom=args.nlgeom, material=args.material, friction=args.friction,
                       contact=args.contact, contact_type=args.contact_type, rigid_shape=args.rigid_shape,
                       units=args.units)
    deck = (static_deck if args.kind == "static" else impact_deck)(case, settings_of(args), opts)
    path = deck.write(args.out)
    c, m = deck.counts, deck.model
    lines = [f"wrote {path}: {args.kind} deck ({opts.dialect}), units {opts.scale['text']}",
             f"nodes {c['nodes']}, elements {c['elements']}, top faces {c['top_faces']}, node sets "
             + ", ".join(f"{k} {v}" for k, v in c["nsets"].items()),
             f"mesh {m['mesh_settings']}, outer radius {m['outer_radius']:.4g} m, penalty {m['penalty']:.4e} Pa/m"]
    if args.kind == "static":
        lines.append(f"reference node {deck.ref_node} pushed to delta = {m['depth']:.4g} m in {m['load_steps']} "
                     "increments")
    else:
        lines.append(f"dt = {m['time_step']:.4g} s, step {m['total_time']:.4g} s, sphere mass "
                     f"{m['sphere_mass']:.4g} kg (deck: {m['mass_in_deck']:.4g} kg = ring total / "
                     f"{m['sector_factor']:g}), V0 = {m['velocity']:g} m/s")
    if opts.dialect == "ccx":
        lines.append("ccx: the total force is 180 x the printed one (2 degree sector); run: ccx -i "
                     + os.path.splitext(os.path.basename(path))[0])
    return lines

"""The Fig. 4 cases and the FEM points of `make verify-fig4`, which the studies that reuse its runs share.

The cases are the Table A2 rows lambda = 0.1, 0.3, 0.6, 1.2 (FIG4_LAMBDAS; `fig4_case`: V0 recomputed by Eq. 19
where the printed row misses its lambda), each run at the preset's three resolutions (`resolutions`: contact
element h, time step and penalty refined together), with the plate deflection read at PROBE_RADII (Fig. 9).
`fig4_points` lists every FEM run of the job: those impacts, the film on a rigid base (lambda -> 0), an
outer-radius check, one impact with the paper's friction and the static gamma of each case (verification.chain).
"""
from __future__ import annotations

from typing import NamedTuple

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.plate import dissipation_factor_eq19, velocity_for_dissipation_factor
from coatimpact.analytic.table_a2 import TABLE_A2
from coatimpact.fem.dynamic import DynamicSettings
from coatimpact.meshing.sizing import LADDERS, PAPER_CONTACT_SIZE, preset_name
from coatimpact.runs.sweep import SweepPoint
from coatimpact.verification import chain

FIG4_LAMBDAS = (0.1, 0.3, 0.6, 1.2)
PROBE_RADII = (1e-3, 2e-3, 4e-3)
#: The Fig. 4 case whose plate deflection away from the centre is Fig. 9.
FIG9_LAMBDA = 0.6
#: The paper's tangential penalty friction (Appendix A1: mu = 0.01; fem.friction), run on one impact.
FRICTION = 0.01
FRICTION_LABEL = f"lambda=0.6 friction={FRICTION:g}"


def fig4_case(lam: float):
    """The Table A2 row labelled lam; if its (h2, V0) do not give lam by Eq. 19 within 1 %, V0 is recomputed
    for the printed h2 (Eq. 19: lambda ~ V0^(1/3)). Returns (case, note)."""
    row = next(r for r in TABLE_A2 if abs(r[0] - lam) < 1e-9)
    case = table_a1_case(row[1] * 1e-3, row[2])
    got = dissipation_factor_eq19(case)
    if abs(got / lam - 1) <= 0.01:
        return case, f"Table A2 row: h2 = {row[1]} mm, V0 = {row[2]} m/s (Eq. 19 gives {got:.4f})"
    v0 = velocity_for_dissipation_factor(case, lam)
    new = case.with_(impact_velocity=v0)
    return new, (f"Table A2 row h2 = {row[1]} mm, V0 = {row[2]} m/s gives lambda = {got:.3f} by Eq. 19, not {lam}; "
                 f"V0 recomputed to {v0:.3f} m/s (Eq. 19 gives {dissipation_factor_eq19(new):.4f})")


def resolutions(preset: str) -> tuple[tuple[float, int], ...]:
    """(contact element size [m], time steps per theory t_t), coarse to fine: the preset's ladder
    (meshing.sizing.LADDERS; h, dt and the penalty refined together by REFINEMENT) at the paper's element
    PAPER_CONTACT_SIZE = 2h1/10 (every Fig. 4 case has 2h1 = 0.1 mm)."""
    return LADDERS[preset].sizes(PAPER_CONTACT_SIZE)


class Fig4Points(NamedTuple):
    """The points of verify-fig4 (`points`, in sweep order) and which run each is, the key its run is found by
    (SweepOutcome.run(point)): `impact[lam, (h, n)]` a Fig. 4 case at a resolution, `rigid_base` the film on a rigid
    base (case `rigid`), `outer_radius` the outer-radius check, `friction` the run with the paper's friction,
    `static[lam]` the static indentation of verification.chain; `cases`, `notes`: the Fig. 4 cases by lambda."""
    points: list
    cases: dict
    notes: dict
    rigid: object
    impact: dict
    rigid_base: SweepPoint
    outer_radius: SweepPoint
    friction: SweepPoint
    static: dict


def fig4_points(quick: bool, kinematics: str = "small", gap: str = "paraboloid") -> Fig4Points:
    """The FEM runs of verify-fig4: each Fig. 4 case at three resolutions, the rigid-base limit, an outer-radius
    check, one impact with friction and the static gamma of each case (Fig4Points)."""
    # a tail of one contact duration after separation shows the plate response (Fig. 9); the outer radius
    # 2 r_R keeps edge reflections out until about 2 t_t (checked against 4 r_R below)
    model = dict(kinematics=kinematics, gap=gap, tail_factor=1.0)
    res_pair = resolutions(preset_name(quick))
    cases, notes = {}, {}
    for lam in FIG4_LAMBDAS:
        cases[lam], notes[lam] = fig4_case(lam)
    rigid = table_a1_case(0.3e-3, 20.0).with_(plate_youngs_modulus=4e13)   # lambda -> 0: film on a rigid base
    impact = {}
    for lam in FIG4_LAMBDAS:
        for h, n in res_pair:
            impact[lam, (h, n)] = SweepPoint(cases[lam], DynamicSettings(contact_size=h, steps_per_contact=n,
                                                                         probe_radii=PROBE_RADII, **model),
                                             f"lambda={lam} h={h} n={n}")
    h, n = res_pair[-1]
    rigid_base = SweepPoint(rigid, DynamicSettings(contact_size=h, steps_per_contact=n, fixed_bottom=True,
                                                   outer_radius=4e-3, **model), "rigid base (lambda -> 0)")
    h, n = res_pair[0]
    outer = SweepPoint(cases[0.6], DynamicSettings(contact_size=h, steps_per_contact=n, radius_safety=4.0,
                                                   probe_radii=PROBE_RADII, **model), "lambda=0.6 outer radius x2")
    h, n = res_pair[-1]     # the paper's friction on one impact, at the finest resolution (beside the frictionless run)
    friction = SweepPoint(cases[0.6], DynamicSettings(contact_size=h, steps_per_contact=n, probe_radii=PROBE_RADII,
                                                      friction=FRICTION, **model), FRICTION_LABEL)
    # our gamma in the setting of the finest impact runs (verification.chain)
    fine = impact[FIG4_LAMBDAS[0], res_pair[-1]].settings
    static = {lam: SweepPoint(chain.static_case(cases[lam]), chain.static_settings(fine), f"static lambda={lam}")
              for lam in FIG4_LAMBDAS}
    points = [*impact.values(), rigid_base, outer, friction, *static.values()]
    return Fig4Points(points, cases, notes, rigid, impact, rigid_base, outer, friction, static)

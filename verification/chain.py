"""One chain from the static law to the impact: the theory run with OUR gamma beside the paper's.

The impact FEM and the theory differ for two reasons, which this module separates:
- the contact law: the paper's gamma (Eqs. 63, 64, fitted to Abaqus) against the gamma our own static FEM gives in
  the setting of the impact run (same kinematics, gap, nodal contact discretisation and element size);
- the plate model: Zener's plate (Eqs. 4-7, 15) with our gamma against the FEM plate.

Our gamma is measured for each impact case itself (its film and its plate, 2h2 thick, bottom fixed), at the
depth the paper calibrates at (delta/2h1 = 0.4, Appendix A2), with Zener's depth definition (Eq. 4): the sphere
displacement minus the plate-midplane deflection at the axis (`IndentationResult.gamma_midplane`), the same
definition as the dynamic FEM's compared depth (`depth_plate` = s - U). The sphere-minus-bottom gamma is listed
beside it.

  contact-law error  = ODE(our gamma) / ODE(paper's gamma) - 1
  plate-model error  = FEM / ODE(our gamma) - 1
  total              = FEM / ODE(paper's gamma) - 1 = (1 + contact-law) (1 + plate-model) - 1
"""
from __future__ import annotations

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.impact_record import ImpactScalars
from coatimpact.analytic.contact import contact_gamma
from coatimpact.analytic.validity import GAMMA_DEPTH_RATIO
from coatimpact.analytic.ode import solve_reference
from coatimpact.analytic.plate import dissipation_factor, time_scale
from coatimpact.fem.results import IndentationResult
from coatimpact.runs.report import Section

#: Depth ratio delta/2h1 at which gamma is read (the paper's calibration depth, Appendix A2).
CALIBRATION_DEPTH_RATIO = GAMMA_DEPTH_RATIO
#: Dimensional impact scalars compared (field of the FEM's ImpactScalars, label).
QUANTITIES = (("max_depth_plate", "d_m"), ("contact_duration", "t_t"), ("restitution", "e"))


def static_settings(dynamic_settings):
    """StaticSettings in the impact run's setting: kinematics, gap, nodal contact, element size and penalty factor."""
    from coatimpact.fem.static import StaticSettings
    s = dynamic_settings
    return StaticSettings(kinematics=s.kinematics, gap=s.gap, degree=s.degree, contact="nodal",
                          contact_size=s.contact_size, penalty_factor=s.penalty_factor,
                          max_depth_ratio=CALIBRATION_DEPTH_RATIO)


def static_case(case: CoatedPlateCase) -> CoatedPlateCase:
    """The impact case without its velocity (a static indentation of the same film and plate)."""
    return case.with_(impact_velocity=None)


def ode_scalars(case: CoatedPlateCase, gamma: float | None = None) -> dict:
    """d_m [m], t_t [s], e [-] and lambda of the deep ODE (Eq. 15) for `case` with `gamma` (None: Eqs. 63, 64)."""
    c = case if gamma is None else case.with_(gamma=gamma)
    lam, T = dissipation_factor(c), time_scale(c)
    ref = solve_reference(lam)
    return dict(lam=lam, gamma=contact_gamma(c), max_depth_plate=ref.max_depth * T * c.impact_velocity,
                contact_duration=ref.contact_duration * T, restitution=ref.restitution)


def split_errors(case: CoatedPlateCase, static: IndentationResult, fem_scalars: ImpactScalars) -> dict:
    """The chain for one case, from its static run (its gamma_midplane_final and gamma_final) and its impact's
    scalars: our gamma (both depth definitions), the ODE with each gamma, and per quantity the contact-law,
    plate-model and total errors [relative]."""
    ours = float(static.gamma_midplane_final)
    paper_ode, our_ode = ode_scalars(case), ode_scalars(case, ours)
    rows = {}
    for key, label in QUANTITIES:
        fem, p, o = getattr(fem_scalars, key), paper_ode[key], our_ode[key]
        rows[label] = dict(fem=fem, ode_paper=p, ode_ours=o, contact_law=o / p - 1, plate_model=fem / o - 1,
                           total=fem / p - 1)
    return dict(gamma_paper=paper_ode["gamma"], gamma_ours=ours, gamma_ours_bottom=float(static.gamma_final),
                lam_paper=paper_ode["lam"], lam_ours=our_ode["lam"], rows=rows)


#: The name of the chain's report section.
CHAIN_SECTION = "The chain: the contact law's error and the plate model's error"


def report_section(chains: dict, setting: str) -> tuple[Section, list[str]]:
    """The report section (coatimpact.runs.report.Section) and the verdict lines (computed), from
    {lambda: split_errors(...)}."""
    lines = [f"Our gamma: static FEM of each case ({setting}, plate bottom fixed) at delta/2h1 = "
             f"{CALIBRATION_DEPTH_RATIO}, with Zener's depth (sphere minus plate midplane, Eq. 4; the impact FEM's "
             "compared depth). Contact-law error = ODE(our gamma)/ODE(paper's gamma) - 1; plate-model error = "
             "FEM/ODE(our gamma) - 1 (verification/chain.py).", "",
             "| lambda (paper's gamma) | gamma paper (Eq. 63, 64) | gamma ours (midplane depth) | gamma ours (sphere - "
             "bottom) | lambda (our gamma) |", "|---|---|---|---|---|"]
    for lam, c in chains.items():
        lines.append(f"| {lam} | {c['gamma_paper']:.4f} | {c['gamma_ours']:.4f} | {c['gamma_ours_bottom']:.4f} | "
                     f"{c['lam_ours']:.4f} |")
    lines += ["", "| lambda | quantity | FEM | ODE, paper's gamma | ODE, our gamma | contact-law error | "
              "plate-model error | total |", "|---|---|---|---|---|---|---|---|"]
    for lam, c in chains.items():
        for label, r in c["rows"].items():
            lines.append(f"| {lam} | {label} | {r['fem']:.5g} | {r['ode_paper']:.5g} | {r['ode_ours']:.5g} | "
                         f"{100 * r['contact_law']:+.2f} % | {100 * r['plate_model']:+.2f} % | {100 * r['total']:+.2f} % |")
    verdicts = []
    for _, label in QUANTITIES:
        law = [100 * c["rows"][label]["contact_law"] for c in chains.values()]
        plate = [100 * c["rows"][label]["plate_model"] for c in chains.values()]
        if law:
            verdicts.append(f"{label}: contact-law error {min(law):+.2f} to {max(law):+.2f} %, plate-model error "
                            f"{min(plate):+.2f} to {max(plate):+.2f} % (lambda = "
                            + ", ".join(str(lam) for lam in chains) + f"; {setting})")
    return Section(CHAIN_SECTION, lines + [""]), verdicts

"""The calibration's points: the static FEM cases of `make calibrate-gamma` and the sweeps that run them.

The gamma1 sweeps (Eq. 63: a grid over (E2/E1, R/2h1) and the Fig. 2 points, per film setting), the gamma2 sweep
(Eq. 64: (nu1, nu2) at (18, 9), the committed setting), the one-at-a-time sensitivity variations around (18, 9)
(mesh, penalty, film model, plate, outer radius, element degree, load steps, a locking check) and the film model
x plate thickness sweep that asks which setting reproduces the paper's gamma; the static settings of every one of
them (`base_settings`: the preset's resolution, Appendix A1's static indentation to delta/(2h1) = 0.4 of
Appendix A2), and `run_sweeps`, which runs (or resumes) them all.
"""
from __future__ import annotations

import math
from pathlib import Path

from coatimpact.calibration.cases import (DEPTH_RATIO, FIG2_PAIRS, PLATE_DEPTH_FACTOR, gamma1_grid, gamma2_grid,
                                          max_contact_radius, static_case)
from coatimpact.fem.static import StaticSettings
from coatimpact.meshing.sizing import CALIBRATION_LEVELS, preset_name
from coatimpact.runs.sweep import SweepPoint, run_sweep
from coatimpact.runs.text import describe_static


#: The setting whose coefficients are committed (see the report for why).
COMMITTED = ("neo-hookean", "sphere")
SETTINGS_COMPARED = (("small", "paraboloid"), ("neo-hookean", "sphere"))
#: A third gamma1 sweep in full runs only: Hencky (log strain), the closest to a linear-elastic material under NLGEOM.
SETTINGS_FULL_ONLY = (("hencky", "sphere"),)
#: The film models of the setting sweep (`setting_points`), each with its default gap (fem.film_models): a new film
#: model joins the calibration by being named here.
SETTING_MODELS = ("small", "neo-hookean", "hencky", "abaqus-nlgeom", "neo-hookean-abaqus")
#: (E2/E1, R/2h1) of the Fig. 4 cases (Table A1: E2/E1 = 72/4, R/2h1 = 0.9/0.1).
FIG4_RATIOS = (18.0, 9.0)


def base_settings(quick: bool, kinematics="small", gap="paraboloid", **kw) -> StaticSettings:
    """The sweeps' static settings: the preset's CALIBRATION_LEVELS (meshing.sizing) element and load steps."""
    level = CALIBRATION_LEVELS[preset_name(quick)]
    return StaticSettings(kinematics=kinematics, gap=gap, load_steps=level.load_steps,
                          contact_size=level.contact_size(), max_depth_ratio=DEPTH_RATIO, **kw)


def gamma1_points(quick, kinematics, gap):
    grid = gamma1_grid(3, 3) if quick else gamma1_grid(7, 7)
    s = base_settings(quick, kinematics, gap)
    pts = [SweepPoint(static_case(m, r), s, f"{kinematics}/{gap} E2/E1={m:.3g} R/2h1={r:.3g}") for m, r in grid]
    pts += [SweepPoint(static_case(m, r), s, f"{kinematics}/{gap} Fig.2 R/2h1={r} E2/E1={m}") for r, m in FIG2_PAIRS]
    return pts


def gamma2_points(quick, kinematics, gap):
    s = base_settings(quick, kinematics, gap)
    return [SweepPoint(static_case(18, 9, nu1=a, nu2=b), s, f"{kinematics}/{gap} nu1={a} nu2={b}")
            for a, b in gamma2_grid(quick)]


class SensitivityPoints(list):
    """The points of the sensitivity sweep (a list, the baseline first) and the ones the report reads, by role:
    `mesh` the convergence triple (contact element size 2h, h, h/2), `penalty` penalty x 10, `committed` the
    committed film model (COMMITTED), `film_models` the baseline and every other kinematics and gap."""

    def __init__(self, variants: list, roles: dict):
        super().__init__(SweepPoint(c, s, label) for label, c, s in variants)
        at = {label: p for (label, _, _), p in zip(variants, self)}
        self.mesh = tuple(at[label] for label in roles["mesh"])
        self.penalty, self.committed = at[roles["penalty"]], at[roles["committed"]]
        self.film_models = tuple(at[label] for label in roles["film_models"])


def sensitivity_points(quick) -> SensitivityPoints:
    """One-at-a-time variations around (E2/E1, R/2h1) = (18, 9), small strain, paraboloid gap; the first three
    points are the baseline and the contact element size 2h and h/2 (the mesh-convergence triple with the
    baseline's h, the penalty k = factor E1'/h with it)."""
    base = base_settings(quick)
    d = base.as_dict()
    variants = [(f"baseline ({describe_static(base)}, plate {PLATE_DEPTH_FACTOR:g} a_max)", static_case(18, 9), base),
                ("contact element size x 2", static_case(18, 9),
                 StaticSettings(**{**d, "contact_size": d["contact_size"] * 2})),
                ("contact element size / 2", static_case(18, 9),
                 StaticSettings(**{**d, "contact_size": d["contact_size"] / 2}))]
    film_models = {}
    for kin in ("small", "neo-hookean", "hencky"):
        for gap in ("paraboloid", "sphere"):
            if (kin, gap) != ("small", "paraboloid"):
                film_models[kin, gap] = f"kinematics {kin}, gap {gap}"
                variants.append((film_models[kin, gap], static_case(18, 9),
                                 StaticSettings(**{**d, "kinematics": kin, "gap": gap})))
    for f in (2.0, 4.0, 8.0):
        variants.append((f"plate thickness {f:g} a_max", static_case(18, 9, plate_depth_factor=f), base))
    variants.append(("penalty x 10", static_case(18, 9),
                     StaticSettings(**{**d, "penalty_factor": 10 * d["penalty_factor"]})))
    variants.append(("outer radius x 2", static_case(18, 9),
                     StaticSettings(**{**d, "outer_radius": 2 * d["outer_radius"]})))
    variants.append(("P1 elements", static_case(18, 9), StaticSettings(**{**d, "degree": 1})))
    variants.append(("load steps x 2", static_case(18, 9), StaticSettings(**{**d, "load_steps": 2 * d["load_steps"]})))
    # volumetric locking check for gamma2 near incompressibility (committed model, P2 vs P3)
    nh = {**d, "kinematics": COMMITTED[0], "gap": COMMITTED[1]}
    for deg in (2, 3):
        variants.append((f"nu1 = 0.49, {COMMITTED[0]}/{COMMITTED[1]}, P{deg} (locking check)",
                         static_case(18, 9, nu1=0.49), StaticSettings(**{**nh, "degree": deg})))
    roles = dict(mesh=[variants[i][0] for i in (1, 0, 2)], penalty="penalty x 10",
                 committed=film_models[COMMITTED], film_models=[variants[0][0], *film_models.values()])
    return SensitivityPoints(variants, roles)


#: Plate thicknesses of the setting sweep (Abaqus-equivalent settings): the paper states only "greater than twice the
#: maximum contact radius"; from that bound to 10 mm. A string "<f> a_max" is a multiple of a_max, else metres.
PLATE_THICKNESSES_FULL = ("2 a_max", "3 a_max", 1e-3, 10e-3)
PLATE_THICKNESSES_QUICK = ("2 a_max", 10e-3)


def plate_factor(thickness, radius_ratio: float) -> float:
    """The plate thickness as a multiple of a_max (calibration.cases.static_case's plate_depth_factor)."""
    if isinstance(thickness, str):
        return float(thickness.split()[0])
    return thickness / max_contact_radius(radius_ratio)


def thickness_label(thickness) -> str:
    return thickness if isinstance(thickness, str) else f"{thickness * 1e3:g} mm"


def plate_thickness_of(case):
    """The entry of PLATE_THICKNESSES_FULL (the quick ones are among them) a setting-sweep case's plate was built
    from (setting_points: plate_depth_factor = plate_factor(entry, R/2h1)); ValueError for another plate."""
    for th in PLATE_THICKNESSES_FULL:
        built = plate_factor(th, case.radius_ratio) * max_contact_radius(case.radius_ratio)
        if math.isclose(case.plate_thickness, built, rel_tol=1e-9):
            return th
    raise ValueError(f"plate thickness {case.plate_thickness:.6g} m is none of the setting sweep's "
                     f"{', '.join(map(thickness_label, PLATE_THICKNESSES_FULL))}")


def setting_group(point: SweepPoint) -> str:
    """The film model and plate of a setting-sweep point, from its settings and case ('small/paraboloid plate
    2 a_max')."""
    s = point.settings
    return f"{s.kinematics}/{s.gap} plate {thickness_label(plate_thickness_of(point.case))}"


def ratio_pair(point: SweepPoint) -> tuple[str, str]:
    """(R/2h1, E2/E1) of a point's case, as the report prints them."""
    return f"{point.case.radius_ratio:g}", f"{point.case.modulus_ratio:g}"


def setting_points(quick: bool) -> list[SweepPoint]:
    """The film models of SETTING_MODELS, each with its default gap (fem.film_models: small strain with the
    paraboloid gap, finite strain with the exact sphere) x plate thickness, at (18, 9) and the Fig. 2 points: which
    setting reproduces the paper's gamma?"""
    from coatimpact.fem.film_models import FILM_MODELS
    pairs = ((FIG4_RATIOS[1], FIG4_RATIOS[0]),) + (FIG2_PAIRS[:1] if quick else FIG2_PAIRS)
    pts = []
    for kin in SETTING_MODELS:
        gap = FILM_MODELS[kin].default_gap
        s = base_settings(quick, kin, gap)
        for th in (PLATE_THICKNESSES_QUICK if quick else PLATE_THICKNESSES_FULL):
            for r, m in pairs:
                pts.append(SweepPoint(static_case(m, r, plate_depth_factor=plate_factor(th, r)), s,
                                      f"setting {kin}/{gap} plate {thickness_label(th)} R/2h1={r:g} E2/E1={m:g}"))
    return pts


def ratios(point: SweepPoint):
    c = point.case
    return c.modulus_ratio, c.radius_ratio


def gamma1_settings(quick: bool, skip_extra: bool = False) -> tuple:
    """The (kinematics, gap) of the gamma1 sweeps: SETTINGS_COMPARED, plus SETTINGS_FULL_ONLY in full runs unless
    skipped (they are compared in the report; the committed coefficients do not depend on them)."""
    return SETTINGS_COMPARED + (() if quick or skip_extra else SETTINGS_FULL_ONLY)


def run_sweeps(quick: bool, out: Path, workers: int, skip_extra: bool = False, skip_setting: bool = False) -> dict:
    """All static sweeps of the calibration: {name: (points, outcome)} (resumable, one HDF5 file per case)."""
    tag = "quick" if quick else "full"
    sweeps = {}
    for kin, gap in gamma1_settings(quick, skip_extra):
        pts = gamma1_points(quick, kin, gap)
        sweeps[("gamma1", kin, gap)] = (pts, run_sweep(pts, out / f"sweep_{tag}_gamma1_{kin}_{gap}", workers))
    pts = gamma2_points(quick, *COMMITTED)
    sweeps[("gamma2",) + COMMITTED] = (pts, run_sweep(pts, out / f"sweep_{tag}_gamma2_{COMMITTED[0]}_{COMMITTED[1]}",
                                                        workers))
    pts = sensitivity_points(quick)
    sweeps[("sensitivity",)] = (pts, run_sweep(pts, out / f"sweep_{tag}_sensitivity", workers))
    if not (skip_extra or skip_setting):
        pts = setting_points(quick)
        sweeps[("setting",)] = (pts, run_sweep(pts, out / f"sweep_{tag}_setting", workers))
    return sweeps


def grid_size(quick: bool) -> int:
    return len(gamma1_grid(3, 3) if quick else gamma1_grid(7, 7))

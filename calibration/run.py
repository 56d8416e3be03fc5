"""`make calibrate-gamma`: static FEM sweeps, refit of gamma1 (Eq. 63) and gamma2 (Eq. 64),
Fig. 2, Fig. A3, the sensitivity table and a markdown report (Appendix A1, A2).

`--quick` runs a coarse version (3 x 3 gamma1 grid, coarse mesh) in about a minute. The new coefficients are
written to `<out>/gamma_coefficients.json`; they replace the committed package data
(analytic/data/gamma_coefficients.json) only with `--promote` (full runs only). The exit code is non-zero when
any FEM case failed (the report and the figures are still written from the cases that succeeded).
"""
from __future__ import annotations

import json
import math
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from coatimpact.runs.job import job_main
from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.contact import (DEFAULT_COEFFICIENTS, PAPER_G, PAPER_GAMMA1_COD, PAPER_GAMMA2_COD, gamma1,
                                         gamma1_formula, gamma2_formula, gamma_source, hertz_force, conway_force)
from coatimpact.calibration.cases import (DEPTH_RATIO, FIG2_PAIRS, FILM_MODULUS, FILM_THICKNESS, PLATE_DEPTH_FACTOR, gamma1_grid,
                                          max_contact_radius,
                               gamma2_grid, static_case)
from coatimpact.calibration.fit import (approach_to_one, bootstrap_gamma1, fit_gamma1, fit_gamma1_wellposed,
                                        fit_gamma2)
from coatimpact.runs.convergence import observed_order
from coatimpact.runs.summary import write_findings
from coatimpact.runs.sweep import SweepError, SweepPoint, run_sweep
from coatimpact.fem.static import StaticSettings
from coatimpact.meshing.sizing import CALIBRATION_LEVELS, preset_name
from coatimpact.runs.provenance import provenance
from coatimpact.runs.summary import JobHeading, claim_row, verdict as claim_verdict, write_summary
from coatimpact.runs.text import describe_static, md_table

#: The setting whose coefficients are committed (see the report for why).
COMMITTED = ("neo-hookean", "sphere")
SETTINGS_COMPARED = (("small", "paraboloid"), ("neo-hookean", "sphere"))
#: A third gamma1 sweep in full runs only: Hencky (log strain), the closest to a linear-elastic material under NLGEOM.
SETTINGS_FULL_ONLY = (("hencky", "sphere"),)
#: (E2/E1, R/2h1) of the Fig. 4 cases (Table A1: E2/E1 = 72/4, R/2h1 = 0.9/0.1).
FIG4_RATIOS = (18.0, 9.0)
#: The committed coefficients (package data), replaced only by --promote.
COMMITTED_FILE = DEFAULT_COEFFICIENTS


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
    """Every film model of the solvers (fem.elasticity.KINEMATICS; small strain with the paraboloid gap, finite
    strain with the exact sphere) x plate thickness, at (18, 9) and the Fig. 2 points: which setting reproduces the
    paper's gamma?"""
    from coatimpact.fem.elasticity import KINEMATICS
    pairs = ((FIG4_RATIOS[1], FIG4_RATIOS[0]),) + (FIG2_PAIRS[:1] if quick else FIG2_PAIRS)
    pts = []
    for kin in KINEMATICS:
        gap = "paraboloid" if kin == "small" else "sphere"
        s = base_settings(quick, kin, gap)
        for th in (PLATE_THICKNESSES_QUICK if quick else PLATE_THICKNESSES_FULL):
            for r, m in pairs:
                pts.append(SweepPoint(static_case(m, r, plate_depth_factor=plate_factor(th, r)), s,
                                      f"setting {kin}/{gap} plate {thickness_label(th)} R/2h1={r:g} E2/E1={m:g}"))
    return pts


def setting_section(sweeps: dict, paper_rms: float) -> tuple[list[str], list[str]]:
    """Report lines and findings of the setting sweep: per (kinematics, plate thickness) the FEM gamma against
    the paper's Eq. (63) at each point, and whether all lie within the paper's own fitting error."""
    if ("setting",) not in sweeps:
        return [], []
    pts, res = sweeps[("setting",)]
    groups: dict = {}
    for p in pts:
        groups.setdefault(setting_group(p), []).append((p, res.run(p)))
    pair_names = list(dict.fromkeys(map(ratio_pair, pts)))
    rows, hits = [], []
    for name, members in groups.items():
        devs = {}
        for p, r in members:
            if r is not None:
                paper = float(gamma1_formula(p.case.modulus_ratio, p.case.radius_ratio, PAPER_G))
                devs[ratio_pair(p)] = r.gamma_final / paper - 1
        ok = len(devs) == len(members) and all(abs(d) <= paper_rms for d in devs.values())
        if ok:
            hits.append(name)
        rows.append((name, *(f"{100 * devs[k]:+.1f} %" if k in devs else "failed" for k in pair_names),
                     f"{100 * max(map(abs, devs.values())):.1f} %" if devs else "-", "yes" if ok else "no"))
    lines = ["## Which setting reproduces the paper's gamma? (film model x plate thickness)", "",
             f"FEM gamma (sphere minus bottom, delta/2h1 = {DEPTH_RATIO}) against the paper's Eq. (63) at each point "
             f"(R/2h1, E2/E1); 'reproduces' = every point within the paper's own fitting error "
             f"({100 * paper_rms:.1f} %, the rms residual its COD {PAPER_GAMMA1_COD} implies). Small strain with the paraboloid "
             "gap, finite strain with the exact sphere; other settings as the baseline.", "",
             md_table(rows, ["film model / plate", *(f"R/2h1={r}, E2/E1={m}" for r, m in pair_names),
                          "max |dev|", "reproduces"], escape=False), ""]
    finding = ("Film model x plate thickness (2 a_max to 10 mm) at (18, 9) and the Fig. 2 points: "
               + (f"{', '.join(hits)} reproduce the paper's Eq. (63) within its fitting error"
                  if hits else "no setting reproduces the paper's Eq. (63) within its fitting error")
               + f" ({100 * paper_rms:.1f} %); closest: "
               + min(rows, key=lambda r: float(r[-2].rstrip(' %')) if r[-2] != '-' else 1e9)[0] + ".")
    return lines, [finding]


def ratios(point: SweepPoint):
    c = point.case
    return c.modulus_ratio, c.radius_ratio


def figure2(out, curves, fit_G, caption=""):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(9, 7))
    for ax, (r_ratio, m_ratio), tag in zip(axes.flat, FIG2_PAIRS, "abcd"):
        case = static_case(m_ratio, r_ratio)
        for (kin, gap), res in curves[(r_ratio, m_ratio)].items():
            if res is None:
                continue
            ax.plot(res.depth / case.film_thickness, res.force_contact, "o-", ms=3, label=f"FEM {kin}/{gap}")
        d = np.linspace(0, DEPTH_RATIO * case.film_thickness, 100)
        ax.plot(d / case.film_thickness, gamma1(m_ratio, r_ratio) * conway_force(case, d), "k--",
                label=f"Eq. (2), paper gamma = {gamma1(m_ratio, r_ratio):.3f}")
        g_ours = float(gamma1_formula(min(m_ratio, 100), min(r_ratio, 100), fit_G))
        ax.plot(d / case.film_thickness, g_ours * conway_force(case, d), "r-.", label=f"Eq. (2), our gamma = {g_ours:.3f}")
        ax.plot(d / case.film_thickness, hertz_force(case, d), "g:", label="Hertz")
        ax.set(xlabel=r"$\delta/(2h_1)$", ylabel="F [N]", title=f"({tag}) R/2h1 = {r_ratio}, E2/E1 = {m_ratio}")
        ax.legend(fontsize=6)
    fig.suptitle(caption, fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "fig2.png", dpi=130)
    plt.close(fig)


def figureA3(out, g1_data, G, g2_data, g, caption=""):
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(12, 4.8))
    ax = fig.add_subplot(1, 2, 1)
    x, y, z = (np.array(v) for v in zip(*g1_data))
    yy = np.geomspace(2, 100, 60)
    for m in np.unique(x):
        sel = x == m
        ln = ax.plot(y[sel], z[sel], "o", ms=4, label=f"E2/E1 = {m:.3g}")
        ax.plot(yy, gamma1_formula(m, yy, G), "-", color=ln[0].get_color(), lw=1)
        ax.plot(yy, gamma1_formula(m, yy, PAPER_G), "--", color=ln[0].get_color(), lw=0.8)
    ax.set_xscale("log")
    ax.set(xlabel="R/(2h1)", ylabel="gamma1", title="(a) gamma1: FEM (dots), our Eq. 63 fit (solid), paper's (dashed)")
    ax.legend(fontsize=6)
    ax2 = fig.add_subplot(1, 2, 2)
    n1, n2, v = (np.array(w) for w in zip(*g2_data))
    for nu2 in np.unique(n2):
        m = n2 == nu2
        ax2.plot(n1[m], v[m], "o", label=f"FEM nu2 = {nu2}")
        nn = np.linspace(0, 0.49, 100)
        ax2.plot(nn, gamma2_formula(nn, nu2, g), "-", color=ax2.lines[-1].get_color())
    ax2.set(xlabel="nu1", ylabel="gamma2", title="(b) gamma2 at (18, 9): FEM and Eq. (64) refit")
    ax2.legend(fontsize=7)
    fig.suptitle(caption, fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "figA3.png", dpi=130)
    plt.close(fig)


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


def fit_gamma1_sweeps(sweeps: dict, quick: bool) -> dict:
    """Eq. (63) refitted per setting, with the paper's fit scored on the same points."""
    n_grid = grid_size(quick)
    fits = {}
    for key, (pts, res) in sweeps.items():
        if key[0] != "gamma1":
            continue
        data = [(*ratios(p), r.gamma_final) for p in pts[:n_grid] if (r := res.run(p)) is not None]
        if len(data) < 6:
            raise RuntimeError(f"gamma1 sweep {key[1]}/{key[2]}: only {len(data)} of {n_grid} points succeeded; "
                               "Eq. (63) has 6 coefficients")
        x, y, gam = (np.array(v) for v in zip(*data))
        paper = gamma1_formula(x, y, PAPER_G)
        f = fit_gamma1(x, y, gam) | {"points": len(data), "failed": n_grid - len(data), "data": data}
        f["paper_fit_cod"] = float(1 - np.sum((paper - gam) ** 2) / np.sum((gam - gam.mean()) ** 2))
        f["paper_fit_mean_ratio"] = float(np.mean(gam / paper))
        f["paper_fit_max_dev"] = float(np.max(np.abs(gam / paper - 1)))
        f["paper_fit_rms"] = float(np.sqrt(np.mean((gam - paper) ** 2)))
        # the paper's own fitting error, from its COD on its own surface: rms = sqrt((1 - COD) var(gamma1))
        f["paper_own_rms"] = float(np.sqrt((1 - PAPER_GAMMA1_COD) * np.var(paper)))
        f["reproduces_paper"] = f["paper_fit_rms"] <= f["paper_own_rms"]
        f["wellposed"] = fit_gamma1_wellposed(x, y, gam)
        # bootstrap over the points: the fitted gamma1's spread at the points and at the Fig. 4 case (18, 9)
        f["bootstrap"] = bootstrap_gamma1(x, y, gam, (np.r_[x, FIG4_RATIOS[0]], np.r_[y, FIG4_RATIOS[1]]),
                                          n=40 if quick else 200)
        if len(data) == n_grid:
            side = int(round(np.sqrt(n_grid)))
            f["trend"] = approach_to_one(np.unique(x), np.unique(y), gam.reshape(side, side))
        fits[key[1:]] = f
    return fits


def gamma_reference(pts, res) -> float | None:
    """gamma of the gamma2 sweep's reference point nu1 = nu2 = 0.21 (None if it failed), which gamma2 divides by."""
    return next((r.gamma_final for p in pts if p.case.film_poisson_ratio == 0.21 and p.case.plate_poisson_ratio == 0.21
                 and (r := res.run(p)) is not None), None)


def fit_gamma2_sweep(sweeps: dict) -> tuple[list, dict]:
    pts, res = sweeps[("gamma2",) + COMMITTED]
    ref = gamma_reference(pts, res)
    if ref is None:
        raise RuntimeError("gamma2 sweep: the reference point nu1 = nu2 = 0.21 failed; cannot normalise gamma2")
    data = [(p.case.film_poisson_ratio, p.case.plate_poisson_ratio, r.gamma_final / ref)
            for p in pts if (r := res.run(p)) is not None]
    n1, n2, g2v = (np.array(v) for v in zip(*data))
    return data, fit_gamma2(n1, n2, g2v)


def mesh_error(sweeps: dict) -> float:
    """Relative discretisation error of gamma at (18, 9): |gamma(h/2) - Richardson| / gamma from the 2h, h, h/2
    triple of the sensitivity sweep (the last change when the changes are not monotone; NaN if a run failed)."""
    pts, res = sweeps[("sensitivity",)]
    triple = [res.run(p) for p in pts.mesh]
    if any(r is None for r in triple):
        return float("nan")
    vals = [r.gamma_final for r in triple]
    c = observed_order(*vals)
    return abs(c["extrapolated"] / vals[2] - 1) if c["extrapolated"] is not None else abs(c["change"])


def uncertainty(fit: dict, mesh_rel: float) -> dict:
    """Standard uncertainty of the fitted gamma1 (bootstrap over points, Eq. 63 form) combined with the mesh
    error (taken as a relative systematic at every point), at the points and at the Fig. 4 case."""
    boot = np.array(fit["bootstrap"]["eq63"]["std"])
    values = np.r_[[d[2] for d in fit["data"]], float(gamma1_formula(*FIG4_RATIOS, fit["G"]))]
    total = np.sqrt(boot**2 + (mesh_rel * values) ** 2)
    return dict(bootstrap=boot.tolist(), total=total.tolist(), at_fig4_case=dict(
        ratios=FIG4_RATIOS, gamma1=values[-1], bootstrap_std=boot[-1], mesh_rel=mesh_rel, total_std=total[-1]))


def coefficient_record(quick: bool, fits: dict, g2_data: list, fit2: dict, sweeps: dict) -> dict:
    """The coefficient file: G and g at full precision, their conditioning and uncertainty, and every FEM gamma
    they were fitted to (so that a rerun can be compared point by point)."""
    chosen = fits[COMMITTED]
    pts, res = sweeps[("gamma2",) + COMMITTED]
    unc = uncertainty(chosen, mesh_error(sweeps))
    return {
        "description": "gamma1 (Eq. 63) and gamma2 (Eq. 64) refitted to our static FEM (make calibrate-gamma)",
        "model": {**base_settings(quick, *COMMITTED).as_dict(), "plate_thickness_over_a_max": PLATE_DEPTH_FACTOR,
                  "depth_ratio": DEPTH_RATIO, "film_thickness": FILM_THICKNESS, "film_youngs_modulus": FILM_MODULUS},
        "G": chosen["G"], "G_std": chosen["coefficient_std"], "gamma1_cod": chosen["cod"],
        "gamma1_jacobian_condition": chosen["cond"], "gamma1_rms": chosen["rms"],
        "gamma1_points": [dict(modulus_ratio=a, radius_ratio=b, gamma1_fem=c, gamma1_fit_std=sd, gamma1_bootstrap_std=bs,
                               gamma1_total_std=tot)
                          for (a, b, c), sd, bs, tot in zip(chosen["data"], chosen["point_std"], unc["bootstrap"],
                                                            unc["total"])],
        "gamma1_uncertainty_at_fig4_case": unc["at_fig4_case"],
        "gamma1_wellposed": dict(form="A + B x^p + (C + D x^p) ln y (analytic.contact.gamma1_wellposed)",
                                 coefficients=chosen["wellposed"]["coefficients"], cod=chosen["wellposed"]["cod"],
                                 jacobian_condition=chosen["wellposed"]["cond"],
                                 coefficient_std=chosen["wellposed"]["coefficient_std"]),
        "used_by_the_package": gamma_source(table_a1_case(0.3e-3, 54.398))["gamma1"]["text"],
        "g": fit2["g"], "g_std": fit2["coefficient_std"], "gamma2_cod": fit2["cod"],
        "gamma2_jacobian_condition": fit2["cond"],
        "gamma2_points": [dict(nu1=a, nu2=b, gamma2_fem=c) for a, b, c in g2_data],
        "gamma_reference_point": gamma_reference(pts, res),
        "nu1_range": [0.0, 0.49], "nu2_range": [0.1, 0.45], "quick": quick, "provenance": provenance(),
    }


def failure_lines(sweeps: dict) -> list[str]:
    out = []
    for (pts, res) in sweeps.values():
        out += [f"- {label}: {reason}" for label, reason in getattr(res, "failures", [])]
    return out


def add_arguments(ap) -> None:
    """The options of this job (`python -m` and `coatimpact <job>` share them)."""
    ap.add_argument("--out", default="results/calibration")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--workers", type=int, default=None, help="parallel cases (default: 2 locally, all worker ranks under MPI)")
    ap.add_argument("--skip-extra-settings", action="store_true",
                    help="full run without the extra gamma1 sweeps " + ", ".join("/".join(k) for k in SETTINGS_FULL_ONLY)
                         + " (compared in the report only; the coefficients are the same)")
    ap.add_argument("--skip-setting-sweep", action="store_true",
                    help="full run without the film model x plate thickness sweep (the three gamma1 sweeps, "
                         "gamma2 and the sensitivity only: the run bench/bench_jobs.py times against its 6-min "
                         "target)")
    ap.add_argument("--promote", action="store_true",
                    help=f"replace the committed coefficients ({COMMITTED_FILE}) with this run's (full runs only)")


def main(argv=None) -> int:
    """The job on a parser of its own (tests); the command line is `coatimpact calibrate`."""
    return job_main(sys.modules[__name__], argv)


def run(args, ap) -> int:
    """Run the job with parsed options; `ap` (its parser) reports option conflicts."""
    if args.promote and args.quick:
        ap.error("--promote needs a full run (the quick preset is too coarse to be committed)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()

    sweeps = run_sweeps(args.quick, out, args.workers, args.skip_extra_settings, args.skip_setting_sweep)
    try:
        for pts, outcome in sweeps.values():
            outcome.raise_if_all_failed()
        fits = fit_gamma1_sweeps(sweeps, args.quick)
        g2_data, fit2 = fit_gamma2_sweep(sweeps)
    except (SweepError, RuntimeError) as exc:
        print(f"calibrate-gamma: {exc}", file=sys.stderr)
        for line in failure_lines(sweeps):
            print(line, file=sys.stderr)
        return 1
    coeffs = coefficient_record(args.quick, fits, g2_data, fit2, sweeps)
    coef_path = out / f"gamma_coefficients{'_quick' if args.quick else ''}.json"
    coef_path.write_text(json.dumps(coeffs, indent=2, default=str) + "\n")
    failures = failure_lines(sweeps)
    lines = report(args.quick, out, sweeps, fits, g2_data, fit2, coef_path, time.perf_counter() - t0)
    if failures:
        lines[2:2] = ["**FEM cases that failed (the fits use the others):**", ""] + failures + [""]
    report_name = f"report{'_quick' if args.quick else ''}.md"
    (out / report_name).write_text("\n".join(lines))
    write_job_summary(args.quick, out, calibration_claims(fits[COMMITTED].get("trend"), reproducing_settings(fits),
                                                          fit2["cod"], report_name), failures)
    if not args.quick:
        write_findings(out, "gamma recalibration (results/calibration/report.md)", "make calibrate-gamma",
                       calibration_findings(fits, fit2, sweeps))
    print("\n".join(lines[:40]))
    print(f"wrote {out}/fig2.png, figA3.png, report, {coef_path}")
    if failures:
        print(f"calibrate-gamma: {len(failures)} FEM case(s) failed:\n" + "\n".join(failures), file=sys.stderr)
        if args.promote:
            print("calibrate-gamma: not promoting coefficients from an incomplete run", file=sys.stderr)
        return 1
    if args.promote:
        if "+dirty" in coeffs["provenance"]["code_revision"]:
            print("calibrate-gamma: refusing to promote coefficients computed from a modified tree "
                  f"({coeffs['provenance']['code_revision']}); commit first", file=sys.stderr)
            return 1
        shutil.copyfile(coef_path, COMMITTED_FILE)
        print(f"promoted {coef_path} -> {COMMITTED_FILE}")
    return 0


#: Appendix A2's trend claim, as the paper words it.
TREND_CLAIM = "'gamma1 tends to 1 as E2/E1 and R/(2h1) increase'"
#: The job's figures: (file, caption, the paper figure it shows).
FIGURES = (("fig2.png", "Fig. 2: static F-delta of the FEM against Hertz, Conway and Eq. 2", "Fig. 2"),
           ("figA3.png", "Fig. A3: gamma1 and gamma2 refitted to the static FEM", "Fig. A3"))


def reproducing_settings(fits: dict) -> list[str]:
    """The film settings ('kinematics/gap') whose FEM the paper's gamma1 fit reproduces within its fitting error."""
    return [f"{k[0]}/{k[1]}" for k, v in fits.items() if v["reproduces_paper"]]


def calibration_claims(trend: dict | None, reproducing: list[str], gamma2_cod: float, evidence: str) -> list[dict]:
    """Claim rows (coatimpact.runs.summary) of the calibration: Appendix A2's trend of gamma1 on our FEM points
    (`approach_to_one`'s result, when the fit computed it), whether the paper's Eq. 63 reproduces our FEM within its
    fitting error (`reproducing_settings`), and the COD of our Eq. 64 refit (the paper gives 0.9999, no claim)."""
    claims = []
    if trend:
        claims.append(claim_row(f"App. A2: {TREND_CLAIM} (on our static FEM points)", "App. A2, Fig. A3(a)",
                                "tends to 1", trend["text"], claim_verdict(trend["holds"]), evidence))
    claims.append(claim_row("Eq. 63 (the paper's gamma1 fit) reproduces the static FEM within its fitting error "
                            f"(COD {PAPER_GAMMA1_COD})", "App. A2, Fig. A3(a)", f"COD {PAPER_GAMMA1_COD}",
                            "reproduced for: " + (", ".join(reproducing) or "no setting"),
                            claim_verdict(bool(reproducing)), evidence))
    claims.append(claim_row("Eq. 64 (gamma2) fits the static FEM", "App. A2, Fig. A3(b)", f"COD {PAPER_GAMMA2_COD}",
                            f"refit COD {gamma2_cod:.5f}", claim_verdict(None), evidence))
    return claims


def write_job_summary(quick: bool, out: Path, claims: list[dict], failures: list[str]) -> Path:
    """summary.json (summary_quick.json for --quick, beside report_quick.md: both presets share the folder) of this
    run: its figures, its claim rows and its settings (coatimpact.runs.summary)."""
    figures = [dict(file=f, caption=c, figure=label) for f, c, label in FIGURES if (out / f).exists()]
    settings = (f"static FEM, baseline {describe_static(base_settings(quick))}, plate {PLATE_DEPTH_FACTOR:g} a_max, "
                f"gamma at delta/(2h1) = {DEPTH_RATIO}; mesh convergence and penalty in each figure's title and the report")
    job = JobHeading("calibration", "gamma calibration (static FEM)", "make calibrate-gamma", preset_name(quick))
    return write_summary(out, job, figures, claims, settings,
                         name=f"summary{'_quick' if quick else ''}.json", failures=failures)


def calibration_findings(fits, fit2, sweeps) -> list[str]:
    """The calibration's headline numbers, from the runs."""
    pts_s, res_s = sweeps[("sensitivity",)]
    paper = float(gamma1(18, 9))
    at = ", ".join(f"{r.gamma_final:.3f} ({p.label.replace('kinematics ', '')})" for p in pts_s.film_models
                   if (r := res_s.run(p)) is not None)
    out = [f"Static FEM gamma at (E2/E1, R/2h1) = (18, 9): {at}; the paper's Eq. (63): {paper:.3f}."]
    for k, v in fits.items():
        out.append(f"{k[0]}/{k[1]}: our gamma1 is on average {v['paper_fit_mean_ratio']:.3f} x the paper's fit "
                   f"(max deviation {100 * v['paper_fit_max_dev']:.1f} %); the paper's fit scores COD "
                   f"{v['paper_fit_cod']:.3f} on our {v['points']} points (its own: {PAPER_GAMMA1_COD}), our refit {v['cod']:.4f}"
                   + ("; within the paper's fitting error" if v["reproduces_paper"] else "; beyond the paper's fitting error")
                   + ".")
    c = fits[COMMITTED]
    out.append(f"Eq. (63) is ill-conditioned: cond(J) = {c['cond']:.1e}, and G printed to 5 significant figures moves "
               f"gamma1 by up to {100 * c['rounding_5_significant']:.1f} % ({COMMITTED[0]}/{COMMITTED[1]} fit).")
    out.append(f"gamma2 (Eq. 64) refit: COD {fit2['cod']:.5f} (paper: {PAPER_GAMMA2_COD}).")
    out += setting_section(sweeps, fits[COMMITTED]["paper_own_rms"])[1]
    return out


def depth_definition_section(sweeps: dict) -> list[str]:
    """gamma under both depth definitions at every gamma1 point: the sphere displacement against
    the fixed plate bottom (the calibration's, as the paper's Abaqus runs presumably) and Zener's depth, sphere
    minus plate-midplane deflection at the axis (Eq. 4, what the impact ODE and the impact FEM's compared depth
    use). The plate is PLATE_DEPTH_FACTOR a_max thick here; the impact chain (verification.chain) measures gamma
    on each impact case's own plate."""
    lines = ["## gamma under the two depth definitions", "",
             "gamma at delta/2h1 = 0.4 with delta = sphere displacement (plate bottom fixed; the fits above) and with "
             "Zener's delta = sphere minus plate midplane at the axis (Eq. 4), per gamma1 point:", ""]
    summary, detail = [], []
    for key, (pts, res) in sweeps.items():
        if key[0] != "gamma1":
            continue
        diffs = [(p.case.modulus_ratio, p.case.radius_ratio, r.gamma_final, r.gamma_midplane_final)
                 for p in pts if (r := res.run(p)) is not None and r.gamma_midplane_final is not None]
        if not diffs:
            continue
        rel = [100 * (gm / gb - 1) for _, _, gb, gm in diffs]
        summary.append((f"{key[1]}/{key[2]}", str(len(diffs)), f"{min(rel):+.2f} %", f"{float(np.mean(rel)):+.2f} %",
                        f"{max(rel):+.2f} %"))
        if key[1:] == COMMITTED:
            detail = [(f"{a:.3g}", f"{b:.3g}", f"{gb:.4f}", f"{gm:.4f}", f"{r:+.2f} %")
                      for (a, b, gb, gm), r in zip(diffs, rel)]
    lines += [md_table(summary, ["setting", "points", "min midplane/bottom - 1", "mean", "max"], escape=False), ""]
    if detail:
        lines += [f"Per point, {'/'.join(COMMITTED)}:", "",
                  md_table(detail, ["E2/E1", "R/2h1", "gamma (sphere - bottom)", "gamma (sphere - midplane)",
                                 "difference"], escape=False), ""]
    return lines


def fig2_curves(sweeps: dict, n_grid: int) -> dict:
    """Fig. 2's curves: {(R/2h1, E2/E1): {setting: run}} from the points of the gamma1 sweeps after their grid
    (the first n_grid)."""
    curves = {}
    for r_ratio, m_ratio in FIG2_PAIRS:
        curves[(r_ratio, m_ratio)] = {}
        for key, (pts, res) in sweeps.items():
            if key[0] != "gamma1":
                continue
            for p in pts[n_grid:]:
                if abs(p.case.radius_ratio - r_ratio) < 1e-9 and abs(p.case.modulus_ratio - m_ratio) < 1e-9:
                    curves[(r_ratio, m_ratio)][key[1:]] = res.run(p)
    return curves


def baseline_mesh(out: Path, pts_s) -> dict:
    """The baseline mesh at (18, 9), the first sensitivity point's, written to mesh_18_9.xdmf; returns its quality
    summary."""
    from coatimpact.meshing.coated_plate import create_mesh, quality_summary, write_xdmf
    c0, grid = pts_s[0].case, pts_s[0].discretisation
    md = create_mesh(c0.film_thickness, c0.plate_thickness, grid.outer_radius, grid.mesh)
    write_xdmf(md, out / "mesh_18_9.xdmf")
    return quality_summary(md.mesh)


def convergence_at_18_9(pts_s, res_s, base_g: float) -> tuple[list, dict, float]:
    """At (18, 9): the runs of the mesh triple (2h, h, h/2), their observed order (coatimpact.runs.convergence.observed_order;
    None entries where a run failed) and the relative change of gamma with the penalty x 10."""
    triple = [res_s.run(p) for p in pts_s.mesh]
    conv = (observed_order(*(r.gamma_final for r in triple)) if all(r is not None for r in triple)
            else dict(order=None, extrapolated=None, change=float("nan")))
    pen = res_s.run(pts_s.penalty)
    pen_change = pen.gamma_final / base_g - 1 if pen is not None else float("nan")
    return triple, conv, pen_change


def figure_caption(base, conv: dict, pen_change: float) -> str:
    """The FEM settings, the mesh convergence and the penalty change at (18, 9), as the figures' caption."""
    order_text = "not monotone" if conv["order"] is None else f"observed order {conv['order']:.2f}"
    return (f"FEM: {describe_static(base)}, plate {PLATE_DEPTH_FACTOR:g} a_max; convergence at (18, 9): contact element "
            f"{2 * base.contact_size * 1e3:g} / {base.contact_size * 1e3:g} / {base.contact_size / 2 * 1e3:g} mm, "
            f"last change {100 * conv['change']:+.3f} %, {order_text}; penalty x 10: {100 * pen_change:+.3f} %")


def draw_figures(out: Path, quick: bool, curves: dict, chosen: dict, g2_data, fit2: dict, caption: str) -> str:
    """Figs. 2 and A3 and the gamma1 contour of the committed fit (`chosen`); returns the contour's text."""
    figure2(out, curves, chosen["G"], caption)
    figureA3(out, chosen["data"], chosen["G"], g2_data, fit2["g"], caption + f"; setting {'/'.join(COMMITTED)}")
    from coatimpact.calibration.figures import gamma1_contour
    _, contour_text = gamma1_contour(
        out / "gamma1_contour.png", chosen["G"], [d[:2] for d in chosen["data"]],
        f"Our gamma1: Eq. (63) refitted to the static FEM sweep {describe_static(base_settings(quick, *COMMITTED))}, "
        f"plate {PLATE_DEPTH_FACTOR:g} a_max, delta/(2h1) = {DEPTH_RATIO}, {chosen['points']} points (marked); the "
        f"paper's: G of App. A2. " + caption)
    return contour_text


def sensitivity_rows(pts_s, runs_s, base_g: float) -> list[tuple]:
    """The rows of the sensitivity table at (18, 9): gamma of each variant, its change from the baseline, its DOFs and
    film compression."""
    return [(p.label, f"{r.gamma_final:.4f}" if r else "failed",
             f"{100 * (r.gamma_final / base_g - 1):+.2f} %" if r else "", str(r.dofs) if r else "",
             f"{100 * r.max_film_strain:.1f} %" if r is not None and r.max_film_strain is not None else "n/a")
            for p, r in zip(pts_s, runs_s)]


def paper_verdict(fits: dict, chosen: dict, pts_s, res_s) -> str:
    """The verdict on the paper's gamma1 fit: its gamma1(18, 9) against the film models of the sensitivity runs, and
    the settings whose FEM it reproduces within its own fitting error."""
    paper_18_9 = float(gamma1(18, 9))
    kin_runs = {p.label: r.gamma_final for p in pts_s.film_models if (r := res_s.run(p)) is not None}
    lo, hi = min(kin_runs.values()), max(kin_runs.values())
    nearest = min(kin_runs, key=lambda k: abs(kin_runs[k] / paper_18_9 - 1))
    reproducing = reproducing_settings(fits)
    spread = {f"{k[0]}/{k[1]}": v["paper_fit_mean_ratio"] for k, v in fits.items()}
    return (f"At (18, 9) the paper's gamma1 = {paper_18_9:.3f} lies "
            + ("between" if lo <= paper_18_9 <= hi else "outside")
            + f" the film models of the sensitivity table ({lo:.3f} to {hi:.3f}); the nearest is {nearest} "
            f"({kin_runs[nearest]:.3f}, {100 * (kin_runs[nearest] / paper_18_9 - 1):+.1f} %). Over the grid, the "
            f"paper's fit reproduces our FEM within its own fitting error (rms residual of COD {PAPER_GAMMA1_COD}, estimated as "
            f"{chosen['paper_own_rms']:.4f}) for: " + (", ".join(reproducing) if reproducing else "no setting")
            + ". Mean FEM/paper ratio per setting: " + ", ".join(f"{k} {v:.3f}" for k, v in spread.items())
            + f"; the spread between the film models ({100 * (max(spread.values()) / min(spread.values()) - 1):.0f} %)"
            + (" exceeds" if max(spread.values()) / min(spread.values()) - 1 > chosen["paper_own_rms"] else
               " is within") + " the paper's fitting error.")


def committed_strain_text(pts_s, res_s) -> str:
    """The film compression at the axis in the committed setting's static run, as a clause of the report."""
    strain = res_s.run(pts_s.committed)
    return (f"at delta/(2h1) = {DEPTH_RATIO} the film at the axis is compressed by "
            f"{100 * strain.max_film_strain:.0f} % ({pts_s.committed.label}, static FEM)"
            if strain is not None and strain.max_film_strain is not None else
            "the static runs record no film strain")


def _run_lines(quick: bool, base, wall_time: float, sweeps: dict, mesh_q: dict, triple: list, conv: dict) -> list[str]:
    """The report's heading: the model, the runs, the baseline mesh and the mesh convergence at (18, 9)."""
    return [f"# gamma recalibration ({'QUICK, coarse' if quick else 'full resolution'})", "",
            f"Static FEM (dolfinx, axisymmetric, frictionless penalty contact), gamma = F/(pi E1' R delta^2/(2h1)) "
            f"at delta/(2h1) = {DEPTH_RATIO}; 2h1 = {FILM_THICKNESS * 1e3:g} mm, E1 = {FILM_MODULUS / 1e9:g} GPa, plate "
            f"thickness {PLATE_DEPTH_FACTOR:g} a_max, bottom fixed, outer edge free. Baseline: {describe_static(base)}. "
            f"Wall time {wall_time:.0f} s.", "",
            "Runs: " + "; ".join(f"{'/'.join(k)}: {res.summary()}" for k, (pts, res) in sweeps.items()), "",
            f"Baseline mesh at (18, 9) (`mesh_18_9.xdmf`, opens in ParaView): {mesh_q['cells']} triangles, "
            f"edges {mesh_q['min_edge'] * 1e3:.4f}-{mesh_q['max_edge'] * 1e3:.3f} mm, worst aspect "
            f"{mesh_q['worst_aspect']:.2f} (1 = equilateral).", "",
            "Mesh convergence at (18, 9) (contact element 2h, h, h/2; penalty k = factor E1'/h follows h): gamma = "
            + " / ".join(f"{r.gamma_final:.6f}" if r else "failed" for r in triple)
            + (f", observed order {conv['order']:.2f}, Richardson estimate {conv['extrapolated']:.6f}"
               if conv["order"] is not None else ", changes not monotone (no observed order)") + ".", ""]


def _gamma1_lines(fits: dict, chosen: dict, unc: dict, contour_text: str) -> list[str]:
    """The gamma1 fits of Eq. (63), its well-posed form, the uncertainty and the trend (App. A2)."""
    trend = chosen.get("trend")
    g_fmt = ", ".join(repr(c) for c in chosen["G"])
    return ["## gamma1 fits (Eq. 63)", "",
            md_table([(f"{k[0]}/{k[1]}", str(v["points"]), f"{v['cod']:.4f}", f"{v['rms']:.4f}", f"{v['cond']:.2e}",
                    f"{max(v['point_std']):.2e}", f"{100 * v['rounding_5_significant']:.2f} %",
                    f"{v['paper_fit_cod']:.3f}", f"{v['paper_fit_mean_ratio']:.3f}", f"{100 * v['paper_fit_max_dev']:.1f} %")
                   for k, v in fits.items()],
                  ["setting", "points", "COD (ours)", "rms", "cond(J)", "max std of fitted gamma1 at the points",
                   "gamma1 change if G is rounded to 5 digits", "COD of the paper's fit on our points",
                   "mean FEM / paper's gamma1", "max |FEM/paper - 1|"], escape=False), "",
            f"Committed setting {'/'.join(COMMITTED)}: G1..G6 = {g_fmt} (full precision; standard errors "
            + ", ".join(f"{c:.3g}" for c in chosen["coefficient_std"]) + "). The terms of Eq. (63) cancel: "
            "coefficients printed to 5 significant figures move gamma1 by up to "
            f"{100 * chosen['rounding_5_significant']:.2f} %, so use the JSON file's values.", "",
            f"Paper (App. A2): COD = {PAPER_GAMMA1_COD} with G = {PAPER_G}.", "",
            f"gamma1 over (E2/E1, R/2h1), log axes (`gamma1_contour.png`): our {'/'.join(COMMITTED)} fit, the paper's "
            f"Eq. (63) and {contour_text}; the FEM points are marked.", "",
            "## gamma1: a well-posed form and the uncertainty", "",
            "Eq. (63) is kept for comparison with the paper. The well-posed form gamma1 = A + B x^p + (C + D x^p) ln y "
            "(x = E2/E1, y = R/2h1; Eq. 63 to first order in G6, with O(1) coefficients) fitted to the same points:", "",
            md_table([(f"{k[0]}/{k[1]}", ", ".join(repr(c) for c in v["wellposed"]["coefficients"]),
                    f"{v['wellposed']['cod']:.4f}", f"{v['wellposed']['cond']:.2e}", f"{v['cod']:.4f}",
                    f"{v['cond']:.2e}") for k, v in fits.items()],
                  ["setting", "A, B, C, D, p", "COD", "cond(J)", "COD of Eq. (63)", "cond(J) of Eq. (63)"],
                  escape=False), "",
            f"Uncertainty of the fitted gamma1 ({COMMITTED[0]}/{COMMITTED[1]}): bootstrap over the points "
            f"({chosen['bootstrap']['eq63']['samples']} resamples), combined with the mesh error at (18, 9) "
            f"({100 * unc['at_fig4_case']['mesh_rel']:.3f} %, from the 2h/h/h/2 triple) as a relative systematic. "
            f"At the Fig. 4 case (E2/E1, R/2h1) = {FIG4_RATIOS}: gamma1 = {unc['at_fig4_case']['gamma1']:.4f} +- "
            f"{unc['at_fig4_case']['total_std']:.4f} (bootstrap {unc['at_fig4_case']['bootstrap_std']:.4f}); at the "
            f"grid points the total standard uncertainty is {min(unc['total'][:-1]):.4f} to {max(unc['total'][:-1]):.4f} "
            "(per point in the coefficient file).", "",
            f"The package's predictions use: {gamma_source(table_a1_case(0.3e-3, 54.398))['gamma1']['text']}.", "",
            (f"Trend (App. A2: {TREND_CLAIM}), on our FEM points: "
             + trend["text"] + (": holds." if trend["holds"] else ": does not hold.")) if trend else "", ""]


def _gamma2_lines(fit2: dict, g2_data) -> list[str]:
    """The gamma2 fit of Eq. (64) at (18, 9) and its table."""
    return ["## gamma2 fit (Eq. 64), at (E2/E1, R/2h1) = (18, 9), setting " + "/".join(COMMITTED), "",
            f"g1..g10 = {', '.join(repr(c) for c in fit2['g'])}; COD = {fit2['cod']:.5f} (paper: {PAPER_GAMMA2_COD}); "
            f"cond(J) = {fit2['cond']:.2e}; gamma2(0.21, 0.21) = {fit2['value_at_reference']:.4f}; "
            f"max |residual| = {fit2['max_abs_residual']:.4f}.", "",
            md_table([(f"{a}", f"{b}", f"{c:.4f}", f"{float(gamma2_formula(a, b, fit2['g'])):.4f}") for a, b, c in g2_data],
                  ["nu1", "nu2", "gamma2 FEM", "gamma2 fit"], escape=False), ""]


def _verdict_lines(sens_rows: list, verdict: str, closest: tuple, strain_text: str, coef_path) -> list[str]:
    """The sensitivity table at (18, 9), the verdict on the paper's gamma1 fit and the committed coefficients."""
    paper_18_9 = float(gamma1(18, 9))
    return [f"## Sensitivity at (E2/E1, R/2h1) = (18, 9) (paper's fit: gamma1 = {paper_18_9:.3f})", "",
            md_table(sens_rows, ["variant", "gamma", "vs baseline", "DOFs", "film compression at the axis"],
                     escape=False), "",
            "## Verdict on the paper's gamma1 fit", "", verdict, "",
            f"Closest to the paper's surface on average: {closest[0]}/{closest[1]}.", "",
            f"## Committed coefficients: {'/'.join(COMMITTED)}", "",
            f"The committed file uses the {COMMITTED[0]} film and plate with the {COMMITTED[1]} gap: {strain_text}, "
            "beyond the range of small strain, and the exact gap is the geometry a commercial code's analytic rigid "
            "sphere uses. Which hyperelastic law the paper's Abaqus material amounts to is not stated; the spread "
            "between the laws is itself a result.", "",
            f"Written to `{coef_path}`; the package reads `{COMMITTED_FILE}` (replaced only by `--promote`).", ""]


def _residual_lines(fits: dict) -> list[str]:
    """Per setting: the gamma1 of the FEM at each point against our fit and the paper's."""
    lines = []
    for key, v in fits.items():
        rows = [(f"{a:.3g}", f"{b:.3g}", f"{c:.6f}", f"{float(gamma1_formula(a, b, v['G'])):.6f}", f"{sd:.1e}",
                 f"{float(gamma1_formula(a, b, PAPER_G)):.4f}",
                 f"{100 * (c / float(gamma1_formula(a, b, PAPER_G)) - 1):+.1f} %")
                for (a, b, c), sd in zip(v["data"], v["point_std"])]
        lines += [f"## Residuals, {key[0]}/{key[1]}", "",
                  md_table(rows, ["E2/E1", "R/2h1", "gamma1 FEM", "our fit", "std of our fit", "paper's fit",
                               "FEM vs paper"], escape=False), ""]
    return lines


def report(quick, out, sweeps, fits, g2_data, fit2, coef_path, wall_time) -> list[str]:
    """Figures 2 and A3 and the report lines; every statement is computed from the runs."""
    n_grid = grid_size(quick)
    chosen = fits[COMMITTED]
    unc = uncertainty(chosen, mesh_error(sweeps))
    pts_s, res_s = sweeps[("sensitivity",)]
    runs_s = res_s.runs()                       # the typed runs, in point order
    base = base_settings(quick)
    base_g = runs_s[0].gamma_final if runs_s[0] is not None else float("nan")
    curves = fig2_curves(sweeps, n_grid)
    mesh_q = baseline_mesh(out, pts_s)
    triple, conv, pen_change = convergence_at_18_9(pts_s, res_s, base_g)
    caption = figure_caption(base, conv, pen_change)
    contour_text = draw_figures(out, quick, curves, chosen, g2_data, fit2, caption)
    sens_rows = sensitivity_rows(pts_s, runs_s, base_g)
    verdict = paper_verdict(fits, chosen, pts_s, res_s)
    strain_text = committed_strain_text(pts_s, res_s)
    closest = min(fits, key=lambda k: abs(np.log(fits[k]["paper_fit_mean_ratio"])))
    lines = (_run_lines(quick, base, wall_time, sweeps, mesh_q, triple, conv)
             + _gamma1_lines(fits, chosen, unc, contour_text) + _gamma2_lines(fit2, g2_data)
             + _verdict_lines(sens_rows, verdict, closest, strain_text, coef_path))
    lines += depth_definition_section(sweeps)
    lines += setting_section(sweeps, chosen["paper_own_rms"])[0]
    lines += _residual_lines(fits)
    return lines


"""One contact law F(delta) from delta -> 0 to delta/(2h1) = 0.4, fitted to static FEM curves.

The static FEM (fem.static.solve_indentation) steps through uniform load steps up to `max_depth_ratio`; its fine
mesh zone follows a_max = sqrt(2 R delta_max). To resolve the contact radius a = sqrt(R delta) down to
delta/(2h1) ~ 1e-3 without a fine mesh over the whole deep contact, each case is solved in depth WINDOWS:
separate solves up to delta_max/(2h1) = 0.4, 0.04, 0.004 (uniform steps inside each), each with its own mesh,
contact element h = min(a_max / C, 2h1/10) with C elements across a_max (meshing.sizing.WINDOW_LEVELS). Together
they give F(delta) from delta/(2h1) = 5e-4 to 0.4 with, at the smallest depth of every window,
a_first / h >= C / (2 sqrt(steps)) elements across the
contact radius (the report lists the measured a/h of every window).

The law (analytic.unified, Eq. U1 there) is F = F_H(delta) Phi(s), s = sqrt(R delta)/(2h1), F_H = 4/3 E1' R^(1/2)
delta^(3/2) (Hertz, the film as a half-space, text after Eq. 10). Its coefficients are fitted here by least squares
on log(F_FEM / F_H) over every FEM point of the grid (E2/E1 in [6, 100], R/(2h1) in [2, 100], nu1), and written to
`<out>/unified_law.json` (full runs: also to the package data analytic/data/unified_law.json with --promote).

Three film models, side by side: small strain + paraboloid gap (the linear solid of Eq. 2's Conway law, and the
model of the dynamic FEM of Fig. 12), the finite-strain film of the committed gamma coefficients (neo-Hookean +
exact sphere gap, analytic/data/gamma_coefficients.json), and the paper's own Abaqus setting (Appendix A1: NLGEOM
with a linear elastic material, fem.film_models' abaqus-nlgeom, + exact sphere gap).

`--quick`: a coarse grid and mesh in about a minute (for tests); its coefficients are never promoted.
"""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from coatimpact.runs.job import job_main
from coatimpact.analytic.contact import conway_force, hertz_force
from coatimpact.calibration.cases import static_case
from coatimpact.meshing.sizing import FILM_CELLS, WINDOW_LEVELS, preset_name, window_radius

#: The film models compared: (kinematics, gap). The first is the one the unified impact model uses by default.
SETTINGS = (("small", "paraboloid"), ("neo-hookean", "sphere"), ("abaqus-nlgeom", "sphere"))
#: delta_max/(2h1) of the depth windows (each a separate solve with its own mesh).
WINDOWS = {False: (0.4, 0.04, 0.004), True: (0.4, 0.01)}
#: The finite-strain film's windows (about 4x the cost per solve): the shallowest window is not solved again and the
#: small-strain points of the same case stand in for it in the fit (with_shallow_points). At delta/(2h1) = 0.005 the
#: two films differ by up to 1.3 % (R/2h1 = 2, where a/R is largest; the report measures it), less below (the
#: difference vanishes with a/R).
FINITE_STRAIN_WINDOWS = {False: (0.4, 0.04), True: (0.4, 0.01)}


#: The film Poisson ratios of the small-strain grid (the law is smooth in nu1 only if nu1 is sampled densely).
NU_LEVELS = (0.0, 0.1, 0.21, 0.3, 0.4, 0.45)


def grid(quick: bool, setting: str = "small/paraboloid") -> list[tuple[float, float, float]]:
    """(E2/E1, R/(2h1), nu1) of the fitted cases (log-spaced over Appendix A1's ranges; nu1 in [0, 0.45]).

    small/paraboloid: 5 x 5 (E2/E1, R/2h1) at nu1 = 0.21, and 3 x 3 at nu1 = 0, 0.1, 0.3, 0.4, 0.45 (70 cases).
    neo-hookean/sphere, abaqus-nlgeom/sphere: the same cases, in the windows of FINITE_STRAIN_WINDOWS; each law has
    the same form and its own coefficients.
    quick: 2 x 2 at nu1 = 0.21."""
    if quick:
        return [(m, r, 0.21) for m in (6.0, 100.0) for r in (2.0, 100.0)]
    e5, r5 = np.geomspace(6, 100, 5), np.geomspace(2, 100, 5)
    e3, r3 = e5[::2], r5[::2]
    if setting == "small/paraboloid":
        pts = [(float(m), float(r), 0.21) for m in e5 for r in r5]
        pts += [(float(m), float(r), nu) for nu in NU_LEVELS if nu != 0.21 for m in e3 for r in r3]
        return pts
    return grid(quick, "small/paraboloid")


def holdout(quick: bool) -> list[tuple[float, float, float]]:
    """Cases not in the fit (small/paraboloid), to measure the law between the grid points: the Fig. 12 case
    (E2/E1 = 12, R/2h1 = 9, nu1 = 0.21), the Fig. 4 case (18, 9) and, in full runs, six interior points of a
    Halton sequence in (ln E2/E1, ln R/2h1, nu1)."""
    pts = [(12.0, 9.0, 0.21), (18.0, 9.0, 0.21)]
    if quick:
        return pts[:1]
    from scipy.stats import qmc
    u = qmc.Halton(d=3, scramble=False).random(7)[1:]
    lo, hi = np.log([6.0, 2.0]), np.log([100.0, 100.0])
    for e, r, n in u:
        pts.append((float(np.exp(lo[0] + (hi[0] - lo[0]) * (0.1 + 0.8 * e))),
                    float(np.exp(lo[1] + (hi[1] - lo[1]) * (0.1 + 0.8 * r))), round(float(0.45 * (0.1 + 0.8 * n)), 3)))
    return pts


def window_settings(case, depth_ratio: float, quick: bool, kinematics: str, gap: str):
    from coatimpact.fem.static import StaticSettings
    level = WINDOW_LEVELS[preset_name(quick)]      # load steps per window and elements across a_max
    h = level.contact_size(window_radius(case, depth_ratio), case.film_thickness)
    # finite strain: the assembled residual has a round-off floor (~1e-9 N, fem.static), above the default absolute
    # tolerance 1e-9 F_c(delta_max) of a shallow window; the tolerance grows as (0.4/window)^1.5 (1e-6 F_c at 0.004)
    atol = StaticSettings.residual_atol_factor * (1.0 if kinematics == "small" else (0.4 / depth_ratio) ** 1.5)
    return StaticSettings(kinematics=kinematics, gap=gap, max_depth_ratio=depth_ratio, load_steps=level.load_steps,
                          contact_size=h, residual_atol_factor=min(atol, 1e-6))


def case_label(m, r, nu) -> str:
    return f"E2/E1={m:.4g} R/2h1={r:.4g} nu1={nu:g}"


def points(quick: bool, kinematics: str, gap: str, cases=None):
    """SweepPoints of one film model: every case (default: `grid`) in every depth window."""
    from coatimpact.runs.sweep import SweepPoint
    out = []
    windows = WINDOWS[quick] if kinematics == "small" else FINITE_STRAIN_WINDOWS[quick]
    for m, r, nu in (grid(quick, f"{kinematics}/{gap}") if cases is None else cases):
        case = static_case(m, r, nu1=nu)
        for w in windows:
            out.append(SweepPoint(case, window_settings(case, w, quick, kinematics, gap),
                                  f"{kinematics}/{gap} {case_label(m, r, nu)} window {w:g}"))
    return out


def run_sweeps(quick: bool, out: Path, workers: int | None, settings=SETTINGS) -> dict:
    """{name: (points, outcome)}: one per film model of `settings` (the fits) and 'holdout' (small strain,
    not fitted); resumable (one HDF5 file per solve, under <out>/sweep_<quick|full>_<name>)."""
    from coatimpact.runs.sweep import run_sweep
    tag = "quick" if quick else "full"
    sweeps = {}
    for kin, gap in settings:
        pts = points(quick, kin, gap)
        sweeps[f"{kin}/{gap}"] = (pts, run_sweep(pts, out / f"sweep_{tag}_{kin}_{gap}", workers))
    pts = points(quick, *SETTINGS[0], cases=holdout(quick))
    sweeps["holdout"] = (pts, run_sweep(pts, out / f"sweep_{tag}_holdout", workers))
    return sweeps


def window_record(point, run) -> dict:
    """One depth window of a case, from its stored indentation (coatimpact.fem.results.IndentationResult): the
    window delta_max/(2h1), depth, contact force, contact radius a, contact element size h, reaction force, DOFs
    (0 if not recorded) and the solve's wall time (NaN if not recorded)."""
    return dict(window=point.settings.max_depth_ratio, depth=np.asarray(run.depth, float),
                force=np.asarray(run.force_contact, float), a=np.asarray(run.contact_radius, float),
                h=point.settings.contact_size, reaction=np.asarray(run.force_reaction, float), dofs=int(run.dofs or 0),
                time=float((run.timings or {}).get("total", float("nan"))))


def curves(pts, results) -> list[dict]:
    """One record per case: the FEM points of all its windows, sorted by depth, with x = delta/(2h1),
    s = sqrt(R delta)/(2h1), F/F_H, F/F_C (F_C: Eq. 1), the contact radius over the element size and the window.
    `results`: the sweep's outcome (coatimpact.runs.sweep.SweepOutcome; its runs found by point)."""
    by_case: dict = {}
    for p in pts:
        c = p.case
        key = (c.modulus_ratio, c.radius_ratio, c.film_poisson_ratio)
        rec = by_case.setdefault(key, dict(case=c, windows=[], failed=[]))
        run = results.run(p)
        if run is None:
            rec["failed"].append(p.settings.max_depth_ratio)
            continue
        rec["windows"].append(window_record(p, run))
    out = []
    for (m, rr, nu), rec in by_case.items():
        c = rec["case"]
        if not rec["windows"]:
            continue
        d = np.concatenate([w["depth"] for w in rec["windows"]])
        f = np.concatenate([w["force"] for w in rec["windows"]])
        a = np.concatenate([w["a"] / w["h"] for w in rec["windows"]])
        win = np.concatenate([np.full(len(w["depth"]), w["window"]) for w in rec["windows"]])
        o = np.argsort(d)
        d, f, a, win = d[o], f[o], a[o], win[o]
        x = d / c.film_thickness
        out.append(dict(modulus_ratio=m, radius_ratio=rr, nu1=nu, case=c, x=x,
                        s=np.sqrt(c.sphere_radius * d) / c.film_thickness, force=f,
                        hertz_ratio=f / hertz_force(c, d), conway_ratio=f / conway_force(c, d), a_over_h=a,
                        window=win, windows=rec["windows"], failed=rec["failed"]))
    return out


# --- the fit ----------------------------------------------------------------------------------------------------

#: Fitted ranges (Appendix A1's E2/E1 and R/(2h1); nu1 of the grid) and the scaling of Eq. (U3)'s inputs to [-1, 1].
RANGES = dict(modulus_ratio=(6.0, 100.0), radius_ratio=(2.0, 100.0), nu1=(0.0, 0.45))
#: Eq. (U2): numerator and denominator degrees; Eq. (U3): the features of each coefficient (analytic.unified).
FORM = {False: dict(numerator_degree=5, denominator_degree=4,
                    features=("1", "E", "R", "nu", "E2", "R2", "nu2", "E*R", "E*nu", "R*nu")),
        True: dict(numerator_degree=3, denominator_degree=2, features=("1", "E", "R"))}


def scaling() -> dict:
    return dict(log_modulus_ratio=[math.log(v) for v in RANGES["modulus_ratio"]],
                log_radius_ratio=[math.log(v) for v in RANGES["radius_ratio"]], nu1=list(RANGES["nu1"]))


def stacked(cvs: list[dict]):
    """All FEM points of the curves: s, Phi = F/F_H, and per point E2/E1, R/(2h1), nu1, the case index."""
    s = np.concatenate([c["s"] for c in cvs])
    phi = np.concatenate([c["hertz_ratio"] for c in cvs])
    m = np.concatenate([np.full(len(c["s"]), c["modulus_ratio"]) for c in cvs])
    r = np.concatenate([np.full(len(c["s"]), c["radius_ratio"]) for c in cvs])
    nu = np.concatenate([np.full(len(c["s"]), c["nu1"]) for c in cvs])
    idx = np.concatenate([np.full(len(c["s"]), i) for i, c in enumerate(cvs)])
    return s, phi, m, r, nu, idx


def worst_point(rel, m, r, nu, s) -> dict:
    """E2/E1, R/(2h1), nu1, s and x = delta/(2h1) = s^2/(R/2h1) of the FEM point of the largest |rel| (`stacked`'s
    arrays)."""
    i = int(np.argmax(np.abs(rel)))
    return dict(zip(("modulus_ratio", "radius_ratio", "nu1", "s", "x"),
                    map(float, (m[i], r[i], nu[i], s[i], s[i] ** 2 / r[i]))))


def fit_law(cvs: list[dict], form: dict, starts: int = 4, seed: int = 0, theta0=None) -> dict:
    """Least squares of ln Phi_law - ln(F_FEM/F_H) over every FEM point (Eqs. U1-U3), exact Jacobian, a few random
    starts; returns the law record (form, theta, scaling, ranges) and its statistics at the points."""
    from scipy.optimize import least_squares
    from coatimpact.analytic.unified import feature_matrix, shape
    s, phi, m, r, nu, idx = stacked(cvs)
    sc = scaling()
    X = feature_matrix(form["features"], m, r, nu, sc)              # (points, features)
    n, k = form["numerator_degree"], form["denominator_degree"]
    powers = np.r_[np.arange(1, n + 1), np.arange(1, k + 1)]
    sign = np.r_[np.ones(n), -np.ones(k)]
    sp = s[:, None] ** powers[None, :]                              # (points, n + k)
    y = np.log(phi)

    def parts(th):
        c = np.exp(X @ th.reshape(n + k, -1).T)                     # (points, n + k)
        terms = c * sp
        num = 1.0 + terms[:, :n].sum(1)
        den = 1.0 + terms[:, n:].sum(1)
        return terms, num, den

    def res(th):
        _, num, den = parts(th)
        return np.log(num) - np.log(den) - y

    def jac(th):
        terms, num, den = parts(th)
        w = np.where(sign > 0, 1.0 / num[:, None], -1.0 / den[:, None]) * terms     # d res / d ln c
        return (w[:, :, None] * X[:, None, :]).reshape(len(s), -1)

    rng = np.random.default_rng(seed)
    best = None
    for i in range(starts):
        th0 = np.zeros((n + k, X.shape[1]))
        th0[:, 0] = np.log(rng.uniform(0.05, 1.5, n + k)) if i else np.log(np.r_[np.full(n, 0.5), np.full(k, 0.2)])
        if i == 0 and theta0 is not None:        # warm start (the finite-strain fit starts from the small-strain law)
            th0 = np.asarray(theta0, float).reshape(n + k, -1)
        sol = least_squares(res, th0.ravel(), jac=jac, method="trf", x_scale="jac", max_nfev=3000)
        if best is None or sol.cost < best.cost:
            best = sol
    theta = best.x.reshape(n + k, -1)
    law = dict(form="Phi(s) = (1 + sum a_i s^i)/(1 + sum b_j s^j), a_i, b_j = exp(theta . f(X_E, X_R, X_nu)) "
                    "(analytic.unified, Eqs. U1-U3)",
               numerator_degree=n, denominator_degree=k, features=list(form["features"]), theta=theta.tolist(),
               scaling=sc)
    a, b = (np.exp(X @ theta.T)[:, :n], np.exp(X @ theta.T)[:, n:])
    model = shape(s, a, b)[0]
    rel = model / phi - 1.0
    law["statistics"] = dict(
        points=int(len(s)), cases=len(cvs), parameters=int(theta.size),
        cod_phi=float(1.0 - np.sum((model - phi) ** 2) / np.sum((phi - phi.mean()) ** 2)),
        cod_log_force=float(1.0 - np.sum((np.log(model) - y) ** 2)
                            / np.sum((np.log(phi * s**3) - np.log(phi * s**3).mean()) ** 2)),
        rms_rel=float(np.sqrt(np.mean(rel**2))), max_abs_rel=float(np.max(np.abs(rel))),
        worst=worst_point(rel, m, r, nu, s),
        optimiser=dict(cost=float(best.cost), status=int(best.status), nfev=int(best.nfev), starts=starts))
    law["_rel"] = rel
    return law


def law_errors(law: dict, cvs: list[dict]) -> list[dict]:
    """Per case: max |F_law/F_FEM - 1| and the error at the deepest point (delta/(2h1) = 0.4 in a full run)."""
    from coatimpact.analytic.unified import coefficients, shape
    out = []
    for c in cvs:
        a, b = coefficients(law, c["modulus_ratio"], c["radius_ratio"], c["nu1"])
        rel = shape(c["s"], np.ravel(a), np.ravel(b))[0] / c["hertz_ratio"] - 1.0
        out.append(dict(modulus_ratio=c["modulus_ratio"], radius_ratio=c["radius_ratio"], nu1=c["nu1"],
                        max_abs_rel=float(np.max(np.abs(rel))), deep_rel=float(rel[-1]), x_deep=float(c["x"][-1]),
                        rel=rel))
    return out


def statistics(law_data: dict, setting: str, cvs: list[dict]) -> dict:
    """COD, rms and max |F_law/F_FEM - 1| of one fitted law over the FEM points of `cvs`, and per case."""
    from coatimpact.analytic.unified import UnifiedLaw
    per, model_all, fem_all = [], [], []
    for c in cvs:
        L = UnifiedLaw(c["case"], setting, law_data)
        d = c["x"] * c["case"].film_thickness
        m = L.ratio(d)
        rel = m / c["hertz_ratio"] - 1.0
        per.append(dict(modulus_ratio=c["modulus_ratio"], radius_ratio=c["radius_ratio"], nu1=c["nu1"],
                        max_abs_rel=float(np.max(np.abs(rel))), deep_rel=float(rel[-1]), x_deep=float(c["x"][-1]),
                        x_min=float(c["x"][0]), points=int(len(rel))))
        model_all.append(m)
        fem_all.append(c["hertz_ratio"])
    m, f = np.concatenate(model_all), np.concatenate(fem_all)
    rel = m / f - 1.0
    worst = max(per, key=lambda p: p["max_abs_rel"]) if per else None
    return dict(points=int(len(f)), cases=len(cvs), cod_phi=float(1 - np.sum((m - f) ** 2) / np.sum((f - f.mean()) ** 2)),
                rms_rel=float(np.sqrt(np.mean(rel**2))), max_abs_rel=float(np.max(np.abs(rel))),
                max_abs_deep_rel=float(max(abs(p["deep_rel"]) for p in per)), worst_case=worst, per_case=per)


def curve_records(cvs: list[dict]) -> list[dict]:
    """The FEM points the law was fitted to (so that a rerun can be compared point by point)."""
    return [dict(modulus_ratio=c["modulus_ratio"], radius_ratio=c["radius_ratio"], nu1=c["nu1"],
                 x=c["x"].tolist(), hertz_ratio=c["hertz_ratio"].tolist(), a_over_h=c["a_over_h"].tolist())
            for c in own(cvs)]


def with_shallow_points(nh: list[dict], small: list[dict]) -> list[dict]:
    """The finite-strain curves, each extended below its shallowest window by the small-strain FEM points of the same
    case (flag 'borrowed'): the law needs its shallow end pinned to Hertz's, and there the two film models differ by
    1.3 % at most (at the overlap, R/2h1 = 2; the report measures it), less at smaller depths. Statistics use the own
    points only."""
    by = {(c["modulus_ratio"], c["radius_ratio"], c["nu1"]): c for c in small}
    out = []
    for c in nh:
        s = by.get((c["modulus_ratio"], c["radius_ratio"], c["nu1"]))
        c = dict(c, borrowed=np.zeros(len(c["x"]), bool))
        if s is not None:
            sel = s["x"] < c["x"][0] * (1 - 1e-9)
            for k in ("x", "s", "force", "hertz_ratio", "conway_ratio", "a_over_h", "window"):
                c[k] = np.r_[s[k][sel], c[k]]
            c["borrowed"] = np.r_[np.ones(int(sel.sum()), bool), c["borrowed"]]
        out.append(c)
    return out


def own(cvs: list[dict]) -> list[dict]:
    """The curves without their borrowed points (with_shallow_points)."""
    out = []
    for c in cvs:
        keep = ~c.get("borrowed", np.zeros(len(c["x"]), bool))
        out.append(dict(c, **{k: c[k][keep] for k in ("x", "s", "force", "hertz_ratio", "conway_ratio", "a_over_h",
                                                    "window")}, borrowed=np.zeros(int(keep.sum()), bool)))
    return out


def finite_strain_law(finite: list, small_law: dict, quick: bool) -> dict:
    """The law of a finite-strain film model (Eqs. U1-U3, its own coefficients) fitted from the small-strain law's
    coefficients to its curves (with the small-strain points below its shallowest window: with_shallow_points)."""
    law = fit_law(finite, FORM[quick], starts=1, theta0=small_law["theta"])
    law.pop("_rel")
    law["ranges"] = small_law["ranges"]
    shallowest = min(FINITE_STRAIN_WINDOWS[quick]) / WINDOW_LEVELS[preset_name(quick)].load_steps
    law["shallow_points_from"] = f"small/paraboloid below the shallowest finite-strain window (delta/2h1 < {shallowest:g})"
    return law


def with_unconverged(law: dict, pts, outcome) -> dict:
    """`law` with its film model's FEM cases that did not converge: listed (`not_converged`, with the reason) and
    left outside its nu1 range (the range ends at the largest grid nu1 below the smallest one that failed), so the
    law is used only where its grid was solved. The law unchanged when every case converged."""
    failed = [p for p in pts if outcome.run(p) is None]
    if not failed:
        return law
    bad = min(p.case.film_poisson_ratio for p in failed)
    below = [nu for nu in NU_LEVELS if nu < bad]
    if not below:
        raise RuntimeError(f"unified law: its FEM cases fail down to nu1 = {bad:g}; no range of nu1 is left")
    reasons = dict(outcome.failures)
    return dict(law, ranges=dict(law["ranges"], nu1=[law["ranges"]["nu1"][0], max(below)]),
                not_converged=[dict(label=p.label, reason=reasons.get(p.label, "no result")) for p in failed])


def promotable(sweeps: dict, data: dict) -> list:
    """The failed FEM cases that keep this run's laws from the package data: every failure, except those a
    finite-strain law lists as not converged and leaves outside its range (with_unconverged)."""
    listed = {c["label"] for law in data["settings"].values() for c in law.get("not_converged", [])}
    return [f for _, (p, o) in sweeps.items() for f in getattr(o, "failures", []) if f[0] not in listed]


def fit_all(quick: bool, sweeps: dict) -> dict:
    """The law file: the small-strain law and one per finite-strain film model of SETTINGS (Eqs. U1-U3, each its
    own coefficients, fitted from the first's: finite_strain_law), with statistics on the fitted points (own FEM points only), on the hold-out cases (small
    strain) and the FEM points themselves."""
    small = curves(*sweeps["small/paraboloid"])
    if len(small) < 2:
        raise RuntimeError(f"unified law: only {len(small)} small-strain cases succeeded")
    law = fit_law(small, FORM[quick])
    law.pop("_rel")
    law["ranges"] = dict(modulus_ratio=list(RANGES["modulus_ratio"]), radius_ratio=list(RANGES["radius_ratio"]),
                         nu1=list(RANGES["nu1"]) if not quick else [0.21, 0.21], depth_ratio=[0.0, max(WINDOWS[quick])])
    data = dict(default_setting="small/paraboloid", settings={"small/paraboloid": law})
    out = dict(data=data, curves={"small/paraboloid": small})
    for name in (f"{k}/{g}" for k, g in SETTINGS[1:]):
        finite = with_shallow_points(curves(*sweeps[name]), small) if name in sweeps else []
        if finite:
            data["settings"][name] = with_unconverged(finite_strain_law(finite, law, quick), *sweeps[name])
            out["curves"][name] = finite
    for name in list(data["settings"]):
        data["settings"][name]["statistics_fit"] = {k: v for k, v in statistics(data, name, own(out["curves"][name])).items()
                                                    if k != "per_case"}
    hold = curves(*sweeps["holdout"]) if "holdout" in sweeps else []
    out["curves"]["holdout"] = hold
    if hold:
        data["settings"]["small/paraboloid"]["statistics_holdout"] = {
            k: v for k, v in statistics(data, "small/paraboloid", hold).items() if k != "per_case"}
    return out


def law_file(quick: bool, fitted: dict, sweeps: dict) -> dict:
    from coatimpact.runs.provenance import provenance
    data = fitted["data"]
    data.update(description="One contact law from Hertz (delta -> 0) to Eq. 2 (delta/(2h1) = 0.4), "
                            "F = F_H(delta) Phi(s) [C(x)], fitted to static FEM curves (calibration/unified_fit.py)",
                quick=quick, windows=list(WINDOWS[quick]),
                load_steps=WINDOW_LEVELS[preset_name(quick)].load_steps,
                cells_across=WINDOW_LEVELS[preset_name(quick)].cells_across, film_cells=FILM_CELLS,
                fem_points={k: curve_records(v) for k, v in fitted["curves"].items()},
                runs={k: outcome.summary() for k, (pts, outcome) in sweeps.items()}, provenance=provenance())
    return data


def add_arguments(ap) -> None:
    ap.add_argument("--out", default="results/unified")
    ap.add_argument("--quick", action="store_true", help="coarse grid and mesh (about a minute)")
    ap.add_argument("--workers", type=int, default=1, help="FEM processes (default 1)")
    ap.add_argument("--small-only", action="store_true",
                    help="skip the finite-strain sweeps (neo-Hookean and Abaqus NLGEOM films, both with the sphere)")
    ap.add_argument("--settings", default=None,
                    help="the film models to fit, comma separated (default all: "
                         + ", ".join(f"{k}/{g}" for k, g in SETTINGS) + "); small/paraboloid is always fitted (the "
                         "finite-strain fits start from it); --promote then replaces the laws named here in the "
                         "package data and keeps the others")
    ap.add_argument("--promote", action="store_true",
                    help="write this run's laws to the package data analytic/data/unified_law.json (full runs)")


def chosen_settings(args) -> tuple:
    """The (kinematics, gap) pairs of SETTINGS that --small-only / --settings ask for, small/paraboloid first."""
    if getattr(args, "small_only", False):
        return SETTINGS[:1]
    if not getattr(args, "settings", None):
        return SETTINGS
    names = {f"{k}/{g}": (k, g) for k, g in SETTINGS}
    asked = [n.strip() for n in args.settings.split(",") if n.strip()]
    bad = [n for n in asked if n not in names]
    if bad:
        raise ValueError(f"--settings: unknown film model(s) {', '.join(bad)}; the fitted ones are {', '.join(names)}")
    return SETTINGS[:1] + tuple(names[n] for n in names if n in asked and names[n] != SETTINGS[0])


#: The law file's fields that must agree between the package data and a run merged into it (one discretisation).
SAME_DISCRETISATION = ("quick", "windows", "load_steps", "cells_across", "film_cells")


def merged_law(old: dict | None, new: dict) -> dict:
    """`new` (this run's law file) with the laws of `old` (the package data) that this run did not fit kept; each law
    records the provenance of the run that fitted it (`setting_provenance`). ValueError where the two were fitted on
    different discretisations (SAME_DISCRETISATION)."""
    fitted = {name: new["provenance"] for name in new["settings"]}
    if old is None:
        return dict(new, setting_provenance=fitted)
    differ = [k for k in SAME_DISCRETISATION if old.get(k) != new.get(k)]
    if differ:
        raise ValueError(f"unified-fit --promote: the package data's laws were fitted with other {', '.join(differ)}; "
                         "refit every film model (no --settings)")
    kept = [name for name in old["settings"] if name not in new["settings"]]
    out = dict(new, settings={**{n: old["settings"][n] for n in kept}, **new["settings"]})
    for key in ("fem_points", "runs"):
        out[key] = {**{n: old.get(key, {})[n] for n in kept if n in old.get(key, {})}, **new[key]}
    before = old.get("setting_provenance") or {n: old["provenance"] for n in old["settings"]}
    out["setting_provenance"] = {**{n: before[n] for n in kept}, **fitted}
    first = [f"{k}/{g}" for k, g in SETTINGS if f"{k}/{g}" in out["settings"]]
    out["settings"] = {n: out["settings"][n] for n in first + [n for n in out["settings"] if n not in first]}
    return out


def named_laws(data: dict, args) -> dict:
    """The law file `data` with only the film models --settings names (all without it): what --promote replaces."""
    if not getattr(args, "settings", None):
        return data
    names = {n.strip() for n in args.settings.split(",")}
    pick = lambda d: {k: v for k, v in d.items() if k in names}        # noqa: E731
    return dict(data, settings=pick(data["settings"]), fem_points=pick(data["fem_points"]), runs=pick(data["runs"]))


def run_fit(args) -> tuple[dict, dict, dict]:
    """(sweeps, fitted, law file) of one invocation; writes <out>/unified_law[_quick].json."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    settings = chosen_settings(args)
    sweeps = run_sweeps(args.quick, out, args.workers, settings)
    fitted = fit_all(args.quick, sweeps)
    data = law_file(args.quick, fitted, sweeps)
    path = out / f"unified_law{'_quick' if args.quick else ''}.json"
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
    print(f"wrote {path}")
    return sweeps, fitted, data


def main(argv=None) -> int:
    """The fit on a parser of its own (tests); the command line is `coatimpact unified-fit`."""
    return job_main(sys.modules[__name__], argv)


def run(args, ap) -> int:
    """The fit with parsed options (add_arguments), its statistics printed, the law promoted with --promote;
    `ap` (its parser) reports --promote with --quick."""
    if args.promote and args.quick:
        ap.error("--promote needs a full run")
    t0 = time.perf_counter()
    sweeps, fitted, data = run_fit(args)
    for name, law in data["settings"].items():
        st = law["statistics_fit"]
        print(f"{name}: {st['cases']} cases, {st['points']} FEM points: COD(F/F_H) = {st['cod_phi']:.6f}, "
              f"rms {100 * st['rms_rel']:.3f} %, max |F_law/F_FEM - 1| = {100 * st['max_abs_rel']:.3f} %")
        if "statistics_holdout" in law:
            h = law["statistics_holdout"]
            print(f"  hold-out ({h['cases']} cases not fitted): max {100 * h['max_abs_rel']:.3f} %")
    failed = promotable(sweeps, data)
    for name, law in data["settings"].items():
        if law.get("not_converged"):
            print(f"{name}: {len(law['not_converged'])} FEM case(s) did not converge; the law's nu1 range ends at "
                  f"{law['ranges']['nu1'][1]:g}")
    if args.promote:
        from coatimpact.analytic.unified import DEFAULT_LAW
        if failed:
            print("unified_fit: not promoting a law from an incomplete run", file=sys.stderr)
            return 1
        from coatimpact.analytic.unified import load_law
        promoted = named_laws(data, args)
        DEFAULT_LAW.write_text(json.dumps(merged_law(load_law(DEFAULT_LAW), promoted), indent=1, default=float)
                               + "\n")
        print(f"promoted {', '.join(promoted['settings'])} -> {DEFAULT_LAW}")
    print(f"wall time {time.perf_counter() - t0:.0f} s")
    return 1 if failed else 0

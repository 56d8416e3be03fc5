"""The paper's claims that need no FEM, measured against our independent solutions.

Each entry: (claim, where, the paper's number, ours, verdict). Used by the
analytic report (claims.md) and its summary file (coatimpact.runs.summary, read by
`make reproduce`); the tests in tests/ assert the same numbers independently.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from coatimpact.analytic import fits
from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.critical import critical_velocity_eq61, critical_velocity_numerical
from coatimpact.analytic.ham import HAMSolution
from coatimpact.analytic.ode import SHALLOW, solve_reference
from coatimpact.analytic.plate import bending_stiffness, bending_stiffness_exact, dissipation_factor, dissipation_factor_eq19
from coatimpact.analytic.table_a2 import TABLE_A2, table_a2_summary
from coatimpact.calibration.fit import approach_to_one
from coatimpact.runs.summary import verdict
from coatimpact.runs.text import md_table

LAMBDAS = np.linspace(0.0, 1.3, 53)
#: The ranges of Eq. (63) (Appendix A1), sampled log-uniformly for the trend claims.
MODULUS_GRID = np.geomspace(6, 100, 7)
RADIUS_GRID = np.geomspace(2, 100, 7)


def below(value: float, bound: float) -> str:
    """A round-off-level figure as the bound it meets ("< 1e-12"), or its value where it does not meet it: the
    digits of such a figure depend on the CPU and the BLAS kernels, the bound does not."""
    return f"< {bound:.0e}" if value < bound else f"{value:.1e}"


def force_symmetry_error(sol) -> float:
    """max |F(t) - F(t_t - t)| / F_m of a solution of Eq. (15) (0 for a conservative impact)."""
    t = np.linspace(0.0, sol.contact_duration, 401)
    r = solve_reference(sol.lam, t_eval=t)
    return float(np.max(np.abs(r.force - r.force[::-1])) / sol.max_force)


def max_rel(a, b):
    return float(np.max(np.abs(np.asarray(a) / np.asarray(b) - 1.0)))


def ham_scalars(lam, order, ref):
    h = HAMSolution(lam, order, 1.4 * ref.contact_duration)
    tc, dm = h.max_depth()
    tt = h.contact_duration()
    t = np.linspace(0, tt, 4001) if np.isfinite(tt) else np.linspace(0, h.t_end, 4001)
    impulse = np.trapezoid(np.maximum(h.depth(t), 0) ** 2, t)
    return dict(max_depth=dm, compression_duration=tc, contact_duration=tt, total_impulse=impulse)


def sweep(lams=LAMBDAS):
    """Reference ODE, fits and HAM scalars over lambda (the data of Figs. 3, 5, 7, 10, A6, A7)."""
    refs = [solve_reference(l) for l in lams]
    out = {"lam": np.asarray(lams)}
    for key in ("max_depth", "max_force", "contact_duration", "compression_duration", "recovery_duration",
                "asymmetry", "total_impulse", "restitution", "energy_loss"):
        out[f"ode_{key}"] = np.array([getattr(r, key) for r in refs])
    for n in (0, 1, 2):
        hs = [ham_scalars(l, n, r) for l, r in zip(lams, refs)]
        for key in hs[0]:
            out[f"ham{n}_{key}"] = np.array([h[key] for h in hs])
    out["fit_max_depth"] = fits.max_depth_eq23(lams)
    out["fit_max_force"] = fits.max_force_eq35(lams)
    out["fit_contact_duration"] = fits.contact_duration_eq36(lams)
    out["fit_compression_duration"] = fits.compression_duration_eq37(lams)
    out["fit_total_impulse"] = fits.total_impulse_eq43(lams)
    out["fit_energy_loss"] = fits.energy_loss_eq54(lams)
    out["fit_restitution"] = fits.restitution_eq55(lams)
    return out


def _add(rows: list, claim: str, where: str, paper: str, ours: str, ok) -> None:
    """Append one claim row of `claims` (claim, where, paper, ours and the verdict of `ok`: coatimpact.runs.summary's
    `verdict`, MEASURED where ok is None, the claim having no number to hold it to)."""
    rows.append(dict(claim=claim, where=where, paper=paper, ours=ours, verdict=verdict(ok)))


def _depth_claims(d: dict) -> list[dict]:
    """The d_m of Eq. 23 and of the HAM orders against the reference ODE (`sweep` data), and Eq. 32 as the
    first-order HAM solution."""
    rows = []
    add = functools.partial(_add, rows)
    e23 = max_rel(d["fit_max_depth"], d["ode_max_depth"])
    add("Eq. 23 approximates d_m within 1 % for lambda in [0, 1.3]", "Sec. 2.3, Fig. 3", "< 1 %",
        f"max {100 * e23:.2f} %", e23 < 0.01)
    for n, bound in ((0, 0.039), (1, 0.033), (2, 0.009)):
        err = max_rel(d[f"ham{n}_max_depth"], d["ode_max_depth"])
        add(f"HAM order {n}: d_m error below {100 * bound:.1f} % for lambda in [0, 1.3]", "Sec. 3.1, Fig. 5",
            f"< {100 * bound:.1f} %", f"max {100 * err:.2f} %", err < bound)
    add("Conclusion (1) ordering: order 0 < 3.3 %, order 1 < 3.9 %", "Sec. 4",
        "3.3 % / 3.9 %", f"{100 * max_rel(d['ham0_max_depth'], d['ode_max_depth']):.2f} % / "
        f"{100 * max_rel(d['ham1_max_depth'], d['ode_max_depth']):.2f} %",
        max_rel(d["ham0_max_depth"], d["ode_max_depth"]) < 0.033 and max_rel(d["ham1_max_depth"], d["ode_max_depth"]) < 0.039)
    from coatimpact.analytic.ham import first_order_eq32
    tt_grid = np.linspace(0, 6.0, 400)
    e32 = max(float(np.max(np.abs(first_order_eq32(l, tt_grid) - HAMSolution(l, 1, 6.0).depth(tt_grid))))
              for l in (0.0, 0.3, 0.6, 1.2))
    add("Eq. 32 (printed closed form) is the 1st-order HAM solution of Eqs. 27-30", "Sec. 2.4", "identity",
        # both sides are double-precision evaluations of O(1) expressions: agreement to ~1e-14, bound 1e-12
        f"max |difference| {below(e32, 1e-12)} (lambda = 0, 0.3, 0.6, 1.2)", e32 < 1e-10)
    return rows


def _conservative_claims() -> list[dict]:
    """lambda = 0 (the conservative impact): F_m, the symmetric force, I_t, e, t_t and t_c."""
    rows = []
    add = functools.partial(_add, rows)
    s0 = solve_reference(0.0)
    sym = force_symmetry_error(s0)
    add("lambda = 0: F_m = 1.310, symmetric force, I_t = 2, e = 1", "App. A4, Sec. 3.2",
        "1.310, symmetric, 2, 1", f"F_m = {s0.max_force:.4f}, max |F(t) - F(t_t - t)|/F_m {below(sym, 1e-9)}, "
        f"I_t = {s0.total_impulse:.6f}, e = {s0.restitution:.6f}",
        round(s0.max_force, 3) == 1.310 and sym < 1e-6 and abs(s0.total_impulse - 2) < 1e-6
        and abs(s0.restitution - 1) < 1e-6)
    add("lambda = 0: t_t = 3.210, t_c = 1.605 (Eqs. 36, 37 at 0)", "App. A4",
        "3.210, 1.605", f"{s0.contact_duration:.4f}, {s0.compression_duration:.4f}",
        round(s0.contact_duration, 3) == 3.210 and round(s0.compression_duration, 3) == 1.605)
    return rows


def _fit_claims(d: dict) -> list[dict]:
    """The closed fits of Eqs. 35-37, 43 and 55 against the ODE (`sweep` data), the rebound above lambda = 1.2 and
    the prefactors of Eqs. 56 and 57."""
    rows = []
    add = functools.partial(_add, rows)
    lam = d["lam"]
    for key, eq in (("max_force", "35"), ("contact_duration", "36"), ("compression_duration", "37"),
                    ("total_impulse", "43"), ("restitution", "55")):
        err = max_rel(d[f"fit_{key}"], d[f"ode_{key}"])
        add(f"Eq. {eq} ({key}) against the ODE, lambda in [0, 1.3]", "App. A4 / Sec. 3.2-3.3",
            "'agrees well' (no number)", f"max {100 * err:.2f} %", None)
    m = lam > 0.2
    err = max_rel(d["fit_restitution"][m], d["ode_restitution"][m])
    add("e of Eq. 55 within 5 % for lambda > 0.2 (paper: against FEM; here against the ODE)", "Sec. 3.3, Fig. 10",
        "< 5 %", f"max {100 * err:.2f} %", err < 0.05)
    e12 = solve_reference(1.2).restitution
    add("lambda > 1.2: rebound below V0/10, > 99 % of kinetic energy dissipated", "Sec. 3.2, Fig. 8a",
        "e < 0.1, xi > 0.99", f"ODE e(1.2) = {e12:.3f}, xi = {1 - e12**2:.3f}; Eq. 55: e = {fits.restitution_eq55(1.2):.3f}",
        e12 < 0.1)
    from scipy.optimize import brentq
    lam_rebound = brentq(lambda l: solve_reference(l).restitution - 0.1, 1.0, 3.0, xtol=1e-6)
    rows[-1]["ours"] += f"; e = 0.1 is reached only at lambda = {lam_rebound:.3f}"
    e56 = abs(fits.energy_loss_eq56(0.028) / fits.energy_loss_eq54(0.028) - 1)
    add("Eq. 56 within 5 % of Eq. 54 for lambda <= 0.028", "Sec. 3.3", "< 5 %", f"{100 * e56:.2f} % at 0.028", e56 < 0.05)
    k57 = 3.460 * math.pi / (8 * 3 ** (1 / 6))
    add("Eq. 57 prefactor = 3.460 pi/(8 3^(1/6))", "Sec. 3.3", "1.131", f"{k57:.4f}", round(k57, 3) == 1.131)
    return rows


def _plate_claims() -> list[dict]:
    """The plate and contact formulas on the Table A2 plates (Eqs. 6, 19, 61), gamma1 of Eq. 63 at its clipping rule
    and its trend, and the printed lambdas of Table A2."""
    rows = []
    add = functools.partial(_add, rows)
    cases = [table_a1_case(h2 * 1e-3, v0) for _, h2, v0 in TABLE_A2]
    eD = max(abs(bending_stiffness(c) / bending_stiffness_exact(c) - 1) for c in cases)
    add("Eq. 6 within 2.6 % of the exact two-layer D (Table A2 plates)", "Sec. 2.2", "< 2.6 %",
        f"max {100 * eD:.2f} %", eD < 0.026)
    e19 = max(abs(dissipation_factor_eq19(c) / dissipation_factor(c) - 1) for c in cases)
    add("Eq. 19 = alpha m_s / T (Eqs. 7, 14, 17)", "Sec. 2.2", "identity", f"max diff {below(e19, 1e-13)}", e19 < 1e-12)
    eV = max(abs(critical_velocity_eq61(c) / critical_velocity_numerical(c) - 1) for c in cases)
    add("Eq. 61 solves Eq. 60", "Sec. 3.5", "identity", f"max diff {below(eV, 1e-10)}", eV < 1e-9)
    from coatimpact.analytic.contact import PAPER_G, gamma1_formula
    g_edge = float(gamma1_formula(100, 100, PAPER_G))
    add("gamma1 is continuous at the clipping rule (both ratios > 100 -> gamma1 = 1)", "App. A2",
        "gamma1 = 1 beyond 100", f"Eq. 63 at (100, 100) = {g_edge:.4f}: a {100 * (g_edge - 1):.1f} % jump at the limit",
        abs(g_edge - 1) < 0.01)
    trend = approach_to_one(MODULUS_GRID, RADIUS_GRID, gamma1_formula(MODULUS_GRID[:, None], RADIUS_GRID[None, :], PAPER_G))
    add("gamma1 tends to 1 as E2/E1 and R/(2h1) increase (Eq. 63 as printed)", "App. A2, Fig. A3a", "tends to 1",
        trend["text"], trend["holds"])
    t2 = table_a2_summary()
    add("Table A2: each (h2, V0) gives the printed lambda (Eq. 19, to the 2 printed decimals)", "App. A1, Table A2",
        f"{t2['rows']} rows", f"{t2['reproduced']} rows reproduced; flagged: " + (", ".join(
            f"lambda = {r['printed_lambda']:.2f} -> {r['recomputed_lambda']:.3f}" for r in t2["flagged"]) or "none")
        + f". The others differ by at most {100 * t2['max_dev_our_gamma']:.3f} % with gamma = {t2['gamma']:.4f} "
        f"and {100 * t2['max_dev_gamma_one']:.4f} % with gamma = 1 (gamma^(1/3) - 1 = "
        f"{100 * t2['gamma_cube_root_shift']:.3f} %): the printed lambdas were computed with gamma = "
        + ("1" if t2["used_gamma_one"] else f"{t2['gamma']:.4f}"), not t2["flagged"])
    return rows


def _shallow_claims() -> list[dict]:
    """Table 1's shallow fits against the shallow ODE (Eq. 10)."""
    rows = []
    add = functools.partial(_add, rows)
    for lam_s in (0.2, 0.5, 1.0):
        s = solve_reference(lam_s, SHALLOW)
        add(f"Table 1 shallow fits reproduce the shallow ODE (Eq. 10 / T*), lambda* = {lam_s}", "Table 1",
            "fits of Peng et al. 2021b", f"d_m {100 * (fits.shallow_max_depth(lam_s) / s.max_depth - 1):+.1f} %, "
            f"t_t {100 * (fits.shallow_contact_duration(lam_s) / s.contact_duration - 1):+.1f} %, "
            f"e {100 * (fits.shallow_restitution(lam_s) / s.restitution - 1):+.1f} %",
            abs(fits.shallow_restitution(lam_s) / s.restitution - 1) < 0.05)
    return rows


def claims(data=None) -> list[dict]:
    """The rows (claim, where, paper, ours, verdict) of the paper's claims that need no FEM; `data`: `sweep()`
    (computed when None)."""
    d = sweep() if data is None else data
    return _depth_claims(d) + _conservative_claims() + _fit_claims(d) + _plate_claims() + _shallow_claims()


def markdown_table(rows) -> str:
    """The claims as a markdown table (coatimpact.runs.text.md_table: a '|' inside a cell is escaped)."""
    return md_table([(r["claim"], r["where"], r["paper"], r["ours"], r["verdict"]) for r in rows],
                    ["claim", "where", "paper", "ours", "verdict"]) + "\n"

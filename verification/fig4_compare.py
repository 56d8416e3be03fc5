"""The Fig. 4 cases' theory and the FEM against it: the tables and claims of `make verify-fig4`.

`theory` solves one case by the adaptive ODE reference (Eq. 15), RK4 and the HAM orders (Sec. 3.1); `method_rows`
puts d_m, t_t, t_c and e of each method and of the FEM at each resolution against the reference,
`convergence_and_depth_rows` gives the FEM's observed order over the three resolutions (the studies'
convergence_rows) and its three depth definitions (DEPTHS; the compared one is s - U, Zener's Eq. 4),
`ham_error_rows` the HAM's d_m error against the paper's bounds (HAM_BOUNDS), `fem_theory_lines` the FEM against the
ODE per quantity, and `fig4_claims` the claim rows of the job (coatimpact.runs.summary).
"""
from __future__ import annotations

import numpy as np

from coatimpact.analytic.ham import HAMSolution
from coatimpact.analytic.ode import solve_reference, solve_rk4
from coatimpact.analytic.plate import time_scale
from coatimpact.fem.impact_scalars import depth_candidates
from coatimpact.fem.results import ImpactRun
from coatimpact.runs.summary import MEASURED, claim_row, verdict
from coatimpact.runs.text import rel_percent
from coatimpact.verification.figures_analytic import ORDERS, RK4_STEP
from coatimpact.verification.studies.common import convergence_rows

DEPTHS = (("depth_plate", "s - U (sphere minus plate midplane)"), ("film_compression", "film compression at axis"),
          ("depth_from_force", "sqrt(F/k)"))


def theory(lam: float):
    ref = solve_reference(lam)
    t = np.linspace(0, 1.25 * ref.contact_duration, 800)
    out = dict(t=t, ref=solve_reference(lam, t_eval=t), ref_scalars=ref.scalars(), rk4=solve_rk4(lam, dt=RK4_STEP))
    for n, _, _ in ORDERS:
        h = HAMSolution(lam, n, t[-1])
        tc, dm = h.max_depth()
        out[f"ham{n}"] = h.depth(t)
        out[f"ham{n}_scalars"] = dict(max_depth=dm, compression_duration=tc, contact_duration=h.contact_duration())
    return out


def fem_dimensionless(res: ImpactRun, case):
    T, v0 = time_scale(case), case.impact_velocity
    return res.t / T, {k: v / (T * v0) for k, v in depth_candidates(res.history, case).items()}


#: The paper's bounds on the HAM's d_m error per order (Sec. 3.1: 3.9 %, 3.3 %, 0.9 %).
HAM_BOUNDS = (0.039, 0.033, 0.009)


def ham_error_rows(lam: float, T: dict) -> list[tuple]:
    """Rows (lambda, order, d_m error, claimed bound, verdict) of the HAM orders against the numerical reference at
    one lambda, from its theory (`theory(lam)`)."""
    ref = T["ref_scalars"]["max_depth"]
    rows = []
    for n, label, _ in ORDERS:
        err = abs(T[f"ham{n}_scalars"]["max_depth"] / ref - 1)
        rows.append((f"{lam}", label, f"{100 * err:.2f} %", f"{100 * HAM_BOUNDS[n]:.1f} %",
                     verdict(err < HAM_BOUNDS[n])))
    return rows


def fem_theory_lines(fem_scalars: dict, cases: dict, th: dict) -> tuple[list[tuple[str, str]], list[float]]:
    """The FEM (finest resolution) against the ODE (Eq. 15 with the paper's gamma) per quantity: [(quantity,
    sentence)] for d_m, t_t, e, and the relative d_m errors."""
    lines, dm_errs = [], []
    for key, label, ref_key in (("max_depth_plate", "d_m", "max_depth"), ("contact_duration", "t_t", "contact_duration"),
                                ("restitution", "e", "restitution")):
        errs = []
        for lam, sfem in fem_scalars.items():
            scale = time_scale(cases[lam]) * (cases[lam].impact_velocity if key == "max_depth_plate" else 1.0)
            val = getattr(sfem, key) / (scale if key != "restitution" else 1.0)
            errs.append((lam, rel_percent(val, th[lam]["ref_scalars"][ref_key])))
            if key == "max_depth_plate":
                dm_errs.append(errs[-1][1])
        lines.append((label, "FEM vs the ODE (Eq. 15 with the paper's gamma) "
                      + ", ".join(f"{e:+.2f} % at lambda = {lam}" for lam, e in errs)))
    return lines, dm_errs


#: Where the paper makes the claims of this job.
WHERE = "Sec. 3.1, Fig. 4"


def fig4_claims(ham_rows: list[tuple], fem_lines: list[tuple[str, str]], evidence: str = "report.md") -> list[dict]:
    """Claim rows (coatimpact.runs.summary) of the job: the HAM d_m error bounds on these cases (`ham_error_rows`) and
    the FEM against the theory per quantity (`fem_theory_lines`; the paper says 'agrees' without a number)."""
    claims = [claim_row(f"HAM {order[4:]} order: d_m error below {bound} (lambda = {lam}, vs the ODE)", WHERE,
                        f"< {bound}", err, v, evidence) for lam, order, err, bound, v in ham_rows]
    claims += [claim_row(f"Fig. 4: the FEM's {label} against the theory (ODE, Eq. 15)", WHERE, "'agrees' (no number)",
                         text.strip(), MEASURED, evidence) for label, text in fem_lines]
    return claims


def method_rows(lam, T, case, levels, res_pair) -> list[tuple]:
    """The per-method table rows of one Fig. 4 case: d_m, t_t, t_c (units of T, V0 T) and e of the numerical ODE,
    RK4, the HAM orders and the FEM at each resolution, each against the numerical ODE."""
    R = T["ref_scalars"]
    row = [("numerical (DOP853)", R["max_depth"], R["contact_duration"], R["compression_duration"], R["restitution"]),
           (f"RK4 dt = {RK4_STEP:g}", T["rk4"].max_depth, T["rk4"].contact_duration, T["rk4"].compression_duration,
            T["rk4"].restitution)]
    for n, label, _ in ORDERS:
        S = T[f"ham{n}_scalars"]
        row.append((label, S["max_depth"], S["contact_duration"], S["compression_duration"], float("nan")))
    Tt, v0 = time_scale(case), case.impact_velocity
    for (h_, n_), res in zip(res_pair, levels):
        name = f"FEM h = {h_ * 1e3:g} mm, t_t/{n_}"
        if res is not None:
            s = res.scalars
            row.append((name, s.max_depth_plate / (Tt * v0), s.contact_duration / Tt,
                         s.time_max_depth_plate / Tt, s.restitution))
    return [(f"{lam}", name, f"{dm:.4f} ({rel_percent(dm, R['max_depth']):+.2f} %)",
             f"{tt:.4f} ({rel_percent(tt, R['contact_duration']):+.2f} %)",
             f"{tc:.4f} ({rel_percent(tc, R['compression_duration']):+.2f} %)",
             "-" if np.isnan(e) else f"{e:.4f} ({rel_percent(e, R['restitution']):+.2f} %)")
            for name, dm, tt, tc, e in row]


#: The scalars of the convergence table, each named by its field.
CONVERGENCE_QUANTITIES = tuple((key, key) for key in ("max_depth_plate", "contact_duration", "restitution",
                                                      "max_force"))


def convergence_and_depth_rows(lam, T, case, levels) -> tuple[list, float, list]:
    """(convergence rows, their largest |last change|, the depth-definition row) of one Fig. 4 case run at all three
    resolutions (`levels`: its runs, coarse to fine; the observed order with the refinement ratio REFINEMENT,
    studies.common.convergence_rows)."""
    conv_rows, worst = convergence_rows(f"{lam}", levels, CONVERGENCE_QUANTITIES, levels)
    s, Tt, v0 = levels[-1].scalars, time_scale(case), case.impact_velocity
    depth_row = (f"{lam}", *(f"{getattr(s, 'max_' + k) / (Tt * v0):.4f}" for k, _ in DEPTHS),
                 f"{T['ref_scalars']['max_depth']:.4f}", f"{100 * s.max_film_strain:.0f} %")
    return conv_rows, worst, [depth_row]

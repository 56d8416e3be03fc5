"""The calibration's fits: Eq. (63) (gamma1, G1..G6) refitted per film setting to the gamma1 sweeps and Eq. (64)
(gamma2, g1..g10) to the gamma2 sweep (Appendix A2), with the paper's own fit scored on the same FEM points.

`fit_gamma1_sweeps` and `fit_gamma2_sweep` turn the sweeps' runs into the fits of calibration.fit (coefficients at
full precision, conditioning, standard errors, the well-posed form, a bootstrap, the trend of Appendix A2);
`mesh_error` and `uncertainty` give the fitted gamma1's standard uncertainty (bootstrap and the mesh error at
(18, 9)); `coefficient_record` is the coefficient file the run writes, which replaces the committed package data
(COMMITTED_FILE) only with `--promote`.
"""
from __future__ import annotations

import numpy as np

from coatimpact.analytic.case import table_a1_case
from coatimpact.analytic.contact import (DEFAULT_COEFFICIENTS, PAPER_G, PAPER_GAMMA1_COD, gamma1_formula,
                                         gamma_source)
from coatimpact.calibration.cases import DEPTH_RATIO, FILM_MODULUS, FILM_THICKNESS, PLATE_DEPTH_FACTOR
from coatimpact.calibration.fit import (approach_to_one, bootstrap_gamma1, fit_gamma1, fit_gamma1_wellposed,
                                        fit_gamma2)
from coatimpact.calibration.points import COMMITTED, FIG4_RATIOS, base_settings, grid_size, ratios
from coatimpact.runs.convergence import observed_order
from coatimpact.runs.provenance import provenance

#: The committed coefficients (package data), replaced only by --promote.
COMMITTED_FILE = DEFAULT_COEFFICIENTS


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

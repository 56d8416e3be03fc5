"""`make calibrate-gamma`: static FEM sweeps, refit of gamma1 (Eq. 63) and gamma2 (Eq. 64),
Fig. 2, Fig. A3, the sensitivity table and a markdown report (Appendix A1, A2).

`--quick` runs a coarse version (3 x 3 gamma1 grid, coarse mesh) in a few minutes.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from analytic.contact import PAPER_G, gamma1, gamma1_formula, gamma2_formula, hertz_force, conway_force
from calibration.cases import DEPTH_RATIO, FIG2_PAIRS, gamma1_grid, gamma2_grid, static_case
from calibration.fit import fit_gamma1, fit_gamma2
from verification.sweep import SweepPoint, run_sweep
from fem.static import StaticSettings
from verification.store import provenance

#: The setting whose coefficients are committed (see the report for why).
COMMITTED = ("neo-hookean", "sphere")
SETTINGS_COMPARED = (("small", "paraboloid"), ("neo-hookean", "sphere"))
#: A third gamma1 sweep in full runs only: Hencky (log strain), the closest to a linear-elastic material under NLGEOM.
SETTINGS_FULL_ONLY = (("hencky", "sphere"),)
COEFFICIENT_FILE = Path(__file__).resolve().parents[1] / "results" / "calibration" / "gamma_coefficients.json"


def base_settings(quick: bool, kinematics="small", gap="paraboloid", **kw) -> StaticSettings:
    return StaticSettings(kinematics=kinematics, gap=gap, load_steps=6 if quick else 8,
                          contact_size=2e-5 if quick else 1e-5, max_depth_ratio=DEPTH_RATIO, **kw)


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


def sensitivity_points(quick):
    """One-at-a-time variations around (E2/E1, R/2h1) = (18, 9), small strain, paraboloid gap."""
    base = base_settings(quick)
    d = base.as_dict()
    variants = [("baseline (small strain, paraboloid, P2, plate 3 a_max, R_out 6 mm)", static_case(18, 9), base)]
    for kin in ("small", "neo-hookean", "hencky"):
        for gap in ("paraboloid", "sphere"):
            if (kin, gap) != ("small", "paraboloid"):
                variants.append((f"kinematics {kin}, gap {gap}", static_case(18, 9),
                                 StaticSettings(**{**d, "kinematics": kin, "gap": gap})))
    for f in (2.0, 4.0, 8.0):
        variants.append((f"plate thickness {f:g} a_max", static_case(18, 9, plate_depth_factor=f), base))
    variants.append(("contact element size / 2", static_case(18, 9),
                     StaticSettings(**{**d, "contact_size": d["contact_size"] / 2})))
    variants.append(("penalty x 10", static_case(18, 9), StaticSettings(**{**d, "penalty_factor": 1000.0})))
    variants.append(("outer radius 12 mm", static_case(18, 9), StaticSettings(**{**d, "outer_radius": 12e-3})))
    variants.append(("P1 elements", static_case(18, 9), StaticSettings(**{**d, "degree": 1})))
    variants.append(("load steps x 2", static_case(18, 9), StaticSettings(**{**d, "load_steps": 2 * d["load_steps"]})))
    # volumetric locking check for gamma2 near incompressibility (committed model, P2 vs P3)
    nh = {**d, "kinematics": COMMITTED[0], "gap": COMMITTED[1]}
    for deg in (2, 3):
        variants.append((f"nu1 = 0.49, {COMMITTED[0]}/{COMMITTED[1]}, P{deg} (locking check)",
                         static_case(18, 9, nu1=0.49), StaticSettings(**{**nh, "degree": deg})))
    return [SweepPoint(c, s, label) for label, c, s in variants]


def ratios(point: SweepPoint):
    c = point.case
    return c.modulus_ratio, c.radius_ratio


def table(rows, header):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(rows_i) + " |" for rows_i in rows]
    return "\n".join(out)


def figure2(out, curves, fit_G, caption=""):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(9, 7))
    for ax, (r_ratio, m_ratio), tag in zip(axes.flat, FIG2_PAIRS, "abcd"):
        case = static_case(m_ratio, r_ratio)
        for (kin, gap), res in curves[(r_ratio, m_ratio)].items():
            if res is None:
                continue
            ax.plot(res["depth"] / case.film_thickness, res["force_contact"], "o-", ms=3, label=f"FEM {kin}/{gap}")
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
    import matplotlib
    matplotlib.use("Agg")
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="results/calibration")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--write-coefficients", default=None,
                    help="where to write the coefficient JSON (default: results/calibration/gamma_coefficients.json "
                         "for a full run; <out>/gamma_coefficients_quick.json with --quick)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tag = "quick" if args.quick else "full"
    t0 = time.perf_counter()

    g1 = {}
    for kin, gap in SETTINGS_COMPARED + (() if args.quick else SETTINGS_FULL_ONLY):
        pts = gamma1_points(args.quick, kin, gap)
        g1[(kin, gap)] = (pts, run_sweep(pts, out / f"sweep_{tag}_gamma1_{kin}_{gap}", args.workers))
    pts2 = gamma2_points(args.quick, *COMMITTED)
    res2 = run_sweep(pts2, out / f"sweep_{tag}_gamma2_{COMMITTED[0]}_{COMMITTED[1]}", args.workers)
    pts_s = sensitivity_points(args.quick)
    res_s = run_sweep(pts_s, out / f"sweep_{tag}_sensitivity", args.workers)

    n_grid = 9 if args.quick else 49
    fits, residual_rows = {}, {}
    for key, (pts, res) in g1.items():
        data = [(*ratios(p), r["gamma_final"]) for p, r in zip(pts[:n_grid], res[:n_grid]) if r is not None]
        x, y, gam = (np.array(v) for v in zip(*data))
        fits[key] = fit_gamma1(x, y, gam) | {"points": len(data), "failed": n_grid - len(data)}
        fits[key]["paper_fit_cod"] = float(1 - np.sum((gamma1_formula(x, y, PAPER_G) - gam) ** 2)
                                           / np.sum((gam - gam.mean()) ** 2))
        fits[key]["paper_fit_mean_ratio"] = float(np.mean(gam / gamma1_formula(x, y, PAPER_G)))
        residual_rows[key] = [(f"{a:.3g}", f"{b:.3g}", f"{c:.4f}", f"{float(gamma1_formula(a, b, fits[key]['G'])):.4f}",
                               f"{float(gamma1_formula(a, b, PAPER_G)):.4f}",
                               f"{100 * (c / float(gamma1_formula(a, b, PAPER_G)) - 1):+.1f} %") for a, b, c in data]
    ref = next((r["gamma_final"] for p, r in zip(pts2, res2)
                if r is not None and p.case.film_poisson_ratio == 0.21 and p.case.plate_poisson_ratio == 0.21), None)
    if ref is None:
        raise RuntimeError("gamma2 sweep: the reference point nu1 = nu2 = 0.21 failed; cannot normalise gamma2")
    g2_data = [(p.case.film_poisson_ratio, p.case.plate_poisson_ratio, r["gamma_final"] / ref)
               for p, r in zip(pts2, res2) if r is not None]
    n1, n2, g2v = (np.array(v) for v in zip(*g2_data))
    fit2 = fit_gamma2(n1, n2, g2v)

    chosen = fits[COMMITTED]
    coeffs = {
        "description": "gamma1 (Eq. 63) and gamma2 (Eq. 64) refitted to our static FEM (make calibrate-gamma)",
        "model": {**base_settings(args.quick, *COMMITTED).as_dict(),
                  "plate_thickness": "3 a_max", "depth_ratio": DEPTH_RATIO},
        "G": chosen["G"], "gamma1_cod": chosen["cod"], "g": fit2["g"], "gamma2_cod": fit2["cod"],
        "nu1_range": [0.0, 0.49], "nu2_range": [0.1, 0.45], "quick": args.quick, "provenance": provenance(),
    }
    coef_path = Path(args.write_coefficients) if args.write_coefficients else (
        out / "gamma_coefficients_quick.json" if args.quick else COEFFICIENT_FILE)
    coef_path.parent.mkdir(parents=True, exist_ok=True)
    coef_path.write_text(json.dumps(coeffs, indent=2, default=str) + "\n")

    curves = {}
    for r_ratio, m_ratio in FIG2_PAIRS:
        curves[(r_ratio, m_ratio)] = {}
        for key, (pts, res) in g1.items():
            for p, r in zip(pts[n_grid:], res[n_grid:]):
                if abs(p.case.radius_ratio - r_ratio) < 1e-9 and abs(p.case.modulus_ratio - m_ratio) < 1e-9:
                    curves[(r_ratio, m_ratio)][key] = r

    from meshing.axisym import create_mesh, quality_summary, write_xdmf
    c0, s0 = pts_s[0].case, pts_s[0].settings
    md = create_mesh(c0.film_thickness, c0.plate_thickness, s0.outer_radius, s0.mesh_settings(c0))
    write_xdmf(md, out / "mesh_18_9.xdmf")
    mesh_q = quality_summary(md.mesh)
    base_g = res_s[0]["gamma_final"] if res_s[0] is not None else float("nan")
    by_label = {p.label: r for p, r in zip(pts_s, res_s)}
    conv = [abs(by_label[k]["gamma_final"] / base_g - 1) for k in ("contact element size / 2", "penalty x 10")
            if by_label.get(k) is not None]
    bs = base_settings(args.quick)
    caption = (f"FEM: P2, contact element {bs.contact_size * 1e3:g} mm, penalty {bs.penalty_factor:g} E1'/h, "
               f"{bs.load_steps} load steps, plate 3 a_max, R_out 6 mm; at (18, 9) halving h / penalty x 10 change "
               f"gamma by " + " / ".join(f"{100 * c:.2f} %" for c in conv))
    figure2(out, curves, chosen["G"], caption)
    g1_chosen = [(*ratios(p), r["gamma_final"]) for p, r in zip(*[v[:n_grid] for v in g1[COMMITTED]]) if r is not None]
    figureA3(out, g1_chosen, chosen["G"], g2_data, fit2["g"], caption + f"; setting {'/'.join(COMMITTED)}")
    sens_rows = [(p.label, f"{r['gamma_final']:.4f}" if r else "failed",
                  f"{100 * (r['gamma_final'] / base_g - 1):+.2f} %" if r else "", str(r["dofs"]) if r else "")
                 for p, r in zip(pts_s, res_s)]

    lines = [f"# gamma recalibration ({'QUICK, coarse' if args.quick else 'full resolution'})", "",
             f"Static FEM (dolfinx, axisymmetric, frictionless penalty contact), gamma = F/(pi E1' R delta^2/(2h1)) "
             f"at delta/(2h1) = {DEPTH_RATIO}; 2h1 = 0.1 mm, E1 = 4 GPa, plate thickness 3 a_max, outer radius 6 mm, "
             f"bottom fixed, outer edge free. Mesh: contact element size {base_settings(args.quick).contact_size * 1e3:.3g} mm "
             f"(P2), penalty k = 100 E1'/h, {base_settings(args.quick).load_steps} load steps. Wall time "
             f"{time.perf_counter() - t0:.0f} s.", "",
             f"Baseline mesh at (18, 9) (`mesh_18_9.xdmf`, opens in ParaView): {mesh_q['cells']} triangles, "
             f"edges {mesh_q['min_edge'] * 1e3:.4f}-{mesh_q['max_edge'] * 1e3:.3f} mm, worst aspect "
             f"{mesh_q['worst_aspect']:.2f} (1 = equilateral).", "",
             "## gamma1 fits (Eq. 63)", "",
             table([(f"{k[0]}/{k[1]}", str(v["points"]), ", ".join(f"{c:.5g}" for c in v["G"]), f"{v['cod']:.4f}",
                     f"{v['rms']:.4f}", f"{v['paper_fit_cod']:.3f}", f"{v['paper_fit_mean_ratio']:.3f}")
                    for k, v in fits.items()],
                   ["setting", "points", "G1..G6 (ours)", "COD (ours)", "rms", "COD of the paper's fit on our points",
                    "mean FEM / paper's gamma1"]), "",
             f"Paper: COD = 0.9965 with G = {PAPER_G}.", "",
             "## gamma2 fit (Eq. 64), at (E2/E1, R/2h1) = (18, 9), setting " + "/".join(COMMITTED), "",
             f"g1..g10 = {', '.join(f'{c:.5g}' for c in fit2['g'])}; COD = {fit2['cod']:.5f} (paper: 0.9999); "
             f"gamma2(0.21, 0.21) = {fit2['value_at_reference']:.4f}; max |residual| = {fit2['max_abs_residual']:.4f}.", "",
             table([(f"{a}", f"{b}", f"{c:.4f}", f"{float(gamma2_formula(a, b, fit2['g'])):.4f}") for a, b, c in g2_data],
                   ["nu1", "nu2", "gamma2 FEM", "gamma2 fit"]), "",
             "## Sensitivity at (E2/E1, R/2h1) = (18, 9) (paper's fit: gamma1 = 0.996)", "",
             table(sens_rows, ["variant", "gamma", "vs baseline", "DOFs"]), "",
             "## Verdict on the paper's gamma1 fit", "",
             "; ".join(f"{k[0]}/{k[1]}: FEM/paper = {v['paper_fit_mean_ratio']:.3f} on average, the paper's fit has "
                       f"COD {v['paper_fit_cod']:.3f} on our points (ours: {v['cod']:.4f})" for k, v in fits.items())
             + ". " + (f"At (18, 9) the paper's 0.996 lies between small strain ({res_s[0]['gamma_final']:.3f}) and the "
                       "finite-strain models of the sensitivity table; no single setting reproduces the paper's surface, "
                       "and the choice of large-strain model moves gamma by more than the paper's fitting error."
                       if res_s[0] is not None else ""), "",
             "Closest to the paper's surface on average: " + min(
                 fits, key=lambda k: abs(np.log(fits[k]["paper_fit_mean_ratio"])))[0] + "/" + min(
                 fits, key=lambda k: abs(np.log(fits[k]["paper_fit_mean_ratio"])))[1] + ".", "",
             f"## Committed coefficients: {'/'.join(COMMITTED)}", "",
             "The committed file uses the neo-Hookean film and plate with the exact sphere gap: at delta/(2h1) = 0.4 "
             "the film is compressed by ~40 %, where small strain is not a valid model, and the exact gap is the "
             "geometry a commercial code's analytic rigid sphere uses. Hencky (log strain, closest to a linear-elastic "
             "material under NLGEOM) is in the sensitivity table; which hyperelastic law the paper's Abaqus material "
             "amounts to is not stated, and the spread between the laws is itself a result.", "",
             f"Written to `{coef_path}`.", ""]
    for key, rows in residual_rows.items():
        lines += [f"## Residuals, {key[0]}/{key[1]}", "",
                  table(rows, ["E2/E1", "R/2h1", "gamma1 FEM", "our fit", "paper's fit", "FEM vs paper"]), ""]
    (out / f"report{'_quick' if args.quick else ''}.md").write_text("\n".join(lines))
    print("\n".join(lines[:40]))
    print(f"wrote {out}/fig2.png, figA3.png, report, {coef_path}")


if __name__ == "__main__":
    main()

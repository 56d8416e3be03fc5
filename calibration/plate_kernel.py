"""`coatimpact plate-kernel`: the plate's step response tabulated by the dynamic FEM (package data for the unified model).

For each load radius a/2h2 of RADIUS_RATIOS and each Poisson ratio, one run of fem.plate_kernel: the bare plate's
axis displacement at the top and at the midplane under a parabolic load step, w E 2h2 / F against tau = t c / 2h2
(c = sqrt(E/rho)). analytic.plate_response reads the table (`tabulated_step_response`), interpolating in ln(a/2h2)
and tau. Evidence: the same run at three resolutions (`KernelSettings.refined`: half, default, double elements and
steps) at CONVERGENCE_RATIO, with the last change and the observed order at a few tau; each run's mesh, steps and
wall time; the code revision and versions.

Resumable: each run is saved to <out>/runs/<key>.json as it ends (the key hashes its inputs and the step response's
solver sources, `run_key`), and a saved run is not repeated. `--promote` copies <out>/plate_kernel.json to analytic/data/plate_kernel.json.

    coatimpact plate-kernel [--quick] [--out DIR] [--promote]
"""
from __future__ import annotations

import hashlib
import json
import shutil
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np

from coatimpact.runs.convergence import observed_order
from coatimpact.runs.report import Report, Section, render

#: Load radii a/2h2 of the table (the validation set's contacts reach a/2h2 of about 1: a plate thinner than the
#: contact is wide) and the Poisson ratios: 0.15 to 0.35,
#: the plates of the validation domain (Table A1's plate: 0.21; glass about 0.22, titanium and steels 0.3, aluminium
#: 0.33); KernelSettings' edge guard holds up to 0.35. Between them the model interpolates (KernelTable.responses);
#: `interpolation_check` states the error of that.
RADIUS_RATIOS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 1.0, 1.4, 2.0)
POISSON_RATIOS = (0.15, 0.21, 0.25, 0.3, 0.35)
QUICK_RADIUS_RATIOS = (0.05, 0.35)
#: The interpolation check's report splits the load radii at this a/2h2.
SMALL_RADIUS = 0.05
#: The convergence check's load radius and the tau at which it is read.
CONVERGENCE_RATIO = 0.35
CONVERGENCE_TAUS = (5.0, 20.0, 50.0, 100.0)
PACKAGE_TABLE = Path(__file__).resolve().parents[1] / "analytic" / "data" / "plate_kernel.json"


def base_settings(quick: bool):
    from coatimpact.fem.plate_kernel import KernelSettings
    if quick:
        return KernelSettings(thickness_cells=4, radius_cells=3, far_cells=2, steps_per_tau=5, tau_max=30.0,
                              outer_factor=25.0)
    return KernelSettings(thickness_cells=8, radius_cells=6, far_cells=4, steps_per_tau=10)


def run_key(radius_ratio: float, poisson_ratio: float, settings) -> str:
    """The run's inputs (load radius, Poisson ratio, settings) and the code it runs: the step response's own
    solver sources (coatimpact.runs.provenance.source_hash of PLATE_KERNEL_ROOTS), not those of the impact."""
    from coatimpact.runs.provenance import PLATE_KERNEL_ROOTS, source_hash
    text = json.dumps(dict(a=radius_ratio, nu=poisson_ratio, settings=asdict(settings),
                           code=source_hash(roots=PLATE_KERNEL_ROOTS)), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def cached_run(out: Path, radius_ratio: float, poisson_ratio: float, settings):
    """The run (fem.kernel_run.KernelRun: tau, top, middle, info), from <out>/runs/<key>.json or computed and saved
    (its `to_record()`, atomically)."""
    from coatimpact.fem.kernel_run import KernelRun
    from coatimpact.fem.plate_kernel import plate_step_response
    path = out / "runs" / f"{run_key(radius_ratio, poisson_ratio, settings)}.json"
    if path.exists():
        return KernelRun.from_record(json.loads(path.read_text()))
    r = plate_step_response(radius_ratio, poisson_ratio, settings)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(r.to_record()))
    tmp.replace(path)
    print(f"[plate-kernel] a/2h2 = {radius_ratio:g}, nu = {poisson_ratio:g}: {r.info['dofs']} DOFs, "
          f"{r.info['steps']} steps, {r.info['wall_time']:.0f} s", flush=True)
    return r


def convergence(out: Path, quick: bool, nu: float) -> dict:
    """The three-resolution check at CONVERGENCE_RATIO: f_top and f_mid at CONVERGENCE_TAUS per level, the last
    change and the observed order (coatimpact.runs.convergence.observed_order)."""
    base = base_settings(quick)
    coarse = type(base)(max(1, base.thickness_cells // 2), max(1, base.radius_cells // 2), max(1, base.far_cells // 2),
                        max(1, base.steps_per_tau // 2), base.tau_max, base.outer_factor)
    levels = [coarse, base, base.refined(2)]
    recs = [cached_run(out, CONVERGENCE_RATIO, nu, s) for s in levels]
    rows = []
    for tau in (t for t in CONVERGENCE_TAUS if t <= base.tau_max):
        for key in ("top", "middle"):
            vals = [float(np.interp(tau, r.tau, getattr(r, key))) for r in recs]
            c = observed_order(*vals)
            rows.append(dict(tau=tau, quantity=key, values=vals, last_change=c["change"], order=c["order"]))
    return dict(radius_ratio=CONVERGENCE_RATIO, poisson_ratio=nu, levels=[asdict(s) for s in levels], rows=rows)


def interpolation_check(data: dict) -> list[dict]:
    """The error of the table's interpolation across nu2: each inner tabulated nu2 left out and interpolated from the
    others (analytic.plate_response.KernelTable.responses, exclude=), against its own runs, per load radius: the
    largest |difference| of f_top and of f_mid over tau, relative to the largest |f| of that run. The spacing is
    then wider than the table's own, so this bounds the error between tabulated values from above."""
    from coatimpact.analytic.case import CoatedPlateCase
    from coatimpact.analytic.plate_response import KernelTable
    from coatimpact.fem.plate_kernel import bare_plate
    table = KernelTable.of(data)
    tau = np.asarray(data["tau"], float)
    keys = sorted(data["poisson_ratios"], key=float)
    rows = []
    for key in keys[1:-1]:
        case: CoatedPlateCase = bare_plate(float(key))
        for i, a in enumerate(data["radius_ratios"]):
            mid, local = table.responses(case, a, tau, exclude=key)
            got = dict(middle=mid, top=mid + local)
            err = {q: float(np.max(np.abs(got[q] - np.asarray(data["poisson_ratios"][key][q][i])))
                            / np.max(np.abs(data["poisson_ratios"][key][q][i]))) for q in ("top", "middle")}
            rows.append(dict(poisson_ratio=float(key), radius_ratio=a, **err))
    return rows


#: The cases of `model_interpolation_check`: the Fig. 12 film (E1 = 6 GPa) on plates h2 [m] at V0 [m/s], lambda from
#: about 0.05 to 1.
MODEL_CHECK_CASES = ((0.15e-3, 10.0), (0.3e-3, 3.84), (0.6e-3, 1.0), (1.2e-3, 0.3))


def model_interpolation_check(data: dict, folder: Path) -> list[dict]:
    """The interpolation error in what the unified model predicts: each inner nu2 left out of the table (a copy in
    `folder` without that row), the model (analytic.unified_plate) at MODEL_CHECK_CASES with that nu2 on the full
    table and on the reduced one; the largest relative difference of d_m, t_t, F_m over the cases and of e."""
    from coatimpact.analytic.case import table_a1_case
    from coatimpact.analytic.unified_plate import PlateModelSettings, solve_unified_plate
    keys = sorted(data["poisson_ratios"], key=float)
    full = folder / "plate_kernel.json"
    full.write_text(json.dumps(data))
    rows = []
    for key in keys[1:-1]:
        reduced = folder / f"plate_kernel_without_{key}.json"
        reduced.write_text(json.dumps(dict(data, poisson_ratios={k: v for k, v in data["poisson_ratios"].items()
                                                                 if k != key})))
        worst = dict(max_depth=0.0, contact_duration=0.0, max_force=0.0, restitution=0.0)
        for h2, v0 in MODEL_CHECK_CASES:
            case = table_a1_case(h2, v0, film_youngs_modulus=6e9, plate_poisson_ratio=float(key))
            a, b = (solve_unified_plate(case, PlateModelSettings(kernel_table=str(t))) for t in (full, reduced))
            assert a.plate == b.plate == "table", (key, h2, v0)
            for q, field in (("max_depth", "max_depth_si"), ("contact_duration", "contact_duration_si"),
                             ("max_force", "max_force_si")):
                worst[q] = max(worst[q], abs(getattr(b, field) / getattr(a, field) - 1))
            worst["restitution"] = max(worst["restitution"], abs(b.restitution - a.restitution))
        rows.append(dict(poisson_ratio=float(key), **worst))
    return rows


#: Significant digits of the committed table: 1e-6 relative, far below the runs' own discretisation change (the
#: convergence check's last change, 1e-4 to 1e-2); full precision would put the package file over 2 MiB.
TABLE_DIGITS = 6


def stored(values) -> list[float]:
    """`values` to TABLE_DIGITS significant digits (the committed table's precision)."""
    return [float(f"{v:.{TABLE_DIGITS}g}") for v in values]


def tabulate(out: Path, quick: bool) -> dict:
    from coatimpact.runs.provenance import provenance
    settings = base_settings(quick)
    ratios = QUICK_RADIUS_RATIOS if quick else RADIUS_RATIOS
    table = {}
    for nu in POISSON_RATIOS:
        recs = [cached_run(out, a, nu, settings) for a in ratios]
        table[f"{nu:g}"] = dict(top=[stored(r.top) for r in recs], middle=[stored(r.middle) for r in recs],
                                runs=[r.info for r in recs])
    tau = cached_run(out, ratios[0], POISSON_RATIOS[0], settings).tau
    prov = provenance()
    data = dict(description="Bare-plate axis displacement under a parabolic load step (fem.plate_kernel): w E 2h2 / F "
                            "at the top surface ('top') and the midplane ('middle') against tau = t c / 2h2, "
                            "c = sqrt(E/rho); rows: radius_ratios (a/2h2), per Poisson ratio.",
                quick=quick, settings=asdict(settings), radius_ratios=list(ratios), tau=stored(tau), poisson_ratios=table,
                convergence=convergence(out, quick, POISSON_RATIOS[0]),
                provenance={k: prov[k] for k in prov if k == "code_revision" or k == "date" or k.startswith("version_")})
    data["interpolation"] = interpolation_check(data)
    if not quick:
        data["model_interpolation"] = dict(cases=[dict(h2=h2, impact_velocity=v0) for h2, v0 in MODEL_CHECK_CASES],
                                           rows=model_interpolation_check(data, out))
    return data


def report(data: dict) -> Report:
    """report.md of the table: its settings, the convergence check, the interpolation across nu2 and the runs."""
    from coatimpact.runs.text import md_table
    conv = data["convergence"]
    rows = [(f"{r['tau']:g}", r["quantity"], *(f"{v:.6g}" for v in r["values"]), f"{100 * r['last_change']:+.3f} %",
             "-" if r["order"] is None else f"{r['order']:.2f}") for r in conv["rows"]]
    runs = [(f"{a:g}", f"{nu}", str(i["dofs"]), str(i["steps"]), f"{i['contact_size'] / 1e-3:.4g}",
             f"{i['wall_time']:.0f}") for nu, t in data["poisson_ratios"].items()
            for a, i in zip(data["radius_ratios"], t["runs"])]
    by_nu = {}
    for r in data.get("interpolation", []):
        by_nu.setdefault(r["poisson_ratio"], []).append(r)
    def worst(rs, small):
        sel = [r for r in rs if (r["radius_ratio"] <= SMALL_RADIUS) == small]
        return f"{100 * max(max(r['top'], r['middle']) for r in sel):.3f} %" if sel else "-"
    interp = [(f"{nu:g}", worst(rs, True), worst(rs, False)) for nu, rs in by_nu.items()]
    model_cases = data.get("model_interpolation", {}).get("cases", [])
    model_rows = [(f"{r['poisson_ratio']:g}", *(f"{100 * r[q]:.3f} %" for q in ("max_depth", "contact_duration",
                                                                              "max_force")), f"{r['restitution']:.4f}")
                  for r in data.get("model_interpolation", {}).get("rows", [])]
    return Report("The plate's step response by FEM (package data of the unified model)", (
        Section("Settings", [f"Settings: {data['settings']}.", ""], heading=""),
        Section(f"Convergence at a/2h2 = {conv['radius_ratio']:g}, nu = {conv['poisson_ratio']:g} (half, default, "
                "double resolution)", [md_table(rows, ["tau", "axis point", "half", "default", "double", "last change",
                                                "observed order"]), ""]),
        Section("Interpolation across nu2", [
            "Each inner nu2 left out and interpolated from the others (a wider spacing than the table's: an upper "
            "bound), largest |difference| over tau relative to the largest |f|:", "",
            md_table(interp, ["nu2", f"a/2h2 <= {SMALL_RADIUS:g} (top or middle)", f"a/2h2 > {SMALL_RADIUS:g}"]),
            "",
            "Compare the pointwise error with the convergence check's pointwise changes above. In what the unified model predicts (the same nu2 left out; the Fig. 12 "
            "film on plates h2 = " + ", ".join(f"{c['h2'] * 1e3:g}" for c in model_cases) + " mm), largest over the "
            "cases:", "",
            md_table(model_rows, ["nu2 left out", "d_m", "t_t", "F_m", "e (difference)"]), ""]),
        Section("Runs", [md_table(runs, ["a/2h2", "nu", "DOFs", "steps", "contact element / 2h2", "wall time [s]"]),
                         ""])))


def add_arguments(ap) -> None:
    ap.add_argument("--quick", action="store_true", help="coarse runs, two load radii, tau <= 30 (a smoke test)")
    ap.add_argument("--out", type=Path, default=None, help="output folder (default results/plate_kernel[-quick])")
    ap.add_argument("--promote", action="store_true", help="copy the table to analytic/data/plate_kernel.json "
                                                           "(not from --quick)")


def run(args, ap) -> int:
    out = args.out or Path("results") / ("plate_kernel-quick" if args.quick else "plate_kernel")
    out.mkdir(parents=True, exist_ok=True)
    data = tabulate(out, args.quick)
    (out / "plate_kernel.json").write_text(json.dumps(data) + "\n")
    (out / "report.md").write_text(render(report(data)).removesuffix("\n"))   # ends with its last blank line
    print(f"[plate-kernel] wrote {out / 'plate_kernel.json'} and {out / 'report.md'}")
    if args.promote:
        if args.quick:
            print("[plate-kernel] not promoted: a --quick table", file=sys.stderr)
            return 1
        shutil.copyfile(out / "plate_kernel.json", PACKAGE_TABLE)
        print(f"[plate-kernel] promoted -> {PACKAGE_TABLE}")
    return 0

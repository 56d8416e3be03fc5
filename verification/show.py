"""`coatimpact show`: the summary of stored FEM runs (the records of coatimpact.runs.sweep / fem-check --out).

A record holds the inputs (case, settings), the results (static: F(delta) and gamma; impact: the scalars and
the histories) and the provenance (code revision and source hash, library versions, date, host). `show`
verifies each file's checksums (coatimpact.runs.store.read_record) and refuses a damaged one by name.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from coatimpact.runs.store import read_record

#: Impact scalars shown (key, label, unit).
IMPACT_ROWS = (("max_depth_plate", "d_m", "m"), ("max_force", "F_m", "N"), ("contact_duration", "t_t", "s"),
               ("restitution", "e", "-"), ("total_impulse", "I_t", "N s"), ("energy_drift", "energy drift", "-"))


def records_in(path: Path) -> list[tuple[Path, dict]]:
    """(path, record) of one record file or of every complete record in a folder (partial histories are
    listed with complete = False). A missing path, an empty folder or a damaged file is a ValueError."""
    path = Path(path)
    if path.is_dir():
        files = sorted(path.glob("case_*.h5"))
        if not files:
            raise ValueError(f"{path} holds no run records (case_*.h5)")
    elif path.is_file():
        files = [path]
    else:
        raise ValueError(f"{path} does not exist (give a case_*.h5 record or a folder of them)")
    out = []
    for f in files:
        rec, why = read_record(f, allow_incomplete=True)
        if rec is None:
            raise ValueError(f"{f}: not a valid run record ({why})")
        out.append((f, rec))
    return out


def _case_text(case: dict) -> str:
    return (f"R = {case['sphere_radius'] * 1e3:.4g} mm, 2h1 = {case['film_thickness'] * 1e3:.4g} mm, "
            f"E1 = {case['film_youngs_modulus'] / 1e9:.4g} GPa, nu1 = {case['film_poisson_ratio']:g}, "
            f"2h2 = {case['plate_thickness'] * 1e3:.4g} mm, E2 = {case['plate_youngs_modulus'] / 1e9:.4g} GPa, "
            f"nu2 = {case['plate_poisson_ratio']:g}"
            + (f", V0 = {case['impact_velocity']:g} m/s" if case.get("impact_velocity") is not None else ""))


def _settings_text(s: dict) -> str:
    h = s.get("contact_size")
    text = f"{s['kinematics']} strain, {s['gap']} gap, P{s['degree']}, penalty {s['penalty_factor']:g} E1'/h"
    if h:
        text += f", h = {h * 1e3:.4g} mm"
    if "steps_per_contact" in s:
        text += f", dt = t_t/{s['steps_per_contact']}, HHT alpha = {s['alpha']:g}"
    if "load_steps" in s:
        text += f", {s['load_steps']} load steps to delta/2h1 = {s['max_depth_ratio']:g}"
    return text


def summary_lines(records: list[tuple[Path, dict]]) -> list[str]:
    lines = []
    for path, r in records:
        lines += [f"{path}: {r.get('label') or r['key']} ({r['kind']}{'' if r['complete'] else ', INCOMPLETE'})",
                  f"  case:     {_case_text(r['case'])}",
                  f"  settings: {_settings_text(r['settings'])}, {r.get('dofs', '?')} DOFs"]
        if r["kind"] == "StaticSettings":
            depth, force = np.asarray(r["depth"]), np.asarray(r["force_contact"])
            lines.append(f"  result:   gamma = {r['gamma_final']:.6g} at delta = {depth[-1] * 1e6:.4g} um "
                         f"(F = {force[-1]:.4g} N), peak film strain {100 * r['max_film_strain']:.1f} %")
        elif r.get("scalars"):
            sc = r["scalars"]
            lines.append("  result:   " + ", ".join(f"{lab} = {sc[k]:.5g} {u}" for k, lab, u in IMPACT_ROWS
                                                      if sc.get(k) is not None)
                         + ("; RE-CONTACT after the first separation" if sc.get("recontact") else ""))
        else:
            lines.append(f"  result:   none (the run stopped at t = {np.asarray(r['t'])[-1]:.4g} s)"
                         if "t" in r else "  result:   none")
        lines.append(f"  made by:  {r['code_revision'][:12]} on {r['host']}, {r['date'][:19]}, dolfinx "
                     f"{r.get('version_dolfinx', '?')}, PETSc {r.get('version_petsc', '?')}")
    return lines

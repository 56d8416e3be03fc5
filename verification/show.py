"""`coatimpact show`: the summary of stored FEM runs (the records of coatimpact.runs.sweep / fem-check --out).

A record holds the inputs (case, settings), the results (static: F(delta) and gamma; impact: the scalars and
the histories) and the provenance (code revision and source hash, library versions, date, host). `show`
verifies each file's checksums (coatimpact.runs.store.read_record) and refuses a damaged one by name.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from coatimpact.runs.provenance import short_revision
from coatimpact.fem.results import IMPACT_KIND, INDENTATION_KIND, ImpactRun, IndentationResult, load_run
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
    """The case's geometry and materials in mm, GPa (`CoatedPlateCase.as_dict()`)."""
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


def _result_text(run: ImpactRun | IndentationResult) -> str:
    """The result line of a stored run (coatimpact.fem.results): gamma at the last load step (indentation), the impact scalars, or
    where an incomplete impact stopped."""
    if isinstance(run, IndentationResult):
        strain = "n/a" if run.max_film_strain is None else f"{100 * run.max_film_strain:.1f} %"
        return (f"gamma = {run.gamma_final:.6g} at delta = {np.asarray(run.depth)[-1] * 1e6:.4g} um "
                f"(F = {np.asarray(run.force_contact)[-1]:.4g} N), peak film strain {strain}")
    sc = run.scalars
    if sc is not None:
        return (", ".join(f"{lab} = {getattr(sc, k):.5g} {u}" for k, lab, u in IMPACT_ROWS
                          if getattr(sc, k) is not None)
                + ("; RE-CONTACT after the first separation" if sc.recontact else ""))
    return f"none (the run stopped at t = {run.t[-1]:.4g} s)" if "t" in run.history else "none"


def summary_lines(records: list[tuple[Path, dict]]) -> list[str]:
    """The summary of each record (records_in), read as its stored run (coatimpact.fem.results.load_run);
    ValueError naming the file for a record of another kind."""
    lines = []
    for path, rec in records:
        try:
            r = load_run(rec)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
        kind = INDENTATION_KIND if isinstance(r, IndentationResult) else IMPACT_KIND
        prov = r.provenance
        lines += [f"{path}: {r.label or r.key} ({kind}{'' if r.complete else ', INCOMPLETE'})",
                  f"  case:     {_case_text(r.case.as_dict())}",
                  f"  settings: {_settings_text(r.settings)}, {'?' if r.dofs is None else r.dofs} DOFs",
                  f"  result:   {_result_text(r)}",
                  f"  made by:  {short_revision(prov['code_revision'])} on {prov['host']}, {prov['date'][:19]}, dolfinx "
                  f"{prov.get('version_dolfinx', '?')}, PETSc {prov.get('version_petsc', '?')}"]
    return lines

"""`make crosscheck-calculix`: the static indentation in CalculiX (ccx) beside dolfinx, on the same mesh.

For each gamma point (E2/E1, R/2h1) the deck of meshing.abaqus_deck (same Gmsh mesh, CAX6 = our P2, same
penalty law and load steps as fem.static.solve_indentation) runs in ccx, and F(delta) is compared with
dolfinx at every load step:

- small strain (the required part): ccx's *ELASTIC without NLGEOM against dolfinx's "small" kinematics,
  once with the rigid surface a sphere (dolfinx gap="sphere") and once the paraboloid z = r^2/2R
  (dolfinx gap="paraboloid", the calibration's default);
- finite strain (--finite): ccx NLGEOM with *HYPERELASTIC, NEO HOOKE (Abaqus's form) against dolfinx's
  "neo-hookean" with the sphere gap. The two neo-Hookean laws share mu and K at small strain only, so the
  difference is stated, not judged.
- a Hertz deck (rigid sphere on a thick homogeneous block: film and plate of the film's material) against
  Hertz's F = 4/3 E1' R^1/2 delta^3/2 (analytic.contact.hertz_force), to 1 %.

How ccx's numbers are read (its .dat file): the deck is in mm, N, MPa; ccx expands axisymmetric elements
into a 2 degree sector, so the total force is 180 x the printed one. The contact force is the total
nodal force on the rigid band (ccx prints no reaction at a rigid body's reference node); the plate
bottom's total reaction and the contact pair's own total force (CF) are checked against it.

The impact (--impact, `make crosscheck-calculix IMPACT=1`; --impact-only without the static part): the Fig. 12
case (E1 = 6 GPa, 2h1 = 0.1 mm, 2h2 = 0.6 mm, R = 0.9 mm) at V0 = 0.1, 0.86 and 8.6 m/s. fem.dynamic.solve_impact
(small strain, the sphere gap) runs first on the mesh and time step of meshing.sizing.contact_fields at
--impact-size-factor x h0 and t_t/--impact-steps; ccx then runs meshing.abaqus_deck.elastic_sphere_impact_deck of
the same case and settings (the same Gmsh mesh in CAX6, the same dt in fixed increments, the same HHT alpha) over
the dolfinx run's time span, with the sphere an elastic body (ccx 2.20 ignores a rigid body's contact in
*DYNAMIC). Both histories go through fem.impact_scalars.impact_scalars; d_m and t_t must agree within
IMPACT_DEPTH_RTOL and IMPACT_DURATION_RTOL, e within IMPACT_RESTITUTION_ATOL, F_m is stated. The wall time of each
code for each run (static and impact) is tabulated side by side; the impact histories of both codes go to
impact_histories.h5.

The validation set's corners (--validation, `make crosscheck-calculix VALIDATION=1`; alone:
`--impact-only --impact-velocities '' --validation`): the same impact comparison at the design points of the frozen
validation set at the extremes of E2/E1, R/2h1 and lambda (`validation_corners`), with the set's FEM settings at
--validation-level and the sphere gap; the spread of the two codes stands beside the unified model's error at the
point (analytic/data/validation_errors.json).

Verdicts are computed from the numbers (the tolerance is stated beside each).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coatimpact.runs.job import job_main
from coatimpact.runs.text import jsonable

#: tolerances of the verdicts
SMALL_STRAIN_RTOL = 0.02      # ccx vs dolfinx, small strain, at every load step
HERTZ_RTOL = 0.01             # ccx vs Hertz at the Hertz deck's final depth
IMPACT_DEPTH_RTOL = 0.01      # impact: ccx vs dolfinx, d_m (relative)
IMPACT_DURATION_RTOL = 0.01   # impact: t_t (relative)
IMPACT_RESTITUTION_ATOL = 0.005  # impact: e (absolute)
#: the impact runs' absolute Newton tolerance / F_c(0.4 2h1) (fem.dynamic.DynamicSettings.newton_atol_factor): at
#: dt = t_t/50, V0 = 0.86 m/s the default 1e-12 lies below the condensed contact Newton's round-off floor (~1e-8 N:
#: the step did not converge); 1e-9 x 284 N bounds the residual to ~3e-7 N, ~1e-7 of F_m, far below the 1 % targets
IMPACT_NEWTON_ATOL_FACTOR = 1e-9
#: the impact cross-check's speeds [m/s] (the Fig. 12 case): below, near and above V_cr (Eq. 61)
IMPACT_VELOCITIES = (0.1, 0.86, 8.6)
#: the gamma points: Fig. 2's four (R/2h1, E2/E1) pairs (calibration.cases.FIG2_PAIRS) and App. A2's (9, 18)
EXTRA_PAIRS = ((9, 18),)

CCX_THREADS_ENV = ("OMP_NUM_THREADS", "CCX_NPROC_EQUATION_SOLVER", "CCX_NPROC_STIFFNESS", "CCX_NPROC_RESULTS")


class CcxError(RuntimeError):
    """ccx failed (non-zero exit or an *ERROR line); the message carries the error lines."""


def ccx_command() -> str | None:
    """The ccx executable: $CCX, else `ccx` on the PATH (Debian: apt-get install calculix-ccx)."""
    return os.environ.get("CCX") or shutil.which("ccx")


def ccx_version(exe: str) -> str:
    out = subprocess.run([exe, "-v"], capture_output=True, text=True, timeout=60).stdout
    m = re.search(r"Version\s+(\S+)", out)
    return m.group(1) if m else out.strip()


# ---------------------------------------------------------------------------------------------------------------
# running ccx and reading its .dat


_HEADER = re.compile(r"^\s*(?P<what>[a-z ]+?)\s*\((?P<comp>[^)]*)\)\s*for set (?P<set>\S+) and time\s+(?P<t>\S+)")
_STATS = re.compile(r"^\s*statistics for slave set (?P<slave>\S+), master set (?P<master>\S+) and time\s+(?P<t>\S+)")
_NUMBER = re.compile(r"^\s*[-+]?\d")


def parse_dat(text: str) -> dict:
    """ccx's .dat as {(quantity, set): {time: array of the rows}}; quantity is e.g. 'displacements', 'forces',
    'total force', 'velocities'; the contact statistics as ('contact force', 'SLAVE/MASTER') with the total
    surface force (fx, fy, fz). Node rows keep the node number as the first column."""
    out: dict = {}
    key, t, rows = None, None, []

    def flush():
        if key is not None and rows:
            out.setdefault(key, {})[t] = np.array(rows)

    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        m, s = _HEADER.match(line), _STATS.match(line)
        if m or s:
            flush()
            rows = []
            if m:
                key, t = (m["what"].strip(), m["set"]), float(m["t"])
            else:
                key, t = ("contact force", f"{s['slave']}/{s['master']}"), float(s["t"])
                # the first numeric line after "total surface force ..." holds fx fy fz mx my mz
                j = i + 1
                while j < len(lines) and not _NUMBER.match(lines[j]):
                    j += 1
                if j < len(lines):
                    rows = [[float(v) for v in lines[j].split()[:3]]]
                flush()
                key, rows, i = None, [], j + 1
                continue
        elif key is not None and _NUMBER.match(line):
            rows.append([float(v) for v in line.split()])
        i += 1
    flush()
    return out


def series(dat: dict, quantity: str, name: str, column: int) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) of one column of a quantity/set in the parsed .dat (the sum over the set's rows)."""
    block = dat.get((quantity, name), {})
    times = np.array(sorted(block))
    return times, np.array([block[t][:, column].sum() for t in times])


@dataclass
class CcxRun:
    name: str
    workdir: Path
    seconds: float
    dat: dict
    increments: int
    iterations: int


def run_ccx(deck, workdir, name: str, exe: str | None = None, timeout: float | None = None,
            reuse: bool = False) -> CcxRun:
    """Write `deck` to workdir/name.inp, run ccx there (one thread) and parse name.dat. With reuse=True a previous
    run of the identical deck (same text, recorded in name.run.json with its time and increments) is read instead."""
    workdir = Path(workdir)
    record = workdir / f"{name}.run.json"
    digest = hashlib.sha256(deck.text.encode()).hexdigest()
    if reuse and record.exists() and (workdir / f"{name}.dat").exists():
        rec = json.loads(record.read_text())
        if rec.get("sha256") == digest:
            return CcxRun(name, workdir, rec["seconds"], parse_dat((workdir / f"{name}.dat").read_text()),
                          rec["increments"], rec["iterations"])
    exe = exe or ccx_command()
    if exe is None:
        raise CcxError("ccx not found: install it (apt-get install -y calculix-ccx) or set $CCX")
    workdir.mkdir(parents=True, exist_ok=True)
    record.unlink(missing_ok=True)
    deck.write(workdir / f"{name}.inp")
    env = dict(os.environ, **{k: "1" for k in CCX_THREADS_ENV})
    t0 = time.perf_counter()
    with open(workdir / f"{name}.log", "w") as log:
        proc = subprocess.run([exe, "-i", name], cwd=workdir, stdout=log, stderr=subprocess.STDOUT, env=env,
                              timeout=timeout)
    seconds = time.perf_counter() - t0
    log_text = (workdir / f"{name}.log").read_text(errors="replace")
    errors = [ln.strip() for ln in log_text.splitlines() if "*ERROR" in ln]
    if proc.returncode != 0 or errors:
        raise CcxError(f"ccx {name}: exit {proc.returncode}; " + ("; ".join(errors[:5]) or log_text[-500:]))
    incs, its = 0, 0
    sta = workdir / f"{name}.sta"
    if sta.exists():
        for ln in sta.read_text().splitlines():
            f = ln.split()
            if len(f) >= 7 and f[0].isdigit():
                incs, its = incs + 1, its + int(f[3])
    (workdir / f"{name}.12d").unlink(missing_ok=True)      # ccx's expansion bookkeeping (large, not needed)
    record.write_text(json.dumps(dict(sha256=digest, seconds=seconds, increments=incs, iterations=its)))
    return CcxRun(name, workdir, seconds, parse_dat((workdir / f"{name}.dat").read_text()), incs, its)


def static_curve(run: CcxRun, deck) -> dict:
    """F(delta) of a static ccx run in SI: depth [m] from the reference node, the total force [N] on the rigid band,
    and the plate bottom's and the contact pair's total forces (checks)."""
    L, F = deck.model["scale"]["length"], deck.model["scale"]["force"]
    k = deck.model["sector_factor"] / F
    t, uy = series(run.dat, "displacements", "REFNODE", 2)
    _, f_sphere = series(run.dat, "total force", "SPHERE_NODES", 1)
    _, f_bottom = series(run.dat, "total force", "BOTTOM", 1)
    _, f_cf = series(run.dat, "contact force", "TOP_SURFACE/SPHERE_SURFACE", 1)
    return dict(time=t, depth=-uy / L, force=-k * f_sphere, force_bottom=k * f_bottom,
                force_cf=-k * f_cf if len(f_cf) == len(t) else np.full(len(t), np.nan))


# ---------------------------------------------------------------------------------------------------------------
# the comparisons


def dolfinx_curve(case, settings) -> dict:
    from coatimpact.runs.solve import run_indentation
    t0 = time.perf_counter()
    r = run_indentation(case, settings)
    return dict(depth=r.depth, force=r.force_contact, force_reaction=r.force_reaction, seconds=time.perf_counter() - t0,
                cells=r.mesh_info["cells"], dofs=r.dofs, solver=r.mesh_info["solver"])


def compare(case, settings, opts, workdir, name, reuse: bool = False) -> dict:
    """One point: the ccx deck of (case, settings, opts) and dolfinx's solve_indentation(case, settings)."""
    from coatimpact.meshing.abaqus_deck import static_deck
    deck = static_deck(case, settings, opts)
    run = run_ccx(deck, workdir, name, reuse=reuse)
    c = static_curve(run, deck)
    d = dolfinx_curve(case, settings)
    # the deck's load steps; dolfinx may have inserted bisection steps between them
    k = [int(np.argmin(np.abs(d["depth"] - x))) for x in c["depth"]]
    if not np.allclose(d["depth"][k], c["depth"], rtol=1e-6, atol=0):
        raise RuntimeError(f"{name}: the load steps differ (ccx {c['depth']}, dolfinx {d['depth']})")
    f_dolfinx = d["force"][k]
    diff = c["force"] / f_dolfinx - 1
    return dict(name=name, case=case, settings=settings, options=opts, deck_counts=deck.counts, deck_model=deck.model,
                depth=c["depth"], force_ccx=c["force"], force_dolfinx=f_dolfinx, difference=diff,
                same_mesh=bool(deck.counts["elements"].get("CAX6", deck.counts["elements"].get("CAX3")) == d["cells"]),
                ccx_self_check=float(np.nanmax(np.abs(np.r_[c["force_bottom"], c["force_cf"]] /
                                                      np.r_[c["force"], c["force"]] - 1))),
                ccx_seconds=run.seconds, ccx_increments=run.increments, ccx_iterations=run.iterations,
                dolfinx_seconds=d["seconds"], dolfinx_cells=d["cells"], dolfinx_dofs=d["dofs"],
                dolfinx_solver=d["solver"])


def hertz_case(radius_ratio: float = 20.0, depth_ratio: float = 0.01, block_factor: float = 250.0):
    """A rigid sphere on a thick homogeneous block: film and plate both E1 = 4 GPa, nu = 0.21; R = radius_ratio 2h1,
    block thickness block_factor * a_max (a_max = sqrt(2 R delta_max)), outer radius 3x that. Returns
    (case, StaticSettings). block_factor = 250 makes the block thick against the contact (a/H <= 1/250, H the
    block thickness), so that Hertz, the half-space's law, is the reference; what the finite block and the mesh
    still add to Hertz is measured, not assumed: dolfinx solves the same block (the report's 'dolfinx / Hertz - 1'
    column), beside ccx."""
    from coatimpact.calibration.cases import FILM_MODULUS, FILM_THICKNESS, static_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.meshing.sizing import hertz_check_contact_size, window_radius
    base = static_case(1.0, radius_ratio)
    a_max = window_radius(base, depth_ratio)
    case = base.with_(plate_thickness=block_factor * a_max - FILM_THICKNESS, plate_youngs_modulus=FILM_MODULUS)
    # the forces are ~0.25 N: an absolute residual tolerance of 1e-7 F_c(delta_max) (the default 1e-9 lies
    # below the finite-strain-capable solvers' round-off floor here) still bounds F to 1e-6
    s = StaticSettings(max_depth_ratio=depth_ratio, load_steps=4,
                       contact_size=hertz_check_contact_size(base, depth_ratio), outer_radius=3 * block_factor * a_max,
                       gap="sphere", residual_atol_factor=1e-7)
    return case, s


def hertz_check(workdir, name="hertz", reuse: bool = False) -> dict:
    from coatimpact.analytic.contact import hertz_force
    from coatimpact.meshing.abaqus_deck import DeckOptions, static_deck
    case, s = hertz_case()
    deck = static_deck(case, s, DeckOptions(rigid_shape="sphere", field_output=False))
    run = run_ccx(deck, workdir, name, reuse=reuse)
    c = static_curve(run, deck)
    d = dolfinx_curve(case, s)
    fh = hertz_force(case, c["depth"])
    return dict(case=case, settings=s, depth=c["depth"], force_ccx=c["force"], force_dolfinx=d["force"], hertz=fh,
                diff_ccx=c["force"] / fh - 1, diff_dolfinx=d["force"] / fh - 1, ccx_seconds=run.seconds,
                dolfinx_seconds=d["seconds"], deck_counts=deck.counts,
                a_over_R=math.sqrt(2 * case.sphere_radius * c["depth"][-1]) / case.sphere_radius,
                passed=bool(abs(c["force"][-1] / fh[-1] - 1) <= HERTZ_RTOL))


# ---------------------------------------------------------------------------------------------------------------
# the impact: an elastic sphere in ccx beside solve_impact's rigid sphere, on the same mesh and time step


def node_series(dat: dict, quantity: str, name: str, node: int, column: int) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) of one node's column in the parsed .dat (the rows keep the node number in column 0)."""
    block = dat.get((quantity, name), {})
    times = np.array(sorted(block))
    values = []
    for t in times:
        rows = block[t][block[t][:, 0] == node]
        if len(rows) != 1:
            raise CcxError(f"node {node} is not printed once in {quantity} of {name} at t = {t:g}")
        values.append(rows[0, column])
    return times, np.array(values)


def _contact_force_at(dat: dict, times: np.ndarray) -> np.ndarray:
    """The contact pair's total force (y, the printed CF) at `times`; 0 where ccx printed no statistics (no contact)."""
    block = dat.get(("contact force", "TOP_SURFACE/SPHERE_SURFACE"), {})
    return np.array([block[t][0, 1] if t in block else 0.0 for t in times])


def impact_history(run: CcxRun, deck) -> dict:
    """The ccx impact histories in SI and fem.dynamic's keys and signs (s and v_s positive downwards, the plate's
    axis probes u_z), t = 0 (s = 0, v_s = V0, no force) prepended: the sphere's centre node for s and v_s, the
    axis probes by the deck's Lagrange weights (meshing.abaqus_deck.axis_probe), the force = 180 x the printed CF.
    ccx prints no energies or contact radius here: those keys are NaN (impact_scalars' energy_drift and
    max_contact_radius are then NaN and not reported)."""
    m = deck.model
    L, V = m["scale"]["length"], m["scale"]["length"] / m["scale"]["time"]
    centre = m["sphere_centre"]
    t, uy = node_series(run.dat, "displacements", "SPHERE_CENTRE", centre, 2)
    _, vy = node_series(run.dat, "velocities", "SPHERE_CENTRE", centre, 2)
    h = dict(t=np.r_[0.0, t], sphere_displacement=np.r_[0.0, -uy / L], sphere_velocity=np.r_[m["velocity"], -vy / V])
    for key, name in (("top_displacement_axis", "top"), ("interface_displacement_axis", "interface"),
                      ("midplane_displacement_axis", "midplane")):
        nodes, weights = m["probes"][name]
        u = sum(w * node_series(run.dat, "displacements", "AXIS_PROBE", n, 2)[1] for n, w in zip(nodes, weights))
        h[key] = np.r_[0.0, u / L]
    h["contact_force"] = np.r_[0.0, -m["sector_factor"] / m["scale"]["force"] * _contact_force_at(run.dat, t)]
    h["energy_sphere"] = 0.5 * m["sphere_mass"] * h["sphere_velocity"] ** 2
    nan = np.full(len(h["t"]), np.nan)
    h.update(energy_kinetic_solid=nan, energy_strain=nan, energy_penalty=nan, contact_radius=nan)
    return h


def impact_case(v0: float):
    """The Fig. 12 case (E1 = 6 GPa, E2 = 72 GPa, 2h1 = 0.1 mm, 2h2 = 0.6 mm, R = 0.9 mm) at V0 [m/s]."""
    from coatimpact.verification.studies.fig12 import fig12_case
    return fig12_case(v0)


def impact_settings(case, level):
    """solve_impact's settings of the cross-check: small strain, the sphere gap (the ccx sphere is a sphere), mesh,
    fine zone and time step by meshing.sizing.contact_fields at `level` (a meshing.sizing.Level), the Newton
    residual's absolute part IMPACT_NEWTON_ATOL_FACTOR x F_c(0.4 2h1)."""
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.meshing.sizing import contact_fields
    return DynamicSettings(gap="sphere", newton_atol_factor=IMPACT_NEWTON_ATOL_FACTOR, **contact_fields(case, level))


def sphere_compliance_effect(case, sphere_deck) -> float:
    """The elastic sphere's own effect on d_m, estimated by Hertz's impact of two elastic bodies (Johnson, Contact
    Mechanics, 1985, Sec. 11.4: d_m = (15 m V0^2 / (16 E* R^1/2))^(2/5), 1/E* = 1/E1' + 1/Es'): d_m(elastic
    sphere) / d_m(rigid sphere) - 1 = (1 + E1'/Es')^(2/5) - 1, E' = E/(1 - nu^2)."""
    e_film = case.film_effective_modulus
    e_sphere = sphere_deck.modulus_factor * case.plate_youngs_modulus / (1 - sphere_deck.poisson_ratio ** 2)
    return (1 + e_film / e_sphere) ** 0.4 - 1


#: the impact scalars compared: (key of ImpactScalars, label, unit factor, unit, target, "rel" or "abs")
IMPACT_SCALARS = (("max_depth_plate", "d_m", 1e6, "um", IMPACT_DEPTH_RTOL, "rel"),
                  ("contact_duration", "t_t", 1e6, "us", IMPACT_DURATION_RTOL, "rel"),
                  ("restitution", "e", 1.0, "", IMPACT_RESTITUTION_ATOL, "abs"),
                  ("max_force", "F_m", 1.0, "N", None, "rel"))


def impact_differences(ccx: dict, ours: dict) -> dict:
    """{label: (difference, target or None, within or None)} of IMPACT_SCALARS: relative (ccx/ours - 1) or absolute
    (ccx - ours) as each row says; F_m has no target (stated)."""
    out = {}
    for key, label, _, _, target, kind in IMPACT_SCALARS:
        d = ccx[key] / ours[key] - 1 if kind == "rel" else ccx[key] - ours[key]
        out[label] = (float(d), target, None if target is None else bool(abs(d) <= target))
    return out


def dolfinx_impact(case, settings):
    """solve_impact(case, settings) on one thread and its wall time [s] (mesh included)."""
    from coatimpact.runs.solve import run_impact
    t0 = time.perf_counter()
    run = run_impact(case, settings)
    return run, time.perf_counter() - t0


def compare_impact(v0: float, level, workdir, sphere_deck=None, reuse: bool = False) -> dict:
    """One impact of the Fig. 12 case at V0 (`impact_case`, `impact_settings` at `level`): `compare_impact_case`."""
    case = impact_case(v0)
    return dict(compare_impact_case(case, impact_settings(case, level), f"impact_V{v0:g}", workdir, sphere_deck,
                                    reuse), v0=v0, level=tuple(level))


def compare_impact_case(case, settings, name: str, workdir, sphere_deck=None, reuse: bool = False) -> dict:
    """One impact: solve_impact first (its end time is the ccx step's length, so both codes run the same time span
    in the same increments), then the elastic-sphere ccx deck of the same case and settings; the scalars of both by
    fem.impact_scalars.impact_scalars."""
    from dataclasses import replace
    from coatimpact.fem.impact_scalars import impact_scalars
    from coatimpact.meshing.abaqus_deck import ElasticSphereDeck, elastic_sphere_impact_deck
    ours, seconds = dolfinx_impact(case, settings)
    sd = replace(sphere_deck or ElasticSphereDeck(), total_time=float(ours.history["t"][-1]))
    deck = elastic_sphere_impact_deck(case, settings, sd)
    run = run_ccx(deck, workdir, name, reuse=reuse)
    h = impact_history(run, deck)
    ccx = impact_scalars(h, case).as_dict()
    mine = ours.scalars
    return dict(name=name, case=case, settings=settings, sphere_deck=sd,
                ccx=ccx, dolfinx=mine, differences=impact_differences(ccx, mine),
                same_mesh=bool(deck.counts["elements"].get("CAX6") == ours.info["mesh"]["cells"]),
                same_time_step=bool(math.isclose(deck.model["time_step"], ours.info["dt"], rel_tol=1e-12)),
                dt=ours.info["dt"], increments_dolfinx=len(ours.history["t"]) - 1, ccx_seconds=run.seconds,
                ccx_increments=run.increments, ccx_iterations=run.iterations, dolfinx_seconds=seconds,
                deck_counts=deck.counts, deck_model={k: v for k, v in deck.model.items() if k != "probes"},
                compliance=sphere_compliance_effect(case, sd), regime=ours.info["theory"]["regime"],
                history_ccx=h, history_dolfinx={k: ours.history[k] for k in h if k in ours.history})


# ---------------------------------------------------------------------------------------------------------------
# the report


def _settings_line(s) -> str:
    h = s.contact_size or "None (2h1/10)"
    return (f"{s.kinematics} kinematics, {s.gap} gap, P{s.degree}, contact element {h} m, "
            f"penalty {s.penalty_factor:g} E1'/h, {s.load_steps} load steps to delta = {s.max_depth_ratio} 2h1, "
            f"outer radius {s.outer_radius} m")


def _table(rows, runs_label) -> list[str]:
    out = [f"| point (R/2h1, E2/E1) | {runs_label} | delta/2h1 | F ccx [N] | F dolfinx [N] | difference |",
           "|---|---|---|---|---|---|"]
    for r in rows:
        t1 = r["case"].film_thickness
        for k in range(len(r["depth"])):
            out.append(f"| ({r['case'].radius_ratio:g}, {r['case'].modulus_ratio:g}) | {r['label']} | "
                       f"{r['depth'][k] / t1:.3f} | {r['force_ccx'][k]:.5g} | {r['force_dolfinx'][k]:.5g} | "
                       f"{100 * r['difference'][k]:+.2f} % |")
    return out


def _intro_lines(meta: dict, static: list = ()) -> list[str]:
    """The report's heading: the two codes and the one discrete model they solve (the static one's, with the
    penalty of the `static` comparisons' settings, when there are any)."""
    head = ["# CalculiX beside dolfinx: static indentation and impact", "",
            f"ccx {meta['ccx_version']} ({meta['ccx']}), one thread; dolfinx (fem.static.solve_indentation, "
            "fem.dynamic.solve_impact), one thread. Written by "
            "`make crosscheck-calculix` (verification/crosscheck_calculix.py; the impact part with IMPACT=1); decks "
            "in `decks/`.", ""]
    if not static:
        return head
    penalty = " or ".join(sorted({f"{r['settings'].penalty_factor:g}" for r in static}))
    return head + [
            "Static indentation: both codes solve the same discrete model: the same Gmsh mesh (CAX6 = our P2 triangles; node and element "
            f"counts checked below), the same penalty law (pressure = k overclosure, k = {penalty} E1'/h: ccx *SURFACE "
            "BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR), the same load steps (ccx: *STATIC, DIRECT, fixed increments), "
            "bottom fixed, axis u_r = 0. ccx: surface-to-surface contact, slave the film top, master a rigid band "
            "(*RIGID BODY) whose lower edge is the sphere (or the paraboloid z = r^2/2R); deck units mm, N, MPa; the "
            f"total force is {_sector_factor():g} x ccx's printed (sector) force on the rigid band. F dolfinx is the "
            "contact integral.", ""]


def _sector_factor() -> float:
    """The ring's value over the ccx sector's (meshing.abaqus_deck.CCX_SECTOR_FACTOR)."""
    from coatimpact.meshing.abaqus_deck import CCX_SECTOR_FACTOR
    return CCX_SECTOR_FACTOR


def _small_strain_lines(small: list) -> list[str]:
    """The small-strain comparisons: F at every load step, the verdict per point against SMALL_STRAIN_RTOL, and
    where the two contact models differ, with a/R per point."""
    L = []
    worst = max(float(np.max(np.abs(r["difference"]))) for r in small)
    L += ["## Small strain", "",
          f"ccx *ELASTIC without NLGEOM; dolfinx \"small\" kinematics. Tolerance {100 * SMALL_STRAIN_RTOL:g} % at "
          "every load step.", ""]
    L += _table(small, "rigid surface / dolfinx gap")
    L += ["", "| point | surface | largest \\|difference\\| | verdict | ccx time [s] | ccx increments / iterations | "
              "dolfinx time [s] | triangles (ccx = dolfinx) | ccx self-check |", "|---|---|---|---|---|---|---|---|---|"]
    for r in small:
        m = float(np.max(np.abs(r["difference"])))
        L.append(f"| ({r['case'].radius_ratio:g}, {r['case'].modulus_ratio:g}) | {r['label']} | {100 * m:.2f} % | "
                 f"{'within' if m <= SMALL_STRAIN_RTOL else 'OUTSIDE'} {100 * SMALL_STRAIN_RTOL:g} % | "
                 f"{r['ccx_seconds']:.0f} | {r['ccx_increments']} / {r['ccx_iterations']} | "
                 f"{r['dolfinx_seconds']:.1f} | {r['dolfinx_cells']} ({'same' if r['same_mesh'] else 'DIFFERENT'}) | "
                 f"{100 * r['ccx_self_check']:.1e} % |")
    n_in = sum(float(np.max(np.abs(r["difference"]))) <= SMALL_STRAIN_RTOL for r in small)
    L += ["", f"{n_in} of {len(small)} comparisons within {100 * SMALL_STRAIN_RTOL:g} %; the largest difference "
              f"is {100 * worst:.2f} %. The same mesh in both codes: "
              f"{'yes, at every point' if all(r['same_mesh'] for r in small) else 'NO (see the table)'}.", "",
          "ccx self-check: the largest relative difference between the force on the rigid band, the plate "
          "bottom's total reaction and the contact pair's total force (CF), over the steps.", "",
          "Where the two models differ: ccx's contact search works on the deformed surface (x + u) and presses "
          "along the rigid surface's normal, also without NLGEOM; dolfinx's small-strain contact takes the "
          "reference radius and a vertical force (fem.contact.penetration). That difference grows with a/R "
          "(a the contact radius), given per point below; the finite-strain section compares the two codes "
          "with the same contact kinematics.", ""]
    L += ["| point | a/R at delta_max (sqrt(2 R delta)/R) |", "|---|---|"]
    seen = set()
    for r in small:
        c = r["case"]
        if (c.radius_ratio, c.modulus_ratio) in seen:
            continue
        seen.add((c.radius_ratio, c.modulus_ratio))
        L.append(f"| ({c.radius_ratio:g}, {c.modulus_ratio:g}) | "
                 f"{math.sqrt(2 * c.sphere_radius * r['depth'][-1]) / c.sphere_radius:.3f} |")
    return L


def _finite_strain_lines(finite: list, small: list) -> list[str]:
    """The finite-strain comparisons (stated, not judged), and the first load step of each beside its
    small-strain comparison with the sphere."""
    L = []
    L += ["", "## Finite strain (stated, not judged)", "",
          "ccx NLGEOM with *HYPERELASTIC, NEO HOOKE (Abaqus's form, C10 = mu/2, D1 = 2/K); dolfinx "
          "\"neo-hookean\" (mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2) with the sphere gap on the current "
          "radius. The laws agree at small strain only; at small depth the difference is the codes', at "
          "delta/2h1 = 0.4 mostly the laws'.", ""]
    L += _table(finite, "ccx / dolfinx law")
    pairs = [(f, next((r for r in small if r["case"] == f["case"] and r["options"].rigid_shape == "sphere"), None))
             for f in finite]
    pairs = [(f, r) for f, r in pairs if r is not None]
    if pairs:
        L += ["", "The contact kinematics at the first load step (small material strain): small strain against "
                  "finite strain, both codes with the sphere. At finite strain dolfinx also evaluates the gap at "
                  "the current radius r + u_r with the force along the sphere's normal, as ccx does at both.", "",
              "| point | delta/2h1 | small strain: ccx/dolfinx - 1 | finite strain: ccx/dolfinx - 1 |",
              "|---|---|---|---|"]
        for f, r in pairs:
            L.append(f"| ({f['case'].radius_ratio:g}, {f['case'].modulus_ratio:g}) | "
                     f"{f['depth'][0] / f['case'].film_thickness:.3f} | {100 * r['difference'][0]:+.2f} % | "
                     f"{100 * f['difference'][0]:+.2f} % |")
    return L


def _hertz_lines(hertz: dict) -> list[str]:
    """The Hertz deck: ccx and dolfinx against Hertz at every depth, the verdict at the last one (HERTZ_RTOL)."""
    L = []
    c = hertz["case"]
    L += ["", "## Hertz", "",
          f"Rigid sphere R = {c.sphere_radius * 1e3:g} mm on a homogeneous block (film and plate E = "
          f"{c.film_youngs_modulus / 1e9:g} GPa, nu = {c.film_poisson_ratio}), block thickness "
          f"{(c.plate_thickness + c.film_thickness) * 1e3:.3g} mm, outer radius "
          f"{hertz['settings'].outer_radius * 1e3:.3g} mm, "
          f"contact element {hertz['settings'].contact_size * 1e6:.3g} um, a/R = {hertz['a_over_R']:.3f} at the "
          f"last depth; {hertz['deck_counts']['elements'].get('CAX6', 0)} CAX6 elements. Hertz: "
          "F = 4/3 E1' R^1/2 delta^3/2 (the half-space); what the finite block and the mesh add to it is the "
          "'dolfinx / Hertz - 1' column (the same block, hertz_case).", "",
          "| delta [um] | F ccx [N] | F dolfinx [N] | F Hertz [N] | ccx / Hertz - 1 | dolfinx / Hertz - 1 |",
          "|---|---|---|---|---|---|"]
    for k in range(len(hertz["depth"])):
        h = {key: hertz[key][k] for key in ("depth", "force_ccx", "force_dolfinx", "hertz", "diff_ccx", "diff_dolfinx")}
        L.append(f"| {h['depth'] * 1e6:.3f} | {h['force_ccx']:.5g} | {h['force_dolfinx']:.5g} | {h['hertz']:.5g} | "
                 f"{100 * h['diff_ccx']:+.2f} % | {100 * h['diff_dolfinx']:+.2f} % |")
    L += ["", f"Verdict at the last depth: ccx {'matches' if hertz['passed'] else 'does NOT match'} Hertz within "
              f"{100 * HERTZ_RTOL:g} % ({100 * hertz['diff_ccx'][-1]:+.2f} %); ccx {hertz['ccx_seconds']:.0f} s."]
    return L


def _impact_value(r: dict, key: str, factor: float) -> str:
    return f"{r['ccx'][key] * factor:.5g} / {r['dolfinx'][key] * factor:.5g}"


def _impact_rows(impact: list) -> list[str]:
    """One row per speed: each scalar of IMPACT_SCALARS in both codes, its difference and verdict."""
    head = "| V0 [m/s] | regime |"
    for _, label, _, unit, target, kind in IMPACT_SCALARS:
        head += f" {label} ccx / dolfinx{f' [{unit}]' if unit else ''} | {label} {'ccx/dolfinx - 1' if kind == 'rel' else 'ccx - dolfinx'} |"
    L = [head, "|---|---|" + "---|---|" * len(IMPACT_SCALARS)]
    for r in impact:
        row = f"| {r['v0']:g} | {r['regime']} |"
        for key, label, factor, _, target, kind in IMPACT_SCALARS:
            d, _, ok = r["differences"][label]
            text = f"{100 * d:+.2f} %" if kind == "rel" else f"{d:+.4f}"
            verdict = "" if ok is None else (" within" if ok else " OUTSIDE")
            row += f" {_impact_value(r, key, factor)} | {text}{verdict} |"
        L.append(row)
    return L


def _impact_lines(impact: list, failures: list) -> list[str]:
    """The impact cross-check: the model of each code, the scalars with their verdicts, the counts and the sphere's
    compliance estimate."""
    targets = (f"d_m within {100 * IMPACT_DEPTH_RTOL:g} %, t_t within {100 * IMPACT_DURATION_RTOL:g} %, e within "
               f"{IMPACT_RESTITUTION_ATOL:g}")
    levels = sorted({(r["level"][0], r["level"][1]) for r in impact})
    level_text = "; ".join(f"contact element {m:g} h0 (meshing.sizing), dt = t_t/{n}" for m, n in levels)
    c = impact_case(impact[0]["v0"]) if impact else impact_case(1.0)
    penalty = " or ".join(sorted({f"{r['settings'].penalty_factor:g}" for r in impact})) or "n/a"
    L = ["", "## Impact", "",
         f"The Fig. 12 case (E1 = {c.film_youngs_modulus / 1e9:g} GPa, E2 = {c.plate_youngs_modulus / 1e9:g} GPa, "
         f"2h1 = {c.film_thickness * 1e3:g} mm, 2h2 = {c.plate_thickness * 1e3:g} mm, R = {c.sphere_radius * 1e3:g} mm, "
         "Table A1 otherwise), small strain, frictionless, plate bottom free, outer edge fixed. dolfinx: fem.dynamic.solve_impact, rigid "
         f"sphere with the exact sphere gap, nodal penalty k = {penalty} E1'/h. ccx (meshing.abaqus_deck."
         "elastic_sphere_impact_deck): the same Gmsh mesh (CAX6), the same dt in fixed increments (*DYNAMIC, DIRECT, "
         "the same HHT alpha) over the same time span (the dolfinx run's), the sphere an elastic body of CAX4 "
         "elements (ccx 2.20 ignores a rigid body's contact in *DYNAMIC), surface-to-surface penalty contact with the "
         "same k, slave the film top over the fine zone. d_m, t_t, e, F_m are read from both histories by the same "
         "function (fem.impact_scalars.impact_scalars): ccx's sphere displacement and velocity are its centre "
         "node's, the plate's axis deflection is interpolated from the axis nodes by the CAX6 edge's shape "
         f"functions, the force is {_sector_factor():g} x the printed contact force (CF).", "",
         f"Resolution (both codes): {level_text or 'none ran'} (the default preset is h0, t_t/400). "
         f"Targets: {targets}; F_m stated.", ""]
    L += _impact_rows(impact) if impact else ["(no impact run completed)"]
    n_in = sum(all(ok is not False for _, _, ok in r["differences"].values()) for r in impact)
    L += ["", f"{n_in} of {len(impact)} speeds within every target"
              + (f"; {len(failures)} impact run(s) failed (below)." if failures else "."), ""]
    L += ["| V0 [m/s] | h [um] | dt [ns] | increments (ccx = dolfinx) | triangles (ccx = dolfinx) | sphere CAX4 | "
          "sphere mass in the deck / m_s - 1 | sphere compliance: Hertz d_m change |", "|---|---|---|---|---|---|---|---|"]
    for r in impact:
        m = r["deck_model"]
        L.append(f"| {r['v0']:g} | {m['mesh_settings']['contact_size'] * 1e6:.3g} | {r['dt'] * 1e9:.4g} | "
                 f"{r['ccx_increments']} / {r['increments_dolfinx']} | {r['deck_counts']['elements']['CAX6']} "
                 f"({'same' if r['same_mesh'] else 'DIFFERENT'}) | {r['deck_counts']['elements']['CAX4']} | "
                 f"{m['sphere_mass_deck'] / m['sphere_mass'] - 1:+.1e} | {100 * r['compliance']:+.4f} % |")
    if impact:
        sd = impact[0]["sphere_deck"]
        L += ["", f"The ccx sphere: E = {sd.modulus_factor:g} E2, nu = {sd.poisson_ratio}, its density such that its "
                  "mass is m_s; its own compliance changes d_m by the last column (Hertz, two elastic bodies: "
                  "(1 + E1'/Es')^(2/5) - 1), far below the targets. A decoupled C3D8 brick (no contact, no support, "
                  f"kinetic energy {sd.brick_energy_factor:g} x the sphere's) fixes the energy scale of ccx's impact "
                  "increment rules; the sphere's initial velocity is applied through a nodal surface (ccx ignores it "
                  "on CAX nodes otherwise)."]
    return L


def _wall_time_lines(small: list, finite: list, hertz: dict | None, impact: list) -> list[str]:
    """The wall time of each code for the same run, side by side (one thread each)."""
    L = ["", "## Wall times (same run, same mesh, one thread each)", "",
         "| run | ccx [s] | dolfinx [s] | ccx / dolfinx |", "|---|---|---|---|"]
    runs = [(r["name"], r["ccx_seconds"], r["dolfinx_seconds"]) for r in small + finite + impact]
    if hertz:
        runs.append(("hertz", hertz["ccx_seconds"], hertz["dolfinx_seconds"]))
    for name, c, d in runs:
        L.append(f"| {name} | {c:.1f} | {d:.1f} | {c / d:.2g} |")
    return L


def _closing_lines(small: list, finite: list, hertz: dict | None, meta: dict) -> list[str]:
    """The settings of every comparison and the run times."""
    L = []
    L += ["", "## Settings", ""]
    shown = ("nlgeom", "material", "rigid_shape", "contact", "contact_type", "friction")
    for r in small + finite:
        opts = {k: v for k, v in r["options"].as_dict().items() if k in shown}
        L.append(f"- {r['name']}: dolfinx {_settings_line(r['settings'])}, step solver {r['dolfinx_solver']}; "
                 f"ccx deck options {opts}, deck {r['deck_counts']['nodes']} nodes, elements "
                 f"{r['deck_counts']['elements']}, penalty {r['deck_model']['penalty']:.4e} Pa/m")
    for r in meta.get("impact_runs", []):
        L.append(f"- {r['name']}: dolfinx {r['settings']}; ccx sphere deck {r['sphere_deck'].as_dict()}, deck "
                 f"{r['deck_counts']['nodes']} nodes, elements {r['deck_counts']['elements']}, penalty "
                 f"{r['deck_model']['penalty']:.4e} Pa/m, level (element factor, steps per t_t) {r['level']}")
    ccx_total = sum(r["ccx_seconds"] for r in small + finite + meta.get("impact_runs", []))
    ccx_total += hertz["ccx_seconds"] if hertz else 0.0
    prov = meta.get("provenance", {})
    if prov:
        L += ["", f"Code revision {prov.get('code_revision')}, {prov.get('date')}, host {prov.get('host')}; "
                  f"dolfinx {prov.get('version_dolfinx')}, gmsh {prov.get('version_gmsh')}; ccx {meta['ccx_version']}."]
    L += ["", f"ccx time in all {ccx_total:.0f} s; this run took {meta['seconds']:.0f} s"
              + (" (ccx results read back from the previous run of the identical decks, --reuse; the ccx times are "
                 "that run's)." if meta.get("reuse") else ".")]
    return L


def write_report(out: Path, small: list, finite: list, hertz: dict | None, meta: dict, impact: list = (),
                 corners: list = ()) -> Path:
    """Write report.md of the comparisons (`compare`, `hertz_check`, `compare_impact`, the validation corners);
    returns its path."""
    impact = list(impact)
    meta = dict(meta, impact_runs=impact)
    L = _intro_lines(meta, [*small, *finite, *([hertz] if hertz else [])])
    if small:
        L += _small_strain_lines(small)
    if finite:
        L += _finite_strain_lines(finite, small)
    if hertz:
        L += _hertz_lines(hertz)
    if meta.get("impact_requested"):
        L += _impact_lines(impact, [f for f in meta["failures"] if f.startswith("impact V0")])
    if meta.get("validation_requested"):
        L += _validation_lines(list(corners), [f for f in meta["failures"] if f.startswith("impact at")])
    L += _wall_time_lines(small, finite, hertz, impact)
    L += _closing_lines(small, finite, hertz, meta)
    path = out / "report.md"
    path.write_text("\n".join(L) + "\n")
    return path


def add_arguments(p) -> None:
    """The options of `coatimpact crosscheck-calculix` (--quick: contact element 2h1/5, the sphere runs only)."""
    p.add_argument("--out", default="results/crosscheck_calculix")
    p.add_argument("--contact-size-factor", type=float, default=10.0,
                   help="contact element h = 2h1 / factor (both codes; default 10, the paper's 0.01 mm)")
    p.add_argument("--points", default=None,
                   help="R/2h1:E2/E1 pairs, comma separated, run with the sphere (default: Fig. 2's four and 9:18)")
    p.add_argument("--paraboloid-points", default="2:6,9:18",
                   help="pairs also run with the paraboloid surface / dolfinx's default paraboloid gap ('' for none)")
    p.add_argument("--finite-points", default="2:6,9:18",
                   help="pairs also run at finite strain: ccx NLGEOM + NEO HOOKE, dolfinx neo-hookean ('' for none)")
    p.add_argument("--no-hertz", action="store_true")
    p.add_argument("--reuse", action="store_true",
                   help="read the ccx results of identical decks from a previous run (dolfinx always runs)")
    p.add_argument("--quick", action="store_true",
                   help="coarse: contact element 2h1/5, the sphere runs only (no paraboloid, no finite strain)")
    p.add_argument("--impact", action="store_true",
                   help="also the impact (the Fig. 12 case at --impact-velocities; minutes per ccx run)")
    p.add_argument("--impact-only", action="store_true", help="the impact part alone (no static point, no Hertz)")
    p.add_argument("--impact-velocities", default=",".join(f"{v:g}" for v in IMPACT_VELOCITIES),
                   help="V0 [m/s] of the impact runs, comma separated")
    p.add_argument("--impact-size-factor", type=float, default=1.0,
                   help="the impact's contact element / h0 of meshing.sizing (1: the default mesh)")
    p.add_argument("--validation", action="store_true",
                   help="also the impact at the validation set's corner points (VALIDATION_CORNERS: the design points "
                        "at the extremes of E2/E1, R/2h1 and lambda), with the set's FEM settings and the sphere gap; "
                        "the spread beside the unified model's error there")
    p.add_argument("--validation-level", default="2,100",
                   help="the set's level (contact element factor, steps per t_t) of those runs (default 2,100: the "
                        "quick preset's middle one)")
    p.add_argument("--impact-steps", type=int, default=100,
                   help="time steps per predicted contact duration, both codes (meshing.sizing's default preset: "
                        "400; 100 keeps a ccx run to minutes)")


def _pair_list(text: str) -> list[tuple[float, ...]]:
    """The pairs of "R/2h1:E2/E1,R/2h1:E2/E1,..." as [(R/2h1, E2/E1), ...]."""
    return [tuple(float(v) for v in item.split(":")) for item in text.split(",") if item.strip()]


def _runs(args) -> list[tuple[tuple[float, ...], str]]:
    """The comparisons to run: ((R/2h1, E2/E1), "sphere" | "paraboloid" | "finite"), in that order."""
    from coatimpact.calibration.cases import FIG2_PAIRS
    pairs = _pair_list(args.points) if args.points else [tuple(map(float, p)) for p in tuple(FIG2_PAIRS) + EXTRA_PAIRS]
    runs = [(pr, "sphere") for pr in pairs] + [(pr, "paraboloid") for pr in _pair_list(args.paraboloid_points)]
    runs += [(pr, "finite") for pr in _pair_list(args.finite_points)]
    return runs


def _point(rr: float, mr: float, what: str, contact_size_factor: float):
    """(case, StaticSettings, DeckOptions, name) of one comparison (`_runs`)."""
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.meshing.abaqus_deck import DeckOptions
    case = static_case(mr, rr)
    h = case.film_thickness / contact_size_factor
    name = f"static_R{rr:g}_E{mr:g}_{what}"
    if what == "finite":
        s = StaticSettings(kinematics="neo-hookean", gap="sphere", contact_size=h)
        opts = DeckOptions(rigid_shape="sphere", nlgeom=True, material="neo-hooke", field_output=False)
    else:
        s, opts = StaticSettings(gap=what, contact_size=h), DeckOptions(rigid_shape=what, field_output=False)
    return case, s, opts, name


def _compare_points(runs: list, args, decks: Path) -> tuple[list, list, list]:
    """`compare` at each of `runs`: the small-strain results, the finite-strain ones and the failures (a failed
    point is reported, the others still run)."""
    small, finite, failures = [], [], []
    for (rr, mr), what in runs:
        case, s, opts, name = _point(rr, mr, what, args.contact_size_factor)
        try:
            r = compare(case, s, opts, decks, name, reuse=args.reuse)
        except Exception as exc:  # a failed point is reported, the others still run
            failures.append(f"{name}: {exc}")
            print(f"FAILED {name}: {exc}", file=sys.stderr, flush=True)
            continue
        if what == "finite":
            r["label"] = "NLGEOM NEO HOOKE / neo-hookean, sphere"
            finite.append(r)
        else:
            r["label"] = f"{what} / {what}"
            small.append(r)
        print(f"{name}: ccx/dolfinx - 1 = {np.array2string(100 * r['difference'], precision=2)} % "
              f"(ccx {r['ccx_seconds']:.0f} s, dolfinx {r['dolfinx_seconds']:.0f} s)", flush=True)
    return small, finite, failures


def _hertz_point(args, decks: Path, failures: list):
    """`hertz_check` unless --no-hertz (None then, or when it fails: the failure is added to `failures`)."""
    hertz = None
    if not args.no_hertz:
        try:
            hertz = hertz_check(decks, reuse=args.reuse)
            print(f"hertz: ccx/Hertz - 1 = {100 * hertz['diff_ccx'][-1]:+.2f} %, dolfinx/Hertz - 1 = "
                  f"{100 * hertz['diff_dolfinx'][-1]:+.2f} %", flush=True)
        except Exception as exc:
            failures.append(f"hertz: {exc}")
            print(f"FAILED hertz: {exc}", file=sys.stderr)
    return hertz


def main(argv=None) -> int:
    """The cross-check on a parser of its own (tests); the command line is `coatimpact crosscheck-calculix`."""
    return job_main(sys.modules[__name__], argv)


def _impact_points(args, decks: Path, failures: list) -> list:
    """`compare_impact` at each of --impact-velocities (none without --impact/--impact-only); a failed speed is
    added to `failures`, the others still run."""
    from coatimpact.meshing.sizing import Level
    if not (args.impact or args.impact_only):
        return []
    level = Level(args.impact_size_factor, args.impact_steps)
    out = []
    for v0 in (float(v) for v in args.impact_velocities.split(",") if v.strip()):
        try:
            r = compare_impact(v0, level, decks, reuse=args.reuse)
        except Exception as exc:  # a failed speed is reported, the others still run
            failures.append(f"impact V0 = {v0:g} m/s: {exc}")
            print(f"FAILED impact V0 = {v0:g}: {exc}", file=sys.stderr, flush=True)
            continue
        out.append(r)
        diffs = ", ".join(f"{k} {d:+.4f}" for k, (d, _, _) in r["differences"].items())
        print(f"impact V0 = {v0:g}: {diffs} (ccx {r['ccx_seconds']:.0f} s, dolfinx {r['dolfinx_seconds']:.0f} s)",
              flush=True)
    return out


#: The validation set's descriptors whose extremes (the design points at the smallest and largest value) are the
#: corner points the impact cross-check runs (`validation_corners`).
CORNER_DESCRIPTORS = ("modulus_ratio", "radius_ratio", "dissipation_factor")


def validation_corners(frozen: dict) -> list[dict]:
    """The design points of the frozen set at the smallest and largest value of each of CORNER_DESCRIPTORS, each
    once, in that order."""
    design = [p for p in frozen["points"] if p["part"] == "design"]
    out = []
    for key in CORNER_DESCRIPTORS:
        for p in (min(design, key=lambda q: q["descriptors"][key]), max(design, key=lambda q: q["descriptors"][key])):
            if p not in out:
                out.append(p)
    return out


def _validation_points(args, decks: Path, failures: list) -> list:
    """`compare_impact_case` at each validation corner (none without --validation): the set's frozen FEM settings
    (verification.studies.validation.settings_for) at --validation-level with the exact sphere gap (ccx's sphere is a
    sphere) and the cross-check's Newton tolerance; a failed point is added to `failures`."""
    from dataclasses import replace
    from coatimpact.analytic.case import CoatedPlateCase
    from coatimpact.analytic.validation_set import frozen_set
    from coatimpact.verification.studies.validation import settings_for
    if not args.validation:
        return []
    frozen = frozen_set()
    level = tuple(int(v) for v in args.validation_level.split(","))
    out = []
    for p in validation_corners(frozen):
        case = CoatedPlateCase(**p["case"])
        settings = replace(settings_for(case, level, frozen["fem"]), gap="sphere",
                           newton_atol_factor=IMPACT_NEWTON_ATOL_FACTOR)
        name = "validation_" + p["label"].replace(" ", "_")
        try:
            r = compare_impact_case(case, settings, name, decks, reuse=args.reuse)
        except Exception as exc:  # a failed point is reported, the others still run
            failures.append(f"impact at {p['label']}: {exc}")
            print(f"FAILED impact at {p['label']}: {exc}", file=sys.stderr, flush=True)
            continue
        out.append(dict(r, label=p["label"], descriptors=p["descriptors"], level=level))
        diffs = ", ".join(f"{k} {d:+.4f}" for k, (d, _, _) in r["differences"].items())
        print(f"impact at {p['label']}: {diffs} (ccx {r['ccx_seconds']:.0f} s, dolfinx {r['dolfinx_seconds']:.0f} s)",
              flush=True)
    return out


def _validation_lines(rows: list, failures: list) -> list[str]:
    """The impact at the validation corners: each scalar's ccx - dolfinx spread beside the unified model's error at
    the point (analytic/data/validation_errors.json: against the dynamic FEM with the paraboloid gap, the set's
    finest level)."""
    from coatimpact.analytic.recommend import load_table
    table = load_table() or {"points": []}
    unified = {p["label"]: (p["errors"].get("unified") or {}) for p in table["points"]}
    keys = {"d_m": "max_depth", "t_t": "contact_duration", "e": "restitution", "F_m": "max_force"}
    head = "| point | E2/E1 | R/2h1 | lambda | V0/V_cr |"
    for _, label, _, _, _, kind in IMPACT_SCALARS:
        head += f" {label}: ccx {'/dolfinx - 1' if kind == 'rel' else '- dolfinx'} | {label}: unified model's error |"
    L = ["", "## Impact at the validation set's corners", "",
         "The design points of the frozen validation set at the extremes of " + ", ".join(CORNER_DESCRIPTORS)
         + " (validation_corners), with the set's FEM settings (verification.studies.validation.settings_for) at "
         "the level " + (", ".join(sorted({str(tuple(r["level"])) for r in rows})) or "-") + " and the exact "
         "sphere gap in both codes; everything else as in the impact above. The FEM-to-FEM spread stands beside the "
         "unified model's error at the same point (" + (table.get("description") or "no validation table") + "), "
         "which is against dolfinx with the paraboloid gap at the set's finest level.", "",
         head, "|---|---|---|---|---|" + "---|---|" * len(IMPACT_SCALARS)]
    for r in rows:
        ds = r["descriptors"]
        row = (f"| {r['label']} | {ds['modulus_ratio']:.3g} | {ds['radius_ratio']:.3g} | {ds['dissipation_factor']:.3g} "
               f"| {ds['velocity_ratio']:.3g} |")
        for _, label, _, _, _, kind in IMPACT_SCALARS:
            d, _, ok = r["differences"][label]
            u = unified.get(r["label"], {}).get(keys[label])
            fmt = (lambda v: f"{100 * v:+.2f} %") if kind == "rel" else (lambda v: f"{v:+.4f}")
            row += f" {fmt(d)}{'' if ok is None else (' within' if ok else ' OUTSIDE')} | {'-' if u is None else fmt(u)} |"
        L.append(row)
    n_in = sum(all(ok is not False for _, _, ok in r["differences"].values()) for r in rows)
    L += ["", f"{n_in} of {len(rows)} corner points within every target of the impact cross-check"
          + (f"; {len(failures)} run(s) failed." if failures else "."), ""]
    return L


def write_histories(path: Path, impact: list) -> Path:
    """The impact histories of both codes (SI) to an HDF5 file: /<run name>/<code>/<key>."""
    import h5py
    with h5py.File(path, "w") as f:
        for r in impact:
            for code in ("ccx", "dolfinx"):
                g = f.create_group(f"{r['name']}/{code}")
                for key, values in r[f"history_{code}"].items():
                    g.create_dataset(key, data=np.asarray(values, dtype=float))
    return path


def run(args, ap) -> int:
    """The cross-check with parsed options (add_arguments); `ap`, its parser, is not needed."""
    if args.quick:
        args.contact_size_factor, args.paraboloid_points, args.finite_points = 5.0, "", ""
    exe = ccx_command()
    if exe is None:
        print("crosscheck-calculix: ccx not found (apt-get install -y calculix-ccx, or set $CCX)", file=sys.stderr)
        return 2
    out = Path(args.out)
    decks = out / "decks"
    decks.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    static_runs = [] if args.impact_only else _runs(args)
    small, finite, failures = _compare_points(static_runs, args, decks)
    hertz = None if args.impact_only else _hertz_point(args, decks, failures)
    impact = _impact_points(args, decks, failures)
    corners = _validation_points(args, decks, failures)
    from coatimpact.runs.provenance import provenance
    meta = dict(ccx=exe, ccx_version=ccx_version(exe), seconds=time.perf_counter() - t0, failures=failures,
                reuse=args.reuse, contact_size_factor=args.contact_size_factor,
                impact_requested=bool((args.impact or args.impact_only) and args.impact_velocities.strip()),
                provenance=provenance(),
                impact_level=[args.impact_size_factor, args.impact_steps], validation_requested=bool(args.validation))
    path = write_report(out, small, finite, hertz, meta, impact, corners)
    if failures:
        with open(path, "a") as fh:
            fh.write("\n## Failed runs\n\n" + "\n".join(f"- {f}" for f in failures) + "\n")
    if impact or corners:
        write_histories(out / "impact_histories.h5", [*impact, *corners])
    summary = [{k: v for k, v in r.items() if not k.startswith("history_")} for r in impact]
    corner_summary = [{k: v for k, v in r.items() if not k.startswith("history_")} for r in corners]
    (out / "results.json").write_text(json.dumps(jsonable(dict(small=small, finite=finite, hertz=hertz, impact=summary,
                                                               validation=corner_summary, meta=meta),
                                                          keep_nonfinite=True), indent=1, default=str))
    print(f"report: {path}")
    # the exit code: failed runs or the Hertz check (a test); the small-strain and impact verdicts are in the report
    return 0 if (not failures and (hertz is None or hertz["passed"])) else 1

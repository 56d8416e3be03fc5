"""What the studies share: presets and resolution levels, the FEM settings of one run at one level, the sweep
call and the provenance and re-contact lines of its runs (verify-fig4's report prints them too), the convergence
evidence (a case at every level of a preset, the observed order per quantity and its table), and the
summary/report/findings files. The verdicts are coatimpact.runs.summary.verdict's; a study's claim whose runs
failed reads NOT_AVAILABLE.

Resolution levels: the presets' ladders of meshing.sizing (LADDERS, `preset_levels`). A level is (m, n): contact
element size m * h0 and time step t_t/n, with the nodal penalty k = penalty_factor E1'/h following h (fem.dynamic);
h0 is the paper's 0.01 mm (2h1/10) where that resolves the predicted contact, else a_m/12 (`contact_settings`,
meshing.sizing.contact_fields). The levels of the convergence evidence are refined together by
meshing.sizing.REFINEMENT, as in verify-fig4.
"""
from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.waves import minimum_plate_radii
from coatimpact.meshing.sizing import (CELLS_ACROSS, FILM_CELLS, LADDERS, PAPER_CONTACT_SIZE, REFINEMENT, Level,
                                      contact_fields, predicted_contact)
from coatimpact.runs.convergence import observed_order
from coatimpact.fem.results import ImpactRun
from coatimpact.runs.report import Report, Section, render
from coatimpact.runs.summary import JobHeading, claim_row, figure_entry, write_findings, write_summary
from coatimpact.runs.text import describe_impact, md_table
from coatimpact.verification.folders import job_folder


#: contact_settings' element rule as the reports print it (meshing.sizing's constants).
H0_RULE = f"min(2h1/{FILM_CELLS}, a_m/{CELLS_ACROSS})"
#: The paper's contact element as the reports print it.
PAPER_H0_TEXT = f"{PAPER_CONTACT_SIZE * 1e3:g} mm"


def levels_text(levels) -> str:
    """'three resolutions refined by 2' for the convergence evidence of `levels` (meshing.sizing.REFINEMENT)."""
    n = len(levels)
    count = {1: "one resolution", 2: "two resolutions", 3: "three resolutions"}.get(n, f"{n} resolutions")
    return count if n == 1 else f"{count} refined by {REFINEMENT:g}"

def out_folder(name: str, preset: str, root: str | Path = "results") -> Path:
    """results/<name> (default preset) or results/<name>-<preset>: verification.folders.job_folder, the rule of the
    studies' entries in verification.registry."""
    return job_folder(name, preset, root)


# --- predictions and FEM settings ---------------------------------------------------------------------------

def quiet_predict(case: CoatedPlateCase, model: str = "auto") -> dict:
    """analytic.model.predict without its validity warnings (the studies report validity themselves)."""
    from coatimpact.analytic.model import predict
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return predict(case, model=model)


def without_film(case: CoatedPlateCase) -> CoatedPlateCase:
    """The same plate without its film: the sphere on the plate itself (Hertz contact with E' = E2'; the bare
    plate of Conclusion (2) and Fig. 6(b)). A homogeneous plate of the plate material, 2h2 thick (the coated
    plate's substrate); in the FEM its top 2h1 is a 'film' of plate material (the mesh's fine contact layer, no
    material interface) on 2h2 - 2h1 of plate. gamma = 1 (the deep law of Eq. 2 is not used). Its theory is
    Zener's (Eq. 10 with Hertz, Table 1 starred quantities)."""
    if not case.plate_thickness > case.film_thickness:
        raise ValueError(f"the plate ({case.plate_thickness} m) must be thicker than the contact layer 2h1 "
                         f"({case.film_thickness} m)")
    return case.with_(film_youngs_modulus=case.plate_youngs_modulus, film_poisson_ratio=case.plate_poisson_ratio,
                      film_density=case.plate_density, plate_thickness=case.plate_thickness - case.film_thickness,
                      gamma=1.0)


def contact_settings(case: CoatedPlateCase, level: float = 1, steps: int = 400, model: str = "auto",
                     element: float | None = None, outer_factor: float | None = None, **fields):
    """The DynamicSettings of one run of `case` at resolution level (level, steps): the contact element level * h0
    and dt = t_t/steps.

    h0 follows the predicted contact of `model` (meshing.sizing.contact_fields, whose docstring gives the rule:
    h0 = min(2h1/10, a_m/12), the fine zone, the time scale and the outer radius of a shallow case), or is the
    fixed base element `element` [m] (verify-fig4's 0.01 mm), the zone, dt and outer radius then fem.dynamic's own.
    `outer_factor`: the outer radius outer_factor r_R (Eq. 38) of the predicted t_t, for studies that read the first
    contact only (`outer_fields`). Explicit `fields` win."""
    from coatimpact.fem.dynamic import DynamicSettings
    at = Level(level, steps)
    sizing = (dict(contact_size=at.contact_size(element), steps_per_contact=steps) if element is not None
              else contact_fields(case, at, model))
    if outer_factor is not None:
        sizing.update(outer_fields(case, outer_factor, model))
    return DynamicSettings(**{**sizing, **fields})


def outer_fields(case: CoatedPlateCase, factor: float, model: str = "auto") -> dict:
    """The DynamicSettings fields of an outer radius `factor` r_R (Eq. 38) of the predicted t_t: given explicitly
    for a shallow contact (t_t of Table 1, as contact_fields gives it), as radius_safety for a deep one (t_t of
    Eq. 36, fem.dynamic's own rule)."""
    pc = predicted_contact(case, model)
    if pc["model"] == "shallow":
        return dict(outer_radius=factor * minimum_plate_radii(case, pc["t_t"])["r_R"])
    return dict(radius_safety=factor)


def settings_text(s, case: CoatedPlateCase | None = None) -> str:
    """Mesh size, penalty and time step of one run, read from its settings (and case)."""
    h = s.contact_size if s.contact_size is not None else (case.film_thickness / FILM_CELLS if case else float("nan"))
    dt = (f"dt = {s.time_step:.3g} s" if s.time_step else
          f"dt = {'t_t' if s.time_scale is None else f'{s.time_scale * 1e6:.3g} us'}/{s.steps_per_contact}")
    text = f"h = {h * 1e3:.4g} mm, {dt}, {describe_impact(s)}"
    if s.contact_zone_radius:
        text += f", fine zone {s.contact_zone_radius * 1e3:.3g} mm"
    return text


# --- running ------------------------------------------------------------------------------------------------


class Runs:
    """The stored runs of one sweep, found by their points (`runs[point]`: the run of coatimpact.fem.results,
    looked up by the point's store key, its case and settings; None if it failed), the failures and the provenance
    line."""

    def __init__(self, points, outcome):
        self.points, self.outcome = list(points), outcome
        self.failures = list(getattr(outcome, "failures", [(p.label, "failed") for p, r in zip(points, outcome)
                                                            if r is None]))

    def __getitem__(self, point):
        return self.outcome.run(point)

    def provenance(self) -> str:
        return run_provenance(self.points, self.outcome)

    def recontact(self) -> str:
        return recontact_text(self.points, self.outcome)


def run_provenance(points, results) -> str:
    """Which runs were computed now and which were reused from the store, with their code revisions."""
    reused = set(getattr(results, "reused", []))
    revisions = getattr(results, "revisions", {})
    computed = [p.label for p, r in zip(points, results) if r is not None and p.label not in reused]
    text = f"Runs: {len(computed)} computed in this invocation"
    if reused:
        by_rev = {}
        for label in reused:
            by_rev.setdefault(revisions.get(label, "unknown"), []).append(label)
        text += ", " + "; ".join(f"{len(v)} reused from the store (revision {k})" for k, v in by_rev.items())
    return text + "."


def recontact_text(points, results) -> str:
    """The runs in which the sphere touched the plate again after the first separation (flagged by the FEM), from
    the typed runs of the sweep `results` (a SweepOutcome of `points`)."""
    rows = [(p.label, run.scalars) for p, run in zip(points, results.runs())       # the impacts
            if isinstance(run, ImpactRun) and run.scalars is not None]
    hit = [(label, s) for label, s in rows if s.recontact]
    if not rows:
        return "Not recorded by these runs."
    if not hit:
        return f"None of the {len(rows)} runs touches again after the first separation (within its tail)."
    return (f"{len(hit)} of {len(rows)} runs touch again after the first separation (their scalars are read at the "
            "first separation): " + "; ".join(
                f"{label} at t = {s.time_recontact:.3e} s (e at separation "
                f"{s.restitution:.4f}, at the end of the run {s.restitution_end:.4f})"
                for label, s in hit))


def run_points(points, folder: Path, workers: int, seeds=()) -> Runs:
    """run_sweep into `folder` (resumable), after seeding it from `seeds` (other run folders)."""
    from coatimpact.runs.sweep import run_sweep, seed_store
    n = seed_store(points, folder, seeds)
    if n:
        print(f"[{Path(folder).parent.name}] reusing {n} stored run(s) with the same inputs from other studies")
    return Runs(points, run_sweep(points, folder, workers))


# --- convergence ----------------------------------------------------------------------------------------------

def level_points(main_point, levels, main, point_at) -> list:
    """The convergence case at each of `levels`, coarse to fine: `main_point` (its point at the preset's main level)
    at `main`, point_at(m, n) at every other level (m, n)."""
    return [main_point if (m, n) == tuple(main) else point_at(m, n) for m, n in levels]


def level_convergence(values) -> dict:
    """The convergence of one quantity over levels coarse to fine (each refining the one before by REFINEMENT):
    change (the relative last change), order and extrapolated (Richardson) of the three finest
    (coatimpact.runs.convergence.observed_order); with two levels the change alone, with one none (None)."""
    if len(values) >= 3:
        return observed_order(*values[-3:], ratio=REFINEMENT)
    change = (values[-1] - values[-2]) / values[-1] if len(values) == 2 else None
    return dict(order=None, extrapolated=None, change=change)


def convergence_rows(label: str, runs: list, quantities, levels) -> tuple[list, float]:
    """Rows (label, quantity, values per level, last change, observed order, Richardson) and the largest
    |last change| (relative), from the scalars of runs at `levels` (coarse to fine; `level_convergence`). With
    fewer than three levels only the values and the last change are given."""
    rows, worst = [], 0.0
    if any(r is None for r in runs):
        return [(label, "-", *(["failed"] * len(levels)), "-", "-", "-")], float("nan")
    for key, name in quantities:
        vals = [float(key(r)) if callable(key) else float(getattr(r.scalars, key)) for r in runs]
        c = level_convergence(vals)
        change = float("nan") if c["change"] is None else c["change"]
        order = ("not monotone" if c["order"] is None else f"{c['order']:.2f}") if len(vals) >= 3 else "-"
        rich = "-" if c["extrapolated"] is None else f"{c['extrapolated']:.6g}"
        if np.isfinite(change):
            worst = max(worst, abs(change))
        rows.append((label, name, *(f"{v:.6g}" for v in vals),
                     "-" if not np.isfinite(change) else f"{100 * change:+.3f} %", order, rich))
    return rows, worst


def convergence_table(rows: list, first: str, columns) -> str:
    """The markdown table of `convergence_rows`: the case column `first`, one column per level (`columns`:
    level_header or size_header), the last change, the observed order and the Richardson extrapolation."""
    return md_table(rows, [first, "quantity", *columns, "last change", "observed order", "Richardson"])


def peak_time(t, y) -> float:
    """Time of the maximum of sampled y, refined by the parabola through the largest sample and its neighbours
    (the FEM's time_max_* scalars are sample times, quantised to dt)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    j = int(np.argmax(y))
    if j == 0 or j == len(y) - 1:
        return float(t[j])
    y0, y1, y2 = y[j - 1], y[j], y[j + 1]
    den = y0 - 2 * y1 + y2
    if den >= 0:
        return float(t[j])
    return float(t[j] + 0.5 * (y0 - y2) / den * (t[j + 1] - t[j]))


def level_header(levels, duration: str = "t_t") -> list[str]:
    """The column of each level (m, n) of a convergence table: 'm h0, t_t/n' (`duration`: the contact duration's
    symbol, t*_t for a shallow study)."""
    return [f"{m:g} h0, {duration}/{n}" for m, n in levels]


def size_header(sizes) -> list[str]:
    """The column of each resolution (h [m], n) of a convergence table: 'h = ... mm, t_t/n' (verify-fig4's)."""
    return [f"h = {h * 1e3:g} mm, t_t/{n}" for h, n in sizes]


# --- summary and text -----------------------------------------------------------------------------------------

class Summary:
    """What a study hands to the index: figures (file, caption), claim rows, failures and the run time."""

    def __init__(self, study: str, title: str, command: str, preset: str, out: Path):
        self.study, self.title, self.command, self.preset, self.out = study, title, command, preset, Path(out)
        self.figures, self.claims, self.statements, self.failures = [], [], [], []
        self.t0 = time.perf_counter()
        self.settings = ""
        self.data = {}          # numbers other studies read (e.g. fig12's crossing velocity for fig13)

    def figure(self, file: str, caption: str, figure: list[str] | str | None = None) -> None:
        """A figure of the study; `figure`: the paper figures it shows (default: read from the caption's start)."""
        self.figures.append(figure_entry(file, caption, figure))

    def claim(self, claim: str, where: str, paper: str, ours: str, verdict_: str, evidence: str = "report.md",
              figure: list[str] | str | None = None):
        """A claim row (coatimpact.runs.summary.claim_row); `figure` defaults to the figures named in `where`."""
        self.claims.append(claim_row(claim, where, paper, ours, verdict_, evidence, figure))

    def claim_lines(self) -> list[str]:
        """The claims table (markdown), from the claim rows."""
        return [md_table([(c["claim"], c["where"], c["paper"], c["ours"], f"**{c['verdict']}**")
                          for c in self.claims], ["claim", "where", "paper", "ours", "verdict"])]

    def claims_section(self, after=("",), heading: str = "##") -> Section:
        """The report's "Claims" section: the claims table built from the claim rows, then the lines `after`
        (`heading`: coatimpact.runs.report.Section's)."""
        return Section("Claims", [*self.claim_lines(), *after], heading=heading)

    def failures_section(self) -> Section | None:
        """The "FEM runs that failed" section (None if none failed)."""
        if not self.failures:
            return None
        return Section("FEM runs that failed", [f"- {a}: {b}" for a, b in self.failures] + [""], heading="bold")

    def write(self, report: Report) -> int:
        """Write report.md (`report` with the failed runs first and the wall time last, rendered by
        coatimpact.runs.report.render), summary.json and findings.json; return the exit code (1 if any FEM run
        failed)."""
        wall = time.perf_counter() - self.t0
        closing = Section("Wall time", ["", f"Wall time of this invocation: {wall:.0f} s (preset {self.preset}).", ""],
                          heading="")
        text = render(report.placed([self.failures_section()], first=True).placed([closing]))
        (self.out / "report.md").write_text(text)
        write_summary(self.out, JobHeading(self.study, self.title, self.command, self.preset), self.figures,
                      self.claims, self.settings, wall_time=wall, failures=self.failures, data=self.data)
        statements = [f"{c['claim']} ({c['where']}; paper: {c['paper']}): ours {c['ours']} -> **{c['verdict']}**"
                      for c in self.claims] + self.statements
        tag = "" if self.preset == "default" else f", {LADDERS[self.preset].label}"
        write_findings(self.out, f"{self.title}{tag} ({self.out}/report.md)", self.command, statements,
                       preset=self.preset)
        print(text, end="")
        if self.failures:
            print(f"{self.study}: {len(self.failures)} FEM run(s) failed:\n"
                  + "\n".join(f"- {a}: {b}" for a, b in self.failures), flush=True)
            return 1
        return 0


def add_study_arguments(ap: argparse.ArgumentParser, name: str) -> None:
    """The options every study has (`coatimpact study <name>`): --out, --preset, --quick, --workers."""
    ap.add_argument("--out", default=None, help=f"output folder (default results/{name}[-<preset>])")
    ap.add_argument("--preset", choices=tuple(LADDERS), default="default")
    ap.add_argument("--quick", action="store_true", help="same as --preset quick")
    ap.add_argument("--workers", type=int, default=1, help="FEM processes (default 1)")


def prepared(args, name: str):
    """The parsed options of a study with --quick applied and its output folder made (default
    results/<name>[-<preset>], common.out_folder)."""
    if args.quick:
        args.preset = "quick"
    args.out = Path(args.out) if args.out else out_folder(name, args.preset)
    args.out.mkdir(parents=True, exist_ok=True)
    return args


"""Every job of `make reproduce`, in the order it runs them: one `Entry` (verification.protocol's `Study`) each.

The analytic figures, the gamma calibration, verify-fig4, the paper's studies (verification.studies, one module
each, `coatimpact study NAME`) and the unified model. `coatimpact study --help` lists the studies of REGISTRY
with their `about`, verification.reproduce builds its jobs from it, verification.findings its sources. Adding a
study is one module under verification/studies/ (`add_arguments`, `run`, writing its summary.json) and one
`study(...)` entry below, at its place in the order (after every job whose outputs it reads: `Reads`).

Expected wall times [s] (the ETA and the run-time table only) were measured on the shared 2-core machine
(workers = 1, load average 5-7); calibration and fig4 are estimates (fig8a's time when it had to compute
verify-fig4's runs itself); fig6 with its bare-plate panel (b): 125-139 s default, 22 s quick, 10-15 s coarse, at
load average ~4; identify (no FEM, ~1300-3000 forward solves of ~15-60 ms): 125 s default, 117 s quick, at load
average ~4 with one worker; identify_lab (designs, FEM at the designed velocities, identifications): 1005 s
default, 153 s quick, 2 workers. Calibration and fig4 have no coarse preset: named at coarse with --jobs, they run
their quick one (the coarse time is that run's).
"""
from __future__ import annotations

from coatimpact.verification.folders import quick_folder, shared_folder
from coatimpact.verification.protocol import QUICK_OPTIONS, Entry, Reads, is_study, study


def seconds(default: float, quick: float, coarse: float) -> dict[str, float]:
    """Expected wall times [s] per preset."""
    return dict(default=default, quick=quick, coarse=coarse)


ANALYTIC = Entry("analytic", "Figs. 3, 5, 7, 10, A4-A7 (theory), claims.md, Table A2", ("figures-analytic",),
                 seconds(27, 27, 20), options=(), folder=shared_folder)
CALIBRATION = Entry("calibration", "Figs. 2, A3: the static FEM sweeps and the gamma refit (Eqs. 63, 64)",
                    ("calibrate",), seconds(900, 120, 120), presets=("quick", "default"), options=QUICK_OPTIONS,
                    folder=shared_folder, summaries=dict(quick="summary_quick.json", coarse="summary_quick.json"))
FIG4 = Entry("fig4", "Figs. 4, A5, 7, 8b, 9, 10 with the FEM: the impact histories at three resolutions",
             ("verify-fig4",), seconds(450, 110, 150), presets=("quick", "default"), options=QUICK_OPTIONS,
             folder=quick_folder)
FIG8A = study("fig8a", "Fig. 8: sphere velocity, FEM vs the ODE and HAM 0-2 (the Fig. 4 runs); centre deflection "
              "vs HAM 1st", seconds(20, 15, 15), reads=(Reads("--fig4-runs", FIG4, "runs", ("quick", "default")),))
FIG12 = study("fig12", "Fig. 12, Eqs. 58-61: d_m against V0 from V_cr/20 to 20 V_cr, deep vs shallow model vs FEM",
              seconds(325, 64, 25))

#: The jobs in the order `make reproduce` runs them; a job's inputs come from jobs before it.
REGISTRY: tuple[Entry, ...] = (
    ANALYTIC,
    CALIBRATION,
    FIG4,
    study("fig6", "Fig. 6, Eq. 38: the plate radius in each wave band, coated and bare plate (lambda = 0.6)",
          seconds(140, 30, 20)),
    FIG8A,
    study("lambda_sweep", "Figs. 7, 10, A6, A7: the FEM at 18 values of lambda in [0, 1.3] (Table A2 rows)",
          seconds(800, 70, 25), reads=(Reads("--seed", FIG4, "runs"), Reads("--seed", FIG8A, "runs"))),
    study("fig11", "Fig. 11, Eqs. 48-50, Table 1: low-speed (shallow) plate deflection at r = 1, 2, 4 mm",
          seconds(180, 49, 20)),
    FIG12,
    study("conclusion2", "Sec. 3.3, Eq. 57, Conclusion (2): xi ~ V0^(1/3) (coated) vs V0^(1/5) (bare) near "
          "lambda -> 0", seconds(242, 33, 25)),
    study("fig13", "Fig. 13: the deep/shallow regime map with the validity bounds (analytic)", seconds(10, 14, 10),
          reads=(Reads("--fig12", FIG12, "summary.json"),)),
    study("model_errors", "beyond the paper: the deep, shallow and unified models vs FEM over (V0, h2) and the "
          "lambda sweep", seconds(300, 90, 30)),
    study("identify", "Sec. 3.6, beyond the paper: the film thickness 2h1 (and E1) identified from the FEM's d_m "
          "(and e), no FEM run", seconds(130, 120, 35)),
    study("validation", "beyond the paper: every impact model vs the FEM on the frozen validation set (domain-wide "
          "Latin hypercube and users' material pairs, three resolutions)", seconds(600, 190, 20)),
    study("identify_lab", "Sec. 3.6, beyond the paper: 2h1 and E1 identified from designed drop tests (t_t, e, F_m "
          "with noise) on validation cases, the FEM as the truth", seconds(1000, 180, 30)),
    Entry("unified", "one contact law from Hertz to deep fitted to static FEM curves, and the unified impact model "
          "vs the Fig. 12 FEM", ("unified",), seconds(900, 60, 40),
          options=(*QUICK_OPTIONS, "--fig12-preset", "{preset}"), reads=(Reads("--fig12-out", FIG12),)),
)

#: The studies (`coatimpact study NAME`, modules of verification.studies), in the registry's order.
STUDIES = tuple(e.name for e in REGISTRY if is_study(e))
#: The studies `make reproduce` runs (every study but the left-out ones), in its order.
REPRODUCED = tuple(e.name for e in REGISTRY if is_study(e) and not e.left_out)


def entry(name: str) -> Entry:
    """The registry's entry of a job, by name."""
    for e in REGISTRY:
        if e.name == name:
            return e
    raise KeyError(f"no job {name!r}; jobs: {[e.name for e in REGISTRY]}")

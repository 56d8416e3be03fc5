"""The rest of the paper by dynamic FEM, one study per module.

Each module has `compute` (the FEM runs in the resumable store and the theory), `plot` (the figure in the
paper's layout, the FEM settings in its title), `report` (the paper's claims, our numbers and computed verdicts),
and `add_arguments`/`run`, which `coatimpact study NAME` calls (exit code 1 when any FEM run failed; `main(argv)`
is kept for the tests). Every study writes, in its output folder: `report.md`, `findings.json` and `summary.json`
(coatimpact.runs.summary: figures with captions, the claim rows and the run time, read by verification.reproduce
for results/index.md and index.html) and its FEM runs in `runs/`. What each measures: ABOUT.

Presets (`--preset`): `coarse` (tests: one coarse resolution, fewer cases), `quick` (`make reproduce QUICK=1`)
and `default` (the default resolution, h = 2h1/10 = 0.01 mm and dt = t_t/400 for deep cases, with three
resolutions refined by 2 for the convergence evidence).
"""

#: The studies in the order `make reproduce` runs them (module names under verification.studies).
STUDIES = ("fig6", "fig8a", "lambda_sweep", "fig11", "fig12", "conclusion2", "fig13", "model_errors", "identify",
           "validation", "identify_lab")
#: Studies `make reproduce` leaves out, each with the reason; they run alone (`coatimpact study NAME`).
LEFT_OUT: dict[str, str] = {}
#: The studies `make reproduce` runs, in its order.
REPRODUCED = tuple(name for name in STUDIES if name not in LEFT_OUT)
#: What each study measures, one line (`coatimpact study --help`).
ABOUT = {
    "fig6": "Fig. 6, Eq. 38: the plate radius in each wave band, coated and bare plate (lambda = 0.6)",
    "fig8a": "Fig. 8: sphere velocity, FEM vs the ODE and HAM 0-2 (the Fig. 4 runs); centre deflection vs HAM 1st",
    "lambda_sweep": "Figs. 7, 10, A6, A7: the FEM at 18 values of lambda in [0, 1.3] (Table A2 rows)",
    "fig11": "Fig. 11, Eqs. 48-50, Table 1: low-speed (shallow) plate deflection at r = 1, 2, 4 mm",
    "fig12": "Fig. 12, Eqs. 58-61: d_m against V0 from V_cr/20 to 20 V_cr, deep vs shallow model vs FEM",
    "conclusion2": "Sec. 3.3, Eq. 57, Conclusion (2): xi ~ V0^(1/3) (coated) vs V0^(1/5) (bare) near lambda -> 0",
    "fig13": "Fig. 13: the deep/shallow regime map with the validity bounds (analytic)",
    "model_errors": "beyond the paper: the deep, shallow and unified models vs FEM over (V0, h2) and the lambda sweep",
    "identify": "Sec. 3.6, beyond the paper: the film thickness 2h1 (and E1) identified from the FEM's d_m (and e), "
                "no FEM run",
    "validation": "beyond the paper: every impact model vs the FEM on the frozen validation set (domain-wide Latin "
                  "hypercube and users' material pairs, three resolutions)",
    "identify_lab": "Sec. 3.6, beyond the paper: 2h1 and E1 identified from designed drop tests (t_t, e, F_m with "
                    "noise) on validation cases, the FEM as the truth",
}

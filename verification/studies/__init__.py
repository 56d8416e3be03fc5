"""The rest of the paper by dynamic FEM, one study per module.

Each module has `compute` (the FEM runs in the resumable store and the theory), `plot` (the figure in the
paper's layout, the FEM settings in its title), `report` (the paper's claims, our numbers and computed verdicts:
a coatimpact.runs.report.Report of named sections, built from the study's data without markdown),
and `add_arguments`/`run`, which `coatimpact study NAME` calls (exit code 1 when any FEM run failed; `main(argv)`
is kept for the tests). Every study writes, in its output folder: `report.md` (its Report rendered by
coatimpact.runs.report.render through common.Summary.write), `findings.json` and `summary.json`
(coatimpact.runs.summary: figures with captions, the claim rows and the run time, read by verification.reproduce
for results/index.md and index.html) and its FEM runs in `runs/`. Each study is one entry of
verification.registry.REGISTRY (a verification.protocol.Study: what it measures, its command, folder, inputs,
presets and expected time): adding a study is one module here and one `study(...)` entry there.

Presets (`--preset`): `coarse` (tests: one coarse resolution, fewer cases), `quick` (`make reproduce QUICK=1`)
and `default` (the default resolution, h = 2h1/10 = 0.01 mm and dt = t_t/400 for deep cases, with three
resolutions refined by 2 for the convergence evidence).
"""

"""Wall time per static gamma point (prints a table; the time targets are shown, not asserted).

Each row runs the current code, then (unless --no-baseline) the same row with the reference
(unaccelerated) solver code (bench/timing.py) for the speed-up, measured on the same machine in the same
minute: x wall, x cpu.
d gamma: the relative change of gamma_final from the baseline (the solvers' tolerance: <= 1e-8).

    python bench/bench_static.py [NAME-SUBSTRING ...] [--no-baseline]
"""
import sys

import numpy as np

from timing import RATIO_HEADER, ratio, run, run_baseline, wants_baseline

NH = dict(kinematics="neo-hookean", gap="sphere")
HENCKY = dict(kinematics="hencky", gap="sphere")
ROWS = [
    ("small strain, (E2/E1, R/2h1) = (18, 9), h = 0.01 mm", (18, 9), dict(contact_size=1e-5), "-"),
    ("small strain, (100, 100), h = 0.01 mm", (100, 100), dict(contact_size=1e-5), "-"),
    ("small strain, (18, 9), h = 0.02 mm (QUICK)", (18, 9), dict(contact_size=2e-5), "-"),
    ("small strain, (18, 9), SNES reference", (18, 9), dict(contact_size=1e-5, solver="snes"), "-"),
    ("neo-Hookean + sphere gap, (18, 9), h = 0.01 mm", (18, 9), dict(contact_size=1e-5, **NH), "<= 1.5 s (3.9 s)"),
    ("neo-Hookean + sphere, (18, 9), SNES reference", (18, 9), dict(contact_size=1e-5, solver="snes", **NH), "-"),
    ("neo-Hookean + sphere, (18, 9), nodal contact", (18, 9), dict(contact_size=1e-5, contact="nodal", **NH), "-"),
    ("Hencky + sphere gap, (18, 9), h = 0.01 mm", (18, 9), dict(contact_size=1e-5, **HENCKY), "<= 2 s (7.8 s)"),
]
NEW_ONLY = ("contact", "tangent_refresh_rate")   # settings the baseline code does not have

baseline = wants_baseline()
chosen = [a for a in sys.argv[1:] if not a.startswith("--")]   # substrings of row names (default: all rows)
print(f"{'static gamma point':50s}{'DOFs':>7s}{'steps':>6s}{'Newton':>7s}{'LU':>4s}{'mesh s':>7s}{'solve s':>8s}"
      f"{'total s':>8s}{'cpu s':>7s}{'gamma':>9s}" + RATIO_HEADER + f"{'d gamma':>9s}   target (before)")
for name, pair, s, target in ROWS:
    if chosen and not any(c in name for c in chosen):
        continue
    out = run("static", ("static", *pair), s)
    r = out["result"]
    base = None
    if baseline and not any(k in s for k in NEW_ONLY):
        base = run_baseline("static", ("static", *pair), s)
    dg = f"{abs(base['value'] / out['value'] - 1):9.1e}" if base and "value" in base else f"{'-':>9s}"
    print(f"{name:50s}{r.dofs:7d}{len(r.depth):6d}{int(np.sum(r.newton_iterations)):7d}"
          f"{r.mesh_info.get('factorisations', 0) or 0:4d}{r.timings['mesh']:7.2f}{r.timings['solve']:8.2f}"
          f"{out['wall']:8.2f}{out['cpu']:7.2f}{r.gamma_final:9.5f}" + ratio(base, out["wall"], out["cpu"]) + dg
          + f"   {target}", flush=True)
print("Newton: iterations summed over the load steps (contact iterations for 'schur'); LU: factorisations of the "
      "condensed solvers (SNES: one per iteration). 'solve' includes assembly, factorisation and the iterations.")

"""Wall time of impact runs (prints a table; CPU-time targets shown, not asserted).

Each row runs the current code, then (unless --no-baseline) the same row with the reference
(unaccelerated) solver code (bench/timing.py) for the speed-up, measured on the same machine right after: x wall, x cpu.
d e: the relative change of the restitution from the baseline (the solvers' tolerance: <= 1e-6).
The baseline of the default neo-Hookean row takes several minutes.

    python bench/bench_dynamic.py [NAME-SUBSTRING ...] [--no-baseline]
"""
import sys

import numpy as np

from timing import RATIO_HEADER, ratio, run, run_baseline, wants_baseline

NH = dict(kinematics="neo-hookean", gap="sphere")
ROWS = [
    ("small strain, Schur, h = 0.01 mm, t_t/400 (default)", ("table_a2", 0.6), dict(contact_size=1e-5), "<= 4 s (9.1 s)"),
    ("small strain, Schur, h = 0.02 mm, t_t/200 (QUICK)", ("table_a2", 0.6),
     dict(contact_size=2e-5, steps_per_contact=200), "-"),
    ("small strain, full Newton, h = 0.04 mm, t_t/100", ("table_a2", 0.6),
     dict(contact_size=4e-5, steps_per_contact=100, solver="newton"), "-"),
    ("neo-Hookean + sphere, h = 0.02 mm, t_t/200", ("table_a2", 0.6),
     dict(contact_size=2e-5, steps_per_contact=200, **NH), "<= 8 s (49 s)"),
    ("neo-Hookean + sphere, full Newton, h = 0.02 mm, t_t/200", ("table_a2", 0.6),
     dict(contact_size=2e-5, steps_per_contact=200, solver="newton", **NH), "-"),
    ("neo-Hookean + sphere, h = 0.01 mm, t_t/400 (default)", ("table_a2", 0.6), dict(**NH), "<= 30 s (277 s)"),
    ("Fig. 11 shallow (V0 = 0.2 m/s), default sizes, t_t/400", ("table_a1", 0.3e-3, 0.2), dict(),
     "runs; h = a_m/12 (before: 2h1/10, deep sizes)"),
]
NEW_ONLY = ("contact", "tangent_refresh_rate")

baseline = wants_baseline()
chosen = [a for a in sys.argv[1:] if not a.startswith("--")]   # substrings of row names (default: all rows)
print(f"{'impact run (lambda = 0.6 unless said)':58s}{'DOFs':>7s}{'steps':>6s}{'Newton/step':>12s}{'LU':>5s}"
      f"{'mesh s':>7s}{'factor s':>9s}{'total s':>8s}{'cpu s':>7s}{'e':>8s}" + RATIO_HEADER + f"{'d e':>9s}"
      f"{'met':>5s}   target (before)")


def met(target: str, cpu: float) -> str:
    """'yes'/'no' for a target "<= X s (...)" against the CPU time, '-' for a row without one."""
    if not target.startswith("<="):
        return "-"
    return "yes" if cpu <= float(target[2:].split()[0]) else "no"



for name, spec, s, target in ROWS:
    if chosen and not any(c in name for c in chosen):
        continue
    out = run("dynamic", spec, s)
    r = out["result"]
    base = None
    if baseline and not any(k in s for k in NEW_ONLY):
        base = run_baseline("dynamic", spec, s)
    de = f"{abs(base['value'] / out['value'] - 1):9.1e}" if base and "value" in base else f"{'-':>9s}"
    its = r.history["newton_iterations"][1:]
    tm = r.info["timings"]
    print(f"{name:58s}{r.info['dofs']:7d}{len(its):6d}{np.mean(its):12.2f}{r.info.get('factorisations', 0):5d}"
          f"{tm['mesh']:7.2f}{tm['factor']:9.2f}{out['wall']:8.2f}{out['cpu']:7.2f}{r.scalars['restitution']:8.4f}"
          + ratio(base, out["wall"], out["cpu"]) + de + f"{met(target, out['cpu']):>5s}   {target}", flush=True)
print("Newton/step: contact iterations (schur) or modified-Newton updates (condensed) or Newton iterations (newton); "
      "LU: numeric factorisations; factor: factorisation, compliance and unit solves; met: cpu s within the target "
      "(the targets are for a quiet machine).")

"""Wall time of impact runs (prints a table; targets of issue 4 shown, not asserted)."""
import time

import numpy as np

from analytic.table_a2 import table_a2_case
from fem.dynamic import DynamicSettings, solve_impact

case = table_a2_case(0.6)
rows = [
    ("small strain, Schur, h = 0.01 mm, t_t/400 (default)", DynamicSettings(contact_size=1e-5, steps_per_contact=400)),
    ("small strain, Schur, h = 0.02 mm, t_t/200 (QUICK)", DynamicSettings(contact_size=2e-5, steps_per_contact=200)),
    ("small strain, full Newton, h = 0.04 mm, t_t/100", DynamicSettings(contact_size=4e-5, steps_per_contact=100,
                                                                         solver="newton")),
    ("neo-Hookean + sphere gap, Newton, h = 0.02 mm, t_t/200",
     DynamicSettings(kinematics="neo-hookean", gap="sphere", contact_size=2e-5, steps_per_contact=200)),
]
print(f"{'impact run (lambda = 0.6)':56s}{'DOFs':>8s}{'steps':>7s}{'Newton/step':>12s}{'mesh s':>8s}"
      f"{'factor s':>9s}{'total s':>9s}{'e':>8s}")
for name, s in rows:
    t0 = time.perf_counter()
    run = solve_impact(case, s)
    total = time.perf_counter() - t0
    its = run.history["newton_iterations"][1:]
    tm = run.info["timings"]
    print(f"{name:56s}{run.info['dofs']:8d}{len(its):7d}{np.mean(its):12.2f}{tm['mesh']:8.2f}{tm['factor']:9.2f}"
          f"{total:9.2f}{run.scalars['restitution']:8.4f}")
print("targets (issue 4): small-strain run <= 20 s, finite-strain run <= 5 min, make verify-fig4 <= 3 min")

"""Wall time per static gamma point (prints a table; targets of issue 3 shown, not asserted)."""
import time

import numpy as np

from calibration.cases import static_case
from fem.static import StaticSettings, solve_indentation

rows = [
    ("small strain, (E2/E1, R/2h1) = (18, 9), h = 0.01 mm", static_case(18, 9), StaticSettings(contact_size=1e-5)),
    ("small strain, (100, 100), h = 0.01 mm", static_case(100, 100), StaticSettings(contact_size=1e-5)),
    ("small strain, (18, 9), h = 0.02 mm (QUICK)", static_case(18, 9), StaticSettings(contact_size=2e-5)),
    ("neo-Hookean + sphere gap, (18, 9), h = 0.01 mm", static_case(18, 9),
     StaticSettings(kinematics="neo-hookean", gap="sphere", contact_size=1e-5)),
    ("Hencky + sphere gap, (18, 9), h = 0.01 mm", static_case(18, 9),
     StaticSettings(kinematics="hencky", gap="sphere", contact_size=1e-5)),
]
print(f"{'static gamma point':52s}{'DOFs':>8s}{'steps':>6s}{'Newton':>7s}{'mesh s':>8s}{'solve s':>9s}{'total s':>9s}"
      f"{'gamma':>8s}")
for name, case, s in rows:
    t0 = time.perf_counter()
    r = solve_indentation(case, s)
    total = time.perf_counter() - t0
    print(f"{name:52s}{r.dofs:8d}{len(r.depth):6d}{int(np.sum(r.newton_iterations)):7d}{r.timings['mesh']:8.2f}"
          f"{r.timings['solve']:9.2f}{total:9.2f}{r.gamma_final:8.4f}")
print("target (issue 3): <= 10 s per small-strain point at a converged mesh. 'solve' includes assembly, "
      "factorisation and the contact iterations: Schur contact-DOF solver for small strain (one LU per run), "
      "SNES (one LU per Newton iteration) for finite strain")

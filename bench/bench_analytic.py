"""Speed of the analytic layer (prints a table; the speed targets are shown, not asserted)."""
import math
import time
import warnings

import numpy as np
from scipy.optimize import brentq

from coatimpact.analytic import fits
from coatimpact.analytic.case import CoatedPlateCase, table_a1_case
from coatimpact.analytic.ham import HAMSolution
from coatimpact.analytic.model import predict
from coatimpact.analytic.ode import DEEP, SHALLOW, solve_many, solve_reference
from coatimpact.analytic.plate import dissipation_factor, shallow_dissipation_factor
from coatimpact.analytic.validity import LAMBDA_LIMIT


def timed(fn, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


lams = np.linspace(0.0, 1.3, 1000)
rows = [
    ("closed fits (Eqs. 23, 35-37, 43, 54, 55), 1000 lambda", lambda: [f(lams) for f in (
        fits.max_depth_eq23, fits.max_force_eq35, fits.contact_duration_eq36, fits.compression_duration_eq37,
        fits.total_impulse_eq43, fits.energy_loss_eq54, fits.restitution_eq55)], "-"),
    ("deep ODE, vectorised RK4 reference (solve_many), 1000 lambda", lambda: solve_many(lams, DEEP), "< 1 s (with fits)"),
    ("shallow ODE, vectorised RK4 reference (solve_many), 1000 lambda", lambda: solve_many(lams, SHALLOW), "< 1 s"),
    ("deep ODE, adaptive DOP853 one by one, 100 lambda", lambda: [solve_reference(l) for l in lams[::10]], "-"),
    ("HAM 2nd order on a 2000-point grid (lambda = 0.6)",
     lambda: HAMSolution(0.6, 2, 6.0).depth(np.linspace(0, 6.0, 2000)), "< 0.1 s"),
]
print(f"{'task':66s}{'time [s]':>10s}   target")
for name, fn, target in rows:
    print(f"{name:66s}{timed(fn):10.4f}   {target}")


# --- the unified models, one case at a time, over the FEM table's and the validation set's cases --------------------
def unified_model_times(cases):
    """{model: (median, max wall time of one solve, target)} over `cases`."""
    from coatimpact.analytic.unified import solve_unified
    from coatimpact.analytic.unified_plate import solve_unified_plate
    out = {}
    from coatimpact.analytic.unified_plate import PlateModelSettings
    following = PlateModelSettings(load_radius="following", radius_rule="exponent")
    for name, solve, target in (("unified (FEM-tabulated plate, compliance split)", solve_unified_plate, "<= 0.05 s"),
                                ("unified, load radius following the contact (Eq. M3')",
                                 lambda c: solve_unified_plate(c, following), "-"),
                                ("unified-zener (Zener's Eq. 4)", solve_unified, "-")):
        times = [timed(lambda c=c: solve(c), repeat=2) for c in cases]
        out[name] = (float(np.median(times)), max(times), target)
    return out


def case_sets():
    """{name: cases}: the FEM table's (analytic/data/model_errors.json) and the frozen validation set's."""
    import json
    from coatimpact.analytic.case import CoatedPlateCase
    from coatimpact.analytic.validation_set import frozen_set
    from coatimpact.verification.studies.model_errors import PACKAGE_TABLE, table_case
    return {"the FEM table": [table_case(p) for p in json.loads(PACKAGE_TABLE.read_text())["points"]],
            "the validation set": [CoatedPlateCase(**p["case"]) for p in frozen_set()["points"]]}


for set_name, set_cases in case_sets().items():
    times = unified_model_times(set_cases)
    print(f"\n{f'unified model, one case ({len(set_cases)} cases of {set_name})':66s}{'median [s]':>12s}{'max [s]':>10s}"
          "   target")
    for name, (med, worst, target) in times.items():
        print(f"{name:66s}{med:12.4f}{worst:10.4f}   {target}")


# --- predict over the whole physical space: a prediction or a named error, and the slowest case -------------------




def physical_cases(n, seed=0):
    """The space of tests/test_properties.physical_cases: E2/E1 1e-3..1e3, 2h2/2h1 1e-2..1e3, R/2h1 1e-2..1e4,
    V0 1e-6..1e3 m/s, nu1, nu2 in (-1, 0.5), log-uniform; film 1 um..1 mm, E1 1 MPa..100 GPa."""
    rng = np.random.default_rng(seed)

    def lu(lo, hi):
        return float(10 ** rng.uniform(math.log10(lo), math.log10(hi)))
    for _ in range(n):
        t1, E1 = lu(1e-6, 1e-3), lu(1e6, 1e11)
        yield CoatedPlateCase(
            film_thickness=t1, film_youngs_modulus=E1, film_poisson_ratio=float(rng.uniform(-0.999, 0.499)),
            film_density=lu(100, 2e4), plate_youngs_modulus=E1 * lu(1e-3, 1e3), plate_thickness=t1 * lu(1e-2, 1e3),
            plate_poisson_ratio=float(rng.uniform(-0.999, 0.499)), plate_density=lu(100, 2e4),
            sphere_radius=t1 * lu(1e-2, 1e4), sphere_density=lu(100, 2e4), impact_velocity=lu(1e-6, 1e3))


def at_the_limit():
    """Table A1 cases whose plate makes lambda (V0 = 54.4 m/s, deep) or lambda* (V0 = 0.05 m/s, shallow) just
    below LAMBDA_LIMIT: the slowest cases the model still solves (the ODEs' cost grows like lambda^1.5)."""
    for v0, lam in ((54.398, dissipation_factor), (0.05, shallow_dissipation_factor)):
        h2 = math.exp(brentq(lambda x: lam(table_a1_case(math.exp(x), v0)) - 0.999 * LAMBDA_LIMIT,
                             math.log(1e-7), math.log(1e-2)))
        yield table_a1_case(h2, v0)


def predict_or_error(case):
    try:
        predict(case)
        return "prediction"
    except ValueError as exc:        # a named error (analytic.validity.ValidityError)
        return type(exc).__name__


with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    cases = list(physical_cases(300)) + list(at_the_limit())
    outcomes = [predict_or_error(c) for c in cases]
    times = [timed(lambda c=c: predict_or_error(c), repeat=2) for c in cases]
n_ok = outcomes.count("prediction")
name = f"predict: slowest of {len(cases)} cases ({n_ok} predictions, {len(cases) - n_ok} named errors)"
print(f"{name:66s}{max(times):10.4f}   < 1 s per case")
print(f"{'predict: median of the same cases':66s}{float(np.median(times)):10.4f}   -")


# --- the inverse problem: a film from three drop tests, and the design of the drop tests ---------------------------
def lab_times():
    """Wall time of `identify` (2h1 and E1 from t_t, e, F_m of three impacts, the model's error included) and of
    `design_experiment` (the default grid) at the Fig. 12 case."""
    from coatimpact.analytic.critical import critical_velocity_eq61
    from coatimpact.analytic.design import DEFAULT_INSTRUMENTS, Prior, design_experiment, measurements_for
    from coatimpact.analytic.forward import forward
    from coatimpact.analytic.identify import identify
    from coatimpact.analytic.presets import preset
    case = preset("fig12").with_(impact_velocity=1.0)
    v_cr = critical_velocity_eq61(case)
    data = measurements_for({v: forward(case.with_(impact_velocity=v)) for v in (v_cr / 10, v_cr, 10 * v_cr)},
                            DEFAULT_INSTRUMENTS)
    start = case.with_(film_thickness=1.4 * case.film_thickness, film_youngs_modulus=case.film_youngs_modulus / 1.4)
    h, e = case.film_thickness, case.film_youngs_modulus
    return [("identify: 2h1 and E1 from 3 drop tests (t_t, e, F_m), model error in C",
             timed(lambda: identify(start, data, ("film_thickness", "film_youngs_modulus")), repeat=2), "< 10 s"),
            ("design: 2-4 drop tests, 13 candidate V0, 9 prior samples (the CLI's default)",
             timed(lambda: design_experiment(case, Prior((h / 2, 2 * h), (e / 2, 2 * e))), repeat=1), "< 60 s")]


for name, seconds, target in lab_times():
    print(f"{name:66s}{seconds:10.4f}   {target}")

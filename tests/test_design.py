"""The experiment design (analytic.design, `coatimpact design`): which impacts to run to identify a film.

References, each independent of the design's own arithmetic: the expected covariance at one prior sample against
analytic.identify's covariance (Eq. I2) of noise-free measurements of that film; the exhaustive search's choice
against a plain loop over every design (Design.evaluate); the property that an added impact never increases the
criterion (an added positive semi-definite information term, Eq. D4); the physics the design rests on (one impact
below V_cr of Eq. 61, one above, at the Fig. 12 case); every bad input names its parameter; the command prints a
table, JSON and a PNG, and a bad range is one error line with exit code 2. Small grids (each forward solve ~40 ms).
"""
import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from coatimpact.analytic.design import (DEFAULT_INSTRUMENTS, DESIGN_TOLERANCE, DesignOptions, Instrument, Prior,
                                        check_instruments, design_experiment, measurements_for)
from coatimpact.analytic.forward import forward
from coatimpact.analytic.identify import identify
from coatimpact.analytic.presets import preset

#: The Fig. 12 case: R = 0.9 mm glass sphere on a 0.6 mm glass plate, film 2h1 = 0.1 mm, E1 = 6 GPa.
CASE = preset("fig12")
H, E = CASE.film_thickness, CASE.film_youngs_modulus
#: The lab's prior: a factor 2 either side of the film's values (E1's upper end is the unified model's bound, E2/6).
PRIOR = Prior((H / 2, 2 * H), (E / 2, 2 * E), samples=2)
BOTH = ("film_thickness", "film_youngs_modulus")


@pytest.fixture(scope="module")
def fig12():
    """The design at the Fig. 12 case on a small grid: 7 candidates over V_cr/20 .. 20 V_cr (the fastest, 17 m/s, is
    dropped: d_m/(2h1) > 0.4 at the thinnest softest film), 5 prior samples (the 2 x 2 grid and the centre)."""
    return design_experiment(CASE, PRIOR, DEFAULT_INSTRUMENTS, DesignOptions(impacts=(2, 3), velocity_count=7))


def test_expected_covariance_is_identify_s_covariance_of_noise_free_data_at_the_film():
    velocities = (0.3, 5.0)
    one = Prior((H / 2, 2 * H), (E / 2, 2 * E), samples=1)           # one sample: the box's centre, the film
    ed = design_experiment(CASE, one, DEFAULT_INSTRUMENTS, DesignOptions(impacts=(2,), velocities=velocities))
    assert ed.samples == ({"film_thickness": pytest.approx(H, rel=1e-15), "film_youngs_modulus": pytest.approx(E)},)
    d = ed.evaluate(velocities)
    data = measurements_for({v: forward(CASE.with_(impact_velocity=v)) for v in velocities}, DEFAULT_INSTRUMENTS)
    assert [m.standard_uncertainty for m in data[:3]] == [0.01 * data[0].value, 0.01, 0.02 * data[2].value]
    r = identify(CASE.with_(impact_velocity=velocities[0]), data, BOTH, max_half_width=10.0, max_model_share=1.0)
    # identify fits from the truth (chi^2 = 0 there) and stops within FIT_XTOL ~ 1e-8 of it; its Jacobian (forward
    # differences, the same step) and model error (the same table, the same nearest points) are then taken at the
    # same film up to that distance (measured: C_x agrees to 1.5e-5); 1e-3 leaves room for the forward solver's
    # noise over such a move and still catches a wrong weight (leaving out the model's error moves C_x by 11-21 %).
    assert r.estimates["film_thickness"] == pytest.approx(H, rel=1e-6)
    np.testing.assert_allclose(d.centre_covariance, r.log_covariance, rtol=1e-3)
    np.testing.assert_allclose([d.worst_sd[u] for u in BOTH], np.sqrt(np.diag(r.log_covariance)), rtol=1e-3)
    assert d.half_width["film_thickness"] == pytest.approx(r.relative_half_width("film_thickness"), rel=1e-3)
    assert [d.model_share[u] for u in BOTH] == pytest.approx([r.model_share[u] for u in BOTH], rel=1e-3)


def test_the_search_chooses_what_a_loop_over_every_design_chooses(fig12):
    names = [i.quantity for i in fig12.instruments]
    for n, chosen in fig12.designs.items():
        every = [fig12.evaluate(v, q) for v in itertools.combinations(fig12.candidates, n)
                 for k in range(1, len(names) + 1) for q in itertools.combinations(names, k)]
        best = min(d.worst_sd["film_thickness"] for d in every)
        near = [d for d in every if d.worst_sd["film_thickness"] <= (1 + DESIGN_TOLERANCE) * best]
        fewest = min(len(d.quantities) for d in near)
        pick = min((d for d in near if len(d.quantities) == fewest),
                   key=lambda d: (d.worst_sd["film_thickness"], d.worst_sd["film_youngs_modulus"]))
        assert (chosen.velocities, chosen.quantities) == (pick.velocities, pick.quantities)
        assert chosen.worst_sd == pytest.approx(pick.worst_sd, rel=1e-12)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_an_added_impact_never_increases_the_criterion(fig12, data):
    k = len(fig12.candidates)
    chosen = data.draw(st.lists(st.integers(0, k - 1), min_size=2, max_size=k - 1, unique=True))
    extra = data.draw(st.sampled_from([i for i in range(k) if i not in chosen]))
    names = [i.quantity for i in fig12.instruments]
    quantities = data.draw(st.lists(st.sampled_from(names), min_size=1, unique=True))
    before = fig12.evaluate([fig12.candidates[i] for i in chosen], quantities)
    after = fig12.evaluate([fig12.candidates[i] for i in chosen + [extra]], quantities)
    for u in BOTH:
        if math.isfinite(before.worst_sd[u]):
            assert after.worst_sd[u] <= before.worst_sd[u] * (1 + 1e-12)
        assert after.centre_sd[u] <= before.centre_sd[u] * (1 + 1e-12) or not math.isfinite(before.centre_sd[u])


def test_the_recommended_design_is_the_fewest_impacts_near_the_best(fig12):
    # Against its definition, read from the chosen designs: within RECOMMEND_TOLERANCE of the best worst sd of
    # ln 2h1, and every design of fewer impacts outside it
    from coatimpact.analytic.design import RECOMMEND_TOLERANCE
    rec = fig12.recommended
    sd = {n: d.worst_sd["film_thickness"] for n, d in fig12.designs.items()}
    limit = (1 + RECOMMEND_TOLERANCE) * min(sd.values())
    assert sd[rec.impacts] <= limit and all(v > limit for n, v in sd.items() if n < rec.impacts)
    assert fig12.as_dict()["recommended"] == rec.impacts


def test_the_best_pair_is_a_hertz_impact_and_a_deep_one(fig12):
    v_cr = fig12.critical_velocity
    assert v_cr == pytest.approx(0.858, rel=1e-3)                    # Eq. (61) at the Fig. 12 film
    slow, fast = fig12.design(2).velocities
    assert slow < v_cr < fast
    # one impact cannot tell 2h1 from E1 nearly as well: the pair narrows the worst sd of ln 2h1 by > 3x
    assert fig12.design(2).worst_sd["film_thickness"] < np.nanmin(fig12.single_impact) / 3
    assert 17.16 not in [round(v, 2) for v in fig12.candidates] and any("dropped" in n for n in fig12.notes)


BAD = [
    (lambda: Prior((2 * H, H), (E / 2, 2 * E)), "film_thickness"),
    (lambda: Prior((H, 2 * H), (-1.0, 2 * E)), "film_youngs_modulus"),
    (lambda: Prior((H, 2 * H), (E, 2 * E), samples=0), "samples"),
    (lambda: Instrument("max_depth", 0.0), "sd"),
    (lambda: Instrument("speed", 0.01), "quantity"),
    (lambda: check_instruments([Instrument("restitution", 0.01, False)] * 2), "instruments"),
    (lambda: DesignOptions(impacts=(1, 2)), "impacts"),
    (lambda: DesignOptions(velocity_span=(2.0, 1.0)), "velocity_span"),
    (lambda: DesignOptions(velocities=(1.0, -2.0)), "velocities"),
    (lambda: DesignOptions(model="hertz"), "model"),
    (lambda: design_experiment(CASE, Prior((1e-3, 2e-3), (E / 2, E))), "film_thickness.*valid range"),
    (lambda: design_experiment(CASE, Prior((H, 2 * H), (E / 10, E))), "film_youngs_modulus.*valid range"),
    (lambda: design_experiment(CASE, PRIOR, options=DesignOptions(impacts=(3,), velocities=(1.0, 2.0))), "impacts"),
    (lambda: measurements_for({1.0: {"restitution": 0.6}}, DEFAULT_INSTRUMENTS), "velocity_values"),
]


@pytest.mark.parametrize("call, name", BAD)
def test_a_bad_input_names_its_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()


# --- the command line ---------------------------------------------------------------------------------------------

def test_the_command_prints_a_table_json_and_a_plot_and_refuses_a_bad_range(capsys, tmp_path):
    from coatimpact.cli import main
    base = ["design", "--preset", "fig12", "--velocity-count", "4", "--prior-samples", "1", "--impacts", "2", "3"]
    png = tmp_path / "design.png"
    assert main(base + ["--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "worst sd ln 2h1" in out and f"wrote {png}" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(base + ["--instrument", "max_depth", "0.01", "--instrument", "restitution", "0.01", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [d["impacts"] for d in out["designs"]] == [2, 3]
    assert {i["quantity"]: i["relative"] for i in out["instruments"]} == {"max_depth": True, "restitution": False}
    assert all(0 < d["worst_log_sd"]["film_thickness"] < 1 for d in out["designs"])
    assert main(base + ["--film-thickness-range", "1e-3", "2e-3"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("coatimpact: error: design: --film-thickness-range") and err.count("\n") == 1

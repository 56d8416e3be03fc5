"""The chain static law -> theory -> impact (verification.chain).

- The two static depth definitions (sphere minus fixed bottom; Zener's sphere minus plate midplane, Eq. 4) must
  agree on a rigid plate (E2/E1 = 1e4), where the plate does not compress: to 1e-3.
- With no plate model to be wrong (a film on a fixed, rigid base), the impact FEM must match the ODE run with OUR
  static gamma (same kinematics, nodal contact, element size): the 'plate-model error' must vanish up to what a
  constant gamma leaves (gamma(delta) varies with depth; gamma is read at delta/2h1 = 0.4 and d_m/2h1 = 0.33 here),
  i.e. within 1.5 % for d_m and t_t, whereas the paper's gamma is off by more there (the contact-law error).
The restitution is not compared: Zener's alpha (Eq. 7) of the nominal 2h2 = 0.6 mm plate is not zero, the FEM's
fixed base is.
"""

import pytest

pytestmark = pytest.mark.fem


def test_depth_definitions_agree_on_a_rigid_plate():
    from coatimpact.calibration.cases import static_case
    from coatimpact.fem.static import StaticSettings
    from coatimpact.runs.solve import run_indentation
    r = run_indentation(static_case(1e4, 9), StaticSettings(contact_size=4e-5, load_steps=4))
    assert abs(r.gamma_midplane[-1] / r.gamma_final - 1) < 1e-3
    # and they differ on a real plate (the definition matters): (18, 9) with the calibration's plate
    r18 = run_indentation(static_case(18, 9), StaticSettings(contact_size=4e-5, load_steps=4))
    assert r18.gamma_midplane[-1] / r18.gamma_final - 1 > 0.02


def test_plate_model_error_vanishes_on_a_rigid_base():
    from coatimpact.analytic.case import table_a1_case
    from coatimpact.fem.dynamic import DynamicSettings
    from coatimpact.runs.solve import run_impact, run_indentation
    from coatimpact.verification import chain
    rigid = table_a1_case(0.3e-3, 20.0).with_(plate_youngs_modulus=4e13)
    s = DynamicSettings(contact_size=4e-5, steps_per_contact=100, fixed_bottom=True, outer_radius=4e-3)
    static_settings = chain.static_settings(s)
    assert (static_settings.kinematics, static_settings.gap, static_settings.contact, static_settings.contact_size,
            static_settings.penalty_factor) == (s.kinematics, s.gap, "nodal", s.contact_size, s.penalty_factor)
    run = run_impact(rigid, s)
    static = run_indentation(chain.static_case(rigid), static_settings)
    c = chain.split_errors(rigid, static, run.scalars)
    for q in ("d_m", "t_t"):
        assert abs(c["rows"][q]["plate_model"]) < 0.015, (q, c["rows"][q])
    assert abs(c["rows"]["d_m"]["contact_law"]) > abs(c["rows"]["d_m"]["plate_model"])

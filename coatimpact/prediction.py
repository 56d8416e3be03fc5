"""`coatimpact.predict(case)`: the model's answer as an object with named attributes.

`analytic.model.predict` returns a dict with both models (deep, Eq. 2 / Eq. 15; shallow, Hertz / Eq. 10);
`Prediction` wraps it. Its attributes are those of the model that applies (`regime`: deep when V0 > V_cr,
Eq. 61), from the model's ODE solution (the fits of Eqs. 23, 36, 55 are in `fits`); `deep` and `shallow`
hold both models' full rows. SI units throughout.
"""
from __future__ import annotations

from dataclasses import dataclass

from .analytic.case import CoatedPlateCase
from .analytic.model import predict as _predict
from .analytic.validity import UNIFIED_MODELS


@dataclass(frozen=True)
class Prediction:
    case: CoatedPlateCase
    data: dict

    @property
    def regime(self) -> str:
        """'deep' (V0 > V_cr, Eq. 61) or 'shallow'."""
        return self.data["regime"]

    @property
    def regime_reason(self) -> str:
        """Why the regime's model applies: V0 against V_cr (Eq. 61) and d_m against delta_cr (Eqs. 58, 59).
        Where no model applies, `predict` raises a ValidityError with the reason instead (analytic.validity)."""
        return self.data["regime_reason"]

    @property
    def applicable(self) -> dict:
        """The row of the model that applies (dissipation factor, T, and the ODE and fit values); with
        model="unified" or "unified-zener", that model's row."""
        used = self.data.get("validity_model")
        if used in UNIFIED_MODELS and self.data.get(used) is not None:
            return self.data[used]
        return self.data[self.regime]

    @property
    def deep(self) -> dict:
        return self.data["deep"]

    @property
    def shallow(self) -> dict:
        return self.data["shallow"]

    @property
    def unified(self) -> dict | None:
        """The unified model's row (one contact law from Hertz to Eq. 2 on the plate's own response, with the
        compliance split; no regime switch; analytic.unified_plate), or None when no law file exists or its solver
        fails.
        `predict(case, model="unified")` checks its validity range."""
        return self.data.get("unified")

    @property
    def unified_zener(self) -> dict | None:
        """The same law in Zener's Eq. (4) (analytic.unified), or None; `predict(case, model="unified-zener")`."""
        return self.data.get("unified-zener")

    @property
    def recommendation(self) -> dict | None:
        """The model recommended for the case and why (analytic.recommend.recommend: 'model', its worst
        |d_m error| against the FEM at the nearest validated points, 'reason', 'extrapolated', ...), or None when
        there is no table of the models' FEM errors (data['recommendation_error'] says why)."""
        return self.data.get("recommendation")

    @property
    def dissipation_factor(self) -> float:
        """lambda of Eq. (19) (deep) or its Zener counterpart (shallow) [-]."""
        return self.applicable["lam"]

    @property
    def restitution(self) -> float:
        """Coefficient of restitution e [-] (ODE of the model that applies)."""
        return self.applicable["restitution_ode"]

    @property
    def max_depth(self) -> float:
        """Maximum indentation depth d_m [m]."""
        return self.applicable["max_depth_ode"]

    @property
    def max_force(self) -> float:
        """Maximum contact force F_m [N]."""
        return self.applicable["max_force_ode"]

    @property
    def contact_duration(self) -> float:
        """Contact duration t_t [s]."""
        return self.applicable["contact_duration_ode"]

    @property
    def fits(self) -> dict:
        """The closed fits of the model that applies: d_m (Eq. 23), t_t (Eq. 36), e (Eq. 55) or Table 1 (shallow)."""
        a = self.applicable
        return dict(max_depth=a["max_depth_fit"], max_force=a["max_force_fit"],
                    contact_duration=a["contact_duration_fit"], restitution=a["restitution_fit"])

    @property
    def critical_velocity(self) -> float:
        """V_cr of Eq. (61) [m/s]."""
        return self.data["critical_velocity"]

    @property
    def gamma(self) -> float:
        """gamma of Eq. (2) (Eqs. 63, 64 unless the case overrides it) [-]."""
        return self.data["gamma"]

    @property
    def validity(self) -> list:
        """The validity findings (analytic.validity.ValidityWarning) of the model used."""
        return self.data["validity"]


def predict(case: CoatedPlateCase, strict: bool = False, model: str = "auto",
            film_model: str | None = None) -> Prediction:
    """The model's answer for `case` (analytic.model.predict): validity warnings are issued with
    warnings.warn, or raise with strict=True. film_model: '<kinematics>/<gap>' of the unified law (e.g.
    'neo-hookean/sphere', finite strain; default small/paraboloid)."""
    return Prediction(case, _predict(case, strict=strict, model=model, film_model=film_model))

"""Compatibility names of the former `fem.axisym` (now `fem.elasticity` and `fem.contact`)."""
from .contact import GAPS, penetration, ufl_penetration  # noqa: F401
from .elasticity import (KINEMATICS, TWO_PI, artanh_ratio_series, deformation_gradient, energy_density,  # noqa: F401
                         lame, small_strain)

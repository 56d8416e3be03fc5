"""Settings shared by the static and the dynamic solver, validated once.

`ModelSettings` holds the model (kinematics, contact gap), the discretisation shared by both
solvers (element degree, contact element size, penalty) and the step solver choice:
- "schur": contact condensed onto the contact DOFs, linear solid (small strain + paraboloid gap),
  one factorisation per run;
- "condensed": the same condensation for any model (`fem.condensed`): the bulk tangent is frozen
  and refreshed when the iteration slows (rate > `tangent_refresh_rate`), the contact exact;
- the reference path of each solver, the full Newton iteration with the exact tangent
  ("snes" static, "newton" dynamic);
- "auto": "schur" where it applies, else "condensed".
All converge to the same discrete solution (same residual, same acceptance test); the tests of
`tests/test_fem_core.py` compare them.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import ClassVar

from .contact import GAPS
from .elasticity import KINEMATICS
from .film_models import film_model


@dataclass(frozen=True)
class ModelSettings:
    kinematics: str = "small"          # fem.film_models.FILM_MODELS: "small", "neo-hookean", "hencky", "abaqus-nlgeom", "neo-hookean-abaqus"
    gap: str = "paraboloid"            # "paraboloid" (vertical gap) or "sphere" (exact distance), fem.contact
    degree: int = 2                    # Lagrange degree of the displacement
    solver: str = "auto"               # see the module docstring
    contact_size: float | None = None  # element size in the contact zone [m]; None: the solver's default
    growth: float = 0.3                # mesh size growth per unit distance from the fine zone
    penalty_factor: float = 100.0      # k = penalty_factor * E1' / contact_size  [Pa/m]
    quadrature_degree: int = 4
    tangent_refresh_rate: float = 0.05  # condensed: refactorise the bulk tangent when ||R_k+1|| > rate ||R_k||
    friction: float = 0.0              # Coulomb coefficient mu of the nodal tangential penalty (fem.friction;
                                       # the paper's Abaqus runs: 0.01); static: needs contact="nodal"
    friction_elastic_slip: float = 0.005  # Abaqus's allowable elastic slip / contact element size (its default)

    REFERENCE: ClassVar[str] = "newton"

    @classmethod
    def solvers(cls) -> tuple:
        return ("auto", "schur", "condensed", cls.REFERENCE)

    def __post_init__(self):
        if self.kinematics not in KINEMATICS:
            raise ValueError(f"kinematics must be one of {KINEMATICS}, got {self.kinematics!r}")
        if self.gap not in GAPS:
            raise ValueError(f"gap must be one of {GAPS}, got {self.gap!r}")
        if self.degree not in (1, 2, 3):
            raise ValueError(f"degree must be 1, 2 or 3, got {self.degree}")
        solvers = self.solvers()
        if self.solver not in solvers:
            raise ValueError(f"solver must be one of {', '.join(repr(s) for s in solvers)}, got {self.solver!r}")
        if self.solver == "schur" and (self.kinematics, self.gap) != ("small", "paraboloid"):
            raise ValueError("solver 'schur' needs kinematics='small' and gap='paraboloid' (a linear solid); "
                             "'condensed' is the same method for any model")
        if not self.penalty_factor > 0:
            raise ValueError(f"penalty_factor must be > 0, got {self.penalty_factor}")
        if self.contact_size is not None and not self.contact_size > 0:
            raise ValueError(f"contact_size must be > 0 or None, got {self.contact_size}")
        if not 0 < self.tangent_refresh_rate < 1:
            raise ValueError(f"tangent_refresh_rate must lie in (0, 1), got {self.tangent_refresh_rate}")
        if not self.friction >= 0:
            raise ValueError(f"friction (Coulomb coefficient) must be >= 0, got {self.friction}")
        if not self.friction_elastic_slip > 0:
            raise ValueError(f"friction_elastic_slip must be > 0, got {self.friction_elastic_slip}")

    @property
    def step_solver(self) -> str:
        """The solver "auto" resolves to: "schur" (small strain + paraboloid), else "condensed"."""
        if self.solver != "auto":
            return self.solver
        return "schur" if (self.kinematics, self.gap) == ("small", "paraboloid") else "condensed"

    @property
    def use_schur(self) -> bool:
        return self.step_solver == "schur"

    @property
    def finite_strain(self) -> bool:
        return film_model(self.kinematics).finite_strain

    def as_dict(self):
        return asdict(self)

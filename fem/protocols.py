"""What the step solvers need of their step equations and of the contact (typing.Protocol), and one tolerance type.

The condensed Newton (`fem.condensed`: `CondensedStep`, `solve_contact`) and the step solvers of `fem.static` and
`fem.dynamic` use only the members declared here:
- `StepEquations`: the step's bulk part G(U), its load and tangent, the sphere's equation (an impact), and the
  remainder guess of a time step (`fem.static.StaticEquations`, `fem.dynamic.ImpactEquations`);
- `ContactModel`: the contact on the contact DOFs C (`fem.contact.GaussContact`, `fem.contact.NodalContact`,
  `fem.friction.FrictionalNodalContact`); `NodalContactModel` adds what the impact solver and the field writer use
  of the nodal ones;
- `ContactTangent`: df/du_C of a `ContactEval` (`fem.contact.NodalTangent`, `fem.contact.SparseTangent`);
- `Tolerance`: a step's acceptance ||R|| <= max(relative ||R_0||, absolute) [N].
The classes satisfy the Protocols structurally (tests/test_step_protocols.py checks each with isinstance).
"""
from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


class Tolerance(float):
    """A step's acceptance ||R|| <= max(relative ||R_0||, absolute) [N], R_0 the residual of the step's start:
    PETSc SNES's test with snes_rtol = relative, snes_atol = absolute. As a number it is its absolute part [N], so an
    absolute tolerance (relative = 0) is the number it stands for; the step solvers take `value(||R_0||)`.
    Immutable."""
    __slots__ = ("relative",)

    def __new__(cls, absolute: float, relative: float = 0.0):
        tol = super().__new__(cls, absolute)
        object.__setattr__(tol, "relative", float(relative))
        return tol

    def __setattr__(self, name, value):
        raise AttributeError(f"a Tolerance is immutable (cannot set {name})")

    def __reduce__(self):
        return Tolerance, (self.absolute, self.relative)

    def __repr__(self) -> str:
        return f"Tolerance(absolute={self.absolute!r}, relative={self.relative!r})"

    def __eq__(self, other) -> bool:
        """The same parts; an absolute tolerance also equals its number."""
        relative = other.relative if isinstance(other, Tolerance) else 0.0
        return float.__eq__(self, other) is True and self.relative == relative

    def __ne__(self, other) -> bool:
        return not self == other

    __hash__ = float.__hash__

    @property
    def absolute(self) -> float:
        return float(self)

    def value(self, first_norm: float | None = None) -> float:
        """The tolerance [N] of a step whose start has the residual norm first_norm [N]. None: no start residual
        (the single update of a linear bulk), which an absolute tolerance only can serve (else ValueError)."""
        if not self.relative:
            return self.absolute
        if first_norm is None:
            raise ValueError(f"a relative tolerance ({self.describe()}) needs the start's residual")
        return max(self.relative * first_norm, self.absolute)

    def describe(self) -> str:
        """The tolerance as an error message states it."""
        if self.relative:
            return f"max({self.relative:g} x initial residual, {self.absolute:.3e} N)"
        return f"{self.absolute:.3e} N"


@runtime_checkable
class ContactTangent(Protocol):
    """df/du_C [N/m] of one contact evaluation."""

    def right(self, S: np.ndarray) -> np.ndarray:
        """S K (dense)."""

    def csr(self):
        """K as a scipy CSR matrix."""

    def active_blocks(self, fs: np.ndarray | None):
        """(a, diag_a, off_a, partner_a): the DOFs a where K or fs is nonzero (both DOFs of a node) and K's nodal
        blocks there, partner_a as positions in a; None for a tangent without nodal blocks."""


@runtime_checkable
class ContactModel(Protocol):
    """The penalty contact with the sphere on the contact DOFs C (`fem.contact`)."""
    kind: str          # "gauss" (Gauss-point integral, UFL) or "nodal" (lumped at the top nodes)
    symmetric: bool    # K symmetric: the condensed contact equations have an energy to search on (no friction)

    def evaluate(self, w: np.ndarray, s: float, tangent: bool = True):
        """The `fem.contact.ContactEval` of the C-vector w at sphere depth s."""

    def convexified(self, ev):
        """ev with the tangent's convex part only (Gauss-Newton), or None where the contact has none."""

    def sphere_force(self, U: np.ndarray, s: float) -> float:
        """F = dPi_c/ds [N] of the full DOF vector U at depth s."""

    def reaches_zone_edge(self, U: np.ndarray, s: float) -> bool:
        """The contact of U at depth s reaches the edge of the fine zone (its last node, or a DOF outside C)."""

    def commit(self, w: np.ndarray, s: float):
        """Store the accepted state (w, s) as the history of the next step (friction); None without a history."""


@runtime_checkable
class NodalContactModel(ContactModel, Protocol):
    """A contact lumped at the top nodes of the fine zone (`fem.contact.NodalContact`, friction)."""
    dofs: object       # fem.contact.ContactDofs: the contact DOFs C and the zone's top nodes

    def radius_of(self, p: np.ndarray) -> float:
        """The contact radius [m] of the nodal penetrations p."""

    def field_penetration(self, U: np.ndarray, s: float) -> np.ndarray:
        """The nodal penetrations p [m] of the zone's top nodes for the full DOF vector U at depth s."""


@runtime_checkable
class StepEquations(Protocol):
    """One step's equations in the form of `fem.condensed`: R_u = G(U) + c P^T f(P U, s), and with an unknown sphere
    R_s = m_b (s - s_pred) + c F - alpha F_n (`sphere`, a `fem.condensed.SphereEquation`; None: s prescribed)."""
    c: float                 # the contact's factor: 1 (static), 1 + alpha (HHT)
    sphere: object           # SphereEquation or None
    linear: bool             # G is affine in U: one update solves the step
    start_from_bulk: bool    # the first contact solve starts from the bulk's prediction y_C (an impact step)

    def bulk_residual(self, U: np.ndarray) -> np.ndarray:
        """G(U), Dirichlet rows 0 [N]."""

    def bulk_load(self) -> np.ndarray | None:
        """b of a linear bulk G(U) = A U - b (None: b = 0)."""

    def tangent(self, U: np.ndarray, A=None):
        """dG/dU at U as a PETSc matrix (into A if given): what `fem.condensed.FrozenTangent` factorises."""

    def remainder_guess(self, tangent) -> np.ndarray | None:
        """The frozen bulk model's remainder predicted for this step's first update, or None (no prediction)."""

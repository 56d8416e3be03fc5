"""Coulomb friction of the top surface on the rigid sphere: a nodal tangential penalty with a stick/slip return map.

The paper's Abaqus runs set tangential penalty friction with mu = 0.01 (Appendix A1). This adds
it to the nodal lumped contact (`fem.contact.NodalContact`) of the static indentation, which is incremental in the
load steps: the friction state of each top node is carried from one converged load step to the next.

The tangential law is Abaqus's penalty friction (the paper: "the tangential behavior is set as penalty, and the
friction coefficient is 0.01", Appendix A1), whose stiffness is set so that the shear reaches mu p at the allowable
elastic slip gamma_c = 0.005 x the characteristic contact face length (Abaqus's default fraction; here the contact
element size), i.e. k_t = mu p / gamma_c. Per top node i (weight w_i = int phi_i 2 pi r ds, normal penalty k,
normal force f_N = k w_i <p_i>):
- the tangent t_i of the sphere in the (r, z) plane, t = (n_W, -n_X) with n the unit gradient of the penetration
  p(X, W) (`fem.contact.penetration`; small strain: the vertical gap, n = e_z, t = e_r), taken at the node's
  last converged state and held fixed during the step (its rotation over a load step is O(d delta / a); with
  mu = 0.01 the friction force is 1 % of the normal one, so the error is second order);
- the relative tangential displacement of the node against the sphere (a rigid body translating by the depth s
  along -z: relative motion (du_r, du_z + ds) = (dX, dW)), g_i = t_i . ((u_r, W) - (u_r, W)_n) + e_i, with
  e_i in [-gamma_c, gamma_c] the elastic slip at the last converged step n (the history);
- the return map (backward Euler, Coulomb): f_T = mu f_N clip(g_i / gamma_c, -1, 1): stick |g_i| <= gamma_c
  (f_T = (mu f_N / gamma_c) g_i, the penalty spring), slip otherwise (f_T = mu f_N sign g_i, the elastic slip
  returns to +-gamma_c). A node out of contact (f_N = 0) carries no force and forgets its elastic slip.
The node's residual contribution is the normal one plus f_T t_i (in stick the derivative of the spring energy
(k_t w_i/2) g^2, so the signs follow the normal penalty's: f is dPi/du, the force on the sphere is F = the sum of
the nodes' z components, since W = u_z + s). The consistent tangent, d f_T/du = mu clip(g/gamma_c) k w_i H(p) grad p
+ [stick] (mu f_N / gamma_c) t_i, is not symmetric: the condensed contact Newton (`fem.condensed.solve_contact`)
has no energy to descend on and searches on its residual norm instead (`symmetric = False`).
`commit(w, s)` stores the state of an accepted load step (e_i, the position, t_i); until then the history is that
of the last accepted step, so a halved (failed) step leaves it unchanged.

Scope: the static solver with `StaticSettings(friction=mu, contact="nodal")` and the condensed step solvers
("schur", "condensed"); PETSc SNES (Gauss-point contact in UFL) and the impact solver do not carry it.
"""
from __future__ import annotations

import numpy as np

from .contact import ContactEval, LumpedContact, NodalContact, NodalTangent


class FrictionalNodalContact(LumpedContact):
    """`NodalContact` plus the nodal Coulomb friction of the module docstring, on the same contact DOFs.

    The contact DOFs must hold u_r of the top nodes (ContactDofs(..., finite=True) also for small strain: the
    tangential force of the vertical gap is radial)."""
    symmetric = False

    def __init__(self, base: NodalContact, mu: float, elastic_slip: float):
        """mu: Coulomb coefficient; elastic_slip: gamma_c [m], the elastic slip at which the shear reaches mu p."""
        if not mu >= 0:
            raise ValueError(f"friction coefficient must be >= 0, got {mu}")
        if not elastic_slip > 0:
            raise ValueError(f"elastic slip must be > 0 [m], got {elastic_slip}")
        if base.dofs is None or not np.any(base.dofs.comp == 0):
            raise ValueError("friction needs the radial DOFs of the top nodes among the contact DOFs "
                             "(ContactDofs(..., finite=True))")
        self.base, self.mu = base, float(mu)
        self.elastic_slip = float(elastic_slip)
        n = len(base.r)
        self.slip = np.zeros(n)                 # e_i: elastic tangential slip at the last converged step [m]
        self.ur0, self.W0 = np.zeros(n), np.zeros(n)
        self.t = self.tangent_direction(self.ur0, np.zeros(n), 0.0)
        self.commits = 0

    # the NodalContact interface the solvers use
    @property
    def dofs(self):
        return self.base.dofs

    @property
    def r(self):
        return self.base.r

    def contact_radius(self, ur, uz, s) -> float:
        return self.base.contact_radius(ur, uz, s)

    def radius_of(self, p) -> float:
        return self.base.radius_of(p)

    def field_penetration(self, U: np.ndarray, s: float) -> np.ndarray:
        return self.base.field_penetration(U, s)

    def convexified(self, ev: ContactEval) -> None:
        """None: the friction tangent is not symmetric and has no convex part (the condensed contact Newton searches
        on the residual norm, `symmetric = False`)."""
        return None

    def tangent_direction(self, ur, uz, s) -> np.ndarray:
        """(2, n) unit tangents t = (n_W, -n_X) of the sphere at the nodes' state (module docstring)."""
        _, dX, dW = self.base.penetration(ur, uz, s, order=1)
        norm = np.hypot(dX, dW)
        return np.array([dW, -dX]) / norm

    def friction(self, ur, uz, s) -> dict:
        """Per node: f_T, the slip g, the stick mask, f_N and d f_T/d(u_r, W) (module docstring)."""
        p, dX, dW = self.base.penetration(ur, uz, s, order=1)
        kw = self.base.penalty * self.base.weight
        g = self.t[0] * (ur - self.ur0) + self.t[1] * (uz + s - self.W0) + self.slip
        active = p > 0
        fN = kw * np.where(active, p, 0.0)
        phi = np.clip(g / self.elastic_slip, -1.0, 1.0)
        stick = np.abs(g) <= self.elastic_slip
        fT = self.mu * fN * phi
        dN = self.mu * phi * kw * active                  # mu phi d f_N/d(X, W) / grad p
        dg = np.where(stick, self.mu * fN / self.elastic_slip, 0.0)
        dfr = dN * dX + dg * self.t[0]
        dfW = dN * dW + dg * self.t[1]
        return dict(fT=fT, g=g, stick=stick, fN=fN, dfr=dfr, dfW=dfW)

    def evaluate(self, w: np.ndarray, s: float, tangent: bool = True) -> ContactEval:
        """As NodalContact.evaluate, with the friction forces f_T t added (and their tangent)."""
        d = self.base.dofs
        ur, uz = d.node_displacements(w)
        c = self.base.forces(ur, uz, s, tangent)
        fr = self.friction(ur, uz, s)
        tr, tW = self.t
        f_r, f_z = c["fr"] + fr["fT"] * tr, c["fz"] + fr["fT"] * tW
        radial = d.comp == 0
        f = np.where(radial, f_r[d.node], f_z[d.node])
        # the energy of the normal penalty and of the sticking springs (mu f_N/gamma_c) g^2/2 (the merit of the
        # frictionless solve; not used here, symmetric = False)
        energy = c["energy"] + 0.5 * float(np.sum(np.where(fr["stick"], fr["fT"] * fr["g"], 0.0)))
        F = float(np.sum(f_z))
        if not tangent:
            return ContactEval(f=f, K=None, F=F, energy=energy, p=c["p"])
        # node blocks K[a, b] = d f_a / d u_b (a, b in r, z; d/dW = d/du_z): normal part (symmetric) + t_a d f_T/d u_b
        Krr, KrW = c["krr"] + tr * fr["dfr"], c["krz"] + tr * fr["dfW"]
        KWr, KWW = c["krz"] + tW * fr["dfr"], c["kzz"] + tW * fr["dfW"]
        diag = np.where(radial, Krr[d.node], KWW[d.node])
        off = np.where(d.has_partner, np.where(radial, KWr[d.node], KrW[d.node]), 0.0)   # K[partner row, this column]
        fs = np.where(radial, KrW[d.node], KWW[d.node])
        return ContactEval(f=f, K=NodalTangent(diag, d.partner, off), F=F, energy=energy, p=c["p"], fs=fs,
                           Fs=float(np.sum(KWW)), w=w, s=s)

    def commit(self, w: np.ndarray, s: float) -> dict:
        """Store the accepted state (w, s) as the history of the next load step; returns its friction state."""
        ur, uz = self.base.dofs.node_displacements(w)
        fr = self.friction(ur, uz, s)
        self.slip = np.where(fr["fN"] > 0, np.clip(fr["g"], -self.elastic_slip, self.elastic_slip), 0.0)
        self.ur0, self.W0 = ur.copy(), uz + s
        self.t = self.tangent_direction(ur, uz, s)
        self.commits += 1
        return fr

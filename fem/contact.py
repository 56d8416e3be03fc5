"""Frictionless penalty contact of the top surface with the rigid sphere (Appendix A1).

The penetration p of a top-surface point into the sphere is defined once, `penetration`, as a
function of the point's current radius X and of W = u_z + depth (its downward position relative
to the sphere's apex, which sits at z = -depth on the axis); p > 0 inside the sphere:
- "paraboloid": p = W - X^2/(2R) (the vertical gap of the Hertz/Conway analyses);
- "sphere":     p = R - |x - c|, c = (0, R - depth), the exact distance.
Finite strain uses the current radius X = r + u_r, small strain the reference radius X = r.

The penalty energy (k/2) <p>^2 is integrated over the top surface in one of two ways:
- `GaussContact` (UFL): int (k/2) <p>^2 2 pi r ds at Gauss points (the static default);
- `NodalContact` (numpy): sum_i (k/2) w_i <p_i>^2 with the consistent lumped weights
  w_i = int phi_i 2 pi r ds of the top nodes (the dynamic default). Its derivatives come from the
  same `penetration`, evaluated on `Jet`s (value, gradient and Hessian in (X, W)).

Both evaluate to a `ContactEval` on the contact DOFs C (the top-surface u_z, and u_r for finite
strain, of the fine zone; Dirichlet DOFs excluded), which is what the condensed solver
(`fem.condensed`) needs: forces f = dPi_c/du_C, tangent K = df/du_C and, with the sphere as an
unknown (impact), f_s = df/ds and the sphere force F = dPi_c/ds (s: the sphere's depth).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import scipy.sparse as sp

from .forms import compile_form

GAPS = ("paraboloid", "sphere")


def penetration(X, W, R: float, gap: str, sqrt):
    """p(X, W) > 0 where the surface point lies inside the sphere of radius R [m].

    X: current radius of the point, W = u_z + depth; `sqrt` of the caller's algebra (ufl.sqrt, Jet.sqrt)."""
    if gap == "paraboloid":
        return W - X * X / (2 * R)
    if gap == "sphere":
        Z = W - R                      # vertical offset of the point from the sphere's centre
        return R - sqrt(X * X + Z * Z)
    raise ValueError(f"gap must be one of {GAPS}, got {gap!r}")


def ufl_penetration(u, r, depth, R: float, gap: str, finite: bool):
    """(p, dp/d depth) of the displacement field u at the top surface, as UFL expressions."""
    import ufl
    W = ufl.variable(u[1] + depth)
    X = r + u[0] if finite else r
    p = penetration(X, W, R, gap, ufl.sqrt)
    return p, ufl.diff(p, W)


class Jet:
    """Forward differentiation to second order in two variables (X, W), element-wise on arrays.

    v: value (n,); g: gradient (2, n) = (d/dX, d/dW); h: Hessian (3, n) = (d2/dX2, d2/dXdW, d2/dW2), or None
    (first order only). Supports what `penetration` uses: +, -, * (with Jets or constants), / constant, sqrt."""
    __array_ufunc__ = None   # numpy operands defer to Jet's reflected operators

    def __init__(self, v, g, h=None):
        self.v, self.g, self.h = v, g, h

    @staticmethod
    def variables(X, W, active_X: bool = True, order: int = 2) -> tuple["Jet", "Jet"]:
        """X and W as independent variables (X held constant if not active_X)."""
        n = len(X)
        gX, gW = np.zeros((2, n)), np.zeros((2, n))
        gX[0] = 1.0 if active_X else 0.0
        gW[1] = 1.0
        h = (lambda: np.zeros((3, n))) if order == 2 else (lambda: None)
        return Jet(np.asarray(X, float), gX, h()), Jet(np.asarray(W, float), gW, h())

    def __add__(self, o):
        if isinstance(o, Jet):
            return Jet(self.v + o.v, self.g + o.g, None if self.h is None else self.h + o.h)
        return Jet(self.v + o, self.g, self.h)

    __radd__ = __add__

    def __neg__(self):
        return Jet(-self.v, -self.g, None if self.h is None else -self.h)

    def __sub__(self, o):
        return self + (-o)

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        if not isinstance(o, Jet):
            return Jet(self.v * o, self.g * o, None if self.h is None else self.h * o)
        a, b, ag, bg = self.v, o.v, self.g, o.g
        h = None
        if self.h is not None:
            h = self.h * b + a * o.h
            h[0] += 2 * ag[0] * bg[0]
            h[1] += ag[0] * bg[1] + ag[1] * bg[0]
            h[2] += 2 * ag[1] * bg[1]
        return Jet(a * b, ag * b + a * bg, h)

    __rmul__ = __mul__

    def __truediv__(self, c: float):
        return self * (1.0 / c)

    @staticmethod
    def sqrt(a: "Jet") -> "Jet":
        f = np.sqrt(a.v)
        d1 = 0.5 / f
        g = a.g
        h = None
        if a.h is not None:
            d2 = -0.25 / f**3
            h = d1 * a.h
            h[0] += d2 * g[0] * g[0]
            h[1] += d2 * g[0] * g[1]
            h[2] += d2 * g[1] * g[1]
        return Jet(f, d1 * g, h)


class NodalTangent:
    """df/du_C of the nodal contact: per node a 2x2 (finite strain) or 1x1 block, stored as K[j, j] = diag[j] and
    K[partner[j], j] = off[j] (partner[j] = j, off[j] = 0 for a node with one contact DOF)."""

    def __init__(self, diag, partner, off):
        self.diag, self.partner, self.off = diag, partner, off

    def right(self, S: np.ndarray) -> np.ndarray:
        """S K (dense)."""
        return S * self.diag + S[:, self.partner] * self.off

    def active_blocks(self, fs: np.ndarray | None):
        """(a, diag_a, off_a, partner_a): the DOFs a of the nodes where K (or fs, if given) is nonzero, both DOFs of
        each such node, K's entries there and partner_a, the partners' positions in a (`fem.condensed`'s reduced
        Newton direction)."""
        mask = (self.diag != 0) | (self.off != 0)
        if fs is not None:
            mask |= fs != 0
        mask |= mask[self.partner]                 # both DOFs of a node (K couples them)
        a = np.nonzero(mask)[0]
        pos = np.full(len(self.diag), -1)
        pos[a] = np.arange(len(a))
        return a, self.diag[a], self.off[a], pos[self.partner[a]]

    def csr(self) -> sp.csr_matrix:
        n = len(self.diag)
        j = np.arange(n)
        other = self.partner != j
        return sp.csr_matrix((np.r_[self.diag, self.off[other]], (np.r_[j, self.partner[other]], np.r_[j, j[other]])),
                             shape=(n, n))


class SparseTangent:
    """df/du_C as a sparse matrix (Gauss-point contact)."""

    def __init__(self, K: sp.csr_matrix):
        self.K = K

    def right(self, S: np.ndarray) -> np.ndarray:
        return (self.K.T @ S.T).T

    def active_blocks(self, fs: np.ndarray | None):
        """None: a sparse tangent has no nodal blocks (NodalTangent.active_blocks)."""
        return None

    def csr(self) -> sp.csr_matrix:
        return self.K


@dataclass(frozen=True)
class ContactEval:
    """The contact at one state, on the contact DOFs C (see the module docstring)."""
    f: np.ndarray             # dPi_c/du_C [N]
    K: object                 # df/du_C [N/m]: NodalTangent or SparseTangent (fem.protocols.ContactTangent)
    F: float                  # sphere force dPi_c/ds [N]
    energy: float             # Pi_c [J]
    p: np.ndarray | None      # nodal penetrations [m] (NodalContact)
    fs: np.ndarray | None = None   # df/ds [N/m] (NodalContact)
    Fs: float = 0.0                # dF/ds [N/m]
    w: np.ndarray | None = None    # the state evaluated
    s: float | None = None


class ContactDofs:
    """The contact DOFs C of the top nodes: `dofs[j]` is component `comp[j]` (0: u_r, 1: u_z) of node `node[j]`."""

    def __init__(self, node_dofs: np.ndarray, finite: bool, bc_dofs: np.ndarray):
        """node_dofs: (n, 2) global (u_r, u_z) DOFs of the top nodes of the fine zone, sorted by radius."""
        comps = (0, 1) if finite else (1,)
        fixed = set(np.asarray(bc_dofs).tolist())
        pairs = [(i, c) for i in range(len(node_dofs)) for c in comps if node_dofs[i, c] not in fixed]
        self.node_dofs = node_dofs
        self.node = np.array([i for i, _ in pairs], dtype=np.int64)
        self.comp = np.array([c for _, c in pairs], dtype=np.int64)
        self.dofs = node_dofs[self.node, self.comp].astype(np.int32)
        same = (self.node[:, None] == self.node[None, :]) & ~np.eye(len(self.node), dtype=bool)
        self.partner = (np.where(same.any(axis=1), same.argmax(axis=1), np.arange(len(self.node)))   # same node
                        if len(self.node) else np.zeros(0, dtype=np.int64))   # none (a rank without contact nodes)
        self.has_partner = self.partner != np.arange(len(self.node))

    def __len__(self):
        return len(self.dofs)

    def node_displacements(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u_r, u_z) per node from the C-vector w (components not in C, i.e. Dirichlet ones, are 0)."""
        n = len(self.node_dofs)
        ur, uz = np.zeros(n), np.zeros(n)
        r, z = self.comp == 0, self.comp == 1
        ur[self.node[r]] = w[r]
        uz[self.node[z]] = w[z]
        return ur, uz

    def of_field(self, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u_r, u_z) of all top nodes of the zone from the full DOF vector U."""
        return U[self.node_dofs[:, 0]], U[self.node_dofs[:, 1]]


class LumpedContact:
    """What the solvers ask of a contact lumped at the top nodes (`fem.protocols.NodalContactModel`), from its
    `evaluate` and `dofs`: `NodalContact` and `fem.friction.FrictionalNodalContact`."""
    kind: ClassVar[str] = "nodal"
    symmetric: ClassVar[bool] = True

    def sphere_force(self, U: np.ndarray, s: float) -> float:
        """F = dPi_c/ds [N] of the full DOF vector U at depth s."""
        return self.evaluate(U[self.dofs.dofs], s, tangent=False).F

    def reaches_zone_edge(self, U: np.ndarray, s: float) -> bool:
        """The last top node of the zone penetrates."""
        return bool(self.evaluate(U[self.dofs.dofs], s, tangent=False).p[-1] > 0)

    def commit(self, w: np.ndarray, s: float) -> None:
        """No history to store (a frictionless contact)."""
        return None


@dataclass
class NodalContact(LumpedContact):
    """Nodal lumped penalty: sum_i (k/2) w_i <p_i>^2 over the top nodes (module docstring).

    The penalty energy depends on u_z and the sphere depth s only through W = u_z + s, so d/ds = d/du_z."""
    r: np.ndarray            # reference radius of the top nodes [m]
    weight: np.ndarray       # w_i [m^2]
    sphere_radius: float
    penalty: float           # k [Pa/m]
    gap: str                 # "paraboloid" | "sphere"
    finite: bool             # use the current radius r + u_r
    dofs: ContactDofs | None = None

    def penetration(self, ur, uz, s, order: int = 2):
        """p, dp/du_r, dp/du_z (= dp/ds) and (order 2) the Hessian entries (rr, rz, zz) per node."""
        if self.gap == "paraboloid" and not self.finite:
            # p = W - r^2/(2R) is linear in W (X = r fixed): `penetration` on arrays, without Jets (to round-off)
            p = penetration(self.r, uz + s, self.sphere_radius, self.gap, np.sqrt)
            zero, one = np.zeros_like(p), np.ones_like(p)
            return (p, zero, one) + ((zero, zero, zero) if order == 2 else ())
        X, W = Jet.variables(self.r + ur if self.finite else self.r, uz + s, active_X=self.finite, order=order)
        p = penetration(X, W, self.sphere_radius, self.gap, Jet.sqrt)
        return (p.v, *p.g) + ((*p.h,) if order == 2 else ())

    def forces(self, ur, uz, s, tangent: bool = True) -> dict:
        """Residual contributions f_r, f_z (= dPi/du) per node, the sphere force F = dPi/ds, the penalty energy,
        and (tangent) the consistent tangent blocks (rr, rz, zz) per node."""
        out = self.penetration(ur, uz, s, order=2 if tangent else 1)
        p, dr, dz = out[:3]
        act = p > 0
        pp = np.where(act, p, 0.0)
        kw = self.penalty * self.weight
        c = dict(p=p, active=act, fr=kw * pp * dr, fz=kw * pp * dz, F=float(np.sum(kw * pp * dz)),
                 energy=0.5 * float(np.sum(kw * pp**2)))
        if tangent:
            hrr, hrz, hzz = out[3:]
            H = act.astype(float)
            c.update(krr=kw * (H * dr * dr + pp * hrr), krz=kw * (H * dr * dz + pp * hrz),
                     kzz=kw * (H * dz * dz + pp * hzz))
        return c

    def evaluate(self, w: np.ndarray, s: float, tangent: bool = True) -> ContactEval:
        """The contact (ContactEval) of the C-vector w at sphere depth s (without K, f_s if not `tangent`)."""
        d = self.dofs
        c = self.forces(*d.node_displacements(w), s, tangent)
        radial = d.comp == 0
        f = np.where(radial, c["fr"][d.node], c["fz"][d.node])
        if not tangent:
            return ContactEval(f=f, K=None, F=c["F"], energy=c["energy"], p=c["p"])
        return self._with_tangent(c, f, c["krr"], c["krz"], c["kzz"], w, s)

    def _with_tangent(self, c, f, krr, krz, kzz, w, s) -> ContactEval:
        d = self.dofs
        radial = d.comp == 0
        K = NodalTangent(np.where(radial, krr[d.node], kzz[d.node]), d.partner,
                         np.where(d.has_partner, krz[d.node], 0.0))
        fs = np.where(radial, krz[d.node], kzz[d.node])
        return ContactEval(f=f, K=K, F=c["F"], energy=c["energy"], p=c["p"], fs=fs, Fs=float(np.sum(kzz)), w=w, s=s)

    def convexified(self, ev: ContactEval) -> ContactEval:
        """ev with the tangent's convex part only, k w_i H(p_i) dp_i dp_i^T (Gauss-Newton: no <p> d2p terms)."""
        ur, uz = self.dofs.node_displacements(ev.w)
        p, dr, dz = self.penetration(ur, uz, ev.s, order=1)
        kw = self.penalty * self.weight * (p > 0)
        c = dict(F=ev.F, energy=ev.energy, p=ev.p)
        return self._with_tangent(c, ev.f, kw * dr * dr, kw * dr * dz, kw * dz * dz, ev.w, ev.s)

    def contact_radius(self, ur, uz, s) -> float:
        """Radius where the nodal penetration changes sign (linear interpolation between nodes) [m]."""
        return self.radius_of(self.penetration(ur, uz, s, order=1)[0])

    def field_penetration(self, U: np.ndarray, s: float) -> np.ndarray:
        """The penetrations p [m] of the zone's top nodes for the full DOF vector U at depth s."""
        return self.penetration(*self.dofs.of_field(U), s, order=1)[0]

    def radius_of(self, p: np.ndarray) -> float:
        """The contact radius of the nodal penetrations p."""
        order = np.argsort(self.r)
        rr, pp = self.r[order], p[order]
        inside = np.nonzero(pp > 0)[0]
        if inside.size == 0:
            return 0.0
        j = inside.max()
        if j + 1 < len(rr):
            return float(rr[j] + (rr[j + 1] - rr[j]) * pp[j] / (pp[j] - pp[j + 1]))
        return float(rr[j])


class GaussContact:
    """Penalty integral int (k/2) <p>^2 2 pi r ds(TOP) at Gauss points (UFL forms on the problem's space)."""
    kind: ClassVar[str] = "gauss"
    symmetric: ClassVar[bool] = True

    def __init__(self, problem, depth, penalty: float, sphere_radius: float, gap: str, finite: bool,
                 quadrature_degree: int, dofs: ContactDofs | None = None):
        import ufl
        from dolfinx import fem
        from dolfinx.fem import petsc as fpetsc
        from coatimpact.meshing.coated_plate import TOP
        from .elasticity import TWO_PI
        self.problem, self.depth, self.dofs = problem, depth, dofs
        if dofs is not None:    # the top-surface DOFs outside C that the facet integral sees (`reaches_zone_edge`)
            outside = np.setdiff1d(problem.top.node_dofs[:, (0, 1) if finite else (1,)].ravel(), dofs.dofs)
            self.outside = np.setdiff1d(outside, problem.bc_dofs)
        u, r = problem.u, problem.r
        ds = ufl.Measure("ds", domain=problem.mesh, subdomain_data=problem.facet_tags,
                         metadata={"quadrature_degree": quadrature_degree})
        self.kc = fem.Constant(problem.mesh, float(penalty))
        p, dp_ddepth = ufl_penetration(u, r, depth, sphere_radius, gap, finite)
        pp = ufl.conditional(ufl.gt(p, 0), p, 0)
        self.energy = TWO_PI * 0.5 * self.kc * pp**2 * r * ds(TOP)
        self.residual = ufl.derivative(self.energy, u, problem.v)          # R_c
        self.tangent = ufl.derivative(self.residual, u, problem.du)
        self.force_form = compile_form(TWO_PI * self.kc * pp * dp_ddepth * r * ds(TOP), "contact force")
        self.energy_form = compile_form(self.energy, "contact energy")
        self.residual_form = compile_form(self.residual, "contact residual")
        self.tangent_form = compile_form(self.tangent, "contact tangent")
        self._fpetsc = fpetsc
        self._Jc = None

    def force(self) -> float:
        """F = int k <p> dp/d depth 2 pi r ds at the problem's current u [N] (summed over the ranks of a
        distributed mesh; u's ghosts must be up to date)."""
        from dolfinx import fem
        return float(self.problem.comm.allreduce(float(fem.assemble_scalar(self.force_form))))

    def evaluate(self, w: np.ndarray, s: float | None = None, tangent: bool = True) -> ContactEval:
        """The contact of the field that is w on the contact DOFs and 0 elsewhere (the facet integral only sees the
        top-surface DOFs); `s` (the depth) is the problem's Constant and is not changed here. The full contact
        residual is kept in `full_residual` (the caller checks that it vanishes off C).

        Distributed mesh: C are DOFs this rank owns; the field's ghosts are updated from their owners and the
        residual is summed over the ranks (its owned entries complete); only `tangent=False` is supported (the
        condensed solvers that need K run in serial)."""
        from dolfinx import fem
        C = self.dofs.dofs
        arr = self.problem.u.x.array
        arr[:] = 0.0
        arr[C] = w
        if self.problem.comm.size > 1:
            if tangent:
                raise ValueError("GaussContact.evaluate: tangent=True needs a serial mesh (comm of size 1)")
            self.problem.u.x.scatter_forward()
            b = self.problem.assemble_distributed(self.residual_form)
        else:
            b = np.zeros_like(arr)
            fem.assemble_vector(b, self.residual_form)
        self.full_residual = b
        if not tangent:
            return ContactEval(f=b[C].copy(), K=None, F=float("nan"), energy=float("nan"), p=None)
        if self._Jc is None:
            self._Jc = self._fpetsc.create_matrix(self.tangent_form)
        self._Jc.zeroEntries()
        self._fpetsc.assemble_matrix(self._Jc, self.tangent_form)
        self._Jc.assemble()
        K = SparseTangent(sp.csr_matrix(self._Jc.getValues(C, C)))
        energy = float(fem.assemble_scalar(self.energy_form))
        return ContactEval(f=b[C].copy(), K=K, F=float("nan"), energy=energy, p=None)

    def sphere_force(self, U: np.ndarray, s: float | None = None) -> float:
        """F [N] (`force`) of the full DOF vector U; `s` (the depth) is the problem's Constant, set by the caller."""
        self.problem.u.x.array[:] = U
        return self.force()

    def reaches_zone_edge(self, U: np.ndarray, s: float | None = None) -> bool:
        """The contact residual of U is nonzero on a top-surface DOF outside C (on any rank of a distributed mesh
        the caller reduces it)."""
        self.evaluate(U[self.dofs.dofs], tangent=False)
        return bool(np.any(self.full_residual[self.outside] != 0.0))

    def convexified(self, ev: ContactEval) -> None:
        """None: the UFL tangent is used as it is (no Gauss-Newton part of its own)."""
        return None

    def commit(self, w: np.ndarray, s: float) -> None:
        """No history to store (a frictionless contact)."""
        return None

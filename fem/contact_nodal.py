"""Nodal penalty contact of the top-surface nodes with the rigid sphere (dynamic FEM).

Each top node i carries the weight w_i = int phi_i 2 pi r ds (the consistent lumping
of the axisymmetric surface measure) and the penalty energy (k/2) w_i <p_i>^2, with
p the penetration of `fem.axisym.penetration` evaluated at the node. Variables per
node: (u_r, u_z) and the sphere depth s (downward displacement of the sphere). Since
the penalty energy depends on u_z and s only through u_z + s, d/ds = d/du_z.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class NodalContact:
    r: np.ndarray            # reference radius of the top nodes [m]
    weight: np.ndarray       # w_i [m^2]
    sphere_radius: float
    penalty: float           # k [Pa/m]
    gap: str                 # "paraboloid" | "sphere"
    finite: bool             # use the current radius r + u_r

    def penetration(self, ur, uz, s):
        """p, dp/du_r, dp/du_z (= dp/ds), and the Hessian entries (rr, rz, zz) per node."""
        R = self.sphere_radius
        X = self.r + ur if self.finite else self.r
        if self.gap == "paraboloid":
            p = uz + s - X**2 / (2 * R)
            dr = -X / R if self.finite else np.zeros_like(X)
            hrr = np.full_like(X, -1.0 / R) if self.finite else np.zeros_like(X)
            return p, dr, np.ones_like(X), hrr, np.zeros_like(X), np.zeros_like(X)
        Z = uz + s - R
        rho = np.hypot(X, Z)
        nx, nz = X / rho, Z / rho
        p = R - rho
        dr = -nx if self.finite else np.zeros_like(X)
        # Hessian of -rho: -(I - n n^T)/rho
        hrr = -(1 - nx**2) / rho if self.finite else np.zeros_like(X)
        hrz = (nx * nz) / rho if self.finite else np.zeros_like(X)
        hzz = -(1 - nz**2) / rho
        return p, dr, -nz, hrr, hrz, hzz

    def forces(self, ur, uz, s):
        """Residual contributions f_r, f_z (= dPi/du) per node, the sphere force F = dPi/ds,
        the penalty energy, and the consistent tangent blocks."""
        p, dr, dz, hrr, hrz, hzz = self.penetration(ur, uz, s)
        act = p > 0
        pp = np.where(act, p, 0.0)
        kw = self.penalty * self.weight
        fr, fz = kw * pp * dr, kw * pp * dz
        H = act.astype(float)
        # d f / d (u_r, u_z) and d f_z / ds (= d f_z / du_z)
        krr = kw * (H * dr * dr + pp * hrr)
        krz = kw * (H * dr * dz + pp * hrz)
        kzz = kw * (H * dz * dz + pp * hzz)
        energy = 0.5 * float(np.sum(kw * pp**2))
        return dict(p=p, active=act, fr=fr, fz=fz, F=float(np.sum(fz)), energy=energy, krr=krr, krz=krz, kzz=kzz)

    def contact_radius(self, ur, uz, s) -> float:
        p = self.penetration(ur, uz, s)[0]
        order = np.argsort(self.r)
        rr, pp = self.r[order], p[order]
        inside = np.nonzero(pp > 0)[0]
        if inside.size == 0:
            return 0.0
        j = inside.max()
        if j + 1 < len(rr):
            return float(rr[j] + (rr[j + 1] - rr[j]) * pp[j] / (pp[j] - pp[j + 1]))
        return float(rr[j])

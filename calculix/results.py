"""A ccx run's results in SI: the static F(delta) and the impact histories, from its parsed .dat and its deck.

The deck is in its units (`coatimpact.calculix.options.UNITS`: mm, N, MPa by default) and ccx expands
axisymmetric elements into a 2 degree sector, so a printed concentrated value times the deck's sector factor
(180) is the ring's. The static contact force is the total nodal force on the rigid band (ccx prints no reaction
at a rigid body's reference node), with the plate bottom's total reaction and the contact pair's own total force
(CF) beside it as checks (`static_curve`); the impact's histories take fem.dynamic's keys and signs
(`impact_history`).
"""
from __future__ import annotations

import numpy as np

from .errors import CcxError
from .run import CcxRun


def series(dat: dict, quantity: str, name: str, column: int) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) of one column of a quantity/set in the parsed .dat (the sum over the set's rows)."""
    block = dat.get((quantity, name), {})
    times = np.array(sorted(block))
    return times, np.array([block[t][:, column].sum() for t in times])


def static_curve(run: CcxRun, deck) -> dict:
    """F(delta) of a static ccx run in SI: depth [m] from the reference node, the total force [N] on the rigid band,
    and the plate bottom's and the contact pair's total forces (checks)."""
    L, F = deck.model["scale"]["length"], deck.model["scale"]["force"]
    k = deck.model["sector_factor"] / F
    t, uy = series(run.dat, "displacements", "REFNODE", 2)
    _, f_sphere = series(run.dat, "total force", "SPHERE_NODES", 1)
    _, f_bottom = series(run.dat, "total force", "BOTTOM", 1)
    _, f_cf = series(run.dat, "contact force", "TOP_SURFACE/SPHERE_SURFACE", 1)
    return dict(time=t, depth=-uy / L, force=-k * f_sphere, force_bottom=k * f_bottom,
                force_cf=-k * f_cf if len(f_cf) == len(t) else np.full(len(t), np.nan))


def node_series(dat: dict, quantity: str, name: str, node: int, column: int) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) of one node's column in the parsed .dat (the rows keep the node number in column 0)."""
    block = dat.get((quantity, name), {})
    times = np.array(sorted(block))
    values = []
    for t in times:
        rows = block[t][block[t][:, 0] == node]
        if len(rows) != 1:
            raise CcxError(f"node {node} is not printed once in {quantity} of {name} at t = {t:g}")
        values.append(rows[0, column])
    return times, np.array(values)


def _contact_force_at(dat: dict, times: np.ndarray) -> np.ndarray:
    """The contact pair's total force (y, the printed CF) at `times`; 0 where ccx printed no statistics (no contact)."""
    block = dat.get(("contact force", "TOP_SURFACE/SPHERE_SURFACE"), {})
    return np.array([block[t][0, 1] if t in block else 0.0 for t in times])


def impact_history(run: CcxRun, deck) -> dict:
    """The ccx impact histories in SI and fem.dynamic's keys and signs (s and v_s positive downwards, the plate's
    axis probes u_z), t = 0 (s = 0, v_s = V0, no force) prepended: the sphere's centre node for s and v_s, the
    axis probes by the deck's Lagrange weights (coatimpact.calculix.mesh.axis_probe), the force = 180 x the
    printed CF. ccx prints no energies or contact radius here: those keys are NaN (impact_scalars' energy_drift and
    max_contact_radius are then NaN and not reported)."""
    m = deck.model
    L, V = m["scale"]["length"], m["scale"]["length"] / m["scale"]["time"]
    centre = m["sphere_centre"]
    t, uy = node_series(run.dat, "displacements", "SPHERE_CENTRE", centre, 2)
    _, vy = node_series(run.dat, "velocities", "SPHERE_CENTRE", centre, 2)
    h = dict(t=np.r_[0.0, t], sphere_displacement=np.r_[0.0, -uy / L], sphere_velocity=np.r_[m["velocity"], -vy / V])
    for key, name in (("top_displacement_axis", "top"), ("interface_displacement_axis", "interface"),
                      ("midplane_displacement_axis", "midplane")):
        nodes, weights = m["probes"][name]
        u = sum(w * node_series(run.dat, "displacements", "AXIS_PROBE", n, 2)[1] for n, w in zip(nodes, weights))
        h[key] = np.r_[0.0, u / L]
    h["contact_force"] = np.r_[0.0, -m["sector_factor"] / m["scale"]["force"] * _contact_force_at(run.dat, t)]
    h["energy_sphere"] = 0.5 * m["sphere_mass"] * h["sphere_velocity"] ** 2
    nan = np.full(len(h["t"]), np.nan)
    h.update(energy_kinetic_solid=nan, energy_strain=nan, energy_penalty=nan, contact_radius=nan)
    return h

"""The scalars of one impact read from its time histories (Figs. 4, 7, 10; Eqs. 4, 36, 37, 43, 53).

The paper's "contact depth" has several FEM counterparts; all are recorded (`depth_candidates`):
- depth_plate: sphere displacement minus the plate-midplane deflection at the axis
  (delta = x_s - U of Zener's Eq. 4, the theory's definition; used for comparison),
- film_compression: u_z(interface) - u_z(top) at the axis,
- depth_from_force: sqrt(F/k), k of Eq. (11).

First separation and re-contact (`impact_scalars`). The contact ends, as in the theory
(delta = x_s - U = 0, Eqs. 4 and 36), at the first zero of depth_plate after its peak,
interpolated linearly between the two steps that bracket it: t_sep = contact_duration (t_t).
The discrete contact force drops to zero within a step or two of t_sep (the force follows
the top-surface penetration, depth_plate the plate midplane; the step at which the force
vanishes is `contact_duration_force`, the interpolated zero of the largest nodal penetration
`time_separation_force`). The scalars of the paper's Figs. 4, 7, 10 are read at this first
separation: e = -v_s(t_sep)/V0 (Eq. 53's restitution, v_s interpolated linearly), I_t = the
integral of F up to t_sep (Eq. 43), t_c and the maxima over the first contact only. A later
force above round-off (> 1e-9 F_max), e.g. the plate springing back after the edge
reflection, is a re-contact: flagged (`recontact`, `time_recontact`, `max_force_recontact`),
never merged into the first impact; the end-of-run values are kept beside
(`restitution_end`, `total_impulse_run`).
"""
from __future__ import annotations

import numpy as np

from coatimpact.analytic.case import CoatedPlateCase
from coatimpact.analytic.contact import deep_stiffness
from coatimpact.analytic.impact_record import ImpactScalars

#: A contact force below this fraction of the run's peak force is round-off (an axis node's weight is ~0).
FORCE_ROUNDOFF_RTOL = 1e-9


def depth_candidates(h: dict, case: CoatedPlateCase) -> dict:
    """The FEM counterparts of the paper's delta [m] (see the module docstring)."""
    return {"depth_plate": h["sphere_displacement"] + h["midplane_displacement_axis"],  # s - downward U
            "film_compression": h["interface_displacement_axis"] - h["top_displacement_axis"],
            "depth_from_force": np.sqrt(np.maximum(h["contact_force"], 0) / deep_stiffness(case))}


def _zero_crossing(t, y, j):
    """Time at which y changes sign between samples j-1 and j (linear interpolation)."""
    if y[j - 1] == y[j]:
        return float(t[j])
    return float(t[j - 1] + (t[j] - t[j - 1]) * y[j - 1] / (y[j - 1] - y[j]))


def impact_scalars(h: dict, case: CoatedPlateCase) -> ImpactScalars:
    """delta_m, F_m, t_c, t_t, e, I_t of the FIRST contact, the re-contact flag, the depth candidates side by side.

    First separation t_sep = contact_duration: the first zero of depth_plate (delta = x_s - U, Eq. 4)
    after it has become positive (so after the first contact's peak), interpolated. The first contact runs from t = 0 to the first step at or after
    t_sep at which the force is round-off (<= 1e-9 F_max; `contact_duration_force`, the zero of the
    largest nodal penetration interpolated: `time_separation_force`); maxima (delta_m, F_m) and their
    times (t_c = time_max_depth_plate, Eq. 37) are taken over it. At t_sep (linear interpolation):
    restitution e = -v_s(t_sep)/V0, total_impulse = int_0^t_sep F dt (trapezoid). A force above
    round-off after the first contact is a re-contact: recontact = True, time_recontact (None if
    none), max_force_recontact. End-of-run values: restitution_end, total_impulse_run."""
    t, F = h["t"], h["contact_force"]
    v = h["sphere_velocity"]
    depths = depth_candidates(h, case)
    depth_plate, film_comp = depths["depth_plate"], depths["film_compression"]
    f_tol = FORCE_ROUNDOFF_RTOL * float(F.max())
    positive = np.nonzero(depth_plate > 0)[0]
    if positive.size == 0:
        raise ValueError("no contact in the history: depth_plate never positive")
    after = np.nonzero(depth_plate[positive[0]:] <= 0)[0]
    if after.size == 0:
        raise ValueError(f"no separation in the history (depth_plate > 0 up to t = {t[-1]:.4e} s)")
    j1 = positive[0] + after[0]                      # first sample after the first separation
    t_sep = _zero_crossing(t, depth_plate, j1)
    gone = np.nonzero(F[j1:] <= f_tol)[0]
    jF = j1 + gone[0] if gone.size else len(t) - 1   # first sample with the force gone
    first = slice(0, jF + 1)
    out = {}
    for name, d in depths.items():
        j = int(np.argmax(d[first]))
        out[f"max_{name}"] = float(d[j])
        out[f"time_max_{name}"] = float(t[j])
    out["contact_duration"] = t_sep
    out["contact_duration_force"] = float(t[jF])
    pen = h.get("max_penetration")
    crossing = pen is not None and jF > 0 and pen[jF - 1] > 0 >= pen[jF]
    out["time_separation_force"] = _zero_crossing(t, pen, jF) if crossing else float(t[jF])
    out["max_force"] = float(F[first].max())
    out["time_max_force"] = float(t[int(np.argmax(F[first]))])
    ts = np.r_[t[:j1], t_sep]
    out["total_impulse"] = float(np.trapezoid(np.r_[F[:j1], np.interp(t_sep, t, F)], ts))
    out["total_impulse_run"] = float(np.trapezoid(F, t))
    out["restitution"] = float(-np.interp(t_sep, t, v) / v[0])
    out["restitution_end"] = float(-v[-1] / v[0])
    again = np.nonzero(F[jF + 1:] > f_tol)[0]
    out["recontact"] = bool(again.size)
    if again.size:
        jr = jF + 1 + again[0]
        out["time_recontact"] = (_zero_crossing(t, pen, jr) if pen is not None and pen[jr - 1] <= 0 < pen[jr]
                                 else float(t[jr]))
        out["max_force_recontact"] = float(F[jr:].max())
    else:
        out["time_recontact"] = None
        out["max_force_recontact"] = 0.0
    e_tot = h["energy_sphere"] + h["energy_kinetic_solid"] + h["energy_strain"] + h["energy_penalty"]
    out["energy_drift"] = float(np.max(np.abs(e_tot / e_tot[0] - 1)))
    out["max_contact_radius"] = float(h["contact_radius"][first].max())
    out["max_film_strain"] = float(film_comp[first].max() / case.film_thickness)
    return ImpactScalars(**out)

"""An experiment design (analytic.design) as printed and drawn: the table of `coatimpact design` (`design_lines`)
and its figure (`plot_design`: the worst sd of ln 2h1 over the pairs of velocities, and of one impact against V0).

Pure numpy; imports nothing from fem/ or verification/ (plot_design imports matplotlib when it is called).
"""
from __future__ import annotations

import numpy as np

from .case import CoatedPlateCase
from .design import RECOMMEND_TOLERANCE, ExperimentDesign, method_text
from .forward import SYMBOLS


def instruments_text(instruments) -> str:
    return ", ".join(i.text() for i in instruments)


def design_lines(ed: ExperimentDesign) -> list[str]:
    """The design as printed: the setting, one row per number of impacts, the single-impact optimum, the notes."""
    o, pct = ed.options, f"{100 * ed.options.confidence:g} %"
    vcr = f"V_cr (Eq. 61) at the prior's centre {ed.critical_velocity:.4g} m/s; " if ed.critical_velocity else ""
    lines = [f"experiment design for the film: {ed.prior.text()}",
             f"instruments: {instruments_text(ed.instruments)}; model error "
             f"{'included (Eq. I3)' if o.model_error else 'not included'}; forward model: {ed.model_text}",
             f"{vcr}{len(ed.candidates)} candidate V0 [m/s]: " + ", ".join(f"{v:.3g}" for v in ed.candidates),
             f"{'n':>2}  {'V0 [m/s]':<28} {'measured':<16} {'worst sd ln 2h1':>15} {'ln E1':>7}  "
             f"{pct + ' half-width 2h1':>20} {'E1':>7}  {'at centre sd ln 2h1':>19} {'ln E1':>7}"]
    for n, d in ed.designs.items():
        lines.append(f"{n:>2}  {', '.join(f'{v:.3g}' for v in d.velocities):<28} "
                     f"{', '.join(SYMBOLS[q] for q in d.quantities):<16} {d.worst_sd['film_thickness']:>15.3g} "
                     f"{d.worst_sd['film_youngs_modulus']:>7.3g}  {100 * d.half_width['film_thickness']:>18.3g} % "
                     f"{100 * d.half_width['film_youngs_modulus']:>5.3g} %  {d.centre_sd['film_thickness']:>19.3g} "
                     f"{d.centre_sd['film_youngs_modulus']:>7.3g}")
    rec = ed.recommended
    if rec is not None:
        lines.append(f"recommended: {rec.impacts} impacts at {', '.join(f'{v:.3g}' for v in rec.velocities)} m/s, "
                     f"measuring {', '.join(SYMBOLS[q] for q in rec.quantities)} (the fewest impacts within "
                     f"{100 * RECOMMEND_TOLERANCE:g} % of the best worst sd ln 2h1)")
    if np.isfinite(ed.single_impact).any():
        k = int(np.nanargmin(ed.single_impact))
        lines.append(f"one impact with all the instruments: at best worst sd ln 2h1 = {ed.single_impact[k]:.3g} "
                     f"(V0 = {ed.candidates[k]:.3g} m/s)")
    else:
        lines.append("one impact with all the instruments: cannot tell 2h1 from E1 at any candidate velocity")
    lines.append(f"method: {method_text(ed)}")
    lines += [f"note: {n}" for n in ed.notes]
    return lines


def case_text(case: CoatedPlateCase) -> str:
    """The known case in a figure title: sphere, plate, film's nu1."""
    return (f"R = {1e3 * case.sphere_radius:.3g} mm, rho_s = {case.sphere_density:.4g} kg/m^3; plate 2h2 = "
            f"{1e3 * case.plate_thickness:.3g} mm, E2 = {case.plate_youngs_modulus / 1e9:.3g} GPa; "
            f"film nu1 = {case.film_poisson_ratio:.3g}")


def plot_design(ed: ExperimentDesign, path) -> str:
    """A PNG at `path`: the worst sd of ln 2h1 over the pairs (V_a, V_b) with all the instruments (the chosen
    2-impact design marked), and that of one impact against V0; V_cr marked. Returns the path."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm
    v = np.array(ed.candidates)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 5.2), constrained_layout=True)
    pair = np.array(ed.pair_criterion, float)
    pair[np.triu_indices(len(v))] = np.nan               # each pair once: V_b > V_a (rows are V_b)
    pair = np.ma.masked_invalid(pair)
    mesh = ax.pcolormesh(v, v, pair, shading="nearest", norm=LogNorm(vmin=pair.min(), vmax=pair.max()))
    fig.colorbar(mesh, ax=ax, label="worst sd of ln 2h1 over the prior (all the instruments)")
    if 2 in ed.designs:
        d = ed.designs[2]
        ax.plot(*d.velocities, "r*", ms=14, label=f"chosen pair ({', '.join(SYMBOLS[q] for q in d.quantities)}): "
                                                  f"{d.worst_sd['film_thickness']:.3g}")
        ax.legend(loc="lower right", fontsize=8)
    bx.plot(v, ed.single_impact, "o-", label="one impact (all the instruments)")
    for n, d in ed.designs.items():
        bx.axhline(d.worst_sd["film_thickness"], ls=":", color=f"C{n}", label=f"chosen design of {n} impacts")
    for a in (ax, bx):
        a.set_xscale("log")
        if ed.critical_velocity:
            a.axvline(ed.critical_velocity, color="k", lw=0.8, ls="--")
    ax.set_yscale("log")
    if ed.critical_velocity:
        ax.axhline(ed.critical_velocity, color="k", lw=0.8, ls="--")
    ax.set(xlabel="V_a [m/s]", ylabel="V_b [m/s]", title="two impacts (dashed: V_cr, Eq. 61)")
    bx.set(yscale="log", xlabel="V0 [m/s]", ylabel="worst sd of ln 2h1 over the prior", title="one impact")
    bx.legend(fontsize=8)
    fig.suptitle(f"{case_text(ed.case)}\nprior {ed.prior.text()}; instruments {instruments_text(ed.instruments)}; "
                 f"{ed.options.model} model" + (", model error included" if ed.options.model_error else ""),
                 fontsize=9)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return str(path)


__all__ = ["design_lines", "plot_design", "instruments_text", "case_text"]

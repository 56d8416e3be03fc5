"""The paper's figures, each drawn by one function: FIGURES maps a paper figure to the function that draws it.

A job computes its data and lays out its picture (a figure of its own, or one panel of a larger one); what a
paper figure shows, and how (the curves' styles, the axis labels, the legend), is decided by that figure's one
function, whichever job draws it. The figures several jobs draw live here: Figs. 4 and A5 (impact histories:
`draw_fig4`, `draw_figA5`), Figs. 7, 10, A6 and A7 (quantities against lambda: `draw_fig7`, `draw_fig10`,
`draw_figA6`, `draw_figA7`) and Fig. 8(b) (`draw_fig8b`); a figure one job draws keeps its function in that job.
Each function draws onto the axes it is given, from plain data: `Series` (x, y, legend label) grouped in a
`LambdaPanel` or a `HistoryPanel`. tests/test_figures.py checks that every function that saves a picture of a
paper figure is that figure's function or calls it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

#: Paper figure -> the one function that draws it ("module.function" under coatimpact; resolved by the tests,
#: not imported here, so that no job imports another to draw).
FIGURES = {
    "Fig. 2": "calibration.run.figure2",
    "Fig. 3": "verification.figures_analytic.fig3",
    "Fig. 4": "verification.figures.draw_fig4",
    "Fig. 5": "verification.figures_analytic.fig5",
    "Fig. 6": "verification.studies.fig6.plot",
    "Fig. 7": "verification.figures.draw_fig7",
    "Fig. 8(a)": "verification.studies.fig8a.plot",
    "Fig. 8(b)": "verification.figures.draw_fig8b",
    "Fig. 9": "verification.fig4_figures.plot_fig9",
    "Fig. 10": "verification.figures.draw_fig10",
    "Fig. 11": "verification.studies.fig11.plot",
    "Fig. 12": "verification.studies.fig12.plot",
    "Fig. 13": "verification.studies.fig13.plot",
    "Fig. A3": "calibration.run.figureA3",
    "Fig. A4": "verification.figures_analytic.figA4",
    "Fig. A5": "verification.figures.draw_figA5",
    "Fig. A6": "verification.figures.draw_figA6",
    "Fig. A7": "verification.figures.draw_figA7",
}

#: The line styles of the HAM orders 0, 1, 2.
HAM_STYLES = (":", "--", "-.")
#: The styles of an impact history's FEM curves, in order (the compared depth first).
FEM_STYLES = (("r-", 1.4), ("r:", 0.9), ("m:", 0.9))
#: Fig. 10's panels: quantity -> y label.
FIG10_PANELS = {"energy_loss": r"$\xi$", "restitution": "e"}
#: Fig. A7's panels: quantity -> y label.
FIGA7_PANELS = {"contact_duration": r"$\bar t_t$", "compression_duration": r"$\bar t_c$",
                "recovery_duration": r"$\bar t_r$", "asymmetry": r"$\eta$"}


@dataclass(frozen=True)
class Series:
    """A curve or a set of points: x, y and the legend label (None: no legend entry)."""
    x: Any
    y: Any
    label: str | None = None


@dataclass(frozen=True)
class LambdaPanel:
    """One quantity against lambda: the numerical solution of Eq. (15), the paper's closed fit, the small-lambda
    asymptote (Eq. 56), HAM orders 0-2, the FEM points and the FEM point of the film on a rigid base
    (lambda -> 0); `bound` = (value, lambda): a claim's bound and where it starts, drawn as dotted guides."""
    numerical: Series
    fit: Series | None = None
    small_lambda: Series | None = None
    ham: tuple[Series, ...] = ()
    fem: Series | None = None
    rigid: Series | None = None
    title: str = ""
    bound: tuple[float, float] | None = None


@dataclass(frozen=True)
class HistoryPanel:
    """One impact history against t/T: the numerical solution, RK4 samples, HAM orders 0-2 and FEM curves
    (FEM_STYLES in order); `xlim` None: matplotlib's."""
    numerical: Series
    rk4: Series | None = None
    ham: tuple[Series, ...] = ()
    fem: tuple[Series, ...] = ()
    title: str = ""
    xlim: tuple[float, float] | None = None


def lambda_panel(ax, p: LambdaPanel, ylabel: str) -> None:
    """Draw one LambdaPanel: numerical black, fit red dashed, Eq. 56 blue dotted, HAM orders, FEM blue dots, the
    rigid base an open blue square."""
    ax.plot(p.numerical.x, p.numerical.y, "k-", lw=2, label=p.numerical.label)
    if p.fit is not None:
        ax.plot(p.fit.x, p.fit.y, "r--", label=p.fit.label)
    if p.small_lambda is not None:
        ax.plot(p.small_lambda.x, p.small_lambda.y, "b:", label=p.small_lambda.label)
    for s, ls in zip(p.ham, HAM_STYLES):
        ax.plot(s.x, s.y, ls, label=s.label)
    if p.fem is not None:
        ax.plot(p.fem.x, p.fem.y, "bo", ms=4, label=p.fem.label)
    if p.rigid is not None:
        ax.plot(p.rigid.x, p.rigid.y, "bs", mfc="none", ms=6, label=p.rigid.label)
    if p.bound is not None:
        ax.axhline(p.bound[0], color="0.5", lw=0.6, ls=":")
        ax.axvline(p.bound[1], color="0.5", lw=0.6, ls=":")
    ax.set(xlabel=r"$\lambda$", ylabel=ylabel, title=p.title)
    ax.legend(fontsize=7)


def lambda_panels(panels: dict, ylabels: dict) -> None:
    """Draw the panels {quantity: (axes, LambdaPanel)} of a figure whose panels are `ylabels` (quantity -> y
    label); a job may draw any of them."""
    unknown = set(panels) - set(ylabels)
    if unknown:
        raise ValueError(f"no such panel {sorted(unknown)}; the panels: {list(ylabels)}")
    for key, (ax, p) in panels.items():
        lambda_panel(ax, p, ylabels[key])


def draw_fig7(ax, impulse: LambdaPanel) -> None:
    """Fig. 7: the total impulse I_t / (m_s V0) against lambda."""
    lambda_panel(ax, impulse, r"$\bar I_t$")


def draw_fig10(panels: dict) -> None:
    """Fig. 10: (a) the energy loss xi and (b) the restitution e against lambda; panels {quantity: (axes,
    LambdaPanel)} of FIG10_PANELS."""
    lambda_panels(panels, FIG10_PANELS)


def draw_figA6(ax, force: LambdaPanel) -> None:
    """Fig. A6: the maximum contact force F_m against lambda."""
    lambda_panel(ax, force, r"$\bar F_m$")


def draw_figA7(panels: dict) -> None:
    """Fig. A7: t_t, t_c, t_r and eta against lambda; panels {quantity: (axes, LambdaPanel)} of FIGA7_PANELS."""
    lambda_panels(panels, FIGA7_PANELS)


def history_panel(ax, p: HistoryPanel, xlabel: str, ylabel: str) -> None:
    """Draw one HistoryPanel: numerical black, RK4 open grey circles, HAM orders, FEM curves (FEM_STYLES)."""
    ax.plot(p.numerical.x, p.numerical.y, "k-", lw=2, label=p.numerical.label)
    if p.rk4 is not None:
        ax.plot(p.rk4.x, p.rk4.y, "o", ms=3, mfc="none", color="0.4", label=p.rk4.label)
    for s, ls in zip(p.ham, HAM_STYLES):
        ax.plot(s.x, s.y, ls, label=s.label)
    for s, (fmt, lw) in zip(p.fem, FEM_STYLES):
        ax.plot(s.x, s.y, fmt, lw=lw, label=s.label)
    ax.set(xlabel=xlabel, ylabel=ylabel, title=p.title)
    if p.xlim is not None:
        ax.set_xlim(*p.xlim)


def draw_fig4(axes, panels) -> None:
    """Fig. 4: the contact depth delta/(T V0) against t/T, one HistoryPanel per axes; the legend on the first."""
    for k, (ax, p) in enumerate(zip(axes, panels)):
        history_panel(ax, p, r"$\bar t = t/T$", r"$\bar\delta = \delta/(TV_0)$")
        ax.set_ylim(-0.05, 1.15)
        if k == 0:
            ax.legend(fontsize=6.5)


def draw_figA5(axes, panels) -> None:
    """Fig. A5: the contact force F/(k^(1/3) m_s^(2/3) V0^(4/3)) against t/T, one HistoryPanel per axes; the
    legend on the first."""
    for k, (ax, p) in enumerate(zip(axes, panels)):
        history_panel(ax, p, r"$\bar t$", r"$\bar F$")
        if k == 0:
            ax.legend(fontsize=6.5)


def draw_fig8b(ax, curves, title: str) -> None:
    """Fig. 8(b): the plate-centre deflection U/(alpha m_s V0) against t/T; `curves`: (FEM, theory) Series pairs,
    one per case, the FEM solid and the theory (Eq. 47 with its impulse) dashed in the same colour."""
    for fem, theory in curves:
        line = ax.plot(fem.x, fem.y, "-", lw=1.2, label=fem.label)
        ax.plot(theory.x, theory.y, "--", color=line[0].get_color(), lw=1, label=theory.label)
    ax.set(xlabel=r"$\bar t$", ylabel=r"$\bar U = U/(\alpha m_s V_0)$", title=title)
    ax.legend(fontsize=6)

"""Pictures of the FEM fields and of the gamma1 fits.

- `contact_picture`: the deformed mesh near the contact (r < ~2 a, the top of the film and plate) coloured by the
  von Mises stress, rendered by pyvista off screen (VTK's EGL/OSMesa render window, no X server), with the contact
  pressure along r above it. It reads the field files of a run (`fem.fields`: fields.xdmf + index.json), not the
  solver's memory, and says in its caption what was run (case, settings, instant).
- `gamma1_contour` (`calibration.figures`): gamma1 over (E2/E1, R/2h1), log axes: our calibrated Eq. (63) fit,
  the paper's (PAPER_G, Appendix A2) and their difference in %, with the FEM points marked (matplotlib).

Command line: `coatimpact pictures contact FIELDS_FOLDER OUT.png [--instant K]` and
`coatimpact pictures gamma1 OUT.png` (the committed coefficients).
"""
from __future__ import annotations

import sys
import json
import textwrap
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from coatimpact.analytic.case import conway_contact_radius
from coatimpact.runs.job import job_main
from coatimpact.calibration.figures import gamma1_contour


@dataclass
class RunFields:
    """The field files of one run: the index (index.json), the reference mesh and the data of every instant."""
    index: dict
    points: np.ndarray      # (n, 3) reference (r, z, 0) [m]
    triangles: np.ndarray   # (m, 3)
    steps: list             # per instant: (time, point data, cell data)

    def point(self, k: int, name: str) -> np.ndarray:
        return np.asarray(self.steps[k][1][name])

    def cell(self, k: int, name: str) -> np.ndarray:
        return np.asarray(self.steps[k][2][name][0]).ravel()

    def top(self) -> np.ndarray:
        """Indices of the top-surface points (z = 0), sorted by r."""
        idx = np.nonzero(np.abs(self.points[:, 1]) <= 1e-9 * np.ptp(self.points[:, 0]))[0]
        return idx[np.argsort(self.points[idx, 0])]


def read_fields(folder) -> RunFields:
    """Read a run's fields (`fem.fields`); ValueError if the folder holds none."""
    import meshio
    folder = Path(folder)
    if not (folder / "index.json").is_file() or not (folder / "fields.xdmf").is_file():
        raise ValueError(f"{folder} holds no fields (index.json and fields.xdmf of fem.fields)")
    index = json.loads((folder / "index.json").read_text())
    with meshio.xdmf.TimeSeriesReader(folder / index["file"]) as reader:
        points, cells = reader.read_points_cells()
        steps = [reader.read_data(k) for k in range(reader.num_steps)]
    return RunFields(index, np.asarray(points), cells[0].data, steps)


def caption_of(f: RunFields, k: int) -> str:
    """What was run and which instant: case, model and discretisation, time, force, depth."""
    c, s, inst = f.index["case"], f.index["settings"], f.index["instants"][k]
    case = (f"R = {c['sphere_radius'] * 1e3:g} mm, 2h1 = {c['film_thickness'] * 1e3:g} mm, "
            f"E1 = {c['film_youngs_modulus'] / 1e9:g} GPa, 2h2 = {c['plate_thickness'] * 1e3:g} mm, "
            f"E2 = {c['plate_youngs_modulus'] / 1e9:g} GPa")
    model = (f"{s['kinematics']}/{s['gap']}, P{s['degree']}, contact element "
             f"{f.index['mesh']['contact_size'] * 1e3:g} mm, penalty {s['penalty_factor']:g} E1'/h")
    if f.index["kind"] == "impact":
        run = (f"impact, V0 = {c['impact_velocity']:g} m/s; {model}, dt = {f.index['dt'] * 1e9:.4g} ns "
               f"(t_t/{s['steps_per_contact']}), HHT alpha = {s['alpha']:g}")
        when = (f"t = {inst['time'] * 1e6:.4g} us ({inst.get('event', '')}, instant {k + 1} of {len(f.steps)}), "
                f"sphere displacement {inst['depth'] * 1e3:.4g} mm")
    else:
        run = f"static indentation; {model}, {s['load_steps']} load steps"
        when = (f"final load step, delta = {inst['depth'] * 1e3:.4g} mm "
                f"= {inst['depth'] / c['film_thickness']:.3g} (2h1)")
    return (f"FEM (dolfinx, axisymmetric) {run}; {case}. {when}, contact force {inst['contact_force']:.4g} N, "
            f"contact radius {inst['contact_radius'] * 1e3:.4g} mm. Deformation to scale.")


def pressure_integral(f: RunFields, k: int) -> float:
    """2 pi int q r dr over the top surface, exact for the P1 pressure field [N] (linear q and r on each edge)."""
    top = set(f.top().tolist())
    e = np.concatenate([f.triangles[:, [0, 1]], f.triangles[:, [1, 2]], f.triangles[:, [2, 0]]])
    e = np.unique(np.sort(e[np.array([a in top and b in top for a, b in e])], axis=1), axis=0)
    q, r = f.point(k, "contact_pressure").ravel(), f.points[:, 0]
    ra, rb, qa, qb = r[e[:, 0]], r[e[:, 1]], q[e[:, 0]], q[e[:, 1]]
    return float(2 * np.pi * np.sum(np.abs(rb - ra) / 6 * (qa * (2 * ra + rb) + qb * (ra + 2 * rb))))


def render_mesh(f: RunFields, k: int, window, clim, pixels: int = 1400) -> np.ndarray:
    """The deformed mesh coloured by von Mises stress in the window (r0, r1, z0, z1) [m], as an RGB image whose
    edges are the window's (parallel projection), by pyvista off screen."""
    import os
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")   # headless: EGL, no X server
    import pyvista as pv
    pv.OFF_SCREEN = True
    r0, r1, z0, z1 = window
    grid = pv.UnstructuredGrid({pv.CellType.TRIANGLE: f.triangles}, f.points + f.point(k, "displacement"))
    grid.cell_data["von_mises"] = f.cell(k, "von_mises")
    size = (pixels, max(2, int(round(pixels * (z1 - z0) / (r1 - r0)))))
    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.set_background("white")
    pl.add_mesh(grid, scalars="von_mises", cmap="turbo", clim=clim, show_edges=True, edge_color=(0.35, 0.35, 0.35),
                line_width=0.4, show_scalar_bar=False, lighting=False)
    cx, cz = 0.5 * (r0 + r1), 0.5 * (z0 + z1)
    pl.camera.parallel_projection = True
    pl.camera.position, pl.camera.focal_point, pl.camera.up = (cx, cz, 1.0), (cx, cz, 0.0), (0.0, 1.0, 0.0)
    pl.camera.parallel_scale = 0.5 * (z1 - z0)
    pl.camera.clipping_range = (0.5, 1.5)
    img = pl.screenshot(return_img=True)
    pl.close()
    return img


def contact_picture(folder, png, instant: int | None = None, zoom: float = 2.0) -> tuple[Path, str]:
    """Deformed mesh near the contact coloured by von Mises stress, the contact pressure along r above it.

    instant: index of the written instant (default: the largest recorded contact force); zoom: the window is
    r < zoom * a (a: the contact radius of that instant). Returns (png, caption)."""
    f = read_fields(folder)
    forces = [i["contact_force"] for i in f.index["instants"]]
    k = int(np.argmax(forces)) if instant is None else instant
    if not 0 <= k < len(f.steps):
        raise ValueError(f"instant must lie in [0, {len(f.steps) - 1}], got {instant}")
    inst, case = f.index["instants"][k], f.index["case"]
    a = inst["contact_radius"] or conway_contact_radius(case["sphere_radius"],
                                                        max(inst["depth"], case["film_thickness"] / 10))
    width = zoom * a
    window = (0.0, width, -0.5 * width, 0.08 * width)
    x = f.points[f.triangles, :2].mean(axis=1)
    inside = (x[:, 0] <= width) & (x[:, 1] >= window[2])
    vm = f.cell(k, "von_mises")
    clim = (0.0, float(vm[inside].max()) or 1.0)
    img = render_mesh(f, k, window, clim)

    fig, (axp, axm) = plt.subplots(2, 1, figsize=(7.5, 7.4), sharex=True, gridspec_kw=dict(height_ratios=[1, 2.3]))
    top = f.top()
    r, q = f.points[top, 0], f.point(k, "contact_pressure").ravel()[top]
    keep = r <= width
    axp.plot(1e3 * r[keep], q[keep] / 1e6, "k.-", ms=3, lw=1)
    axp.axvline(1e3 * a, color="0.5", ls=":", lw=1, label=f"contact radius a = {a * 1e3:.3g} mm")
    axp.set(ylabel="contact pressure [MPa]", title=f"2 pi int p r dr = {pressure_integral(f, k):.5g} N "
            f"(recorded contact force {inst['contact_force']:.5g} N)")
    axp.legend(fontsize=7)
    axm.imshow(img, extent=(1e3 * window[0], 1e3 * window[1], 1e3 * window[2], 1e3 * window[3]), aspect="equal",
               interpolation="antialiased")
    rr = np.linspace(0, width, 200)
    R, s = case["sphere_radius"], inst["depth"]
    zs = -s + (rr**2 / (2 * R) if f.index["settings"]["gap"] == "paraboloid" else R - np.sqrt(R**2 - rr**2))
    axm.plot(1e3 * rr, 1e3 * zs, "k--", lw=1, label="sphere surface")
    axm.set(xlim=(1e3 * window[0], 1e3 * window[1]), ylim=(1e3 * window[2], 1e3 * window[3]), xlabel="r [mm]",
            ylabel="z [mm]")
    axm.legend(fontsize=7, loc="lower right")
    sm = plt.cm.ScalarMappable(cmap="turbo", norm=plt.Normalize(clim[0] / 1e6, clim[1] / 1e6))
    fig.colorbar(sm, ax=axm, orientation="horizontal", fraction=0.05, pad=0.12, label="von Mises stress [MPa]")
    caption = caption_of(f, k)
    fig.text(0.01, 0.005, "\n".join(textwrap.wrap(caption, 125)), fontsize=6.5, va="bottom")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.canvas.draw()                     # the equal aspect has narrowed the mesh axes: align the pressure axes on it
    m, p = axm.get_position(), axp.get_position()
    axp.set_position([m.x0, p.y0, m.width, p.height])
    png = Path(png)
    fig.savefig(png, dpi=130)
    plt.close(fig)
    return png, caption


def add_arguments(ap) -> None:
    """The options of `coatimpact pictures`: what to draw (contact or gamma1) and where."""
    sub = ap.add_subparsers(dest="what", required=True)
    c = sub.add_parser("contact", help="deformed mesh and contact pressure of a run's fields")
    c.add_argument("folder")
    c.add_argument("png")
    c.add_argument("--instant", type=int, default=None)
    g = sub.add_parser("gamma1", help="gamma1 contours: committed fit vs the paper's Eq. (63)")
    g.add_argument("png")


def main(argv=None) -> int:
    """The pictures on a parser of their own (tests); the command line is `coatimpact pictures`."""
    return job_main(sys.modules[__name__], argv)


def run(args, ap) -> int:
    """Draw the picture the options name; `ap`, its parser, is not needed."""
    if args.what == "contact":
        png, caption = contact_picture(args.folder, args.png, args.instant)
        print(f"wrote {png}: {caption}")
    else:
        png, text = gamma1_contour(args.png, caption="Our gamma1: the committed coefficients (analytic/data); the "
                                   "paper's: G of App. A2.")
        print(f"wrote {png}: {text}")
    return 0

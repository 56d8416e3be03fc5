"""Fields of a run for ParaView: displacement, stress, film strain and contact pressure.

A run with `fields_dir` (`solve_indentation`, `solve_impact`) writes into that folder
- `fields.xdmf` (+ `fields.h5`): one XDMF3 time series on the reference (undeformed) P1 triangle mesh, points
  (r, z, 0) [m], with all fields on the same grid at each written instant (ParaView, pyvista, meshio read it);
- `index.json`: what is there (field names, units, where they live), the written instants with their time,
  recorded contact force, sphere depth and contact radius, and the run's case and settings.
Static runs write their final load step (time = the sphere depth delta [m], the load parameter); impact runs the
start, every ~t_t/20 during the contact (t_t of the run's discretisation,
`meshing.discretisation.ImpactDiscretisation.contact_duration`, so about 20 instants), the first separation and the end.

The fields (the FEM solution is a P2 displacement on a P1 mesh, Appendix A1):
- `displacement` (u_r, u_z, 0) [m], point data: the P2 field's nodal values at the vertices;
- `von_mises`, `stress_zz` [Pa] and `strain_zz` [-], cell data: cell averages for the axisymmetric measure,
  f_c = int_c f r dx / int_c r dx (the L2 projection onto DG0 of 2 pi r dx, so sum_c f_c |c| = int f dV exactly),
  of the Cauchy stress of the run's kinematics (`fem.elasticity.cauchy_stress`: sigma = P F^T/J, P = dW/dF), the
  3x3 tensor in (r, z, theta) with the hoop component; strain_zz is eps_zz (small strain) or the logarithmic
  strain (ln V)_zz (finite strain), negative in compression: the film strain is its value in the film cells
  (`material` = 1). Finite strain: the averages are over the reference cells;
- `contact_pressure` [Pa], point data: the penalty pressure q = k <p>_+ of the top surface (`fem.contact`, per unit
  reference area), as the lumped L2 projection onto P1 with the solver's own quadrature,
  q_j = int q phi_j 2 pi r ds / int phi_j 2 pi r ds: Gauss contact, q at the contact's Gauss points; nodal contact,
  the P2 interpolant of the nodal k <p_i>_+. Zero off the top surface. As sum_j phi_j = 1 it conserves the total:
  2 pi int q_h r dr (exact for the P1 field) equals the solver's contact force to round-off for the paraboloid gap
  (dp/d delta = 1); for the sphere gap the force is the integral of q dp/d delta (the vertical component);
- `material` (cell data): 1 film, 2 plate.
A distributed mesh is gathered to rank 0, which writes the files.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import ufl

from coatimpact.meshing.coated_plate import TOP
from .contact import ufl_penetration
from .forms import compile_expression, compile_form
from .elasticity import TWO_PI, cauchy_stress
from .film_models import film_model
from .strain import artanh_ratio_series, deformation_gradient, small_strain

#: Impact: instants written per (theory) contact duration.
INSTANTS_PER_CONTACT = 20
FIELDS = {
    "displacement": ("m", "point", "(u_r, u_z, 0) at the vertices (reference coordinates (r, z, 0))"),
    "von_mises": ("Pa", "cell", "von Mises stress of the 3x3 Cauchy stress (with the hoop term), cell average"),
    "stress_zz": ("Pa", "cell", "Cauchy stress sigma_zz, cell average"),
    "strain_zz": ("1", "cell", "eps_zz (small strain) or (ln V)_zz (finite strain), cell average; film: material 1"),
    "contact_pressure": ("Pa", "point", "penalty pressure k <p>_+ on the top surface z = 0 (lumped L2 projection "
                                        "onto P1, conserves the contact force), 0 elsewhere"),
    "material": ("1", "cell", "1 film, 2 plate"),
}


def field_folder(record_path) -> Path:
    """The folder of a run's fields beside its HDF5 record: `<record parent>/fields/<record stem>/`."""
    if record_path is None or str(record_path) == "":
        raise ValueError("field_folder needs the path of a run record (case_<key>.h5), got nothing")
    path = Path(record_path)
    if path.suffix != ".h5":
        raise ValueError(f"field_folder: a run record is an .h5 file, got {path}")
    return path.parent / "fields" / path.stem


# --- stress and strain of the run's kinematics ------------------------------------------------------------------

def log_stretch(F):
    """ln V = (1/2) ln(F F^T) of an axisymmetric F (fem.strain): the (r, z) block by
    ln B = (ln(det B)/2 - S) I + (2 S/tr B) B, S = artanh(sqrt y)/sqrt y, y = 1 - 4 det B/tr(B)^2
    (exact for a 2x2 symmetric B, smooth at equal stretches), and ln V_thth = ln F_thth."""
    F2 = ufl.as_matrix([[F[0, 0], F[0, 1]], [F[1, 0], F[1, 1]]])
    B = F2 * F2.T
    tr, det = ufl.tr(B), ufl.det(B)
    S = artanh_ratio_series((tr**2 - 4 * det) / tr**2)
    lnB = (0.5 * ufl.ln(det) - S) * ufl.Identity(2) + (2 * S / tr) * B
    return ufl.as_matrix([[0.5 * lnB[0, 0], 0.5 * lnB[0, 1], 0], [0.5 * lnB[1, 0], 0.5 * lnB[1, 1], 0],
                          [0, 0, ufl.ln(F[2, 2])]])


def strain_measure(u, r, kinematics: str):
    """The strain written as `strain_zz`: eps (small strain) or the logarithmic strain ln V (finite strain)."""
    return log_stretch(deformation_gradient(u, r)) if film_model(kinematics).finite_strain else small_strain(u, r)


def von_mises(sigma):
    s = ufl.dev(sigma)
    return ufl.sqrt(1.5 * ufl.inner(s, s))


# --- the writer (serial or distributed) ----------------------------------------------------------------------------

def _assemble(form) -> np.ndarray:
    """The assembled vector of a linear form, summed over the ranks that share a DOF (local array)."""
    from dolfinx import fem
    from dolfinx.la import InsertMode
    b = fem.assemble_vector(form)
    b.scatter_reverse(InsertMode.add)
    return b.array


def _xdmf_writer(path: Path):
    """meshio's XDMF time series writer with its HDF5 file beside the XDMF file (meshio puts it in the cwd)."""
    import h5py
    import meshio

    class Writer(meshio.xdmf.TimeSeriesWriter):
        def __enter__(self):
            self.h5_filename = str(self.filename.with_suffix(".h5"))
            self.h5_file = h5py.File(self.h5_filename, "w")
            return self
    return Writer(path).__enter__()


class FieldWriter:
    """Writes the fields (module docstring) of one problem (`fem.problem.CoatedPlateProblem`) at chosen states.

    contact: the solver's contact (`fem.protocols.ContactModel`; kind "gauss": pressure at its Gauss points,
    "nodal": from the nodal penetrations of the fine zone, `field_penetration`); penalty k [Pa/m]; meta: case,
    settings and run information for the index."""

    def __init__(self, folder, problem, contact, penalty: float, kind: str, meta: dict):
        from dolfinx import fem
        folder = Path(folder)
        if folder.exists() and not folder.is_dir():
            raise ValueError(f"fields_dir {folder} exists and is not a folder")
        self.folder, self.problem, self.contact, self.kind, self.meta = folder, problem, contact, kind, meta
        msh, case, settings = problem.mesh, problem.case, meta["settings"]
        self.comm, self.root = msh.comm, msh.comm.rank == 0
        if self.root:
            folder.mkdir(parents=True, exist_ok=True)
        self.u = fem.Function(problem.V)                       # a copy of the state: the solver's u is untouched
        self.depth = fem.Constant(msh, 0.0)
        r = problem.r
        # displacement at the vertices (P1 interpolation of the P2 field = its vertex values)
        self.Q1 = Q1 = fem.functionspace(msh, ("Lagrange", 1))
        self.ur, self.uz = fem.Function(Q1), fem.Function(Q1)
        X = Q1.element.interpolation_points
        self.u_expr = (compile_expression(self.u[0], X), compile_expression(self.u[1], X))
        # stress and strain: int_c f r dx per cell, divided by int_c r dx
        sigma = cauchy_stress(self.u, r, problem.lam, problem.mu, problem.kinematics)
        strain = strain_measure(self.u, r, problem.kinematics)
        self.W0 = W0 = fem.functionspace(msh, ("DG", 0, (3,)))
        w = ufl.TestFunction(W0)
        dx = problem.dx
        self.cell_form = compile_form(ufl.inner(ufl.as_vector([von_mises(sigma), sigma[1, 1], strain[1, 1]]), w) * r * dx)
        D0 = fem.functionspace(msh, ("DG", 0))
        vol = _assemble(compile_form(ufl.TestFunction(D0) * r * dx))
        cell_map = msh.topology.index_map(msh.topology.dim)
        self.n_cells = n = cell_map.size_local
        self.cell_volume = vol[D0.dofmap.list[:n, 0]]
        self.cell_dofs = W0.dofmap.list[:n, 0]
        material = np.zeros(n + cell_map.num_ghosts)
        material[problem.cell_tags.indices] = problem.cell_tags.values
        self.material = material[:n]
        # contact pressure: lumped projection onto P1 of the top surface (module docstring)
        phi = ufl.TestFunction(Q1)
        top = dict(domain=msh, subdomain_data=problem.facet_tags)
        ds_exact = ufl.Measure("ds", metadata={"quadrature_degree": 4}, **top)
        self.lumped = _assemble(compile_form(TWO_PI * phi * r * ds_exact(TOP)))
        self.on_top = self.lumped > 0
        if contact.kind == "gauss":
            ds = ufl.Measure("ds", metadata={"quadrature_degree": settings.contact_quadrature_degree}, **top)
            p, _ = ufl_penetration(self.u, r, self.depth, case.sphere_radius, settings.gap, settings.finite_strain)
            q = penalty * ufl.conditional(ufl.gt(p, 0), p, 0)
            self.pressure_form = compile_form(TWO_PI * q * phi * r * ds(TOP))
        else:
            self.q2 = fem.Function(problem.V)                  # k <p_i>_+ in its u_z component at the zone nodes
            self.pressure_form = compile_form(TWO_PI * self.q2[1] * phi * r * ds_exact(TOP))
        self.penalty = penalty
        self._layout()
        self.instants, self.writer = [], None

    def _layout(self):
        """Global vertex numbers, coordinates and cells of the P1 space, gathered on rank 0."""
        imap = self.Q1.dofmap.index_map
        self.n_own = n_own = imap.size_local
        glob = imap.local_to_global(np.arange(n_own + imap.num_ghosts, dtype=np.int32))
        self.glob_own = glob[:n_own]
        cells = glob[self.Q1.dofmap.list[:self.n_cells]]
        xy = self.Q1.tabulate_dof_coordinates()[:n_own, :2]
        parts = self.comm.gather((self.glob_own, xy, cells), root=0)
        if self.root:
            self.n_global = imap.size_global
            self.points = np.zeros((self.n_global, 3))
            for g, p, _ in parts:
                self.points[g, :2] = p
            self.cells = np.concatenate([c for _, _, c in parts]).astype(np.int64)

    def _gather_points(self, values: np.ndarray):
        parts = self.comm.gather((self.glob_own, values[:self.n_own]), root=0)
        if self.root:
            out = np.zeros((self.n_global,) + values.shape[1:])
            for g, v in parts:
                out[g] = v
            return out

    def _gather_cells(self, values: np.ndarray):
        parts = self.comm.gather(values, root=0)
        return np.concatenate(parts) if self.root else None

    def pressure(self) -> np.ndarray:
        """q_j [Pa] at the P1 DOFs (local) for the state in self.u, self.depth (module docstring)."""
        if self.contact.kind == "nodal":
            c = self.contact
            p = c.field_penetration(self.u.x.array, self.depth.value)
            self.q2.x.array[:] = 0.0
            self.q2.x.array[c.dofs.node_dofs[:, 1]] = self.penalty * np.maximum(p, 0.0)
        b = _assemble(self.pressure_form)
        q = np.zeros_like(b)
        q[self.on_top] = b[self.on_top] / self.lumped[self.on_top]
        return q

    def write(self, t: float, U: np.ndarray, depth: float, event: str = "", **record) -> None:
        """Write the state U (the solver's DOF vector) at sphere depth `depth` [m] as instant `t`; event: what the
        instant is (impact: start, contact, separation, end); `record`: the recorded scalars of that instant for
        the index (contact_force [N], contact_radius [m], ...)."""
        self.u.x.array[:] = U
        self.u.x.scatter_forward()
        self.depth.value = depth
        self.ur.interpolate(self.u_expr[0])
        self.uz.interpolate(self.u_expr[1])
        cellv = _assemble(self.cell_form).reshape(-1, 3)[self.cell_dofs] / self.cell_volume[:, None]
        disp = np.stack([self.ur.x.array, self.uz.x.array, np.zeros_like(self.ur.x.array)], axis=1)
        point = {"displacement": self._gather_points(disp), "contact_pressure": self._gather_points(self.pressure())}
        cell = {name: self._gather_cells(cellv[:, k]) for k, name in enumerate(("von_mises", "stress_zz", "strain_zz"))}
        cell["material"] = self._gather_cells(self.material)
        self.instants.append(dict(index=len(self.instants), time=float(t), depth=float(depth), event=event,
                                  **{k: float(v) for k, v in record.items()}))
        if self.root:
            if self.writer is None:
                self.writer = _xdmf_writer(self.folder / "fields.xdmf")
                self.writer.write_points_cells(self.points, [("triangle", self.cells)])
            self.writer.write_data(float(t), point_data=point, cell_data={k: [v] for k, v in cell.items()})
        self.write_index(complete=False)

    def write_index(self, complete: bool) -> None:
        if not self.root:
            return
        index = dict(kind=self.kind, file="fields.xdmf", complete=complete,
                     fields={k: dict(units=u, location=loc, description=d) for k, (u, loc, d) in FIELDS.items()},
                     time_units="s" if self.kind == "impact" else "m (static: the sphere depth delta)",
                     times=[i["time"] for i in self.instants],
                     contact_force=[i.get("contact_force") for i in self.instants], instants=self.instants,
                     geometry="reference (undeformed) coordinates (r, z, 0) [m]; the top surface is z = 0",
                     contact=self.contact.kind,
                     penalty_stiffness=self.penalty, pressure_integral="2 pi int contact_pressure r dr over z = 0 "
                     "(exact for the P1 field) = contact_force (paraboloid gap)",
                     **{k: (v.as_dict() if hasattr(v, "as_dict") else v) for k, v in self.meta.items()})
        (self.folder / "index.json").write_text(json.dumps(index, indent=1, default=str) + "\n")

    def close(self, complete: bool = True) -> None:
        """Finish the XDMF file and the index (complete = False for a run that failed)."""
        if self.writer is not None:
            self.writer.__exit__(None, None, None)
            self.writer = None
        self.write_index(complete)


# --- what the solvers call ------------------------------------------------------------------------------------------

def write_static_fields(folder, ind, U: np.ndarray, depth: float, measured: dict) -> Path:
    """The final load step of a static indentation (`fem.static.Indentation` ind, state U at `depth`) into `folder`;
    measured: `Indentation.measure`'s values there."""
    w = FieldWriter(folder, ind.problem, ind.contact, ind.penalty, "static indentation",
                    dict(case=ind.case, settings=ind.settings, mesh=ind.problem.info()))
    w.write(depth, U, depth, "final load step", contact_force=measured["fc"], reaction_force=measured["fr"],
            contact_radius=measured["a"], bottom_z=float(-ind.case.film_thickness - ind.case.plate_thickness))
    w.close()
    return Path(folder)


class ImpactFields:
    """The instants of an impact (module docstring): start, every `stride` steps until the first separation, the
    separation and the end. `observe` after each recorded step, `close` at the end."""

    def __init__(self, folder, imp, state):
        self.imp = imp
        self.stride = max(1, round(imp.contact_duration / imp.dt / INSTANTS_PER_CONTACT))
        self.writer = FieldWriter(folder, imp.problem, imp.contact, imp.penalty, "impact",
                                  dict(case=imp.case, settings=imp.settings, mesh=imp.problem.info(), dt=imp.dt,
                                       stride_steps=self.stride, theory_contact_duration=imp.contact_duration))
        self.last = None
        self.write(state, "start")

    def write(self, state, event: str) -> None:
        c = self.imp.contact
        self.writer.write(state.t, state.U, state.s, event, contact_force=state.contact.F, sphere_displacement=state.s,
                          sphere_velocity=state.sv, contact_radius=c.radius_of(state.contact.p))
        self.last = state.t

    def observe(self, step: int, state, t_sep) -> None:
        if t_sep is None and step % self.stride == 0:
            self.write(state, "contact")
        elif t_sep is not None and t_sep == state.t:
            self.write(state, "separation")

    def close(self, state=None) -> None:
        """End of the run: the final state (if given and not written yet), then the files; None: a failed run."""
        if state is not None and state.t != self.last:
            self.write(state, "end")
        self.writer.close(complete=state is not None)

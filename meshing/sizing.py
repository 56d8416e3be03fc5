"""The sizes of every FEM run, from the theory's predicted contact: the one sizing rule and its resolution ladders.

The rule:
- predictions: above the critical velocity V_cr (Eq. 61) the deep model (d_m of Eq. 23, t_t of Eq. 36, T of
  Eq. 14), below it the shallow (Hertz/Zener) model of Table 1 (d*_m, t*_t, T*) (`regime`, `model_scales`,
  `theory_scales`); both models side by side in `predicted_contact`. The contact radius is a = sqrt(2 R d_m) with
  d_m capped at DEPTH_CAP * 2h1 (`contact_radius`).
- element: h0 = min(2h1/FILM_CELLS, a/CELLS_ACROSS) (`contact_element_size`); the paper's own element, 0.01 mm,
  is PAPER_CONTACT_SIZE.
- fine zone: ZONE_FACTOR * a; an element larger than (zone radius)/ZONE_CELLS is refused (`check_contact_size`).
- time step: dt = t_t/n with n steps per predicted contact duration; dt > t_t/MIN_STEPS_PER_CONTACT is refused
  (`impact_time_step`).
- outer radius: RADIUS_SAFETY * r_R (Eq. 38) of t_t, at least OUTER_MIN_ZONES zone radii (`impact_mesh_settings`).
- far field: structured layers beyond the fine zone + NEAR_THICKNESSES (2h1 + 2h2) + (far_size - h)/growth, where
  the outer radius is at least STRUCTURED_MIN_RATIO times that (`impact_mesh_settings`; meshing.coated_plate).

Resolution ladders: a `Level` (m, n) is the contact element m * h0 with dt = t_t/n, and each level of a ladder
refines the one before it by REFINEMENT in both (`refinement_ladder`); `LADDERS` holds the presets coarse, quick and
default (`contact_fields` sizes one impact run at one level). Static indentations: `CALIBRATION_LEVELS`
(calibrate-gamma, at the paper's element) and `WINDOW_LEVELS` (the unified fit's depth windows).

The resolved sizes of one run (`impact_discretisation`, `static_discretisation`: meshing.discretisation) are what the
solvers are handed: they size nothing themselves, so this rule, and the theory it calls, lie outside the solver code
a run's key hashes; the sizes enter the key as numbers (coatimpact.runs.sweep.SweepPoint).

Users: coatimpact.runs.sweep.SweepPoint and coatimpact.runs.solve (a run's sizes), calculix.deck and
calculix.sphere_deck (the same mesh and dt in a deck), `coatimpact fem-check`, verify-fig4, the studies,
calibrate-gamma and the unified fit. Pure formulas on coatimpact.analytic: no dolfinx, no gmsh.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from coatimpact.analytic.case import CoatedPlateCase, conway_contact_radius
from coatimpact.analytic.critical import regime
from coatimpact.analytic.model import regime_models
from coatimpact.analytic.waves import minimum_plate_radii
from .coated_plate import MeshSettings
from .discretisation import (MIN_STEPS_PER_CONTACT, RADIUS_SAFETY, ZONE_FACTOR, ImpactDiscretisation,
                             StaticDiscretisation)

#: Ratio between successive levels of a resolution ladder: the contact element and the time step both change by
#: it (and with h the nodal penalty k = penalty_factor E1'/h of fem.dynamic).
REFINEMENT = 2
#: Elements across the predicted contact radius a = sqrt(2 R d_m) at a ladder's base level (m = 1), where
#: a/CELLS_ACROSS is below 2h1/FILM_CELLS.
CELLS_ACROSS = 12
#: The contact element is at most 2h1/FILM_CELLS: the film is resolved through its thickness.
FILM_CELLS = 10
#: The paper's contact element, 0.01 mm (Appendix A1): 2h1/FILM_CELLS of its 0.1 mm film (Table A1).
PAPER_CONTACT_SIZE = 1e-5
#: The predicted d_m enters the contact radius a = sqrt(2 R d_m) capped at DEPTH_CAP * 2h1.
DEPTH_CAP = 0.8
#: A contact element larger than (fine-zone radius)/ZONE_CELLS is refused (`check_contact_size`).
ZONE_CELLS = 6
#: A fine zone sized from the element (`contact_fields`) is ZONE_MIN_CELLS elements wide at least (above ZONE_CELLS).
ZONE_MIN_CELLS = 6.5
#: The outer radius is at least this many fine-zone radii.
OUTER_MIN_ZONES = 3
#: An impact mesh is structured (meshing.coated_plate, far field) beyond the fine zone plus NEAR_THICKNESSES
#: film-and-plate thicknesses plus the distance its graded elements take to reach far_size ...
NEAR_THICKNESSES = 4
#: ... where the outer radius is at least STRUCTURED_MIN_RATIO times that radius (else unstructured everywhere).
STRUCTURED_MIN_RATIO = 2.0
#: Static indentation: a contact element larger than a_max/STATIC_ZONE_CELLS is refused (`check_static_contact_size`).
STATIC_ZONE_CELLS = 4
#: The Hertz check (a rigid sphere on a thick homogeneous block, verification.crosscheck_compare.hertz_case): the
#: contact element is a_max/HERTZ_CHECK_CELLS, a_max = sqrt(2 R delta_max) (no film to resolve: the contact radius
#: alone sets the size).
HERTZ_CHECK_CELLS = 16


# --- the rule -------------------------------------------------------------------------------------------------

def contact_element_size(contact_radius: float, film_thickness: float, cells_across: int = CELLS_ACROSS) -> float:
    """The contact element h0 = min(2h1/FILM_CELLS, a/cells_across) [m] for the contact radius a [m]."""
    return min(film_thickness / FILM_CELLS, contact_radius / cells_across)


def zone_too_small(contact_size: float, zone_radius: float) -> bool:
    """The fine zone is too small for the element: contact_size > zone_radius/ZONE_CELLS."""
    return contact_size > zone_radius / ZONE_CELLS


def check_contact_size(contact_size: float, zone_radius: float, case: CoatedPlateCase) -> None:
    """Refuse (ValueError) an element too large for its fine zone: the valid range is
    contact_size <= zone_radius/ZONE_CELLS."""
    if zone_too_small(contact_size, zone_radius):
        raise ValueError(f"mesh too coarse for the contact: contact_size {contact_size:.3g} m > (fine-zone radius "
                         f"{zone_radius:.3g} m)/{ZONE_CELLS} for the case R = {case.sphere_radius:.3g} m, "
                         f"2h1 = {case.film_thickness:.3g} m, 2h2 = {case.plate_thickness:.3g} m, "
                         f"V0 = {case.impact_velocity:.3g} m/s; need contact_size <= "
                         f"{zone_radius / ZONE_CELLS:.3g} m: reduce contact_size or widen the fine zone "
                         "(contact_zone_radius, contact_zone_factor)")


def contact_radius(case: CoatedPlateCase, max_depth: float) -> float:
    """The contact radius a = sqrt(2 R d_m) [m] of a predicted maximum depth d_m [m], d_m capped at DEPTH_CAP * 2h1."""
    return conway_contact_radius(case.sphere_radius, min(max_depth, DEPTH_CAP * case.film_thickness))


def window_radius(case: CoatedPlateCase, depth_ratio: float) -> float:
    """a_max = sqrt(2 R delta_max) [m] of a static indentation to delta_max = depth_ratio * 2h1 (uncapped)."""
    return conway_contact_radius(case.sphere_radius, depth_ratio * case.film_thickness)


def hertz_check_contact_size(case: CoatedPlateCase, depth_ratio: float) -> float:
    """The Hertz check's contact element [m]: a_max/HERTZ_CHECK_CELLS at delta_max = depth_ratio * 2h1."""
    return window_radius(case, depth_ratio) / HERTZ_CHECK_CELLS


def model_scales(case: CoatedPlateCase, model: str, gamma: float | None = None) -> dict:
    """lam, T, t_t (tt) and d_m (dm) of one model's fits (analytic.model.regime_models): deep: lam (Eq. 17), T
    (Eq. 14), t_t (Eq. 36), d_m (Eq. 23); shallow: lam*, T*, t*_t, d*_m (Table 1). gamma: Eq. (2)'s, else the
    case's (Eqs. 3, 63, 64)."""
    models = regime_models(case if gamma is None else case.with_(gamma=gamma))
    if model not in models:
        raise ValueError(f"model must be 'deep' or 'shallow', got {model!r}")
    m = models[model]
    return dict(lam=m["lam"], T=m["T"], tt=float(m["fit_tt"](m["lam"])) * m["T"],
                dm=float(m["fit_dm"](m["lam"])) * m["T"] * case.require_velocity())


def theory_scales(case: CoatedPlateCase, gamma: float | None = None) -> dict:
    """The run's time and length scales from the model that applies (`regime`: V0 against V_cr, Eq. 61):
    `model_scales` (lam, T, t_t, d_m), r_R (Eq. 38) of that t_t, the regime and a_m = sqrt(2 R d_m)
    (`contact_radius`)."""
    applies = regime(case, gamma)
    s = model_scales(case, applies, gamma)
    return dict(**s, r_R=minimum_plate_radii(case, s["tt"])["r_R"], regime=applies, a_m=contact_radius(case, s["dm"]))


def default_contact_size(case: CoatedPlateCase) -> float:
    """The contact element size when DynamicSettings.contact_size is None: `contact_element_size` of the
    predicted a_m (`theory_scales`) [m]."""
    return contact_element_size(theory_scales(case)["a_m"], case.film_thickness)


def impact_mesh_settings(case: CoatedPlateCase, settings):
    """(MeshSettings, outer radius, theory scales) of an impact run of `settings` (a fem.dynamic.DynamicSettings:
    its contact_size, contact_zone_radius, contact_zone_factor, outer_radius, radius_safety, plate_layers, growth
    and time_scale; module docstring)."""
    sc = theory_scales(case)
    if settings.time_scale is not None:
        sc["tt"] = settings.time_scale
    a_m = sc["a_m"]
    zone = settings.contact_zone_radius or settings.contact_zone_factor * a_m
    h = settings.contact_size or contact_element_size(a_m, case.film_thickness)   # = default_contact_size
    check_contact_size(h, zone, case)
    outer = settings.outer_radius or settings.radius_safety * sc["r_R"]
    outer = max(outer, OUTER_MIN_ZONES * zone)
    far = max(h, case.plate_thickness / settings.plate_layers)
    near = zone + NEAR_THICKNESSES * (case.film_thickness + case.plate_thickness) + (far - h) / settings.growth
    structured = near if outer >= STRUCTURED_MIN_RATIO * near else None
    return MeshSettings(contact_size=h, contact_radius=zone, far_size=far, growth=settings.growth,
                        structured_radius=structured), outer, sc


def impact_time_step(settings, scales: dict, case: CoatedPlateCase) -> float:
    """dt [s] of an impact run: settings.time_step, else the predicted contact duration t_t (scales["tt"]:
    Eq. 36 or Table 1, `impact_mesh_settings`) over settings.steps_per_contact. Refused (ValueError) above the
    valid range dt <= t_t/MIN_STEPS_PER_CONTACT."""
    tt = scales["tt"]
    dt = settings.time_step or tt / settings.steps_per_contact
    if dt > tt / MIN_STEPS_PER_CONTACT:
        raise ValueError(f"time step {dt:.3g} s too coarse for the contact duration {tt:.3g} s of the "
                         f"case V0 = {case.impact_velocity:.3g} m/s, 2h2 = {case.plate_thickness:.3g} m "
                         f"(need <= t_t/{MIN_STEPS_PER_CONTACT}: time_step <= {tt / MIN_STEPS_PER_CONTACT:.3g} s, "
                         f"steps_per_contact >= {MIN_STEPS_PER_CONTACT})")
    return dt


def impact_discretisation(case: CoatedPlateCase, settings) -> ImpactDiscretisation:
    """The resolved mesh and time grid of an impact run of `settings` (a fem.dynamic.DynamicSettings): the mesh and
    outer radius of `impact_mesh_settings`, dt of `impact_time_step`, the contact duration the run's end criteria
    scale with (t_t of the theory, or settings.time_scale) and the theory's scales. What fem.dynamic.solve_impact
    is handed; refused (ValueError) where those refuse."""
    mesh, outer, scales = impact_mesh_settings(case, settings)
    dt = impact_time_step(settings, scales, case)
    return ImpactDiscretisation(mesh, float(outer), float(dt), float(scales["tt"]), scales)


def static_discretisation(case: CoatedPlateCase, settings) -> StaticDiscretisation:
    """The resolved mesh of a static indentation of `settings` (a fem.static.StaticSettings): the contact element
    `static_contact_size`, the fine zone contact_zone_factor * a_max (a_max = sqrt(2 R delta_max)), the far-field
    element far_size_factor * (2h1 + 2h2) and the settings' outer radius. Refused (ValueError) by
    `check_static_contact_size`. What fem.static.solve_indentation is handed."""
    h = static_contact_size(case, settings.contact_size)
    max_depth = settings.max_depth(case)
    check_static_contact_size(case, max_depth, h)
    a_max = conway_contact_radius(case.sphere_radius, max_depth)
    far = max(h, settings.far_size_factor * (case.plate_thickness + case.film_thickness))
    mesh = MeshSettings(contact_size=h, contact_radius=settings.contact_zone_factor * a_max, far_size=far,
                        growth=settings.growth)
    return StaticDiscretisation(mesh, float(settings.outer_radius))


def discretisation(case: CoatedPlateCase, settings) -> ImpactDiscretisation | StaticDiscretisation:
    """`impact_discretisation` for impact settings (those with a time grid: steps_per_contact), else
    `static_discretisation`."""
    if hasattr(settings, "steps_per_contact"):
        return impact_discretisation(case, settings)
    return static_discretisation(case, settings)


def predicted_contact(case: CoatedPlateCase, model: str = "auto") -> dict:
    """The contact both models predict (`model_scales`): d_m and t_t of the deep (Eqs. 23, 36) and the shallow
    (Table 1) fits, the regime (V0 against V_cr, Eq. 61), and the contact radii (`contact_radius`) of the smaller
    and the larger d_m (a_min, a_max), of the deep d_m (a_deep) and of the model used (a_m: the regime's, or
    `model`; model = 'shallow' pools Hertz only, e.g. for a bare plate). d_m is capped at DEPTH_CAP * 2h1."""
    fits = {m: model_scales(case, m) for m in ("deep", "shallow")}
    applies = regime(case)
    cap = DEPTH_CAP * case.film_thickness
    dms = {m: min(fits[m]["dm"], cap) for m in fits}
    use = applies if model == "auto" else model
    pool = ("shallow",) if model == "shallow" else ("deep", "shallow")
    lo, hi = min(dms[m] for m in pool), max(dms[m] for m in pool)
    return dict(regime=applies, model=use, d_m=dms[use], t_t=fits[use]["tt"], a_m=contact_radius(case, dms[use]),
                a_min=contact_radius(case, lo), a_max=contact_radius(case, hi),
                a_deep=contact_radius(case, dms["deep"]))


# --- resolution ladders ---------------------------------------------------------------------------------------

class Level(NamedTuple):
    """One resolution of an impact run: the contact element contact_size_factor * h0 and the time step
    t_t/steps_per_contact (the pair (m, n) that the studies label 'm h0/n' and index by)."""
    contact_size_factor: float
    steps_per_contact: int

    def contact_size(self, h0: float) -> float:
        """The contact element [m] of this level for the base element h0 [m]."""
        return self.contact_size_factor * h0

    def coarser(self) -> Level:
        """The level REFINEMENT times coarser in both the element and the time step."""
        if self.steps_per_contact % REFINEMENT:
            raise ValueError(f"steps_per_contact {self.steps_per_contact} is not divisible by {REFINEMENT}")
        return Level(self.contact_size_factor * REFINEMENT, self.steps_per_contact // REFINEMENT)


def refinement_ladder(finest: Level, count: int) -> tuple[Level, ...]:
    """`count` levels, coarse to fine, ending at `finest`: each refines the one before it by REFINEMENT."""
    levels = [finest]
    while len(levels) < count:
        levels.append(levels[-1].coarser())
    return tuple(reversed(levels))


@dataclass(frozen=True)
class Ladder:
    """A preset's resolutions: `levels` coarse to fine (the convergence evidence; each refines the one before it
    by REFINEMENT), `main` the level at which a study runs every case, `label` the preset's name in the reports."""
    levels: tuple[Level, ...]
    main: Level
    label: str

    def __post_init__(self):
        if self.main not in self.levels:
            raise ValueError(f"main level {self.main} is not one of {self.levels}")
        for coarse, fine in zip(self.levels, self.levels[1:]):
            if fine.coarser() != coarse:
                raise ValueError(f"{fine} does not refine {coarse} by {REFINEMENT}")

    def sizes(self, h0: float) -> tuple[tuple[float, int], ...]:
        """(contact element [m], steps per contact duration) of each level, coarse to fine, for the base
        element h0 [m]."""
        return tuple((level.contact_size(h0), level.steps_per_contact) for level in self.levels)


#: Three levels ending at h0 with dt = t_t/200 (the quick preset) and t_t/400 (the default preset).
QUICK_LEVELS = refinement_ladder(Level(1, 200), 3)
DEFAULT_LEVELS = refinement_ladder(Level(1, 400), 3)
#: Preset -> its ladder. default: every case at the finest level; quick: every case at the coarsest; coarse (the
#: tests' preset): the quick ladder's coarsest level alone.
LADDERS = {
    "coarse": Ladder(QUICK_LEVELS[:1], QUICK_LEVELS[0], "COARSE (test preset)"),
    "quick": Ladder(QUICK_LEVELS, QUICK_LEVELS[0], "QUICK"),
    "default": Ladder(DEFAULT_LEVELS, DEFAULT_LEVELS[-1], "default resolution"),
}


def preset_levels(preset: str) -> tuple[tuple[Level, ...], Level]:
    """(levels coarse to fine, main level) of the preset's ladder (LADDERS)."""
    ladder = LADDERS[preset]
    return ladder.levels, ladder.main


def preset_name(quick: bool) -> str:
    """The preset of a job's --quick flag: 'quick' or 'default'."""
    return "quick" if quick else "default"


def contact_fields(case: CoatedPlateCase, level: Level, model: str = "auto",
                   cells_across: int = CELLS_ACROSS) -> dict:
    """The sizing fields of a fem.dynamic.DynamicSettings whose mesh and time step follow the predicted contact
    (`predicted_contact`) at `level`.

    h0 = contact_element_size(a_min, 2h1, cells_across), a_min the contact radius of the smaller predicted d_m;
    contact_size = level.contact_size(h0), steps_per_contact = level.steps_per_contact. For a deep case (V0 > V_cr,
    Eq. 61) the zone, time scale and outer radius are left to `impact_mesh_settings` (fine zone ZONE_FACTOR a of
    the deep d_m, dt = t_t(Eq. 36)/n, outer radius RADIUS_SAFETY r_R), so that h0 = 2h1/FILM_CELLS gives
    verify-fig4's settings; where that zone would refuse h (`zone_too_small`) the zone is
    max(ZONE_FACTOR a_max, ZONE_MIN_CELLS h). For a shallow case (or model='shallow') they are given explicitly:
    contact_zone_radius = max(ZONE_FACTOR a_max, ZONE_MIN_CELLS h), time_scale = t_t of the shallow model
    (Table 1), outer_radius = RADIUS_SAFETY r_R of that t_t (Eq. 38)."""
    c = predicted_contact(case, model)
    h0 = contact_element_size(c["a_min"], case.film_thickness, cells_across)
    h = level.contact_size(h0)
    fields = dict(contact_size=h, steps_per_contact=int(level.steps_per_contact))
    zone = max(ZONE_FACTOR * c["a_max"], ZONE_MIN_CELLS * h)
    if c["model"] == "shallow":
        fields.update(contact_zone_radius=zone, time_scale=c["t_t"],
                      outer_radius=RADIUS_SAFETY * minimum_plate_radii(case, c["t_t"])["r_R"])
    elif h0 < case.film_thickness / FILM_CELLS or zone_too_small(h, ZONE_FACTOR * c["a_deep"]):
        fields.update(contact_zone_radius=zone)       # impact_mesh_settings' own zone would be too small for h
    return fields


# --- static indentations ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class StaticLevel:
    """A static indentation at a fixed contact element contact_size_factor * h0 in load_steps uniform steps."""
    contact_size_factor: float
    load_steps: int

    def contact_size(self, h0: float = PAPER_CONTACT_SIZE) -> float:
        """The contact element [m] for the base element h0 [m] (default: the paper's)."""
        return self.contact_size_factor * h0


#: calibrate-gamma's sweeps (calibration.points.base_settings): the paper's element at the default preset, one
#: REFINEMENT coarser at quick.
CALIBRATION_LEVELS = {"quick": StaticLevel(REFINEMENT, 6), "default": StaticLevel(1, 8)}


@dataclass(frozen=True)
class WindowLevel:
    """The unified fit's resolution in every depth window (calibration.unified_fit): the contact element
    contact_element_size(a_max, 2h1, cells_across) with a_max = sqrt(2 R delta_max) of the window
    (`window_radius`), in load_steps uniform load steps."""
    cells_across: int
    load_steps: int

    def contact_size(self, a_max: float, film_thickness: float) -> float:
        """The window's contact element [m]."""
        return contact_element_size(a_max, film_thickness, self.cells_across)

    def convergence_cells(self) -> tuple[int, int, int]:
        """cells_across once coarsened and once refined by REFINEMENT: the mesh-convergence triple."""
        if self.cells_across % REFINEMENT:
            raise ValueError(f"cells_across {self.cells_across} is not divisible by {REFINEMENT}")
        return self.cells_across // REFINEMENT, self.cells_across, self.cells_across * REFINEMENT

    def convergence_size(self, a_max: float, film_thickness: float, cells: int) -> float:
        """The contact element [m] with `cells` across a_max: both terms of the window's element (the film's
        2h1/FILM_CELLS too) scaled by cells_across/cells."""
        return min(a_max / cells, film_thickness / FILM_CELLS * self.cells_across / cells)


#: Preset -> the unified fit's window resolution (quick: CELLS_ACROSS across a_max, as the impact runs).
WINDOW_LEVELS = {"quick": WindowLevel(CELLS_ACROSS, 5), "default": WindowLevel(30, 8)}


def static_contact_size(case: CoatedPlateCase, contact_size: float | None) -> float:
    """The static indentation's contact element [m]: `contact_size` if given, else 2h1/FILM_CELLS."""
    return contact_size or case.film_thickness / FILM_CELLS


def check_static_contact_size(case: CoatedPlateCase, max_depth: float, contact_size: float) -> None:
    """Refuse a static mesh whose contact element exceeds a_max/STATIC_ZONE_CELLS, a_max = sqrt(2 R delta_max)
    (the contact radius at the deepest load step, `conway_contact_radius`)."""
    a_max = conway_contact_radius(case.sphere_radius, max_depth)
    if contact_size > a_max / STATIC_ZONE_CELLS:
        raise ValueError(f"mesh too coarse for the contact: contact_size {contact_size:.3g} m > a_max/{STATIC_ZONE_CELLS} "
                         f"= {a_max / STATIC_ZONE_CELLS:.3g} m (a_max = sqrt(2 R delta_max)) for the case R = "
                         f"{case.sphere_radius:.3g} m, 2h1 = {case.film_thickness:.3g} m, E2/E1 = "
                         f"{case.modulus_ratio:.3g}; reduce StaticSettings.contact_size")

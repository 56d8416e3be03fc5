"""What a CalculiX/Abaqus deck models and how it is written: the deck's options, its specification, a written deck.

- `DeckOptions`: how the model is written where the dolfinx settings say nothing: the dialect, the material law,
  friction, the contact law and type, the rigid surface's shape and resolution, the units, the field output;
- `DeckSpec`: what a deck models, as the dolfinx run has it (static: the depth and the load steps; impact: the time
  step, the step's length and the HHT alpha; the mesh, the penalty, the supports);
- `Deck`: a written deck, its text and what a runner needs to read its results.

Two dialects, because the codes differ in a few places (each difference is a comment in the deck):

- "ccx" (CalculiX 2.20, runnable here): ccx expands axisymmetric elements into a 2 degree sector,
  so concentrated values (the point mass, printed reactions) are per 2 degrees: the deck writes
  m_s / 180 and total force = 180 x the printed reaction. The rigid body has a rotation node
  (ROT NODE), fixed. *FRICTION takes a stick slope. ccx prints no reaction at a rigid body's
  reference node: the deck also prints the total force on the rigid band's nodes and the contact
  pair's CF. Deck units mm, N, MPa (see UNITS: ccx's absolute Jacobian threshold);
- "abaqus": concentrated values per full ring (2 pi), the total: m_s itself; no ROT NODE (DOF 6 of
  the reference node fixed), *FRICTION with mu only. Not run here (no Abaqus licence).
"""
from __future__ import annotations

import os
from dataclasses import asdict, dataclass

#: ccx models an axisymmetric part as a 2 degree sector: a concentrated value of the sector times this is the ring's.
CCX_SECTOR_FACTOR = 180.0

DIALECTS = ("ccx", "abaqus")
MATERIALS = ("elastic", "neo-hooke")
CONTACT_LAWS = ("penalty", "hard")
CONTACT_TYPES = ("surface to surface", "node to surface")
RIGID_SHAPES = ("sphere", "paraboloid")

#: Unit systems of the deck: the factor that turns an SI value into the deck's. "mm" (mm, N, MPa, t/mm^3, s) is
#: Abaqus's usual system and keeps element volumes far above ccx's absolute Jacobian threshold (1e-20 in the
#: deck's units: in SI, the 2 degree sector of a 1 um element at the axis falls below it); forces stay in N.
UNITS = {"mm": dict(length=1e3, stress=1e-6, density=1e-12, mass=1e-3, time=1.0, force=1.0,
                    text="mm, N, MPa, t/mm^3, s"),
         "si": dict(length=1.0, stress=1.0, density=1.0, mass=1.0, time=1.0, force=1.0, text="m, N, Pa, kg/m^3, s")}


@dataclass(frozen=True)
class DeckOptions:
    """How the model is written (what the dolfinx settings do not say)."""
    dialect: str = "ccx"                    # "ccx" (CalculiX 2.20) or "abaqus" (module docstring)
    nlgeom: bool = False                    # *STEP, NLGEOM (finite strain); pair it with material="neo-hooke" in ccx
    material: str = "elastic"               # "elastic" (*ELASTIC) or "neo-hooke" (*HYPERELASTIC, NEO HOOKE)
    friction: float = 0.0                   # Coulomb mu; App. A1 uses 0.01 (0: frictionless, no *FRICTION)
    stick_slope: float | None = None        # ccx's *FRICTION stick slope [Pa/m]; None: the normal penalty slope
    contact: str = "penalty"                # "penalty" (pressure = k overclosure, ours) or "hard" (the paper's; ccx
                                            # 2.20 makes it a soft penalty: F(0.4 2h1) 14 % below ours at
                                            # R/2h1 = 30, E2/E1 = 15, h = 2h1/2.5)
    contact_type: str = "surface to surface"  # or "node to surface" (Abaqus; ccx 2.20 crashed on it, SIGSEGV)
    rigid_shape: str = "sphere"             # the rigid surface: "sphere" or "paraboloid" (z = r^2 / 2R)
    segment_factor: float = 0.25            # rigid-surface segment length / contact element size
    cap_factor: float = 1.0                 # rigid-surface radius / fine-zone radius (at most 0.95 R for a sphere)
    cap_density_factor: float = 1e-6        # density of the rigid band / rho_s (its mass is on the *MASS node)
    impact_time_factor: float = 1.3         # impact step length / the theory's contact duration t_t
    units: str = "mm"                       # UNITS: "mm" (mm, N, MPa, t/mm^3, s) or "si"
    field_output: bool = True               # *NODE FILE / *EL FILE (U, S, E) besides the printed sphere force

    def __post_init__(self):
        for name, value, allowed in (("dialect", self.dialect, DIALECTS), ("material", self.material, MATERIALS),
                                     ("contact", self.contact, CONTACT_LAWS),
                                     ("contact_type", self.contact_type, CONTACT_TYPES),
                                     ("rigid_shape", self.rigid_shape, RIGID_SHAPES),
                                     ("units", self.units, tuple(UNITS))):
            if value not in allowed:
                raise ValueError(f"DeckOptions.{name} must be one of {allowed}, got {value!r}")
        if self.friction < 0:
            raise ValueError(f"friction must be >= 0, got {self.friction}")
        if not (0 < self.segment_factor <= 1 and self.cap_factor > 0 and self.impact_time_factor > 0):
            raise ValueError("need 0 < segment_factor <= 1, cap_factor > 0, impact_time_factor > 0")

    @property
    def sector_factor(self) -> float:
        """Ring total / value in the deck for concentrated quantities (180 for ccx's 2 degree sector, 1 for Abaqus)."""
        return CCX_SECTOR_FACTOR if self.dialect == "ccx" else 1.0

    @property
    def scale(self) -> dict:
        """SI -> deck factors (UNITS)."""
        return UNITS[self.units]

    def as_dict(self):
        return asdict(self)


@dataclass(frozen=True)
class DeckSpec:
    """What a deck models, as the dolfinx run has it: the kind ("static": the final depth and load_steps;
    "impact": time_step, total_time and the HHT alpha), the mesh (mesh_settings, outer_radius and the element order),
    the contact penalty (penalty_factor E1'/h), the supports (fixed_bottom; None: fixed for "static", free for
    "impact") and a title for the heading."""
    kind: str
    mesh_settings: object
    outer_radius: float
    order: int = 2
    penalty_factor: float = 100.0
    depth: float | None = None
    load_steps: int = 8
    time_step: float | None = None
    total_time: float | None = None
    alpha: float = -0.05
    fixed_bottom: bool | None = None
    title: str = ""


@dataclass
class Deck:
    """A written deck: its text and what a runner needs to read the results (1-based Abaqus ids)."""
    text: str
    kind: str                 # "static" or "impact"
    options: DeckOptions
    ref_node: int             # the rigid sphere's reference node
    counts: dict              # nodes, elements per type, node/element sets and surfaces (sizes)
    model: dict               # the model's numbers (depth, increments, penalty, mesh settings, ...)

    def write(self, path) -> str:
        path = os.fspath(path)
        os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
        with open(path, "w") as fh:
            fh.write(self.text)
        return path

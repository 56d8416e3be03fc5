"""Named cases and case files: what a user types instead of eleven options.

Presets (`preset(name)`):
- `table-a2:<lambda>`: a Table A2 row (Table A1 materials, R = 0.9 mm, 2h1 = 0.1 mm, the row's h2 and V0),
  e.g. `table-a2:0.6` (the Fig. 9 case). The row lambda = 0.30 is printed with inputs that give 0.526 by Eq. (19)
  (see `make figures-analytic`, table_a2.md); the preset keeps the printed inputs.
- `fig9`: Fig. 9, V0 = 54.398 m/s, h1 = 0.05 mm, h2 = 0.3 mm (= table-a2:0.6).
- `fig11`: Fig. 11, V0 = 0.2 m/s, h1 = 0.05 mm, h2 = 0.3 mm (Table A1 materials).
- `fig12`: Fig. 12, E1 = 6 GPa, E2 = 72 GPa, h1 = 0.05 mm, h2 = 0.3 mm, R = 0.9 mm; Fig. 12 sweeps V0, so the
  preset has no impact velocity: give one (`--impact-velocity`, or `with_(impact_velocity=...)`).

Case files (`load_case(path)`) are TOML with one table `[case]` whose keys are the CoatedPlateCase fields, all in
SI units (the unit is in the comment of `case_file_text`); `preset = "<name>"` inside `[case]` starts from a
preset and the other keys override it.
"""
from __future__ import annotations

import tomllib
from dataclasses import fields
from pathlib import Path

from .case import CoatedPlateCase, table_a1_case
from .table_a2 import TABLE_A2, table_a2_case

#: Units of the CoatedPlateCase fields (SI), for case files and help texts.
UNITS = {"sphere_radius": "m (R)", "sphere_density": "kg/m^3 (rho_s)", "film_thickness": "m (2h1, FULL thickness)",
         "film_youngs_modulus": "Pa (E1)", "film_poisson_ratio": "- (nu1)", "film_density": "kg/m^3 (rho1)",
         "plate_thickness": "m (2h2, FULL thickness)", "plate_youngs_modulus": "Pa (E2)",
         "plate_poisson_ratio": "- (nu2)", "plate_density": "kg/m^3 (rho2)", "impact_velocity": "m/s (V0)",
         "gamma": "- (override of gamma, Eq. 2; omit to use Eqs. 63, 64)"}

FIGURE_PRESETS = {
    "fig9": lambda: table_a1_case(0.3e-3, 54.398),
    "fig11": lambda: table_a1_case(0.3e-3, 0.2),
    "fig12": lambda: table_a1_case(0.3e-3, None, film_youngs_modulus=6e9),
}


def preset_names() -> list[str]:
    return [f"table-a2:{lam:.2f}" for lam, _, _ in TABLE_A2] + list(FIGURE_PRESETS)


def preset(name: str) -> CoatedPlateCase:
    """The named case (see the module docstring); a ValueError lists the valid names."""
    key = name.strip().lower()
    if key in FIGURE_PRESETS:
        return FIGURE_PRESETS[key]()
    if key.startswith("table-a2:"):
        try:
            return table_a2_case(float(key.split(":", 1)[1]))
        except ValueError:
            pass
    raise ValueError(f"unknown preset {name!r}; valid presets: {', '.join(preset_names())}")


def case_from_mapping(values: dict, source: str = "case") -> CoatedPlateCase:
    """A CoatedPlateCase from a mapping of field names (SI), optionally starting from `preset`."""
    values = dict(values)
    names = {f.name for f in fields(CoatedPlateCase)}
    base = preset(values.pop("preset")).as_dict() if "preset" in values else {}
    unknown = sorted(set(values) - names)
    if unknown:
        raise ValueError(f"{source}: unknown key(s) {', '.join(unknown)}; valid keys: preset, {', '.join(sorted(names))}")
    for k, v in values.items():
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            raise ValueError(f"{source}: {k} must be a number in {UNITS[k]}, got {v!r}")
    merged = {**base, **{k: float(v) for k, v in values.items()}}
    missing = sorted(n for n in names - set(merged) if n not in ("impact_velocity", "gamma"))
    if missing:
        raise ValueError(f"{source}: missing key(s) {', '.join(missing)} (or give preset = \"<name>\")")
    return CoatedPlateCase(**merged)


def load_case(path: str | Path) -> CoatedPlateCase:
    """The case of a TOML case file (table [case]); errors name the file and the key."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"case file {path} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"case file {path}: not valid TOML ({exc})") from None
    if "case" not in data or not isinstance(data["case"], dict):
        raise ValueError(f"case file {path}: needs a table [case] with the case fields")
    return case_from_mapping(data["case"], f"case file {path}")


def case_file_text(case: CoatedPlateCase) -> str:
    """A case file for `case` (every field with its SI unit in a comment)."""
    lines = ["# coatimpact case file: SI units throughout", "[case]"]
    for k, v in case.as_dict().items():
        if v is not None:
            lines.append(f"{k} = {float(v)!r}  # {UNITS[k]}")
    return "\n".join(lines) + "\n"

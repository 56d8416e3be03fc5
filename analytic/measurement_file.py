"""A lab's impact measurements as a CSV file: the input of `coatimpact identify --measurements FILE.csv`.

One row per measured quantity per impact, in SI units:

    impact_velocity,quantity,value,standard_uncertainty
    0.5,contact_duration,1.32e-05,1.3e-07
    0.5,restitution,0.93,0.01
    4.0,max_force,310.0,6.2

`quantity` is one of analytic.forward.QUANTITIES (contact_duration, restitution, max_force, max_depth); any number
of impacts of the same sphere on the same plate; a repeated (impact_velocity, quantity) is a repeated measurement.
Blank lines and lines starting with '#' are ignored; extra columns are ignored. A bad file raises a ValueError of
one line naming the file, the line and the column.

Pure Python; imports nothing from fem/.
"""
from __future__ import annotations

import csv
import math
import os

from .forward import QUANTITIES
from .identification import Measurement

#: The columns a measurement file must have.
COLUMNS = ("impact_velocity", "quantity", "value", "standard_uncertainty")


def _number(text: str, where: str, column: str) -> float:
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: column {column!r}: not a number: {text!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{where}: column {column!r}: must be finite, got {text!r}")
    return v


def measurement_of_row(row: dict, where: str) -> Measurement:
    """The Measurement of one row (a dict of COLUMNS); ValueError naming `where` and the column."""
    quantity = (row.get("quantity") or "").strip()
    if quantity not in QUANTITIES:
        raise ValueError(f"{where}: column 'quantity': unknown quantity {quantity!r} (one of {', '.join(QUANTITIES)})")
    values = {c: _number(row.get(c), where, c) for c in ("impact_velocity", "value", "standard_uncertainty")}
    for column in values:
        if values[column] <= 0:
            raise ValueError(f"{where}: column {column!r}: must be > 0, got {row.get(column)!r}")
    try:
        return Measurement(quantity, values["value"], values["standard_uncertainty"], values["impact_velocity"])
    except ValueError as exc:
        raise ValueError(f"{where}: column 'value': {exc}") from None


def read_measurements(path: str | os.PathLike) -> list[Measurement]:
    """The measurements of the CSV file at `path` (the module's format), in file order."""
    try:
        with open(path, newline="") as fh:
            lines = [(n, line) for n, line in enumerate(fh, start=1)
                     if line.strip() and not line.lstrip().startswith("#")]
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the measurement file ({exc.strerror})") from None
    if not lines:
        raise ValueError(f"{path}: no header line; expected the columns {','.join(COLUMNS)}")
    reader = csv.DictReader([line for _, line in lines])
    header = [h.strip() for h in reader.fieldnames or []]
    reader.fieldnames = header
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise ValueError(f"{path}: line {lines[0][0]}: missing column(s) {', '.join(missing)} (the header must name "
                         f"{','.join(COLUMNS)})")
    out = []
    for (n, _), row in zip(lines[1:], reader):
        if None in row or any(row.get(c) is None for c in COLUMNS):
            raise ValueError(f"{path}: line {n}: expected {len(header)} comma-separated values")
        out.append(measurement_of_row(row, f"{path}: line {n}"))
    if not out:
        raise ValueError(f"{path}: no measurement rows after the header")
    return out


__all__ = ["COLUMNS", "read_measurements"]

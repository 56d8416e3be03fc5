"""Plain JSON types from numpy values, dataclasses, paths and findings: one conversion for every JSON the project
writes (the reduced models' results here, and the jobs' reports and records above, coatimpact.runs.text); and one
reader of the package's JSON tables (`read_json`).

Pure numpy; imports nothing from fem/.
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np


def jsonable(x, keep_nonfinite: bool = False):
    """Plain JSON types from numpy scalars/arrays, dataclasses, paths and validity findings; NaN and infinities ->
    None (kept as floats with `keep_nonfinite`: json.dumps writes them as NaN / Infinity)."""
    def plain(v):
        if isinstance(v, dict):
            return {str(k): plain(w) for k, w in v.items()}
        if isinstance(v, (list, tuple)):
            return [plain(w) for w in v]
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            return plain(dataclasses.asdict(v))
        if isinstance(v, np.ndarray):
            return plain(v.tolist())
        if isinstance(v, (np.floating, float)):
            return float(v) if keep_nonfinite or math.isfinite(float(v)) else None
        if isinstance(v, np.integer):
            return int(v)
        if isinstance(v, np.bool_):
            return bool(v)
        if isinstance(v, (str, int, bool)) or v is None:
            return v
        return str(v)
    return plain(x)


def read_json(path: Path, what: str) -> dict | None:
    """The JSON at `path`, None when there is no file; ValueError naming `what` and the file when it is not JSON."""
    if not path.exists():
        return None
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{what} {path}: not JSON ({exc})") from None


__all__ = ["jsonable", "read_json"]

"""Reading CalculiX's text files back: an input deck as keyword blocks, ccx's printed results (.dat), its status
file (.sta).

- `parse_deck` reads any deck back as keyword blocks, `deck_counts` counts what they hold (for tests and the
  deck writers' own counts);
- `parse_dat`: the *NODE PRINT, *EL PRINT and *CONTACT PRINT output of the .dat, by quantity, set and time;
- `parse_sta`: the converged increments and their iterations.
"""
from __future__ import annotations

import re

import numpy as np


def parse_deck(text: str) -> list[tuple[str, dict, list[list[str]]]]:
    """The keyword blocks of a deck: [(KEYWORD, {PARAM: value or None}, [data line fields]), ...], comments
    (**) skipped, keywords and parameter names upper-cased."""
    blocks = []
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            parts = [p.strip() for p in line[1:].split(",")]
            params = {}
            for p in parts[1:]:
                if not p:
                    continue
                k, _, v = p.partition("=")
                params[k.strip().upper()] = v.strip() if _ else None
            blocks.append((parts[0].upper(), params, []))
        elif blocks:
            blocks[-1][2].append([f.strip() for f in line.split(",") if f.strip()])
    return blocks


def deck_counts(blocks) -> dict:
    """Node and element counts, node/element set and surface sizes of parsed blocks (sets by explicit ids or,
    for element surfaces, by entries)."""
    nodes, elements, nsets, elsets, surfaces = 0, {}, {}, {}, {}
    for key, params, data in blocks:
        if key == "NODE":
            nodes += len(data)
        elif key == "ELEMENT":
            t = params.get("TYPE")
            elements[t] = elements.get(t, 0) + len(data)
            if "ELSET" in params:
                elsets[params["ELSET"]] = elsets.get(params["ELSET"], 0) + len(data)
        elif key == "NSET":
            nsets[params["NSET"]] = nsets.get(params["NSET"], 0) + sum(len(d) for d in data)
        elif key == "ELSET":
            elsets[params["ELSET"]] = elsets.get(params["ELSET"], 0) + sum(len(d) for d in data)
        elif key == "SURFACE":
            surfaces[params["NAME"]] = len(data)
    return dict(nodes=nodes, elements=elements, nsets=nsets, elsets=elsets, surfaces=surfaces)


_HEADER = re.compile(r"^\s*(?P<what>[a-z ]+?)\s*\((?P<comp>[^)]*)\)\s*for set (?P<set>\S+) and time\s+(?P<t>\S+)")
_STATS = re.compile(r"^\s*statistics for slave set (?P<slave>\S+), master set (?P<master>\S+) and time\s+(?P<t>\S+)")
_NUMBER = re.compile(r"^\s*[-+]?\d")


def parse_dat(text: str) -> dict:
    """ccx's .dat as {(quantity, set): {time: array of the rows}}; quantity is e.g. 'displacements', 'forces',
    'total force', 'velocities'; the contact statistics as ('contact force', 'SLAVE/MASTER') with the total
    surface force (fx, fy, fz). Node rows keep the node number as the first column."""
    out: dict = {}
    key, t, rows = None, None, []

    def flush():
        if key is not None and rows:
            out.setdefault(key, {})[t] = np.array(rows)

    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        m, s = _HEADER.match(line), _STATS.match(line)
        if m or s:
            flush()
            rows = []
            if m:
                key, t = (m["what"].strip(), m["set"]), float(m["t"])
            else:
                key, t = ("contact force", f"{s['slave']}/{s['master']}"), float(s["t"])
                # the first numeric line after "total surface force ..." holds fx fy fz mx my mz
                j = i + 1
                while j < len(lines) and not _NUMBER.match(lines[j]):
                    j += 1
                if j < len(lines):
                    rows = [[float(v) for v in lines[j].split()[:3]]]
                flush()
                key, rows, i = None, [], j + 1
                continue
        elif key is not None and _NUMBER.match(line):
            rows.append([float(v) for v in line.split()])
        i += 1
    flush()
    return out


def parse_sta(text: str) -> tuple[int, int]:
    """(increments, iterations) of ccx's .sta: one row per converged increment (step, increment, attempts,
    iterations, ...); the iterations summed."""
    incs, its = 0, 0
    for ln in text.splitlines():
        f = ln.split()
        if len(f) >= 7 and f[0].isdigit():
            incs, its = incs + 1, its + int(f[3])
    return incs, its

"""HDF5 results with provenance (inputs, settings, code revision and source hash, library versions, date:
`coatimpact.runs.provenance`).

Besides `write_group` (one group of a shared results file), this module holds the run store used by the
resumable sweeps (`coatimpact.runs.sweep`), usable by any sweep, static or dynamic:

- `write_record(path, arrays, attrs)`: one record per file, written to `<path stem>.tmp`, fsynced, then
  renamed, with two checksums: a content checksum attribute (datasets and attributes) and, in the HDF5 user
  block (the file's first 512 bytes, which HDF5 ignores), the sha256 of the file's remaining bytes;
- `read_record(path, expect)`: the record, or None and the reason (missing, truncated, checksum mismatch,
  unreadable, incomplete, other inputs or other code).

The file checksum is verified before HDF5 parses the file: libhdf5 can crash (SIGSEGV) on a corrupt file,
which would take a sweep down on every rerun instead of redoing the case.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import h5py
import numpy as np

from .provenance import provenance

#: Attribute holding the content checksum of a record (see `content_checksum`).
CHECKSUM_ATTR = "content_sha256"
#: Size of the HDF5 user block holding the file checksum; its first line is FILE_MAGIC + hex digest.
USERBLOCK_SIZE = 512
FILE_MAGIC = b"coatimpact-record v1 sha256="


def write_attrs(obj, attrs: dict) -> None:
    for k, v in attrs.items():
        if v is None:
            v = "None"
        elif isinstance(v, (dict, list, tuple)) and not (isinstance(v, (list, tuple)) and v and
                                                       all(isinstance(x, (int, float)) for x in v)):
            v = json.dumps(v, default=str)
        obj.attrs[k] = v


def write_group(path: str | Path, name: str, arrays: dict, attrs: dict, mode: str = "a") -> None:
    """Write one group `name` (replacing it) with datasets and attributes, plus provenance."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(path, mode) as f:
        if name in f:
            del f[name]
        g = f.create_group(name)
        for k, v in arrays.items():
            g.create_dataset(k, data=np.asarray(v))
        write_attrs(g, {**attrs, **provenance()})
        g.attrs["complete"] = True


# --- the run store: one checksummed record per file -------------------------------------------------------

def temporary_path(path: str | Path) -> Path:
    """Where `write_record` writes before the rename (`case_x.h5` -> `case_x.tmp`); never read as a record."""
    return Path(path).with_suffix(".tmp")


def _canonical(v):
    """A JSON-able, type-preserving form of an HDF5 attribute value (for the checksum)."""
    if isinstance(v, np.ndarray):
        return {"array": v.dtype.str, "shape": list(v.shape), "data": _canonical(v.ravel().tolist())}
    if isinstance(v, np.generic):
        return {"scalar": v.dtype.str, "value": _canonical(v.item())}
    if isinstance(v, (list, tuple)):
        return [_canonical(x) for x in v]
    if isinstance(v, (bytes, bytearray)):
        return {"bytes": bytes(v).hex()}
    if isinstance(v, complex):
        return {"complex": [v.real, v.imag]}
    if v is None or isinstance(v, (str, bool, int, float)):
        return v
    return {"repr": repr(v)}


def _checked_size(obj, what: str, max_bytes: int | None) -> None:
    """Refuse to read an object whose declared size cannot fit in the file (a corrupt dataspace would
    otherwise make h5py allocate it)."""
    if max_bytes is None:
        return
    n = int(np.prod(obj.shape, dtype=np.float64)) * obj.dtype.itemsize if obj.shape is not None else 0
    chunked = isinstance(obj, h5py.Dataset) and obj.chunks is not None
    if n > (1000 * max_bytes if chunked else max_bytes):
        raise ValueError(f"{what} declares {n} bytes in a file of {max_bytes} bytes")


def _attrs_json(obj, max_bytes: int | None, skip: str | None = None) -> str:
    out = {}
    for k in sorted(obj.attrs.keys()):
        if k == skip:
            continue
        _checked_size(obj.attrs.get_id(k), f"attribute {k!r}", max_bytes)
        out[k] = _canonical(obj.attrs[k])
    return json.dumps(out, sort_keys=True)


def _members(obj) -> list[str]:
    names: list[str] = []
    obj.visit(names.append)
    return sorted(names)


def content_checksum(obj, max_bytes: int | None = None) -> str:
    """sha256 (hex) over the names, dtypes, shapes and bytes of every dataset under `obj` (an open h5py File or
    Group) and the JSON of every attribute except CHECKSUM_ATTR. `max_bytes` (the file size) bounds what is read."""
    h = hashlib.sha256()

    def add(tag: str, payload: bytes) -> None:
        h.update(f"{tag}\0{len(payload)}\0".encode())
        h.update(payload)

    add("attrs", _attrs_json(obj, max_bytes, skip=CHECKSUM_ATTR).encode())
    for name in _members(obj):
        member = obj[name]
        if isinstance(member, h5py.Dataset):
            _checked_size(member, f"dataset {name!r}", max_bytes)
            arr = np.asarray(member[()])
            add("dataset", name.encode())
            add("dtype", repr(arr.dtype.descr).encode())
            add("shape", repr(arr.shape).encode())
            add("data", json.dumps(_canonical(arr)).encode() if arr.dtype.kind == "O"
                else np.ascontiguousarray(arr).tobytes())
        else:
            add("group", name.encode())
        add("member attrs", _attrs_json(member, max_bytes).encode())
    return h.hexdigest()


def write_record(path: str | Path, arrays: dict, attrs: dict, complete: bool = True) -> Path:
    """Write one record (datasets `arrays`, attributes `attrs` as by write_attrs, `complete`, and the content
    checksum) to `temporary_path(path)`, fsync it and rename it to `path`. An interrupted write leaves at most the
    temporary file (removed here on an exception), never a `path` that read_record would accept."""
    path = Path(path)
    tmp = temporary_path(path)
    try:
        with h5py.File(tmp, "w", userblock_size=USERBLOCK_SIZE) as f:
            for k, v in arrays.items():
                f.create_dataset(k, data=np.asarray(v))
            write_attrs(f, attrs)
            f.attrs["complete"] = bool(complete)
            f.attrs[CHECKSUM_ATTR] = content_checksum(f)
        with open(tmp, "r+b") as fh:
            fh.seek(USERBLOCK_SIZE)
            digest = hashlib.file_digest(fh, "sha256").hexdigest()
            fh.seek(0)
            fh.write((FILE_MAGIC + digest.encode() + b"\n").ljust(USERBLOCK_SIZE, b"\0"))
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def file_checksum_ok(path: str | Path) -> tuple[bool, str]:
    """Check the sha256 in the user block against the file's bytes, without parsing the HDF5 structure."""
    with open(path, "rb") as fh:
        head = fh.read(USERBLOCK_SIZE)
        if len(head) < USERBLOCK_SIZE:
            return False, f"truncated file ({len(head)} bytes)"
        if not head.startswith(FILE_MAGIC):
            return False, "no file checksum (not written by write_record, or damaged)"
        stored = head[len(FILE_MAGIC):].split(b"\n", 1)[0]
        if hashlib.file_digest(fh, "sha256").hexdigest().encode() != stored:
            return False, "file checksum mismatch (truncated or corrupt file)"
    return True, "ok"


def _decoded(v):
    if isinstance(v, str) and v[:1] in "{[":
        try:
            return json.loads(v)
        except json.JSONDecodeError:
            pass
    return v


def read_record(path: str | Path, expect: dict | None = None,
                allow_incomplete: bool = False) -> tuple[dict | None, str]:
    """(record, "ok") or (None, reason). The record maps dataset names to arrays and attribute names to values
    (JSON attributes decoded). Refused: a missing, unreadable or truncated file, a missing or wrong checksum (the
    file's, checked before HDF5 reads it, then the content attribute), an incomplete record (complete = False;
    accepted with `allow_incomplete`, e.g. a diverged run's partial history) or one whose attributes differ from
    `expect` (e.g. key, source hash)."""
    path = Path(path)
    if not path.is_file():
        return None, "no file"
    try:
        ok, why = file_checksum_ok(path)
        if not ok:
            return None, why
        size = path.stat().st_size
        with h5py.File(path, "r") as f:
            stored = f.attrs.get(CHECKSUM_ATTR)
            if stored is None:
                return None, "no content checksum (written by older code, or damaged)"
            if isinstance(stored, bytes):
                stored = stored.decode("ascii", "replace")
            if content_checksum(f, max_bytes=size) != stored:
                return None, "content checksum mismatch (corrupt or modified file)"
            if not allow_incomplete and not bool(f.attrs.get("complete", False)):
                return None, "incomplete record (complete = False)"
            for k, want in (expect or {}).items():
                got = f.attrs.get(k)
                if got != want:
                    return None, f"{k} differs (file {str(got)[:16]}..., expected {str(want)[:16]}...)"
            out = {name: f[name][()] for name in _members(f) if isinstance(f[name], h5py.Dataset)}
            for k in f.attrs.keys():
                if k != CHECKSUM_ATTR:
                    out[k] = _decoded(f.attrs[k])
            return out, "ok"
    except Exception as exc:  # any failure to read a damaged file means: redo it (the reason is reported)
        text = str(exc).strip()
        return None, f"unreadable ({type(exc).__name__}: {text.splitlines()[0][:200] if text else ''})"

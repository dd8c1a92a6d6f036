"""The HDF5 results store (DESIGN.md section 5).

The store holds trees: a tree is a dict whose values are arrays, numbers or strings
(datasets), dicts (groups), and under the key ``"_attrs"`` a dict of attributes. The
stages turn their results into trees; this module knows HDF5, not the results.

Every stage writes through `transaction`: a new version of the store is built in a
temporary file beside it (the groups the stage does not replace are copied over) and
renamed into place only when the stage has finished, so an interrupted or failed run
leaves the previous store exactly as it was.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path

import h5py
import numpy as np
import scipy

from .. import __version__
from ..errors import StoreError

SCHEMA_VERSION = 1


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def check_store(path: Path) -> dict:
    """The root attributes of an existing store; StoreError if it is not a usable store."""
    path = Path(path)
    if not path.is_file():
        raise StoreError(f"{path}: no results store there; run 'seatfit estimate' first")
    if not h5py.is_hdf5(path):
        raise StoreError(f"{path}: not an HDF5 results store; choose another output path "
                         "or remove the file")
    try:
        with h5py.File(path, "r") as f:
            attrs = {k: f.attrs[k] for k in f.attrs}
    except OSError as exc:
        raise StoreError(f"{path}: cannot be opened as HDF5 ({exc}); it may be damaged") from None
    version = int(attrs.get("schema_version", 0))
    if version > SCHEMA_VERSION:
        raise StoreError(f"{path}: written by a newer seatfit (schema {version}, this one "
                         f"reads {SCHEMA_VERSION}); upgrade seatfit")
    if "study" not in attrs:
        raise StoreError(f"{path}: an HDF5 file but not a seatfit store (no 'study' attribute)")
    return attrs


@contextmanager
def transaction(path: Path, *, study: str, config_text: str, replace: tuple[str, ...] = (),
                force: bool = False):
    """Yield a writable h5py.File holding the new version of the store.

    Parameters
    ----------
    path : the store.
    study, config_text : the study name and config YAML, stored as root attributes.
    replace : top-level groups the caller rewrites; every other group is kept.
    force : replace a store that belongs to another study instead of refusing.
    """
    path = Path(path)
    keep_old = False
    if path.exists():
        attrs = check_store(path)
        if str(attrs["study"]) != study and not force:
            raise StoreError(f"{path}: holds study '{attrs['study']}', not '{study}'; use "
                             "--force to replace it, or write elsewhere with --out")
        keep_old = str(attrs["study"]) == study
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}.{os.getpid()}.tmp.h5"
    try:
        with h5py.File(tmp, "w") as new:
            created = _now()
            if keep_old:
                with h5py.File(path, "r") as old:
                    created = str(old.attrs.get("created", created))
                    for name in old:
                        if name not in replace:
                            old.copy(old[name], new, name=name)
            new.attrs.update({"seatfit_version": __version__, "schema_version": SCHEMA_VERSION,
                              "study": study, "config": config_text, "created": created,
                              "modified": _now()})
            yield new
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_provenance(f: h5py.File, stage: str, inputs: list[Path], seed: int | None = None,
                     argv: list[str] | None = None) -> None:
    """/provenance attrs (the latest stage) and /provenance/<stage> (each stage's own)."""
    record = {
        "stage": stage,
        "argv": json.dumps(list(sys.argv if argv is None else argv)),
        "inputs": json.dumps([{"path": str(p), "sha256": sha256(p)} for p in inputs]),
        "numpy": np.__version__, "scipy": scipy.__version__, "h5py": h5py.__version__,
        "python": sys.version.split()[0], "seed": -1 if seed is None else int(seed),
        "time": _now(),
    }
    group = f.require_group("provenance")
    group.attrs.update(record)
    if stage in group:
        del group[stage]
    group.create_group(stage).attrs.update(record)


ATTRS = "_attrs"


def write_tree(group: h5py.Group, tree: dict) -> None:
    """Write a tree (see module docstring) below ``group``."""
    for key, value in tree.items():
        if key == ATTRS:
            group.attrs.update({k: _attr(v) for k, v in value.items()})
        elif isinstance(value, dict):
            write_tree(group.create_group(key), value)
        elif value is not None:
            data = np.asarray(value)
            if data.dtype.kind == "U":
                data = data.astype(h5py.string_dtype())
            group.create_dataset(key, data=data)


def _attr(value):
    if value is None:
        return "null"
    if isinstance(value, (list, tuple)) and value and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return np.asarray(value, dtype=float)
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    return value


def read_tree(group: h5py.Group, only: tuple[str, ...] | None = None) -> dict:
    """Read a group back as a tree; string datasets come back as str. ``only``: the
    group's items to read (default: all; its attributes are always read)."""
    out: dict = {ATTRS: {k: _decoded(v) for k, v in group.attrs.items()}}
    for key, item in group.items():
        if only is not None and key not in only:
            continue
        if isinstance(item, h5py.Group):
            out[key] = read_tree(item)
        else:
            out[key] = _decoded(item[()])
    return out


def _decoded(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray) and value.dtype.kind == "O":
        return np.array([v.decode() if isinstance(v, bytes) else v for v in value.ravel()],
                        dtype=object).reshape(value.shape)
    return value


def read_group(path: Path, name: str, missing: str) -> dict:
    """The tree of top-level group ``name``; StoreError with ``missing`` if absent."""
    check_store(path)
    with h5py.File(path, "r") as f:
        if name not in f:
            raise StoreError(f"{path}: {missing}")
        return read_tree(f[name])

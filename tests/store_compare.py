"""A results store as a comparable mapping, for the tests of reproducibility."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

# every attribute with one of these names, wherever it sits in the store
IGNORED_ATTRS = {
    "created",      # /: when the store was first written (ISO 8601)
    "modified",     # /: when it was last written
    "time",         # /provenance and /provenance/<stage>: when the stage ran
    "wall_s",       # /fits/<fit_id>: wall time of the fit
}


def _canonical(value, out_dir: str | None):
    """A value in a form compared bit for bit (numbers by dtype, shape and bytes); the
    folder ``out_dir`` in a string replaced by ``<OUT>``."""
    if isinstance(value, bytes):
        value = value.decode()
    if isinstance(value, str):
        return value.replace(out_dir, "<OUT>") if out_dir else value
    array = np.asarray(value)
    if array.dtype.kind == "O":
        return [_canonical(v, out_dir) for v in array.ravel().tolist()], array.shape
    return array.dtype.str, array.shape, array.tobytes()


def store_contents(store: Path, out_dir: Path | None = None, attrs: bool = True) -> dict:
    """{'/path': dataset, '/path@attr': attribute} of everything but IGNORED_ATTRS
    (datasets only with ``attrs=False``). ``out_dir``: the run's folder, which appears in
    the provenance (argv, input paths), written as ``<OUT>``."""
    out = {}
    folder = str(out_dir) if out_dir is not None else None

    def add(name, obj):
        if attrs:
            for key, value in obj.attrs.items():
                if key not in IGNORED_ATTRS:
                    out[f"/{name}@{key}"] = _canonical(value, folder)
        if isinstance(obj, h5py.Dataset):
            out[f"/{name}"] = _canonical(obj[()], folder)

    with h5py.File(store, "r") as f:
        add("", f)
        f.visititems(add)
    return out

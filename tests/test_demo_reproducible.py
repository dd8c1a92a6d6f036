"""`make demo` twice gives the same store, dataset by dataset and attribute by attribute.

The two demos run at once (two `make demo DEMO_OUT=...` processes into sibling folders),
so the test costs about one demo of wall time. Ignored: the timestamps and wall times
named in IGNORED_ATTRS, nothing else. The output folder itself appears in the provenance
(argv, input paths); those attributes are compared with the folder replaced by
``<DEMO_OUT>``. Everything else must be bit-identical.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

# every attribute with one of these names, wherever it sits in the store
IGNORED_ATTRS = {
    "created",      # /: when the store was first written (ISO 8601)
    "modified",     # /: when it was last written
    "time",         # /provenance and /provenance/<stage>: when the stage ran
    "wall_s",       # /fits/<fit_id>: wall time of the fit
}


def _canonical(value, out_dir: str):
    """A value in a form compared bit for bit (numbers by dtype, shape and bytes)."""
    if isinstance(value, bytes):
        value = value.decode()
    if isinstance(value, str):
        return value.replace(out_dir, "<DEMO_OUT>")
    array = np.asarray(value)
    if array.dtype.kind == "O":
        return [_canonical(v, out_dir) for v in array.ravel().tolist()], array.shape
    return array.dtype.str, array.shape, array.tobytes()


def store_contents(store: Path, out_dir: Path) -> dict:
    """{'/path': dataset, '/path@attr': attribute} of everything not in IGNORED_ATTRS."""
    out = {}

    def add(name, obj):
        for key, value in obj.attrs.items():
            if key not in IGNORED_ATTRS:
                out[f"/{name}@{key}"] = _canonical(value, str(out_dir))
        if isinstance(obj, h5py.Dataset):
            out[f"/{name}"] = _canonical(obj[()], str(out_dir))

    with h5py.File(store, "r") as f:
        add("", f)
        f.visititems(add)
    return out


@pytest.mark.slow
def test_make_demo_twice_gives_identical_stores(tmp_path):
    make = shutil.which("make")
    if make is None or not (ROOT / ".venv" / "bin" / "seatfit").exists():
        pytest.skip("needs make and the project's .venv (make install)")
    outs = [tmp_path / "a", tmp_path / "b"]          # siblings: the same relative paths
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    # -o: never reinstall the venv from inside the test (two installs at once would clash)
    procs = [subprocess.Popen([make, "-o", ".venv/.installed", "demo", f"DEMO_OUT={out}"],
                              cwd=ROOT, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True) for out in outs]
    logs = [p.communicate()[0] for p in procs]
    for p, log in zip(procs, logs):
        assert p.returncode == 0, log[-3000:]

    a, b = (store_contents(out / "demo.h5", out) for out in outs)
    assert a.keys() == b.keys()
    assert sum(k.startswith("/fits/") for k in a) > 100     # the demo's fits are in there
    assert [k for k in a if a[k] != b[k]] == []
    # the config diagnose wrote (refitted by the demo) is the same file too
    assert (outs[0] / "demo-suggested.yaml").read_bytes() == \
        (outs[1] / "demo-suggested.yaml").read_bytes()

"""Hardening: interrupted fits and reproducible runs (bad inputs: tests/bad_inputs/)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from conftest import write_config
from store_compare import store_contents
from seatfit.cli import main


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


# bad inputs (kN declared as N, a newer schema, bad model files, bounds) and the
# data-quality warnings are cases of the corpus in tests/bad_inputs/ (test_bad_inputs.py)


# --- interrupted fits -------------------------------------------------------------------

def _seatfit():
    exe = Path(sys.executable).parent / "seatfit"
    if not exe.exists():
        pytest.skip("the seatfit console script is not installed in this environment")
    return str(exe)


def test_killing_fit_at_random_moments_never_damages_the_store(study):
    exe = _seatfit()
    path, config = study
    config["model"] = {"name": "lateral-3dof-B"}
    config["fit"] = {"targets": ["am"], "optimizer": "ga", "seed": 1,
                     "options": {"pop_size": 40, "elites": 4, "generations": 30}}
    write_config(path, config)
    assert run("estimate", path, "--quiet").exit_code == 0
    store = path.parent / "results" / "store.h5"
    before = store_contents(store, attrs=False)
    rng = np.random.default_rng(12)
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    for _ in range(10):
        proc = subprocess.Popen([exe, "fit", str(path), "--quiet"], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(float(rng.uniform(0.2, 3.0)))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        now = store_contents(store, attrs=False)   # opens, and holds what it held
        assert {k: v for k, v in now.items() if k in before} == before
    leftovers = [p.name for p in store.parent.iterdir() if p.name != "store.h5"]
    done = subprocess.run([exe, "fit", str(path), "--quiet"], env=env, capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    with h5py.File(store, "r") as f:
        assert len(f["fits"]) >= 1
    # a killed writer can leave its own temporary file; it never replaces the store
    assert all(name.startswith(".store.h5.") for name in leftovers)


# --- reproducibility ------------------------------------------------------------------------

def test_the_same_run_twice_gives_identical_stores(study, tmp_path):
    """Two folders with the same files: everything but the timestamps and wall times
    (store_compare.IGNORED_ATTRS) is bit-identical, provenance included."""
    import shutil
    path, config = study
    config["model"] = {"name": "lateral-3dof-B"}
    config["fit"] = {"targets": ["am"], "optimizer": "hom", "seed": 4,
                     "options": {"pop_size": 20, "elites": 2, "generations": 5}}
    folders = [tmp_path / "a", tmp_path / "b"]
    for folder in folders:
        folder.mkdir()
        for f in path.parent.iterdir():
            if f.is_file():
                shutil.copy(f, folder / f.name)
        write_config(folder / "study.yaml", config)
        assert run("run", folder / "study.yaml", "--quiet").exit_code == 0
    a, b = (store_contents(f / config["output"], f) for f in folders)
    assert a.keys() == b.keys() and len(a) > 20
    assert [k for k in a if a[k] != b[k]] == []

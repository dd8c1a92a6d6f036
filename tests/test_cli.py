"""The estimate command: output, JSON, and clear one-line errors for bad input."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import pytest
from click.testing import CliRunner

from conftest import write_config
from seatfit.cli import main


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_estimate_prints_a_row_per_session_and_quantity(study):
    path, _ = study
    result = run("estimate", path)
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert lines[0].split()[:3] == ["session", "quantity", "band"]
    rows = [line.split() for line in lines[1:-1]]
    assert [(r[0], r[1]) for r in rows] == [("s1", "am"), ("s1", "torso"),
                                            ("s1", "torso_single_rate")]
    assert rows[0][2] == "0.5-15" and rows[0][3] == "0.125" and rows[0][4] == "9"
    assert lines[-1].startswith("wrote ")


def test_estimate_json_has_the_documented_shape(study):
    path, _ = study
    result = run("estimate", path, "--json")
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert set(out) == {"store", "sessions"}
    am = out["sessions"]["s1"]["am"]
    assert set(am) == {"band_hz", "df_hz", "n_avg", "coherence_min", "coherence_median"}
    assert am["band_hz"] == [0.5, 15.0] and am["df_hz"] == 0.125 and am["n_avg"] == 9
    assert 0.9 < am["coherence_min"] <= am["coherence_median"] <= 1.0
    assert Path(out["store"]).is_file()


def test_out_option_writes_elsewhere(study, tmp_path):
    path, _ = study
    target = tmp_path / "other" / "x.h5"
    assert run("estimate", path, "--out", target, "--quiet").exit_code == 0
    assert target.is_file() and not (path.parent / "results" / "store.h5").exists()


def test_force_replaces_a_store_of_another_study(study):
    path, config = study
    assert run("estimate", path, "--quiet").exit_code == 0
    config["study"] = "another-study"
    write_config(path, config)
    # without --force it is refused: case store/another_study of tests/bad_inputs/
    assert run("estimate", path, "--force", "--quiet").exit_code == 0
    with h5py.File(path.parent / "results" / "store.h5", "r") as f:
        assert f.attrs["study"] == "another-study"


# --- bad inputs: the corpus in tests/bad_inputs/ (test_bad_inputs.py) ---------------------

def test_all_config_problems_are_reported_at_once(study):
    path, config = study
    config["estimate"]["window"] = "hanning"
    config["estimate"]["overlap"] = 2
    config["channels"]["seat_acc"]["units"] = "furlongs"
    config["bogus"] = 1
    write_config(path, config)
    result = run("estimate", path)
    assert result.exit_code == 1
    for part in ("estimate.window", "estimate.overlap", "bogus: unknown key"):
        assert part in result.output
    assert "problems in the config" in result.output


def test_verbose_shows_the_traceback(study):
    path, config = study
    config["estimate"]["window"] = "hanning"
    write_config(path, config)
    result = CliRunner().invoke(main, ["estimate", str(path), "--verbose"])
    assert result.exit_code == 1
    assert "Traceback" in result.output and "error: " in result.output


def test_installed_entry_point_runs_estimate(study):
    exe = Path(sys.executable).parent / "seatfit"
    exe = str(exe) if exe.exists() else shutil.which("seatfit")
    if exe is None:
        pytest.skip("the seatfit console script is not installed in this environment")
    path, _ = study
    done = subprocess.run([exe, "estimate", str(path), "--json"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["sessions"]["s1"]["am"]["n_avg"] == 9
    bad = subprocess.run([exe, "estimate", str(path.parent / "missing.yaml")],
                         capture_output=True, text=True)
    assert bad.returncode == 1 and bad.stderr.startswith("error: ") and not bad.stdout


# the threads OpenBLAS (numpy's wheel) started with, else what the environment asks for
BLAS_THREADS = """
import ctypes, glob, os, sys
import seatfit.cli
import numpy
assert "numpy" in sys.modules
libs = glob.glob(os.path.join(os.path.dirname(numpy.__file__), "..", "numpy.libs",
                              "*openblas*"))
try:
    print(ctypes.CDLL(libs[0]).scipy_openblas_get_num_threads64_())
except (IndexError, OSError, AttributeError):
    print(os.environ["OPENBLAS_NUM_THREADS"])
"""


@pytest.mark.parametrize("user_value", [None, "2"])
def test_the_command_line_asks_for_one_blas_thread_unless_the_user_chose(user_value):
    """seatfit/threads.py: set before numpy loads, so OpenBLAS starts one thread; a
    value the user set is kept."""
    import os
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    if user_value:
        env["OPENBLAS_NUM_THREADS"] = user_value
    out = subprocess.run([sys.executable, "-c", BLAS_THREADS], env=env, capture_output=True,
                         text=True, check=True).stdout.split()
    assert out == [user_value or "1"]

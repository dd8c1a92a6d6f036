"""Shared test fixtures: a small study on disk whose true responses are known exactly."""

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from hypothesis import settings

# property tests draw the same examples on every run (CI must not flake on a new draw)
settings.register_profile("seatfit", derandomize=True, print_blob=True)
settings.load_profile("seatfit")

G0 = 9.80665
FS_FINE = 16_000.0           # common multiple of 1 kHz and 128 Hz
TRUTH = {"m0": 5.0, "m1": 20.0, "k1": 2.0e4, "c1": 800.0, "m2": 25.0, "k2": 1.2e4, "c2": 600.0}


def two_dof_response(freq_hz, p=TRUTH):
    """Exact base-excited 2-DOF chain: (transmissibility of m2, apparent mass incl. m0).

    Convention exp(+j w t); absolute displacements per unit base displacement.
    """
    w = 2 * np.pi * np.asarray(freq_hz, dtype=float)
    z1 = p["k1"] + 1j * w * p["c1"]
    z2 = p["k2"] + 1j * w * p["c2"]
    d2 = z2 - w ** 2 * p["m2"]
    det = (z1 + z2 - w ** 2 * p["m1"]) * d2 - z2 ** 2
    y1 = z1 * d2 / det
    y2 = z2 * y1 / d2
    return y2, p["m0"] + p["m1"] * y1 + p["m2"] * y2


def band_limited_signals(duration_s, seed, lo_hz=0.3, hi_hz=20.0, rms=1.0):
    """Exact samples, at 16 kHz, of a random-phase multisine base acceleration and responses.

    Returns t, base acceleration, m2 acceleration, force on the body (m0 + m1 + m2 inertia).
    """
    n = int(round(duration_s * FS_FINE))
    f = np.fft.rfftfreq(n, 1 / FS_FINE)
    rng = np.random.default_rng(seed)
    X = np.zeros(len(f), complex)
    band = (f >= lo_hz) & (f <= hi_hz)
    X[band] = np.exp(2j * np.pi * rng.random(band.sum()))     # random phase, flat spectrum
    T, AM = two_dof_response(f)
    x = np.fft.irfft(X, n)
    scale = rms / np.std(x)
    return (np.arange(n) / FS_FINE, x * scale, np.fft.irfft(X * T, n) * scale,
            np.fft.irfft(X * AM, n) * scale)


def write_csv(path: Path, columns: dict, fmt="%.9g"):
    pd.DataFrame(columns).to_csv(path, index=False, float_format=fmt)


def make_study(folder: Path, *, duration_s=40.0, seed=1, plate_mass_kg=32.2,
               imu_start_s=0.25, noise=0.0, sessions=("s1",)):
    """Write a study: a 1 kHz plate log and a 128 Hz IMU log per session, and study.yaml.

    Returns (config path, config dict). The plate log also carries the m2 acceleration
    at 1 kHz (column torso_1k) for single-rate comparisons.
    """
    folder.mkdir(parents=True, exist_ok=True)
    raw_sessions = []
    for k, sid in enumerate(sessions):
        t, ab, a2, force = band_limited_signals(duration_s, seed + k)
        rng = np.random.default_rng(100 + seed + k)
        plate_idx = slice(None, None, 16)          # 16 kHz -> 1 kHz
        n_p = len(t[plate_idx])
        write_csv(folder / f"{sid}_plate.csv", {
            "t_s": t[plate_idx],
            "Ay": ab[plate_idx] + noise * rng.standard_normal(n_p),
            "Fy": force[plate_idx] + plate_mass_kg * ab[plate_idx] + 3.0
                  + 10 * noise * rng.standard_normal(n_p),
            "torso_1k": a2[plate_idx] + noise * rng.standard_normal(n_p),
        })
        start = int(round(imu_start_s * FS_FINE))
        imu_idx = slice(start, None, 125)          # 16 kHz -> 128 Hz, started later
        n_i = len(t[imu_idx])
        write_csv(folder / f"{sid}_imu.csv", {
            "time": t[imu_idx],
            "torso_y": a2[imu_idx] / G0 + 0.01 + noise / G0 * rng.standard_normal(n_i),
        })
        raw_sessions.append({"id": sid, "subject": "p1", "magnitude": 1.0, "logs": {
            "plate": {"path": f"{sid}_plate.csv", "time": "t_s"},
            "imu": {"path": f"{sid}_imu.csv", "time": "time"}}})
    config = {
        "study": "test-study",
        "output": "results/store.h5",
        "sessions": raw_sessions,
        "channels": {
            "seat_acc": {"log": "plate", "column": "Ay", "units": "m/s^2"},
            "seat_force": {"log": "plate", "column": "Fy", "units": "N"},
            "torso_1k": {"log": "plate", "column": "torso_1k", "units": "m/s^2"},
            "torso_acc": {"log": "imu", "column": "torso_y", "units": "g"},
        },
        "estimate": {
            "window": "hann", "segment_s": 8.0, "overlap": 0.5, "estimator": "H1",
            "band_hz": [0.5, 15.0],
            "quantities": [
                {"name": "am", "kind": "apparent_mass", "force": "seat_force",
                 "acceleration": "seat_acc", "plate_mass_kg": plate_mass_kg},
                {"name": "torso", "kind": "transmissibility", "input": "seat_acc",
                 "output": "torso_acc"},
                {"name": "torso_single_rate", "kind": "transmissibility", "input": "seat_acc",
                 "output": "torso_1k"},
            ],
        },
    }
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path, config


def write_config(path: Path, config: dict) -> Path:
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def copy_study_files(src: Path, folder: Path) -> None:
    """The template study's files (its logs) into ``folder``, beside a config written there."""
    for f in src.iterdir():
        if f.is_file():
            shutil.copy(f, folder / f.name)


@pytest.fixture(scope="session")
def study_template(tmp_path_factory):
    """A study written once per test session (copy it before changing it)."""
    folder = tmp_path_factory.mktemp("template")
    path, config = make_study(folder)
    return folder, config


@pytest.fixture
def study(tmp_path, study_template):
    """A fresh copy of the template study: (config path, config dict)."""
    import copy
    import shutil

    folder, config = study_template
    for f in folder.iterdir():
        if f.is_file():
            shutil.copy(f, tmp_path / f.name)
    return tmp_path / "study.yaml", copy.deepcopy(config)


def shipped_config(name: str, folder: Path, **changes) -> tuple[Path, dict]:
    """A copy of configs/<name> reading the sample data in place, storing into ``folder``.

    ``changes`` replace top-level sections (after the copy).
    """
    root = Path(__file__).resolve().parents[1]
    raw = yaml.safe_load((root / "configs" / name).read_text())
    for s in raw["sessions"]:
        for log in s["logs"].values():
            log["path"] = str((root / "configs" / log["path"]).resolve())
    raw["output"] = str(folder / "store.h5")
    raw.update(changes)
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path, raw


from seatfit.config import load_config                          # noqa: E402
from seatfit.effects import apply_effects                       # noqa: E402
from seatfit.io.store import transaction, write_tree            # noqa: E402
from seatfit.models.mechanism import build                      # noqa: E402
from seatfit.models.spec import load_model                      # noqa: E402
from seatfit.spectral.frf import FRF                            # noqa: E402
from seatfit.spectral.resolution import blurred                 # noqa: E402


def welch_expected(H_of, freq_hz, window="hann"):
    """What a Welch estimate made with ``window`` expects of a response ``H_of(f)`` at
    the lines ``freq_hz`` (1/segment apart): the response averaged over the window's
    spectral window (``spectral.resolution.blurred``, checked against scipy's Welch
    estimate of a time history in test_diagnose_judged.py). Synthetic estimates are made
    so, as the estimate stage would make them: diagnose takes that blurring out."""
    return blurred(H_of, np.asarray(freq_hz, dtype=float), window)[0]

# a one-session study with a hidden effect that diagnose finds in seconds (test_lineage,
# test_diagnose's stage checks): vertical-sdof + an attached mass at the base, 1 % noise
SDOF_FREQ = np.linspace(0.25, 10.0, 40)
SDOF_ERROR = 0.01
SDOF_HIDDEN = {"effect": "attached_mass", "at": "base", "f0_hz": 8.0, "mass_kg": 5.0,
               "zeta": 0.1}


def hidden_effect_study(folder, study_template):
    """One session of vertical-sdof + SDOF_HIDDEN as /spectra (a Hann Welch estimate's
    expectation, :func:`welch_expected`, plus 1 % noise); the config fits the base model."""
    src, config = study_template
    copy_study_files(src, folder)
    path = folder / "study.yaml"
    config = dict(config, sessions=[dict(config["sessions"][0], id="e1", magnitude=1.0)],
                  model={"name": "vertical-sdof"},
                  fit={"targets": ["am"], "objective": "qe_complex", "optimizer": "multistart",
                       "seed": 3, "per": "session"})
    write_config(path, config)
    spec = apply_effects(load_model("vertical-sdof"), [SDOF_HIDDEN])
    values = {n: p.value for n, p in spec.parameters.items()}
    H = welch_expected(lambda f: build(spec).frf(f, values, outputs=["apparent_mass"])
                       ["apparent_mass"], SDOF_FREQ)
    rng = np.random.default_rng(0)
    z = rng.standard_normal(H.size) + 1j * rng.standard_normal(H.size)
    H = H + SDOF_ERROR * np.abs(H) * z
    cfg = load_config(path)
    n = SDOF_FREQ.size
    with transaction(cfg.output, study=cfg.study, config_text=cfg.text) as f:
        frf = FRF(SDOF_FREQ, H, "kg", np.full(n, 0.99), np.full(n, SDOF_ERROR), 20,
                  np.full(n, 1.0 / (SDOF_FREQ[-1] - SDOF_FREQ[0])))
        write_tree(f.create_group("spectra/e1/am"), frf.to_tree())
    return path

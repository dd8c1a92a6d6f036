"""Make the synthetic localised apparent-mass study in sample_data/localised/data/.

One subject on a rigid seat whose pan is three force plates (ischial tuberosities, mid
thighs, front thighs), each measuring a vertical and a fore-aft force; vertical random
seat vibration at three magnitudes, 60 s each; the read-out writes one log per run with
the seat accelerometer, the six plate forces and their sums over the seat pan (what
configs/vertical-8dof-localised.yaml reads). What the data hide is in ``truth.py``; the
recordings are described in README.md.

Every run's excitation and instrument noise come from its own child of one
``numpy.random.SeedSequence(truth.LOCALISED_SEED)``: re-running writes the same bytes, and
one run can be written alone (``sessions``).

Run: python sample_data/make_localised_data.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import truth  # noqa: E402  (the constants the tests import too)

from seatfit.simulate import random_excitation, simulate  # noqa: E402
from seatfit.io.logs import write_log  # noqa: E402
from seatfit.simulate.instruments import PlateSpec, plate_log  # noqa: E402

# plate channel -> model output whose numerator it records (force on the body, N)
PLATES = {"Fz_it": "AMzzt", "Fz_mid": "AMzzm", "Fz_front": "AMzzf",
          "Fx_it": "AMzxt", "Fx_mid": "AMzxm", "Fx_front": "AMzxf"}
TOTALS = {"Fz_total": ("Fz_it", "Fz_mid", "Fz_front"),
          "Fx_total": ("Fx_it", "Fx_mid", "Fx_front")}
ACC = "Az_seat"
COLUMNS = ("t_s", ACC, *TOTALS, *PLATES)
# each plate's read-out: inertia of the top plates already cancelled (plate_mass_kg 0),
# a zero offset of up to 2 N per channel, noise 0.3 N rms (vertical) and 0.05 N rms
# (fore-aft, a more sensitive range); seat accelerometer 0.005 m/s^2 rms noise, offset
# up to 0.02 m/s^2
PLATE = PlateSpec(fs=truth.LOCALISED_FS_HZ, plate_mass_kg=0.0, force_noise_n=0.3,
                  force_bias_n=2.0, acc_noise=0.005, acc_bias=0.02)
FORE_AFT_NOISE_N = {c: 0.05 for c in PLATES if c.startswith("Fx")}
# written to 0.1 mm/s^2, 10 mN (vertical) and 1 mN (fore-aft)
DECIMALS = {ACC: 4, **{c: 2 if c.startswith("Fz") else 3 for c in (*PLATES, *TOTALS)}}


def session_ids() -> list[str]:
    return [f"s01-e{j + 1}" for j in range(len(truth.LOCALISED_MAGNITUDES))]


def log_path(out: Path, sid: str) -> Path:
    return out / "data" / f"{sid}_plates.csv.gz"


def make_localised(out: Path = HERE / "localised", sessions=None) -> list[Path]:
    """Write the runs ``sessions`` (default all) under ``out/data``; the paths written."""
    spec = truth.localised_truth_spec()
    ids = session_ids()
    unknown = sorted(set(sessions or ()) - set(ids))
    if unknown:
        raise ValueError(f"unknown sessions {unknown}; expected some of {ids}")
    streams = np.random.SeedSequence(truth.LOCALISED_SEED).spawn(len(ids))
    fs = truth.LOCALISED_FS_HZ
    written = []
    for sid, magnitude, stream in zip(ids, truth.LOCALISED_MAGNITUDES, streams):
        if sessions is not None and sid not in sessions:
            continue
        rng = np.random.default_rng(stream)
        motion = random_excitation(truth.LOCALISED_DURATION_S, fs, magnitude, rng,
                                   truth.LOCALISED_BAND_HZ)
        response = simulate(spec, motion, outputs=list(PLATES.values()))
        frame = plate_log(fs, {c: response.outputs[o] for c, o in PLATES.items()}, ACC,
                          motion.acceleration, rng, PLATE,
                          force_noise_n=FORE_AFT_NOISE_N).round(DECIMALS)
        for total, parts in TOTALS.items():       # the read-out sums the three plates
            frame[total] = frame[list(parts)].sum(axis=1).round(DECIMALS[total])
        path = log_path(out, sid)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_log(frame[list(COLUMNS)], path, "t_s", fs)
        written.append(path)
    return written


if __name__ == "__main__":
    for p in make_localised():
        print(f"wrote {p} ({p.stat().st_size / 1e3:.0f} kB)")

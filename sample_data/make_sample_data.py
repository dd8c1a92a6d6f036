"""Make the synthetic studies in sample_data/lateral/ and sample_data/vertical/.

Fixed seed: re-running writes the same bytes. What the data hide is in ``truth.py``
(next to this file); the recordings are described in README.md.

Run: python sample_data/make_sample_data.py [lateral] [vertical]
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import truth  # noqa: E402  (the constants the tests import too)

from seatfit.stages.simulate import simulate_study  # noqa: E402


def make_lateral(out: Path = HERE / "lateral"):
    """Lateral (y) apparent-mass study: 2 subjects x 0.30, 0.98, 1.92 m/s^2, 65 s."""
    spec = truth.lateral_truth_spec()
    return simulate_study(
        spec, out, magnitudes=truth.LATERAL_MAGNITUDES, duration_s=truth.LATERAL_DURATION_S,
        subject_params=truth.lateral_subject_params(spec), seed=truth.SEED,
        excitation_band_hz=(0.2, 30.0), analysis_band_hz=(0.25, 10.0), segment_s=8.0,
        model_name=truth.LATERAL_MODEL, study="lateral",
        fit={"targets": ["am"], "objective": "qe_complex", "optimizer": "gradient",
             "seed": 1, "per": "session"},
        write_truth=False)


def vertical_available() -> bool:
    """True when the vertical-7dof catalog model exists and loads."""
    from seatfit.errors import SeatfitError
    try:
        truth.vertical_truth_spec()
    except SeatfitError:
        return False
    return True


def make_vertical(out: Path = HERE / "vertical"):
    """Vertical IMU transmissibility study: 1 subject x 0.5, 2.0 m/s^2, 65 s."""
    spec = truth.vertical_truth_spec()
    return simulate_study(
        spec, out, magnitudes=truth.VERTICAL_MAGNITUDES,
        duration_s=truth.VERTICAL_DURATION_S, subjects=1, seed=truth.SEED + 1,
        excitation_band_hz=(0.5, 30.0), analysis_band_hz=(0.5, 20.0), segment_s=8.0,
        model_name=truth.VERTICAL_MODEL, study="vertical",
        fit={"targets": ["head", "trunk", "thigh", "leg"], "objective": "nie",
             "optimizer": "gradient", "seed": 1, "per": "session"},
        write_truth=False)


def main(argv: list[str]) -> None:
    which = argv or ["lateral", "vertical"]
    for name in which:
        if name == "lateral":
            files = make_lateral()
        elif name == "vertical":
            if not vertical_available():
                print("vertical-7dof is not in the catalog yet: skipped sample_data/vertical")
                continue
            files = make_vertical()
        else:
            raise SystemExit(f"unknown study {name!r}; expected lateral and/or vertical")
        print(f"wrote {len(files.sessions)} sessions and {files.config}")


if __name__ == "__main__":
    main(sys.argv[1:])

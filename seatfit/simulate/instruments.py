"""What the instruments record: IMUs and a force plate, as raw device logs.

* **IMU** (:func:`imu_log`): acceleration along its sensing axis in g, sampled at its own
  rate (default 128 Hz) through its own anti-alias filter and decimator; an accelerometer
  reads specific force, so a vertical (z-up) axis reads +1 g at rest; each channel has a
  small constant bias and white noise (given as a noise density, g/sqrt(Hz)). The IMU
  starts later than the plate (``start_s``) and stops earlier (``stop_early_s``), as
  separately started devices do; its time column is in seconds of the plate's clock.
* **Force plate** (:func:`plate_log`): the force on its top plate in N, which includes
  the plate's own inertia (``plate_mass_kg`` times the plate acceleration; the estimate
  stage subtracts it with ``plate_mass_kg``), with a bias and white noise, and the
  plate accelerometer in m/s^2 with a bias and noise, at 1 kHz.

Values are written with 6 significant digits (``%.6g``), as loggers do.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Mapping

import numpy as np
import pandas as pd
from scipy import signal

from seatfit.simulate.signals import SimulationError

G0 = 9.80665                       # standard gravity, m/s^2


@dataclass(frozen=True)
class ImuSpec:
    """An IMU's recording settings (rates in Hz, noise density in g/sqrt(Hz))."""

    fs: float = 128.0
    noise_density_g: float = 150e-6     # ~ MEMS accelerometer, 150 ug/sqrt(Hz)
    bias_g: float = 0.01                # bias drawn uniformly in [-bias_g, bias_g]
    start_s: float = 0.25
    stop_early_s: float = 0.25


@dataclass(frozen=True)
class PlateSpec:
    """A force plate's recording settings."""

    fs: float = 1000.0
    plate_mass_kg: float = 32.2
    force_noise_n: float = 0.5          # rms, N
    force_bias_n: float = 15.0          # bias drawn uniformly in [-b, b], N
    acc_noise: float = 0.005            # rms, m/s^2
    acc_bias: float = 0.02              # bias drawn uniformly in [-b, b], m/s^2


def _decimate(x: np.ndarray, fs_from: float, fs_to: float) -> np.ndarray:
    ratio = Fraction(fs_to / fs_from).limit_denominator(10000)
    if abs(float(ratio) * fs_from - fs_to) > 1e-9 * fs_to:
        raise SimulationError(f"an IMU at {fs_to:g} Hz cannot be sampled from a simulation "
                              f"at {fs_from:g} Hz (no exact rational ratio)")
    if ratio == 1:
        return x.copy()
    return signal.resample_poly(x, ratio.numerator, ratio.denominator, padtype="line")


def imu_log(fs_sim: float, channels: Mapping[str, np.ndarray], rng: np.random.Generator,
            gravity_g: Mapping[str, float] | None = None, spec: ImuSpec = ImuSpec(),
            time_column: str = "time") -> pd.DataFrame:
    """An IMU log: ``time`` (s) and one column per sensing axis, in g.

    Parameters
    ----------
    fs_sim : rate of the simulated signals, Hz.
    channels : column name -> acceleration along the sensing axis, m/s^2.
    rng : source of the bias and noise.
    gravity_g : column name -> gravity component along the axis, g (1.0 for a z-up
        axis, 0 for horizontal axes; default 0).
    spec : rate, noise, bias and start/stop of the device.
    """
    gravity_g = dict(gravity_g or {})
    unknown = sorted(set(gravity_g) - set(channels))
    if unknown:
        raise SimulationError(f"gravity given for unknown IMU channels {unknown}")
    sampled = {name: _decimate(np.asarray(x, float), fs_sim, spec.fs)
               for name, x in channels.items()}
    n = min(len(x) for x in sampled.values())
    first = int(round(spec.start_s * spec.fs))
    last = n - int(round(spec.stop_early_s * spec.fs))
    if last - first < 16:
        raise SimulationError("the IMU record is too short after its start and stop offsets")
    noise_rms = spec.noise_density_g * np.sqrt(spec.fs / 2.0)
    out = {time_column: np.arange(first, last) / spec.fs}
    for name, x in sampled.items():
        bias = rng.uniform(-spec.bias_g, spec.bias_g)
        noise = noise_rms * rng.standard_normal(last - first)
        out[name] = x[first:last] / G0 + gravity_g.get(name, 0.0) + bias + noise
    return pd.DataFrame(out)


def plate_log(fs_sim: float, force_n: Mapping[str, np.ndarray], acc_column: str,
              plate_acc: np.ndarray, rng: np.random.Generator, spec: PlateSpec = PlateSpec(),
              time_column: str = "t_s",
              force_noise_n: Mapping[str, float] | None = None) -> pd.DataFrame:
    """A force-plate log: time (s), the plate acceleration (m/s^2) and forces (N).

    Parameters
    ----------
    fs_sim : rate of the simulated signals; must equal the plate's rate, Hz.
    force_n : column name -> force the body puts on the plate, N (the plate's own
        inertia is added here).
    acc_column : name of the plate accelerometer column.
    plate_acc : plate (base) acceleration, m/s^2.
    rng : source of the bias and noise.
    force_noise_n : column name -> rms noise of that channel, N, where it differs from
        ``spec.force_noise_n`` (e.g. the more sensitive fore-aft channels of a plate).
    """
    noise_n = dict(force_noise_n or {})
    unknown = sorted(set(noise_n) - set(force_n))
    if unknown:
        raise SimulationError(f"force noise given for unknown plate channels {unknown}")
    if abs(fs_sim - spec.fs) > 1e-9 * spec.fs:
        raise SimulationError(f"the force plate records at {spec.fs:g} Hz; simulate at that "
                              f"rate (got {fs_sim:g} Hz)")
    n = len(plate_acc)
    out = {time_column: np.arange(n) / spec.fs}
    acc_bias = rng.uniform(-spec.acc_bias, spec.acc_bias)
    out[acc_column] = plate_acc + acc_bias + spec.acc_noise * rng.standard_normal(n)
    for name, force in force_n.items():
        bias = rng.uniform(-spec.force_bias_n, spec.force_bias_n)
        out[name] = (force + spec.plate_mass_kg * plate_acc + bias
                     + noise_n.get(name, spec.force_noise_n) * rng.standard_normal(n))
    return pd.DataFrame(out)

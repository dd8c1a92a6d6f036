"""The simulate stage: a synthetic study on disk, raw device logs of every session and a
study config.

:func:`simulate_study` runs a model for subjects x vibration magnitudes and writes, per
session, what a laboratory's devices would have written (see
:mod:`seatfit.simulate.instruments`), plus ``study.yaml`` that reads them:

* a model with an ``apparent_mass`` output: a force-plate log at 1 kHz (plate
  acceleration ``A<axis>_plate``, force ``F<axis>_total`` including the plate's mass; a
  localised apparent mass adds ``F<axis>_<output>``) and one IMU log at 128 Hz with a
  channel per transmissibility output;
* a model without one: one IMU log with a seat channel (``seat_<axis>``) and a channel
  per body output.

Randomness: one ``numpy.random.SeedSequence(seed)``; subject parameters and every
session get their own child stream, so the same seed writes the same bytes.
"""

from __future__ import annotations

import ast
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import yaml

from seatfit.models.spec import ModelSpec, load_model
from seatfit.io.logs import write_log
from seatfit.simulate.instruments import ImuSpec, PlateSpec, imu_log, plate_log
from seatfit.simulate.response import simulate
from seatfit.simulate.signals import SimulationError, random_excitation


@dataclass(frozen=True)
class SessionTruth:
    """What a simulated session really was."""

    id: str
    subject: str
    magnitude: float                   # target unweighted rms, m/s^2
    params: dict[str, float]           # the model's parameter values (SI)
    logs: dict[str, str]               # log name -> file (relative to the study folder)


@dataclass(frozen=True)
class StudyFiles:
    config: Path
    sessions: tuple[SessionTruth, ...]
    model: str                         # what the config's model section names


_SAFE = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin,
         "acos": math.acos, "atan": math.atan, "atan2": math.atan2, "sqrt": math.sqrt,
         "exp": math.exp, "log": math.log, "radians": math.radians, "pi": math.pi}


def _evaluate(text: str, values: Mapping[str, float]) -> float:
    """A parameter expression (already validated by the spec) as a number."""
    tree = ast.parse(str(text), mode="eval")
    code = compile(tree, "<expr>", "eval")
    return float(eval(code, {"__builtins__": {}}, {**_SAFE, **values}))  # noqa: S307


def _sensor_axis(spec: ModelSpec, output, values) -> tuple[str, float]:
    """(axis letter, gravity component in g) of a transmissibility output's sensor."""
    if not spec.planar:
        return spec.direction, (1.0 if spec.direction == "z" else 0.0)
    direction = output.direction or spec.excitation
    if direction in ("x", "z"):
        return direction, (1.0 if direction == "z" else 0.0)
    ex, ez = (_evaluate(d, values) for d in direction)
    norm = math.hypot(ex, ez)
    return ("z" if abs(ez) >= abs(ex) else "x"), ez / norm


def _imu_outputs(spec: ModelSpec, names: Sequence[str] | None) -> list[str]:
    if names is not None:
        bad = [n for n in names if n not in spec.outputs or
               spec.outputs[n].kind != "transmissibility"]
        if bad:
            raise SimulationError(f"model {spec.name}: {bad} are not transmissibility outputs")
        return list(names)
    return [o.name for o in spec.outputs.values() if o.kind == "transmissibility"
            and o.direction != "rotation" and o.across is None and o.reference is None]


def subject_values(spec: ModelSpec, subjects: int, spread: float,
                   rng: np.random.Generator) -> list[dict[str, float]]:
    """Parameter values per subject: each varying parameter times ``1 + spread N(0, 1)``
    (subject 1 keeps the spec's values), kept inside its bounds."""
    out = []
    for i in range(subjects):
        values = {}
        for p in spec.parameters.values():
            factor = 1.0 if i == 0 or not p.vary else 1.0 + spread * rng.standard_normal()
            values[p.name] = float(np.clip(p.value * factor, *p.bounds))
        out.append(values)
    return out


def simulate_study(spec: ModelSpec | str, out_dir: str | Path, *,
                   magnitudes: Sequence[float], duration_s: float = 65.0,
                   subjects: int = 1, seed: int = 0,
                   subject_params: Sequence[Mapping[str, float]] | None = None,
                   subject_spread: float = 0.03,
                   excitation_band_hz: tuple[float, float] = (0.2, 30.0),
                   analysis_band_hz: tuple[float, float] = (0.25, 10.0),
                   segment_s: float = 8.0, imu_outputs: Sequence[str] | None = None,
                   imu_columns: Mapping[str, str] | None = None,
                   imu: ImuSpec = ImuSpec(), plate: PlateSpec = PlateSpec(),
                   model_name: str | None = None, study: str | None = None,
                   fit: Mapping | None = None, data_dir: str = "data",
                   write_truth: bool = True) -> StudyFiles:
    """Simulate every session of a study and write its logs and ``study.yaml``.

    Parameters
    ----------
    spec : the true model (spec, catalog name or path).
    out_dir : folder of ``study.yaml``; logs go to ``out_dir/data_dir``.
    magnitudes : unweighted rms base accelerations, m/s^2 (one session each per subject).
    duration_s : length of each plate record, s.
    subjects : number of subjects.
    seed : seed of every random number.
    subject_params : explicit parameter values per subject (overrides ``subjects`` and
        ``subject_spread``); missing names take the spec's values.
    subject_spread : relative standard deviation of the subject-to-subject variation.
    excitation_band_hz : flat band of the random excitation, Hz.
    analysis_band_hz, segment_s : the config's estimate band (Hz) and segment (s).
    imu_outputs : transmissibility outputs that get an IMU channel (default all that are
        accelerations of a body or point).
    imu_columns : output -> IMU column name (default ``<output>_<axis>``).
    model_name : what the config's ``model.name`` says (default the spec's name).
    study : study name (default ``sim-<model>``).
    fit : the config's fit section (default: the apparent mass by ``qe_complex``, or the
        transmissibilities by ``nie``).
    write_truth : also write ``truth.yaml`` (parameter values of every session).
    """
    if not isinstance(spec, ModelSpec):
        spec = load_model(spec)
    magnitudes = [float(m) for m in magnitudes]
    if not magnitudes or any(not (math.isfinite(m) and m > 0) for m in magnitudes):
        raise SimulationError(f"magnitudes {magnitudes} must be positive rms values in m/s^2")
    if subject_params is None and subjects < 1:
        raise SimulationError(f"{subjects=} must be at least 1")
    out_dir = Path(out_dir)
    root = np.random.SeedSequence(seed)
    param_seq, *session_seqs = root.spawn(1 + (len(subject_params) if subject_params
                                               is not None else subjects) * len(magnitudes))
    if subject_params is None:
        values = subject_values(spec, subjects, subject_spread,
                                np.random.default_rng(param_seq))
    else:
        values = []
        for given in subject_params:
            unknown = sorted(set(given) - set(spec.parameters))
            if unknown:
                raise SimulationError(f"subject parameters {unknown} are not parameters of "
                                      f"{spec.name}")
            values.append({p: float(given.get(p, spec.parameters[p].value))
                           for p in spec.parameters})
    am_outputs = [o.name for o in spec.outputs.values() if o.kind == "apparent_mass"]
    imu_names = _imu_outputs(spec, imu_outputs)
    if not am_outputs and not imu_names:
        raise SimulationError(f"model {spec.name} has no output an instrument can record")
    axis = spec.direction if not spec.planar else spec.excitation
    columns = {o: (imu_columns or {}).get(o) or f"{o}_{_sensor_axis(spec, spec.outputs[o], values[0])[0]}"
               for o in imu_names}
    gravity = {columns[o]: _sensor_axis(spec, spec.outputs[o], values[0])[1] for o in imu_names}
    force_cols = {o: (f"F{axis}_total" if spec.outputs[o].elements is None else f"F{axis}_{o}")
                  for o in am_outputs}
    fs_sim = plate.fs if am_outputs else max(1000.0, imu.fs)
    data = out_dir / data_dir
    data.mkdir(parents=True, exist_ok=True)
    sessions = []
    k = 0
    for s, params in enumerate(values):
        subject = f"s{s + 1:02d}"
        for j, magnitude in enumerate(magnitudes):
            rng = np.random.default_rng(session_seqs[k])
            k += 1
            sid = f"{subject}-e{j + 1}"
            motion = random_excitation(duration_s, fs_sim, magnitude, rng, excitation_band_hz)
            response = simulate(spec, motion, params,
                                outputs=[*am_outputs, *imu_names])
            logs = {}
            if am_outputs:
                frame = plate_log(fs_sim, {force_cols[o]: response.outputs[o]
                                           for o in am_outputs},
                                  f"A{axis}_plate", motion.acceleration, rng, plate)
                logs["plate"] = f"{data_dir}/{sid}_plate.csv.gz"
                write_log(frame, out_dir / logs["plate"], "t_s", plate.fs)
            if imu_names or not am_outputs:
                channels = {columns[o]: response.outputs[o] for o in imu_names}
                grav = dict(gravity)
                if not am_outputs:
                    seat = f"seat_{axis}"
                    channels = {seat: motion.acceleration, **channels}
                    grav[seat] = 1.0 if axis == "z" else 0.0
                frame = imu_log(fs_sim, channels, rng, grav, imu)
                logs["imu"] = f"{data_dir}/{sid}_imu.csv.gz"
                write_log(frame, out_dir / logs["imu"], "time", imu.fs)
            sessions.append(SessionTruth(sid, subject, magnitude, params, logs))
    name = model_name or spec.name
    config = _config(study or f"sim-{spec.name}", sessions, axis, am_outputs, force_cols,
                     imu_names, columns, plate.plate_mass_kg, analysis_band_hz, segment_s,
                     name, fit)
    path = out_dir / "study.yaml"
    header = (f"# Synthetic study written by seatfit simulate: {len(values)} subject(s) x "
              f"{len(magnitudes)} magnitude(s), {duration_s:g} s each.\n")
    path.write_text(header + yaml.safe_dump(config, sort_keys=False, width=100))
    if write_truth:
        truth = {"model": spec.to_dict(), "seed": seed,
                 "sessions": {s.id: {"subject": s.subject, "magnitude": s.magnitude,
                                     "params": s.params} for s in sessions}}
        (out_dir / "truth.yaml").write_text(yaml.safe_dump(truth, sort_keys=False))
    return StudyFiles(path, tuple(sessions), name)


def _config(study, sessions, axis, am_outputs, force_cols, imu_names, columns, plate_mass,
            band, segment_s, model_name, fit):
    channels, quantities = {}, []
    if am_outputs:
        channels["seat_acc"] = {"log": "plate", "column": f"A{axis}_plate", "units": "m/s^2"}
        for o in am_outputs:
            channel = "seat_force" if force_cols[o].endswith("_total") else f"force_{o}"
            channels[channel] = {"log": "plate", "column": force_cols[o], "units": "N"}
            quantities.append({"name": "am" if channel == "seat_force" else o,
                               "kind": "apparent_mass", "force": channel,
                               "acceleration": "seat_acc", "plate_mass_kg": plate_mass})
    else:
        channels["seat_acc"] = {"log": "imu", "column": f"seat_{axis}", "units": "g"}
    for o in imu_names:
        channels[f"{o}_acc"] = {"log": "imu", "column": columns[o], "units": "g"}
        quantities.append({"name": o, "kind": "transmissibility", "input": "seat_acc",
                           "output": f"{o}_acc"})
    if fit is None:
        if am_outputs:
            fit = {"targets": [q["name"] for q in quantities if q["kind"] == "apparent_mass"],
                   "objective": "qe_complex", "optimizer": "multistart", "seed": 1, "per": "session"}
        else:
            fit = {"targets": [q["name"] for q in quantities], "objective": "nie",
                   "optimizer": "multistart", "seed": 1, "per": "session"}
    return {
        "study": study,
        "output": f"results/{study}.h5",
        "sessions": [{"id": s.id, "subject": s.subject, "magnitude": s.magnitude,
                      "logs": {name: {"path": path, "time": "t_s" if name == "plate" else "time"}
                               for name, path in s.logs.items()}} for s in sessions],
        "channels": channels,
        "estimate": {"window": "hann", "segment_s": float(segment_s), "overlap": 0.5,
                     "estimator": "H1", "detrend": "constant", "band_hz": list(band),
                     "quantities": quantities},
        "model": {"name": model_name},
        "fit": dict(fit),
    }


def relative_model_path(model: str, out_dir: Path) -> str:
    """A model given as a path, relative to the study folder (catalog names unchanged)."""
    path = Path(model)
    if path.suffix in (".yaml", ".yml") or os.sep in model:
        return os.path.relpath(path.resolve(), out_dir.resolve())
    return model

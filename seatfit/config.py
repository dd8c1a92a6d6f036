"""The study config: one YAML file drives every stage.

`load_config` reads the file, validates every section it knows and collects *all*
problems before raising one `ConfigError` that lists them, each naming its key
(``estimate.band_hz``) and what to do. Paths resolve relative to the config file.
What needs the model or a registry (parameter names, optimizer options) is checked by the
stage that loads it.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .checks import Problems, bounds_problem, closest
from .errors import ConfigError

TOP_KEYS = ("study", "output", "sessions", "channels", "estimate", "model", "fit", "report", "impact")
SESSION_KEYS = ("id", "subject", "magnitude", "logs")
LOG_KEYS = ("path", "time", "fs", "resample", "delimiter")
CHANNEL_KEYS = ("log", "column", "units")
ESTIMATE_KEYS = ("window", "segment_s", "averages", "overlap", "estimator", "detrend",
                 "band_hz", "quantities")
QUANTITY_KEYS = {
    "transmissibility": ("name", "kind", "input", "output", "band_hz"),
    "apparent_mass": ("name", "kind", "force", "acceleration", "plate_mass_kg", "band_hz"),
    "impact": ("name", "kind", "force", "participants", "baseline_s", "n_sd"),
}
IMPACT_KEYS = ("laws", "effects", "fit", "optimizer", "seed")
MODEL_KEYS = ("name", "effects", "fixed", "bounds", "initial", "linearisation")
FIT_KEYS = ("targets", "target_sets", "objective", "objective_options", "weights", "optimizer", "options",
            "seed", "per", "models", "compare_default")
REPORT_KEYS = ("formats", "coherence_min", "cohort", "fit_sections")
REPORT_FORMATS = ("md", "html")
COHORT_KEYS = ("quantity", "exclude_outliers", "outlier_z", "cases", "factor", "alpha")
# the report.cohort numbers: each in the open interval (lo, hi)
COHORT_LIMITS = {"factor": (0.0, 1.0), "outlier_z": (0.0, math.inf), "alpha": (0.0, 1.0)}
WEIGHTS = ("none", "random_error", "inverse_variance")
# frequency-domain evaluation of softening springs (seatfit.models.nonlinear)
LINEARISATIONS = ("gaussian", "envelope")
PER = ("session", "mean", "joint")
WINDOWS = ("hann", "hamming", "boxcar", "blackman", "flattop")
ESTIMATORS = ("H1", "H2")
DETRENDS = ("constant", "linear", "none")


@dataclass(frozen=True)
class LogSpec:
    """Where one raw log of a session is and how its time base is given."""

    name: str
    path: Path
    time: str | None = None        # name of the time column, in seconds
    fs: float | None = None        # declared sampling rate (Hz); checked against `time` if both
    resample: bool = False         # resample an irregular time base onto a uniform grid
    delimiter: str = ","


@dataclass(frozen=True)
class SessionSpec:
    id: str
    subject: str
    magnitude: float | None        # unweighted rms base acceleration, m/s^2
    logs: dict[str, LogSpec]


@dataclass(frozen=True)
class ChannelSpec:
    name: str
    log: str
    column: str
    units: str


@dataclass(frozen=True)
class ImpactSpec:
    """An impact quantity's extras: the participants table and the segmentation settings."""

    participants: Path             # CSV: id, sex, mass_kg, ... (seatfit.models.impact.Participant)
    baseline_s: float = 0.2        # unloaded start used for the bias and its SD, s
    n_sd: float = 2.0              # corridor half-width, SDs across trials


@dataclass(frozen=True)
class QuantitySpec:
    """A quantity to estimate: channel names and, for AM, the plate mass.

    For ``kind: impact`` (the pelvis-impact study) ``output`` is the force channel,
    ``input`` is empty and ``impact`` holds the participants table and settings.
    """

    name: str
    kind: str                      # transmissibility | apparent_mass | impact
    input: str                     # input (acceleration) channel
    output: str                    # output channel (acceleration or force)
    plate_mass_kg: float = 0.0
    band_hz: tuple[float, float] | None = None   # overrides estimate.band_hz
    impact: ImpactSpec | None = None


@dataclass(frozen=True)
class EstimateSpec:
    window: str = "hann"
    segment_s: float | None = None
    averages: int | None = None
    overlap: float = 0.5
    estimator: str = "H1"
    detrend: str = "constant"
    band_hz: tuple[float, float] | None = None
    quantities: tuple[QuantitySpec, ...] = ()


@dataclass(frozen=True)
class TargetSpec:
    """A measured quantity to fit, and the model output it is compared with."""

    quantity: str
    output: str | None = None      # None: the model's only output of the quantity's kind


@dataclass(frozen=True)
class ModelSection:
    name: str | None = None        # catalog name, alias or path (relative to the config)
    effects: tuple[dict, ...] = ()
    fixed: dict[str, float] = field(default_factory=dict)
    bounds: dict[str, tuple[float, float]] = field(default_factory=dict)
    initial: dict[str, float] = field(default_factory=dict)
    # softening springs in the frequency domain: "gaussian" = statistical linearisation
    # (one k_eq per spring), "envelope" = k averaged over the response envelope
    linearisation: str = "gaussian"


DEFAULT_OPTIMIZER = "multistart"      # the fit strategy of every vibration config by default


@dataclass(frozen=True)
class FitSection:
    targets: tuple[TargetSpec, ...] = ()
    target_sets: tuple[tuple[TargetSpec, ...], ...] = ()   # several sets, fitted in turn
    objective: str = "qe_complex"
    objective_options: dict[str, Any] = field(default_factory=dict)
    weights: str = "none"
    optimizer: str = DEFAULT_OPTIMIZER
    options: dict[str, Any] = field(default_factory=dict)
    seed: int = 1
    per: str = "session"
    models: tuple[str, ...] = ()   # model selection: several models fitted to the same targets
    # a fit by another optimizer is also made by the default, and the verdict says when
    # the default reaches a lower objective
    compare_default: bool = True


@dataclass(frozen=True)
class ImpactSection:
    """The ``impact:`` section: contact laws to evaluate, and how their parameters are set.

    ``laws``: catalog laws (``MS``, ``impact-HC``), optionally with effects chained by ``+``
    (``HC+two_phase``). ``effects``: effect names also applied to every law (variants;
    where an effect does not apply, e.g. damping on HC, the variant is skipped).
    ``fit``: False = Table 2's regressions per participant; True = fitted to the mean curve.
    """

    laws: tuple[str, ...] = ("MS", "VG", "HZ", "HC", "VO")
    effects: tuple[str, ...] = ()
    fit: bool = False
    optimizer: str = "gradient"
    seed: int = 1


@dataclass(frozen=True)
class ReportSection:
    """The ``report:`` section, checked.

    ``cohort``: the ``report.cohort`` options given, and always ``quantity`` (default: the
    first fit target); `seatfit.cohort.stats.report_options` adds the statistics' defaults.
    """

    formats: tuple[str, ...] | None = None     # None: every format
    coherence_min: float = 0.8
    fit_sections: bool = True
    cohort: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class StudyConfig:
    path: Path                     # the config file itself
    text: str                      # its YAML text, stored as provenance
    study: str
    output: Path
    sessions: tuple[SessionSpec, ...]
    channels: dict[str, ChannelSpec]
    estimate: EstimateSpec
    model: ModelSection = field(default_factory=ModelSection)
    fit: FitSection = field(default_factory=FitSection)
    report: ReportSection = field(default_factory=ReportSection)
    impact: ImpactSection = field(default_factory=ImpactSection)

    def quantity(self, name: str) -> QuantitySpec:
        for q in self.estimate.quantities:
            if q.name == name:
                return q
        raise KeyError(name)


class _Collector(Problems):
    """The config's problems, each 'key: what is wrong; what to do', and the checks of
    its values (each records a problem and returns None when the value is bad)."""

    def __init__(self, source: str):
        super().__init__(source, ConfigError, "config")

    def unknown_keys(self, key: str, mapping: dict, allowed) -> None:
        for k in mapping:
            if k not in allowed:
                where = f"{key}.{k}" if key else str(k)
                self.add(where, f"unknown key{closest(k, allowed)}; allowed: {', '.join(allowed)}")

    def mapping(self, key: str, value) -> dict:
        if not isinstance(value, dict):
            self.add(key, f"must be a mapping, got {type(value).__name__}")
            return {}
        return value

    def required(self, key: str, mapping: dict, name: str, kind=str):
        if name not in mapping or mapping[name] is None:
            self.add(f"{key}.{name}" if key else name, "is required")
            return None
        return self.typed(f"{key}.{name}" if key else name, mapping[name], kind)

    def typed(self, key: str, value, kind):
        if kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                self.add(key, f"must be a number, got {value!r}")
                return None
            return float(value)
        if kind is int:
            if isinstance(value, bool) or not isinstance(value, int):
                self.add(key, f"must be a whole number, got {value!r}")
                return None
            return value
        if kind is bool:
            if not isinstance(value, bool):
                self.add(key, f"must be true or false, got {value!r}")
                return None
            return value
        if kind is str:
            if isinstance(value, (dict, list)) or value is None:
                self.add(key, f"must be a string, got {value!r}")
                return None
            return str(value)
        return value

    def choice(self, key: str, value, choices):
        if value not in choices:
            self.add(key, f"{value!r} is not one of {', '.join(choices)}{closest(value, choices)}")
            return None
        return value

    def pair(self, key: str, value, what: str = "[low, high]", fixed: str | None = None):
        """A (low, high) pair of numbers with low < high, or None (problem recorded);
        ``fixed``: the advice for low == high (see `checks.bounds_problem`)."""
        if (not isinstance(value, (list, tuple)) or len(value) != 2
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
            self.add(key, f"must be {what}, got {value!r}")
            return None
        lo, hi = float(value[0]), float(value[1])
        if problem := bounds_problem(lo, hi, fixed):
            self.add(key, problem)
            return None
        return (lo, hi)

    def band(self, key: str, value):
        """A frequency band [low, high] in Hz, 0 <= low < high."""
        band = self.pair(key, value, "[low, high] in Hz")
        if band is not None and band[0] < 0:
            self.add(key, f"needs 0 <= low, got [{band[0]:g}, {band[1]:g}]")
            return None
        return band



def load_config(path: str | Path) -> StudyConfig:
    """Read and validate a study config; raise one ConfigError listing every problem."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: config file not found; check the path")
    text = path.read_text(encoding="utf-8", errors="replace")
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ConfigError(f"{path}: not valid YAML{where}: {problem}") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: the config must be a YAML mapping with keys "
                          f"{', '.join(TOP_KEYS)}")
    return parse_config(raw, path=path, text=text)


def parse_config(raw: dict, path: Path, text: str = "") -> StudyConfig:
    """Validate an already-parsed config mapping (see `load_config`)."""
    c = _Collector(str(path))
    base = path.parent
    c.unknown_keys("", raw, TOP_KEYS)
    study = c.required("", raw, "study") or ""
    output = c.required("", raw, "output")
    channels = _channels(c, raw.get("channels"))
    sessions = _sessions(c, raw.get("sessions"), base)
    estimate = _estimate(c, raw.get("estimate"), channels, base)
    for ch in channels.values():
        for s in sessions:
            if ch.log not in s.logs:
                c.add(f"channels.{ch.name}.log",
                      f"session '{s.id}' has no log named '{ch.log}'{closest(ch.log, s.logs)}; "
                      f"its logs: {', '.join(s.logs) or 'none'}")
                break
    model = _model(c, raw.get("model"), base)
    fit = _fit(c, raw.get("fit"), estimate)
    report = _report(c, raw.get("report"), estimate, fit)
    impact = _impact(c, raw.get("impact"))
    c.raise_if_any()
    return StudyConfig(path=path, text=text, study=study, output=Path(os.path.normpath(base / output)),
                       sessions=tuple(sessions), channels=channels, estimate=estimate,
                       model=model, fit=fit, report=report, impact=impact)


def _channels(c: _Collector, raw) -> dict[str, ChannelSpec]:
    if raw is None:
        c.add("channels", "is required: map each channel name to {log, column, units}")
        return {}
    out = {}
    for name, spec in c.mapping("channels", raw).items():
        key = f"channels.{name}"
        spec = c.mapping(key, spec)
        c.unknown_keys(key, spec, CHANNEL_KEYS)
        log = c.required(key, spec, "log")
        column = c.required(key, spec, "column")
        units = c.required(key, spec, "units")
        if None not in (log, column, units):
            out[str(name)] = ChannelSpec(str(name), log, column, units)
    return out


def _sessions(c: _Collector, raw, base: Path) -> list[SessionSpec]:
    if not isinstance(raw, list) or not raw:
        c.add("sessions", "must be a non-empty list of sessions, each with id and logs")
        return []
    out, seen = [], set()
    for i, s in enumerate(raw):
        key = f"sessions[{i}]"
        s = c.mapping(key, s)
        c.unknown_keys(key, s, SESSION_KEYS)
        sid = c.required(key, s, "id")
        if sid is not None:
            key = f"sessions[{sid}]"
            if sid in seen:
                c.add(key, "duplicated session id; ids must be unique")
            seen.add(sid)
        subject = c.typed(f"{key}.subject", s.get("subject", sid), str)
        magnitude = s.get("magnitude")
        if magnitude is not None:
            magnitude = c.typed(f"{key}.magnitude", magnitude, float)
        logs = {}
        for lname, lspec in c.mapping(f"{key}.logs", s.get("logs", {})).items():
            logs[str(lname)] = _log(c, f"{key}.logs.{lname}", str(lname), lspec, base)
        if not logs:
            c.add(f"{key}.logs", "is required: name each raw log file with {path, time or fs}")
        if sid is not None:
            out.append(SessionSpec(sid, subject or sid, magnitude,
                                   {k: v for k, v in logs.items() if v is not None}))
    return out


def _log(c: _Collector, key: str, name: str, spec, base: Path) -> LogSpec | None:
    if isinstance(spec, str):
        spec = {"path": spec}
    spec = c.mapping(key, spec)
    c.unknown_keys(key, spec, LOG_KEYS)
    path = c.required(key, spec, "path")
    time = spec.get("time")
    fs = spec.get("fs")
    if time is not None:
        time = c.typed(f"{key}.time", time, str)
    if fs is not None:
        fs = c.typed(f"{key}.fs", fs, float)
        if fs is not None and fs <= 0:
            c.add(f"{key}.fs", f"must be positive, got {fs:g}")
    if time is None and fs is None:
        c.add(key, "give 'time' (name of a time column in seconds) or 'fs' (sampling rate, Hz)")
    resample = c.typed(f"{key}.resample", spec.get("resample", False), bool)
    delimiter = c.typed(f"{key}.delimiter", spec.get("delimiter", ","), str)
    if path is None:
        return None
    return LogSpec(name, Path(os.path.normpath(base / path)), time, fs, bool(resample), delimiter or ",")


def _estimate(c: _Collector, raw, channels: dict[str, ChannelSpec], base: Path = Path(".")) -> EstimateSpec:
    if raw is None:
        c.add("estimate", "is required: window, segment_s or averages, overlap, band_hz, quantities")
        return EstimateSpec()
    raw = c.mapping("estimate", raw)
    c.unknown_keys("estimate", raw, ESTIMATE_KEYS)
    window = c.choice("estimate.window", raw.get("window", "hann"), WINDOWS)
    estimator = c.choice("estimate.estimator", raw.get("estimator", "H1"), ESTIMATORS)
    detrend = c.choice("estimate.detrend", raw.get("detrend", "constant"), DETRENDS)
    overlap = c.typed("estimate.overlap", raw.get("overlap", 0.5), float)
    if overlap is not None and not 0 <= overlap < 1:
        c.add("estimate.overlap", f"must be in [0, 1), got {overlap:g}")
        overlap = None
    segment_s = raw.get("segment_s")
    averages = raw.get("averages")
    raw_q = raw.get("quantities")
    # an impact-only study estimates no spectra: segment_s/averages are not needed
    only_impact = isinstance(raw_q, list) and bool(raw_q) and all(
        isinstance(q, dict) and q.get("kind") == "impact" for q in raw_q)
    if (segment_s is None) == (averages is None) and not (only_impact and segment_s is None):
        c.add("estimate", "give either segment_s (segment length in s) or averages (number of "
                          "segments), not " + ("both" if segment_s is not None else "neither"))
    if segment_s is not None:
        segment_s = c.typed("estimate.segment_s", segment_s, float)
        if segment_s is not None and segment_s <= 0:
            c.add("estimate.segment_s", f"must be positive, got {segment_s:g}")
    if averages is not None:
        averages = c.typed("estimate.averages", averages, int)
        if averages is not None and averages < 1:
            c.add("estimate.averages", f"must be at least 1, got {averages}")
    band = c.band("estimate.band_hz", raw["band_hz"]) if "band_hz" in raw else None
    quantities = []
    if not isinstance(raw_q, list) or not raw_q:
        c.add("estimate.quantities", "must be a non-empty list, e.g. "
                                     "{name: am, kind: apparent_mass, force: F, acceleration: A}")
        raw_q = []
    names = set()
    for i, q in enumerate(raw_q):
        qs = _quantity(c, i, q, channels, base)
        if qs is None:
            continue
        if qs.name in names:
            c.add(f"estimate.quantities[{qs.name}]", "duplicated quantity name")
        names.add(qs.name)
        quantities.append(qs)
    return EstimateSpec(window or "hann", segment_s, averages, overlap if overlap is not None else 0.5,
                        estimator or "H1", detrend or "constant", band, tuple(quantities))


def _quantity(c: _Collector, i: int, q, channels, base: Path = Path(".")) -> QuantitySpec | None:
    key = f"estimate.quantities[{i}]"
    q = c.mapping(key, q)
    name = c.required(key, q, "name")
    if name is not None:
        key = f"estimate.quantities[{name}]"
    kind = c.required(key, q, "kind")
    if kind is None or c.choice(f"{key}.kind", kind, tuple(QUANTITY_KEYS)) is None:
        return None
    c.unknown_keys(key, q, QUANTITY_KEYS[kind])
    if kind == "impact":
        return _impact_quantity(c, key, name, q, channels, base)
    if kind == "transmissibility":
        inp, out = c.required(key, q, "input"), c.required(key, q, "output")
        fields = (("input", inp), ("output", out))
        plate = 0.0
    else:
        inp, out = c.required(key, q, "acceleration"), c.required(key, q, "force")
        fields = (("acceleration", inp), ("force", out))
        plate = c.typed(f"{key}.plate_mass_kg", q.get("plate_mass_kg", 0.0), float)
        if plate is not None and plate < 0:
            c.add(f"{key}.plate_mass_kg", f"must be >= 0 kg, got {plate:g}")
    for role, ch in fields:
        if ch is not None and ch not in channels:
            c.add(f"{key}.{role}", f"channel '{ch}' is not defined under channels"
                                   f"{closest(ch, channels)}")
    band = c.band(f"{key}.band_hz", q["band_hz"]) if "band_hz" in q else None
    if None in (name, inp, out, plate):
        return None
    return QuantitySpec(name, kind, inp, out, plate, band)


def _impact_quantity(c: _Collector, key: str, name, q: dict, channels, base: Path) -> QuantitySpec | None:
    force = c.required(key, q, "force")
    if force is not None and force not in channels:
        c.add(f"{key}.force", f"channel '{force}' is not defined under channels{closest(force, channels)}")
    table = c.required(key, q, "participants")
    if table is not None and not table.endswith(".csv"):
        c.add(f"{key}.participants", f"must be a .csv table (id, sex, mass_kg, ...), got {table!r}")
        table = None
    baseline = c.typed(f"{key}.baseline_s", q.get("baseline_s", 0.2), float)
    if baseline is not None and baseline <= 0:
        c.add(f"{key}.baseline_s", f"must be positive (s), got {baseline:g}")
        baseline = None
    n_sd = c.typed(f"{key}.n_sd", q.get("n_sd", 2.0), float)
    if n_sd is not None and n_sd <= 0:
        c.add(f"{key}.n_sd", f"must be positive, got {n_sd:g}")
        n_sd = None
    if None in (name, force, table, baseline, n_sd):
        return None
    spec = ImpactSpec(Path(os.path.normpath(base / table)), baseline, n_sd)
    return QuantitySpec(name, "impact", "", force, impact=spec)


def _impact(c: _Collector, raw) -> ImpactSection:
    if raw is None:
        return ImpactSection()
    raw = c.mapping("impact", raw)
    c.unknown_keys("impact", raw, IMPACT_KEYS)
    d = ImpactSection()

    def names(key, value, default):
        if value is None:
            return default
        if isinstance(value, str):
            value = [v.strip() for v in value.split(",") if v.strip()]
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            c.add(f"impact.{key}", f"must be a list of names, got {value!r}")
            return default
        return tuple(value)

    # the names themselves are the laws' business: checked by the impact stages
    # (seatfit.models.impact.law_spec_problems) before any work
    laws = names("laws", raw.get("laws"), d.laws)
    effects = names("effects", raw.get("effects") or None, ())
    fit = c.typed("impact.fit", raw.get("fit", d.fit), bool)
    optimizer = c.typed("impact.optimizer", raw.get("optimizer", d.optimizer), str)
    seed = c.typed("impact.seed", raw.get("seed", d.seed), int)
    if seed is not None and seed < 0:
        c.add("impact.seed", f"must be >= 0, got {seed}")
    return ImpactSection(laws, effects, bool(fit) if fit is not None else d.fit,
                         optimizer or d.optimizer, seed if seed is not None and seed >= 0 else d.seed)


def _numbers(c: _Collector, key: str, raw) -> dict[str, float]:
    out = {}
    for name, value in c.mapping(key, raw or {}).items():
        v = c.typed(f"{key}.{name}", value, float)
        if v is not None:
            out[str(name)] = v
    return out


def _model(c: _Collector, raw, base: Path) -> ModelSection:
    if raw is None:
        return ModelSection()
    raw = c.mapping("model", raw)
    c.unknown_keys("model", raw, MODEL_KEYS)
    name = raw.get("name")
    if name is not None:
        name = c.typed("model.name", name, str)
        # a path (it has a suffix or a separator) resolves relative to the config file
        if name and (name.endswith((".yaml", ".yml")) or "/" in name):
            name = os.path.normpath(base / name)
    effects = raw.get("effects") or []
    if not isinstance(effects, list) or not all(isinstance(e, dict) for e in effects):
        c.add("model.effects", "must be a list of mappings, e.g. [{effect: link, at: m2}]")
        effects = []
    bounds = {}
    for pname, pair in c.mapping("model.bounds", raw.get("bounds") or {}).items():
        b = c.pair(f"model.bounds.{pname}", pair,
                   fixed=f"for a fixed value give model.fixed.{pname}")
        if b is not None:
            bounds[str(pname)] = b
    linearisation = c.choice("model.linearisation",
                             raw.get("linearisation", ModelSection.linearisation), LINEARISATIONS)
    return ModelSection(name, tuple(effects), _numbers(c, "model.fixed", raw.get("fixed")),
                        bounds, _numbers(c, "model.initial", raw.get("initial")),
                        linearisation or ModelSection.linearisation)


def _targets(c: _Collector, key: str, raw, quantities) -> list[TargetSpec]:
    if not isinstance(raw, list):
        c.add(key, "must be a list of quantity names (or {quantity, output} mappings)")
        return []
    out = []
    for i, t in enumerate(raw):
        if isinstance(t, dict):
            c.unknown_keys(f"{key}[{i}]", t, ("quantity", "output"))
            q, output = t.get("quantity"), t.get("output")
        else:
            q, output = t, None
        if q not in quantities:
            c.add(f"{key}[{i}]", f"'{q}' names no quantity in estimate.quantities"
                                 f"{closest(q, quantities)}; quantities: {', '.join(quantities)}")
            continue
        out.append(TargetSpec(str(q), None if output is None else str(output)))
    return out


def _fit(c: _Collector, raw, estimate: EstimateSpec) -> FitSection:
    if raw is None:
        return FitSection()
    raw = c.mapping("fit", raw)
    c.unknown_keys("fit", raw, FIT_KEYS)
    quantities = [q.name for q in estimate.quantities]
    targets = _targets(c, "fit.targets", raw.get("targets", []), quantities)
    target_sets = []
    raw_sets = raw.get("target_sets", [])
    if not isinstance(raw_sets, list) or not all(isinstance(t, list) for t in raw_sets):
        c.add("fit.target_sets", "must be a list of target lists, e.g. [[head, trunk], [head]]")
        raw_sets = []
    if raw_sets and "targets" in raw:
        c.add("fit.target_sets", "give targets or target_sets, not both")
    for i, ts in enumerate(raw_sets):
        target_sets.append(tuple(_targets(c, f"fit.target_sets[{i}]", ts, quantities)))
    defaults = FitSection()
    objective = c.typed("fit.objective", raw.get("objective", defaults.objective), str)
    optimizer = c.typed("fit.optimizer", raw.get("optimizer", defaults.optimizer), str)
    weights = c.choice("fit.weights", raw.get("weights", defaults.weights), WEIGHTS)
    per = c.choice("fit.per", raw.get("per", defaults.per), PER)
    seed = c.typed("fit.seed", raw.get("seed", defaults.seed), int)
    compare = c.typed("fit.compare_default", raw.get("compare_default", defaults.compare_default),
                      bool)
    if seed is not None and seed < 0:
        c.add("fit.seed", f"must be >= 0, got {seed}")
    models = raw.get("models", [])
    if isinstance(models, str):
        models = [m.strip() for m in models.split(",") if m.strip()]
    if not isinstance(models, list):
        c.add("fit.models", "must be a list of model names")
        models = []
    return FitSection(tuple(targets), tuple(target_sets), objective or defaults.objective,
                      dict(c.mapping("fit.objective_options", raw.get("objective_options") or {})),
                      weights or "none", optimizer or defaults.optimizer,
                      dict(c.mapping("fit.options", raw.get("options") or {})),
                      seed if seed is not None else 1, per or "session", tuple(map(str, models)),
                      defaults.compare_default if compare is None else compare)


def derived_config(cfg: StudyConfig, path: Path, store: Path, header: str, edit) -> str:
    """The YAML text of a new study config at ``path`` made from ``cfg``: its files
    re-rooted (:func:`rerooted`), output ``store``, ``edit(raw)`` applied to the raw data,
    and the one-line comment ``header`` on top."""
    raw = rerooted(cfg, path, store)
    edit(raw)
    return f"# {cfg.study}: {header}\n" + yaml.safe_dump(raw, sort_keys=False)


def report_formats(value) -> tuple[tuple[str, ...], str]:
    """The report formats ``value`` names (a name, comma-separated names or a list), in
    order, and what is wrong with it ('' if nothing)."""
    items = list(value) if isinstance(value, (list, tuple)) else [value]
    names = [str(v).strip() for item in items for v in str(item).split(",") if str(v).strip()]
    bad = [n for n in names if n not in REPORT_FORMATS]
    if bad or not names:
        return (), (f"{', '.join(bad) or 'nothing'} is not a report format; "
                    f"choose from {', '.join(REPORT_FORMATS)}")
    return tuple(dict.fromkeys(names)), ""


def _report(c: _Collector, raw, estimate: EstimateSpec, fit: FitSection) -> ReportSection:
    raw = c.mapping("report", raw or {})
    c.unknown_keys("report", raw, REPORT_KEYS)
    d = ReportSection()
    formats = None
    if "formats" in raw:
        formats, problem = report_formats(raw["formats"])
        if problem:
            c.add("report.formats", problem)
    coh = raw.get("coherence_min", d.coherence_min)
    if isinstance(coh, bool) or not isinstance(coh, (int, float)) or not 0 <= coh <= 1:
        c.add("report.coherence_min", f"{coh!r} must be a number between 0 and 1")
        coh = d.coherence_min
    sections = c.typed("report.fit_sections", raw.get("fit_sections", d.fit_sections), bool)
    return ReportSection(formats or None, float(coh),
                         d.fit_sections if sections is None else sections,
                         _cohort(c, raw.get("cohort"), estimate, fit))


def _cohort(c: _Collector, raw, estimate: EstimateSpec, fit: FitSection) -> dict[str, Any]:
    """``report.cohort``: the options given, checked, and the quantity."""
    raw = c.mapping("report.cohort", raw or {})
    c.unknown_keys("report.cohort", raw, COHORT_KEYS)
    names = [q.name for q in estimate.quantities if q.kind != "impact"]
    quantity = raw.get("quantity")
    if quantity is None:
        quantity = fit.targets[0].quantity if fit.targets else (names or [""])[0]
    if quantity not in names and (quantity or "quantity" in raw):
        c.add("report.cohort.quantity", f"'{quantity}' is not a quantity of the config"
                                        f"{closest(quantity, names)}")
    out: dict[str, Any] = {"quantity": str(quantity)}
    if "cases" in raw:
        cases = raw["cases"] or {}
        if isinstance(cases, dict) and all(isinstance(v, list) for v in cases.values()):
            out["cases"] = cases
        else:
            c.add("report.cohort.cases", "map each case name to a list of stiffness "
                                         "parameters, e.g. {case1: [k1, k2]}")
    for key, (lo, hi) in COHORT_LIMITS.items():
        if key in raw:
            v = raw[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo < v < hi:
                c.add(f"report.cohort.{key}", f"{v!r} must be a number in ({lo:g}, {hi:g})")
            else:
                out[key] = float(v)
    if "exclude_outliers" in raw:
        exclude = c.typed("report.cohort.exclude_outliers", raw["exclude_outliers"], bool)
        if exclude is not None:
            out["exclude_outliers"] = exclude
    return out


def rerooted(cfg: StudyConfig, path: Path, store: Path | None = None) -> dict:
    """The config as raw YAML data, for writing a new config at ``path``: every file it
    names (output, session logs, participants tables, a model file) re-rooted relative to
    ``path``'s folder; the output is ``store`` when given."""
    raw = yaml.safe_load(cfg.text)
    rel = lambda p: os.path.relpath(cfg.path.parent / p, Path(path).parent)  # noqa: E731
    raw["output"] = rel(os.path.abspath(store) if store is not None else raw["output"])
    for s in raw.get("sessions", []):
        for log in s.get("logs", {}).values():
            if isinstance(log, dict):
                log["path"] = rel(log["path"])
    for q in (raw.get("estimate") or {}).get("quantities", []):
        if isinstance(q, dict) and "participants" in q:
            q["participants"] = rel(q["participants"])
    model = raw.get("model")
    name = model.get("name") if isinstance(model, dict) else None
    if isinstance(name, str) and (name.endswith((".yaml", ".yml")) or "/" in name):
        model["name"] = rel(name)
    return raw


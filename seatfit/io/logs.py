"""Raw CSV logs -> channels in SI units on a uniform time base.

A log is a CSV file (``.csv`` or ``.csv.gz``) with a header row. Its time base is either a
time column in seconds or a declared sampling rate ``fs``. Every check names the file,
the column and the line (the header is line 1, the first data row line 2).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import signal

from ..checks import closest
from ..config import ChannelSpec, LogSpec
from ..errors import ConfigError, DataError

G0 = 9.80665  # standard gravity, m/s^2

# declared unit -> (SI unit, factor to SI)
UNITS = {
    "m/s^2": ("m/s^2", 1.0), "m/s2": ("m/s^2", 1.0), "m s-2": ("m/s^2", 1.0),
    "mm/s^2": ("m/s^2", 1e-3), "mm/s2": ("m/s^2", 1e-3),
    "g": ("m/s^2", G0),
    "N": ("N", 1.0), "kN": ("N", 1e3), "lbf": ("N", 4.4482216152605),
}

JITTER_TOLERANCE = 0.01   # of the sampling period


@dataclass(frozen=True)
class Log:
    """The numeric columns of one raw log on a uniform time base."""

    path: Path
    columns: dict[str, np.ndarray]
    fs: float            # Hz
    t0_s: float          # time of the first sample, s
    resampled: bool      # True when an irregular time base was interpolated onto a grid

    @property
    def n_samples(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0


@dataclass(frozen=True)
class Channel:
    """One signal in SI units, sampled uniformly at ``fs`` from ``t0_s``."""

    name: str
    values: np.ndarray
    fs: float
    t0_s: float
    units: str
    source: str          # "file:column", for messages and provenance


def si_units(channel: ChannelSpec) -> tuple[str, float]:
    """The SI unit and conversion factor of a channel's declared units."""
    try:
        return UNITS[channel.units]
    except KeyError:
        raise ConfigError(
            f"channels.{channel.name}.units: unknown unit '{channel.units}'"
            f"{closest(channel.units, UNITS)}; use one of {', '.join(UNITS)}") from None


def _lines(rows: np.ndarray, limit: int = 4) -> str:
    """Data-row indices -> 'lines 12-40, 77' (header is line 1)."""
    lines = np.asarray(rows) + 2
    runs, start = [], lines[0]
    for a, b in zip(lines[:-1], lines[1:]):
        if b != a + 1:
            runs.append((start, a))
            start = b
    runs.append((start, lines[-1]))
    text = ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in runs[:limit])
    more = f" and {len(runs) - limit} more runs" if len(runs) > limit else ""
    word = "line" if len(lines) == 1 else "lines"
    return f"{word} {text}{more}"


def _read_table(spec: LogSpec) -> pd.DataFrame:
    path = spec.path
    if not path.is_file():
        raise DataError(f"{path}: log file not found (log '{spec.name}'); check its path in "
                        "the config")
    try:
        table = pd.read_csv(path, sep=spec.delimiter, skipinitialspace=True)
    except pd.errors.EmptyDataError:
        raise DataError(f"{path}: the file is empty; expected a header row and data rows") from None
    except (pd.errors.ParserError, UnicodeDecodeError, EOFError, OSError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DataError(f"{path}: cannot be read as CSV: {first}") from None
    if len(table) == 0:
        raise DataError(f"{path}: has a header but no data rows")
    table.columns = [str(c).strip() for c in table.columns]
    return table


def _numeric(path: Path, table: pd.DataFrame, column: str) -> np.ndarray:
    if column not in table.columns:
        names = list(table.columns)
        hint = ""
        if len(names) == 1:
            for sep, label in ((";", "';'"), ("\t", "tab"), (" ", "space"), ("|", "'|'")):
                if sep in names[0]:
                    hint = f"; the header looks {label}-delimited: set the log's delimiter"
                    break
        raise DataError(f"{path}: no column '{column}'{closest(column, names)}; columns are "
                        f"{', '.join(names[:12])}{hint}")
    col = table[column]
    if pd.api.types.is_numeric_dtype(col) and not pd.api.types.is_bool_dtype(col):
        values = col.to_numpy(dtype=float)
    else:   # the parser met text: find the first cell that is not a number (or empty)
        values = pd.to_numeric(col, errors="coerce").to_numpy(dtype=float)
        bad = np.isnan(values) & col.notna().to_numpy()
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise DataError(f"{path}: column '{column}' has a non-numeric value "
                            f"'{col.iloc[i]}' at line {i + 2}; fix or remove that row")
    missing = ~np.isfinite(values)
    if missing.any():
        rows = np.flatnonzero(missing)
        raise DataError(f"{path}: column '{column}' has {len(rows)} missing, NaN or infinite "
                        f"values at {_lines(rows)}; remove or repair those rows")
    return values


def _time_base(spec: LogSpec, table: pd.DataFrame) -> tuple[float, float, np.ndarray | None]:
    """(fs, t0_s, t or None): the time base, checked; t is returned when irregular."""
    path = spec.path
    if spec.time is None:
        return float(spec.fs), 0.0, None
    t = _numeric(path, table, spec.time)
    if len(t) < 2:
        raise DataError(f"{path}: only {len(t)} sample; a log needs many samples")
    dt = np.diff(t)
    if (dt <= 0).any():
        i = int(np.flatnonzero(dt <= 0)[0])
        what = "duplicated" if dt[i] == 0 else "decreasing"
        raise DataError(f"{path}: time column '{spec.time}' is {what} at line {i + 3} "
                        f"({t[i]:g} s then {t[i + 1]:g} s); time stamps must increase")
    period = float(np.median(dt))
    # the rate from the whole span (time stamps are printed with few digits), to a micro-Hz
    fs = round((len(t) - 1) / (t[-1] - t[0]), 6)
    if spec.fs is not None and abs(fs - spec.fs) > JITTER_TOLERANCE * spec.fs:
        raise DataError(f"{path}: time column '{spec.time}' gives {fs:.6g} Hz but the config "
                        f"declares fs: {spec.fs:g} Hz; correct one of them")
    jitter = np.abs(dt - period)
    irregular = jitter > JITTER_TOLERANCE * period
    if irregular.any():
        if not spec.resample:
            i = int(np.flatnonzero(irregular)[0])
            raise DataError(
                f"{path}: irregular sampling in '{spec.time}': interval {dt[i]:.6g} s at line "
                f"{i + 3} differs from the median {period:.6g} s by more than 1 %; set "
                f"'resample: true' for log '{spec.name}' to interpolate onto a uniform grid")
        return fs, float(t[0]), t
    # Regular: the uniform grid through t0 represents the samples to within 1 % of a period.
    return fs, float(t[0]), None


def read_log(spec: LogSpec, columns) -> Log:
    """Read the named columns of one log, checked, on a uniform time base.

    Parameters
    ----------
    spec : the log's entry in the study config.
    columns : names of the data columns needed (the time column is added by itself).
    """
    table = _read_table(spec)
    fs, t0, t_irregular = _time_base(spec, table)
    data = {c: _numeric(spec.path, table, c) for c in columns}
    if t_irregular is not None:
        n = int(np.floor((t_irregular[-1] - t0) * fs)) + 1
        grid = t0 + np.arange(n) / fs
        data = {c: np.interp(grid, t_irregular, v) for c, v in data.items()}
    return Log(spec.path, data, fs, t0, t_irregular is not None)


def make_channel(spec: ChannelSpec, log: Log) -> Channel:
    """The channel's column of a log, converted to SI units."""
    units, factor = si_units(spec)
    return Channel(spec.name, log.columns[spec.column] * factor, log.fs, log.t0_s, units,
                   f"{log.path.name}:{spec.column}")


def _rate_ratio(fs_to: float, fs_from: float, where: str) -> tuple[int, int]:
    ratio = Fraction(fs_to / fs_from).limit_denominator(10000)
    if abs(ratio * fs_from - fs_to) > 1e-9 * fs_to:
        raise DataError(f"{where}: sampling rates {fs_from:g} Hz and {fs_to:g} Hz have no exact "
                        "rational ratio; resample one log first")
    return ratio.numerator, ratio.denominator


def common_clock(channels: list[Channel], where: str) -> tuple[float, list[np.ndarray], float]:
    """Put channels from different logs on one clock.

    Every channel is brought to the lowest sampling rate among them with an anti-alias
    polyphase filter (``scipy.signal.resample_poly``) and cut to the time span they share.
    Samples are aligned to the nearest sample of the faster log before resampling.

    Returns
    -------
    fs : the common rate, Hz.
    values : the aligned signals, all of one length.
    skew_s : the largest remaining time offset between the channels (at most half a
        sample period of the faster log), s.
    """
    fs = min(ch.fs for ch in channels)
    start = max(ch.t0_s for ch in channels)
    stop = min(ch.t0_s + (len(ch.values) - 1) / ch.fs for ch in channels)
    if stop <= start:
        names = ", ".join(ch.source for ch in channels)
        raise DataError(f"{where}: the logs of {names} do not overlap in time; check their "
                        "time columns")
    out, skew = [], 0.0
    for ch in channels:
        first = int(round((start - ch.t0_s) * ch.fs))
        skew = max(skew, abs(ch.t0_s + first / ch.fs - start))
        x = ch.values[first:]
        if ch.fs != fs:
            up, down = _rate_ratio(fs, ch.fs, where)
            y = signal.resample_poly(x, up, down, padtype="line")
            trim = int(np.ceil(10 * max(up, down) / down)) + 1   # filter edge transient
            y[:trim] = np.nan
            y[len(y) - trim:] = np.nan
            x = y
        out.append(x)
    n = min(int(np.floor((stop - start) * fs + 1e-9)) + 1, *(len(x) for x in out))
    out = [x[:n] for x in out]
    valid = np.all([np.isfinite(x) for x in out], axis=0)
    keep = np.flatnonzero(valid)
    lo, hi = keep[0], keep[-1] + 1
    return fs, [x[lo:hi] for x in out], skew


def time_decimals(fs: float) -> int:
    """Decimals that print every sample time ``k / fs`` exactly (at most 9)."""
    for digits in range(10):
        steps = 10.0 ** digits / fs
        if abs(steps - round(steps)) < 1e-9:
            return digits
    return 9


def write_log(frame: pd.DataFrame, path, time_column: str, fs: float) -> None:
    """Write a log as CSV (``.csv``) or gzipped CSV (``.csv.gz``, byte-reproducible).

    Times get the decimals their rate needs (:func:`time_decimals`); values ``%.6g``.
    """
    frame = frame.copy()
    frame[time_column] = np.char.mod(f"%.{time_decimals(fs)}f",
                                     frame[time_column].to_numpy())
    path = str(path)
    compression = {"method": "gzip", "mtime": 0} if path.endswith(".gz") else None
    frame.to_csv(path, index=False, float_format="%.6g", compression=compression,
                 lineterminator="\n")

"""Impact segmentation and per-participant corridors (the pelvis-impact study's routine).

Per trial (force in N, sampled at ``fs`` Hz):

* bias ``F_initial`` = mean of the unloaded start (the first ``baseline_s`` seconds);
  subtracted from every sample;
* impact start ``T_imp``: the first sample of the run of samples above ``n_sd`` standard
  deviations of the unloaded start that leads to the peak (searching back from the peak,
  so a noise sample above the threshold before the impact does not trigger);
* peak ``T_max``: the largest bias-corrected force after the unloaded start;
* ``T_min``: the first minimum after the peak: the first sample that is the smallest
  within ±``min_window_s`` (a local minimum robust to sample noise);
* ``TTP = T_max − T_imp``; impulse ``∫ F dt`` from ``T_imp`` to ``T_min`` (trapezoid), N·s.

A participant's corridor aligns the trials at their ``T_imp`` sample and takes the mean
and the standard deviation (ddof = 1) across trials at each sample; the corridor is
mean ± 2 SD; the mean curve is segmented again (its start is its sample 0).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import trapezoid

from seatfit.errors import DataError

__all__ = ["Segmentation", "CurveSegmentation", "Corridor", "segment_trial", "segment_curve", "corridor"]


@dataclass(frozen=True)
class CurveSegmentation:
    """Peak and first minimum of a curve that starts at its sample ``i_imp``.

    Indices are samples of the curve given; times in s from its sample 0.
    """

    fs: float
    i_imp: int
    i_max: int
    i_min: int
    f_max: float        # N
    f_min: float        # N
    ttp_s: float
    impulse_Ns: float

    @property
    def t_imp_s(self) -> float:
        return self.i_imp / self.fs

    @property
    def t_max_s(self) -> float:
        return self.i_max / self.fs

    @property
    def t_min_s(self) -> float:
        return self.i_min / self.fs


@dataclass(frozen=True)
class Segmentation(CurveSegmentation):
    """A raw trial's segmentation: also the bias and the threshold (N)."""

    bias: float = 0.0
    baseline_sd: float = 0.0
    threshold: float = 0.0


def _first_minimum(f: np.ndarray, i_from: int, w: int) -> int:
    n = len(f)
    for i in range(i_from + 1, n):
        lo, hi = max(i - w, 0), min(i + w + 1, n)
        if f[i] <= f[lo:hi].min():
            return i
    return n - 1


def _check(force, fs, what):
    f = np.asarray(force, dtype=float)
    if f.ndim != 1 or f.size < 3:
        raise DataError(f"{what}: force must be a 1-D array of at least 3 samples, got shape {f.shape}")
    if not np.isfinite(f).all():
        raise DataError(f"{what}: force has NaN or infinite samples; repair the log")
    if not fs > 0:
        raise DataError(f"{what}: {fs=} must be > 0")
    return f


def segment_curve(force, fs: float, *, i_imp: int = 0, min_window_s: float = 0.01,
                  where: str = "curve") -> CurveSegmentation:
    """Peak, first minimum, TTP and impulse of a bias-free curve starting at ``i_imp``."""
    f = _check(force, fs, where)
    if not 0 <= i_imp < len(f) - 1:
        raise DataError(f"{where}: {i_imp=} outside the curve of {len(f)} samples")
    w = max(int(round(min_window_s * fs)), 1)
    i_max = i_imp + int(np.argmax(f[i_imp:]))
    i_min = _first_minimum(f, i_max, w)
    impulse = float(trapezoid(f[i_imp:i_min + 1], dx=1.0 / fs))
    return CurveSegmentation(fs, i_imp, i_max, i_min, float(f[i_max]), float(f[i_min]),
                             (i_max - i_imp) / fs, impulse)


def segment_trial(force, fs: float, *, baseline_s: float = 0.2, n_sd: float = 2.0,
                  min_window_s: float = 0.01, where: str = "trial") -> Segmentation:
    """Segment one raw trial (force in N at ``fs`` Hz, unloaded at the start).

    Parameters
    ----------
    force : array_like, shape (n,)
        Plate force, N, bias included.
    fs : float
        Sampling rate, Hz.
    baseline_s : float
        Length of the unloaded start used for the bias and its SD, s.
    n_sd : float
        Threshold for the impact start, in SDs of the unloaded start.
    min_window_s : float
        Half-width of the window in which ``T_min`` must be the smallest sample, s.
    where : str
        Name for error messages (file or trial id).

    Returns
    -------
    Segmentation
        Indices into ``force``; times from its first sample; forces bias-corrected.
    """
    f = _check(force, fs, where)
    n_base = int(round(baseline_s * fs))
    if n_base < 5 or n_base >= len(f) - 2:
        raise DataError(f"{where}: baseline_s={baseline_s:g} s gives {n_base} samples of {len(f)}; "
                        "the unloaded start needs at least 5 samples and must end before the impact")
    bias = float(f[:n_base].mean())
    sd = float(f[:n_base].std(ddof=1))
    g = f - bias
    threshold = n_sd * sd
    i_peak = int(np.argmax(g))
    if i_peak < n_base:
        raise DataError(f"{where}: the impact peak at {i_peak / fs:.3g} s lies in the unloaded start "
                        f"(the first baseline_s={baseline_s:g} s); shorten baseline_s")
    i_max = n_base + int(np.argmax(g[n_base:]))
    below = np.flatnonzero(g[n_base:i_max + 1] <= threshold)
    if below.size == 0:
        raise DataError(f"{where}: the force is above the impact threshold ({threshold:.3g} N) from the "
                        f"end of the unloaded start at {baseline_s:g} s; shorten baseline_s")
    i_imp = n_base + int(below[-1]) + 1
    if i_imp >= i_max and g[i_max] <= threshold:
        raise DataError(f"{where}: no impact: the force never exceeds {n_sd:g} SD of the unloaded start")
    seg = segment_curve(g, fs, i_imp=i_imp, min_window_s=min_window_s, where=where)
    return Segmentation(**seg.__dict__, bias=bias, baseline_sd=sd, threshold=threshold)


@dataclass(frozen=True)
class Corridor:
    """A participant's mean impact curve and ±2 SD corridor, from ``T_imp``.

    ``t_s`` (s from the impact start), ``mean``, ``sd``, ``lo``, ``hi`` (N) share one
    length; ``reference`` segments the mean curve; the comparison window is samples
    ``0 .. reference.i_min``.
    """

    fs: float
    t_s: np.ndarray
    mean: np.ndarray
    sd: np.ndarray
    n_sd: float
    trials: tuple[Segmentation, ...]
    reference: CurveSegmentation
    curves: np.ndarray | None = None    # the trials aligned at T_imp, bias-free (n_trials, n), N

    @property
    def lo(self) -> np.ndarray:
        return self.mean - self.n_sd * self.sd

    @property
    def hi(self) -> np.ndarray:
        return self.mean + self.n_sd * self.sd

    @property
    def window(self) -> slice:
        """Samples from the impact start to the first minimum after the peak."""
        return slice(0, self.reference.i_min + 1)

    def to_tree(self) -> dict:
        """The ``/impacts/<participant>`` tree of the results store."""
        r = self.reference
        trials = {
            f"{i}": {"_attrs": {"bias_N": s.bias, "baseline_sd_N": s.baseline_sd, "threshold_N": s.threshold,
                                "t_imp_s": s.t_imp_s, "t_max_s": s.t_max_s, "t_min_s": s.t_min_s,
                                "f_max_N": s.f_max, "ttp_s": s.ttp_s, "impulse_Ns": s.impulse_Ns}}
            for i, s in enumerate(self.trials)}
        return {
            "_attrs": {"fs_hz": self.fs, "n_trials": len(self.trials), "n_sd": self.n_sd, "units": "N",
                       "t_max_s": r.t_max_s, "t_min_s": r.t_min_s, "f_max_N": r.f_max,
                       "ttp_s": r.ttp_s, "impulse_Ns": r.impulse_Ns},
            "t_s": self.t_s, "mean": self.mean, "sd": self.sd, "lo": self.lo, "hi": self.hi,
            "trials": trials,
        }


def corridor(trials: Sequence, fs: float, *, n_sd: float = 2.0, extra_s: float = 0.02,
             where: str = "participant", **segment_options) -> Corridor:
    """Mean curve and ±``n_sd`` SD corridor of a participant's trials.

    Parameters
    ----------
    trials : sequence of array_like
        Raw force of each trial (N), all at ``fs`` Hz.
    fs : float
        Sampling rate, Hz.
    n_sd : float
        Corridor half-width in SDs across trials (the study: 2).
    extra_s : float
        Samples kept after the latest trial ``T_min``, s.
    **segment_options
        Passed to :func:`segment_trial` (``baseline_s``, ``n_sd`` is the corridor's).
    """
    if len(trials) < 1:
        raise DataError(f"{where}: no trials")
    segs, curves = [], []
    for i, tr in enumerate(trials):
        f = _check(tr, fs, f"{where} trial {i + 1}")
        s = segment_trial(f, fs, where=f"{where} trial {i + 1}", **segment_options)
        segs.append(s)
        curves.append(f[s.i_imp:] - s.bias)
    n = max(s.i_min - s.i_imp for s in segs) + 1 + int(round(extra_s * fs))
    n = min(n, *(len(c) for c in curves))
    stack = np.vstack([c[:n] for c in curves])
    mean = stack.mean(axis=0)
    sd = stack.std(axis=0, ddof=1) if len(curves) > 1 else np.zeros(n)
    w = segment_options.get("min_window_s", 0.01)
    ref = segment_curve(mean, fs, i_imp=0, min_window_s=w, where=f"{where} mean curve")
    return Corridor(fs, np.arange(n) / fs, mean, sd, n_sd, tuple(segs), ref, stack)

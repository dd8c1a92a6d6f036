"""Frequency response functions from one pass of Welch's method.

Conventions (those of ``scipy.signal``): the cross spectrum of input x and output y is
``Pxy = mean(conj(X) * Y)``, one-sided, density-scaled, so ``H1 = Pxy / Pxx`` and
``H2 = Pyy / Pyx`` with ``Pyx = conj(Pxy)``. Time dependence is ``exp(+j 2 pi f t)``:
an output that lags the input by tau seconds has phase ``-2 pi f tau``.

One pass over the segments computes the FFT of x and y once and gives Pxx, Pyy, Pxy,
both estimators, the coherence and the number of averages (scipy needs five passes for
the same: welch twice, csd twice, coherence).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy import signal

from ..errors import DataError
from .independence import independent_fraction


@dataclass(frozen=True)
class FRF:
    """A frequency response: measured (with coherence and random error) or modelled.

    Attributes
    ----------
    freq_hz : frequencies, Hz.
    H : complex response, output over input (convention in the module docstring).
    units : units of H, e.g. "1" for transmissibility, "kg" for apparent mass.
    coherence : ordinary coherence gamma^2, or None for a model response.
    random_error : normalised random error of |H| (standard deviation of |H| over |H|,
        Bendat & Piersol), also the standard deviation of the phase in radians; None for
        a model response.
    n_avg : number of segments averaged.
    input_psd : one-sided auto-spectral density of the input (Pxx, units_x^2/Hz) on
        ``freq_hz``: the response level amplitude-dependent models are linearised at.
    independent_fraction : the equivalent number of independent lines over the number
        of lines (``spectral.independence``: adjacent lines of a tapered window are
        correlated; Hann at 50 % overlap: 0.70). None where unknown (a model response,
        an older store): counted as 1.
    """

    freq_hz: np.ndarray
    H: np.ndarray
    units: str = ""
    coherence: np.ndarray | None = None
    random_error: np.ndarray | None = None
    n_avg: int | None = None
    input_psd: np.ndarray | None = None
    independent_fraction: float | None = None

    @property
    def magnitude(self) -> np.ndarray:
        return np.abs(self.H)

    @property
    def phase_rad(self) -> np.ndarray:
        return np.angle(self.H)

    def band(self, lo_hz: float, hi_hz: float) -> "FRF":
        """The part of the response with lo_hz <= f <= hi_hz."""
        tol = 1e-9 * max(hi_hz, 1.0)
        keep = (self.freq_hz >= lo_hz - tol) & (self.freq_hz <= hi_hz + tol)
        pick = lambda a: None if a is None else a[keep]  # noqa: E731
        return replace(self, freq_hz=self.freq_hz[keep], H=self.H[keep],
                       coherence=pick(self.coherence), random_error=pick(self.random_error),
                       input_psd=pick(self.input_psd))

    def to_tree(self, attrs: dict | None = None) -> dict:
        """As stored: freq, H, coherence, random_error, n_avg; units in the attributes."""
        return {"freq": self.freq_hz, "H": self.H, "coherence": self.coherence,
                "random_error": self.random_error, "n_avg": self.n_avg,
                "input_psd": self.input_psd,
                "_attrs": {"units": self.units, **({} if self.independent_fraction is None else
                           {"independent_fraction": self.independent_fraction}),
                           **(attrs or {})}}

    @classmethod
    def from_tree(cls, tree: dict) -> "FRF":
        n_avg = tree.get("n_avg")
        attrs = tree.get("_attrs", {})
        fraction = attrs.get("independent_fraction")
        return cls(np.asarray(tree["freq"]), np.asarray(tree["H"]),
                   str(attrs.get("units", "")), tree.get("coherence"),
                   tree.get("random_error"), None if n_avg is None else int(n_avg),
                   tree.get("input_psd"), None if fraction is None else float(fraction))

    def __sub__(self, other: "FRF") -> "FRF":
        if not np.array_equal(self.freq_hz, other.freq_hz):
            raise ValueError("FRFs on different frequency grids cannot be subtracted")
        return FRF(self.freq_hz, self.H - other.H, self.units)


def frfs_from_tree(tree: dict) -> dict[str, dict[str, FRF]]:
    """A stored ``{session: {quantity: FRF tree}}`` (``/spectra``, a fit's ``model_frf``)
    as ``{session: {quantity: FRF}}``."""
    return {s: {q: FRF.from_tree(t) for q, t in by_q.items() if q != "_attrs"}
            for s, by_q in tree.items() if s != "_attrs"}


def residual_sigma(measured: FRF, model_H: np.ndarray) -> np.ndarray:
    """``|H_meas - H_model| / (e |H_meas|)``: the misfit in random errors of the estimate.

    NaN where the random error is unknown or zero.
    """
    if measured.random_error is None:
        return np.full(len(measured.freq_hz), np.nan)
    sigma = np.asarray(measured.random_error, float) * np.abs(measured.H)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(sigma > 0, np.abs(measured.H - model_H) / np.where(sigma > 0, sigma, 1.0),
                        np.nan)


@dataclass(frozen=True)
class Spectra:
    """Auto and cross spectral densities of one input/output pair, from one pass."""

    freq_hz: np.ndarray
    Pxx: np.ndarray     # input auto-spectrum, units_x^2/Hz
    Pyy: np.ndarray     # output auto-spectrum, units_y^2/Hz
    Pxy: np.ndarray     # cross-spectrum, mean(conj(X) Y), units_x units_y/Hz
    n_avg: int          # segments averaged
    n_eff: float        # equivalent number of independent averages (Welch 1967)
    independent_fraction: float = 1.0   # independent lines / lines (spectral.independence)

    @property
    def coherence(self) -> np.ndarray:
        denom = self.Pxx * self.Pyy
        with np.errstate(invalid="ignore", divide="ignore"):
            g2 = np.where(denom > 0, np.abs(self.Pxy) ** 2 / denom, 0.0)
        return np.clip(g2, 0.0, 1.0)

    def frf(self, estimator: str = "H1") -> np.ndarray:
        """H1 = Pxy/Pxx (unbiased by output noise) or H2 = Pyy/Pyx (by input noise)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            if estimator == "H1":
                return self.Pxy / self.Pxx
            if estimator == "H2":
                return self.Pyy / np.conj(self.Pxy)
        raise ValueError(f"{estimator=} must be 'H1' or 'H2'")


def nperseg_for(n_samples: int, *, fs: float, overlap: float,
                segment_s: float | None = None, averages: int | None = None) -> int:
    """Segment length in samples, from a duration or from a number of averages.

    With ``averages=N`` the longest segment is chosen that still gives N segments at the
    given overlap: ``n_samples >= nperseg + (N - 1) * (nperseg - noverlap)``.
    """
    if (segment_s is None) == (averages is None):
        raise ValueError("give exactly one of segment_s and averages")
    if segment_s is not None:
        return int(round(segment_s * fs))
    # the continuous bound, plus room for the rounding of noverlap, then search down
    nperseg = int(np.floor(n_samples / (1.0 + (averages - 1) * (1.0 - overlap)))) + averages
    while nperseg > 1 and _n_segments(n_samples, nperseg, overlap) < averages:
        nperseg -= 1
    return nperseg


def noverlap_for(nperseg: int, overlap: float) -> int:
    return int(round(overlap * nperseg))


def _n_segments(n_samples: int, nperseg: int, overlap: float) -> int:
    step = nperseg - noverlap_for(nperseg, overlap)
    return 0 if n_samples < nperseg else (n_samples - nperseg) // step + 1


def effective_averages(window: np.ndarray, noverlap: int, n_avg: int) -> float:
    """Equivalent number of independent averages of overlapped segments.

    Welch (1967): var(P) ~ P^2 / n_avg * (1 + 2 sum_j (1 - j/n_avg) rho_j^2), rho_j the
    correlation of the window with itself shifted by j steps. Hann at 50 % overlap: rho_1
    = 1/6, so 19 segments count as about 18 independent ones.
    """
    step = len(window) - noverlap
    energy = float(np.sum(window ** 2))
    total = 1.0
    for j in range(1, n_avg):
        shift = j * step
        if shift >= len(window):
            break
        rho = float(np.sum(window[:-shift] * window[shift:])) / energy
        total += 2.0 * (1.0 - j / n_avg) * rho ** 2
    return n_avg / total


def cross_spectra(x: np.ndarray, y: np.ndarray, *, fs: float, window: str, nperseg: int,
                  noverlap: int, detrend: str) -> Spectra:
    """Pxx, Pyy and Pxy of input x and output y in one pass (scipy's scaling, averaging).

    Parameters
    ----------
    x, y : input and output signals, equal length.
    fs : sampling rate, Hz.
    window : a ``scipy.signal.get_window`` name (periodic, as scipy.signal.welch uses).
    nperseg, noverlap : segment length and overlap, samples.
    detrend : 'constant', 'linear' or 'none', applied to each segment.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"x and y must be 1-D of equal length, got {x.shape=} {y.shape=}")
    if not 0 <= noverlap < nperseg:
        raise ValueError(f"{noverlap=} must be in [0, {nperseg=})")
    if len(x) < nperseg:
        raise DataError(f"record of {len(x)} samples is shorter than one segment ({nperseg=})")
    step = nperseg - noverlap
    frames = np.lib.stride_tricks.sliding_window_view(np.stack([x, y]), nperseg, axis=-1)
    frames = frames[:, ::step, :]                      # (2, n_avg, nperseg), a view
    if detrend == "constant":
        frames = frames - frames.mean(axis=-1, keepdims=True)
    elif detrend == "linear":
        frames = signal.detrend(frames, axis=-1, type="linear")
    elif detrend != "none":
        raise ValueError(f"{detrend=} must be 'constant', 'linear' or 'none'")
    win = signal.get_window(window, nperseg)
    spectra = np.fft.rfft(frames * win, axis=-1)
    X, Y = spectra[0], spectra[1]
    n_avg = X.shape[0]
    scale = np.full(X.shape[1], 2.0 / (fs * np.sum(win ** 2)))
    scale[0] /= 2.0
    if nperseg % 2 == 0:
        scale[-1] /= 2.0
    Pxx = np.mean(X.real ** 2 + X.imag ** 2, axis=0) * scale
    Pyy = np.mean(Y.real ** 2 + Y.imag ** 2, axis=0) * scale
    Pxy = np.mean(np.conj(X) * Y, axis=0) * scale
    freq = np.arange(nperseg // 2 + 1) * (fs / nperseg)   # exact multiples of df
    return Spectra(freq, Pxx, Pyy, Pxy, n_avg, effective_averages(win, noverlap, n_avg),
                   independent_fraction(win, noverlap, n_avg))


def random_error(coherence: np.ndarray, n_eff: float) -> np.ndarray:
    """Normalised random error of |H|: sqrt(1 - g^2) / (|g| sqrt(2 n_d)) (Bendat & Piersol).

    A first-order result: it describes the spread of |H| well where it is below about 0.2
    (Bendat & Piersol, Random Data, section 9.2). Infinite where the coherence is zero.
    """
    g2 = np.asarray(coherence, dtype=float)
    with np.errstate(divide="ignore"):
        return np.where(g2 > 0, np.sqrt(np.clip(1.0 - g2, 0.0, None))
                        / (np.sqrt(g2) * np.sqrt(2.0 * n_eff)), np.inf)


def estimate_frf(x: np.ndarray, y: np.ndarray, *, fs: float, window: str, nperseg: int,
                 noverlap: int, detrend: str, estimator: str, units: str = "") -> FRF:
    """The FRF from input x to output y with coherence, random error and n_avg."""
    sp = cross_spectra(x, y, fs=fs, window=window, nperseg=nperseg, noverlap=noverlap,
                       detrend=detrend)
    g2 = sp.coherence
    return FRF(sp.freq_hz, sp.frf(estimator), units, g2, random_error(g2, sp.n_eff), sp.n_avg,
               sp.Pxx, sp.independent_fraction)

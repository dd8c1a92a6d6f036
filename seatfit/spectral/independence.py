"""How many independent frequency lines a Welch estimate holds.

Adjacent lines of a tapered (Hann) segment's DFT share information: the window's
spectrum is wider than one line, so the estimation errors of neighbouring lines are
correlated. A chi-square over N lines then spreads as if it had fewer terms, and a BIC
or a likelihood that counts N lines overstates the evidence. This module gives the
correlation of the errors at lag d lines and the equivalent fraction of independent
lines, for a window, an overlap and a number of averages.

Derivation (white input x, white output noise n, H1 error E_k = mean_s conj(X_k^s) N_k^s
over the segments s, to first order): with segments s and t shifted by D = (s - t)·step
samples,

    Cov(E_k, E_{k+d}) ∝ Σ_{s,t} |a(D_st, d)|²,   a(D, d) = Σ_n w_n w_{n+D} exp(j 2π d n / N),

so the correlation at lag d is ``γ_d = Σ_j (n_avg − |j|) |a(j·step, d)|² / (same at d = 0)``
(real and positive; it is also the correlation of the real parts, of the imaginary parts
and, to first order, of the moduli). A sum of squares of N such unit-variance residuals
has variance ``2 N (1 + 2 Σ_{d≥1} γ_d²)``, the variance of a chi-square of

    N_eff = N / (1 + 2 Σ_{d≥1} γ_d²)

terms: :func:`independent_fraction` is N_eff / N. Hann at 50 % overlap: γ_1 = 0.458,
γ_2 = 0.039, N_eff / N = 0.703 (0.716 without overlap, where γ_1 = 4/9 exactly).
A rectangular window without overlap gives 1. Smooth spectra (over the window's
bandwidth) and interior lines are assumed; the bins at 0 and Nyquist are not treated
apart.
"""

from __future__ import annotations

import numpy as np

__all__ = ["bin_correlation", "independent_fraction"]


def bin_correlation(window: np.ndarray, noverlap: int, n_avg: int, max_lag: int = 8
                    ) -> np.ndarray:
    """Correlation γ_d (d = 0..max_lag) of the H1 errors of lines d apart (module docstring).

    Parameters
    ----------
    window : the segment window, length nperseg (as applied: ``scipy.signal.get_window``).
    noverlap : samples shared by consecutive segments.
    n_avg : number of segments averaged.
    max_lag : largest lag returned, lines.
    """
    w = np.asarray(window, dtype=float)
    nperseg = w.size
    step = nperseg - int(noverlap)
    if step <= 0 or n_avg < 1:
        raise ValueError(f"need noverlap < nperseg and n_avg >= 1, got {noverlap=}, {nperseg=}, "
                         f"{n_avg=}")
    phase = np.exp(2j * np.pi * np.outer(np.arange(max_lag + 1), np.arange(nperseg)) / nperseg)
    total = np.zeros(max_lag + 1)
    for j in range(-(n_avg - 1), n_avg):
        shift = abs(j) * step
        if shift >= nperseg:
            continue
        product = w[:nperseg - shift] * w[shift:]
        total += (n_avg - abs(j)) * np.abs(phase[:, :nperseg - shift] @ product) ** 2
    return total / total[0]


def independent_fraction(window: np.ndarray, noverlap: int, n_avg: int) -> float:
    """N_eff / N: the equivalent fraction of independent lines (module docstring)."""
    gamma = bin_correlation(window, noverlap, n_avg)
    return float(1.0 / (1.0 + 2.0 * np.sum(gamma[1:] ** 2)))

"""What a Welch estimate makes of a response: the window's resolution bias.

A Welch estimate does not sample the true cross-spectrum at a line f_k; it averages it
over the segment window's spectral window (Bendat & Piersol, Random Data, 4th ed.,
section 8.5.1: the bias of a spectral estimate over a resolution bandwidth):

    E[G_xy(f_k)] = ∫ G_xy(f) |W(f - f_k)|² df / ∫ |W(f)|² df,

with W the window's Fourier transform. For an input whose spectrum is smooth over the
window's bandwidth (a broadband shaker signal), the expected H1 estimate is the response
averaged the same way:

    E[H1(f_k)] ≈ Σ_j K_j H(f_k + δ_j Δf),   K_j ∝ |W(δ_j)|²,  Σ_j K_j = 1,

with δ_j offsets in lines (Δf the line spacing) over the window's main lobe and first
side lobes. A sharp, lightly damped peak is flattened and widened by it; with a
coherence near 1 the random error can be smaller than that bias (Hann: about 1 % at a
peak of damping ratio 0.1 resolved by 20 lines per half-power bandwidth), and a model
compared with the raw estimate then "misses" a blurring that is not physics.

:func:`spectral_window` gives (δ_j, K_j) for a window name as scipy names it.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import signal

__all__ = ["spectral_window", "dense_grid", "folded_grid", "unfolded", "expected_estimate",
           "at_lines", "blurred"]

SPAN_LINES = 4.0           # offsets over ±4 lines: Hann's main lobe (±2) and side lobes
STEP_LINES = 0.125         # sampled every 1/8 line
# a fit's step (FitProblem's expected_windows, evaluated at every iteration): 33 offsets,
# not 65. The sum converges fast (|W|² is smooth): on lateral-3dof-B as published
# (damping ratio 0.1 at 4 Hz) at 0.125, 0.2 and 0.5 Hz lines it is within 3.4e-8 of the
# 1/16-line sum, relative to the response, where the random error is 1e-3 and more
FIT_STEP_LINES = 0.25


@functools.lru_cache(maxsize=8)
def spectral_window(window: str, nperseg: int = 256, step: float = STEP_LINES
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(offsets in lines, weights summing to 1) of ``window``'s |W|² (module docstring),
    every ``step`` lines.

    ``nperseg`` only sets how finely the window is sampled; the shape in lines does not
    depend on it for nperseg >> 1.
    """
    w = signal.get_window(window, nperseg, fftbins=True)
    delta = np.arange(-SPAN_LINES, SPAN_LINES + step / 2, step)
    n = np.arange(nperseg)
    W = np.exp(-2j * np.pi * np.outer(delta, n) / nperseg) @ w
    k = np.abs(W) ** 2
    k.setflags(write=False)
    delta.setflags(write=False)
    return delta, k / k.sum()


def dense_grid(freq_hz: np.ndarray, window: str, step: float = STEP_LINES
               ) -> tuple[np.ndarray, float]:
    """The frequencies at which to evaluate a response to average it over the spectral
    window, shape (n_freq * n_offsets,), and the line spacing Δf (median step)."""
    freq = np.asarray(freq_hz, dtype=float)
    df = float(np.median(np.diff(freq))) if freq.size > 1 else 1.0
    delta, _ = spectral_window(window, step=step)
    return (freq[:, None] + delta[None, :] * df).ravel(), df


def folded_grid(freq_hz: np.ndarray, window: str, step: float = STEP_LINES
                ) -> tuple[np.ndarray, np.ndarray]:
    """(:func:`dense_grid` folded to |f| > 0, where a model can be evaluated (0 Hz just
    above it), and the mask of its offsets below 0 Hz, which :func:`unfolded` restores)."""
    dense, df = dense_grid(freq_hz, window, step)
    return np.maximum(np.abs(dense), 1e-6 * df), dense < 0


def unfolded(H_folded: np.ndarray, below: np.ndarray) -> np.ndarray:
    """A real system's response on :func:`folded_grid` back on the dense grid: the
    complex conjugate at the offsets below 0 Hz (H(-f) = conj H(f))."""
    return np.where(below, np.conj(H_folded), H_folded)


def expected_estimate(H_dense: np.ndarray, n_freq: int, window: str,
                      step: float = STEP_LINES) -> np.ndarray:
    """E[H1] at the lines from the response on :func:`dense_grid` (last axis), shape
    (..., n_freq)."""
    delta, k = spectral_window(window, step=step)
    H = np.asarray(H_dense).reshape(*np.shape(H_dense)[:-1], n_freq, delta.size)
    return H @ k


def at_lines(H_dense: np.ndarray, n_freq: int, window: str) -> np.ndarray:
    """The response at the lines themselves (offset 0) from :func:`dense_grid`'s."""
    delta, _ = spectral_window(window)
    H = np.asarray(H_dense).reshape(*np.shape(H_dense)[:-1], n_freq, delta.size)
    return H[..., int(np.argmin(np.abs(delta)))]


def blurred(H_of, freq_hz: np.ndarray, window: str) -> tuple[np.ndarray, np.ndarray]:
    """(E[H1], H) at the lines ``freq_hz`` of a real system's response ``H_of(f)``
    (vectorised over f > 0; leading axes kept), from one evaluation on
    :func:`dense_grid`: at |f| (0 Hz just above it), complex conjugate below 0 Hz."""
    freq = np.asarray(freq_hz, dtype=float)
    folded, below = folded_grid(freq, window)
    H = unfolded(np.asarray(H_of(folded)), below)
    return expected_estimate(H, freq.size, window), at_lines(H, freq.size, window)


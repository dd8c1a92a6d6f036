"""The error budget a model is judged against: random error plus the window's bias.

A fitted model is compared with a Welch estimate, which is the true response blurred by
the segment window (:mod:`seatfit.spectral.resolution`). Where the model is sharp the
blurring can exceed the random error (coherence near 1), and a model that is right
"misses" the estimate there by a few standard deviations: chance food for any effect
that flattens peaks (extra damping). The diagnose stage therefore judges residuals
against the budget

    sigma_k² = (e_k |H_meas,k|)² + |E[H1_model](f_k) - H_model(f_k)|²

computed once from the baseline fit, the same for the baseline and every candidate:
the random error ``e`` of the estimate (Bendat & Piersol) and the bias the estimator
would add to the baseline model. As a normalised error (the FRF's ``random_error``
field) it is ``sqrt(e² + (b / |H_meas|)²)``.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..spectral.frf import FRF
from ..spectral.resolution import at_lines, dense_grid, expected_estimate


def resolution_bias(problem, x: np.ndarray, window: str) -> list[np.ndarray]:
    """|E[H1] - H| of the model at ``x`` on each target's lines (absolute, the FRF's
    units), for Welch estimates made with ``window``.

    The model is evaluated over the spectral window around every line (at |f|, 0 Hz just
    above, complex conjugate for negative frequencies, as a real system's response is),
    its softening springs linearised at the target's session level as in the fit. The
    blurred and the sharp response both come from that one evaluation of the model
    output (a channel delay, a smooth factor on it, is left out of both).
    """
    P = problem.model_params(np.atleast_2d(np.asarray(x, dtype=float)))
    out = []
    for i, m in enumerate(problem.measured):
        freq, df = dense_grid(m.frf.freq_hz, window)
        evaluate = problem.model.evaluator(np.maximum(np.abs(freq), 1e-6 * df), [m.output],
                                           singular="nan")
        H = problem.session_frf(evaluate, P, i)[m.output][0]
        H = np.where(freq < 0, np.conj(H), H)
        with np.errstate(invalid="ignore"):
            n = m.frf.freq_hz.size
            out.append(np.abs(expected_estimate(H, n, window) - at_lines(H, n, window)))
    return out


def with_bias(spectra: dict, problems_and_x, window: str) -> dict:
    """``spectra`` ({session: {quantity: FRF}}) with each fitted line's random error
    widened by the baseline model's resolution bias (module docstring). Lines outside
    the fit band, and FRFs without a random error, are kept as they are."""
    out = {s: dict(by_q) for s, by_q in spectra.items()}
    done = set()                    # a target fitted in two units is widened once
    for problem, x in problems_and_x:
        for m, bias in zip(problem.measured, resolution_bias(problem, x, window)):
            frf: FRF | None = out.get(m.session, {}).get(m.quantity)   # None: a mean unit
            if frf is None or frf.random_error is None or (m.session, m.quantity) in done:
                continue
            done.add((m.session, m.quantity))
            take = np.searchsorted(frf.freq_hz, m.frf.freq_hz)
            e = np.array(frf.random_error, dtype=float)
            with np.errstate(divide="ignore", invalid="ignore"):
                rel = np.nan_to_num(bias / np.abs(frf.H[take]), nan=0.0, posinf=0.0)
            e[take] = np.hypot(e[take], rel)
            out[m.session][m.quantity] = replace(frf, random_error=e)
    return out

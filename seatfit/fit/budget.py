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

The widening is conservative: at a peak blurred by 5 random errors (a lateral apparent
mass on 4 s segments) it also dilutes a real effect's evidence there (a hidden
softening's ΔBIC -82 became -33 and its effect size 2.7 sigma 0.9). Taking the
baseline's complex blurring (:func:`resolution_error`) out of the estimate instead
keeps that evidence, but was not better overall on the randomised benchmark's blurred
studies, and neither way passes every diagnose test on blurred synthetic estimates.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..spectral.frf import FRF
from ..spectral.resolution import blurred


def resolution_error(problem, x: np.ndarray, window: str) -> list[np.ndarray]:
    """``E[H1] - H`` of the model at ``x`` on each target's lines (complex, the FRF's
    units), for Welch estimates made with ``window``: the bias the estimator adds.

    The model is evaluated over the spectral window around every line (at |f|, 0 Hz just
    above, complex conjugate for negative frequencies, as a real system's response is),
    its softening springs linearised at the target's session level as in the fit. A
    channel skew is a smooth factor over the window: the quantity's bias is the model
    output's times that factor (``Channels.skewed``), the plate mass untouched.
    """
    P = problem.model_params(np.atleast_2d(np.asarray(x, dtype=float)))
    out = []
    for i, m in enumerate(problem.measured):
        def H_of(f, i=i, m=m):
            evaluate = problem.model.evaluator(f, [m.output], singular="nan")
            return problem.session_frf(evaluate, P, i)[m.output][0]
        n = m.frf.freq_hz.size
        with np.errstate(invalid="ignore"):
            expected, sharp = blurred(H_of, m.frf.freq_hz, window)
            blur = expected - sharp
        if i in problem.skews:
            col_in, col_out = problem.skews[i]
            taus = [0.0 if c is None else P[0, c] for c in (col_in, col_out)]
            blur = (m.channels.skewed(blur[None, :], m.frf.freq_hz, *taus)
                    - m.channels.skewed(np.zeros((1, n)), m.frf.freq_hz, *taus))[0]
        out.append(blur)
    return out


def with_bias(spectra: dict, problems_and_x, window: str) -> dict:
    """``spectra`` ({session: {quantity: FRF}}) with each fitted line's random error
    widened by the baseline model's resolution bias (module docstring). Lines outside
    the fit band, and FRFs without a random error, are kept as they are."""
    out = {s: dict(by_q) for s, by_q in spectra.items()}
    done = set()                    # a target fitted in two units is widened once
    for problem, x in problems_and_x:
        for m, error in zip(problem.measured, resolution_error(problem, x, window)):
            bias = np.abs(error)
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

"""What a model is judged against: the Welch estimate with the model's blurring taken out.

A Welch estimate does not sample the true response at its lines: it is the response
averaged over the segment window's spectral window (:mod:`seatfit.spectral.resolution`).
Where the response is sharp that blurring can exceed the random error (coherence near
1), and a model that is right "misses" the estimate there by several standard
deviations. The miss is structured (a peak flattened and widened), so an effect that
reshapes a peak, a tiny attached resonator, extra damping, fits it and looks
significant. The diagnose stage therefore compares every model with what the estimator
would make of the baseline, line by line (complex):

    H_judged,k = H_meas,k - (E[H1_model](f_k) - H_model(f_k)),

the model's expected blurring (:func:`resolution_error`) taken out of the estimate, with
the random error ``e |H_meas|`` kept (Bendat & Piersol). The baseline fitted to the raw
estimate has absorbed part of the blurring as damping, so its own blurring falls short:
the blurring taken out is that of the baseline refitted to the judged estimate
(``diagnose.search.judged_reference``: taken out at the fit, refitted, taken out again
at the refit, refitted). On a blurred vertical 7-DOF control a third round moved no
session's chi-square/n by 1e-3. A candidate that passes the bar is judged against its
own blurring (``diagnose.refine.own_blur``): where a missing effect moves or sharpens a
peak, the baseline's blurring is not the candidate's.

Measured on blurred estimates (the randomised diagnose benchmark, a vertical 7-DOF
control on 9.3 s segments): widening the random error by the blurring's modulus instead
(an earlier budget, sigma² = (e|H|)² + |b|²) brought chi-square/n to 1 but left the
structure, and a 0.13 kg "attached mass" resonating at 3.4 Hz took ΔBIC -71 from it;
with the blurring taken out no candidate is significant (taken out once from the raw
fit, without the refits, the best was at ΔBIC +5.8).

An FRF read from a file (a quantity of kind ``frf``) was made by an estimator the config
does not describe, and is judged as it is.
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


def welch_quantities(cfg) -> set[str]:
    """The config's quantities a Welch estimate of the logs made, with its window: those
    whose blurring :func:`without_blur` takes out (an FRF read from a file, or a
    reference curve, is judged as it is)."""
    return {q.name for q in cfg.estimate.quantities
            if q.kind in ("transmissibility", "apparent_mass") and q.frf is None}


def without_blur(spectra: dict, problems_and_x, cfg) -> dict:
    """``spectra`` ({session: {quantity: FRF}}, as estimated) with each fitted line's
    expected blurring by the config's window at the model (``problems_and_x``:
    [(problem, x)]) taken out (module docstring), the random error kept. Only the
    :func:`welch_quantities` are changed; lines outside the fit band, FRFs without a
    random error (not judged by chi-square) and a mean unit's targets are kept as they
    are."""
    estimated = welch_quantities(cfg)
    out = {s: dict(by_q) for s, by_q in spectra.items()}
    done = set()                    # a target fitted in two units is corrected once
    for problem, x in problems_and_x:
        for m, blur in zip(problem.measured, resolution_error(problem, x, cfg.estimate.window)):
            frf: FRF | None = out.get(m.session, {}).get(m.quantity)   # None: a mean unit
            if (frf is None or frf.random_error is None or m.quantity not in estimated
                    or (m.session, m.quantity) in done):
                continue
            done.add((m.session, m.quantity))
            take = np.searchsorted(frf.freq_hz, m.frf.freq_hz)
            h = np.array(frf.H, dtype=complex)
            h[take] -= np.nan_to_num(blur)
            out[m.session][m.quantity] = replace(frf, H=h)
    return out

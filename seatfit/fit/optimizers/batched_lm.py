"""Levenberg–Marquardt in the unit box, for many starts at once.

The local solver of :mod:`.multistart` and of the impact diagnosis: ``S`` starts of one
least-squares problem advance together. Every iteration is two calls of the batched
residual function: the trial points of the starts still running, then the
forward-difference neighbours of the accepted ones (``n`` rows a start; a rejected
step needs no new Jacobian, about a quarter of the steps). A batched model call costs
about a millisecond plus its rows, and the linear algebra of all starts is one
vectorised solve: this is what makes tens of starts cost about what they cost in
model evaluations alone, where :func:`scipy.optimize.least_squares` adds its Python
overhead per iteration and per start.

The method, per start (Madsen, Nielsen & Tingleff, *Methods for non-linear least squares
problems*, 2004, sections 3.2 and 3.4):

* step ``δ = -(JᵀJ + λ D)⁻¹ Jᵀr`` with Marquardt's scaling ``D = diag(JᵀJ)`` (floored
  at 1e-9 of its largest entry, so a parameter without influence does not make the
  system singular);
* bounds ``0 <= u <= 1``: a parameter at a bound whose gradient points out of the box
  is held for the step (its row and column are taken out); a parameter the step would
  take out of the box is put on its bound and the step of the others solved again
  with it there (an active-set correction; the clipped step alone can stall against a
  bound);
* the gain ratio ``ρ`` (actual over predicted decrease) sets λ: accepted (``ρ > 0``):
  ``λ ← λ max(1/3, 1 - (2ρ - 1)³)``; rejected: ``λ ← λ ν``, ``ν ← 2ν``;
* a start ends when an accepted step lowers the sum of squares by at most ``ftol`` of
  it (``"ftol"``), when the step is below ``xtol`` in every coordinate (``"xtol"``),
  when the largest free gradient component is at most ``gtol`` times the sum of
  squares (``"gtol"``), after ``max_iter`` iterations (``"budget"``), or when the
  ``screen`` stops it (the message the screen gives). A start whose first point the
  model cannot evaluate (a non-finite residual) ends at once (``"failed"``); a
  non-finite trial point is a rejected step.

Deterministic: no random numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = ["Starts", "solve", "CONVERGED"]

CONVERGED = ("ftol", "xtol", "gtol")     # the messages of a start that ended at a minimum
LAMBDA0 = 1e-3                  # initial damping, relative to Marquardt's scaling
LAMBDA_MAX = 1e12               # a start whose damping grows past this cannot move: "xtol"


@dataclass
class Starts:
    """The state of ``S`` starts: points ``u`` (S, n), residuals ``r`` (S, m), Jacobians
    ``J`` (S, m, n), sums of squares ``ssr`` (S,), iterations run ``nit`` (S,), the
    ``history`` of each start's sum of squares after every iteration (a list per start),
    and ``message`` (S,): "" while running, else why it ended."""
    u: np.ndarray
    r: np.ndarray
    J: np.ndarray
    ssr: np.ndarray
    nit: np.ndarray
    message: np.ndarray
    history: list = field(default_factory=list)

    @property
    def running(self) -> np.ndarray:
        return self.message == ""

    def stalled(self, i: int, window: int, factor: float) -> bool:
        """Whether start ``i``'s sum of squares fell by less than the share
        ``1 - factor`` over its last ``window`` iterations."""
        h = self.history[i]
        return len(h) > window and h[-1] > factor * h[-1 - window]


def _sums(r: np.ndarray) -> np.ndarray:
    """Sums of squares of residual rows; inf where not finite."""
    with np.errstate(invalid="ignore", over="ignore"):
        ssr = np.einsum("km,km->k", r, r)
    return np.where(np.isfinite(ssr), ssr, np.inf)


def _jacobian(residuals: Callable, U: np.ndarray, r: np.ndarray, starts: np.ndarray,
              h: float) -> np.ndarray:
    """Forward-difference Jacobians (k, m, n) at the points ``U`` (k, n) of ``starts``
    (k,) with residuals ``r`` (k, m), from ONE call of ``residuals`` on the k n
    neighbours; the step goes inward at the upper bound. A non-finite entry (a neighbour
    the model cannot evaluate) is 0."""
    k, n = U.shape
    step = np.where(U + h <= 1.0, h, -h)
    points = U[:, None, :] + np.eye(n)[None] * step[:, None, :]
    R = np.asarray(residuals(points.reshape(-1, n), np.repeat(starts, n)),
                   dtype=float).reshape(k, n, -1)
    with np.errstate(invalid="ignore", over="ignore"):
        J = ((R - r[:, None, :]) / step[:, :, None]).transpose(0, 2, 1)
    return np.where(np.isfinite(J), J, 0.0)


def _step(M: np.ndarray, g: np.ndarray, free: np.ndarray) -> np.ndarray:
    """``-M⁻¹ g`` over the ``free`` parameters of each start (0 for the others)."""
    eye = np.eye(M.shape[-1])
    M = np.where(free[:, :, None] & free[:, None, :], M, eye)
    delta = -np.linalg.solve(M, np.where(free, g, 0.0)[..., None])[..., 0]
    return np.where(free & np.isfinite(delta), delta, 0.0)


def solve(residuals: Callable[[np.ndarray, np.ndarray], np.ndarray], U0: np.ndarray, *,
          max_iter: int,
          ftol: float, xtol: float, gtol: float, h: float,
          screen: Callable[[Starts], dict] | None = None) -> Starts:
    """Run the starts ``U0`` (S, n) in [0, 1]^n to their ends (module docstring).

    Parameters
    ----------
    residuals : ``residuals(U, starts)``: rows ``U`` (k, n) of the unit box, and the start
        each row belongs to (k,) (for problems that differ by start, e.g. one per
        participant) -> residuals (k, m); a row the model cannot evaluate gives a
        non-finite residual.
    U0 : the starts.
    max_iter, ftol, xtol, gtol : the ends (module docstring).
    h : forward-difference step in the unit box.
    screen : called after every iteration with the state; returns ``{start: message}``
        for the running starts it stops (e.g. starts far above the best, or all of them
        once the caller has its answer).

    Returns
    -------
    Starts, every ``message`` set; ``u`` the best point of each start.
    """
    U0 = np.clip(np.asarray(U0, dtype=float), 0.0, 1.0)
    S, n = U0.shape
    r = np.asarray(residuals(U0, np.arange(S)), dtype=float)
    J = _jacobian(residuals, U0, r, np.arange(S), h)
    ssr = _sums(r)
    st = Starts(U0.copy(), r, J, ssr, np.zeros(S, dtype=int),
                np.where(np.isfinite(ssr), "", "failed").astype(object),
                [[float(c)] for c in ssr])
    lam = np.full(S, LAMBDA0)
    nu = np.full(S, 2.0)
    eye = np.eye(n)
    while True:
        idx = np.flatnonzero(st.running & (st.nit >= max_iter))
        st.message[idx] = "budget"
        idx = np.flatnonzero(st.running)
        if idx.size == 0:
            return st
        u, Jr, rr = st.u[idx], st.J[idx], st.r[idx]
        g = np.einsum("smp,sm->sp", Jr, rr)
        A = np.einsum("smp,smq->spq", Jr, Jr)
        free = ~(((u <= 0.0) & (g > 0)) | ((u >= 1.0) & (g < 0)))
        g_free = np.where(free, g, 0.0)
        flat = np.max(np.abs(g_free), axis=1) <= gtol * st.ssr[idx]
        st.message[idx[flat]] = "gtol"
        d = np.einsum("spp->sp", A)
        d = np.maximum(d, 1e-9 * d.max(axis=1, keepdims=True) + 1e-300)
        M = A + (lam[idx, None] * d)[:, :, None] * eye
        delta = _step(M, g, free)
        # a free parameter the step takes out of the box goes to its bound, and the
        # others' step is solved again with it there (an active-set correction: the
        # clipped step alone can stall against a bound)
        out = free & ((u + delta < 0.0) | (u + delta > 1.0))
        if out.any():
            held = np.where(out, np.clip(u + delta, 0.0, 1.0) - u, 0.0)
            again = _step(M, g + np.einsum("spq,sq->sp", M, held), free & ~out)
            delta = np.where(out, held, again)
        u_new = np.clip(u + delta, 0.0, 1.0)
        step = u_new - u
        # predicted decrease of the linear model for the projected step
        Jd = np.einsum("smp,sp->sm", Jr, step)
        predicted = -(2.0 * np.einsum("sp,sp->s", g, step) + np.einsum("sm,sm->s", Jd, Jd))
        moving = ~flat & (np.max(np.abs(step), axis=1) > xtol)
        st.message[idx[~flat & ~moving]] = "xtol"
        idx, u_new, predicted = idx[moving], u_new[moving], predicted[moving]
        if idx.size == 0:
            continue
        r_new = np.asarray(residuals(u_new, idx), dtype=float)
        ssr_new = _sums(r_new)
        old = st.ssr[idx]
        actual = old - ssr_new
        with np.errstate(invalid="ignore", divide="ignore"):
            rho = np.where(predicted > 0, actual / predicted, -1.0)
        better = np.isfinite(ssr_new) & (actual > 0)
        acc, rej = idx[better], idx[~better]
        if acc.size:
            st.J[acc] = _jacobian(residuals, u_new[better], r_new[better], acc, h)
        st.u[acc], st.r[acc], st.ssr[acc] = u_new[better], r_new[better], ssr_new[better]
        lam[acc] *= np.maximum(1.0 / 3.0, 1.0 - (2.0 * np.clip(rho[better], 0.0, 1.0) - 1.0) ** 3)
        nu[acc] = 2.0
        lam[rej] *= nu[rej]
        nu[rej] *= 2.0
        st.nit[idx] += 1
        for i in idx:
            st.history[i].append(float(st.ssr[i]))
        st.message[acc[actual[better] <= ftol * old[better]]] = "ftol"
        st.message[rej[lam[rej] > LAMBDA_MAX]] = "xtol"
        if screen is not None:
            for i, why in screen(st).items():
                if st.message[i] == "":
                    st.message[i] = why

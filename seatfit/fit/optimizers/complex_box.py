"""Box's Complex method with Liu & Qiu's bound re-centring.

Box (1965), "A new method of constrained optimization and a comparison with other
methods", Comput. J. 8, 42-52, as used by Liu & Qiu:

- a complex of ``k = 2·n_par`` vertices (``n_vertices``): the start plus ``k − 1``
  points uniform in the working box (from ``rng``);
- each iteration replaces the worst vertex by its reflection through the centroid of
  the others, ``x_r = c + α (c − x_w)`` with ``α = 1.3``; explicit bounds by clipping
  onto the box; while the new point is still the worst (or cannot be evaluated, Box's
  implicit constraints: NaN/inf objective) it moves half way to the centroid, at most
  ``max_halvings`` times, then half way to the best vertex (Guin's fix for a complex
  stuck at the centroid);
- stop when the spread of the objective over the complex is below
  ``ftol · |f_best|``, the vertices lie within ``xtol`` (scaled) of their centroid, or
  after ``maxiter`` iterations.

Liu & Qiu's rounds (their Fig. 2): the working bounds of each parameter are half and
double its start value (``bounds="start"``; ``[2x, x/2]`` for a negative start; a
start of 0 uses the problem's bounds), intersected with the problem's bounds (the
user's hard limits). After a run, every parameter within ``bound_rtol`` of its
working range from a working bound that is not a hard bound is re-centred: its new
start is its result and its new bounds half/double of it; the others keep their
bounds; all parameters start from the previous result. At most ``max_recentre``
re-centring rounds (so at most ``1 + max_recentre`` Complex runs: Liu & Qiu "forced
to stop after three repetitions"). The last run's result is returned; it is never
worse than the earlier ones because the previous result is a vertex of the new
complex. ``bounds="problem"`` runs Box once within the problem's bounds.

``polish="gradient"`` (not in Liu & Qiu) finishes with :mod:`.gradient` from the Complex
result: on the 8-DOF localised problem with all 24 parameters free, noise-free, the
Complex method alone stops at E = 23 with 21 parameters more than 1 % off; the polish
takes E to 1e-10 and every parameter to its truth in a further 0.2 s.

Box's method is sequential, but the trial points of one iteration do not depend on the
objective values: the reflection, its ``max_halvings`` moves towards the centroid and
Guin's move towards the best vertex are known before any of them is evaluated. A model
evaluation costs about the same for one parameter set as for a few (the per-call
overhead of assembly dominates), so ``trials_per_call`` of them are evaluated in one
batched call, in order, and the first acceptable one is taken exactly as the one-at-a-time
method would take it: the same vertices, fewer calls. ``nfev`` counts every evaluated
point, used or not. The initial complex is one batched call.
"""

from __future__ import annotations

import numpy as np

from seatfit.errors import FitError
from seatfit.fit.optimizers.base import (
    Evaluator,
    OptimizeResult,
    Option,
    check_options,
    check_rng,
    nonneg_int,
    optional,
    positive_float,
    positive_int,
    probability,
)
from seatfit.fit.optimizers import polish
from seatfit.fit.parameters import choice_error

NAME = "complex"


def _bounds_mode(key, v):
    if v not in ("start", "problem"):
        raise choice_error(key, v, ("start", "problem"), "bounds mode")
    return v


OPTIONS = {
    "alpha": Option(1.3, positive_float, "reflection factor (Box: 1.3)"),
    "n_vertices": Option(None, optional(positive_int), "vertices of the complex (default 2·n_par)"),
    "maxiter": Option(None, optional(positive_int), "iterations per run (default 500·n_par)"),
    "ftol": Option(1e-10, positive_float, "relative objective spread over the complex"),
    "xtol": Option(1e-8, positive_float, "vertex distance from the centroid, scaled coordinates"),
    "max_halvings": Option(10, positive_int, "moves towards the centroid of a repeated worst point"),
    "bounds": Option("start", _bounds_mode, "start: half/double of the start (Liu & Qiu) | problem"),
    "max_recentre": Option(3, nonneg_int, "re-centring rounds (Liu & Qiu: 3)"),
    "bound_rtol": Option(1e-3, probability, "'on a bound' tolerance, fraction of the working range"),
    "trials_per_call": Option(2, positive_int, "trial points of an iteration evaluated per batched call (1: one at a time)"),
    "polish": polish.OPTION,
}


def minimize(problem, rng, **options) -> OptimizeResult:
    """Minimise ``problem`` with Box's Complex method and bound re-centring."""
    rng = check_rng(rng)
    opts = check_options(NAME, options, OPTIONS)
    ev = Evaluator(problem, NAME)
    if opts["n_vertices"] is not None and opts["n_vertices"] < ev.n + 1:
        raise FitError(f"fit.options.n_vertices={opts['n_vertices']} must be at least n_par + 1 = {ev.n + 1}")
    return run(ev, opts, rng)


def start_bounds(x: np.ndarray, lower: np.ndarray, upper: np.ndarray, names=()) -> tuple[np.ndarray, np.ndarray]:
    """Half/double of ``x`` (``[2x, x/2]`` if negative), intersected with ``[lower, upper]``."""
    x = np.asarray(x, dtype=float)
    lo = np.where(x > 0, x / 2, 2 * x)
    hi = np.where(x > 0, 2 * x, x / 2)
    zero = x == 0
    lo = np.where(zero, lower, np.maximum(lo, lower))
    hi = np.where(zero, upper, np.minimum(hi, upper))
    for i in np.flatnonzero(zero & ~(np.isfinite(lower) & np.isfinite(upper))):
        nm = names[i] if i < len(names) else f"#{i}"
        raise FitError(f"complex: {nm} starts at 0, so half/double bounds are empty; give finite model.bounds.{nm}")
    return lo, hi


def box(ev: Evaluator, lo: np.ndarray, hi: np.ndarray, x_start: np.ndarray, opts: dict, rng: np.random.Generator):
    """One run of Box's Complex method in the box ``[lo, hi]`` starting from ``x_start``.

    Returns
    -------
    x : ndarray
    f : float
    trace : list of float
        Best objective after each iteration (first: the initial complex).
    nit : int
    message : str
    """
    n = ev.n
    span = hi - lo
    k = opts["n_vertices"] or 2 * n
    maxiter = opts["maxiter"] or 500 * n
    alpha, H = opts["alpha"], opts["max_halvings"]

    def f(U):
        return ev.f(np.clip(lo + np.atleast_2d(U) * span, lo, hi))

    u0 = np.clip((x_start - lo) / span, 0.0, 1.0)
    V = np.vstack([u0, rng.random((k - 1, n))])
    F = f(V)
    if not np.isfinite(F[0]):
        raise FitError("complex: the objective cannot be evaluated at the start; choose other start values")
    for j in range(1, k):  # implicit constraints: move infeasible initial vertices towards the feasible centroid
        for _ in range(H):
            if np.isfinite(F[j]):
                break
            c = V[:j][np.isfinite(F[:j])].mean(axis=0)
            V[j] = (V[j] + c) / 2
            F[j] = f(V[j])[0]
    trace = [float(F.min())]
    message = f"reached maxiter={maxiter}"
    it = 0
    for it in range(1, maxiter + 1):
        w = int(np.argmax(F))
        others = np.delete(np.arange(k), w)
        c = V[others].mean(axis=0)
        f_next_worst = F[others].max()
        # the reflection, its moves half way to the centroid, then half way to the best vertex
        trials = [np.clip(c + alpha * (c - V[w]), 0.0, 1.0)]
        for _ in range(H):
            trials.append((trials[-1] + c) / 2)
        trials.append((trials[-1] + V[int(np.argmin(F))]) / 2)
        ur, fr = _first_acceptable(f, trials, f_next_worst, opts["trials_per_call"])
        if np.isfinite(fr):  # accepted even if still the worst, as Box does, so the complex keeps moving
            V[w], F[w] = ur, fr
        trace.append(float(F.min()))
        fmin, fmax = F.min(), F.max()
        if fmax - fmin <= opts["ftol"] * max(abs(fmin), np.finfo(float).tiny):
            message = "objective spread over the complex below ftol"
            break
        if np.max(np.abs(V - V.mean(axis=0))) <= opts["xtol"]:
            message = "complex collapsed below xtol"
            break
    b = int(np.argmin(F))
    return np.clip(lo + V[b] * span, lo, hi), float(F[b]), trace, it, message


def _first_acceptable(f, trials: list[np.ndarray], f_next_worst: float, per_call: int):
    """The first trial point better than the next-worst vertex (the last one if none is),
    evaluating ``per_call`` points per call, in order. Returns (point, value)."""
    for start in range(0, len(trials), per_call):
        batch = trials[start:start + per_call]
        for ur, fr in zip(batch, f(np.array(batch))):
            if fr < f_next_worst:        # False for NaN and inf
                return ur, fr
    return ur, fr


def run(ev: Evaluator, opts: dict, rng: np.random.Generator) -> OptimizeResult:
    """Run the Complex method (with re-centring rounds), then the polish if asked for."""
    return polish.apply(ev, _complex(ev, opts, rng), opts["polish"])


def _complex(ev: Evaluator, opts: dict, rng: np.random.Generator) -> OptimizeResult:
    if opts["bounds"] == "problem":
        bad = [nm for nm, a, b in zip(ev.names, ev.lower, ev.upper) if not (np.isfinite(a) and np.isfinite(b))]
        if bad:
            raise FitError(f"complex with bounds=problem needs finite bounds; set model.bounds for {', '.join(bad)}")
        x, fx, trace, nit, msg = box(ev, ev.lower, ev.upper, ev.x0, opts, rng)
        return OptimizeResult(x=x, fun=fx, nfev=ev.nfev, nit=nit, trace=trace, message=msg, success=True,
                              extra={"rounds": [{"lower": ev.lower.tolist(), "upper": ev.upper.tolist(), "fun": fx}]})
    lo, hi = start_bounds(ev.x0, ev.lower, ev.upper, ev.names)
    x = ev.x0.copy()
    trace: list[float] = []
    rounds = []
    nit = 0
    tol = opts["bound_rtol"]
    for rnd in range(opts["max_recentre"] + 1):
        x, fx, tr, it, msg = box(ev, lo, hi, x, opts, rng)
        trace += tr
        nit += it
        rng_w = hi - lo
        on_lo = (x - lo <= tol * rng_w) & (lo > ev.lower)
        on_hi = (hi - x <= tol * rng_w) & (hi < ev.upper)
        flagged = on_lo | on_hi
        rounds.append({
            "round": rnd, "lower": lo.tolist(), "upper": hi.tolist(), "fun": fx, "message": msg,
            "on_bound": [nm for nm, fl in zip(ev.names, flagged) if fl],
        })
        if not flagged.any():
            message = f"all parameters inside their bounds after {rnd + 1} run(s)"
            success = True
            break
        if rnd == opts["max_recentre"]:
            message = f"parameters still on a bound after {rnd} re-centring round(s): {', '.join(rounds[-1]['on_bound'])}"
            success = False
            break
        new_lo, new_hi = start_bounds(x, ev.lower, ev.upper, ev.names)
        lo, hi = np.where(flagged, new_lo, lo), np.where(flagged, new_hi, hi)
    return OptimizeResult(x=x, fun=fx, nfev=ev.nfev, nit=nit, trace=trace, message=message, success=success,
                          extra={"rounds": rounds})

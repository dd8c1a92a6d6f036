"""Multistart bounded least squares: the default fit, global by design, with its evidence.

A biodynamic model's objective has several basins (a resonance can be made by either
of two springs, a mass can trade against a damper), and a local method ends in the one
its start lies in. This strategy runs bounded Levenberg–Marquardt (:mod:`.batched_lm`)
from many starts and says how sure it is of the best one:

1. Starts: the config/catalog start, then a scrambled Sobol sequence
   (:class:`scipy.stats.qmc.Sobol`, seeded from ``rng``) in
   :class:`~.coordinates.BoxCoordinates` (log-uniform for the positive parameters that
   span decades: stiffness, damping, masses bounded by 0; linear otherwise). Sobol
   points come in blocks of ``round_size`` (a power of 2 keeps the sequence balanced);
   half of each block (``near_start``) is placed within ``near_width`` (one decade) of
   the config start, the study's prior, the other half in the whole box.
2. Every start of a round runs at once (:func:`.batched_lm.solve`): an iteration of all
   of them is two batched model calls, their trial points and then the
   forward-difference neighbours of the accepted ones.
3. After each round the best value so far is the candidate minimum; ``hits`` counts the
   starts that ended within ``hit_rtol`` (relative) of it. The search stops when
   ``hits >= min_hits`` (independent starts agreeing on the same lowest value) and the
   share of the box not yet seen to drain to any minimum found (:func:`unexplored`,
   Boender & Rinnooy Kan's Bayesian estimate) is at most ``unexplored``: three starts can
   agree on a wrong basin when a landscape has many, and the second rule asks for more
   starts exactly then. Otherwise it stops when ``max_starts`` have run. ``hits``, the
   starts and the estimate are recorded; ``success`` is False when the rule was not met.
   A start still above ``abandon_ratio`` x the lowest value a start has finished at
   that has lowered its value by less than 1 % over its last ``patience`` iterations
   is abandoned (it sits in another basin, or crawls along a bound); it counts as a
   start, never as a hit.
   Whether the best point is a first-order point is the fit verdict's to say
   (:mod:`seatfit.fit.verdict`), for every optimiser alike.

Deterministic: the same rng state gives the same starts and the same bits.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import qmc

from seatfit.errors import FitError, ModelError
from seatfit.fit.optimizers import batched_lm
from seatfit.fit.optimizers.base import (
    Evaluator,
    OptimizeResult,
    Option,
    check_options,
    check_rng,
    boolean,
    positive_float,
    probability,
    positive_int,
)
from seatfit.fit.optimizers.coordinates import BoxCoordinates

NAME = "multistart"
STALL = 0.99       # stalled: the best value fell by less than 1 % over `patience` evaluations


def _power_of_two(key, v):
    v = positive_int(key, v)
    if v & (v - 1):
        raise FitError(f"{key}={v} must be a power of 2 (1, 2, 4, 8, 16, ...): it keeps the "
                       "Sobol sequence balanced")
    return v


OPTIONS = {
    "round_size": Option(8, _power_of_two, "Sobol starts per round (a power of 2); the first round adds the config start"),
    "max_starts": Option(64, positive_int, "Sobol starts at most (the config start not counted)"),
    "min_hits": Option(3, positive_int, "starts that must reach the best value before the search stops"),
    "unexplored": Option(0.05, positive_float, "the search also needs the Bayesian estimate of the unexplored share of the box below this"),
    "hit_rtol": Option(1e-4, positive_float, "relative distance to the best value that counts as reaching it"),
    "distinct_rtol": Option(1e-2, positive_float, "minima closer than this (relative) count as one in the unexplored estimate"),
    "max_iter": Option(100, positive_int, "Levenberg-Marquardt iterations per start (each a trial point, and its Jacobian when the step is accepted)"),
    "patience": Option(10, positive_int, "iterations over which a start far above the best must lower its value by 1 % or be abandoned"),
    "abandon_ratio": Option(10.0, positive_float, "abandon a start still above this times the best finished value"),
    "ftol": Option(1e-10, positive_float, "a start ends when a step lowers its sum of squares by at most this share"),
    "xtol": Option(1e-10, positive_float, "a start ends when its step is below this in every box coordinate"),
    "gtol": Option(1e-10, positive_float, "a start ends when its largest free gradient component is at most this times its sum of squares"),
    "diff_step": Option(1e-7, positive_float, "forward-difference step, box coordinates"),
    "near_start": Option(0.5, probability, "share of each round's Sobol starts placed in the config start's neighbourhood"),
    "near_width": Option(0.25, positive_float, "half-width of that neighbourhood, box coordinates (0.25: one decade of a [0, hi] parameter)"),
    "include_start": Option(True, boolean, "the config start is the first start (false: Sobol starts only)"),
}


def minimize(problem, rng, **options) -> OptimizeResult:
    """Minimise ``problem``'s sum of squared residuals from many starts (module docstring)."""
    rng = check_rng(rng)
    opts = check_options(NAME, options, OPTIONS)
    ev = Evaluator(problem, NAME, need_finite=True)
    if not ev.has_residuals():
        raise FitError(f"{NAME}: the objective gives no residual vector; choose another "
                       "optimizer (nelder-mead, ga)")
    return run(ev, opts, rng)


def _screen(ends: list, best_final: list[float], opts: dict, atol: float):
    """The screen of one round's :func:`batched_lm.solve`: stop the starts that are above
    ``abandon_ratio`` times the lowest value a start has finished at and have stalled
    (lowered by less than 1 % over their last ``patience`` iterations; a start still
    descending goes on, whatever its value). Once the starts finished so far (``ends``
    of earlier rounds and this round's) meet the stopping rule, and no start still
    running is below their best, the rest of the round is stopped too: the search has
    its answer."""
    def screen(st: batched_lm.Starts) -> dict:
        done = np.flatnonzero(~st.running)
        for i in done:
            if st.message[i] in batched_lm.CONVERGED:
                best_final[0] = min(best_final[0], float(st.ssr[i]))
        running = np.flatnonzero(st.running)
        best, _, _, met = _rule(ends + [(st.ssr[i], st.u[i], st.message[i]) for i in done],
                                opts, atol)
        if met and np.all(st.ssr[running] >= best * (1 - opts["hit_rtol"])):
            return {i: "stopped: the search had its answer" for i in running}
        limit = opts["abandon_ratio"] * best_final[0]
        return {i: "abandoned" for i in running
                if st.ssr[i] > limit and st.stalled(i, opts["patience"], STALL)}
    return screen


def _rule(ends: list, opts: dict, atol: float) -> tuple[float, int, float, bool]:
    """(best value, hits, unexplored share, whether the stopping rule is met) of the
    starts' ends [(ssr, u, message)]. Starts stopped because the rule was met count
    neither as minima nor as unresolved."""
    ssr = np.array([e[0] for e in ends if not e[2].startswith("stopped")] or [np.inf])
    best = float(ssr.min())
    hits = int(np.sum(ssr <= best * (1 + opts["hit_rtol"]) + atol))
    left = unexplored([e[0] for e in ends if _converged(e[2])],
                      sum(not _converged(e[2]) and not e[2].startswith("stopped") for e in ends),
                      opts["distinct_rtol"], atol)
    return best, hits, left, bool(np.isfinite(best) and hits >= opts["min_hits"]
                                  and left <= opts["unexplored"])


def _converged(message: str) -> bool:
    """Whether a start ended at a local minimum (not abandoned, failed, out of budget or
    stopped)."""
    return message in batched_lm.CONVERGED


def _best(ends: list) -> np.ndarray:
    """The end point of lowest value (starts stopped by the rule are not ends)."""
    return min((e for e in ends if not e[2].startswith("stopped")), key=lambda e: e[0])[1]


def unexplored(minima: list[float], unresolved: int, rtol: float, atol: float = 0.0) -> float:
    """Boender & Rinnooy Kan's (1987) Bayesian estimate of the share of the box not yet
    seen to drain to any minimum found: ``w (w + 1) / (n (n - 1))`` for ``n`` starts
    that found ``w`` distinct minima. ``minima`` are the values of the starts that
    converged (values within ``rtol`` relative or ``atol`` are one minimum); the ``unresolved`` starts
    (abandoned far above the best, or out of budget) count as samples of one more,
    worse, minimum. Many starts agreeing on few minima make it small; every new
    minimum raises it."""
    values = np.sort(np.asarray(minima, dtype=float))
    n = values.size + unresolved
    if n < 2:
        return 1.0
    w = int(unresolved > 0)
    if values.size:
        w += 1 + int(np.sum(values[1:] > values[:-1] * (1 + rtol) + atol))
    return float(min(1.0, w * (w + 1) / (n * (n - 1))))


def _place(points: np.ndarray, u_start: np.ndarray, opts: dict) -> np.ndarray:
    """Sobol points of the unit box -> starts: the first ``near_start`` share of them into
    the config start's neighbourhood, ``u_start +- near_width`` (box
    coordinates: 0.25 is one decade of a [0, hi] parameter, clipped to the box), the
    others left where they fall in the whole box. The config start is the study's prior
    (published or catalog values): a body's parameters rarely lie decades from it, and
    the whole box is still searched."""
    near = np.zeros(len(points), dtype=bool)
    near[: int(round(opts["near_start"] * len(points)))] = True
    moved = np.clip(u_start + opts["near_width"] * (2.0 * points - 1.0), 0.0, 1.0)
    return np.where(near[:, None], moved, points)


def run(ev: Evaluator, opts: dict, rng: np.random.Generator) -> OptimizeResult:
    """Run the multistart search on an :class:`Evaluator` with checked options."""
    n = ev.n
    box = BoxCoordinates(ev.lower, ev.upper)
    sobol = qmc.Sobol(n, scramble=True, seed=rng)

    def residuals(U, starts=None):
        """Residuals of a batch; a set the model cannot evaluate (ModelError) gets inf
        instead of failing the batch (the batch is halved until the sets that fail are
        alone). The problem is the same for every start."""
        try:
            return ev.r(box.to_x(U))
        except ModelError:
            if len(U) == 1:
                return np.full((1, n_residuals), np.inf)
            half = len(U) // 2
            return np.vstack([residuals(U[:half]), residuals(U[half:])])

    try:
        r0 = ev.r(ev.x0[None, :])[0]
    except ModelError as e:
        raise FitError(f"{NAME}: the model cannot be evaluated at the start: {e}") from None
    n_residuals = r0.size
    # a best value of (nearly) 0, noise-free data: ends within 1e-12 of the start's sum of
    # squares count as reaching it too
    start_ssr = float(r0 @ r0)
    atol = 1e-12 * start_ssr if np.isfinite(start_ssr) else 0.0

    ends: list[tuple[float, np.ndarray, str]] = []     # (ssr, u, message) per start
    trace = [ev.f1(ev.x0)]
    rounds = []
    best_ssr, hits = np.inf, 0
    best_final = [np.inf]            # lowest value a start has finished at (the screen's)
    used = 0
    u_start = np.clip(box.to_u(ev.x0), 0.0, 1.0)
    while True:
        block = []
        if not ends and opts["include_start"]:
            block.append(u_start)
        take = min(opts["round_size"], opts["max_starts"] - used)
        if take > 0:
            block += list(_place(sobol.random(opts["round_size"]), u_start, opts)[:take])
            used += take
        if not block:
            break
        st = batched_lm.solve(residuals, np.array(block), max_iter=opts["max_iter"],
                              ftol=opts["ftol"], xtol=opts["xtol"], gtol=opts["gtol"],
                              h=opts["diff_step"],
                              screen=_screen(ends, best_final, opts, atol))
        ends += [(float(st.ssr[i]), st.u[i], str(st.message[i])) for i in range(len(block))]
        best_ssr, hits, left, met = _rule(ends, opts, atol)
        trace.append(float(ev.f1(box.to_x(_best(ends)))) if np.isfinite(best_ssr) else np.inf)
        rounds.append({"starts": len(ends), "best_ssr": best_ssr, "hits": hits,
                       "unexplored": left})
        if met or used >= opts["max_starts"]:
            break
    if not np.isfinite(best_ssr):
        raise FitError(f"{NAME}: the model could not be evaluated from any of {len(ends)} "
                       "starts (every start gave a non-finite residual)")
    u_best = np.clip(_best(ends), 0.0, 1.0)
    x = ev.clip(box.to_x(u_best))
    fx = ev.f1(x)
    trace.append(fx)
    message = (f"{hits} of {len(ends)} starts reached the best value" if met else
               f"{hits} of {len(ends)} starts reached the best value (min_hits="
               f"{opts['min_hits']}), unexplored {left:.2f} (at most {opts['unexplored']}); "
               "raise fit.options.max_starts")
    return OptimizeResult(
        x=x, fun=fx, nfev=ev.nfev, nit=len(rounds), trace=trace, message=message, success=met,
        extra={"hits": hits, "starts": len(ends), "rounds": rounds, "unexplored": left,
               "log_coordinates": [nm for nm, lg in zip(ev.names, box.log) if lg]})

"""Multistart bounded least squares: the default fit, global by design, with its evidence.

A biodynamic model's objective has several basins (a resonance can be made by either
of two springs, a mass can trade against a damper), and a local method ends in the one
its start lies in. This strategy runs :func:`scipy.optimize.least_squares` (trust-region
reflective, bounds) from many starts and says how sure it is of the best one:

1. Starts: the config/catalog start, then a scrambled Sobol sequence
   (:class:`scipy.stats.qmc.Sobol`, seeded from ``rng``) in the box, in
   :class:`~.coordinates.BoxCoordinates` (log-uniform for the positive parameters that
   span decades: stiffness, damping, masses bounded by 0; linear otherwise). Sobol
   points come in blocks of ``round_size`` (a power of 2 keeps the sequence balanced).
2. Every start of a round runs at once (:mod:`.lockstep`): the residuals and the
   forward-difference Jacobians (``n_par`` perturbed sets per Jacobian) that the
   starts ask for are evaluated in ONE batched model call.
3. After each round the best value so far is the candidate minimum; ``hits`` counts the
   starts that ended within ``hit_rtol`` (relative) of it. The search stops when
   ``hits >= min_hits`` (independent starts agreeing on the same lowest value) and the
   share of the box not yet seen to drain to any minimum found (:func:`unexplored`,
   Boender & Rinnooy Kan's Bayesian estimate) is at most ``unexplored``: three starts can
   agree on a wrong basin when a landscape has many, and the second rule asks for more
   starts exactly then. Otherwise it stops when ``max_starts`` have run. ``hits``, the
   starts and the estimate are recorded; ``success`` is False when the rule was not met.
   A start still above ``abandon_ratio`` x the lowest value a start has finished at
   that has lowered its value by less than 1 % over its last ``patience`` evaluations
   is abandoned
   (it sits in another basin, or crawls along a bound); it counts as a start, never
   as a hit.
   Whether the best point is a first-order point is the fit verdict's to say
   (:mod:`seatfit.fit.verdict`), for every optimiser alike.

Deterministic: the same rng state gives the same starts and the same bits.
"""

from __future__ import annotations

import numpy as np
from scipy import optimize
from scipy.stats import qmc

from seatfit.errors import FitError, ModelError
from seatfit.fit.optimizers import lockstep
from seatfit.fit.optimizers.base import (
    Evaluator,
    OptimizeResult,
    Option,
    check_options,
    check_rng,
    boolean,
    positive_float,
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
    "hit_rtol": Option(1e-6, positive_float, "relative distance to the best value that counts as reaching it"),
    "max_nfev": Option(100, positive_int, "residual evaluations per start (least_squares' max_nfev)"),
    "patience": Option(10, positive_int, "evaluations over which a start far above the best must lower its value by 1 % or be abandoned"),
    "abandon_ratio": Option(10.0, positive_float, "abandon a start still above this times the best finished value"),
    "ftol": Option(1e-10, positive_float, "least_squares ftol"),
    "xtol": Option(1e-10, positive_float, "least_squares xtol (box coordinates)"),
    "gtol": Option(1e-10, positive_float, "least_squares gtol"),
    "diff_step": Option(1e-7, positive_float, "forward-difference step, box coordinates"),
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


class _Start:
    """One least_squares run in box coordinates; its requests go through ``request``
    (batched with the other starts' by :func:`lockstep.run`).

    Each residual request carries the forward-difference points of its Jacobian too
    (n + 1 rows): least_squares asks for the Jacobian wherever it accepts a step, and a
    batched row costs a few per cent of a call, so a step costs one round trip instead
    of two. ``ssr``, ``u`` and ``evaluations`` are its best so far (read by the screen).
    """

    def __init__(self, u0: np.ndarray):
        self.u0 = u0
        self.ssr, self.u, self.evaluations = np.inf, u0, 0
        self.history: list[float] = []       # best ssr after each evaluation
        self.message = ""

    def stalled(self, window: int) -> bool:
        """Whether the best value fell by less than 1 % (STALL) over the last
        ``window`` evaluations."""
        return (len(self.history) > window
                and self.history[-1] > STALL * self.history[-1 - window])

    def __call__(self, request, h: float, opts: dict) -> "_Start":
        n = self.u0.size
        cache = {}

        def evaluate(u):
            step = np.where(u + h > 1.0, -h, h)
            R = request(np.vstack([u, u + np.diag(step)]))
            r = R[0]
            cache["u"], cache["r"] = u.copy(), r
            with np.errstate(invalid="ignore"):
                J = ((R[1:] - r) / step[:, None]).T
            cache["J"] = np.where(np.isfinite(J), J, 0.0)    # a step into an unevaluable set
            ssr = float(r @ r)
            self.evaluations += 1
            if ssr < self.ssr:
                self.ssr, self.u = ssr, u.copy()
            self.history.append(self.ssr)

        def fun(u):
            evaluate(u)
            return cache["r"]

        def jac(u):
            if not np.array_equal(cache.get("u"), u):
                evaluate(u)
            return cache["J"]

        try:
            res = optimize.least_squares(
                fun, self.u0, jac=jac, bounds=(np.zeros(n), np.ones(n)), method="trf",
                ftol=opts["ftol"], xtol=opts["xtol"], gtol=opts["gtol"],
                max_nfev=opts["max_nfev"], x_scale=1.0)
        except lockstep.Stopped:            # the screen set the message
            return self
        if 2.0 * float(res.cost) <= self.ssr:
            self.ssr, self.u = 2.0 * float(res.cost), np.asarray(res.x)
        self.message = str(res.message)
        return self


def _screen(runs: list[_Start], ends: list, best_final: list[float], opts: dict, atol: float):
    """Stop the starts that are above ``abandon_ratio`` times the lowest value a start
    has finished at and have stalled: lowered by less than 1 % over their last
    ``patience`` evaluations (a start still descending goes on, whatever its value).
    Once the starts finished so far (``ends`` of earlier rounds and this round's) meet
    the stopping rule, and no start still running is below their best, the rest of the
    round is stopped too: the search has its answer."""
    def screen(waiting, finished):
        done = [s for s in finished.values() if isinstance(s, _Start)]
        for start in done:
            if _converged(start.message):
                best_final[0] = min(best_final[0], start.ssr)
        best, _, _, met = _rule(ends + [(s.ssr, s.u, s.message) for s in done], opts, atol)
        if met and all(runs[i].ssr >= best * (1 - opts["hit_rtol"]) for i in waiting):
            for i in waiting:
                runs[i].message = "stopped: the search had its answer"
            return set(waiting)
        limit = opts["abandon_ratio"] * best_final[0]
        stop = {i for i in waiting if runs[i].ssr > limit and runs[i].stalled(opts["patience"])}
        for i in stop:
            runs[i].message = "abandoned"
        return stop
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
                      opts["hit_rtol"], atol)
    return best, hits, left, bool(np.isfinite(best) and hits >= opts["min_hits"]
                                  and left <= opts["unexplored"])


def _converged(message: str) -> bool:
    """Whether a start ended at a local minimum (not abandoned, failed or out of budget)."""
    return not message.startswith(("abandoned", "failed", "The maximum", "stopped"))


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


def run(ev: Evaluator, opts: dict, rng: np.random.Generator) -> OptimizeResult:
    """Run the multistart search on an :class:`Evaluator` with checked options."""
    n = ev.n
    box = BoxCoordinates(ev.lower, ev.upper)
    sobol = qmc.Sobol(n, scramble=True, seed=rng)
    h = opts["diff_step"]

    def residuals(U):
        """Residuals of a batch; a set the model cannot evaluate (ModelError: a coordinate
        left with no mass, stiffness or damping) gets inf instead of failing the batch."""
        X = box.to_x(np.clip(U, 0.0, 1.0))
        try:
            return ev.r(X)
        except ModelError:
            if len(X) == 1:
                return np.full((1, n_residuals), np.inf)
            return np.vstack([residuals(u[None, :]) for u in U])

    try:
        r0 = ev.r(ev.x0[None, :])[0]
    except ModelError as e:
        raise FitError(f"{NAME}: the model cannot be evaluated at the start: {e}") from None
    n_residuals = r0.size
    # a best value of (nearly) 0, noise-free data: ends within 1e-12 of the start's sum of
    # squares count as reaching it too
    start_ssr = float(r0 @ r0)
    atol = 1e-12 * start_ssr if np.isfinite(start_ssr) else 0.0

    starts: list[np.ndarray] = []
    ends: list[tuple[float, np.ndarray, str]] = []     # (ssr, u, message) per start
    trace = [ev.f1(ev.x0)]
    rounds = []
    best_ssr, hits = np.inf, 0
    best_final = [np.inf]            # lowest value a start has finished at (the screen's)
    used = 0
    while True:
        block = []
        if not starts and opts["include_start"]:
            block.append(np.clip(box.to_u(ev.x0), 0.0, 1.0))
        take = min(opts["round_size"], opts["max_starts"] - used)
        if take > 0:
            block += list(sobol.random(opts["round_size"])[:take])
            used += take
        if not block:
            break
        starts += block
        runs = [_Start(u0) for u0 in block]
        out = lockstep.run([lambda req, run=run: run(req, h, opts) for run in runs],
                           residuals, _screen(runs, ends, best_final, opts, atol))
        for res in out:
            if isinstance(res, _Start):
                ends.append((res.ssr, res.u, res.message))
            else:                               # a start the model cannot evaluate
                ends.append((np.inf, np.full(n, np.nan), f"failed: {res}"))
        best_ssr, hits, left, met = _rule(ends, opts, atol)
        trace.append(float(ev.f1(box.to_x(_best(ends)))) if np.isfinite(best_ssr) else np.inf)
        rounds.append({"starts": len(ends), "best_ssr": best_ssr, "hits": hits,
                       "unexplored": left})
        if met or used >= opts["max_starts"]:
            break
    if not np.isfinite(best_ssr):
        raise FitError(f"{NAME}: the model could not be evaluated from any of {len(ends)} starts; "
                       f"{ends[0][2]}")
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

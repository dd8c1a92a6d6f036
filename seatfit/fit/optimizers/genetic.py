"""Real-coded genetic algorithm (the 7-DOF study's MATLAB ``ga`` runs).

Defaults follow the study's HOM GA step: population 180, 18 elites, crossover
fraction 0.85, 100 generations, function tolerance 1e-12. The study kept MATLAB's
defaults for the other operators; this is what we implement in their place, in
scaled coordinates (unit box of the bounds, which must be finite):

- creation: uniform random in the box (``include_x0`` puts the start in it);
- fitness scaling: rank, ``1/sqrt(rank)`` (MATLAB ``fitscalingrank``), infinite
  objectives get fitness 0;
- selection: stochastic universal sampling (MATLAB ``selectionstochunif``);
- elitism: the ``elites`` best survive unchanged;
- of the other ``pop_size − elites`` children, ``round(crossover_prob · ...)`` come
  from scattered crossover (each gene from either parent, MATLAB
  ``crossoverscattered``) and the rest from mutation;
- adaptive mutation: Gaussian steps of standard deviation ``sigma · box width``,
  reflected at the bounds (always feasible, in the spirit of MATLAB's
  ``mutationadaptfeasible``); ``sigma`` starts at ``mutation_scale`` and is multiplied
  by 1.5 after a generation that improved the best and by 0.8 after one that did not
  (kept within [1e-6, 0.5]);
- stop after ``generations``, or when the best improved by less than
  ``ftol · max(1, |f|)`` per generation on average over ``stall_generations``.

Each generation is ONE batched ``problem.objective`` call (the children; elites keep
their values). All randomness comes from ``rng``: same seed, same bits.
"""

from __future__ import annotations

import numpy as np

from seatfit.errors import FitError
from seatfit.fit.optimizers import polish
from seatfit.fit.optimizers.base import (
    Evaluator,
    OptimizeResult,
    Option,
    boolean,
    check_options,
    check_rng,
    nonneg_int,
    positive_float,
    positive_int,
    probability,
)

NAME = "ga"

OPTIONS = {
    "pop_size": Option(180, positive_int, "population size (the study: 180)"),
    "elites": Option(18, nonneg_int, "individuals kept unchanged each generation (the study: 18)"),
    "crossover_prob": Option(0.85, probability, "fraction of non-elite children made by crossover (0.85)"),
    "generations": Option(100, positive_int, "maximum generations (the study: 100)"),
    "mutation_scale": Option(0.1, positive_float, "initial mutation step, fraction of the box width"),
    "stall_generations": Option(50, positive_int, "generations over which the stall test averages"),
    "ftol": Option(1e-12, positive_float, "function tolerance of the stall test (the study: 1e-12)"),
    "include_x0": Option(False, boolean, "put problem.x0 in the initial population"),
    "polish": polish.OPTION,
}

SIGMA_UP, SIGMA_DOWN, SIGMA_MIN, SIGMA_MAX = 1.5, 0.8, 1e-6, 0.5


def check_ga_options(opts: dict) -> dict:
    """Cross-option checks (``elites < pop_size``)."""
    if opts["elites"] >= opts["pop_size"]:
        raise FitError(f"fit.options.elites={opts['elites']} must be less than pop_size={opts['pop_size']}")
    return opts


def minimize(problem, rng, **options) -> OptimizeResult:
    """Minimise ``problem`` with the genetic algorithm."""
    rng = check_rng(rng)
    opts = check_ga_options(check_options(NAME, options, OPTIONS))
    ev = Evaluator(problem, NAME, need_finite=True)
    return polish.apply(ev, run(ev, opts, rng), opts["polish"])


def _sus(fitness: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    """Stochastic universal sampling of ``k`` indices, returned in random order."""
    total = fitness.sum()
    p = fitness / total if total > 0 else np.full(fitness.size, 1.0 / fitness.size)
    c = np.cumsum(p)
    c[-1] = 1.0
    pointers = (rng.random() + np.arange(k)) / k
    idx = np.searchsorted(c, pointers, side="right")
    return rng.permutation(np.minimum(idx, fitness.size - 1))


def _reflect(U: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    U = np.where(U > hi, 2 * hi - U, U)
    U = np.where(U < lo, 2 * lo - U, U)
    return np.clip(U, lo, hi)


def run(
    ev: Evaluator,
    opts: dict,
    rng: np.random.Generator,
    lo_u: np.ndarray | None = None,
    hi_u: np.ndarray | None = None,
    initial: np.ndarray | None = None,
) -> OptimizeResult:
    """Run the GA on an :class:`Evaluator` (scaled coordinates).

    Parameters
    ----------
    lo_u, hi_u : ndarray, optional
        Working box in scaled coordinates (default the unit box); ``hom`` narrows it.
    initial : ndarray, shape (k, n_par), optional
        Individuals (scaled coordinates, inside the working box) placed first in the
        initial population; the rest is uniform random.
    """
    n = ev.n
    P, E = opts["pop_size"], opts["elites"]
    lo = np.zeros(n) if lo_u is None else np.asarray(lo_u, dtype=float)
    hi = np.ones(n) if hi_u is None else np.asarray(hi_u, dtype=float)
    width = hi - lo
    seeds = [] if initial is None else [np.atleast_2d(np.asarray(initial, dtype=float))]
    if opts["include_x0"]:
        seeds.insert(0, np.clip(ev.scaler.to_u(ev.x0), lo, hi)[None, :])
    seeded = np.vstack(seeds)[:P] if seeds else np.empty((0, n))
    pop = np.vstack([seeded, lo + rng.random((P - seeded.shape[0], n)) * width])
    f = ev.f_u(pop)
    best_i = int(np.argmin(f))
    best_u, best_f = pop[best_i].copy(), float(f[best_i])
    trace = [best_f]
    sigma = opts["mutation_scale"]
    n_child = P - E
    n_x = int(round(opts["crossover_prob"] * n_child))
    n_m = n_child - n_x
    S, ftol = opts["stall_generations"], opts["ftol"]
    message = f"reached generations={opts['generations']}"
    gen = 0
    for gen in range(1, opts["generations"] + 1):
        order = np.argsort(f, kind="stable")
        ranks = np.empty(P)
        ranks[order] = np.arange(1, P + 1)
        fitness = np.where(np.isfinite(f), 1.0 / np.sqrt(ranks), 0.0)
        parents = _sus(fitness, 2 * n_x + n_m, rng)
        p1, p2, pm = pop[parents[:n_x]], pop[parents[n_x : 2 * n_x]], pop[parents[2 * n_x :]]
        mask = rng.random((n_x, n)) < 0.5
        xo = np.where(mask, p1, p2)
        mut = _reflect(pm + rng.standard_normal((n_m, n)) * (sigma * width), lo, hi)
        children = np.vstack([xo, mut])
        fc = ev.f_u(children) if children.shape[0] else np.empty(0)
        pop = np.vstack([pop[order[:E]], children])
        f = np.concatenate([f[order[:E]], fc])
        i = int(np.argmin(f))
        improved = float(f[i]) < best_f
        if improved:
            best_u, best_f = pop[i].copy(), float(f[i])
        sigma = min(SIGMA_MAX, sigma * SIGMA_UP) if improved else max(SIGMA_MIN, sigma * SIGMA_DOWN)
        trace.append(best_f)
        if gen >= S and (trace[-1 - S] - trace[-1]) / S <= ftol * max(1.0, abs(trace[-1])):
            message = f"stalled: mean improvement over {S} generations below ftol={ftol:g}"
            break
    x = ev.clip(ev.scaler.to_x(best_u))
    return OptimizeResult(
        x=x, fun=best_f, nfev=ev.nfev, nit=gen, trace=trace, message=message,
        success=bool(np.isfinite(best_f)), extra={"sigma_final": sigma},
    )

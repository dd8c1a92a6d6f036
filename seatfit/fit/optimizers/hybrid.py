"""Hybrid optimisation method, HOM (7-DOF study §4.4 and Fig. 6).

How we read §4.4 (the flowchart, Fig. 6, is an image lost in extraction):

1. **GA** from a random initial population (no start needed), with the study's HOM
   settings: population 180, 18 elites, crossover fraction 0.85, 100 generations
   (:mod:`.genetic`).
2. **GBA** (:mod:`.gradient`) from the GA's best: at most 50 iterations and 2700
   evaluations, as in the study.
3. **mGA**, a modified GA whose initial population is built around the GBA result:
   one individual is the GBA result itself, the others are Gaussian perturbations of
   it with standard deviation ``mga_spread`` × the working box width (reflected into
   the box); its initial mutation step is also ``mga_spread``. The text says the GBA
   parameters are "the elements of the population matrix"; identical rows would give
   a GA with no diversity, hence the perturbation. Elites, crossover fraction and
   population are the GA's; ``mga_generations`` per round.
4. "If FVAL by mGA is less than that by GBA in the previous step, a parameter
   sensitivity score is applied to update the bounds, and the mGA process is
   reinitiated": while an mGA round lowers the best objective (by more than
   ``improve_rtol`` relative), compute sensitivity scores at the new best, narrow
   the bounds, and run mGA again around the new best; stop at the first round that
   does not improve, or after ``max_rounds``. The best point over all stages is
   returned (so HOM is never worse than its own GA stage).

Sensitivity scores. The study's matrix P (eq. 27) is
``P_ij = (ΔR_i / R_i) / (Δψ_j / ψ_j)`` with ``Δψ_j = α ψ_j``, α = 30 %,
``ΔR_i = |R_i(ψ_j ± Δψ_j) − R_i|``, each row normalised by its maximum, R_i being the
first and second resonance frequencies and the peak magnitude: that needs the model,
so a problem may supply ``problem.sensitivity(x) -> (n_par,)`` (e.g. the column-wise
maximum of the row-normalised P). Otherwise we apply eq. (27) with R = the objective:
``s_j = max_± |F(ψ ± αψ_j e_j) − F(ψ)| / (α F(ψ))`` (perturbed values clipped to the
bounds; 2·n_par sets in one batched call). Scores are normalised to max 1.

Bound update. The text does not say how the score updates the bounds. We narrow each
parameter's window (centred on the current best, in scaled coordinates, shifted to
stay within the original bounds) by the factor ``shrink + (1 − shrink) · s_j``: the
most sensitive parameters keep their search width, the insensitive ones - those the
data barely determine, whose GA values wander ("high instability") - are pinned ever
closer to the best value. This is what the study credits the update with: numerically
stable estimates, mostly unchanged across body segments.
"""

from __future__ import annotations

import numpy as np

from seatfit.fit.optimizers import genetic, gradient, polish
from seatfit.fit.optimizers.base import (
    Evaluator,
    OptimizeResult,
    Option,
    check_options,
    check_rng,
    nonneg_float,
    positive_float,
    positive_int,
    probability,
)

NAME = "hom"

OPTIONS = {
    **{k: v for k, v in genetic.OPTIONS.items() if k != "include_x0"},
    "gradient_maxiter": Option(50, positive_int, "GBA iterations (the study: 50)"),
    "gradient_max_nfev": Option(2700, positive_int, "GBA evaluations (the study: 2700)"),
    "mga_generations": Option(50, positive_int, "generations of each mGA round"),
    "mga_spread": Option(0.05, positive_float, "std of the mGA initial population around the best, fraction of box width"),
    "alpha": Option(0.3, positive_float, "sensitivity perturbation factor (the study: 30 %)"),
    "shrink": Option(0.5, probability, "bound-window factor for the least sensitive parameter"),
    "max_rounds": Option(5, positive_int, "maximum mGA rounds"),
    "improve_rtol": Option(1e-9, nonneg_float, "relative improvement that counts as 'less than'"),
}


def minimize(problem, rng, **options) -> OptimizeResult:
    """Minimise ``problem`` with GA → gradient → mGA rounds (see module docstring)."""
    rng = check_rng(rng)
    opts = check_options(NAME, options, OPTIONS)
    ga_opts = genetic.check_ga_options({k: opts[k] for k in genetic.OPTIONS if k in opts}
                                       | {"include_x0": False, "polish": "none"})
    ev = Evaluator(problem, NAME, need_finite=True)
    return polish.apply(ev, run(ev, opts, ga_opts, rng), opts["polish"])


def sensitivity_scores(ev: Evaluator, x: np.ndarray, alpha: float) -> np.ndarray:
    """Scores in [0, 1] per parameter: ``problem.sensitivity`` or eq. (27) on the objective."""
    fn = getattr(ev.problem, "sensitivity", None)
    if callable(fn):
        s = np.abs(np.asarray(fn(np.asarray(x, dtype=float)), dtype=float))
        if s.shape != (ev.n,):
            s = np.full(ev.n, np.nan)
    else:
        n = ev.n
        eye = np.eye(n)
        X = np.clip(np.vstack([x * (1 + alpha * eye), x * (1 - alpha * eye)]), ev.lower, ev.upper)
        F = ev.f(np.vstack([x, X]))
        f0, Fp = F[0], F[1:]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            rel = np.abs(Fp - f0) / (alpha * max(abs(f0), np.finfo(float).tiny))
        s = np.fmax(rel[:n], rel[n:])
    bad = ~np.isfinite(s)  # a perturbation the model cannot evaluate counts as most sensitive
    if bad.all():
        return np.ones(ev.n)
    s = np.where(bad, 0.0, s)
    top = s.max()
    s = s / top if top > 0 else np.zeros(ev.n)
    s[bad] = 1.0
    return s


def _window(centre: np.ndarray, width: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lo = centre - width / 2
    lo = np.clip(lo, 0.0, 1.0 - width)
    return lo, lo + width


def run(ev: Evaluator, opts: dict, ga_opts: dict, rng: np.random.Generator) -> OptimizeResult:
    """Run HOM on an :class:`Evaluator` with checked options."""
    stages = []
    trace: list[float] = []
    nit = 0

    ga = genetic.run(ev, ga_opts, rng)
    stages.append({"stage": "ga", "fun": ga.fun, "nfev": ev.nfev, "nit": ga.nit})
    trace += ga.trace
    nit += ga.nit
    best_x, best_f = ga.x, ga.fun

    g_opts = check_options(gradient.NAME, {"maxiter": opts["gradient_maxiter"], "max_nfev": opts["gradient_max_nfev"]},
                           gradient.OPTIONS)
    gr = gradient.run(ev, g_opts, x_start=best_x)
    stages.append({"stage": "gradient", "fun": gr.fun, "nfev": ev.nfev, "nit": gr.nit})
    trace += gr.trace
    nit += gr.nit
    if gr.fun <= best_f:
        best_x, best_f = gr.x, gr.fun

    n = ev.n
    sc = ev.scaler
    width = np.ones(n)
    lo_u, hi_u = np.zeros(n), np.ones(n)
    mga_opts = dict(ga_opts, generations=opts["mga_generations"], mutation_scale=opts["mga_spread"], include_x0=False)
    rounds = []
    message = "mGA did not improve on the gradient result"
    for rnd in range(1, opts["max_rounds"] + 1):
        centre = np.clip(sc.to_u(best_x), lo_u, hi_u)
        P = opts["pop_size"]
        cloud = centre + rng.standard_normal((P - 1, n)) * (opts["mga_spread"] * width)
        initial = np.vstack([centre, genetic._reflect(cloud, lo_u, hi_u)])
        m = genetic.run(ev, mga_opts, rng, lo_u, hi_u, initial)
        trace += m.trace
        nit += m.nit
        improved = m.fun < best_f - opts["improve_rtol"] * abs(best_f)
        rounds.append({
            "round": rnd, "fun": m.fun, "improved": bool(improved),
            "lower": sc.to_x(lo_u).tolist(), "upper": sc.to_x(hi_u).tolist(),
        })
        stages.append({"stage": f"mga{rnd}", "fun": m.fun, "nfev": ev.nfev, "nit": m.nit})
        if not improved:
            message = f"mGA round {rnd} did not improve; stopped"
            break
        best_x, best_f = m.x, m.fun
        rounds[-1]["best"] = best_x.tolist()
        s = sensitivity_scores(ev, best_x, opts["alpha"])
        rounds[-1]["sensitivity"] = s.tolist()
        width = width * (opts["shrink"] + (1 - opts["shrink"]) * s)
        lo_u, hi_u = _window(sc.to_u(best_x), width)
        message = f"reached max_rounds={opts['max_rounds']}"
    return OptimizeResult(
        x=best_x, fun=float(best_f), nfev=ev.nfev, nit=nit, trace=trace, message=message,
        success=bool(np.isfinite(best_f)), extra={"stages": stages, "rounds": rounds},
    )

"""Recovery study of the fit optimisers: success rate and expected run time to success.

For each model, N random problems (recovery_problems.py): a random truth (every varying
parameter log-uniform in the inner half of its catalog bounds, a [0, hi] bound taken as
the two decades below hi; draws whose FRF is not finite or whose lowest mode is not
damped are drawn again, and counted), a random band 0.25 Hz .. 10-30 Hz, a random noise level 0.5-2 %. The fit
starts from the catalog start, not the truth. A fit succeeds when its objective is at
most SUCCESS_RATIO x the objective at the truth.

Optimisers, on the same problem objects, one after the other, in this process:

* ``multistart`` (seatfit's default), ``hom`` and any other name registered in
  seatfit.fit.optimizers: ``optimizers.minimize(name, problem, rng)``;
* ``de``: scipy's differential_evolution (defaults, polish=True, vectorized over the
  batched objective);
* ``plain``: a hand-written multistart: least_squares (trf, bounds, 2-point Jacobian)
  from the catalog start, then uniform random starts in the linear box, one at a time,
  stopping at multistart's rule (MIN_HITS starts within HIT_RTOL of the best value and
  the unexplored share, multistart.unexplored, at most UNEXPLORED) or when MAX_STARTS
  have run.

For the two scipy baselines a parameter set the model cannot evaluate (a singular
dynamic stiffness, e.g. a mass and its springs at 0: NaN residuals from FitProblem, or
a ModelError) counts as an infinite objective, as seatfit's own optimisers count it; an
exception from a seatfit optimiser is reported as a crash.

Every optimiser gets a generator from the problem's own stream (a child of
SeedSequence(--seed) per model and problem; the same for each optimiser). Printed per
model and optimiser: successes, median wall time per problem, the expected run time to
success ERT = total wall time / successes (COCO's convention) and its ratio to
multistart's; for multistart how often its hit rule was met (extra['hits'] >= 3) and
the best point is first-order optimal (extra['converged'], or, from a multistart that
leaves that test to the fit verdict, seatfit.fit.verdict.optimality, outside the timing);
every failure as f_fit / f_truth and every exception. Times are wall seconds of a
shared machine: compare the ratios.

Data: the model FRF at the truth plus complex Gaussian noise, not simulated time
histories. `seatfit simulate` + estimate costs about 1 s a problem (0.1 s of simulation,
the rest writing and reading the CSV logs), but the random error it gives is not the
drawn noise level: at fixed instrument noise the median random error of lateral-3dof-B's
estimated apparent mass ranged 0.7-8.5 % over six random truths, and vertical-7dof's IMU
transmissibilities have a floor (leakage at the resonances) that does not scale with the
instrument noise. So the noise level is imposed directly (recovery_problems.py). The
models are linear: a second or third magnitude would be another session of the same FRF
with its own noise, and only one session is fitted, so one is made.

Run:
  python benchmarks/bench_recovery.py --quick     # 10 problems a model, multistart and plain (~20 min)
  python benchmarks/bench_recovery.py             # 7 models x 100 problems, 4 optimisers (hours)
  python benchmarks/bench_recovery.py --models lateral-3dof-B --problems 20 \
      --optimizers multistart,plain,hom
  python benchmarks/bench_recovery.py --models vertical-7dof,vertical-8dof-localised   # 30 each
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from itertools import chain, repeat
from pathlib import Path

import numpy as np
from scipy import optimize

sys.path.insert(0, str(Path(__file__).resolve().parent))

from recovery_problems import RecoveryProblem, draw                   # noqa: E402
from seatfit.errors import ModelError                                # noqa: E402
from seatfit.fit import optimizers, verdict                          # noqa: E402
from seatfit.fit.optimizers import multistart                        # noqa: E402

MODELS = ("lateral-3dof-A", "lateral-3dof-B", "lateral-3dof-C", "lateral-3dof-D",
          "foreaft-A", "foreaft-B", "foreaft-C")
HEAVY = ("vertical-7dof", "vertical-8dof-localised")
PROBLEMS = {"light": 100, "heavy": 30}
QUICK_PROBLEMS = {"light": 10, "heavy": 3}
OPTIMIZERS = ("multistart", "hom", "de", "plain")
QUICK_OPTIMIZERS = ("multistart", "plain")
REFERENCE = "multistart"
SUCCESS_RATIO = 1.02
# plain multistart: multistart's stopping rule with its default options
MIN_HITS = multistart.OPTIONS["min_hits"].default
HIT_RTOL = multistart.OPTIONS["hit_rtol"].default
DISTINCT_RTOL = multistart.OPTIONS["distinct_rtol"].default
UNEXPLORED = multistart.OPTIONS["unexplored"].default
MAX_STARTS = 1 + multistart.OPTIONS["max_starts"].default     # the catalog start + 64


# -- the optimisers: (problem, rng) -> (x, extra) -----------------------------------------
def registered(name):
    def minimize(rp: RecoveryProblem, rng):
        result = optimizers.minimize(name, rp.problem, rng)
        return result.x, {**result.extra, "rule_met": result.success}
    return minimize


def objective_or_inf(p, X: np.ndarray) -> np.ndarray:
    """``p.objective(X)``, inf for a set the model cannot evaluate (one such set makes
    the batched call raise a ModelError: the sets are then evaluated one by one)."""
    try:
        return p.objective(X)
    except ModelError:
        if len(X) == 1:
            return np.array([np.inf])
        return np.concatenate([objective_or_inf(p, x[None, :]) for x in X])


def residuals_or_inf(p, x: np.ndarray, size: int) -> np.ndarray:
    """``p.residuals`` of one set, inf where the model cannot evaluate it (least_squares
    then shortens its step, or, at the start, raises a ValueError)."""
    try:
        return p.residuals(x[None, :])[0]
    except ModelError:
        return np.full(size, np.inf)


def de(rp: RecoveryProblem, rng):
    p = rp.problem
    result = optimize.differential_evolution(
        lambda X: objective_or_inf(p, X.T), list(zip(p.lower, p.upper)), rng=rng,
        polish=True, vectorized=True, updating="deferred")
    return result.x, {"nfev": result.nfev}


def hits(values: list[float]) -> int:
    """Values within HIT_RTOL (relative) of the lowest."""
    best = min(values)
    return sum(v <= best * (1 + HIT_RTOL) for v in values) if np.isfinite(best) else 0


def least_squares(p, x0, size: int) -> tuple[float, np.ndarray, bool]:
    """(sum of squares, x, converged) of one trf run from x0; (inf, x0, False) if the
    start cannot be evaluated."""
    try:
        res = optimize.least_squares(lambda x: residuals_or_inf(p, x, size), x0,
                                     bounds=(p.lower, p.upper), method="trf")
    except ValueError:                     # residuals not finite at the start
        return np.inf, x0, False
    return 2 * float(res.cost), res.x, res.status > 0


def rule_met(ends) -> bool:
    """multistart's stopping rule on the ends (ssr, x, converged) so far."""
    ssr = [e[0] for e in ends]
    left = multistart.unexplored([e[0] for e in ends if e[2]], sum(not e[2] for e in ends),
                                 DISTINCT_RTOL)
    return hits(ssr) >= MIN_HITS and left <= UNEXPLORED


def plain(rp: RecoveryProblem, rng):
    p = rp.problem
    starts = chain([p.x0], (rng.uniform(p.lower, p.upper) for _ in repeat(None)))
    size = p.residuals(p.x0[None, :]).shape[1]
    ends = []
    for x0 in starts:
        ends.append(least_squares(p, x0, size))
        if rule_met(ends) or len(ends) >= MAX_STARTS:
            break
    return (min(ends, key=lambda e: e[0])[1],
            {"starts": len(ends), "hits": hits([e[0] for e in ends])})


def optimizer(name: str):
    return {"de": de, "plain": plain}.get(name) or registered(name)


# -- runs and their statistics ------------------------------------------------------------
@dataclass
class Outcome:
    index: int
    ratio: float                # f_fit / f_truth; nan when the optimiser raised
    wall: float
    extra: dict = field(default_factory=dict)
    error: str = ""

    @property
    def success(self) -> bool:
        return self.ratio <= SUCCESS_RATIO


def run(rp: RecoveryProblem, name: str) -> Outcome:
    t0 = time.perf_counter()
    try:
        x, extra = optimizer(name)(rp, rp.rng())
    except Exception as e:                 # noqa: BLE001 - a crash is a result here
        return Outcome(rp.index, np.nan, time.perf_counter() - t0,
                       error=f"{type(e).__name__}: {e}")
    wall = time.perf_counter() - t0
    x = np.asarray(x, float)
    if name == REFERENCE and "converged" not in extra:     # moved to the fit verdict
        extra = {**extra, "converged": first_order(rp, x), "converged_by": "verdict"}
    f_fit = float(rp.problem.objective(x[None, :])[0])
    return Outcome(rp.index, f_fit / rp.f_truth, wall, extra)


def first_order(rp: RecoveryProblem, x: np.ndarray) -> bool:
    """seatfit's verdict: a Gauss-Newton step would gain less than OPTIMALITY_RTOL."""
    return verdict.optimality(rp.problem, x) <= verdict.OPTIMALITY_RTOL


def ert(outcomes: list[Outcome]) -> float:
    """Expected run time to a success: total wall time over the successes."""
    k = sum(o.success for o in outcomes)
    return sum(o.wall for o in outcomes) / k if k else np.inf


def ratio_to_reference(by_opt: dict[str, list[Outcome]], name: str) -> str:
    if REFERENCE not in by_opt:
        return "-"
    with np.errstate(invalid="ignore"):
        value = ert(by_opt[name]) / ert(by_opt[REFERENCE])
    return "n/a" if np.isnan(value) else f"{value:.2f}"


# -- printing -----------------------------------------------------------------------------
def count(n: int, of: int) -> str:
    return f"{n}/{of} ({100 * n / of:.0f} %)"


def reference_evidence(outs: list[Outcome]) -> str:
    """How often multistart's hit rule and its whole stopping rule were met, and its
    best point passed the optimality test."""
    n = len(outs)
    met = sum(o.extra.get("hits", 0) >= MIN_HITS for o in outs)
    rule = sum(bool(o.extra.get("rule_met")) for o in outs)
    converged = count(sum(bool(o.extra.get("converged")) for o in outs), n)
    source = ("seatfit.fit.verdict.optimality" if any("converged_by" in o.extra for o in outs)
              else "extra['converged']")
    return (f"hits >= {MIN_HITS} (extra['hits']) in {count(met, n)}, stopping rule met "
            f"(result.success) in {count(rule, n)}, converged ({source}) in {converged}")


def print_model(model: str, problems: list[RecoveryProblem], by_opt: dict[str, list[Outcome]]):
    n = len(problems)
    f_hi = [rp.f_hi for rp in problems]
    noise = [100 * rp.noise for rp in problems]
    print(f"\n{model}: {n} problems, {len(problems[0].truth)} free parameters, band 0.25 Hz to "
          f"{min(f_hi):.1f}-{max(f_hi):.1f} Hz, noise {min(noise):.2f}-{max(noise):.2f} %, "
          f"{sum(rp.rejected for rp in problems)} truths drawn again (not finite / undamped)")
    print(f"  {'optimizer':<12}{'success':>16}{'median s':>11}{'ERT s':>10}"
          f"{'ERT / ' + REFERENCE:>20}")
    for name, outs in by_opt.items():
        print(f"  {name:<12}{count(sum(o.success for o in outs), n):>16}"
              f"{np.median([o.wall for o in outs]):>11.3f}{ert(outs):>10.3f}"
              f"{ratio_to_reference(by_opt, name):>20}")
    if REFERENCE in by_opt:
        print(f"  {REFERENCE}: {reference_evidence(by_opt[REFERENCE])}")
    for name, outs in by_opt.items():
        failed = [f"#{o.index} {o.ratio:.4g}" for o in outs if not o.success and not o.error]
        if failed:
            print(f"  failures {name} (f_fit/f_truth): {', '.join(failed)}")
        for o in outs:
            if o.error:
                print(f"  crash {name} #{o.index}: {o.error}")


def print_summary(results: dict[str, dict[str, list[Outcome]]], names: list[str]):
    print(f"\nsummary: successes, ERT s (ERT / {REFERENCE}'s); success = f_fit <= "
          f"{SUCCESS_RATIO} f_truth")
    width = 30
    print(f"  {'model':<26}" + "".join(f"{n:>{width}}" for n in names))
    rows = dict(results)
    rows["all"] = {n: [o for by_opt in results.values() for o in by_opt[n]] for n in names}
    for model, by_opt in rows.items():
        cells = [f"{count(sum(o.success for o in by_opt[n]), len(by_opt[n]))} "
                 f"{ert(by_opt[n]):.3g} ({ratio_to_reference(by_opt, n)})" for n in names]
        print(f"  {model:<26}" + "".join(f"{c:>{width}}" for c in cells))


# -- the command line ---------------------------------------------------------------------
def arguments(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--models", default=",".join(MODELS),
                    help=f"comma-separated catalog names (heavier: {', '.join(HEAVY)})")
    ap.add_argument("--problems", type=int, help="problems per model (default 100; 30 for "
                    "the heavy models)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--optimizers", default=",".join(OPTIMIZERS),
                    help="multistart, hom, de, plain or any registered optimizer")
    ap.add_argument("--out", help="also write every outcome (model, optimizer, problem, "
                    "f_fit/f_truth, wall s, starts, hits, rule met) to this JSON file")
    ap.add_argument("--quick", action="store_true", help="smoke run: 10 problems a model "
                    "(3 heavy), multistart and plain (unless --problems / --optimizers)")
    args = ap.parse_args(argv)
    if args.quick and args.optimizers == ",".join(OPTIMIZERS):
        args.optimizers = ",".join(QUICK_OPTIMIZERS)
    args.models = [m.strip() for m in args.models.split(",") if m.strip()]
    args.optimizers = [o.strip() for o in args.optimizers.split(",") if o.strip()]
    unknown = [o for o in args.optimizers if o not in ("de", "plain", *optimizers.names())]
    if unknown:
        ap.error(f"unknown optimizers {unknown}; known: de, plain, {', '.join(optimizers.names())}")
    return args


def n_problems(model: str, args) -> int:
    if args.problems is not None:
        return args.problems
    counts = QUICK_PROBLEMS if args.quick else PROBLEMS
    return counts["heavy" if model in HEAVY else "light"]


def main(argv=None):
    args = arguments(argv)
    print(f"seed {args.seed}; optimizers {', '.join(args.optimizers)}; success: f_fit <= "
          f"{SUCCESS_RATIO} x f_truth; fits start from the catalog start")
    results = {}
    for model in args.models:
        problems = [draw(model, args.seed, i) for i in range(n_problems(model, args))]
        by_opt = {name: [] for name in args.optimizers}
        for rp in problems:
            for name in args.optimizers:
                by_opt[name].append(run(rp, name))
            print(f"  {model} {rp.index + 1}/{len(problems)}", end="\r", file=sys.stderr,
                  flush=True)
        print(file=sys.stderr)
        print_model(model, problems, by_opt)
        results[model] = by_opt
        if args.out:
            write_outcomes(args.out, results)
    print_summary(results, args.optimizers)


def write_outcomes(path: str, results: dict[str, dict[str, list[Outcome]]]):
    """Every outcome as JSON (rewritten after each model, so a long run leaves a record)."""
    import json
    keep = ("starts", "hits", "rule_met", "converged", "unexplored", "nfev")
    rows = [{"model": model, "optimizer": name, "problem": o.index,
             "ratio": None if np.isnan(o.ratio) else o.ratio, "wall_s": o.wall,
             "success": o.success, "error": o.error,
             **{k: (v.item() if hasattr(v, "item") else v)
                for k, v in o.extra.items() if k in keep}}
            for model, by_opt in results.items() for name, outs in by_opt.items() for o in outs]
    Path(path).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()

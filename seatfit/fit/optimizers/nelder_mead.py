"""Bounded Nelder–Mead simplex (the y and x studies' constrained ``fminsearch``).

scipy's Nelder–Mead with bounds, run in scaled coordinates (unit box for finite
bounds): trial points outside the box are clipped onto it, so every evaluated point is
feasible. The initial simplex is the start plus ``initial_step`` along each scaled axis
(stepping inwards when that would leave the box), as ``fminsearch`` does with 5 % of
the start. Deterministic: ``rng`` is accepted for the common interface and unused.
"""

from __future__ import annotations

import numpy as np
from scipy import optimize

from seatfit.fit.optimizers import polish
from seatfit.fit.optimizers.base import (
    Evaluator,
    OptimizeResult,
    Option,
    boolean,
    check_options,
    check_rng,
    optional,
    positive_float,
    positive_int,
)

NAME = "nelder-mead"

OPTIONS = {
    "maxiter": Option(None, optional(positive_int), "iterations (default 200 × n_par)"),
    "maxfev": Option(None, optional(positive_int), "objective evaluations (default 200 × n_par)"),
    "xatol": Option(1e-8, positive_float, "simplex size tolerance, scaled coordinates"),
    "fatol": Option(1e-12, positive_float, "objective spread tolerance"),
    "initial_step": Option(0.05, positive_float, "initial simplex edge, scaled coordinates"),
    "adaptive": Option(False, boolean, "dimension-adaptive coefficients (Gao & Han)"),
    "polish": polish.OPTION,
}


def minimize(problem, rng, **options) -> OptimizeResult:
    """Minimise ``problem`` with bounded Nelder–Mead.

    Parameters
    ----------
    problem : Problem
    rng : numpy.random.Generator
        Unused (the method is deterministic); required for the common interface.
    **options
        See ``OPTIONS``.
    """
    check_rng(rng)
    opts = check_options(NAME, options, OPTIONS)
    ev = Evaluator(problem, NAME)
    return polish.apply(ev, run(ev, opts), opts["polish"])


def run(ev: Evaluator, opts: dict) -> OptimizeResult:
    """Run on an :class:`Evaluator` with checked options."""
    n = ev.n
    sc = ev.scaler
    lo_u, hi_u = sc.to_u(ev.lower), sc.to_u(ev.upper)
    u0 = sc.to_u(ev.x0)
    step = opts["initial_step"]
    simplex = [u0]
    for j in range(n):
        v = u0.copy()
        s = step if u0[j] + step <= hi_u[j] else -step
        v[j] = np.clip(u0[j] + s, lo_u[j], hi_u[j])
        simplex.append(v)
    trace = [ev.f1(ev.x0)]

    def fun(u):
        return float(ev.f_u(u[None, :])[0])

    def callback(intermediate_result):
        trace.append(float(intermediate_result.fun))

    res = optimize.minimize(
        fun,
        u0,
        method="Nelder-Mead",
        bounds=optimize.Bounds(lo_u, hi_u),
        callback=callback,
        options={
            "maxiter": opts["maxiter"] or 200 * n,
            "maxfev": opts["maxfev"] or 200 * n,
            "xatol": opts["xatol"],
            "fatol": opts["fatol"],
            "initial_simplex": np.array(simplex),
            "adaptive": opts["adaptive"],
        },
    )
    x = ev.clip(sc.to_x(res.x))
    fun_x = float(res.fun)
    if fun_x > trace[0]:  # cannot happen for Nelder–Mead, kept for safety of the contract
        x, fun_x = ev.x0.copy(), trace[0]
    return OptimizeResult(
        x=x, fun=fun_x, nfev=ev.nfev, nit=int(res.nit), trace=trace,
        message=str(res.message), success=bool(res.success), extra={},
    )

"""Bounded gradient-based minimisation (the 7-DOF study's ``fmincon`` step, "GBA").

With residuals (``problem.residuals`` not None): :func:`scipy.optimize.least_squares`,
method ``'trf'`` with bounds. Otherwise :func:`scipy.optimize.minimize` with
L-BFGS-B. Both run in scaled coordinates (unit box for finite bounds). The residual
Jacobian is a forward difference from ONE batched call of ``n_par`` parameter sets
(the base point is reused); the L-BFGS-B gradient a central difference (one-sided at a
bound) from ONE call of ``2·n_par + 1`` sets. A batched FRF gives both cheaply.
Deterministic: ``rng`` is accepted for the common interface and unused.

``trace`` holds the objective at the start and at each point where a Jacobian was
taken (one per iteration).
"""

from __future__ import annotations

import numpy as np
from scipy import optimize, sparse

from seatfit.errors import FitError
from seatfit.fit.optimizers.base import (
    Evaluator,
    OptimizeResult,
    Option,
    check_options,
    check_rng,
    fd_jacobian,
    optional,
    positive_float,
    positive_int,
)
from seatfit.fit.parameters import choice_error

NAME = "gradient"


def _method(key, v):
    if v not in ("auto", "least_squares", "lbfgsb"):
        raise choice_error(key, v, ("auto", "least_squares", "lbfgsb"), "method")
    return v


OPTIONS = {
    "method": Option("auto", _method, "auto (least_squares if residuals exist) | least_squares | lbfgsb"),
    "maxiter": Option(100, positive_int, "iterations (L-BFGS-B) / Jacobian evaluations (least squares)"),
    "max_nfev": Option(2700, positive_int, "objective/residual calls at trial points (the study: 2700)"),
    "ftol": Option(1e-12, positive_float, "relative objective change tolerance (the study: 1e-12)"),
    "xtol": Option(1e-12, positive_float, "relative step tolerance, scaled coordinates"),
    "gtol": Option(1e-10, positive_float, "gradient tolerance"),
    "diff_step": Option(1e-7, positive_float, "finite-difference step, scaled coordinates"),
    "tr_solver": Option("exact", lambda k, v: _tr_solver(k, v),
                        "exact (an SVD per step) | lsmr (a sparse Jacobian, iterative: for "
                        "many parameters that each touch few residuals)"),
    "x_start": Option(None, optional(lambda k, v: np.asarray(v, dtype=float)), "start instead of problem.x0"),
}


def _tr_solver(key, v):
    if v not in ("exact", "lsmr"):
        raise choice_error(key, v, ("exact", "lsmr"), "trust-region solver")
    return v


class _StopAtMaxIter(Exception):
    """Raised from inside least_squares' Jacobian to stop at ``maxiter``."""


def minimize(problem, rng, **options) -> OptimizeResult:
    """Minimise ``problem`` from ``problem.x0`` (or ``x_start``) with a bounded gradient method."""
    check_rng(rng)
    opts = check_options(NAME, options, OPTIONS)
    ev = Evaluator(problem, NAME)
    return run(ev, opts)


def run(ev: Evaluator, opts: dict, x_start: np.ndarray | None = None) -> OptimizeResult:
    """Run on an :class:`Evaluator` with checked options."""
    x_start = opts.get("x_start") if x_start is None else x_start
    x_start = ev.x0 if x_start is None else np.asarray(x_start, dtype=float)
    if x_start.shape != (ev.n,) or np.any(x_start < ev.lower) or np.any(x_start > ev.upper):
        raise FitError(f"{NAME}: x_start must have shape ({ev.n},) and lie within the bounds")
    method = opts["method"]
    if method == "auto":
        method = "least_squares" if ev.has_residuals() else "lbfgsb"
    elif method == "least_squares" and not ev.has_residuals():
        raise FitError("fit.options.method=least_squares needs residuals; this objective has none (use lbfgsb)")
    if method == "least_squares":
        return _least_squares(ev, opts, x_start)
    return _lbfgsb(ev, opts, x_start)


def _least_squares(ev: Evaluator, opts: dict, x_start: np.ndarray) -> OptimizeResult:
    sc = ev.scaler
    lo_u, hi_u = sc.to_u(ev.lower), sc.to_u(ev.upper)
    u0 = np.clip(sc.to_u(x_start), lo_u, hi_u)
    h = opts["diff_step"]
    trace = [ev.f1(x_start)]
    cache: dict[str, np.ndarray] = {}
    best = {"u": u0.copy(), "ssr": np.inf}
    njev = [0]

    def res_u(U):
        return ev.r(sc.to_x(U))

    def fun(u):
        r = res_u(u[None, :])[0]
        cache["u"], cache["r"] = u.copy(), r
        return r

    def jac(u):
        f0 = cache["r"] if "u" in cache and np.array_equal(cache["u"], u) else None
        r0, J = fd_jacobian(res_u, u, lo_u, hi_u, abs_step=h, f0=f0)
        ssr = float(r0 @ r0)
        if ssr <= best["ssr"]:
            best["u"], best["ssr"] = u.copy(), ssr
        if njev[0] > 0:
            trace.append(ev.f1(sc.to_x(u)))
        njev[0] += 1
        if njev[0] > opts["maxiter"]:
            raise _StopAtMaxIter
        return sparse.csr_matrix(J) if opts["tr_solver"] == "lsmr" else J

    try:
        res = optimize.least_squares(
            fun, u0, jac=jac, bounds=(lo_u, hi_u), method="trf", tr_solver=opts["tr_solver"],
            ftol=opts["ftol"], xtol=opts["xtol"], gtol=opts["gtol"], max_nfev=opts["max_nfev"],
            x_scale=1.0,
        )
        u_best, message, success = res.x, str(res.message), bool(res.status > 0)
        r_best = fun(u_best)
        if float(r_best @ r_best) > best["ssr"]:
            u_best = best["u"]
    except _StopAtMaxIter:
        u_best, message, success = best["u"], f"stopped at maxiter={opts['maxiter']}", True
    x = ev.clip(sc.to_x(u_best))
    fx = ev.f1(x)
    if fx > trace[0]:
        x, fx = x_start.copy(), trace[0]
    trace.append(fx)
    return OptimizeResult(
        x=x, fun=fx, nfev=ev.nfev, nit=njev[0], trace=trace, message=message, success=success,
        extra={"method": "least_squares (trf)"},
    )


def _central_gradient(fun, u, lo, hi, h):
    """Central differences (one-sided next to a bound) from ONE batched call of 2n + 1 sets."""
    n = u.size
    up = np.minimum(u + h, hi) - u  # actual forward and backward steps (shortened at a bound)
    dn = u - np.maximum(u - h, lo)
    F = fun(np.vstack([u, u + np.diag(up), u - np.diag(dn)]))
    f0, fp, fm = float(F[0]), F[1 : n + 1], F[n + 1 :]
    with np.errstate(invalid="ignore"):
        g = (fp - fm) / (up + dn)
    return f0, g


def _lbfgsb(ev: Evaluator, opts: dict, x_start: np.ndarray) -> OptimizeResult:
    sc = ev.scaler
    lo_u, hi_u = sc.to_u(ev.lower), sc.to_u(ev.upper)
    u0 = np.clip(sc.to_u(x_start), lo_u, hi_u)
    h = opts["diff_step"]
    trace = [ev.f1(x_start)]

    def fun_grad(u):
        f0, g = _central_gradient(ev.f_u, u, lo_u, hi_u, h)
        if not np.isfinite(f0):
            return np.inf, np.zeros_like(u)
        return f0, np.where(np.isfinite(g), g, 0.0)

    def callback(intermediate_result):
        trace.append(float(intermediate_result.fun))

    res = optimize.minimize(
        fun_grad, u0, jac=True, method="L-BFGS-B", bounds=optimize.Bounds(lo_u, hi_u), callback=callback,
        options={"maxiter": opts["maxiter"], "maxfun": opts["max_nfev"], "ftol": opts["ftol"], "gtol": opts["gtol"]},
    )
    x = ev.clip(sc.to_x(res.x))
    fx = ev.f1(x)
    if fx > trace[0]:
        x, fx = x_start.copy(), trace[0]
    trace.append(fx)
    return OptimizeResult(
        x=x, fun=fx, nfev=ev.nfev, nit=int(res.nit), trace=trace, message=str(res.message),
        success=bool(res.success), extra={"method": "L-BFGS-B"},
    )

"""``polish``: finish a seed method's result with bounded least squares.

The seeds' optimisers (GA, HOM, Box's Complex, Nelder-Mead) close in on a minimum
slowly and may stop short of it; the option ``polish`` of each runs :mod:`.gradient`
(least squares 'trf' with bounds where the objective has residuals, else L-BFGS-B)
after it:

* ``none``: the seed method as published (the default);
* ``gradient``: from the method's own best (Box's Complex in the 8-DOF config);
* ``least_squares``: from the method's best and from the config start; the lowest of
  the three results is kept, so a method that wandered into a worse basin than the
  start's is caught.

Never worse than the seed method's result.
"""

from __future__ import annotations

import numpy as np

from seatfit.fit.optimizers.base import Evaluator, OptimizeResult, Option, check_options
from seatfit.fit.parameters import choice_error

MODES = ("none", "gradient", "least_squares")


def _mode(key, v):
    if v not in MODES:
        raise choice_error(key, v, MODES, "polish")
    return v


OPTION = Option("none", _mode, "none (as published) | gradient: least squares from the result | "
                               "least_squares: from the result and from the start, the lowest kept")


def apply(ev: Evaluator, result: OptimizeResult, mode: str) -> OptimizeResult:
    """``result`` finished as ``mode`` says (module docstring)."""
    if mode == "none":
        return result
    from seatfit.fit.optimizers import gradient

    opts = check_options(gradient.NAME, {}, gradient.OPTIONS)
    starts = [result.x] if mode == "gradient" else [result.x, ev.x0]
    runs = [gradient.run(ev, opts, x_start=np.asarray(x, dtype=float)) for x in starts]
    best = min(runs, key=lambda g: g.fun)
    if best.fun > result.fun:
        return result
    origin = "its result" if best is runs[0] else "the start"
    message = (f"{result.message}; polished by least squares from {origin}: "
               f"{result.fun:.6g} -> {best.fun:.6g}")
    return OptimizeResult(x=best.x, fun=best.fun, nfev=ev.nfev,
                          nit=result.nit + sum(g.nit for g in runs),
                          trace=list(result.trace) + list(best.trace[1:]), message=message,
                          success=result.success,
                          extra={**result.extra, "unpolished_fun": result.fun,
                                 "polish": {"mode": mode, "from": origin, **best.extra}})

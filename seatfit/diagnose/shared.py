"""One effect for every session: a candidate fitted with its parameters shared.

Per-session fits give every session its own copy of a candidate's parameters, and the
BIC charges each copy. A missing physical effect (a backrest, a channel skew, a mass in
the seat) is the same in every session of a subject, while the body's own parameters
change with magnitude. Shared, the effect costs its parameters once:

    BIC = N' ln(SSR / N) + (sum of the sessions' own parameters + shared) ln N'

so an effect that each session alone cannot pay for can still be found from all of them
(a search across sessions; issue #19's benchmark missed most hidden effects where every
session's baseline already reached its noise floor).

:class:`SharedProblem` stacks the units' problems over one vector
``[shared..., own of unit 1..., own of unit 2...]`` (the optimiser's Problem interface:
names, bounds, x0, batched residuals and objective). After it is solved each unit's
FitRecord is made with the shared values fixed (``fixed_cfg``), one optimiser step from
the stacked optimum.
The saving of parameters bounds what sharing can gain: :func:`worth_sharing`.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..fit.optimizers import gradient
from ..fit.runner import run_fit
from ..fit.plan import plan
from .judge import at_edge
from .search import SEARCH_OBJECTIVE, SEARCH_OPTIONS, clipped_start


class SharedProblem:
    """Units' problems with the parameters ``shared`` in common (module docstring).

    Rows of a batch that differ only in other units' parameters are evaluated once per
    unit, so a finite-difference Jacobian costs each unit its own columns only."""

    def __init__(self, problems, shared: list[str], x_units: list[np.ndarray]):
        self.problems = list(problems)
        self.shared = [n for n in shared if all(n in p.names for p in self.problems)]
        names, lower, upper, x0 = list(self.shared), [], [], []
        for n in self.shared:
            lower.append(max(p.lower[p.names.index(n)] for p in self.problems))
            upper.append(min(p.upper[p.names.index(n)] for p in self.problems))
            # the median over the units' own fits: a start no one session dominates
            x0.append(float(np.median([x[p.names.index(n)]
                                       for p, x in zip(self.problems, x_units)])))
        self.columns = []
        for u, (p, x) in enumerate(zip(self.problems, x_units)):
            cols = []
            for j, n in enumerate(p.names):
                if n in self.shared:
                    cols.append(self.shared.index(n))
                else:
                    cols.append(len(names))
                    names.append(f"{n}@{u}")
                    lower.append(p.lower[j])
                    upper.append(p.upper[j])
                    x0.append(float(x[j]))
            self.columns.append(np.array(cols))
        self.names = tuple(names)
        self.lower, self.upper = np.array(lower), np.array(upper)
        self.x0 = np.clip(np.array(x0), self.lower, self.upper)

    def _per_unit(self, X: np.ndarray, method: str) -> list[np.ndarray]:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        out = []
        for p, cols in zip(self.problems, self.columns):
            rows, back = np.unique(X[:, cols], axis=0, return_inverse=True)
            out.append(getattr(p, method)(rows)[np.ravel(back)])
        return out

    def residuals(self, X: np.ndarray) -> np.ndarray:
        return np.concatenate(self._per_unit(X, "residuals"), axis=1)

    def objective(self, X: np.ndarray) -> np.ndarray:
        return np.sum(self._per_unit(X, "objective"), axis=0)

    def values(self, x: np.ndarray) -> dict[str, float]:
        """The shared parameters' values at ``x``."""
        return {n: float(v) for n, v in zip(self.shared, x[:len(self.shared)])}

    def unit_x(self, x: np.ndarray, u: int) -> np.ndarray:
        return x[self.columns[u]]


def worth_sharing(delta_bic: float, n_units: int, n_shared: int, n_eff: float,
                  threshold: float) -> bool:
    """Whether a per-session candidate could become significant shared: at best sharing
    keeps its SSR and saves ``(n_units - 1) n_shared ln N'`` of penalty."""
    if n_units < 2 or n_shared == 0 or not math.isfinite(delta_bic):
        return False
    return delta_bic - (n_units - 1) * n_shared * math.log(max(n_eff, 2.0)) < threshold


def fixed_cfg(cfg, values: dict[str, float]):
    """``cfg`` with ``values`` added to model.fixed (the shared effect, held)."""
    model = dataclasses.replace(cfg.model, fixed={**cfg.model.fixed, **values})
    return dataclasses.replace(cfg, model=model)


def fit_shared(cfg, spectra, model, starts: dict[str, dict], shared: list[str], *,
               per: str, seed: int, objective: str, weights: str, options: dict | None = None,
               expected: bool = False) -> tuple[list[tuple], dict[str, float], float]:
    """Every unit of ``model`` fitted with the parameters ``shared`` in common, from
    ``starts`` ({unit: values}, each unit's own fit): ([(problem, FitRecord)] of each unit
    made with the shared values fixed, one step from the stacked optimum; those values;
    how many of them sit on a bound of their range other than a null 0
    (``judge.at_edge``)); ``options`` the stacked fit's (the gradient's); ``expected``:
    the model's expected Welch estimate fitted (``fit.plan.plan``)."""
    options = dict(options or {})
    # each unit's fit may come from a box of another guess (``run._transfer``): inside
    starts = {unit: clipped_start(model, values) for unit, values in starts.items()}
    free = plan(cfg, spectra, model, per=per, objective=objective, weights=weights,
                starts=starts, expected=expected)
    xs = [np.array([starts[unit].get(n, x) for n, x in zip(p.names, p.x0)])
          for unit, p in free]
    stacked = SharedProblem([p for _, p in free], shared, xs)
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(11,)))
    # the exact trust-region solver (an SVD per step): on the demo's 15 stacked fits
    # lsmr's inexact steps on this sparse Jacobian took the 100 iterations allowed in 13,
    # the exact ones converged in 14 (0.2-3.8 s a fit against 2.3-4.6 s, lower or equal
    # minima)
    result = gradient.minimize(stacked, rng, x_start=stacked.x0, **options)
    values = stacked.values(result.x)
    edges = sum(at_edge(result.x[i], stacked.lower[i], stacked.upper[i])
                for i in range(len(values)))
    out = []
    index = {unit: u for u, (unit, _) in enumerate(free)}
    for unit, problem in plan(fixed_cfg(cfg, values), spectra, model, per=per,
                              objective=objective, weights=weights, starts=starts,
                              expected=expected):
        u = index[unit]
        x, names = stacked.unit_x(result.x, u), stacked.problems[u].names
        start = np.clip(np.array([x[names.index(n)] for n in problem.names]),
                        problem.lower, problem.upper)
        # the stacked optimum is each unit's own optimum given the shared values: one
        # step makes its FitRecord (estimates, gof, verdict) without fitting it again
        out.append((problem, run_fit(problem, optimizer="gradient",
                                     options={"x_start": start, "maxiter": 1}, seed=seed,
                                     rng=rng, unit=unit)))
    return out, values, edges


def shared_by_chi2(cfg, spectra, model, starts: dict[str, dict], shared: list[str], *,
                   per: str, seed: int, expected: bool = False
                   ) -> tuple[list[tuple], dict[str, float], float]:
    """:func:`fit_shared` by the search's chi-square (SEARCH_OBJECTIVE, inverse-variance
    weights, SEARCH_OPTIONS): how every stage of a diagnosis shares a candidate."""
    return fit_shared(cfg, spectra, model, starts, shared, per=per, seed=seed,
                      objective=SEARCH_OBJECTIVE, weights="inverse_variance",
                      options=SEARCH_OPTIONS, expected=expected)

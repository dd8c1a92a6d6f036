"""Optimisers by name (``fit.optimizer``), each minimising a :class:`Problem`.

>>> from seatfit.fit import optimizers
>>> res = optimizers.minimize("ga", problem, np.random.default_rng(1), pop_size=50)  # doctest: +SKIP

=============  ==============================================================
name           method
=============  ==============================================================
multistart     least squares (trf) from the start + Sobol starts, hit rule (default)
nelder-mead    bounded Nelder–Mead (the y/x studies' constrained fminsearch)
gradient       least squares 'trf' with bounds, or L-BFGS-B (the 7-DOF GBA)
ga             real-coded genetic algorithm (180 / 18 / 0.85 / 100)
hom            GA → gradient → mGA rounds with sensitivity bound updates
complex        Box's Complex method with Liu & Qiu's bound re-centring
=============  ==============================================================

Every optimiser takes a seeded :class:`numpy.random.Generator`: same seed, same bits.
Options (``fit.options``) are checked: an unknown one is a FitError listing the valid
ones with the closest match.
"""

from __future__ import annotations

from collections.abc import Callable
from types import ModuleType

import numpy as np

from seatfit.fit.optimizers import complex_box, genetic, gradient, hybrid, multistart, nelder_mead
from seatfit.fit.optimizers.base import ArrayProblem, OptimizeResult, Option, Problem
from seatfit.fit.parameters import choice_error

__all__ = ["REGISTRY", "get", "minimize", "options", "names", "Problem", "ArrayProblem", "OptimizeResult", "Option"]

REGISTRY: dict[str, ModuleType] = {
    multistart.NAME: multistart,
    nelder_mead.NAME: nelder_mead,
    gradient.NAME: gradient,
    genetic.NAME: genetic,
    hybrid.NAME: hybrid,
    complex_box.NAME: complex_box,
}


def names() -> tuple[str, ...]:
    """Registered optimiser names."""
    return tuple(REGISTRY)


def get(name: str) -> Callable[..., OptimizeResult]:
    """The ``minimize(problem, rng, **options)`` function of optimiser ``name``."""
    try:
        return REGISTRY[name].minimize
    except (KeyError, TypeError):
        raise choice_error("fit.optimizer", name, REGISTRY, "optimizer") from None


def options(name: str) -> dict[str, Option]:
    """Declared options of optimiser ``name`` (name -> :class:`Option` with default and doc)."""
    get(name)
    return dict(REGISTRY[name].OPTIONS)


def minimize(name: str, problem: Problem, rng: np.random.Generator, **opts) -> OptimizeResult:
    """Minimise ``problem`` with optimiser ``name``.

    Parameters
    ----------
    name : str
        ``multistart``, ``nelder-mead``, ``gradient``, ``ga``, ``hom`` or ``complex``.
    problem : Problem
    rng : numpy.random.Generator
        Made from ``fit.seed``.
    **opts
        ``fit.options``; see :func:`options`.
    """
    return get(name)(problem, rng, **opts)

"""A contact law against a participant's mean impact curve: evaluated or fitted.

The simulated contact starts at the participant's impact start: the reference's sample 0
is the first sample above the threshold, on average half a sample after the true
contact, so the simulated curve is sampled at ``(i + 0.5)/fs`` after contact
(``simulate(t0_s=0.5/fs)``).

:func:`fit_law` fits the law's varying parameters (the effective mass and the drop
height stay fixed) by least squares on the reference window: residuals
``100 (sim − ref) / (mean(ref) sqrt(n))``, so the objective ``sqrt(Σ r²)`` is Err_RMSE.
It builds an :class:`~seatfit.fit.optimizers.ArrayProblem` whose objective and residuals
simulate all parameter sets of a call at once.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from seatfit.errors import FitError
from seatfit.fit import optimizers
from seatfit.fit.optimizers import ArrayProblem, OptimizeResult
from seatfit.impact.metrics import impact_errors
from seatfit.impact.segment import Corridor
from seatfit.models.impact import DROP_HEIGHT_M, G_STUDY, ContactLaw, simulate

__all__ = ["LawResult", "simulate_reference", "rmse_scale", "evaluate_law", "fit_law", "DEFAULT_OPTIONS"]

# Err_RMSE to 1e-6 relative is far below the noise of a mean of three trials.
DEFAULT_OPTIONS = {"gradient": {"ftol": 1e-6, "xtol": 1e-6, "gtol": 1e-8}}


@dataclass(frozen=True)
class LawResult:
    """A law's values, its simulated curve on the reference grid (N) and the five errors (%)."""

    law: ContactLaw
    values: dict[str, float]
    sim: np.ndarray
    errors: dict[str, float]
    result: OptimizeResult | None = None     # set by fit_law


def simulate_reference(law: ContactLaw, reference: Corridor, mass_kg, values: Mapping | None = None, *,
                       substeps: int = 4, drop_height_m: float = DROP_HEIGHT_M, g: float = G_STUDY,
                       n_samples: int | None = None, full: bool = False):
    """Simulated force (N), shape (n_sets, n), at the reference's sample times.

    ``n_samples`` (default: the reference's length) sets how many samples are simulated;
    ``full`` returns the whole :class:`~seatfit.models.impact.ImpactSimulation`.
    """
    n = len(reference.mean) if n_samples is None else int(n_samples)
    sim = simulate(law, mass_kg, fs=reference.fs, duration_s=(n - 1) / reference.fs, values=values,
                   t0_s=0.5 / reference.fs, substeps=substeps, drop_height_m=drop_height_m, g=g)
    return sim if full else sim.force


def rmse_scale(ref_window: np.ndarray) -> float:
    """``100 / (mean(ref) sqrt(n))``: residuals (N) times this have a 2-norm equal to Err_RMSE (%)."""
    return 100.0 / (float(np.mean(ref_window)) * np.sqrt(np.size(ref_window)))


def evaluate_law(law: ContactLaw, reference: Corridor, mass_kg: float, values: Mapping | None = None,
                 **sim_options) -> LawResult:
    """The five errors of ``law`` with given values (default: the law's) for one participant."""
    vals = {**law.values(), **(values or {})}
    sim = simulate_reference(law, reference, mass_kg, vals, **sim_options)[0]
    return LawResult(law.with_values(**vals), vals, sim, impact_errors(reference, sim))


def fit_law(law: ContactLaw, reference: Corridor, mass_kg: float, start: Mapping | None = None, *,
            optimizer: str = "gradient", seed: int = 1, options: Mapping | None = None,
            **sim_options) -> LawResult:
    """Fit the varying parameters of ``law`` to a participant's mean curve.

    Parameters
    ----------
    law : ContactLaw
    reference : Corridor
        The participant's corridor; the window is its impact start to first minimum.
    mass_kg : float
        Effective mass, kg (half the body mass).
    start : mapping, optional
        Start values (e.g. Table 2's for this participant); clipped into the bounds.
    optimizer : str
        A name from :mod:`seatfit.fit.optimizers` (``gradient`` uses the residuals).
    seed : int
        Seed of the optimiser's generator.
    options : mapping, optional
        Optimiser options (default: :data:`DEFAULT_OPTIONS` for the optimiser).
    **sim_options
        ``substeps``, ``drop_height_m``, ``g`` for :func:`simulate_reference`.
    """
    names = law.varying
    if not names:
        raise FitError(f"law {law.name}: no parameter varies; nothing to fit")
    base = {**law.values(), **(start or {})}
    lower = np.array([law.parameters[n].bounds[0] for n in names])
    upper = np.array([law.parameters[n].bounds[1] for n in names])
    x0 = np.clip([base[n] for n in names], lower, upper)
    w = reference.window
    ref = reference.mean[w]
    scale = rmse_scale(ref)

    def residuals(X):
        X = np.atleast_2d(X)
        vals = {**{k: v for k, v in base.items() if k not in names},
                **{n: X[:, j] for j, n in enumerate(names)}}
        sim = simulate_reference(law, reference, mass_kg, vals, **sim_options)
        return (sim[:, w] - ref) * scale

    def objective(X):
        r = residuals(X)
        return np.sqrt(np.sum(r * r, axis=1))

    problem = ArrayProblem(names, lower, upper, x0, objective, residuals)
    if options is None:
        options = DEFAULT_OPTIONS.get(optimizer, {})
    res = optimizers.minimize(optimizer, problem, np.random.default_rng(seed), **dict(options))
    values = {**base, **dict(zip(names, map(float, res.x)))}
    out = evaluate_law(law, reference, mass_kg, values, **sim_options)
    return LawResult(out.law, out.values, out.sim, out.errors, res)

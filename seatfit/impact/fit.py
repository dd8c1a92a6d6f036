"""A contact law against a participant's mean impact curve: evaluated or fitted.

The simulated contact starts at the participant's impact start: the reference's sample 0
is the first sample above the threshold, on average half a sample after the true
contact, so by default the simulated curve is sampled at ``(i + 0.5)/fs`` after contact
(``simulate(t0_s=0.5/fs)``) and starts at the nominal impact speed ``sqrt(2 g h)``.

Nuisance (:data:`NUISANCE`): where a fit must not blame the law for what the set-up
scatters, the contact-time offset ``offset_s`` (the time after contact of the
reference's sample 0) and the impact speed ``speed_ms`` are fitted too, one of each
per trial (the mean curve is modelled as the mean of its trials' curves), bounded by
:func:`nuisance_bounds`: the offset within ±1.5 samples of its nominal half sample (the
contact falls anywhere within a sample; a soft start may stay below the threshold for
one more sample, and a noise sample above the threshold just before the contact starts
a trial one sample early, at about −0.9 samples), the speed within ±:data:`SPEED_REL_UNCERTAINTY` of ``sqrt(2 g h)``. No config
field gives the drop height's uncertainty, so the default is declared here: ±2 mm of the
5 cm drop, ``½ · 2/50`` = ±2 % of the speed (``v ∝ sqrt(h)``). The impact diagnosis
(:mod:`seatfit.impact.search`) fits them for every law; :func:`fit_law` when asked.

Errors over each curve's own window: Err_TTP and Err_imp segment the simulated curve
itself (peak, first minimum after it), which may lie past the reference's length (a soft
or strongly damped law). :func:`simulate_own_window` extends the simulation until every
curve's first minimum is confirmed (the force is back to 0, or the minimum has its whole
±``min_window_s`` after it), doubling the horizon up to :data:`HORIZON_CAP_S`; a curve
whose force has no first minimum by then (it settles onto the plate without one) gets
Err_imp = NaN and a note.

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
from seatfit.impact.metrics import impact_errors, own_minimum_reached
from seatfit.impact.segment import Corridor
from seatfit.models.impact import DROP_HEIGHT_M, G_STUDY, ContactLaw, ImpactSimulation, impact_speed, simulate

__all__ = ["LawResult", "simulate_reference", "simulate_mean", "simulate_own_window", "n_trials", "rmse_scale",
           "evaluate_law", "fit_law",
           "nuisance_bounds", "NUISANCE", "DEFAULT_OPTIONS", "SPEED_REL_UNCERTAINTY", "HORIZON_CAP_S"]

# Err_RMSE to 1e-6 relative is far below the noise of a mean of three trials.
DEFAULT_OPTIONS = {"gradient": {"ftol": 1e-6, "xtol": 1e-6, "gtol": 1e-8}}
NUISANCE = ("offset_s", "speed_ms")     # contact-time offset of sample 0 (s), impact speed (m/s)
OFFSET_NOMINAL_SAMPLES = 0.5            # sample 0 is on average half a sample after contact
OFFSET_RANGE_SAMPLES = 1.5              # fitted offset: nominal ± 1.5 samples (see the module notes)
SPEED_REL_UNCERTAINTY = 0.02            # ±2 mm of the 5 cm drop height: ±2 % of sqrt(2 g h)
HORIZON_CAP_S = 2.0                     # longest simulation looking for a curve's own first minimum


@dataclass(frozen=True)
class LawResult:
    """A law's values, its simulated curve on the reference grid (N) and the five errors (%)."""

    law: ContactLaw
    values: dict[str, float]
    sim: np.ndarray
    errors: dict[str, float]
    result: OptimizeResult | None = None     # set by fit_law
    nuisance: dict[str, float] | None = None  # offset_s, speed_ms where fitted
    notes: tuple[str, ...] = ()


def nuisance_bounds(fs: float, drop_height_m: float = DROP_HEIGHT_M, g: float = G_STUDY,
                    speed_rel: float = SPEED_REL_UNCERTAINTY) -> dict[str, tuple[float, float, float]]:
    """``{name: (nominal, lower, upper)}`` of the nuisance parameters (:data:`NUISANCE`) of a
    curve sampled at ``fs`` Hz after a drop from ``drop_height_m``."""
    v = impact_speed(drop_height_m, g)
    return {"offset_s": (OFFSET_NOMINAL_SAMPLES / fs, (OFFSET_NOMINAL_SAMPLES - OFFSET_RANGE_SAMPLES) / fs,
                         (OFFSET_NOMINAL_SAMPLES + OFFSET_RANGE_SAMPLES) / fs),
            "speed_ms": (v, v * (1.0 - speed_rel), v * (1.0 + speed_rel))}


def simulate_reference(law: ContactLaw, reference: Corridor, mass_kg, values: Mapping | None = None, *,
                       substeps: int = 4, drop_height_m: float = DROP_HEIGHT_M, g: float = G_STUDY,
                       n_samples: int | None = None, full: bool = False, offset_s=None, speed_ms=None):
    """Simulated force (N), shape (n_sets, n), at the reference's sample times.

    ``n_samples`` (default: the reference's length) sets how many samples are simulated;
    ``full`` returns the whole :class:`~seatfit.models.impact.ImpactSimulation`.
    ``offset_s`` (default half a sample) is the time after contact of the reference's
    sample 0, any value (a sample before contact has no force); ``speed_ms`` (default
    ``sqrt(2 g h)``) the impact speed: numbers, or arrays (n_sets,).
    """
    fs = reference.fs
    n = len(reference.mean) if n_samples is None else int(n_samples)
    off = np.atleast_1d(np.asarray(OFFSET_NOMINAL_SAMPLES / fs if offset_s is None else offset_s, dtype=float))
    shift = np.floor(off * fs).astype(int)                # whole samples; the rest within the first
    frac = np.clip(off - shift / fs, 0.0, np.nextafter(1.0 / fs, 0.0))
    lead = int(shift.max())
    sim = simulate(law, mass_kg, fs=fs, duration_s=(n + max(lead, 0) - 1) / fs, values=values,
                   t0_s=frac if frac.size > 1 else float(frac[0]), substeps=substeps,
                   drop_height_m=drop_height_m, g=g, impact_speed_ms=speed_ms)
    if not shift.any():
        return sim if full else sim.force
    n_sets = sim.force.shape[0]
    idx = np.arange(n)[None, :] + np.broadcast_to(shift, (n_sets,))[:, None]
    before = idx < 0                                       # samples before contact
    idx = np.clip(idx, 0, sim.force.shape[1] - 1)

    def take(a):
        return np.where(before, 0.0, np.take_along_axis(a, idx, axis=1))
    force = take(sim.force)
    if not full:
        return force
    t = np.broadcast_to(off, (n_sets,))[:, None] + np.arange(n) / fs
    return ImpactSimulation(t, force, take(sim.delta), take(sim.rate), sim.t_end_s, sim.rebound_speed,
                            sim.impact_speed)


def offset_guess(reference: Corridor) -> np.ndarray:
    """First guesses of each trial's contact-time offset (s), from the trials themselves:
    the nominal half sample plus the trial's lead over the mean curve on its rise (least
    squares of ``trial − mean ≈ mean' · Δ`` over the samples up to the peak's half). A
    start at equal offsets could not tell the trials apart (equal Jacobian columns)."""
    fs = reference.fs
    nominal = OFFSET_NOMINAL_SAMPLES / fs
    T = n_trials(reference)
    if reference.curves is None or len(reference.curves) != T:
        return np.full(T, nominal)
    m = reference.mean
    i_half = int(np.argmax(m[:reference.reference.i_max + 1] >= 0.5 * reference.reference.f_max)) + 1
    rise = slice(0, max(i_half, 3))
    slope = np.gradient(m, 1.0 / fs)[rise]
    d = reference.curves[:, rise] - m[rise]
    denom = float(np.sum(slope * slope))
    lead = d @ slope / denom if denom > 0 else np.zeros(T)
    lo, hi = (OFFSET_NOMINAL_SAMPLES - OFFSET_RANGE_SAMPLES) / fs, (OFFSET_NOMINAL_SAMPLES + OFFSET_RANGE_SAMPLES) / fs
    return np.clip(nominal + lead, lo, hi)


def n_trials(reference: Corridor) -> int:
    """How many trials the reference's mean curve averages (1 for a bare curve)."""
    return max(len(reference.trials), 1)


def simulate_mean(law: ContactLaw, reference: Corridor, mass_kg, values: Mapping | None, offset_s, speed_ms, *,
                  weights=None, n_samples: int | None = None, **sim_options) -> ImpactSimulation:
    """The mean over trials of curves simulated with per-trial nuisance, as the corridor's
    mean curve averages its trials aligned at their impact starts.

    ``offset_s`` and ``speed_ms`` have shape (n_sets, n_trials); ``weights`` (same shape,
    default equal) the share of each trial in its set's mean (0 for a padding trial).
    ``mass_kg`` and ``values`` are per set. Returns an ImpactSimulation of the means
    (force, deflection, rate; ``t_s`` of the first trial, ``t_end_s`` the latest).
    """
    off = np.atleast_2d(np.asarray(offset_s, dtype=float))
    spd = np.broadcast_to(np.asarray(speed_ms, dtype=float), off.shape)
    n_sets, T = off.shape
    w = np.full(off.shape, 1.0 / T) if weights is None else np.asarray(weights, dtype=float)
    vals = {k: np.repeat(np.broadcast_to(np.asarray(v, dtype=float), (n_sets,)), T)
            for k, v in {**law.values(), **(values or {})}.items()}
    mass = np.repeat(np.broadcast_to(np.asarray(mass_kg, dtype=float), (n_sets,)), T)
    sim = simulate_reference(law, reference, mass, vals, n_samples=n_samples, full=True,
                             offset_s=off.ravel(), speed_ms=spd.ravel(), **sim_options)

    def mean(a):
        return np.einsum("stn,st->sn", a.reshape(n_sets, T, -1), w)
    t = np.asarray(sim.t_s)
    with np.errstate(invalid="ignore"):
        t_end = np.max(sim.t_end_s.reshape(n_sets, T), axis=1)
    return ImpactSimulation(t.reshape(n_sets, T, -1)[:, 0] if t.ndim == 2 else t, mean(sim.force),
                            mean(sim.delta), mean(sim.rate), t_end,
                            np.einsum("st,st->s", sim.rebound_speed.reshape(n_sets, T), w),
                            np.einsum("st,st->s", spd, w))


def simulate_own_window(law: ContactLaw, reference: Corridor, mass_kg, values: Mapping | None = None, *,
                        n_samples: int | None = None, min_window_s: float = 0.01, cap_s: float = HORIZON_CAP_S,
                        offset_s=None, speed_ms=None, weights=None,
                        **sim_options) -> tuple[ImpactSimulation, np.ndarray]:
    """:func:`simulate_reference` (or, given per-trial nuisance of shape (n_sets,
    n_trials), :func:`simulate_mean`) at least the reference's length (or ``n_samples``)
    and on until every curve's own first minimum after its peak is confirmed
    (:func:`~seatfit.impact.metrics.own_minimum_reached`), the horizon doubled each time
    up to ``cap_s``. Returns the simulation and, per set, whether the minimum was reached."""
    fs = reference.fs
    n = max(len(reference.mean), int(n_samples or 0))
    cap = max(n, int(round(cap_s * fs)) + 1)
    per_trial = offset_s is not None and np.ndim(offset_s) == 2
    while True:
        if per_trial:
            sim = simulate_mean(law, reference, mass_kg, values, offset_s, speed_ms, weights=weights,
                                n_samples=n, **sim_options)
        else:
            sim = simulate_reference(law, reference, mass_kg, values, n_samples=n, full=True,
                                     offset_s=offset_s, speed_ms=speed_ms, **sim_options)
        reached = np.array([own_minimum_reached(f, fs, min_window_s=min_window_s) for f in sim.force])
        if reached.all() or n >= cap:
            return sim, reached
        n = min(2 * n, cap)


def _no_minimum_note(cap_s: float = HORIZON_CAP_S) -> str:
    return (f"Err_imp undefined: the simulated force has no first minimum after its peak within "
            f"{cap_s:g} s of contact (it settles onto the plate); Err_TTP from its peak so far")


def rmse_scale(ref_window: np.ndarray) -> float:
    """``100 / (mean(ref) sqrt(n))``: residuals (N) times this have a 2-norm equal to Err_RMSE (%)."""
    return 100.0 / (float(np.mean(ref_window)) * np.sqrt(np.size(ref_window)))


def evaluate_law(law: ContactLaw, reference: Corridor, mass_kg: float, values: Mapping | None = None,
                 *, nuisance: Mapping | None = None, **sim_options) -> LawResult:
    """The five errors of ``law`` with given values (default: the law's) for one participant.

    ``nuisance`` (``offset_s``, ``speed_ms``; numbers, or one per trial: the curve is
    then the mean of the trials' curves; default nominal) places and starts the
    contact. The stored curve has the reference's length; Err_TTP and Err_imp use the
    curve simulated on to its own first minimum (:func:`simulate_own_window`).
    """
    vals = {**law.values(), **(values or {})}
    nz = dict(nuisance or {})
    sim_nz = {k: (np.atleast_2d(np.asarray(v, dtype=float)) if np.ndim(v) else v) for k, v in nz.items()}
    full, reached = simulate_own_window(law, reference, mass_kg, vals, **sim_nz, **sim_options)
    curve = full.force[0]
    notes = () if reached[0] else (_no_minimum_note(),)
    return LawResult(law.with_values(**vals), vals, curve[:len(reference.mean)].copy(),
                     impact_errors(reference, curve), nuisance=nz or None, notes=notes)


def fit_law(law: ContactLaw, reference: Corridor, mass_kg: float, start: Mapping | None = None, *,
            optimizer: str = "gradient", seed: int = 1, options: Mapping | None = None,
            nuisance: bool = False, **sim_options) -> LawResult:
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
    nuisance : bool
        Also fit each trial's contact-time offset and impact speed (:data:`NUISANCE`,
        within :func:`nuisance_bounds`; the model curve is then the mean of the trials'
        curves, :func:`simulate_mean`), started from ``start``'s ``offset_s`` and
        ``speed_ms`` (one per trial) or their nominal values.
    **sim_options
        ``substeps``, ``drop_height_m``, ``g`` for :func:`simulate_reference`.
    """
    names = law.varying
    if not names:
        raise FitError(f"law {law.name}: no parameter varies; nothing to fit")
    start = dict(start or {})
    nz0 = {k: start.pop(k) for k in NUISANCE if k in start}
    base = {**law.values(), **start}
    bounds = [law.parameters[n].bounds for n in names]
    x0 = [base[n] for n in names]
    extra = ()
    T = n_trials(reference)
    if nuisance:
        nb = nuisance_bounds(reference.fs, sim_options.get("drop_height_m", DROP_HEIGHT_M),
                             sim_options.get("g", G_STUDY))
        extra = tuple(f"{k}[{j}]" for k in NUISANCE for j in range(T))
        for k in NUISANCE:
            bounds += [nb[k][1:]] * T
            x0 += list(np.broadcast_to(nz0.get(k, nb[k][0]), (T,)))
    lower = np.array([b[0] for b in bounds], dtype=float)
    upper = np.array([b[1] for b in bounds], dtype=float)
    x0 = np.clip(np.array(x0, dtype=float), lower, upper)
    w = reference.window
    ref = reference.mean[w]
    scale = rmse_scale(ref)
    p = len(names)

    def residuals(X):
        X = np.atleast_2d(X)
        vals = {**{k: v for k, v in base.items() if k not in names},
                **{n: X[:, j] for j, n in enumerate(names)}}
        if extra:
            sim = simulate_mean(law, reference, mass_kg, vals, X[:, p:p + T], X[:, p + T:],
                                **sim_options).force
        else:
            sim = simulate_reference(law, reference, mass_kg, vals, **sim_options)
        return (sim[:, w] - ref) * scale

    def objective(X):
        r = residuals(X)
        return np.sqrt(np.sum(r * r, axis=1))

    problem = ArrayProblem(names + extra, lower, upper, x0, objective, residuals)
    if options is None:
        options = DEFAULT_OPTIONS.get(optimizer, {})
    res = optimizers.minimize(optimizer, problem, np.random.default_rng(seed), **dict(options))
    values = {**base, **dict(zip(names, map(float, res.x[:p])))}
    nz = {"offset_s": [float(x) for x in res.x[p:p + T]], "speed_ms": [float(x) for x in res.x[p + T:]]} \
        if extra else None
    out = evaluate_law(law, reference, mass_kg, values, nuisance=nz, **sim_options)
    return LawResult(out.law, out.values, out.sim, out.errors, res, out.nuisance, out.notes)

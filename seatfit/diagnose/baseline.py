"""The baseline a diagnosis starts from, made sure of, and what its fits say.

A missing effect is judged against the best fit of the baseline model, so a baseline
that stopped early or in another basin is refitted first: by the default strategy where
it was made otherwise (:func:`converged_baseline`), and each unit above its noise floor
from the optima of the units that fit better (:func:`from_siblings`); its chi-square
fit, where a body degenerated, once more over the whole box (:func:`judged_baseline`).
``baseline_per`` tells how the run's units were formed; ``identifiability`` lists
parameters at a bound and strong correlations.
"""

from __future__ import annotations

import math

import numpy as np

from ..config import DEFAULT_OPTIMIZER
from ..fit.plan import plan
from ..fit.record import FitRecord
from ..fit.runner import run_fit
from .judge import degenerated
from .search import judged_reference, SEARCH_OBJECTIVE


def baseline_per(fits: list[FitRecord]) -> str:
    units = {f.unit for f in fits}
    if units == {"joint"}:
        return "joint"
    if all(u.startswith("mean-") for u in units):
        return "mean"
    return "session"


def identifiability(fits: list[FitRecord]) -> list[str]:
    notes = []
    for f in fits:
        for n, p in f.params.items():
            if p.vary and p.at_bound:
                notes.append(f"{f.unit}: {n} is at a bound ({p.value:.4g} in "
                             f"[{p.lo:.4g}, {p.hi:.4g}])")
        if f.corr is not None:
            c = np.triu(np.abs(np.nan_to_num(f.corr)), 1)
            for i, j in zip(*np.nonzero(c > 0.95)):
                notes.append(f"{f.unit}: {f.corr_names[i]} and {f.corr_names[j]} correlate "
                             f"(|r| = {c[i, j]:.3f})")
    return notes


def converged_baseline(cfg, spectra, model, baseline: list[FitRecord], per: str, seed: int
                       ) -> tuple[list[FitRecord], list[dict]]:
    """The baseline refitted with the default strategy from the config start, unit by
    unit, where it was made otherwise: (the better of the two per unit, the units the
    refit improved as {unit, before, after}). An optimiser that stopped early is then
    never mistaken for a missing effect. A baseline made by the default strategy with
    its default options is kept as it is (its refit would be the same bits)."""
    if all(f.optimizer == DEFAULT_OPTIMIZER and not f.options for f in baseline):
        return baseline, []
    by_unit = {f.unit: f for f in baseline}
    out, refits = [], []
    for i, (unit, problem) in enumerate(plan(cfg, spectra, model, per=per)):
        old = by_unit[unit]
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
        new = run_fit(problem, optimizer=DEFAULT_OPTIMIZER, options={}, seed=seed, rng=rng,
                      unit=unit, effects=old.effects)
        if new.value < old.value * (1 - 1e-6):
            refits.append({"unit": unit, "before": old.value, "after": new.value,
                           "optimizer": old.optimizer, "how": "the default strategy"})
            out.append(new)
        else:
            out.append(old)
    return out, refits


def _chi2_ratio(fit: FitRecord) -> float:
    v = fit.verdict
    return math.inf if v is None or v.chi2_ratio is None else float(v.chi2_ratio)


def from_siblings(cfg, spectra, model, baseline: list[FitRecord], per: str, seed: int
                  ) -> tuple[list[FitRecord], list[dict]]:
    """Each unit whose fit misses its noise floor refitted (gradient) from the optimum of
    every unit that fits better (a lower chi²/ν), the best kept where it is lower:
    (fits, the units it improved). The sessions of a study are one body at several
    magnitudes; a session that alone stops in another basin (its chi²/ν tens of times its
    siblings') must not be read as a missing effect (issue #19's fore-aft control)."""
    if len(baseline) < 2:
        return baseline, []
    by_unit = {f.unit: f for f in baseline}
    out, refits = [], []
    for i, (unit, problem) in enumerate(plan(cfg, spectra, model, per=per)):
        best = old = by_unit[unit]
        if old.verdict is None or old.verdict.noise_floor != "not reached":
            out.append(old)
            continue
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(13, i)))
        for other in baseline:
            if other.unit == unit or not _chi2_ratio(other) < _chi2_ratio(old):
                continue
            x = np.clip([other.params[n].value for n in problem.names], problem.lower,
                        problem.upper)
            fit = run_fit(problem, optimizer="gradient", options={"x_start": x}, seed=seed,
                          rng=rng, unit=unit, effects=old.effects)
            if fit.value < best.value * (1 - 1e-6):
                best, how = fit, f"gradient from {other.unit}'s optimum"
        if best is not old:
            refits.append({"unit": unit, "before": old.value, "after": best.value,
                           "optimizer": old.optimizer, "how": how})
        out.append(best)
    return out, refits


def judged_baseline(cfg, raw: dict, model, fitted: dict[str, dict], *, per: str, seed: int
                    ) -> tuple[dict, list, list[dict]]:
    """(the judged spectra, the baseline's chi-square fit on them: [(problem, fit)], the
    notes of :func:`undegenerated`): as :func:`.search.judged_reference` (the window's
    blurring of the baseline taken out, the baseline refitted there), each degenerate
    unit refitted over the whole box, and the estimates then judged again at the fits
    kept (the other units from ``fitted`` as before, to the same bits)."""
    spectra, ref = judged_reference(cfg, raw, model, fitted, per=per, seed=seed)
    ref, notes = undegenerated(cfg, spectra, model, ref, per=per, seed=seed)
    kept = {n["unit"] for n in notes if n["kept"]}
    if kept:
        better = {**fitted, **{f.unit: f.values for _, f in ref if f.unit in kept}}
        spectra, ref = judged_reference(cfg, raw, model, better, per=per, seed=seed)
    return spectra, ref, notes


def undegenerated(cfg, spectra, model, ref: list, *, per: str, seed: int
                  ) -> tuple[list, list[dict]]:
    """A chi-square fit of the baseline ``ref`` ([(problem, fit)] per unit) with each unit
    that degenerated (``judge.degenerated``: a mass or a stiffness on a bound, a body
    vanished or run to its limit) refitted by the default global strategy and kept where
    its chi-square is lower: (the fits, [{unit, at_bound, before, after, kept,
    still_at_bound}]).

    A degenerate fit is a local optimum that the local refits found from the study's own
    fit, and every candidate is searched from it. Fore-aft study 4's (a loss factor at k1
    hidden; k3 on its bound, m3 0.1-0.6 kg against the truth's 8.9 kg on 10 900 N/m)
    held the loss factor at η = 0 in every local fit (ΔBIC +20), and a heavily damped
    mass at the base was named; refitted over the box (m3 1.4-1.6 kg, chi-square 8-15 %
    lower), the loss factor at k1 is named (η 0.104 against 0.111)."""
    if not any(degenerated(f) for _, f in ref):
        return ref, []                  # (the common case: no problems built for nothing)
    units = dict(plan(cfg, spectra, model, per=per, starts={f.unit: f.values for _, f in ref},
                      objective=SEARCH_OBJECTIVE, weights="inverse_variance"))
    out, notes = [], []
    for i, (problem, old) in enumerate(ref):
        names = degenerated(old)
        if not names:
            out.append((problem, old))
            continue
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(29, i)))
        new = run_fit(units[old.unit], optimizer=DEFAULT_OPTIMIZER, options={}, seed=seed,
                      rng=rng, unit=old.unit)
        kept = new.value < old.value
        notes.append({"unit": old.unit, "at_bound": names, "before": old.value,
                      "after": new.value, "kept": kept,
                      "still_at_bound": degenerated(new) if kept else names})
        out.append((units[old.unit], new) if kept else (problem, old))
    return out, notes

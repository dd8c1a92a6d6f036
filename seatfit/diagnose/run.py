"""The diagnosis of one baseline fit run: failures, trends, identifiability, suggestions.

Stage code: config, spectra and the baseline FitRecords in, a `result.Diagnosis` out
(with every candidate's fits, which the stage stores, one run per candidate).

Candidates are searched and scored by chi-square: complex residuals in units of the
random error, against the estimates with the window's blurring of the baseline model
taken out (``fit.budget``; the baseline refitted to them, ``search.judged_reference``,
and over the whole box where it degenerated, ``baseline.judged_baseline``), also for a
study whose objective compares moduli (``search.SEARCH_OBJECTIVE``). So the baseline and
candidates are compared on the same footing, and after the search the
baseline is refitted again from every candidate's own base values
(:func:`.refine.rebase`: a ΔBIC is measured from the lowest baseline reachable, not from
one that stopped short), and each candidate under the bar is judged against its own
blurring (:func:`.refine.own_blur`). A per-session candidate may also be fitted with its
parameters shared by every session (:mod:`.shared`). Each candidate is then polished by
the study's own objective, on the estimates as they are, where it passes the fixed bar
(the fit a user may accept); the others keep their chi-square fits, and
``value_after`` is the study's objective at them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..effects import apply_effects
from ..fit.plan import plan
from ..fit.record import FitRecord
from ..fit.runner import run_fit
from ..models.mechanism import build
from ..models.spec import load_model
from ..spectral.reference import response_kind
from .calibrate import calibrate
from .exact import exact_rivals
from .holdout import HoldOut
from .result import Diagnosis
from .baseline import (baseline_per, converged_baseline, from_siblings, identifiability,
                       judged_baseline, undegenerated)
from .judge import (AMBIGUOUS_DBIC, ambiguity, degenerate, effect_size, implausible,
                    mark_dominated, significant)
from .refine import globally, implausible_fit, own_blur, preferred, rebase, share
from .residuals import find_failures
from .shared import fixed_cfg
from ..fit.metrics import SIGNIFICANT_DBIC
from ..config import DEFAULT_OPTIMIZER
from .candidates import (candidates, config_entry, softening_guess, softening_kn_max,
                         softening_starts, trends, variants)
from .search import (Candidate, Score, added_means, best_start, clipped_start, fit_values,
                     mean_values, refit, score_fits, study_value, to_explore,
                     SEARCH_OBJECTIVE, SEARCH_OPTIONS)

EXPLORE = 2      # candidates explored with the global strategy where no start is
                 # physical (3 found fore-aft #41's soft link, cost 10x on #17 and #21);
                 # the best place of every other effect without it (``to_explore``)


@dataclass
class _Context:
    cfg: object
    spectra: dict                     # the estimates judged (``fit.budget.without_blur``)
    raw_spectra: dict                 # ... and as estimated: the study's own objective
    spec: object
    model: object
    by_unit: dict
    per: str
    seed: int
    band: tuple
    failures: list
    base_effects: tuple
    base_start: dict
    baseline: list
    reference: Score = None           # the baseline refitted by chi-square
    reference_fits: dict = None       # unit -> FitRecord of that refit
    reference_pairs: list = None      # [(problem, FitRecord)] of that refit
    joint_ref: Score | None = None    # ... and jointly over all sessions (for softening)
    joint_pairs: list | None = None
    joint_value: float | None = None  # the joint baseline's value by the study's objective
    chi2_values: dict = field(default_factory=dict)  # joint? -> that at the chi-square fits
    degenerate: list = field(default_factory=list)   # baseline.undegenerated's notes


def diagnose(cfg, spectra, baseline: list[FitRecord], seed: int = 1,
             progress=None) -> Diagnosis:
    """Diagnose a baseline fit run (all its units) and rank the missing effects; the
    baseline is first made sure of (:func:`converged_baseline`, :func:`from_siblings`)."""
    base_fit = baseline[0]
    spec = apply_effects(load_model(base_fit.model), base_fit.effects)
    model = build(spec)
    per = baseline_per(baseline)
    baseline, refits = converged_baseline(cfg, spectra, model, baseline, per, seed)
    baseline, better = from_siblings(cfg, spectra, model, baseline, per, seed)
    refits = [r for r in refits if r["unit"] not in {b["unit"] for b in better}] + better
    by_unit = {f.unit: f for f in baseline}
    # judged against what the estimator makes of the baseline: its blurring by the
    # window taken out of the estimates (fit.budget), at the baseline refitted to them
    raw = spectra
    spectra, ref, degenerate_notes = judged_baseline(
        cfg, raw, model, {u: f.values for u, f in by_unit.items()}, per=per, seed=seed)
    ref_fits = {f.unit: f for _, f in ref}
    units = plan(cfg, spectra, model, per=per)
    failures = []
    for unit, problem in units:
        x = fit_values(problem, ref_fits[unit])
        for m, h in zip(problem.measured, problem.responses(x[None, :])):
            failures += find_failures(m.session, m.quantity, m.frf, h[0])
    freqs = np.concatenate([m.frf.freq_hz for _, p in units for m in p.measured])
    ctx = _Context(cfg, spectra, raw, spec, model, by_unit, per, seed,
                   (float(freqs.min()), float(freqs.max())), failures, base_fit.effects,
                   mean_values(baseline), baseline)
    ctx.reference, ctx.reference_fits, ctx.reference_pairs = score_fits(ref), ref_fits, ref
    ctx.degenerate = degenerate_notes
    stiffness_trends = trends(baseline, cfg.sessions) if per in ("session", "mean") else {}
    kinds = {q.name: response_kind(q) for q in cfg.estimate.quantities}
    outputs = {m.quantity: m.output for m in units[0][1].measured}
    n_magnitudes = len({s.magnitude for s in cfg.sessions if s.magnitude is not None})
    channels = {m.quantity: m.channels for m in units[0][1].measured}
    cands = candidates(spec, failures, kinds, outputs, stiffness_trends, channels,
                       n_magnitudes, ctx.band)
    # stage 1: every candidate from its first guess; stage 2: explore the best two and
    # every other effect's best place, then refit each at its other places from those
    for i, cand in enumerate(cands):
        if progress:
            progress(i, len(cands), cand)
        _search(ctx, cand, explore=False)
    local = [c for c in sorted(cands, key=lambda c: c.delta_bic) if not c.joint]
    tops = to_explore(local, EXPLORE)
    for i, cand in enumerate(tops):             # (to_explore keeps the best EXPLORE first)
        _search(ctx, cand, explore=True, wide=i < EXPLORE)
    for top in tops:
        for cand in _other_places(local, tops, top.name):
            _transfer(ctx, top, cand)
    # where the baseline degenerated, which place is the question the best effect's
    # suggestion answers: its other places explored too, not started from a neighbour's
    # values (fore-aft study 22: a 12.5 N/m link at m3 that the baseline mimicked with m3
    # at its 40 kg bound on 12 N/m stayed at ΔBIC +39 from the link at m2's values;
    # explored it reached -97.6, against m2's -95.2). Not on a healthy baseline: on a
    # vertical 7-DOF study's (a link at the trunk) the 13 other link places took 236 s
    # more, three processes on the 2 cores, and changed nothing
    if local and degenerate(f for _, f in ctx.reference_pairs):
        leader = min(local, key=lambda c: c.delta_bic)
        for cand in _other_places(local, tops, leader.name):
            _search(ctx, cand, explore=True, wide=False)
    # best first: a candidate that even shared could not come within AMBIGUOUS_DBIC of
    # the best plausible one so far can change neither the top suggestion nor its rivals
    best = math.inf
    for cand in sorted(cands, key=lambda c: c.delta_bic):
        share(ctx, cand, min(SIGNIFICANT_DBIC, best + AMBIGUOUS_DBIC))
        if not implausible_fit(ctx, cand):
            best = min(best, cand.delta_bic)
    globally(ctx, cands)
    rebase(ctx, cands)
    own_blur(ctx, cands)
    holdout = HoldOut(cfg, spectra, seed)
    for i, cand in enumerate(cands):
        searched = [f for _, f in cand.pairs]
        if holdout.folds and cand.delta_bic < SIGNIFICANT_DBIC:
            base_err = holdout.errors("baseline", model, ctx.base_start)
            cand_err = holdout.errors(f"cand{i}", build(apply_effects(spec, [cand.effect])),
                                      mean_values(searched))
            cand.holds_out = all(c < b for c, b in zip(cand_err, base_err))
        cand.effect_size = effect_size(ctx.joint_pairs if cand.joint else ctx.reference_pairs,
                                       cand.pairs)
        cand.implausible = implausible(cand.name, cand.at, searched, spec, ctx.base_start,
                                       ctx.band)
    exact_rivals(ctx, cands)
    mark_dominated(cands)
    for cand in cands:
        _polish(ctx, cand, converge=significant(cand))
    passing = [c for c in cands if significant(c)]
    calibration = calibrate(ctx, passing) if passing else None
    threshold = calibration.threshold if calibration else SIGNIFICANT_DBIC
    # an implausible effect is never ranked first, whatever its BIC
    ranked = sorted(cands, key=lambda c: (c.implausible is not None, c.delta_bic))
    for i, why in ambiguity(ranked, lambda c: significant(c, threshold), ctx.band).items():
        ranked[i].ambiguous = why
    new_fits = [replace(f, effects=(*base_fit.effects, config_entry(c)))
                for c in ranked for f in c.fits]
    if refits:                      # the better baseline is kept too, as the first block
        new_fits = baseline + new_fits
    return Diagnosis(base_fit.objective, float(sum(f.value for f in baseline)), failures,
                     stiffness_trends, identifiability(baseline), ranked, new_fits, refits,
                     calibration, ctx.degenerate)


def _other_places(local: list[Candidate], explored: list[Candidate], name: str) -> list:
    """The candidates of effect ``name`` in ``local`` (in its order) not ``explored``."""
    return [c for c in local if c.name == name and all(c is not t for t in explored)]


def _transfer(ctx: _Context, top: Candidate, cand: Candidate) -> None:
    """Search ``cand`` (``top``'s effect at another place) again from ``top``'s fitted
    values: a first guess at the right place can land in a wrong basin, below the bar,
    where the explored neighbour found the right resonance or stiffness. The two searches
    are compared whole, the better kept with its guesses: a guess sets its parameter's
    range (a link's k up to 200 times it), so one unit's fit from the one cannot stand
    beside another's from the other (a vertical 7-DOF study's link at the foot: k 11 400
    N/m kept against a range up to 8 234 stopped the diagnosis)."""
    own = cand.effect           # (a free direction's guess only where it is free)
    fitted = {k: v for k, v in config_entry(top).items() if k not in
              ("effect", "at", "to", "direction", *(() if own.get("direction") == "free"
                                                    else ("angle_rad",)))}
    before = (cand.effect, cand.pairs, cand.delta_bic, cand.value_before, cand.params)
    cand.effect, cand.pairs = {**own, **fitted}, []
    _search(ctx, cand, explore=False)
    if not cand.delta_bic < before[2]:
        cand.effect, cand.pairs, cand.delta_bic, cand.value_before, cand.params = before


def _search(ctx: _Context, cand: Candidate, explore: bool, wide: bool = True) -> None:
    """Fit a candidate by chi-square (keeping a better earlier fit) and score it
    (``explore``, ``wide``: :func:`_best_of_variants`)."""
    spec_c = apply_effects(ctx.spec, [cand.effect])
    model_c = build(spec_c)
    if cand.joint:
        if ctx.joint_ref is None:
            ref = refit(ctx.cfg, ctx.spectra, ctx.model, {"*": ctx.base_start}, per="joint",
                        seed=ctx.seed, chi2=True)
            ref, notes = undegenerated(ctx.cfg, ctx.spectra, ctx.model, ref, per="joint",
                                       seed=ctx.seed)
            ctx.degenerate += notes
            ctx.joint_ref, ctx.joint_pairs = score_fits(ref), ref
            (_, polished), = refit(ctx.cfg, ctx.raw_spectra, ctx.model,
                                   {"*": ref[0][1].values},
                                   per="joint", seed=ctx.seed)
            ctx.joint_value = polished.value
        sessions = [p for _, p in plan(ctx.cfg, ctx.spectra, model_c, per="session")]
        guess = softening_guess(model_c, spec_c, cand.at, ctx.baseline, sessions,
                                ctx.cfg.sessions) or {}
        joint_base = ctx.joint_pairs[0][1].values
        if "kn_max" not in cand.effect:     # kn's range from the study's own levels
            kn_max = softening_kn_max(model_c, spec_c, cand.at, joint_base, sessions)
            if kn_max:
                cand.effect = {**cand.effect, "kn_max": kn_max}
                spec_c = apply_effects(ctx.spec, [cand.effect])
                model_c = build(spec_c)
        starts = [{**ctx.base_start, **guess},
                  *({**joint_base, **s} for s in softening_starts(
                      model_c, spec_c, cand.at, joint_base, sessions))]
        pairs = refit(ctx.cfg, ctx.spectra, model_c, {"*": best_start(ctx.cfg, ctx.spectra, model_c, starts)},
                      per="joint", seed=ctx.seed, chi2=True)
        if score_fits(pairs).ssr > ctx.joint_ref.ssr:
            # the candidate nests the joint baseline (kn = 0): it is never left worse than
            # that, as from a start in the stored baseline's basin where the reference
            # left a degenerate one (lateral study 0: softening at k1 at ΔBIC +142)
            null = refit(ctx.cfg, ctx.spectra, model_c,
                         {"*": {**joint_base, f"kn_{cand.at}": 0.0}}, per="joint",
                         seed=ctx.seed, chi2=True)
            pairs = min(pairs, null, key=lambda p: score_fits(p).ssr)
        reference, value_before = ctx.joint_ref, ctx.joint_value
    else:
        pairs = _best_of_variants(ctx, cand, model_c, explore, wide)
        reference, value_before = ctx.reference, float(sum(f.value for f in ctx.baseline))
    if cand.pairs:         # keep each unit's better fit of the two stages
        old = {f.unit: (p, f) for p, f in cand.pairs}
        pairs = [(p, f) if not preferred(ctx, cand, old[f.unit][1], f) else old[f.unit]
                 for p, f in pairs]
    cand.pairs = pairs
    s = score_fits(pairs)
    cand.delta_bic = s.bic - reference.bic
    cand.value_before = value_before
    cand.params = added_means(ctx.model, model_c, pairs)


def _best_of_variants(ctx: _Context, cand: Candidate, model_c, explore: bool,
                      wide: bool = True) -> list[tuple]:
    """Chi-square fits of each unit from warm starts; each unit's best.

    The first start is the baseline's values (refitted by chi-square) with the failure's
    guess. With ``explore`` every variant of the guesses (:func:`variants`) is also
    tried, from the baseline's values and from the model's own defaults: a baseline that
    absorbed the missing effect into its parameters can be a poor place to start from.
    Where no start gives a physical fit (``judge.implausible``) and ``wide``, the default
    global strategy (multistart over the candidate's whole box) is run from the first
    start.
    """
    specs = [apply_effects(ctx.spec, [v]) for v in variants(cand, ctx.band, ctx.failures)]
    specs = specs if explore else specs[:1]
    out = []
    units = plan(ctx.cfg, ctx.spectra, model_c, per=ctx.per,
                 objective=SEARCH_OBJECTIVE,
                 weights="inverse_variance")
    for i, (unit, problem) in enumerate(units):
        fitted = ctx.reference_fits[unit].values
        starts = []
        for sp in specs:
            defaults = {n: p.value for n, p in sp.parameters.items()}
            starts.append(clipped_start(model_c, {**defaults, **fitted}))
            if explore:
                starts.append(clipped_start(model_c, defaults))
        rng = np.random.default_rng(np.random.SeedSequence(ctx.seed, spawn_key=(i,)))
        best = None
        for start in starts:
            x = np.array([start[n] for n in problem.names])
            fit = run_fit(problem, optimizer="gradient", options={"x_start": x, **SEARCH_OPTIONS},
                          seed=ctx.seed, rng=rng, unit=unit)
            if best is None or preferred(ctx, cand, fit, best[1]):
                best = (problem, fit)
        if explore and wide and implausible_fit(ctx, cand, best[1]):
            # no start gave a physical fit: the default global strategy over the box
            wide = dict(plan(ctx.cfg, ctx.spectra, model_c, per=ctx.per,
                             starts={unit: starts[0]}, objective=SEARCH_OBJECTIVE,
                             weights="inverse_variance"))[unit]
            fit = run_fit(wide, optimizer=DEFAULT_OPTIMIZER, options={}, seed=ctx.seed,
                          rng=rng, unit=unit)
            if preferred(ctx, cand, fit, best[1]):
                best = (problem, fit)
        out.append(best)
    return out


def _polish(ctx: _Context, cand: Candidate, converge: bool) -> None:
    """The fits stored for a candidate and its ``value_after`` (the study's objective).

    A candidate that passes the fixed bar is refitted by the study's own objective to
    convergence from its chi-square solution: that fit is the one the user may accept.
    The others keep their chi-square fits (``SEARCH_OBJECTIVE``, inverse-variance
    weights: what they were judged by), and both values are the study's objective on
    the same footing: ``value_after`` at those fits, ``value_before`` at the baseline's
    chi-square fit (:func:`.search.study_value`)."""
    model_c = build(apply_effects(ctx.spec, [cand.effect]))
    per = "joint" if cand.joint else ctx.per
    cfg = fixed_cfg(ctx.cfg, cand.shared) if cand.shared else ctx.cfg
    if not converge:
        cand.fits = [f for _, f in cand.pairs]
        cand.value_after = study_value(cfg, ctx.raw_spectra, model_c, per, cand.fits)
        if cand.joint not in ctx.chi2_values:
            reference = ctx.joint_pairs if cand.joint else ctx.reference_pairs
            ctx.chi2_values[cand.joint] = study_value(ctx.cfg, ctx.raw_spectra, ctx.model, per,
                                                      [f for _, f in reference])
        cand.value_before = ctx.chi2_values[cand.joint]
        return
    starts = {f.unit: f.values for _, f in cand.pairs}
    effects = (*ctx.base_effects, cand.effect)
    fits = [f for _, f in refit(cfg, ctx.raw_spectra, model_c, starts, per=per,
                                seed=ctx.seed, effects=effects)]
    cand.fits = fits
    cand.value_after = float(sum(f.value for f in fits))


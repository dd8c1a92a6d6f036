"""A diagnosis's candidates refined after the first search (:mod:`.run`): each shared by
every session where that could pay (:func:`share`), the best refitted by the global
strategy (:func:`globally`), the baseline they are measured from made the lowest one
reachable from where they went (:func:`rebase`), and each under the bar judged against
the estimates with its own window blurring taken out (:func:`own_blur`).

``ctx`` is the diagnosis's context (``run._Context``): config, spectra, the baseline's
model and its chi-square fit (``reference``), the search's seed and band.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..config import DEFAULT_OPTIMIZER
from ..effects import apply_effects
from ..fit.metrics import SIGNIFICANT_DBIC
from ..fit.plan import plan
from ..fit.record import FitRecord
from ..fit.runner import run_fit
from ..fit.verdict import FLOOR_SIGMAS
from ..models.mechanism import build
from .judge import AMBIGUOUS_DBIC, at_floor, implausible, reached
from .search import (Candidate, added_means, better_reference, clipped_start,
                     judged_reference, score_fits, SEARCH_OBJECTIVE)
from .shared import fixed_cfg, shared_by_chi2, worth_sharing

GLOBAL = 4       # candidates refitted by the default global strategy, at most


def globally(ctx, cands: list[Candidate]) -> None:
    """While the best plausible candidate leaves some unit above its noise floor, refit
    the best candidate not yet refitted that passes the fixed bar (of an effect not yet
    refitted, and plausible, where there is one) by the default global strategy
    (multistart over the box, each unit not at its floor), at most ``GLOBAL``.

    The search's fits are local, from the baseline's optimum, and a baseline that
    absorbed the missing effect into its own parameters can hold the right candidate in
    another basin: a loss factor fitted locally gained ΔBIC -78 where its global fit
    reaches the noise floor in every session, and a mass at the base (-224, above the
    floor) was named instead. A candidate that explains the data to the noise floor
    leaves nothing for another to gain but parameters, so the search stops there; and a
    refit is abandoned as soon as it cannot matter (:func:`global_refit`'s ``bar``)."""
    tried: set[int] = set()
    effects: set[str] = set()
    for _ in range(GLOBAL):
        ranked = sorted(cands, key=lambda c: c.delta_bic)
        plausible = [c for c in ranked if not implausible_fit(ctx, c)]
        if plausible and at_floor(plausible[0]):
            return
        # an effect not yet refitted before another place of one that was (the places
        # of an effect were explored alike, and four refits of one attached mass say
        # nothing of a loss factor held in another basin), a plausible one first
        todo = sorted((c for c in ranked if id(c) not in tried
                       and c.delta_bic < SIGNIFICANT_DBIC),
                      key=lambda c: (c.name in effects, implausible_fit(ctx, c), c.delta_bic))
        if not todo:
            return
        cand = todo[0]
        tried.add(id(cand))
        effects.add(cand.name)
        best = plausible[0].delta_bic if plausible else math.inf
        global_refit(ctx, cand, bar=min(cand.delta_bic, best + AMBIGUOUS_DBIC))


def global_refit(ctx, cand: Candidate, bar: float = math.inf) -> None:
    """A candidate's units not at their noise floor refitted by the default strategy
    (own parameters, a shared candidate's shared ones too, from their current values),
    each kept where preferred; rescored per session and shared again where that could
    pay (:func:`share`), and kept if its ΔBIC fell.

    The refit matters only if it can bring the candidate's ΔBIC under ``bar`` (its own,
    or within AMBIGUOUS_DBIC of the best plausible candidate: a rival that ends above it
    changes neither the top suggestion nor its rivals). After each unit the lowest ΔBIC
    still reachable is bounded (:func:`reachable`: the units left at the bottom of their
    floor's range) and the refit abandoned, the candidate as it was, once that bound is
    not under ``bar``. On the sample lateral study the top (shared, one session of six
    at chi²/ν 1.46, 3.3 sd above its floor) was refitted in every session and three
    rivals 1 700-2 700 BIC behind it too: 80 s of the diagnosis's 150, for nothing."""
    model_c = build(apply_effects(ctx.spec, [cand.effect]))
    per = "joint" if cand.joint else ctx.per
    current = {f.unit: f for _, f in cand.pairs}
    starts = {u: clipped_start(model_c, {**f.values, **cand.shared}) for u, f in current.items()}
    pairs = []
    for i, (unit, problem) in enumerate(plan(ctx.cfg, ctx.spectra, model_c, per=per,
                                             starts=starts, objective=SEARCH_OBJECTIVE,
                                             weights="inverse_variance")):
        old = current[unit]
        if reached(old):
            pairs.append((problem, old))
            continue
        rng = np.random.default_rng(np.random.SeedSequence(ctx.seed, spawn_key=(17, i)))
        new = run_fit(problem, optimizer=DEFAULT_OPTIMIZER, options={}, seed=ctx.seed,
                      rng=rng, unit=unit)
        pairs.append((problem, new if preferred(ctx, cand, new, old) else old))
        if i + 1 < len(current) and not reachable(ctx, cand, pairs) < bar:
            return
    if all(f is current[f.unit] for _, f in pairs):
        return                              # no unit moved
    reference = ctx.joint_ref if cand.joint else ctx.reference
    trial = replace(cand, pairs=pairs, shared={},
                    delta_bic=score_fits(pairs).bic - reference.bic,
                    params=added_means(ctx.model, model_c, pairs))
    share(ctx, trial, SIGNIFICANT_DBIC)
    if trial.delta_bic < cand.delta_bic:
        cand.displaced = (cand.pairs, cand.shared)
        cand.pairs, cand.shared = trial.pairs, trial.shared
        cand.delta_bic, cand.params = trial.delta_bic, trial.params


def reachable(ctx, cand: Candidate, pairs: list) -> float:
    """The lowest ΔBIC a candidate can reach with its fits ``pairs`` of some units
    ([(problem, FitRecord)]) and any fit of the others (a lower bound): each unit left
    at the bottom of its noise floor's range, chi²/ν = 1 - FLOOR_SIGMAS sd
    (``fit.verdict.noise_floor``), with no more parameters than the baseline's."""
    reference = ctx.joint_pairs if cand.joint else ctx.reference_pairs
    ref = ctx.joint_ref if cand.joint else ctx.reference
    ssr = score_fits(pairs).ssr
    done = {f.unit for _, f in pairs}
    ssr += sum(floor_ssr(score_fits([pair])) for pair in reference
               if pair[1].unit not in done)
    return replace(ref, ssr=ssr).bic - ref.bic


def floor_ssr(s) -> float:
    """The bottom of a unit's noise floor's range (``s``: the Score of its fit): the
    SSR at chi²/ν = 1 - FLOOR_SIGMAS sd, with the fit's own parameter count."""
    n_eff = s.n if math.isnan(s.n_eff) else s.n_eff
    return max(s.n - s.p - FLOOR_SIGMAS * math.sqrt(2.0 / n_eff) * s.n, 0.0)


def rebase(ctx, cands: list[Candidate]) -> None:
    """The baseline's chi-square fit made the lowest one reachable from the base values of
    every candidate under the bar (:func:`.search.better_reference`), every ΔBIC moved
    by what that gained."""
    for joint in (False, True):
        group = [c.pairs for c in cands if c.joint == joint and c.delta_bic < SIGNIFICANT_DBIC]
        old_pairs = ctx.joint_pairs if joint else ctx.reference_pairs
        if not group or old_pairs is None:
            continue
        pairs = better_reference(ctx.cfg, ctx.spectra, ctx.model, old_pairs, group,
                                 per="joint" if joint else ctx.per, seed=ctx.seed)
        new, old = score_fits(pairs), ctx.joint_ref if joint else ctx.reference
        if not new.bic < old.bic:
            continue
        for c in cands:
            c.delta_bic -= (new.bic - old.bic) if c.joint == joint else 0.0
        if joint:
            ctx.joint_ref, ctx.joint_pairs = new, pairs
        else:
            ctx.reference, ctx.reference_pairs = new, pairs
            ctx.reference_fits = {f.unit: f for _, f in pairs}


def own_blur(ctx, cands: list[Candidate]) -> None:
    """Each candidate under the bar judged as the baseline is: against what the estimator
    makes of the candidate itself, its own window blurring taken out of the estimates
    and the candidate refitted there by chi-square from its fits, as the baseline is
    (:func:`.search.judged_reference`).

    The search judges every candidate against the baseline's blurring (one set of judged
    estimates, cheap). Where a missing effect moves or sharpens a peak that blurring is
    not the candidate's, and the difference is evidence wrongly placed: the candidate's
    own is the model's expected estimate, to first order, for the same raw estimates.
    Their reference is the baseline judged so too, from its fit after :func:`rebase`
    (which may have moved it far from the fit whose blurring the search took out); the
    candidates above the bar keep their ΔBIC on the search's footing. Each score is
    the exact one at the fitted point (``judged_reference``'s ``exact``), and the best
    plausible per-session candidate is refitted in each session from the other sessions'
    fits too (:func:`other_sessions`), then each other per-session candidate
    that could still come within AMBIGUOUS_DBIC of the best plausible one
    (:func:`rivals_from_other_sessions`). Where a global refit displaced a candidate's
    fits (``Candidate.displaced``), both are judged so and the lower BIC kept: lateral
    study 55's attached mass at m1 (2.28 kg at 14.8 Hz), found so in two sessions of
    three and shared at 14.8 Hz, was moved by the global refit to 12.6 kg at 5.3 Hz
    (ΔBIC -2499 against -2407 on the search's footing); judged exactly the 14.8 Hz fit
    is 112 lower."""
    below = [c for c in cands if c.delta_bic < SIGNIFICANT_DBIC]
    leader = min((c for c in below if not (c.joint or c.shared or implausible_fit(ctx, c))),
                 key=lambda c: c.delta_bic, default=None)
    references = {}
    for joint in {c.joint for c in below}:
        old = ctx.joint_pairs if joint else ctx.reference_pairs
        _, pairs = judged_reference(ctx.cfg, ctx.raw_spectra, ctx.model,
                                    {f.unit: f.values for _, f in old},
                                    per="joint" if joint else ctx.per, seed=ctx.seed,
                                    exact=True)
        references[joint] = score_fits(pairs)
    for cand in below:
        model_c = build(apply_effects(ctx.spec, [cand.effect]))
        # the fit a global refit displaced is judged too: the search's footing (the
        # baseline's blurring) can prefer the wrong basin of a sharp resonance
        versions = [_judged(ctx, cand, model_c, pairs, shared, cand is leader)
                    for pairs, shared in [(cand.pairs, cand.shared),
                                          *([cand.displaced] if cand.displaced else [])]]
        cand.pairs, cand.shared = min(versions, key=lambda v: score_fits(v[0], len(v[1])).bic)
        cand.delta_bic = (score_fits(cand.pairs, len(cand.shared)).bic
                          - references[cand.joint].bic)
        cand.params = cand.shared or added_means(ctx.model, model_c, cand.pairs)
    if False in references:
        rivals_from_other_sessions(ctx, below, leader, references[False])


def _judged(ctx, cand: Candidate, model_c, pairs: list, shared: dict, leader: bool
            ) -> tuple[list, dict]:
    """One version of a candidate (its fits ``pairs``, its ``shared`` values) judged as
    :func:`own_blur` judges: (the judged pairs, the shared values refitted there)."""
    cfg = fixed_cfg(ctx.cfg, shared) if shared else ctx.cfg
    spectra, judged = judged_reference(cfg, ctx.raw_spectra, model_c,
                                       {f.unit: f.values for _, f in pairs},
                                       per="joint" if cand.joint else ctx.per,
                                       seed=ctx.seed, exact=True)
    if leader and not shared:
        judged = other_sessions(ctx, model_c, judged)
    if shared:                  # its shared values refitted there too, as share fits them
        refitted, values, edges = shared_by_chi2(
            ctx.cfg, spectra, model_c, {f.unit: {**f.values, **shared} for _, f in judged},
            list(shared), per=ctx.per, seed=ctx.seed)
        if edges == 0:
            judged, shared = refitted, values
    return judged, shared


def rivals_from_other_sessions(ctx, cands: list[Candidate], leader, reference) -> None:
    """Each per-session candidate (judged as :func:`own_blur` judges, against
    ``reference``) refitted from the other sessions' fits (:func:`other_sessions`)
    where that could bring it within AMBIGUOUS_DBIC of the best plausible candidate: with
    every unit at the lower of its chi-square and the bottom of its noise floor's range
    (:func:`floor_ssr`), a lower bound of what a refit can reach. Best first, the bar
    falling as they improve.

    Which place is the question the top suggestion answers, and a rival held in another
    basin in some sessions loses it unheard: a link at m2 (3000 N/m, 150 N s/m) found in
    one session of three and left 5-6 times higher in chi-square in the other two ranked
    95 BIC units behind a link at m1 (the leader); refitted so it is 344 ahead."""
    for cand in sorted((c for c in cands if not (c.joint or c.shared or c is leader)),
                       key=lambda c: c.delta_bic):
        best = min((c.delta_bic for c in cands if not implausible_fit(ctx, c)),
                   default=math.inf)
        units = [score_fits([p]) for p in cand.pairs]
        bound = replace(score_fits(cand.pairs),
                        ssr=sum(min(u.ssr, floor_ssr(u)) for u in units)).bic - reference.bic
        if not bound < best + AMBIGUOUS_DBIC:
            continue
        model_c = build(apply_effects(ctx.spec, [cand.effect]))
        pairs = other_sessions(ctx, model_c, cand.pairs)
        if any(new[1] is not old[1] for new, old in zip(pairs, cand.pairs)):
            cand.pairs = pairs
            cand.delta_bic = score_fits(pairs).bic - reference.bic
            cand.params = added_means(ctx.model, model_c, pairs)


def other_sessions(ctx, model_c, pairs: list) -> list:
    """Each unit of a per-session candidate ([(problem, FitRecord)], judged as
    :func:`own_blur` judges) also refitted from every other unit's fitted values; the
    lowest chi-square kept per unit. One effect in every session of one subject: a fit
    can stop in another basin in some sessions only (lateral study 55 on the machine
    where it showed, an attached mass at m1 at 14.8 Hz: 14.9 Hz in one session, 5.3 Hz
    in two, where the first session's effect values reach 14.7-14.8 Hz and a chi-square
    27 and 43 lower). The donor's whole fit, not its effect's values beside the unit's
    own body: a body that absorbed the missing effect holds the effect in its basin (a
    link at m2, 3000 N/m, 150 N s/m, found in one session of three: from its effect's
    values the other two stayed at 3 750 N/m, 370 N s/m, from its whole fit they reach
    3 006 and 148)."""
    best = {f.unit: (p, f) for p, f in pairs}
    for _, donor in pairs if len(pairs) > 1 else []:
        starts = {f.unit: dict(donor.values) for _, f in pairs}
        # the donor's own session is not refitted (its start is its fit); a mean unit
        # (a magnitude) is not a session: every unit then
        others = ([s for s in ctx.cfg.sessions if s.id != donor.unit]
                  if ctx.per == "session" else None)
        _, alt = judged_reference(ctx.cfg, ctx.raw_spectra, model_c, starts, per=ctx.per,
                                  seed=ctx.seed, exact=True, sessions=others)
        for problem, fit in alt:
            if fit.unit != donor.unit and fit.value < best[fit.unit][1].value:
                best[fit.unit] = (problem, fit)
    return [best[f.unit] for _, f in pairs]


def share(ctx, cand: Candidate, below: float) -> None:
    """Refit a per-session candidate with its effect shared by every session
    (:mod:`.shared`) where that could bring its ΔBIC under ``below``
    (:func:`.shared.worth_sharing`), and keep it if its BIC is lower (and no shared value
    sits on a bound of its range)."""
    if cand.joint or ctx.per != "session" or len(cand.pairs) < 2:
        return
    added = [n for n in cand.pairs[0][0].names if n not in ctx.model.param_names]
    ref = ctx.reference
    n_eff = ref.n if math.isnan(ref.n_eff) else ref.n_eff
    if not worth_sharing(cand.delta_bic, len(cand.pairs), len(added), n_eff, below):
        return
    model_c = build(apply_effects(ctx.spec, [cand.effect]))
    pairs, values, edges = shared_by_chi2(ctx.cfg, ctx.spectra, model_c,
                                          {f.unit: f.values for _, f in cand.pairs}, added,
                                          per=ctx.per, seed=ctx.seed)
    delta = score_fits(pairs, len(values)).bic - ctx.reference.bic
    if edges == 0 and delta < cand.delta_bic:
        cand.pairs, cand.shared, cand.delta_bic, cand.params = pairs, values, delta, values


def implausible_fit(ctx, cand: Candidate, fit: FitRecord | None = None) -> bool:
    """Whether a fit of a candidate (default: every unit's current one) is not physical."""
    fits = [fit] if fit is not None else [f for _, f in cand.pairs]
    return implausible(cand.name, cand.at, fits, ctx.spec, ctx.base_start,
                       ctx.band) is not None


def preferred(ctx, cand: Candidate, a: FitRecord, b: FitRecord) -> bool:
    """Whether fit ``a`` of a candidate is better than ``b``: a physical one (``judge``)
    before one that is not, then the lower chi-square. A search that lands an effect at
    the edge of its range or a 36 kg "attached mass" must not hide the physical fit of
    the same effect that another start found."""
    return ((implausible_fit(ctx, cand, a), a.value) < (implausible_fit(ctx, cand, b), b.value))

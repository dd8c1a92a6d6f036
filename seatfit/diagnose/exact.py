"""Close rivals judged on the exact footing: the model's own expected Welch estimate
fitted to the raw estimates.

Every other stage of a diagnosis judges a candidate against estimates with a model's
window blurring taken out (``fit.budget.without_blur``), the blurring of a fit nearby
(:func:`.refine.own_blur`). That is exact at the fitted point and right to first order
near it. It is not right along a flat valley between two basins of a sharp resonance,
where the blurring changes as the fit moves: a basin the first-order footing prefers can
be the worse one for the estimator.

Lateral study 27 of the randomised benchmark (an attached mass at m2, 3.2 kg at 4.45 Hz)
showed it. The search put an attached mass at m3, shared, at ΔBIC -149.8, and the right
place at -142.8, one session left at 1.5 Hz. That made m2 "dominated" (more than
AMBIGUOUS_DBIC behind). Refitted here, each session from every session's fit, m2 scores
-150.9 and m3 -115.7.

So where two or more credible candidates (plausible, holding out, under the fixed bar;
not the joint softening fits) come within ``EXACT_MARGIN`` of the best of them, each is
refitted per unit by chi-square with the model's expected estimate compared with the raw
one at every evaluation (``FitProblem``'s ``expected_window``). Each unit starts from
every unit's fit of that candidate (a session's own fit can sit in the wrong basin), and
its lowest chi-square is kept. A shared candidate keeps its shared values, held, and
counts them once. The baseline is refitted the same way from its reference fits, and each
rival's ΔBIC becomes the one on this footing (``Candidate.footing``).

It costs 33 model evaluations a line (``spectral.resolution.FIT_STEP_LINES``), so it runs
only where the ranking is in question; where the top leads by ``EXACT_MARGIN`` or more,
nothing runs.
"""

from __future__ import annotations

from ..effects import apply_effects
from ..fit.metrics import SIGNIFICANT_DBIC
from ..models.mechanism import build
from .judge import AMBIGUOUS_DBIC
from .refine import implausible_fit
from .search import (SEARCH_OBJECTIVE, SEARCH_OPTIONS, Candidate, added_means, refit,
                     score_fits)
from .shared import fit_shared

# the rivals whose order the first-order footing could have got wrong: up to twice the
# gap at which both are named (AMBIGUOUS_DBIC); lateral study 27's was 7.0
EXACT_MARGIN = 2 * AMBIGUOUS_DBIC


def close_rivals(cands: list[Candidate]) -> list[Candidate]:
    """The credible candidates within ``EXACT_MARGIN`` of the best credible one, where
    there are two or more of them (else none)."""
    credible = [c for c in cands if not c.joint and c.implausible is None
                and c.holds_out is not False and c.delta_bic < SIGNIFICANT_DBIC]
    if len(credible) < 2:
        return []
    best = min(c.delta_bic for c in credible)
    close = [c for c in credible if c.delta_bic - best < EXACT_MARGIN]
    return close if len(close) > 1 else []


def exact_rivals(ctx, cands: list[Candidate]) -> None:
    """Each of :func:`close_rivals` rescored on the exact footing (module docstring), its
    fits replaced by the version that scored best there; until no candidate not yet so
    rescored comes within the margin of the best."""
    reference = None
    while todo := [c for c in close_rivals(cands) if c.footing != "exact"]:
        if reference is None:
            reference = score_fits(per_unit(ctx, ctx.model,
                                            [f for _, f in ctx.reference_pairs]))
        for cand in todo:
            cand.pairs, cand.shared = _best_version(ctx, cand)
            model_c = cand.pairs[0][0].model
            cand.delta_bic = score_fits(cand.pairs, len(cand.shared)).bic - reference.bic
            cand.params = cand.shared or added_means(ctx.model, model_c, cand.pairs)
            cand.footing = "exact"


def _best_version(ctx, cand: Candidate) -> tuple[list, dict]:
    """(pairs, shared values) of the candidate on the exact footing: per unit, and where
    there are several sessions also with its effect shared by all of them (as
    :func:`.refine.share` shares it); the lower BIC of the two (a shared fit with a
    value on a bound of its range, or not physical, is not kept)."""
    model_c = build(apply_effects(ctx.spec, [cand.effect]))
    pairs = per_unit(ctx, model_c, [f for _, f in cand.pairs], cand)
    versions = [(pairs, {})]
    added = [n for n in pairs[0][0].names if n not in ctx.model.param_names]
    if ctx.per == "session" and len(pairs) > 1 and added:
        shared_pairs, values, edges = fit_shared(
            ctx.cfg, ctx.raw_spectra, model_c, {f.unit: f.values for _, f in pairs}, added,
            per=ctx.per, seed=ctx.seed, objective=SEARCH_OBJECTIVE,
            weights="inverse_variance", options=SEARCH_OPTIONS, expected=True)
        if edges == 0 and not any(implausible_fit(ctx, cand, f) for _, f in shared_pairs):
            versions.append((shared_pairs, values))
    return min(versions, key=lambda v: score_fits(v[0], len(v[1])).bic)


def per_unit(ctx, model, fits: list, cand: Candidate | None = None) -> list[tuple]:
    """[(problem, FitRecord)] of ``model``'s units refitted by chi-square on the exact
    footing, each from every one of ``fits`` (one per unit), and the best kept: a
    physical fit of ``cand`` before one that is not, then the lower chi-square."""
    def rank(fit):
        return (cand is not None and implausible_fit(ctx, cand, fit), fit.value)
    best = {}
    for donor in fits:
        starts = {f.unit: donor.values for f in fits}
        for problem, fit in refit(ctx.cfg, ctx.raw_spectra, model, starts, per=ctx.per,
                                  seed=ctx.seed, chi2=True, expected=True):
            if fit.unit not in best or rank(fit) < rank(best[fit.unit][1]):
                best[fit.unit] = (problem, fit)
    return [best[f.unit] for f in fits]

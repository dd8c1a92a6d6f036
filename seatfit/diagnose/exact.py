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
AMBIGUOUS_DBIC behind). Refitted here, each session from every session's fit and
then shared, m2 scores -163.8 (2.93 kg at 4.49 Hz) and m3 -132.0.

So where two or more credible candidates (plausible, holding out, under the fixed bar;
not the joint softening fits) come within ``EXACT_MARGIN`` of the best of them, each is
refitted by chi-square with the model's expected estimate compared with the raw one at
every evaluation (``FitProblem``'s ``expected_windows``: each Welch estimate; an FRF
read from a file as it is). Each unit starts from every unit's fit of that candidate (a
session's own fit can sit in the wrong basin), and its best is kept; the effect is then
also shared by every session (as ``refine.share`` shares it), and the lower BIC of the
two versions kept. The baseline is refitted the same way from its reference fits, and
each rival's ΔBIC becomes the one on this footing (``Candidate.footing``), its fits
those of the version kept.

It costs 33 model evaluations a line (``spectral.resolution.FIT_STEP_LINES``), so it runs
only where the ranking is in question; where the top leads by ``EXACT_MARGIN`` or more,
nothing runs.
"""

from __future__ import annotations

from ..effects import apply_effects
from ..fit.metrics import SIGNIFICANT_DBIC
from ..models.mechanism import build
from .judge import AMBIGUOUS_DBIC, implausible
from .refine import implausible_fit
from .search import Candidate, added_means, refit, score_fits
from .shared import shared_by_chi2

# the rivals whose order the first-order footing could have got wrong: up to twice the
# gap at which both are named (AMBIGUOUS_DBIC); lateral study 27's was 7.0
EXACT_MARGIN = 2 * AMBIGUOUS_DBIC


def credible(cands: list[Candidate]) -> list[Candidate]:
    """The candidates the exact footing may rank: plausible, holding out, under the fixed
    bar; not the joint softening fits (their baseline is the joint one)."""
    return [c for c in cands if not c.joint and c.implausible is None
            and c.holds_out is not False and c.delta_bic < SIGNIFICANT_DBIC]


def close_rivals(cands: list[Candidate]) -> list[Candidate]:
    """The credible candidates within ``EXACT_MARGIN`` of the best credible one, where
    there are two or more of them (else none)."""
    rivals = credible(cands)
    best = min((c.delta_bic for c in rivals), default=0.0)
    close = [c for c in rivals if c.delta_bic - best < EXACT_MARGIN]
    return close if len(close) > 1 else []


def exact_rivals(ctx, cands: list[Candidate]) -> None:
    """Each of :func:`close_rivals` rescored on the exact footing (module docstring), its
    fits replaced by the version that scored best there; then every other credible
    candidate whose ΔBIC (on the judged footing) is within ``EXACT_MARGIN`` of the best
    credible rescored one, until none is left. The exact baseline can sit far lower than the
    judged one (fore-aft study 27: the links at m2 and m3 fell from -1142 to -1022, an
    attached mass at m2 stood at -1057 judged), so a ΔBIC of one footing is never
    ranked against one of the other where it could matter."""
    todo = close_rivals(cands)
    if not todo:
        return
    reference = score_fits(per_unit(ctx, ctx.model, [f for _, f in ctx.reference_pairs]))
    while todo:
        for cand in todo:
            cand.pairs, cand.shared = _best_version(ctx, cand)
            model_c = cand.pairs[0][0].model
            cand.delta_bic = score_fits(cand.pairs, len(cand.shared)).bic - reference.bic
            cand.params = cand.shared or added_means(ctx.model, model_c, cand.pairs)
            cand.implausible = implausible(cand.name, cand.at, [f for _, f in cand.pairs],
                                           ctx.spec, ctx.base_start, ctx.band)
            cand.footing = "exact"
        rescored = [c.delta_bic for c in credible(cands) if c.footing == "exact"]
        todo = [c for c in credible(cands) if rescored and c.footing != "exact"
                and c.delta_bic < min(rescored) + EXACT_MARGIN]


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
        shared_pairs, values, edges = shared_by_chi2(
            ctx.cfg, ctx.raw_spectra, model_c, {f.unit: f.values for _, f in pairs}, added,
            per=ctx.per, seed=ctx.seed, expected=True)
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

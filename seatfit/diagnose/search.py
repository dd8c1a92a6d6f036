"""Which physical effect is missing: candidates (:mod:`.candidates`) refitted and scored.

Every candidate (an effect of the catalog at a sensible place, with first guesses from
the failures) is refitted from the baseline's own values (warm start) and scored on the
same data by BIC with Gaussian residuals scaled by the random error:

    r = (H_meas - H_model) / (e |H_meas|)   (real and imaginary parts; N numbers)
    BIC = N' ln(SSR / N) + p ln N'          (p: all varying parameters of all units)

with N' the independent residuals among the N (adjacent Welch lines are correlated;
:func:`seatfit.fit.verdict.independent_count`).

Where sessions at several magnitudes exist the improvement must also hold out of sample:
the baseline and the candidate are fitted jointly on all but one magnitude and score the
held-out one without refitting. A suggestion is ``significant`` when its BIC falls by
more than 10 and (where it can be checked) the held-out error falls for every held-out
magnitude.

A per-session candidate that could pay for itself only once (its parameters counted once,
not per session) is also fitted with its parameters shared by every session
(:mod:`.shared`), and the lower BIC of the two is kept.

``softening`` explains a trend across magnitudes, which per-session fits absorb into
their own stiffnesses; it is therefore fitted jointly over all sessions (k0 and kn
shared) and compared with a joint refit of the baseline.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..fit.budget import without_blur
from ..fit.plan import plan
from ..fit.record import FitRecord
from ..fit.runner import run_fit
from ..fit.verdict import independent_count, scaled_residuals

# The chi-square objective candidates are fitted and scored by: complex residuals, whatever
# the study's own objective. Every estimate measures the phase, and an effect that shows
# in it (a channel delay) must count even when the study fits moduli.
SEARCH_OBJECTIVE = "qe_complex"
# ... and the gradient's tolerance for those fits: they are compared by ΔBIC, read to 0.1,
# and a relative change of 1e-8 of a chi-square of N ~ 1e2-1e4 is below 1e-4 of it (the
# study's own fits keep the stricter default; a change within it of the demo's ΔBICs)
SEARCH_OPTIONS = {"ftol": 1e-8}


@dataclass
class Score:
    ssr: float
    n: int
    p: int
    objective: float
    n_eff: float = math.nan            # independent residuals (NaN: all n of them)

    @property
    def bic(self) -> float:
        n_eff = self.n if math.isnan(self.n_eff) else self.n_eff
        return n_eff * math.log(max(self.ssr, 1e-300) / self.n) + self.p * math.log(n_eff)


@dataclass
class Candidate:
    effect: dict                       # {"effect": name, "at": ..., guesses}
    joint: bool = False                # fitted jointly over all sessions (softening)
    fits: list[FitRecord] = field(default_factory=list)   # polished by the study's objective
    delta_bic: float = math.inf        # against the baseline (or the joint baseline)
    value_before: float = math.nan     # the study's objective without / with the effect
    value_after: float = math.nan
    holds_out: bool | None = None
    effect_size: float = math.nan      # judge.effect_size: band rms change, in sigma
    implausible: str | None = None     # why the fitted effect is not physical
    ambiguous: str | None = None       # the close rival(s), and what would separate them
    dominated: str | None = None       # the credible rival the data strongly prefer
    params: dict = field(default_factory=dict)
    pairs: list = field(default_factory=list)   # [(problem, fit)] per unit
    shared: dict = field(default_factory=dict)  # effect values every session shares
                                                # (.shared), held fixed in ``fits``
    displaced: tuple | None = None     # (pairs, shared) a global refit replaced: judged
                                       # again beside it (refine.own_blur)
    footing: str = "judged"            # what delta_bic was judged on: the estimates with
                                       # a model's blurring taken out, or "exact" (.exact)

    @property
    def name(self) -> str:
        return self.effect["effect"]

    @property
    def at(self) -> str:
        return str(self.effect.get("at", "base"))


def fit_values(problem, fit: FitRecord) -> np.ndarray:
    """A fit's values of ``problem``'s varying parameters, in its order."""
    return np.array([fit.params[n].value for n in problem.names])


def score_fits(pairs, shared: int = 0) -> Score:
    """Chi-square score of [(problem, FitRecord)] (value: the fits' objective sum);
    ``shared``: parameters held fixed in every unit's problem but fitted across them
    (:mod:`.shared`), counted once."""
    s = score([(p, fit_values(p, f), f.value) for p, f in pairs])
    s.p += shared
    return s


def score(pairs) -> Score:
    """Score of a set of fitted units: [(problem, x, objective value)]."""
    parts = [scaled_residuals(p, x) for p, x, _ in pairs]
    r = np.concatenate(parts)
    return Score(float(r @ r), r.size, sum(len(p.names) for p, _, _ in pairs),
                 float(sum(v for _, _, v in pairs)),
                 sum(independent_count(p, part.size) for (p, _, _), part in zip(pairs, parts)))


def to_explore(ranked: list[Candidate], n_best: int) -> list[Candidate]:
    """The candidates to refit from many starts after the first ranking (``ranked``, best
    first): the ``n_best`` best, and the best place of every other effect.

    A first guess can land an effect in a wrong basin at every place (an attached mass
    tried from a failure at the band's top edge, with a true resonance at 2 Hz), and an
    effect never explored is never found, however many places it is tried at. Exploring
    one place of each effect costs the number of effects, not of places; its fitted
    values then start the other places (``run._transfer``)."""
    out = list(ranked[:n_best])
    for cand in ranked[n_best:]:
        if all(c.name != cand.name for c in out):
            out.append(cand)
    return out


# -- fitting ----------------------------------------------------------------------------

def clipped_start(model, values: dict) -> dict:
    """Warm-start values that the model has, moved just inside its bounds."""
    out = {}
    for name, v in values.items():
        if name in model.param_names:
            lo, hi = model.spec.parameters[name].bounds
            out[name] = float(min(max(v, lo), hi))
    return out


def refit(cfg, spectra, model, starts: dict[str, dict], *, per=None, sessions=None,
          optimizer="gradient", seed=1, effects=(), chi2: bool = False,
          options: dict | None = None, expected: bool = False) -> list[tuple]:
    """Fit each unit of ``model`` from its warm start: [(problem, FitRecord)].

    ``chi2`` fits by the search objective (inverse-variance weights, SEARCH_OPTIONS)
    instead of the study's own; ``options`` are the optimiser's (e.g. ``maxiter``);
    ``expected``: the model's expected Welch estimate fitted (``fit.plan.plan``).
    """
    starts = {unit: clipped_start(model, values) for unit, values in starts.items()}
    extra = {"objective": SEARCH_OBJECTIVE, "weights": "inverse_variance"} if chi2 else {}
    options = {**(SEARCH_OPTIONS if chi2 else {}), **(options or {})}
    out = []
    for i, (unit, problem) in enumerate(plan(cfg, spectra, model, per=per, sessions=sessions,
                                             starts=starts, expected=expected, **extra)):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
        out.append((problem, run_fit(problem, optimizer=optimizer, options=dict(options or {}),
                                     seed=seed, rng=rng, unit=unit, effects=tuple(effects))))
    return out


def judged_reference(cfg, raw: dict, model, fitted: dict[str, dict], *, per: str,
                     seed: int, exact: bool = False, sessions=None) -> tuple[dict, list]:
    """(the judged spectra, the baseline's chi-square refit on them: [(problem, fit)]).

    The judged spectra are ``raw`` with the window's blurring of the model taken out
    (``fit.budget.without_blur``). A model ``fitted`` ({unit: values}) to the raw
    estimates has absorbed part of that blurring, so the blurring is taken at the model
    refitted to the judged spectra: once at ``fitted``, then once at that refit (the
    fixed point, ``fit.budget``). Used for the baseline and for each candidate under the
    bar (``refine.own_blur``). ``sessions``: the config's sessions to judge (default all).

    ``exact``: the blurring is taken out once more, at the last refit itself, and each
    unit's problem is planned on those spectra, so a score of the pairs is the model's
    own expected Welch estimate against the raw one at the fitted point. Without it the
    refit is judged against the blurring at the fit before it: the same to second order
    where the refit stays near that fit, not where a flat valley lets it slide (lateral
    study 27's attached mass at m2 fits 16.8 kg at 1.6 Hz and 2.9 kg at 4.4 Hz alike)."""
    for _ in range(2):
        units = plan(cfg, raw, model, per=per, sessions=sessions, starts=fitted)
        spectra = without_blur(raw, [(p, p.x0) for _, p in units], cfg)
        ref = refit(cfg, spectra, model, fitted, per=per, sessions=sessions, seed=seed,
                    chi2=True)
        fitted = {f.unit: f.values for _, f in ref}
    if exact:
        spectra = without_blur(raw, [(p, fit_values(p, f)) for p, f in ref], cfg)
        units = dict(plan(cfg, spectra, model, per=per, sessions=sessions, starts=fitted,
                          objective=SEARCH_OBJECTIVE, weights="inverse_variance"))
        ref = [(units[f.unit], replace(f, value=float(units[f.unit].objective(
            fit_values(units[f.unit], f)[None, :])[0]))) for _, f in ref]
    return spectra, ref


def better_reference(cfg, spectra, model, reference_pairs, fitted: list[list], *, per: str,
                     seed: int) -> list[tuple]:
    """The baseline's chi-square fit ``reference_pairs`` ([(problem, FitRecord)] per unit),
    each unit also refitted from the baseline's parameters in every fit of ``fitted``
    (lists of a candidate's [(problem, FitRecord)]), keeping its lowest chi-square.

    Every candidate nests the baseline (its effect at a null value gives the baseline),
    so a candidate fit lower by ΔBIC -59 with its delay at 0 s (fore-aft control 45: a
    shared fit from other starts) measures a baseline that stopped short, not a missing
    effect. A ΔBIC is only as honest as the baseline it is measured from: the lowest
    one reachable, also from where the candidates went."""
    best = {f.unit: (p, f) for p, f in reference_pairs}
    for pairs in fitted:
        starts = {f.unit: {n: f.params[n].value for n in model.param_names if n in f.params}
                  for _, f in pairs}
        for problem, fit in refit(cfg, spectra, model, starts, per=per, seed=seed, chi2=True):
            if fit.value < best[fit.unit][1].value:
                best[fit.unit] = (problem, fit)
    return [best[f.unit] for _, f in reference_pairs]


def study_value(cfg, spectra, model, per: str, fits: list[FitRecord]) -> float:
    """The study's own objective (summed over units) at the parameters of ``fits``."""
    units = dict(plan(cfg, spectra, model, per=per))
    return float(sum(units[f.unit].objective(fit_values(units[f.unit], f)[None, :])[0]
                     for f in fits))


def added_means(model, model_c, pairs) -> dict[str, float]:
    """The mean over the units (``pairs``) of each parameter ``model_c`` (a candidate's)
    adds to ``model`` (the baseline's)."""
    added = [n for n in model_c.param_names if n not in model.param_names]
    return {n: float(np.mean([f.params[n].value for _, f in pairs])) for n in added}


def mean_values(fits: list[FitRecord]) -> dict:
    names = fits[0].params
    return {n: float(np.mean([f.params[n].value for f in fits])) for n in names}


def best_start(cfg, spectra, model, starts: list[dict]) -> dict:
    """The start of a joint fit with the lowest chi-square (one batched evaluation)."""
    (_, problem), = plan(cfg, spectra, model, per="joint",
                         objective=SEARCH_OBJECTIVE, weights="inverse_variance")
    starts = [clipped_start(model, s) for s in starts]
    X = np.array([[s.get(n, x) for n, x in zip(problem.names, problem.x0)] for s in starts])
    X = np.clip(X, problem.lower, problem.upper)
    return starts[int(np.argmin(problem.objective(X)))]

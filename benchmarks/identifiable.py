"""Could anyone have found a study's hidden effect? An oracle for bench_diagnose_random.

A hidden effect that changes the FRF by 20 % can still be invisible: the base model,
refitted, can reproduce the changed response within the random error (a 3-DOF chain's
free masses and stiffnesses absorb an attached mass or a loss factor). No method finds
such an effect from these data, so the benchmark tells those studies apart from the ones
where a diagnosis can and must find it. The oracle knows the truth:

1. the base model is fitted (chi-square, the random error's weights; from the truth's
   own values, by the default global strategy and from the base fits to the noisy data,
   the best kept) to the *noiseless*, sharp responses with the effect (what diagnose
   judges once the window's blurring is taken out, ``seatfit.fit.budget``), per
   session (jointly over the sessions for softening, which diagnose fits jointly);
2. what is left is the effect's footprint after absorption: its chi-square
   ``chi2_bias = sum |H_effect - H_base fit|^2 / sigma^2`` and its size by diagnose's
   own measure of an effect that matters (``seatfit.diagnose.judge.band_size``: the
   largest rms over 5 independent lines, in sigma);
3. the effect is identifiable where the true effect itself, fitted, would on average pass
   diagnose's fixed bar: its expected BIC gain ``chi2_bias - p ln N'`` (p its parameters,
   counted once: shared across sessions) beyond ``-SIGNIFICANT_DBIC``, and its footprint
   at least ``MIN_EFFECT_SIGMA``. (Noise adds ``p`` to the expected chi-square gain of the
   right effect; left out, the test is slightly conservative.)

A place can be as unknowable as an effect. With apparent mass alone, a soft link to
ground at m2 or m3 of a lateral chain is reproduced at every other body once the chain is
refitted (seed 0's studies 28, 30, 42: chi-square 0.0-0.3 over three sessions; a passive
network has many realisations of one impedance, Foster and Cauer), where one at m1 is not
(study 47: 7.3 a session at m2, 24.5 at m3). :func:`place_rival` asks it of the place a diagnosis named in the truth's stead:
the chi-square of the named effect at the named place, every parameter free, fitted to
the same noiseless responses. The two candidates have the same parameters, so this is
the expected BIC difference between them; within ``AMBIGUOUS_DBIC`` no data of this
study's kind tell the places apart, and a diagnosis naming either (marked ambiguous, with
the measurement that would separate them) is as right as these data allow.

The truth enters only here: diagnose never sees it.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from seatfit.config import DEFAULT_OPTIMIZER
from seatfit.diagnose.judge import MIN_EFFECT_SIGMA, band_size
from seatfit.diagnose.search import SEARCH_OBJECTIVE
from seatfit.effects import apply_effects
from seatfit.fit.metrics import SIGNIFICANT_DBIC
from seatfit.fit.plan import plan
from seatfit.fit.runner import run_fit
from seatfit.fit.verdict import independent_count, scaled_residuals
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model


def _footprint(cfg, study, model, per: str, baseline: dict | None = None
               ) -> tuple[float, float, float]:
    """(chi-square, effective number of independent lines, largest band size in sigma)
    of ``model``'s best fit to the study's noiseless, sharp responses, over the units of
    ``per``: from the truth's values (the ones ``model`` has), by the default global
    strategy and from each of ``baseline``'s values ({unit: values}) -- the best kept."""
    clean = {sid: {q: replace(frf, H=np.asarray(study.clean[sid][q]))
                   for q, frf in by_q.items()} for sid, by_q in study.spectra.items()}
    truth = {n: v for n, v in study.truth.items() if n in model.param_names}
    units = plan(cfg, clean, model, per=per, starts={"*": truth}, objective=SEARCH_OBJECTIVE,
                 weights="inverse_variance")
    chi2, n_eff, size = 0.0, 0.0, 0.0
    for i, (unit, problem) in enumerate(units):
        rng = np.random.default_rng(np.random.SeedSequence(0, spawn_key=(i,)))
        fits = [run_fit(problem, optimizer=o, options={}, seed=0, rng=rng, unit=unit)
                for o in ("gradient", DEFAULT_OPTIMIZER)]
        for values in ([baseline[unit]] if unit in (baseline or {}) else
                       list((baseline or {}).values()) if per == "joint" else []):
            x = np.clip([values.get(n, x0) for n, x0 in zip(problem.names, problem.x0)],
                        problem.lower, problem.upper)
            fits.append(run_fit(problem, optimizer="gradient", options={"x_start": x},
                                seed=0, rng=rng, unit=unit))
        best = min(fits, key=lambda f: f.value)
        x = np.array([[best.params[n].value for n in problem.names]])
        r = scaled_residuals(problem, x[0])
        chi2 += float(r @ r)
        n_eff += independent_count(problem, r.size)
        for m, h in zip(problem.measured, problem.responses(x)):
            size = max(size, band_size(m.frf.H - h[0], m.frf))
    return chi2, n_eff, size


def oracle(cfg, study, baseline: dict | None = None) -> dict:
    """{"identifiable", "chi2_bias", "size_sigma", "penalty"} of a study whose
    noiseless responses are ``study.clean`` ({session: {quantity: H}}); module
    docstring. ``baseline`` ({unit: values}, the base model's fits to the noisy data) adds
    a start per unit: a base fit that only the truth's values and the global strategy
    start would call an absorbed effect identifiable where the real fit absorbs it."""
    if study.effect is None:
        return {"identifiable": False, "chi2_bias": 0.0, "size_sigma": 0.0, "penalty": 0.0}
    spec = load_model(study.model)
    base = build(spec)
    with_effect = build(apply_effects(spec, [study.effect]))
    n_added = sum(1 for n in with_effect.param_names if n not in base.param_names)
    per = "joint" if study.effect["effect"] == "softening" else "session"
    chi2, n_eff, size = _footprint(cfg, study, base, per, baseline)
    penalty = n_added * math.log(max(n_eff, 2.0))
    identifiable = chi2 - penalty > -SIGNIFICANT_DBIC and size >= MIN_EFFECT_SIGMA
    return {"identifiable": bool(identifiable), "chi2_bias": chi2, "size_sigma": size,
            "penalty": penalty}


# kinds fitted session by session whose place is only where (softening's rival would
# need the joint fit across magnitudes; a delay's place is a channel, told by its formula)
RIVAL_KINDS = ("attached_mass", "link", "hysteretic_damping")


def place_rival(cfg, study, found: dict) -> float | None:
    """The chi-square of the hidden effect's kind at the place diagnose named instead
    (``found``: a suggestion's ``effect``, ``at`` and, on planar models, a link's ``to``
    and ``direction``), every parameter free, fitted to the noiseless responses (module
    docstring); None where the kinds differ or the kind is not in ``RIVAL_KINDS``. Below
    ``AMBIGUOUS_DBIC`` the places are not told apart by such data."""
    if study.effect is None or found.get("effect") != study.effect["effect"] or \
            found["effect"] not in RIVAL_KINDS:
        return None
    entry = {"effect": found["effect"], "at": found["at"],
             **{k: found[k] for k in ("to", "direction") if found.get(k)}}
    model = build(apply_effects(load_model(study.model), [entry]))
    return _footprint(cfg, study, model, "session")[0]

"""An effect shared by every session (seatfit.diagnose.shared): one copy of its
parameters, each session its own body.

Truths: synthetic apparent masses of lateral-3dof-B whose body stiffnesses differ from
session to session and which all carry the same rigid mass on the plate, with complex
Gaussian noise of a known sd.
"""

import math

import numpy as np
import pytest

from conftest import write_config
from seatfit.config import load_config
from seatfit.diagnose.search import SEARCH_OBJECTIVE, better_reference, refit, score_fits
from seatfit.diagnose.shared import SharedProblem, fit_shared, worth_sharing
from seatfit.effects import apply_effects
from seatfit.fit.plan import plan
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model
from seatfit.spectral.frf import FRF

NOISE = 0.01
RIGID_KG = 3.0
SCALES = (0.8, 1.0, 1.25)          # each session's body stiffnesses, times the published


def _sessions(study, rng, rigid_kg=RIGID_KG):
    path, config = study
    spec = apply_effects(load_model("lateral-3dof-B"),
                         [{"effect": "rigid_mass", "at": "base", "mass_kg": rigid_kg}])
    model = build(spec)
    values = {n: p.value for n, p in spec.parameters.items()}
    freq = np.arange(2, 161) * 0.125
    spectra = {}
    for i, s in enumerate(SCALES):
        v = {n: (x * s if spec.parameters[n].units == "N/m" else x) for n, x in values.items()}
        H = model.frf(freq, v, outputs=["apparent_mass"])["apparent_mass"]
        z = rng.standard_normal(H.size) + 1j * rng.standard_normal(H.size)
        spectra[f"e{i + 1}"] = {"am": FRF(freq, H + NOISE * np.abs(H) * z, "kg",
                                          np.full(H.size, 0.99), np.full(H.size, NOISE), 60)}
    config["sessions"] = [dict(config["sessions"][0], id=s) for s in spectra]
    # the seat frame weighed (fixed): a rigid mass on the plate is otherwise the frame's
    config["model"] = {"name": "lateral-3dof-B", "fixed": {"m_f": values["m_f"]}}
    config["fit"] = {"targets": ["am"], "objective": "qe_complex", "per": "session"}
    write_config(path, config)
    return load_config(path), spectra


def test_stacked_residuals_are_each_sessions_own(study):
    cfg, spectra = _sessions(study, np.random.default_rng(1))
    model = build(apply_effects(load_model("lateral-3dof-B"),
                                [{"effect": "rigid_mass", "at": "base", "mass_kg": 1.0}]))
    units = plan(cfg, spectra, model, objective=SEARCH_OBJECTIVE, weights="inverse_variance")
    problems = [p for _, p in units]
    xs = [p.x0 * (1 + 0.1 * i) for i, p in enumerate(problems)]
    stacked = SharedProblem(problems, ["m_rigid"], [np.clip(x, p.lower, p.upper)
                                                   for x, p in zip(xs, problems)])
    assert stacked.names[0] == "m_rigid"
    assert len(stacked.names) == sum(len(p.names) for p in problems) - len(problems) + 1
    rng = np.random.default_rng(2)
    X = stacked.lower + rng.uniform(0.2, 0.8, (4, len(stacked.names))) * np.minimum(
        stacked.upper - stacked.lower, 1e4)
    R = stacked.residuals(X)
    own = [p.residuals(X[:, cols]) for p, cols in zip(problems, stacked.columns)]
    np.testing.assert_array_equal(R, np.concatenate(own, axis=1))
    np.testing.assert_allclose(stacked.objective(X),
                               sum(p.objective(X[:, c]) for p, c in zip(problems, stacked.columns)))
    # every unit sees the one shared value
    for p, cols in zip(problems, stacked.columns):
        assert cols[list(p.names).index("m_rigid")] == 0


def test_a_rigid_mass_shared_by_three_sessions_is_recovered_and_counted_once(study):
    cfg, spectra = _sessions(study, np.random.default_rng(3))
    model = build(apply_effects(load_model("lateral-3dof-B"),
                                [{"effect": "rigid_mass", "at": "base", "mass_kg": 1.0}]))
    own = refit(cfg, spectra, model, {u: dict(zip(p.names, p.x0))
                                      for u, p in plan(cfg, spectra, model)}, chi2=True)
    pairs, values, edges = fit_shared(cfg, spectra, model, {f.unit: f.values for _, f in own},
                                      ["m_rigid"], per="session", seed=1,
                                      objective=SEARCH_OBJECTIVE, weights="inverse_variance")
    assert edges == 0
    assert values["m_rigid"] == pytest.approx(RIGID_KG, rel=0.05)
    for _, f in pairs:
        assert not f.params["m_rigid"].vary and f.params["m_rigid"].value == values["m_rigid"]
    shared = score_fits(pairs, len(values))
    alone = score_fits(own)
    # one parameter fewer per extra session; the chi-square at the truth's level (N sd)
    assert shared.p == alone.p - (len(SCALES) - 1)
    assert shared.ssr / shared.n == pytest.approx(1.0, rel=0.25)  # E r² = 1 per part
    assert shared.ssr >= alone.ssr * (1 - 1e-6)     # fewer free parameters: no lower SSR


def test_a_start_from_a_box_of_another_guess_is_moved_inside_and_still_recovers(study):
    """A unit may keep a fit made in another box of the same effect (run._transfer moves
    a candidate's guesses, and an attached mass's stiffness range with them): its values
    start the shared fit from just inside the current bounds, where a start outside them
    raised (fore-aft benchmark study 35)."""
    cfg, spectra = _sessions(study, np.random.default_rng(3))
    model = build(apply_effects(load_model("lateral-3dof-B"),
                                [{"effect": "rigid_mass", "at": "base", "mass_kg": 1.0}]))
    own = refit(cfg, spectra, model, {u: dict(zip(p.names, p.x0))
                                      for u, p in plan(cfg, spectra, model)}, chi2=True)
    starts = {f.unit: dict(f.values) for _, f in own}
    lo, hi = model.spec.parameters["m_rigid"].bounds
    starts[own[0][1].unit]["m_rigid"] = hi + 15.0
    pairs, values, edges = fit_shared(cfg, spectra, model, starts, ["m_rigid"],
                                      per="session", seed=1, objective=SEARCH_OBJECTIVE,
                                      weights="inverse_variance")
    assert edges == 0 and lo < values["m_rigid"] < hi
    assert values["m_rigid"] == pytest.approx(RIGID_KG, rel=0.05)


def test_a_baseline_that_stopped_short_is_refitted_from_where_a_null_candidate_went(study):
    """search.better_reference on a control (nothing on the plate): the baseline's
    chi-square fit stopped after two steps from stiffnesses 1.6 times too high; a rigid
    mass candidate fitted from the truth reaches the noise level with its mass near 0.
    Each unit is refitted from the candidate's body values and keeps its lower fit: the
    noise level (E r² = 1 per part), so the candidate's gain is no gain. A unit whose
    candidate went nowhere better keeps its reference fit."""
    cfg, spectra = _sessions(study, np.random.default_rng(5), rigid_kg=0.0)
    base = build(load_model("lateral-3dof-B"))
    truth = {n: p.value for n, p in load_model("lateral-3dof-B").parameters.items()}
    stiff = [n for n, p in base.spec.parameters.items() if p.units == "N/m"]
    scale = dict(zip(spectra, SCALES))
    short = refit(cfg, spectra, base, {u: {**truth, **{n: truth[n] * scale[u] * 1.6
                                                       for n in stiff}} for u in spectra},
                  chi2=True, options={"maxiter": 2})
    cand = build(apply_effects(load_model("lateral-3dof-B"),
                               [{"effect": "rigid_mass", "at": "base", "mass_kg": 0.5}]))
    near = refit(cfg, spectra, cand, {u: {**truth, **{n: truth[n] * scale[u] for n in stiff},
                                          "m_rigid": 0.0} for u in spectra}, chi2=True)
    for _, f in near:
        assert abs(f.params["m_rigid"].value) < 0.3      # a null effect (truth 0 kg)
    worse = refit(cfg, spectra, cand, {u: {**truth, "m_rigid": 0.0} for u in spectra},
                  chi2=True, options={"maxiter": 1})
    assert score_fits(short).ssr / score_fits(short).n > 3       # stopped short
    got = better_reference(cfg, spectra, base, short, [worse, near], per="session", seed=1)
    assert [f.unit for _, f in got] == [f.unit for _, f in short]
    for (_, g), (_, s_) in zip(got, short):
        assert g.value <= s_.value
        assert "m_rigid" not in g.params
    s = score_fits(got)
    assert s.ssr / s.n == pytest.approx(1.0, rel=0.25)
    # nothing lower to reach: the reference is kept as it is
    kept = better_reference(cfg, spectra, base, got, [worse], per="session", seed=1)
    assert [f.value for _, f in kept] == pytest.approx([f.value for _, f in got], rel=1e-6)


def test_sharing_is_tried_only_where_the_saved_penalty_could_make_it_significant():
    # 3 sessions, 2 parameters, N' = 100: sharing saves 2 * 2 * ln 100 = 18.4
    assert worth_sharing(5.0, 3, 2, 100.0, -10.0)          # 5 - 18.4 < -10
    assert not worth_sharing(9.0, 3, 2, 100.0, -10.0)      # 9 - 18.4 > -10
    assert not worth_sharing(-50.0, 1, 2, 100.0, -10.0)    # one session: nothing to share
    assert not worth_sharing(math.inf, 3, 2, 100.0, -10.0)

"""The judgements on a fitted candidate (seatfit.diagnose.judge and .calibrate), each
against a value worked out by hand or by scipy."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import stats

from seatfit.diagnose.calibrate import settled, threshold_from
from seatfit.diagnose.judge import ambiguity, effect_size, implausible
from seatfit.fit.record import Estimate
from seatfit.models.spec import load_model
from seatfit.spectral.frf import FRF

SPEC = load_model("lateral-3dof-B")
BASE = {n: p.value for n, p in SPEC.parameters.items()}       # body 48.3+10.9+13.1 = 72.3 kg
BAND = (0.25, 10.0)


def fit(**values):
    """A fit record's params: Estimates inside wide bounds unless given as (v, lo, hi)."""
    params = {}
    for n, v in values.items():
        v, lo, hi = v if isinstance(v, tuple) else (v, 0.0, 1e9)
        at = min(abs(v - lo), abs(hi - v)) <= 1e-9 * max(1.0, abs(hi - lo))
        params[n] = Estimate(n, v, lo=lo, hi=hi, at_bound=at)
    return SimpleNamespace(params=params)


def test_the_reported_0_2_hz_attached_mass_is_implausible():
    """The independent user's case: 51 kg on an 85 N/m spring at the base (0.2 Hz, below
    the band, and over half the body's 72 kg)."""
    why = implausible("attached_mass", "base", [fit(m_a_base=51.0, k_a_base=85.0, c_a_base=20.0)],
                      SPEC, BASE, BAND)
    f0 = math.sqrt(85.0 / 51.0) / (2 * math.pi)
    assert why == f"its resonance ({f0:.4g} Hz) lies outside the band 0.25-10 Hz"
    inside = fit(m_a_base=40.0, k_a_base=40.0 * (2 * math.pi * 3) ** 2, c_a_base=50.0)
    assert "over half the body's (72.3 kg)" in implausible("attached_mass", "base", [inside],
                                                           SPEC, BASE, BAND)
    fine = fit(m_a_base=5.0, k_a_base=5.0 * (2 * math.pi * 6) ** 2, c_a_base=40.0)
    assert implausible("attached_mass", "base", [fine], SPEC, BASE, BAND) is None


def test_a_parameter_at_a_bound_is_implausible_but_a_null_term_at_zero_is_not():
    assert "tau_apparent_mass is at a bound" in implausible(
        "delay", "apparent_mass", [fit(tau_apparent_mass=(0.05, -0.05, 0.05))], SPEC, BASE, BAND)
    assert implausible("link", "m2", [fit(k_l_m2=(0.0, 0.0, 4e5), c_l_m2=30.0)],
                       SPEC, BASE, BAND) is None
    # the base model's own parameters at a bound are identifiability notes, not this
    assert implausible("delay", "apparent_mass", [fit(k1=(0.0, 0.0, 1e5),
                       tau_apparent_mass=(0.01, -0.05, 0.05))], SPEC, BASE, BAND) is None
    assert "loss factor (1.5)" in implausible("hysteretic_damping", "k1",
                                              [fit(eta_k1=(1.5, 0.0, 2.0))], SPEC, BASE, BAND)


def test_ambiguity_names_the_close_rivals_and_what_separates_them():
    def cand(name, at, dbic):
        return SimpleNamespace(name=name, at=at, delta_bic=dbic)
    ranked = [cand("link", "m2", -60.0), cand("attached_mass", "m3", -57.0),
              cand("delay", "apparent_mass", -20.0), cand("link", "m1", -58.0)]
    marks = ambiguity(ranked, lambda c: c.name != "link" or c.at != "m1", BAND)
    assert set(marks) == {0, 1}                 # m1's link is not significant here
    assert "a transmissibility to m2 and to m3" in marks[1]
    assert ambiguity(ranked[:1], lambda c: True, BAND) == {}


def test_effect_size_is_the_largest_band_rms_in_sigma():
    """Two model curves 2 sigma apart over 10 lines and 0.5 sigma elsewhere, with
    independent lines: the rms over the best run of 5 lines is 2."""
    f = np.arange(1, 61) * 0.125
    H = np.full(f.size, 50.0 + 0j)
    e = np.full(f.size, 0.01)
    shift = np.where((f > 3) & (f <= 3 + 10 * 0.125), 2.0, 0.5) * 0.01 * 50.0
    measured = FRF(f, H, "kg", np.ones(f.size), e, 40, independent_fraction=1.0)

    class Problem:
        names = ("a",)

        def __init__(self, extra):
            self.extra = extra
            self.measured = (SimpleNamespace(frf=measured),)

        def responses(self, X):
            return [(H + self.extra)[None, :]]
    base = (Problem(0.0), SimpleNamespace(params={"a": Estimate("a", 0.0)}))
    cand = (Problem(shift), SimpleNamespace(params={"a": Estimate("a", 0.0)}))
    assert effect_size([base], [cand]) == pytest.approx(2.0)
    # with half the lines independent, the run is 10 lines long: still 2 (10 lines at 2)
    measured = FRF(f, H, "kg", np.ones(f.size), e, 40, independent_fraction=0.5)
    base[0].measured = cand[0].measured = (SimpleNamespace(frf=measured),)
    assert effect_size([base], [cand]) == pytest.approx(2.0)


def test_the_bootstrap_threshold_is_the_normal_5_percent_quantile_and_never_laxer():
    d = [4.0, -2.0, 1.0, 3.0]
    q, se = threshold_from(d, floor=-10.0)
    expected = np.mean(d) + stats.norm.ppf(0.05) * np.std(d, ddof=1)
    assert q == -10.0 and expected > -10.0          # chance alone is weaker: the floor
    d = [-30.0, -12.0, -25.0]
    q, se = threshold_from(d, floor=-10.0)
    sd = np.std(d, ddof=1)
    assert q == pytest.approx(np.mean(d) + stats.norm.ppf(0.05) * sd)
    assert se == pytest.approx(sd * math.sqrt(1 / 3 + stats.norm.ppf(0.05) ** 2 / 4))
    assert settled(q, se, [q - 4 * se, q + 3.5 * se])
    assert not settled(q, se, [q - 2 * se])


def test_bootstrap_replicates_carry_the_error_budget_and_the_line_correlation():
    """Replicate noise around the baseline: sd e|H| in the real and the imaginary part,
    and adjacent lines correlated as a Hann 50 % Welch estimate's are (0.458 for many
    averages, :mod:`seatfit.spectral.independence`)."""
    from seatfit.diagnose.calibrate import replicate
    n = 4000
    f = np.arange(1, n + 1) * 0.125
    H = np.full(n, 40.0 + 30.0j)                      # |H| = 50
    e = np.full(n, 0.02)
    frf = FRF(f, H, "kg", np.ones(n), e, 200)

    class Problem:
        names = ("a",)
        measured = (SimpleNamespace(session="s", quantity="am", frf=frf),)

        def responses(self, X):
            return [H[None, :]]
    pairs = [(Problem(), SimpleNamespace(params={"a": Estimate("a", 0.0)}))]
    out = replicate({"s": {"am": frf}}, pairs, np.random.default_rng(0), "hann", 0.5)
    d = (out["s"]["am"].H - H) / (0.02 * 50.0)
    for part in (d.real, d.imag):
        assert np.std(part) == pytest.approx(1.0, abs=0.05)
        assert np.corrcoef(part[:-1], part[1:])[0, 1] == pytest.approx(0.458, abs=0.04)


def test_the_window_bias_of_a_baseline_with_a_channel_delay_is_that_of_its_model():
    """A 10 ms force-channel delay is a smooth factor on the response: the window's
    bias is that of the undelayed model times the delay's factor exp(-j w tau) (not the
    delay's own phase change)."""
    from seatfit.effects import apply_effects
    from seatfit.fit.budget import resolution_error
    from seatfit.fit.problem import Channels, FitProblem, Measured, parameter_set
    from seatfit.models.mechanism import build

    f = np.arange(4, 81) * 0.125
    frf = FRF(f, np.full(f.size, 50.0 + 0j), "kg", np.ones(f.size), np.full(f.size, 0.01), 40)
    ch = Channels("apparent_mass", "seat_acc", "seat_force", 30.0)

    def problem(effects):
        model = build(apply_effects(SPEC, effects))
        return FitProblem(model, parameter_set(model),
                          [Measured("s", "am", "apparent_mass", frf, ch)], "qe_complex")
    plain, delayed = problem([]), problem([{"effect": "delay", "at": "seat_force",
                                            "tau_s": 0.01}])
    error = resolution_error(plain, plain.x0, "hann")[0]
    np.testing.assert_allclose(resolution_error(delayed, delayed.x0, "hann")[0],
                               error * np.exp(-2j * np.pi * f * 0.01), rtol=1e-9, atol=1e-12)
    assert np.abs(error).max() > 0 and np.abs(error).max() < 0.05 * 50  # a blur, not the delay


def test_a_candidate_the_data_strongly_disfavour_against_a_credible_rival_is_not_named():
    """Kass & Raftery: 2 ln B > 6 is strong evidence. The best credible candidate (here
    too small to matter, effect size 0.6 sigma) dominates a rival 54 BIC units above it,
    which is then not significant; one within 6 units is not dominated; an implausible
    or not-holding-out candidate dominates nothing."""
    from seatfit.diagnose.judge import mark_dominated, significant
    from seatfit.diagnose.search import Candidate

    def cand(name, at, dbic, size=2.0, implausible=None, holds_out=None):
        return Candidate({"effect": name, "at": at}, delta_bic=dbic, effect_size=size,
                         implausible=implausible, holds_out=holds_out)

    small = cand("hysteretic_damping", "k3", -68.7, size=0.6)
    far, near = cand("attached_mass", "base", -14.4), cand("rigid_mass", "base", -63.0)
    wild = cand("attached_mass", "m3", -500.0, implausible="resonance outside the band")
    overfit = cand("delay", "am", -400.0, holds_out=False)
    cands = [small, far, near, wild, overfit]
    mark_dominated(cands)
    assert "hysteretic_damping at k3" in far.dominated and not significant(far)
    assert near.dominated is None and significant(near)
    assert small.dominated is None and not significant(small)      # too small itself
    assert wild.dominated is None and overfit.dominated is None


def test_the_best_place_of_every_effect_is_explored_not_only_the_best_two():
    """search.to_explore on a first ranking where one effect takes the two best places:
    the two, then the best place of each other effect in ranking order, once each."""
    from seatfit.diagnose.search import Candidate, to_explore
    order = [("link", "trunk"), ("link", "head"), ("hysteretic_damping", "k31"),
             ("link", "thigh"), ("attached_mass", "leg"), ("hysteretic_damping", "k22"),
             ("attached_mass", "trunk"), ("delay", "head")]
    ranked = [Candidate({"effect": e, "at": at}) for e, at in order]
    got = [(c.name, c.at) for c in to_explore(ranked, 2)]
    assert got == [("link", "trunk"), ("link", "head"), ("hysteretic_damping", "k31"),
                   ("attached_mass", "leg"), ("delay", "head")]

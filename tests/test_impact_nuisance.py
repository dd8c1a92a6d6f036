"""Impact rungs that cannot be bought by nuisance (issue #19, item 4).

* The diagnosis fits every law, the start's included, with a per-trial contact-time
  offset and impact speed: plain mass-spring (MS) trials whose contact falls anywhere
  within a sample, or whose drop height scatters by ±2 mm, must earn no rung.
* A nested candidate's fitted SSR is never above its parent's.
* Err_imp integrates each simulated curve to its own first minimum, however far past the
  reference's length that lies.

The truths here do not come from the code under test: the MS trials are the closed-form
solution of m δ̈ = m g − k δ; the Kelvin–Voigt impulse is integrated by
:func:`scipy.integrate.solve_ivp` with an event at the force's zero.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp, trapezoid

from seatfit.fit.metrics import SIGNIFICANT_DBIC
from seatfit.impact import search as S
from seatfit.impact.fit import evaluate_law, nuisance_bounds
from seatfit.impact.metrics import impact_errors
from seatfit.impact.segment import Corridor, corridor, segment_curve
from seatfit.models import impact as I
from seatfit.models.impact import Participant

FS, G, H = 500.0, 9.81, 0.05
UNLOADED_S, RECORD_N, NOISE_N, BIAS_N = 0.3, 450, 3.0, 15.0
PEOPLE = tuple(Participant(pid, sex, mass, bf_pct=bf, tstt_cm=tstt, pw_cm=pw, circ_hip_cm=hip)
               for pid, sex, mass, bf, tstt, pw, hip in (("a", "female", 60.0, 35.0, 4.5, 27.0, 100.0),
                                                         ("b", "male", 72.0, 22.0, 3.5, 26.5, 102.0),
                                                         ("c", "female", 84.0, 40.0, 6.0, 30.0, 112.0),
                                                         ("d", "male", 90.0, 18.0, 3.0, 28.0, 106.0)))
K_TRUE = (3.0e4, 4.2e4, 3.6e4, 5.5e4)           # N/m


def ms_force(t, k, m, v0):
    """Closed-form MS contact under gravity: δ = g/ω² (1 − cos ωt) + v0/ω sin ωt, F = k δ
    while δ > 0 (t from contact)."""
    w = np.sqrt(k / m)
    d = G / w ** 2 * (1 - np.cos(w * t)) + v0 / w * np.sin(w * t)
    t_end = 2 * (np.pi - np.arctan2(G / w ** 2, v0 / w)) / w
    return np.where((t > 0) & (t < t_end), k * np.maximum(d, 0.0), 0.0)


def ms_panel(case, seed=1, n_trials=3):
    """Four participants x three MS trials: ``offset`` (contact uniform within a sample,
    exact drop height) or ``height`` (h = 5 cm ± 2 mm uniform, contact mid-sample).
    Returns the panel and, per participant, the true mean offset of sample 0 after
    contact (s) and the true mean impact speed (m/s)."""
    rng = np.random.default_rng(seed)
    refs, offsets, speeds = [], [], []
    for who, k in zip(PEOPLE, K_TRUE):
        trials, t_c, v = [], [], []
        for _ in range(n_trials):
            phase = rng.uniform(0.0, 1.0) if case == "offset" else 0.5
            h = H + (rng.uniform(-0.002, 0.002) if case == "height" else 0.0)
            t_c.append(UNLOADED_S + phase / FS)
            v.append(np.sqrt(2 * G * h))
            t = np.arange(RECORD_N) / FS - t_c[-1]
            trials.append(BIAS_N + ms_force(t, k, who.effective_mass_kg, v[-1])
                          + rng.normal(0.0, NOISE_N, RECORD_N))
        ref = corridor(trials, FS, baseline_s=0.2)
        refs.append(ref)
        offsets.append(np.mean([s.t_imp_s - tc for s, tc in zip(ref.trials, t_c)]))
        speeds.append(np.mean(v))
    cohort = S.ImpactPanel(tuple(p.id for p in PEOPLE), tuple(refs), PEOPLE)
    return cohort, np.array(offsets), np.array(speeds)


@pytest.fixture(scope="module", params=["offset", "height"])
def ms_case(request):
    cohort, offsets, speeds = ms_panel(request.param)
    steps = S.search(cohort, "MS", max_rungs=1)
    return request.param, cohort, offsets, speeds, steps


def test_plain_ms_with_nuisance_scatter_earns_no_rung(ms_case):
    case, cohort, _, _, steps = ms_case
    out = S.as_json(steps, cohort, "MS")
    assert [r["law"] for r in out["ladder"]] == ["MS"], out["ladder"]
    assert out["suggestions"] and not any(s["significant"] for s in out["suggestions"])
    # not even close: every added parameter pays its BIC price (before this change:
    # offset MS+two_phase -175, MS+hertz_exponent -106, VG -56; height VG -26)
    assert min(s["delta_bic"] for s in out["suggestions"]) > 0 > SIGNIFICANT_DBIC
    # MS fits to the noise: 3 N rms on a mean of three trials, ~0.2 % of the mean force
    assert out["baseline"]["value"] < 0.3


def test_the_nuisance_recovers_the_trials_alignment_and_speed(ms_case):
    case, cohort, offsets, speeds, steps = ms_case
    base = steps[0].current
    nb = nuisance_bounds(FS)
    # one offset and one speed per trial: 4 participants x 3 trials x 2
    assert base.n_params == 1 and base.as_json()["n_nuisance"] == 24
    for i, k in enumerate(K_TRUE):
        fitted = base.nuisance[i]
        assert len(fitted["offset_s"]) == len(fitted["speed_ms"]) == 3
        assert all(nb["offset_s"][1] <= o <= nb["offset_s"][2] for o in fitted["offset_s"])
        assert all(nb["speed_ms"][1] <= v <= nb["speed_ms"][2] for v in fitted["speed_ms"])
        # the mean curve pins the trials' mean offset and speed (each trial's own, weakly)
        assert np.mean(fitted["offset_s"]) == pytest.approx(offsets[i], abs=0.15 / FS)
        assert np.mean(fitted["speed_ms"]) == pytest.approx(speeds[i], rel=2e-3)
        assert base.values[i]["k"] == pytest.approx(k, rel=5e-3)
    if case == "height":        # the scatter is real: the fitted speeds differ as the truth's do
        fitted = np.array([np.mean(n["speed_ms"]) for n in base.nuisance])
        assert np.corrcoef(fitted, speeds)[0, 1] > 0.9


def test_nuisance_counts_in_bic_for_every_law(ms_case):
    _, cohort, _, _, steps = ms_case
    n = np.array([ref.window.stop for ref in cohort.refs])
    for r in [steps[0].current, *steps[0].candidates]:
        p = r.n_params + 2 * 3          # an offset and a speed for each of the three trials
        expected = float(np.sum(n * np.log(r.ssr / n) + p * np.log(n)))
        assert r.bic == pytest.approx(expected, rel=1e-12)


# -- nested candidates ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def two_phase_panel():
    """Two participants whose truth is two-phase and damped (Hunt–Crossley soft tissue,
    then a stiffer linear phase), simulated by solve_ivp, mean of three noisy trials."""
    rng = np.random.default_rng(7)
    refs = []
    for who, (k1, k2, d2) in zip(PEOPLE[:2], ((1.2e5, 8e4, 0.025), (1.6e5, 5e4, 0.02))):
        m = who.effective_mass_kg
        trials = []
        for _ in range(3):
            t_c = UNLOADED_S + rng.uniform(0, 1) / FS
            v0 = np.sqrt(2 * G * (H + rng.uniform(-0.002, 0.002)))

            def force(d, v):
                dp = max(d, 0.0)
                return max(k1 * dp ** 1.5 * (1 + 2.0 * v) + k2 * max(dp - d2, 0.0) * (1 + 0.5 * v), 0.0)

            def rhs(t, y):
                return [y[1], G - force(y[0], y[1]) / m]
            t = np.arange(RECORD_N) / FS - t_c
            sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, v0], t_eval=t[t > 0], rtol=1e-9, atol=1e-12)
            f = np.zeros(RECORD_N)
            f[t > 0] = [force(d, v) if d > 0 else 0.0 for d, v in sol.y.T]
            # no second impact in the model: keep the first contact only
            after = np.flatnonzero((t > 0.01) & (f == 0.0))
            if after.size:
                f[after[0]:] = 0.0
            trials.append(BIAS_N + f + rng.normal(0, NOISE_N, RECORD_N))
        refs.append(corridor(trials, FS, baseline_s=0.2))
    return S.ImpactPanel(tuple(p.id for p in PEOPLE[:2]), tuple(refs), PEOPLE[:2])


@pytest.mark.parametrize("parent, effect", [
    ("MS+two_phase+damping", "hertz_exponent"),      # the reported case: 0.79 % against 0.42 %
    ("MS", "hertz_exponent"),
    ("MS", "damping"),
    ("HZ", "two_phase"),
    ("HC", "hertz_exponent"),
])
def test_a_nested_child_never_ends_above_its_parent(two_phase_panel, parent, effect):
    cohort = two_phase_panel
    plaw = I.resolve_laws([parent])[0]
    parent_rung = S.fit_candidate(parent, next(iter(plaw.values())), "start", "", cohort, None)
    spec = f"{parent}+{effect}"
    claw = next(iter(I.resolve_laws([spec])[0].values()))
    child = S.fit_candidate(spec, claw, f"+{effect}", "", cohort, parent_rung)
    assert np.all(child.ssr <= parent_rung.ssr * (1 + 1e-9)), (child.ssr, parent_rung.ssr)
    assert child.mean("Err_RMSE") <= parent_rung.mean("Err_RMSE") * (1 + 1e-9)


def test_the_parent_equivalent_point_is_kept_when_the_fit_ends_above_it(two_phase_panel, monkeypatch):
    cohort = two_phase_panel
    parent = S.fit_candidate("MS", I.load_law("MS"), "start", "MS", cohort, None)
    law = I.add_effect(I.load_law("MS"), "hertz_exponent")
    # a fit that goes astray: the exponent at its upper bound, k kept
    real = S.fit_batch
    monkeypatch.setattr(S, "fit_batch", lambda law_, cohort_, starts, **kw: [
        {**v, "n": 2.5} for v in real(law_, cohort_, starts, **kw)])
    child = S.fit_candidate("MS+hertz_exponent", law, "+hertz_exponent", "", cohort, parent)
    assert child.ssr == pytest.approx(parent.ssr, rel=1e-12)
    assert [v["n"] for v in child.values] == [1.0, 1.0]
    assert any("MS-equivalent point" in note for note in child.notes)


def test_a_switch_has_no_parent_equivalent(two_phase_panel):
    cohort = two_phase_panel
    parent = S.fit_candidate("MS", I.load_law("MS"), "start", "MS", cohort, None)
    table2 = I.participant_values(I.load_law("HZ"), cohort.people[0])
    assert S._equivalent(I.load_law("HZ"), parent, 0, table2) is None       # n fixed at 1.5, not 1
    eq = S._equivalent(I.load_law("VG"), parent, 0, I.participant_values(I.load_law("VG"), cohort.people[0]))
    assert eq["b"] == 0.0 and eq["k"] == parent.values[0]["k"] and eq["offset_s"] == parent.nuisance[0]["offset_s"]


# -- Err_imp over the curve's own window ----------------------------------------------------
def _short_reference(n=30, duration_s=0.04, peak_n=1500.0):
    """A reference whose own window (a half sine of 40 ms) is much shorter than the
    Voigt contact compared with it."""
    t = np.arange(n) / FS
    mean = np.where(t < duration_s, peak_n * np.sin(np.pi * t / duration_s), 0.0)
    return Corridor(FS, t, mean, np.full(n, 30.0), 2.0, (), segment_curve(mean, FS))


def voigt_truth(k, b, m, t0_s, v0, w=5):
    """Impulse (N s) of F = max(k δ + b δ̇, 0) (δ > 0) from the first sample (t0_s after
    contact) to the force's first minimum after its peak, by solve_ivp: the continuous
    integral to the minimum (the force's zero on rebound, or where dF/dt turns positive
    if the body stays on the plate), and the trapezoid over the 500 Hz samples to the
    first sample after the peak that is the least within ±w samples (the study's rule).
    """
    def force(y):
        return np.where(y[0] > 0, np.maximum(k * y[0] + b * y[1], 0.0), 0.0)

    def rhs(t, y):
        return [y[1], G - force(y) / m]

    def zero(t, y):                 # k δ + b δ̇ falls through 0: the floor lets go
        return k * y[0] + b * y[1]
    zero.direction = -1

    def slope(t, y):                # dF/dt turns from negative to positive: a minimum
        return k * y[1] + b * (G - force(y) / m)
    slope.direction = 1
    sol = solve_ivp(rhs, (0.0, 2.0), [0.0, v0], events=(zero, slope), dense_output=True,
                    rtol=1e-11, atol=1e-13, max_step=1e-3)
    t_min = min(float(e[0]) for e in sol.t_events if e.size)
    fine = np.linspace(t0_s, t_min, 20001)
    continuous = trapezoid(force(sol.sol(fine)), fine)
    t = t0_s + np.arange(int((t_min + 0.1) * FS)) / FS
    f = force(sol.sol(t))
    peak = int(np.argmax(f))
    i_min = next(i for i in range(peak + 1, len(f)) if f[i] <= f[max(i - w, 0):i + w + 1].min())
    return continuous, float(trapezoid(f[:i_min + 1], dx=1.0 / FS)), t_min


@pytest.mark.parametrize("k, b", [(3.0e4, 400.0), (8270.0, 727.1)])     # ... and Table 2's VG
def test_err_imp_integrates_to_the_simulated_curves_own_first_minimum(k, b):
    ref = _short_reference()
    m = 35.0
    out = evaluate_law(I.load_law("VG"), ref, m, {"k": k, "b": b})
    continuous, sampled, t_min = voigt_truth(k, b, m, 0.5 / FS, I.impact_speed())
    assert t_min > 2 * len(ref.mean) / FS             # the minimum lies far past the reference
    i_ref = trapezoid(ref.mean[:ref.reference.i_min + 1], dx=1.0 / FS)
    expected = 100.0 * (sampled - i_ref) / i_ref
    assert out.errors["Err_imp"] == pytest.approx(expected, abs=0.2)       # RK4 at 4 substeps
    assert out.errors["Err_imp"] == pytest.approx(100.0 * (continuous - i_ref) / i_ref, abs=1.0)
    assert len(out.sim) == len(ref.mean) and not out.notes      # the stored curve: the reference's grid


def test_err_imp_is_undefined_with_a_note_when_the_curve_has_no_minimum():
    # overdamped (b far above 2 sqrt(k m) = 2 kN s/m): the force falls onto m g without a minimum
    ref = _short_reference()
    out = evaluate_law(I.load_law("VG"), ref, 35.0, {"k": 3.0e4, "b": 5000.0})
    assert np.isnan(out.errors["Err_imp"]) and np.isfinite(out.errors["Err_RMSE"])
    assert out.notes and "no first minimum" in out.notes[0]
    # a curve cut short is not its own window either
    assert np.isnan(impact_errors(ref, out.sim)["Err_imp"])

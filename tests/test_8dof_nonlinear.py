"""vertical-8dof-localised-nl (Liu & Qiu section 4.5, eq. 2, Table 4): time domain + CSD
against the frequency-domain linearisations.

Procedure (section 4.5): random vertical excitation, flat 0.25-30 Hz, 60 s, at 0.25, 0.5
and 1.0 m/s^2 rms (fs 100 Hz); apparent mass by the CSD method, eq. (3), at 0.25 Hz
resolution (Hann, 4 s segments, 50 % overlap).

kn: Table 4's kn (the catalog's) make the front-thigh spring lose its stiffness at
1.0 m/s^2 in this reconstruction (the softening force k0 d - kn d|d| peaks at
d = k0 / (2 kn) = 0.83 mm for kfz, and with Table 2's light thigh damping in place of the
study's unprinted fitted values the stretch passes it): the simulation stops with a
SimulationError. The sweep therefore runs at KN_SCALE x Table 4's kn (the same softening
at 1/sqrt(KN_SCALE) times the magnitude: kn d|d| scales as kn a^2). 0.45 is the largest
scale, in steps of 0.05, at which none of the RECORDS records escapes at 1.0 m/s^2 (at 0.5,
6 of 16 do); it softens the front thigh to k_eq = 0.74 k0 at 1.0 m/s^2 and moves the
resonance 7.75 -> 7.5 -> 7.0 Hz.

What is compared, over 0.25-15 Hz, in modulus of the overall vertical apparent mass:
* Each linearisation is put through the same records and the same CSD estimator (its
  linear models simulated in the time domain): the 0.25 Hz Hann estimate flattens the
  lightly damped peak by up to ~5 % even for a linear model, which is the estimator's
  doing, not the linearisation's.
* The time-domain estimate is pooled over RECORDS independent 60 s records (cross- and
  auto-spectra summed): one record's estimate scatters about its expectation by its
  random error, which the nonlinear distortion raises to ~5 % (1 sigma) near the peak at
  1.0 m/s^2, and which no frequency-domain model can predict. One record's estimate
  strays from the pooled one by 2.6, 3.9 and 8.7 % at its worst frequency (median over
  the 16 records) at the three magnitudes. Pooling 16 records divides the random error
  by 4; the 5 % criterion applies to what remains, the systematic difference.
* Statistical linearisation (Gaussian closure, one k_eq per spring) is within 1.1 % at
  0.25 and 0.5 m/s^2 but 6.5 % off at the 1.0 m/s^2 peak, whose broadening by the
  amplitude-dependent stiffness it cannot give. The envelope linearisation
  (``seatfit.models.nonlinear.envelope_sets``: the describing-function stiffness averaged
  over the response envelope) is within 0.5, 1.3 and 3.3 % at the three magnitudes.
"""

import numpy as np
import pytest
from scipy.special import gamma

from seatfit.config import LINEARISATIONS
from seatfit.errors import ModelError
from seatfit.fit.problem import FitProblem, Measured, parameter_set
from seatfit.models.mechanism import build
from seatfit.models.nonlinear import (K_FLOOR, SQRT_8_OVER_PI, envelope_sets,
                                      envelope_weights, equivalent_parameters,
                                      equivalent_stiffness, softening_elements, stretch_rms)
from seatfit.models.spec import spec_from_dict
from seatfit.simulate import random_excitation, simulate
from seatfit.spectral.frf import FRF, cross_spectra

KEYS = ("ktz", "kmz", "kfz", "ktx", "kmx", "kfx", "kv")
KN_SCALE = 0.45
RECORDS = 16
FS = 100.0
MAGNITUDES = (0.25, 0.5, 1.0)
TABLE4 = dict(ktz=(86423, 5.18e7), kmz=(18873, 5.66e6), kfz=(64537, 3.87e7),
              ktx=(23217, 6.97e6), kmx=(18328, 1.10e7), kfx=(20052, 1.20e7), kv=(27216, 1.63e7))


def _spectra(motion, force):
    n = int(4 * FS)
    return cross_spectra(motion.acceleration, force, fs=FS, window="hann", nperseg=n,
                         noverlap=n // 2, detrend="constant")


def _linear(spec, model, P):
    """The linear model with the softening stiffnesses at P's values (kn = 0); the bounds
    are opened, since an envelope node may lie below half of k0."""
    data = spec.to_dict()
    for k in KEYS:
        data["parameters"][k].update(value=float(P[model.param_names.index(k)]),
                                     bounds=[0.0, 10.0 * TABLE4[k][0]])
        data["parameters"][f"kn_{k}"]["value"] = 0.0
    return spec_from_dict(data, where="linearised")


def _cross(spec, motions):
    """Summed cross-spectra, acceleration to AMzz force, of ``spec`` over the records."""
    return sum(_spectra(m, simulate(spec, m, outputs=["AMzz"]).outputs["AMzz"]).Pxy
               for m in motions)


@pytest.fixture(scope="module")
def sweep():
    base = build("vertical-8dof-localised-nl")
    spec = base.spec.with_values({f"kn_{k}": base.spec.parameters[f"kn_{k}"].value * KN_SCALE
                                  for k in KEYS})
    model = build(spec)
    soft = softening_elements(model)
    out = {}
    for rms in MAGNITUDES:
        rngs = map(np.random.default_rng, np.random.SeedSequence(11).spawn(RECORDS))
        motions = [random_excitation(60.0, FS, rms, g, (0.25, 30.0)) for g in rngs]
        td = [_spectra(m, simulate(spec, m, outputs=["AMzz"]).outputs["AMzz"])
              for m in motions]
        f = td[0].freq_hz
        Pxx = sum(s.Pxx for s in td)
        band = (f >= 0.25) & (f <= 30.0)
        P0 = model.defaults[None, :]
        P_sl = equivalent_parameters(model, P0, f[band], Pxx[band] / RECORDS, soft)[0]
        sets, w = envelope_sets(model, P0, f[band], Pxx[band] / RECORDS, soft)
        sel = (f >= 0.25) & (f <= 15.0)
        env = sum(wi * _cross(_linear(spec, model, p), motions) for wi, p in zip(w, sets[0]))
        out[rms] = dict(
            model=model, psd=Pxx[sel] / RECORDS, f=f[sel],
            td=(sum(s.Pxy for s in td) / Pxx)[sel],
            sl=(_cross(_linear(spec, model, P_sl), motions) / Pxx)[sel],
            env=(env / Pxx)[sel],
            env_frf=w @ model.frf(f[sel], sets[0], outputs=["AMzz"])["AMzz"],
            k_ratio={k: P_sl[model.param_names.index(k)] / model.spec.parameters[k].value
                     for k in KEYS})
    return out


def test_catalog_holds_table4():
    spec = build("8dof-nl").spec
    for k, (k0, kn) in TABLE4.items():
        assert spec.parameters[k].value == k0
        assert spec.parameters[f"kn_{k}"].value == kn
        assert spec.element(k).kn == f"kn_{k}"
    assert sum(e.kn is not None for e in spec.elements) == 7


def test_zero_amplitude_frf_is_the_linear_model_at_k0():
    nl = build("8dof-nl")
    f = np.linspace(0.25, 15, 30)
    lin = build("8dof").frf(f, {k: v[0] for k, v in TABLE4.items()}, outputs=["AMzz"])
    assert np.allclose(nl.frf(f, outputs=["AMzz"])["AMzz"], lin["AMzz"])


def _peak(f, H):
    return f[np.argmax(np.abs(H))]


def test_resonance_falls_with_magnitude(sweep):
    td = [_peak(sweep[a]["f"], sweep[a]["td"]) for a in MAGNITUDES]
    env = [_peak(sweep[a]["f"], sweep[a]["env_frf"]) for a in MAGNITUDES]
    assert td[0] > td[1] > td[2], td
    assert env[0] > env[1] > env[2], env
    assert td == env
    # the vertical interface and viscera soften, the fore-aft springs hardly (Table 3)
    k = sweep[1.0]["k_ratio"]
    assert max(k[x] for x in ("ktz", "kfz", "kv")) < 0.9 < min(k[x] for x in ("ktx", "kmx", "kfx"))


def _error(s, key):
    return np.abs(np.abs(s[key]) / np.abs(s["td"]) - 1.0)


def test_envelope_linearisation_matches_time_domain_within_5_percent(sweep):
    for rms in MAGNITUDES:
        e = _error(sweep[rms], "env")
        assert e.max() < 0.05, (rms, e.max(), sweep[rms]["f"][e.argmax()])


def test_statistical_linearisation_holds_below_1_ms2_and_misses_the_broadened_peak(sweep):
    for rms in (0.25, 0.5):
        assert _error(sweep[rms], "sl").max() < 0.05
    sl, env = _error(sweep[1.0], "sl"), _error(sweep[1.0], "env")
    assert sl.max() > 0.05 and env.max() < 0.6 * sl.max(), (sl.max(), env.max())
    peak = np.argmax(np.abs(sweep[1.0]["td"]))
    near = slice(peak - 2, peak + 3)                      # +-0.5 Hz about the peak
    # the Gaussian closure's peak stands too high; the envelope lowers (and broadens) it
    assert np.all(np.abs(sweep[1.0]["sl"][near]) >= np.abs(sweep[1.0]["env"][near]))


def test_fit_problem_linearises_at_the_session_input_level(sweep):
    """A fit of the -nl model evaluates its softening springs with model.linearisation at
    the session's own input PSD: the envelope's response is the weighted sum of
    envelope_sets' FRFs; at the true parameters it is the closer to the time domain."""
    d = sweep[1.0]
    model = d["model"]
    frf = FRF(d["f"], d["td"], "kg", input_psd=d["psd"])
    free = "kn_kfz"
    fixed = {n: v for n, v in zip(model.param_names, model.defaults) if n != free}
    x = [[model.defaults[model.param_names.index(free)]]]
    problems = {lin: FitProblem(model, parameter_set(model, fixed=fixed),
                                [Measured("s1", "am", "AMzz", frf)], "modphase",
                                linearisation=lin) for lin in LINEARISATIONS}
    sets, w = envelope_sets(model, model.defaults[None, :], d["f"], d["psd"],
                            softening_elements(model))
    assert np.allclose(problems["envelope"].responses(x)[0][0],
                       w @ model.frf(d["f"], sets[0], outputs=["AMzz"])["AMzz"], rtol=1e-12)
    e = {lin: float(p.objective(x)[0]) for lin, p in problems.items()}
    assert e["envelope"] < 0.6 * e["gaussian"], e


def test_envelope_weighting_keeps_the_gaussian_equivalent_stiffness():
    """The A^2-weighted Rayleigh envelope (Gamma(2) in A^2 / 2 sigma^2) turns the describing
    function k0 - (8/3pi) kn A into statistical linearisation's k0 - 2 sqrt(2/pi) kn sigma:
    (8/3pi) sqrt(2) Gamma(5/2)/Gamma(2) = 2 sqrt(2/pi), and the quadrature's mean
    amplitude is Gamma(5/2)/Gamma(2) to 1e-3."""
    assert np.isclose(8 / (3 * np.pi) * np.sqrt(2) * gamma(2.5) / gamma(2.0), SQRT_8_OVER_PI,
                      rtol=1e-14)
    u_half, w = envelope_weights(12)
    assert np.isclose(w.sum(), 1.0) and np.isclose(w @ u_half, 1.0)
    from scipy.special import roots_genlaguerre
    u, wl = roots_genlaguerre(12, 1.0)
    assert np.isclose(wl @ np.sqrt(u) / wl.sum(), gamma(2.5), rtol=1e-3)
    # Monte Carlo, independent of the quadrature: a narrow-band Gaussian stretch, its
    # Hilbert envelope, the power-weighted describing-function stiffness
    from scipy import signal
    rng = np.random.default_rng(5)
    x = signal.sosfiltfilt(signal.butter(4, [6.8, 7.2], "bandpass", fs=100.0, output="sos"),
                           rng.standard_normal(2_000_000))[5000:-5000]
    x /= x.std()
    A = np.abs(signal.hilbert(x))
    k0, kn = 1.0, 0.2
    k_df = k0 - 8 / (3 * np.pi) * kn * A
    assert np.isclose(np.sum(A ** 2 * k_df) / np.sum(A ** 2), k0 - SQRT_8_OVER_PI * kn,
                      rtol=2e-3)


def test_linearisation_solves_its_defining_equation_set_by_set():
    """k_eq = k0 - 2 sqrt(2/pi) kn sigma(k_eq) for every spring and set, to 1e-6 of k0;
    a set whose springs all collapse (100 x kn at 2 m/s^2) sits at the floor and leaves
    the others as they are alone."""
    model = build("8dof-nl")
    soft = softening_elements(model)
    f = np.arange(0.25, 15.01, 0.25)
    psd = np.full(f.size, 2.0 ** 2 / 29.75)
    k_cols, kn_cols = [s.k_col for s in soft], [s.kn_col for s in soft]
    P = np.repeat(model.defaults[None, :], 3, axis=0)
    P[1, kn_cols] *= 100.0
    P[2, kn_cols] *= 0.1
    out = equivalent_parameters(model, P, f, psd, soft)
    assert np.array_equal(out[1, k_cols], K_FLOOR * P[1, k_cols])
    for i in range(3):
        alone = equivalent_parameters(model, P[i:i + 1], f, psd, soft)[0]
        assert np.allclose(out[i, k_cols], alone[k_cols], rtol=1e-6, atol=0)
    sigma = stretch_rms(model, out, f, psd, [s.output for s in soft])
    k0, kn = P[:, k_cols], P[:, kn_cols]
    defined = np.maximum(equivalent_stiffness(k0, kn, sigma), K_FLOOR * k0)
    assert np.max(np.abs(out[:, k_cols] - defined) / k0) < 1e-6


def test_envelope_sets_leave_models_without_softening_alone():
    model = build("8dof")
    f = np.linspace(0.25, 30, 120)
    sets, w = envelope_sets(model, model.defaults[None, :], f, np.full_like(f, 1e-2), [])
    assert sets.shape == (1, len(w), len(model.param_names))
    assert np.all(sets == model.defaults)


def test_table4_kn_lose_the_front_thigh_at_1_ms2():
    """The catalog's Table 4 kn at 1.0 m/s^2: the relaxation diverges (module docstring)."""
    from seatfit.simulate import SimulationError
    motion = random_excitation(60.0, FS, 1.0, np.random.default_rng(11), (0.25, 30.0))
    with pytest.raises(SimulationError, match="lose their stiffness"):
        simulate("vertical-8dof-localised-nl", motion, outputs=["AMzz"])


def test_a_singular_set_in_a_batch_is_nan_and_the_others_are_solved_as_alone():
    """A set whose dynamic stiffness is singular (a coordinate with no mass, stiffness or
    damping: an optimiser's trial point) gets NaN responses, as the fit's evaluator gives
    it, instead of failing the batch; the other sets are linearised as when alone."""
    from seatfit.effects import apply_effects
    from seatfit.models.spec import load_model

    spec = apply_effects(load_model("lateral-3dof-B"),
                         [{"effect": "softening", "at": "k3", "kn": 2.0e5}])
    model = build(spec)
    soft = softening_elements(model)
    f = np.arange(2, 81) * 0.125
    psd = np.full(f.size, 1.0 / (f[-1] - f[0]))
    good = model.defaults.copy()
    bad = good.copy()
    for name in ("m1", "k1", "c1", "k2", "c2"):        # coordinate x1 holds nothing
        bad[model.param_names.index(name)] = 0.0
    with pytest.raises(ModelError, match="singular"):
        model.frf(f, bad)
    out = equivalent_parameters(model, np.stack([good, bad, good]), f, psd, soft)
    alone = equivalent_parameters(model, good[None, :], f, psd, soft)[0]
    for i in (0, 2):
        np.testing.assert_allclose(out[i], alone, rtol=1e-12, atol=0)
    H = model.evaluator(f, ["apparent_mass"], singular="nan")(out)["apparent_mass"]
    assert np.isnan(H[1]).all() and np.isfinite(H[[0, 2]]).all()


def test_a_softening_spring_with_k0_at_zero_stays_at_zero():
    """k0 = 0 (a fit's trial point at the lower bound): k_eq = 0 exactly, the set's
    response is that of the model without the spring, and no NaN is made (found by the
    diagnose benchmark: the bootstrap's refit of a softening candidate failed on it)."""
    from seatfit.effects import apply_effects
    from seatfit.models.spec import load_model

    spec = apply_effects(load_model("lateral-3dof-B"),
                         [{"effect": "softening", "at": "k3", "kn": 2.0e5}])
    model = build(spec)
    f = np.arange(2, 81) * 0.125
    psd = np.full(f.size, 1.0 / (f[-1] - f[0]))
    P = model.defaults.copy()
    P[model.param_names.index("k3")] = 0.0
    out = equivalent_parameters(model, P[None, :], f, psd, softening_elements(model))[0]
    assert out[model.param_names.index("k3")] == 0.0
    linear = P.copy()
    linear[model.param_names.index("kn_k3")] = 0.0
    np.testing.assert_allclose(model.frf(f, out)["apparent_mass"],
                               model.frf(f, linear)["apparent_mass"], rtol=1e-12)

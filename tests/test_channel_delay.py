"""The delay effect at a log channel: a skew propagated through each quantity's formula.

Truths from outside the code: a force or acceleration channel that lags the true signal
by tau (samples shifted, channel(t) = true(t - tau)) and the quantity formed from the
skewed channels as the estimate stage forms it, ``(F - m_p a) / a`` and ``out / in``;
the closed forms ``(H + m_p) e^(-+j w tau) - m_p`` and ``T e^(-+j w tau)`` are written out
here from the undelayed model response.
"""

import numpy as np
import pytest

from conftest import welch_expected, write_config
from seatfit import pipeline
from seatfit.config import load_config
from seatfit.diagnose.residuals import Failure
from seatfit.diagnose.candidates import candidates, config_entry
from seatfit.diagnose.search import Candidate
from seatfit.effects import apply_effects
from seatfit.errors import ConfigError, FitError
from seatfit.fit.plan import channels, plan
from seatfit.fit.problem import Channels, FitProblem, Measured, parameter_set
from seatfit.fit.runner import run_fit
from seatfit.io.store import transaction, write_tree
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model
from seatfit.spectral.frf import FRF

FREQ = np.arange(2, 81) * 0.125               # 0.25 - 10 Hz, as the diagnose tests
MODEL = "lateral-3dof-B"
PLATE = 30.0
TAU = 0.004                                   # a 4 ms skew
ERROR = 0.01


def undelayed(outputs=("apparent_mass", "H1b")):
    return build(load_model(MODEL)).frf(FREQ, outputs=list(outputs))


def problem_with(effects, measured):
    model = build(apply_effects(load_model(MODEL), effects))
    return FitProblem(model, parameter_set(model), measured, "qe_complex")


def frf(H, units="kg"):
    return FRF(FREQ, np.asarray(H, complex), units)


def response(problem, target=0):
    return problem.responses(problem.x0)[target][0]


AM = Channels("apparent_mass", "seat_acc", "seat_force", PLATE)
T1 = Channels("transmissibility", "seat_acc", "pelvis_acc")


# -- (1) closed forms ----------------------------------------------------------------------

def test_a_force_skew_is_the_skewed_force_over_the_acceleration_plate_corrected():
    """The truth from the signals: a periodic base acceleration, the force on plate and
    body (H + m_p) a, the force channel shifted by k samples (exactly tau = k / fs);
    the apparent mass formed from the channels is (F_ch - m_p a) / a."""
    H = undelayed()["apparent_mass"]
    fs, n = 1000.0, 8000                     # 8 s period: lines every 0.125 Hz
    k = int(TAU * fs)
    lines = np.rint(FREQ * n / fs).astype(int)
    rng = np.random.default_rng(5)
    A = np.zeros(n // 2 + 1, complex)
    A[lines] = np.exp(2j * np.pi * rng.random(len(lines)))
    a = np.fft.irfft(A, n)
    F = np.zeros_like(A)
    F[lines] = (H + PLATE) * A[lines]        # the plate's inertia is in the force too
    force = np.fft.irfft(F, n)
    skewed = np.roll(force, k)               # skewed[i] = force[i - k]: lags by tau
    measured = (np.fft.rfft(skewed) - PLATE * np.fft.rfft(a))[lines] / np.fft.rfft(a)[lines]
    pb = problem_with([{"effect": "delay", "at": "seat_force", "tau_s": TAU}],
                      [Measured("s", "am", "apparent_mass", frf(H), AM)])
    assert np.allclose(response(pb), measured, rtol=1e-9, atol=1e-9)
    # ... which is (H + m_p) e^(-j w tau) - m_p, not H e^(-j w tau)
    w = 2 * np.pi * FREQ
    assert np.allclose(response(pb), (H + PLATE) * np.exp(-1j * w * TAU) - PLATE)
    assert not np.allclose(response(pb), H * np.exp(-1j * w * TAU), rtol=1e-2)


@pytest.mark.parametrize("tau", [TAU, -0.003])
def test_the_closed_forms_of_each_channel_and_quantity(tau):
    base = undelayed()
    H, T = base["apparent_mass"], base["H1b"]
    w = 2 * np.pi * FREQ
    lag = np.exp(-1j * w * tau)
    cases = {   # channel: (the AM target, the transmissibility target) it gives
        "seat_force": ((H + PLATE) * lag - PLATE, T),
        "seat_acc": ((H + PLATE) / lag - PLATE, T / lag),      # shared: one parameter
        "pelvis_acc": (H, T * lag),
    }
    for channel, (am, t1) in cases.items():
        pb = problem_with([{"effect": "delay", "at": channel, "tau_s": tau}],
                          [Measured("s", "am", "apparent_mass", frf(H), AM),
                           Measured("s", "t1", "H1b", frf(T, "1"), T1)])
        assert f"tau_{channel}" in pb.names
        assert np.allclose(response(pb, 0), am, rtol=1e-12), channel
        assert np.allclose(response(pb, 1), t1, rtol=1e-12), channel
    # skews on both channels add: e^(-j w (tau_out - tau_in))
    pb = problem_with([{"effect": "delay", "at": "seat_force", "tau_s": tau},
                       {"effect": "delay", "at": "seat_acc", "tau_s": 0.002}],
                      [Measured("s", "am", "apparent_mass", frf(H), AM)])
    both = (H + PLATE) * np.exp(-1j * w * (tau - 0.002)) - PLATE
    assert np.allclose(response(pb), both, rtol=1e-12)


def test_the_output_delay_stays_where_it_is():
    H = undelayed()["apparent_mass"]
    pb = problem_with([{"effect": "delay", "at": "apparent_mass", "tau_s": TAU}],
                      [Measured("s", "am", "apparent_mass", frf(H), AM)])
    assert np.allclose(response(pb), H * np.exp(-2j * np.pi * FREQ * TAU), rtol=1e-12)


def test_a_channel_delay_lives_in_the_spec_parameters_and_round_trips():
    spec = apply_effects(load_model(MODEL), [{"effect": "delay", "at": "seat_force",
                                              "tau_s": TAU}])
    assert dict(spec.channel_delays) == {"seat_force": "tau_seat_force"}
    p = spec.parameters["tau_seat_force"]
    assert (p.value, p.bounds, p.units) == (TAU, (-0.05, 0.05), "s")
    again = load_model(MODEL).extend(channel_delays=dict(spec.channel_delays),
                                     parameters={"tau_seat_force": {
                                         "value": TAU, "bounds": [-0.05, 0.05], "units": "s"}})
    assert dict(again.channel_delays) == dict(spec.channel_delays)
    assert "channel_delays:\n  seat_force: tau_seat_force\n" in spec.to_yaml()
    with pytest.raises(ConfigError, match="outside"):
        apply_effects(load_model(MODEL), [{"effect": "delay", "at": "seat_force",
                                           "tau_s": 0.06}])


def test_an_unknown_at_names_the_outputs_and_the_channels(study):
    path, config = study
    config["model"] = {"name": MODEL, "effects": [{"effect": "delay", "at": "seat_forse"}]}
    config["fit"] = {"targets": ["am"]}
    cfg = load_config(write_config(path, config))
    model = build(apply_effects(load_model(MODEL), cfg.model.effects))
    spectra = {"s1": {"am": frf(undelayed()["apparent_mass"])}}
    with pytest.raises(FitError) as err:
        plan(cfg, spectra, model)
    text = str(err.value)
    assert "seat_forse" in text and "apparent_mass, H1b, H2b, H3b" in text
    assert "channels: seat_acc, seat_force" in text
    with pytest.raises(ConfigError, match="outputs: apparent_mass"):
        apply_effects(load_model(MODEL), [{"effect": "delay", "at": "seat force"}])


def test_plan_takes_the_channels_and_plate_mass_from_the_config(study):
    """... and one tau_<channel> acts on every quantity and session that uses it."""
    path, config = study
    config["sessions"] = [dict(config["sessions"][0], id=s) for s in ("s1", "s2")]
    config["model"] = {"name": MODEL, "effects": [{"effect": "delay", "at": "seat_acc",
                                                   "tau_s": TAU}]}
    config["fit"] = {"targets": ["am", {"quantity": "torso", "output": "H2b"}],
                     "per": "joint"}
    cfg = load_config(write_config(path, config))
    assert channels(cfg)["am"] == Channels("apparent_mass", "seat_acc", "seat_force", 32.2)
    assert channels(cfg)["torso"] == Channels("transmissibility", "seat_acc", "torso_acc")
    base = undelayed(("apparent_mass", "H2b"))
    spectra = {s: {"am": frf(base["apparent_mass"]), "torso": frf(base["H2b"], "1")}
               for s in ("s1", "s2")}
    model = build(apply_effects(load_model(MODEL), cfg.model.effects))
    ((unit, pb),) = plan(cfg, spectra, model)
    assert unit == "joint" and pb.names.count("tau_seat_acc") == 1
    lead = np.exp(2j * np.pi * FREQ * TAU)            # the denominator lags: e^(+j w tau)
    want = {"am": (base["apparent_mass"] + 32.2) * lead - 32.2, "torso": base["H2b"] * lead}
    for m, H in zip(pb.measured, pb.responses(pb.x0)):
        assert np.allclose(H[0], want[m.quantity], rtol=1e-12), m.label
    assert len(pb.measured) == 4


# -- (2) recovery --------------------------------------------------------------------------

TRUTH = {"k1": 1.15, "c1": 0.9, "k2": 1.1, "m2": 0.92}      # factors on the catalog values


def skewed_study(study, tau=TAU, magnitudes=(0.3, 0.98, 1.92), seed=0, effects=()):
    """A study whose /spectra are the apparent mass of lateral-3dof-B (values TRUTH times
    the catalog's) seen through a force channel lagging by ``tau``, 1 % noise."""
    path, config = study
    config["sessions"] = [dict(config["sessions"][0], id=f"e{i + 1}", magnitude=m)
                          for i, m in enumerate(magnitudes)]
    config["estimate"]["quantities"][0]["plate_mass_kg"] = PLATE
    config["model"] = {"name": MODEL, "effects": list(effects)}
    config["fit"] = {"targets": ["am"], "objective": "qe_complex", "optimizer": "multistart",
                     "seed": 3, "per": "session"}
    write_config(path, config)
    spec = load_model(MODEL)
    truth = {n: p.value * TRUTH.get(n, 1.0) for n, p in spec.parameters.items()}
    def skewed_of(f):
        H = build(spec).frf(f, truth, outputs=["apparent_mass"])["apparent_mass"]
        return (H + PLATE) * np.exp(-2j * np.pi * f * tau) - PLATE
    skewed = welch_expected(skewed_of, FREQ)     # as a Hann Welch estimate expects it
    rng = np.random.default_rng(seed)
    spectra = {}
    for m in magnitudes:
        noise = rng.standard_normal(len(FREQ)) + 1j * rng.standard_normal(len(FREQ))
        psd = np.full(len(FREQ), m ** 2 / (FREQ[-1] - FREQ[0]))
        spectra[f"e{len(spectra) + 1}"] = {"am": FRF(
            FREQ, skewed + ERROR * np.abs(skewed) * noise, "kg",
            np.full(len(FREQ), 0.99), np.full(len(FREQ), ERROR), 20, psd)}
    return path, spectra


def fitted(path, spectra, at):
    cfg = load_config(path)
    model = build(apply_effects(load_model(MODEL), [{"effect": "delay", "at": at}]))
    out = []
    for i, (unit, problem) in enumerate(plan(cfg, spectra, model)):
        rng = np.random.default_rng(i)
        out.append(run_fit(problem, optimizer="gradient", options={}, seed=1, rng=rng,
                           unit=unit))
    return out


def test_a_force_channel_skew_is_recovered_by_the_delay_at_the_force_channel(study):
    path, spectra = skewed_study(study, magnitudes=(1.0,))
    (fit,) = fitted(path, spectra, "seat_force")
    tau = fit.params["tau_seat_force"].value
    assert tau == pytest.approx(TAU, rel=0.05)
    # the output-level delay is the wrong model: with a delay over twice too long it
    # misses the data beyond their random error, where the channel's delay reaches them
    (out,) = fitted(path, spectra, "apparent_mass")
    assert fit.verdict.noise_floor == "reached"
    assert out.verdict.noise_floor == "not reached"
    assert out.params["tau_apparent_mass"].value > 2 * TAU


def test_diagnose_names_the_delay_at_the_force_channel(study):
    path, spectra = skewed_study(study, magnitudes=(1.0,))
    cfg = load_config(path)
    with transaction(cfg.output, study=cfg.study, config_text=cfg.text) as f:
        root = f.create_group("spectra")
        for sid, by_q in spectra.items():
            write_tree(root.create_group(sid).create_group("am"), by_q["am"].to_tree())
    pipeline.fit(path)
    out = pipeline.diagnose(path)
    top = out["suggestions"][0]
    assert (top["effect"], top["at"]) == ("delay", "seat_force"), out["suggestions"][:3]
    assert top["significant"]
    assert top["params"]["tau_seat_force"] == pytest.approx(TAU, rel=0.05)
    ats = [(s["effect"], s["at"]) for s in out["suggestions"]]
    assert ("delay", "apparent_mass") in ats
    assert ("delay", "seat_acc") not in ats     # the same model as seat_force (-tau)


# -- candidates and config entries ----------------------------------------------------------

def _failure(q, tau=0.003):
    return Failure("s1", q, (1.0, 9.0), "phase_drift", 8.0, {"tau_s": tau, "offset": 0j})


def test_channel_candidates_are_added_once_per_distinct_model():
    spec = load_model(MODEL)
    kinds = {"am": "apparent_mass", "t1": "transmissibility"}

    def delays(outputs, chans, failing):
        cands = candidates(spec, [_failure(q) for q in failing], kinds, outputs, {}, chans)
        return [(c.at, c.effect["tau_s"]) for c in cands if c.name == "delay"]

    # AM alone with a plate: output delay, force channel; the acceleration channel is
    # the force channel's model with -tau
    assert delays({"am": "apparent_mass"}, {"am": AM}, ["am"]) == [
        ("apparent_mass", 0.003), ("seat_force", 0.003)]
    # no plate mass: every channel delay of a lone AM is its output delay
    bare = Channels("apparent_mass", "seat_acc", "seat_force", 0.0)
    assert delays({"am": "apparent_mass"}, {"am": bare}, ["am"]) == [("apparent_mass", 0.003)]
    # AM and T1 share the seat acceleration: its skew acts on both, a model of its own;
    # T1's output channel is T1's output delay
    both = delays({"am": "apparent_mass", "t1": "H1b"}, {"am": AM, "t1": T1}, ["am", "t1"])
    assert both == [("apparent_mass", 0.003), ("seat_force", 0.003), ("seat_acc", -0.003),
                    ("H1b", 0.003)]
    # without channels (an older caller): the output delays only
    assert delays({"am": "apparent_mass"}, None, ["am"]) == [("apparent_mass", 0.003)]


def test_config_entry_of_a_channel_candidate():
    cand = Candidate({"effect": "delay", "at": "seat_force", "tau_s": 0.01},
                     params={"tau_seat_force": 0.0041})
    entry = config_entry(cand)
    assert entry == {"effect": "delay", "at": "seat_force", "tau_s": 0.0041}
    spec = apply_effects(load_model(MODEL), [entry])
    assert spec.parameters["tau_seat_force"].value == 0.0041

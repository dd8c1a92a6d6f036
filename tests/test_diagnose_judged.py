"""Diagnose judged on data made outside the model's frequency domain: a Welch estimate's
blurring is not an effect, a phase-only effect counts under a modulus objective, an
implausible fit is never first, and a second run gives the same answer.

The Welch cases are time histories: a white seat acceleration filtered by the exact
model response in the frequency domain (a periodic record, so the filtering is exact),
plus output noise shaped like the response (a flat coherence), estimated by the Welch
estimator as a lab would. Their truths are the model's parameters and scipy's FFT.
"""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import write_config
from seatfit import pipeline
from seatfit.cli import main
from seatfit.config import load_config
from seatfit.io.store import transaction, write_tree
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model
from seatfit.spectral.frf import FRF, estimate_frf

FS_HZ = 64.0
NPERSEG = 512                                  # 0.125 Hz lines
BAND_HZ = (0.5, 10.0)


def welch_record(H_of, n_samples, noise_ratio, rng):
    """(input, output) time histories: output = H * input (exact, periodic) + noise
    shaped like the output with rms ``noise_ratio`` of it (coherence 1 / (1 + r²))."""
    f = np.fft.rfftfreq(n_samples, 1 / FS_HZ)
    H = np.zeros(f.size, complex)
    H[1:] = H_of(f[1:])
    H[0] = H[1].real
    x = rng.standard_normal(n_samples)
    y = np.fft.irfft(H * np.fft.rfft(x), n_samples)
    n = np.fft.irfft(np.abs(H) * np.fft.rfft(rng.standard_normal(n_samples)), n_samples)
    return x, y + noise_ratio * n


def welch_apparent_mass(model, params, averages, rng):
    """The H1 Hann-window estimate of ``model``'s apparent mass at ``params`` from
    ``averages`` half-overlapping segments of a ``welch_record`` (coherence 0.999), in
    BAND_HZ."""
    x, y = welch_record(lambda f: model.frf(f, params, outputs=["apparent_mass"])
                        ["apparent_mass"], averages * NPERSEG // 2, 0.0316, rng)
    return estimate_frf(x, y, fs=FS_HZ, window="hann", nperseg=NPERSEG, noverlap=NPERSEG // 2,
                        detrend="constant", estimator="H1", units="kg").band(*BAND_HZ)


def write_study(study, model_dict, frfs, fit_extra=None):
    """The study config and a store whose /spectra hold ``frfs`` ({session: {q: FRF}})."""
    path, config = study
    config["sessions"] = [dict(config["sessions"][0], id=s) for s in frfs]
    config["model"] = model_dict
    config["fit"] = {"targets": ["am"], "objective": "qe_complex", "optimizer": "multistart",
                     "seed": 3, "per": "session", **(fit_extra or {})}
    config["estimate"]["window"] = "hann"
    write_config(path, config)
    cfg = load_config(path)
    with transaction(cfg.output, study=cfg.study, config_text=cfg.text) as f:
        root = f.create_group("spectra")
        for s, by_q in frfs.items():
            for q, frf in by_q.items():
                write_tree(root.require_group(s).create_group(q), frf.to_tree())
    pipeline.fit(path)
    return path


def test_a_sharp_lightly_damped_control_estimated_by_welch_gives_no_suggestion(study):
    """lateral-3dof-B as published, 480 averages at coherence 0.999 (random error about
    0.12 %): the Hann window's blurring of the apparent-mass peak (about 0.9 %) exceeds
    the random error, so the truth itself misses the estimate by 6 sigma; nothing is
    missing from the model, and nothing may be suggested."""
    spec = load_model("lateral-3dof-B")
    params = {n: p.value for n, p in spec.parameters.items()}
    model = build(spec)
    rng = np.random.default_rng(20261221)
    frf = welch_apparent_mass(model, params, 480, rng)
    assert np.median(frf.random_error) < 0.002
    truth = model.frf(frf.freq_hz, params, outputs=["apparent_mass"])["apparent_mass"]
    z = np.abs(frf.H - truth) / (frf.random_error * np.abs(frf.H))
    assert z.max() > 4          # the blurring shows: the truth itself misses the estimate
    path = write_study(study, {"name": "lateral-3dof-B"}, {"e1": {"am": frf}})
    out = pipeline.diagnose(path)
    assert not [s for s in out["suggestions"] if s["significant"]], out["suggestions"][:3]


def test_the_window_bias_taken_out_leaves_the_truth_at_the_random_error_of_a_welch_estimate():
    """The chi-square of the true model against a Welch estimate at coherence 0.999 is far
    above its expectation; against the estimate with the window's predicted blurring of
    the truth taken out (``spectral.resolution``, complex) it is at its expectation (2 per
    line: real and imaginary parts), within 3 of its standard deviations (lines
    correlated: N_eff)."""
    from seatfit.spectral.resolution import dense_grid, expected_estimate
    spec = load_model("lateral-3dof-B")
    params = {n: p.value for n, p in spec.parameters.items()} | {"c1": 300.0}
    model = build(spec)

    def H_of(f):
        return model.frf(f, params, outputs=["apparent_mass"])["apparent_mass"]
    frf = welch_apparent_mass(model, params, 960, np.random.default_rng(3))
    truth = H_of(frf.freq_hz)
    dense, _ = dense_grid(frf.freq_hz, "hann")
    blur = expected_estimate(H_of(np.maximum(np.abs(dense), 1e-6)), frf.freq_hz.size,
                             "hann") - truth
    sigma = frf.random_error * np.abs(frf.H)
    n, n_eff = 2 * frf.freq_hz.size, 2 * frf.freq_hz.size * frf.independent_fraction
    spread = np.sqrt(2 * n_eff) * n / n_eff
    raw = np.sum(np.abs(frf.H - truth) ** 2 / sigma ** 2)
    judged = np.sum(np.abs(frf.H - blur - truth) ** 2 / sigma ** 2)
    assert raw > n + 4 * spread
    assert abs(judged - n) < 3 * spread


def test_fitted_through_the_window_the_truth_is_in_the_fits_confidence_region():
    """lateral-3dof-B as published, 480 averages at coherence 0.999, two records. Fitted
    by chi-square to the estimate itself, the fit absorbs the Hann window's blurring of
    the 4 Hz peak and the truth lies far outside its confidence region. Fitted with the
    model's expected Welch estimate compared at every evaluation (FitProblem's
    ``expected_windows``: the exact footing of ``diagnose.exact``), the truth lies inside:
    chi2(truth) - chi2(fit) is chi-square with p degrees of freedom, scaled by N / N_eff
    for the correlated lines, under its mean plus 4 of its standard deviations."""
    from seatfit.fit.problem import FitProblem, Measured, parameter_set
    from seatfit.fit.runner import run_fit
    from seatfit.fit.verdict import scaled_residuals
    spec = load_model("lateral-3dof-B")
    params = {n: p.value for n, p in spec.parameters.items()}
    model = build(spec)
    rng = np.random.default_rng(11)
    for _ in range(2):
        frf = welch_apparent_mass(model, params, 480, rng)
        gap = {}
        for window in (None, "hann"):
            problem = FitProblem(model, parameter_set(model, initial=params),
                                 [Measured("e1", "am", "apparent_mass", frf)], "qe_complex",
                                 weights="inverse_variance",
                                 expected_windows={"am": window} if window else None)
            fit = run_fit(problem, optimizer="gradient", options={"ftol": 1e-10}, seed=0,
                          rng=np.random.default_rng(0), unit="e1")

            def chi2(values):
                r = scaled_residuals(problem, np.array([values[n] for n in problem.names]))
                return float(r @ r)
            gap[window] = chi2(params) - chi2({n: fit.params[n].value for n in problem.names})
        p = len(problem.names)
        bound = (p + 4 * np.sqrt(2 * p)) / frf.independent_fraction
        assert gap["hann"] < bound, gap
        assert gap[None] > 2 * bound, gap


def test_a_transmissibility_delay_is_significant_under_a_modulus_objective(study):
    """A 12 ms delay on the head (m3) transmissibility, fitted by moduli only: the
    candidates are scored on the phase too, so the delay is found and significant."""
    spec = load_model("lateral-3dof-B")
    model = build(spec)
    params = {n: p.value for n, p in spec.parameters.items()}
    freq = np.arange(4, 161) * 0.0625
    rng = np.random.default_rng(7)
    frfs = {}
    for s in ("e1", "e2"):
        H = model.frf(freq, params, outputs=["H3b"])["H3b"] * np.exp(-2j * np.pi * freq * 0.012)
        e = np.full(freq.size, 0.01)
        H = H + e * np.abs(H) * (rng.standard_normal(freq.size) + 1j * rng.standard_normal(freq.size))
        frfs[s] = {"torso": FRF(freq, H, "1", np.full(freq.size, 0.99), e, 40)}
    path = write_study(study, {"name": "lateral-3dof-B"}, frfs,
                       {"targets": [{"quantity": "torso", "output": "H3b"}],
                        "objective": "qe_modulus"})
    out = pipeline.diagnose(path)
    top = next(s for s in out["suggestions"] if s["significant"])
    assert top["effect"] == "delay" and top["at"] in ("H3b", "torso_acc")
    tau = next(v for k, v in top["params"].items() if k.startswith("tau_"))
    assert abs(tau) == pytest.approx(0.012, rel=0.05)


def test_diagnose_twice_gives_the_same_answer(study):
    """The second run judges the baseline the first one did (never its candidates)."""
    spec = load_model("lateral-3dof-B")
    model = build(spec)
    params = {n: p.value for n, p in spec.parameters.items()}
    freq = np.arange(4, 161) * 0.0625
    rng = np.random.default_rng(11)
    H = model.frf(freq, params, outputs=["apparent_mass"])["apparent_mass"] \
        * np.exp(-2j * np.pi * freq * 0.01)
    e = np.full(freq.size, 0.01)
    H = H + e * np.abs(H) * (rng.standard_normal(freq.size) + 1j * rng.standard_normal(freq.size))
    path = write_study(study, {"name": "lateral-3dof-B"},
                       {"e1": {"am": FRF(freq, H, "kg", np.full(freq.size, 0.99), e, 40)}})
    runs = [CliRunner().invoke(main, ["diagnose", str(path), "--json"]) for _ in range(2)]
    assert all(r.exit_code == 0 for r in runs), runs[0].output
    first, second = (json.loads(r.output) for r in runs)
    assert first == second
    assert first["suggestions"][0]["effect"] == "delay"


def test_the_baseline_refitted_to_the_estimate_without_its_own_blurring_reaches_the_floor(
        study):
    """A Welch estimate of lateral-3dof-B with a sharp apparent-mass peak (c1 = 300 N s/m,
    1920 averages, coherence 0.999, 0.125 Hz lines). Fitted to the estimate as it is, the
    right model misses it by more than 4 standard deviations of chi-square/n (lines
    correlated: N_eff): the window's blurring is no noise. Refitted to the estimate with
    its own blurring taken out (``search.judged_reference``: the blurring at the baseline
    refitted so), the residuals are at the random error: chi-square per real and
    imaginary part at its expectation for p fitted parameters, 1 - p / N_eff, within 3
    standard deviations, and c1 is within 3 % of the truth."""
    from seatfit.diagnose.search import judged_reference, refit
    from seatfit.fit.verdict import scaled_residuals
    from seatfit.stages.records import read_fits, read_spectra
    spec = load_model("lateral-3dof-B")
    truth = {n: p.value for n, p in spec.parameters.items()} | {"c1": 300.0}
    model = build(spec)
    frf = welch_apparent_mass(model, truth, 1920, np.random.default_rng(4))
    path = write_study(study, {"name": "lateral-3dof-B"}, {"e1": {"am": frf}})
    cfg = load_config(path)
    raw = read_spectra(cfg.output)
    (fit,) = read_fits(cfg.output).values()
    n, n_eff = 2 * frf.freq_hz.size, 2 * frf.freq_hz.size * frf.independent_fraction
    spread = np.sqrt(2 / n_eff)                         # sd of chi-square / n

    def mean_r2(pairs):
        ((problem, f),) = pairs
        r = scaled_residuals(problem, np.array([f.params[k].value for k in problem.names]))
        assert r.size == n                          # real and imaginary parts
        return float(r @ r) / n
    as_is = refit(cfg, raw, model, {fit.unit: fit.values}, per="session", chi2=True)
    assert mean_r2(as_is) > 1 + 4 * spread
    _, judged = judged_reference(cfg, raw, model, {fit.unit: fit.values}, per="session",
                                 seed=1)
    expected = 1 - len(judged[0][0].names) / n_eff
    assert abs(mean_r2(judged) - expected) < 3 * spread
    assert judged[0][1].params["c1"].value == pytest.approx(300.0, rel=0.03)


def test_a_degenerate_chi_square_fit_is_refitted_over_the_box_to_the_truth(study):
    """foreaft-C with a real third body (m3 8 kg on 8 000 N/m, 5 Hz; c3 150 N s/m, damping
    ratio 0.3) in a Welch estimate of its apparent mass. A chi-square fit started with
    that body collapsed (m3 and k3 at 0) stays degenerate, a local optimum: m3 on its
    bound (1e-4 kg), its chi-square 300 times the refit's. ``baseline.undegenerated``
    refits it over the whole box: kept (a lower chi-square), nothing left on a bound,
    and m3, k3 within 10 % of the truth (measured: 4 %)."""
    from seatfit.diagnose.baseline import undegenerated
    from seatfit.diagnose.judge import degenerated
    from seatfit.diagnose.search import refit
    from seatfit.stages.records import read_spectra
    spec = load_model("foreaft-C")
    truth = {n: p.value for n, p in spec.parameters.items()} | {
        "m3": 8.0, "k3": 8000.0, "c3": 150.0}
    model = build(spec)
    frf = welch_apparent_mass(model, truth, 480, np.random.default_rng(5))
    path = write_study(study, {"name": "foreaft-C"}, {"e1": {"am": frf}})
    cfg = load_config(path)
    raw = read_spectra(cfg.output)
    local = refit(cfg, raw, model, {"e1": truth | {"m3": 0.0, "k3": 0.0}}, per="session",
                  chi2=True)
    assert degenerated(local[0][1])                   # the condition holds
    ((_, fit),), (note,) = undegenerated(cfg, raw, model, local, per="session", seed=1)
    assert note["kept"] and fit.value < local[0][1].value and not degenerated(fit)
    assert fit.params["m3"].value == pytest.approx(8.0, rel=0.10)
    assert fit.params["k3"].value == pytest.approx(8000.0, rel=0.10)


def test_a_session_stopped_in_another_basin_is_refitted_from_the_other_sessions_fit(study):
    """lateral-3dof-B with an attached mass at m1 (2.5 kg at 6 Hz, damping ratio 0.2),
    two sessions of Welch estimates (480 averages, their own noise). Judged as
    ``refine.own_blur`` judges a candidate, session e1 started from 15 kg at 1.5 Hz stays
    in that basin (at 0.9 Hz), e2 started at the truth finds it. ``other_sessions``
    refits e1 from e2's fit: its chi-square falls, its resonance comes
    within 5 % of the truth and its mass within 10 % (four noise draws, these and three
    fresh ones: 5.98-6.02 Hz, 2.45-2.68 kg); e2 is kept."""
    import math
    from types import SimpleNamespace
    from seatfit.diagnose.refine import other_sessions
    from seatfit.diagnose.search import judged_reference
    from seatfit.effects import apply_effects
    from seatfit.stages.records import read_spectra
    spec = load_model("lateral-3dof-B")
    spec_c = apply_effects(spec, [{"effect": "attached_mass", "at": "m1"}])
    model_c = build(spec_c)

    def effect(m, f0, zeta=0.2):
        k = m * (2 * math.pi * f0) ** 2
        return {"m_a_m1": m, "k_a_m1": k, "c_a_m1": 2 * zeta * math.sqrt(k * m)}

    truth = {n: p.value for n, p in spec_c.parameters.items()} | effect(2.5, 6.0)
    frfs = {s: {"am": welch_apparent_mass(model_c, truth, 480, np.random.default_rng(i))}
            for i, s in enumerate(("e1", "e2"))}
    cfg = load_config(write_study(study, {"name": "lateral-3dof-B"}, frfs))
    raw = read_spectra(cfg.output)
    _, pairs = judged_reference(cfg, raw, model_c, {"e1": truth | effect(15.0, 1.5),
                                                    "e2": truth}, per="session", seed=1,
                                exact=True)

    def f0(fit):
        return math.sqrt(fit.params["k_a_m1"].value / fit.params["m_a_m1"].value) / (2 * math.pi)
    (_, e1), (_, e2) = pairs
    assert f0(e1) < 2.0 and f0(e2) == pytest.approx(6.0, rel=0.05)      # the condition
    ctx = SimpleNamespace(cfg=cfg, raw_spectra=raw, model=build(spec), per="session", seed=1)
    (_, new1), (_, new2) = other_sessions(ctx, model_c, pairs)
    assert new1.value < e1.value and new2 is e2
    assert f0(new1) == pytest.approx(6.0, rel=0.05)
    assert new1.params["m_a_m1"].value == pytest.approx(2.5, rel=0.10)

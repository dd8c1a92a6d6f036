"""Simulator: exact linear discretisation, the softening spring, instruments, round trips.

Truths come from outside the code under test: scipy.integrate.solve_ivp on the same
equations, closed-form chain FRFs built here by hand, and the statistical linearisation
of the quadratic spring (E|x|^3 = 2 sqrt(2/pi) sigma^3 for a Gaussian x).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize
from click.testing import CliRunner
from scipy.integrate import solve_ivp

from seatfit import pipeline
from seatfit.cli.simulate import simulate_command
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model, spec_from_dict
from seatfit.simulate import SimulationError, random_excitation, simulate, sine_sweep
from seatfit.effects import apply_effects, parse_effect
from seatfit.errors import ConfigError
from seatfit.simulate.state_space import DiscreteLTI
from seatfit.stages.simulate import simulate_study
from seatfit.spectral.frf import estimate_frf

# tolerances in one place
TOL_SOLVE_IVP = 1e-5        # relative to the largest value, linear and nonlinear
TOL_STEADY_FRF = 2e-3       # FOH vs exact FRF below 10 Hz at 1 kHz
SIGMA_BOUND = 3.0           # closure: |error| within 3 random-error bounds ...
FRACTION_WITHIN = 0.95      # ... on at least this fraction of the lines
RE_VALID = 0.2              # where the first-order random error formula holds
SOFTENING_TOL = 0.10        # statistical linearisation of the stiffness drop


def sdof_spec(kn=0.0, localised=False):
    """A mass on a (softening) spring-damper over a rigid frame, vertical."""
    outputs = {"am": {"kind": "apparent_mass"}, "T1": {"kind": "transmissibility",
                                                      "body": "m1"}}
    if localised:
        outputs["am_k1"] = {"kind": "apparent_mass", "elements": ["k1"]}
    return spec_from_dict({
        "name": "sdof-soft", "direction": "z", "coordinates": ["z1"],
        "bodies": {"frame": {"mass": "m0", "moves_with": "base"},
                   "m1": {"mass": "m1", "position": "z1"}},
        "elements": [{"type": "spring_damper", "between": ["base", "m1"], "k": "k1",
                      "c": "c1", "kn": "kn1"}],
        "outputs": outputs,
        "parameters": {
            "m0": {"value": 5.0, "bounds": [0, 100], "units": "kg"},
            "m1": {"value": 50.0, "bounds": [0, 100], "units": "kg"},
            "k1": {"value": 5.0e4, "bounds": [0, 1e6], "units": "N/m"},
            "c1": {"value": 900.0, "bounds": [0, 1e4], "units": "N s/m"},
            "kn1": {"value": kn, "bounds": [-1e9, 1e9], "units": "N/m^2"}}})


def chain_frf(freq_hz, p):
    """Closed-form lateral-3dof-B (+ optional base-attached mass): AM and H1b..H3b."""
    w = 2 * np.pi * np.asarray(freq_hz)
    z1, z2, z3 = (p["k1"] + 1j * w * p["c1"], p["k2"] + 1j * w * p["c2"],
                  p["k3"] + 1j * w * p["c3"])
    out = {"H1b": [], "H2b": [], "H3b": []}
    for i, wi in enumerate(w):
        dyn = np.array([[z1[i] + z2[i] - wi ** 2 * p["m1"], -z2[i], 0],
                        [-z2[i], z2[i] + z3[i] - wi ** 2 * p["m2"], -z3[i]],
                        [0, -z3[i], z3[i] - wi ** 2 * p["m3"]]])
        y = np.linalg.solve(dyn, [z1[i], 0, 0])       # per unit base displacement
        for k, name in enumerate(("H1b", "H2b", "H3b")):
            out[name].append(y[k])
    out = {k: np.array(v) for k, v in out.items()}
    out["apparent_mass"] = p["m_f"] + sum(p[m] * out[h] for m, h in
                                          (("m1", "H1b"), ("m2", "H2b"), ("m3", "H3b")))
    return out


# ---- signals ------------------------------------------------------------------------
def test_random_excitation_has_target_rms_band_and_consistent_integrals():
    motion = random_excitation(20.0, 1000.0, 0.98, np.random.default_rng(4), (0.25, 30.0))
    assert motion.rms() == pytest.approx(0.98, rel=1e-12)
    freq = np.fft.rfftfreq(motion.n_samples, 1e-3)
    acc = np.fft.rfft(motion.acceleration)
    outside = (freq < 0.25) | (freq > 30.0)
    assert np.max(np.abs(acc[outside])) < 1e-9 * np.max(np.abs(acc))
    jw = 2j * np.pi * freq[~outside]
    vel = np.fft.rfft(motion.velocity)[~outside]
    disp = np.fft.rfft(motion.displacement)[~outside]
    assert np.allclose(jw * vel, acc[~outside], rtol=1e-9, atol=1e-9)
    assert np.allclose(jw ** 2 * disp, acc[~outside], rtol=1e-9, atol=1e-9)
    again = random_excitation(20.0, 1000.0, 0.98, np.random.default_rng(4), (0.25, 30.0))
    assert np.array_equal(again.acceleration, motion.acceleration)


def test_sine_sweep_integrals_are_consistent():
    motion = sine_sweep(10.0, 1000.0, 2.0, 0.5, 20.0)
    assert np.max(np.abs(motion.acceleration)) <= 2.0
    mean_acc = 0.5 * (motion.acceleration[1:] + motion.acceleration[:-1])   # trapezoid
    assert np.allclose(np.diff(motion.velocity) / 1e-3, mean_acc, rtol=0, atol=1e-9)
    mean_vel = 0.5 * (motion.velocity[1:] + motion.velocity[:-1])
    assert np.allclose(np.diff(motion.displacement) / 1e-3, mean_vel, rtol=0, atol=1e-9)
    assert abs(motion.velocity.mean()) < 1e-12 and abs(motion.displacement.mean()) < 1e-12


def test_bad_excitation_arguments_raise():
    with pytest.raises(SimulationError, match="band_hz"):
        random_excitation(10.0, 100.0, 1.0, np.random.default_rng(0), (0.25, 60.0))
    with pytest.raises(SimulationError, match="rms"):
        random_excitation(10.0, 100.0, -1.0, np.random.default_rng(0))


# ---- exact linear discretisation ----------------------------------------------------
@pytest.mark.parametrize("modal", [True, False])
def test_first_order_hold_is_exact_against_solve_ivp(modal):
    rng = np.random.default_rng(2)
    n = 4
    a = rng.standard_normal((2 * n, 2 * n))
    a -= (np.max(np.linalg.eigvals(a).real) + 2.0) * np.eye(2 * n)     # stable
    b = rng.standard_normal((2 * n, 2))
    fs, count = 200.0, 400
    t = np.arange(count) / fs
    w = np.vstack([np.sin(7 * t), np.cos(3 * t) * t])
    x0 = rng.standard_normal(2 * n)
    lti = DiscreteLTI(a, b, 1 / fs)
    if not modal:
        import scipy.linalg
        lti.modal = False
        lti.t, lti.q = scipy.linalg.schur(lti.phi.astype(complex), output="complex")
    x = lti.simulate(w, x0)

    def rhs(tt, y):
        return a @ y + b @ np.array([np.interp(tt, t, w[0]), np.interp(tt, t, w[1])])
    ref = solve_ivp(rhs, (0, t[-1]), x0, t_eval=t, rtol=1e-11, atol=1e-13,
                    max_step=1 / fs).y
    assert np.max(np.abs(x - ref)) < TOL_SOLVE_IVP * np.max(np.abs(ref))


def test_linear_steady_state_equals_closed_form_frf():
    motion = random_excitation(16.0, 1000.0, 1.0, np.random.default_rng(8), (0.2, 30.0))
    response = simulate("lateral-3dof-B", motion)
    freq = np.fft.rfftfreq(motion.n_samples, 1e-3)
    acc = np.fft.rfft(motion.acceleration)
    sel = (freq >= 0.25) & (freq <= 10.0)
    p = {k: v.value for k, v in load_model("lateral-3dof-B").parameters.items()}
    truth = chain_frf(freq[sel], p)
    assert response.units == {"apparent_mass": "N", "H1b": "m/s^2", "H2b": "m/s^2",
                              "H3b": "m/s^2"}
    for name, h in truth.items():
        got = np.fft.rfft(response.outputs[name])[sel] / acc[sel]
        assert np.max(np.abs(got - h) / np.abs(h)) < TOL_STEADY_FRF, name


# ---- the softening spring -----------------------------------------------------------
def _sdof_reference(motion, kn, k=5.0e4, c=900.0, m=50.0):
    t = motion.t

    def rhs(tt, y):
        u = np.interp(tt, t, motion.displacement)
        v = np.interp(tt, t, motion.velocity)
        d, dv = y[0] - u, y[1] - v
        return [y[1], -(k * d - kn * d * abs(d) + c * dv) / m]
    z0 = [motion.displacement[0], motion.velocity[0]]
    sol = solve_ivp(rhs, (0, t[-1]), z0, t_eval=t, rtol=1e-10, atol=1e-13, max_step=1e-3)
    return sol.y[0] - motion.displacement, sol.y[1] - motion.velocity


@pytest.mark.parametrize("method", ["relaxation", "rk4"])
def test_softening_spring_matches_solve_ivp(method):
    kn = 5.0e6
    motion = random_excitation(3.0, 1000.0, 1.92, np.random.default_rng(3), (0.25, 30.0))
    response = simulate(sdof_spec(kn, localised=True), motion, method=method, lead_in_s=0)
    d_ref, dv_ref = _sdof_reference(motion, kn)
    delta = response.stretch["k1"]
    tol = 1e-3 if method == "relaxation" else TOL_SOLVE_IVP      # 2nd vs 4th order
    assert np.max(np.abs(delta - d_ref)) < tol * np.max(np.abs(d_ref))
    # the forces: the element pushes the body with -tension (compression positive, so a
    # localised apparent mass tends to +m1), and the momentum balance on the plate
    tension = 5.0e4 * d_ref - kn * d_ref * np.abs(d_ref) + 900.0 * dv_ref
    scale = np.max(np.abs(tension))
    assert np.max(np.abs(response.outputs["am_k1"] + tension)) < 20 * tol * scale
    body_acc = -tension / 50.0                    # absolute acceleration of m1
    assert np.max(np.abs(response.outputs["T1"] - body_acc)) < 20 * tol * \
        np.max(np.abs(body_acc))
    assert np.max(np.abs(response.outputs["am"] - (5.0 * motion.acceleration
                                                   + 50.0 * body_acc))) < 20 * tol * scale


def _fit_stiffness(freq, measured, m0=5.0, m1=50.0, c=900.0):
    def model(k):
        w = 2 * np.pi * freq
        z = k + 1j * w * c
        return m0 + m1 * z / (z - w ** 2 * m1)
    res = scipy.optimize.minimize_scalar(
        lambda k: np.sum(np.abs(model(k) - measured) ** 2), bounds=(1e4, 1e5),
        method="bounded", options={"xatol": 1e-3})
    return res.x


def test_softening_follows_statistical_linearisation():
    """k0 - k_eq (fitted to the simulated apparent mass) = 2 sqrt(2/pi) kn sigma_delta."""
    kn, k0 = 4.0e6, 5.0e4
    rng = np.random.default_rng(11)
    drops, predicted = [], []
    for magnitude in (0.3, 0.98, 1.92):
        motion = random_excitation(60.0, 1000.0, magnitude, rng, (0.25, 30.0))
        response = simulate(sdof_spec(kn), motion)
        frf = estimate_frf(motion.acceleration, response.outputs["am"], fs=1000.0,
                           window="hann", nperseg=4000, noverlap=2000, detrend="constant",
                           estimator="H1")
        band = (frf.freq_hz >= 0.5) & (frf.freq_hz <= 15.0)
        k_eq = _fit_stiffness(frf.freq_hz[band], frf.H[band])
        sigma = response.stretch["k1"].std()
        drops.append(k0 - k_eq)
        predicted.append(np.sqrt(8 / np.pi) * kn * sigma)
    drops, predicted = np.array(drops), np.array(predicted)
    assert np.all(np.diff(drops) > 0)                      # softer at higher magnitude
    assert predicted[-1] > 0.1 * k0                         # a real effect, not noise
    assert np.all(np.abs(drops - predicted) <= SOFTENING_TOL * predicted), (drops, predicted)


def test_diverging_softening_is_a_clear_error():
    motion = random_excitation(5.0, 1000.0, 1.92, np.random.default_rng(3), (0.25, 30.0))
    with pytest.raises(SimulationError, match="stiffness at this vibration magnitude"):
        simulate(sdof_spec(3.0e7), motion)


def test_linear_engine_ignores_kn():
    a = build(sdof_spec(0.0)).frf([1.0, 5.0])
    b = build(sdof_spec(5.0e6)).frf([1.0, 5.0])
    assert np.array_equal(a["am"], b["am"])


# ---- effects for truths -------------------------------------------------------------
def test_attached_mass_effect_adds_its_resonance():
    spec = apply_effects(load_model("lateral-3dof-B"),
                         [parse_effect("attached_mass:at=base,mass_kg=4,f0_hz=7,zeta=0.0")])
    freqs = [f for f, _ in build(spec).modes()]
    assert any(abs(f - 7.0) < 1e-9 for f in freqs)       # base-attached: uncoupled, exact
    assert "ma_base" in spec.bodies
    with pytest.raises(ConfigError, match="mass"):
        apply_effects(load_model("lateral-3dof-B"), [parse_effect("attached_mass:at=base,mass=4")])


# ---- instruments and study round trip -----------------------------------------------
@pytest.fixture(scope="module")
def closure_study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("closure")
    files = simulate_study("lateral-3dof-B", folder, magnitudes=[0.98], duration_s=65.0,
                           seed=21)
    summary = pipeline.estimate(files.config)
    return files, pipeline.read_spectra(summary["store"])


def test_simulate_estimate_closes_the_loop(closure_study):
    files, spectra = closure_study
    p = files.sessions[0].params
    for quantity, output in (("am", "apparent_mass"), ("H1b", "H1b"), ("H2b", "H2b"),
                             ("H3b", "H3b")):
        frf = spectra["s01-e1"][quantity]
        truth = chain_frf(frf.freq_hz, p)[output]
        valid = frf.random_error <= RE_VALID
        assert valid.mean() > 0.75, quantity
        mag = np.abs(np.abs(frf.H) - np.abs(truth)) / np.abs(truth)
        phase = np.abs(np.angle(frf.H / truth))
        eps = frf.random_error
        for what, err in (("modulus", mag), ("phase", phase)):
            within = np.mean(err[valid] <= SIGMA_BOUND * eps[valid])
            assert within >= FRACTION_WITHIN, (quantity, what, within)


def test_logs_look_like_device_logs(closure_study):
    import pandas as pd
    files, _ = closure_study
    folder = files.config.parent
    plate = pd.read_csv(folder / files.sessions[0].logs["plate"])
    imu = pd.read_csv(folder / files.sessions[0].logs["imu"])
    assert list(plate.columns) == ["t_s", "Ay_plate", "Fy_total"]
    assert plate["t_s"].iloc[1] == pytest.approx(1e-3) and len(plate) == 65000
    assert imu["time"].iloc[0] == pytest.approx(0.25)
    assert np.median(np.diff(imu["time"])) == pytest.approx(1 / 128)
    # lateral axis in g: no gravity, rms of the order of the 0.98 m/s^2 input
    assert abs(imu["H1b_y"].mean()) < 0.02
    assert 0.3 * 0.98 / 9.80665 < imu["H1b_y"].std() < 3 * 0.98 / 9.80665
    # the plate force includes the plate's own 32.2 kg
    body = plate["Fy_total"] - 32.2 * plate["Ay_plate"]
    assert plate["Fy_total"].std() > body.std() + 10


def test_same_seed_gives_identical_logs(tmp_path):
    kwargs = dict(magnitudes=[0.3, 1.92], duration_s=8.0, seed=5, subjects=2)
    a = simulate_study("lateral-3dof-B", tmp_path / "a", **kwargs)
    b = simulate_study("lateral-3dof-B", tmp_path / "b", **kwargs)
    c = simulate_study("lateral-3dof-B", tmp_path / "c", **{**kwargs, "seed": 6})
    names = [log for s in a.sessions for log in s.logs.values()]
    assert len(names) == 8
    for name in names:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
        assert (tmp_path / "a" / name).read_bytes() != (tmp_path / "c" / name).read_bytes()
    assert a.sessions[2].params != a.sessions[0].params       # subjects differ


def test_cli_simulate_writes_a_study_and_reports_errors(tmp_path):
    runner = CliRunner()
    out = tmp_path / "study"
    result = runner.invoke(simulate_command, [
        "lateral-3dof-B", "--set", "k1=26000", "--effect",
        "attached_mass:at=base,mass_kg=4,f0_hz=7", "--magnitudes", "0.3,1.92",
        "--duration", "6", "--seed", "2", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert (out / "study.yaml").is_file() and (out / "truth.yaml").is_file()
    assert len(list((out / "data").glob("*.csv.gz"))) == 4
    import yaml
    truth = yaml.safe_load((out / "truth.yaml").read_text())
    assert truth["sessions"]["s01-e1"]["params"]["k1"] == 26000.0
    assert truth["sessions"]["s01-e1"]["params"]["m_a_base"] == 4.0
    bad = runner.invoke(simulate_command, ["lateral-3dof-B", "--effect", "bogus:at=m1",
                                           "--out", str(tmp_path / "x")])
    assert bad.exit_code == 1 and bad.output.startswith("error: --effect")
    bad = runner.invoke(simulate_command, ["lateral-3dof-B", "--magnitudes", "a,b",
                                           "--out", str(tmp_path / "x")])
    assert bad.exit_code == 1 and "--magnitudes" in bad.output

"""The localised sample study (sample_data/localised/) through configs/vertical-8dof-localised.yaml.

Truth: sample_data/truth.py, the generator's input (vertical-8dof-localised-nl at Table
4's k0 but kv = LOCALISED_KV, Table 2 for the rest, kn = LOCALISED_KN_SCALE x Table 4;
flat random excitation over LOCALISED_BAND_HZ). At a vibration magnitude the linear model that the data follow is the
truth statistically linearised at that magnitude: ``equivalent_parameters`` at the
excitation's own flat PSD, ``rms^2 / (band width)`` (the generator's design input, not
the estimate under test).

Tolerances (written down once, here):
* SUM_SIGMA: the localised apparent masses sum to the overall one within 1 random error
  of the overall one (the read-out sums the three plates, so only rounding separates them).
* AGREE_SIGMA / AGREE_FRACTION: at the lowest magnitude the estimates lie within
  3 sqrt(2) random errors (complex difference; random_error is that of |H|) of the
  linearised truth at 90 % of the lines of each quantity's band (vertical 0.25-15 Hz,
  cross-axis 1.5-15 Hz), while the zero-amplitude model (k = k0) fails at most lines of
  the vertical ones: the softening is visible already at 0.25 m/s^2.
* PEAK_HZ, PEAK_DROP_HZ: the resonance frequency of |AMzz| (parabola through the three
  highest lines) falls with magnitude, by at least one line (0.25 Hz) from 0.25 to
  1.0 m/s^2, and at 0.25 m/s^2 lies within 0.1 Hz of the linearised truth's. (At 1.0 m/s^2
  statistical linearisation softens more than the record does: 7.10 Hz against ~7.4 Hz,
  so only the lowest magnitude is compared.)
* FIT_RTOL: a Complex fit of the s01-e1 session from Table 2 (free: the vertical
  interface and viscera stiffnesses; the others fixed at their truth) recovers ktz, kfz
  and kv within 2 % and kmz within 4 % of the linearised truth. kfz's truth lies outside
  the first bounds (4.7 x its start: two re-centrings). 2 % is below the softening of
  ktz and kfz at that magnitude (3.5 % and 5 %), so the fit must see it. kmz, the least
  sensitive, carries the estimator's bias at the sharp resonance: the same fit of
  noise-free records of the linearised model through the same 0.25 Hz H1 estimate
  returns kmz +1.8 %. The fore-aft stiffnesses are not tested: eq. (1) sums squared
  differences in kg over the eight quantities, and the cross-axis ones (about 2 kg at
  most here, against 230 kg for AMzz) hardly move it (ktx +-6 % changes it by under 0.1 %).
"""

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import shipped_config
from seatfit import pipeline
from seatfit.models.mechanism import build
from seatfit.models.nonlinear import equivalent_parameters, softening_elements

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT / "sample_data"
sys.path.insert(0, str(SAMPLE))
import truth  # noqa: E402  (the sample data's hidden truth)
import make_localised_data  # noqa: E402

CONFIG = "vertical-8dof-localised.yaml"
SESSIONS = make_localised_data.session_ids()
LOCAL = {"AMzz": ("AMzzt", "AMzzm", "AMzzf"), "AMzx": ("AMzxt", "AMzxm", "AMzxf")}
SUM_SIGMA = 1.0
AGREE_SIGMA = 3 * np.sqrt(2)
AGREE_FRACTION = 0.9
PEAK_HZ = 0.1
PEAK_DROP_HZ = 0.25
FIT_RTOL = {"ktz": 0.02, "kfz": 0.02, "kv": 0.02, "kmz": 0.04}   # free in the fit test


def linearised_truth(magnitude: float) -> dict[str, float]:
    """The truth's parameters with each softening spring at its k_eq at ``magnitude``."""
    model = build(truth.localised_truth_spec())
    lo, hi = truth.LOCALISED_BAND_HZ
    f = np.arange(lo, hi + 1e-9, 0.25)
    P = equivalent_parameters(model, model.defaults[None, :], f,
                              np.full(f.size, magnitude ** 2 / (hi - lo)),
                              softening_elements(model))[0]
    fit_model = build(truth.LOCALISED_FIT_MODEL)
    return {n: float(P[model.param_names.index(n)]) for n in fit_model.param_names}


@pytest.fixture(scope="module")
def spectra(tmp_path_factory):
    config, _ = shipped_config(CONFIG, tmp_path_factory.mktemp("localised"))
    pipeline.estimate(config)
    return pipeline.read_spectra(config.parent / "store.h5")


@pytest.fixture(scope="module")
def linear():
    return build(truth.LOCALISED_FIT_MODEL)


def test_one_seed_writes_the_same_bytes(tmp_path):
    """The lowest-magnitude run, written alone, twice."""
    sid = SESSIONS[0]
    a, = make_localised_data.make_localised(tmp_path / "a", sessions=[sid])
    b, = make_localised_data.make_localised(tmp_path / "b", sessions=[sid])
    assert a == make_localised_data.log_path(tmp_path / "a", sid)
    assert a.read_bytes() == b.read_bytes()


def test_shipped_logs_are_what_the_script_writes(tmp_path):
    """Rewritten, the shipped run agrees to its last digit, but for values on a rounding
    edge: the nonlinear integrator stops within its tolerance (1e-8) of the exact record,
    so a change of the integrator may flip the last written digit of a few values."""
    sid = SESSIONS[0]
    new, = make_localised_data.make_localised(tmp_path, sessions=[sid])
    ours = pd.read_csv(new)
    shipped = pd.read_csv(make_localised_data.log_path(SAMPLE / "localised", sid))
    assert list(ours.columns) == list(shipped.columns) == list(make_localised_data.COLUMNS)
    assert ours.shape == shipped.shape == (truth.LOCALISED_DURATION_S * truth.LOCALISED_FS_HZ,
                                           len(make_localised_data.COLUMNS))
    for column in ours.columns:
        quantum = 10.0 ** -make_localised_data.DECIMALS.get(column, 3)
        diff = np.abs(ours[column] - shipped[column]).to_numpy()
        parts = len(make_localised_data.TOTALS.get(column, ("one",)))
        assert diff.max() <= parts * quantum * 1.001, column
        assert np.mean(diff > 0) < 1e-3, column


def test_plate_channels_get_their_own_noise():
    """plate_log's per-channel noise (the fore-aft channels' finer range)."""
    from seatfit.simulate import SimulationError
    from seatfit.simulate.instruments import PlateSpec, plate_log
    n = 20000
    spec = PlateSpec(fs=200.0, plate_mass_kg=0.0, force_noise_n=0.3, force_bias_n=0.0)
    frame = plate_log(200.0, {"Fz": np.zeros(n), "Fx": np.zeros(n)}, "Az", np.zeros(n),
                      np.random.default_rng(3), spec, force_noise_n={"Fx": 0.05})
    assert frame["Fz"].std() == pytest.approx(0.3, rel=0.03)
    assert frame["Fx"].std() == pytest.approx(0.05, rel=0.03)
    with pytest.raises(SimulationError, match="unknown plate channels"):
        plate_log(200.0, {"Fz": np.zeros(n)}, "Az", np.zeros(n), np.random.default_rng(3),
                  spec, force_noise_n={"Fy": 0.05})


def test_truth_lies_outside_the_first_bounds_where_stated():
    spec = build(truth.LOCALISED_FIT_MODEL).spec
    outside = [n for n, p in spec.parameters.items() if p.vary and
               not p.bounds[0] <= truth.LOCALISED_PARAMS[n] <= p.bounds[1]]
    assert outside == list(truth.LOCALISED_OUTSIDE_FIRST_BOUNDS)
    assert {n: p.value for n, p in spec.parameters.items() if p.vary} == truth.LOCALISED_TABLE2


def test_localised_apparent_masses_sum_to_the_overall_one(spectra):
    for sid in SESSIONS:
        for overall, parts in LOCAL.items():
            total = spectra[sid][overall]
            summed = sum(spectra[sid][p].H for p in parts)
            assert all(np.array_equal(spectra[sid][p].freq_hz, total.freq_hz) for p in parts)
            sigma = total.random_error * np.abs(total.H)
            assert np.max(np.abs(summed - total.H) / sigma) < SUM_SIGMA, (sid, overall)
            for p in parts:           # every plate carries a real share of the total
                share = np.median(np.abs(spectra[sid][p].H) / np.abs(total.H))
                assert share > 0.05, (sid, p, share)


def test_lowest_magnitude_matches_the_linearised_truth(spectra, linear):
    """Each of the eight quantities over its own band (vertical 0.25-15, cross 1.5-15 Hz)."""
    sid, magnitude = SESSIONS[0], truth.LOCALISED_MAGNITUDES[0]
    keq = linearised_truth(magnitude)
    k0 = {n: truth.LOCALISED_PARAMS.get(n, v) for n, v in keq.items()}
    for q, frf in spectra[sid].items():
        lo = 1.5 if q.startswith("AMzx") else 0.25
        assert frf.freq_hz[0] == pytest.approx(lo) and frf.freq_hz[-1] == pytest.approx(15.0)
        sigma = AGREE_SIGMA * frf.random_error

        def agree(params):
            model = linear.frf(frf.freq_hz, params, outputs=[q])[q]
            return np.mean(np.abs(frf.H - model) / np.abs(model) <= sigma)

        assert agree(keq) >= AGREE_FRACTION, (q, agree(keq))
        if q.startswith("AMzz"):
            assert agree(k0) < 0.7, (q, agree(k0))


def peak_hz(freq_hz, H) -> float:
    """Resonance frequency: the vertex of the parabola through log|H| at the highest line
    and its two neighbours."""
    i = int(np.argmax(np.abs(H)))
    y0, y1, y2 = np.log(np.abs(H[i - 1:i + 2]))
    return float(freq_hz[i] + 0.5 * (freq_hz[1] - freq_hz[0]) * (y0 - y2) / (y0 - 2 * y1 + y2))


def test_resonance_of_the_overall_apparent_mass_falls_with_magnitude(spectra, linear):
    peaks = [peak_hz(spectra[sid]["AMzz"].freq_hz, spectra[sid]["AMzz"].H) for sid in SESSIONS]
    assert peaks[0] > peaks[1] > peaks[2], peaks
    assert peaks[0] - peaks[2] >= PEAK_DROP_HZ, peaks
    f = np.arange(5.0, 10.0, 0.005)
    low = linear.frf(f, linearised_truth(truth.LOCALISED_MAGNITUDES[0]), outputs=["AMzz"])
    assert peaks[0] == pytest.approx(f[np.argmax(np.abs(low["AMzz"]))], abs=PEAK_HZ)


def test_the_fit_of_the_lowest_magnitude_recovers_the_stiffnesses(tmp_path, linear):
    """Free: the vertical interface and viscera stiffnesses, from Table 2; others at truth.
    The shipped fit searches the hard limits (1/8..8 x Table 2): kfz lies outside Table 2's
    half..double, where the study's re-centring reaches too."""
    keq = linearised_truth(truth.LOCALISED_MAGNITUDES[0])
    shipped = shipped_config(CONFIG, tmp_path)[1]
    fixed = {n: truth.LOCALISED_PARAMS[n] for n in truth.LOCALISED_TABLE2 if n not in FIT_RTOL}
    config, _ = shipped_config(CONFIG, tmp_path, sessions=shipped["sessions"][:1],
                               model=dict(shipped["model"], fixed=fixed))
    pipeline.estimate(config)
    (result,) = pipeline.fit(config)
    params = result["params"]
    assert sorted(n for n, p in params.items() if p["vary"]) == sorted(FIT_RTOL)
    for n, rtol in FIT_RTOL.items():
        assert params[n]["value"] == pytest.approx(keq[n], rel=rtol), (n, params[n], keq[n])
        assert not params[n]["at_bound"], n
    for n in ("ktz", "kfz"):           # the softening at 0.25 m/s^2 is seen, not k0
        assert abs(params[n]["value"] / keq[n] - 1) < abs(truth.LOCALISED_PARAMS[n] / keq[n] - 1) / 2
    lo, hi = linear.spec.parameters["kfz"].bounds      # reached only by re-centring
    assert not lo <= params["kfz"]["value"] <= hi

"""The estimate stage end to end: logs on disk -> store, against exactly known responses."""

import h5py
import numpy as np
import pytest

from conftest import G0, make_study, two_dof_response, write_config, write_csv
from seatfit import pipeline
from seatfit.config import load_config
from seatfit.io.logs import read_log
from seatfit.io.store import transaction, write_tree
from seatfit.pipeline import read_spectra
from seatfit.stages import records


def within_random_error(frf, exact, limit=4.0):
    """Normalised deviations of modulus and phase from the exact response, in random errors."""
    mod = np.abs(np.abs(frf.H) / np.abs(exact) - 1) / frf.random_error
    phase = np.abs(np.angle(frf.H / exact)) / frf.random_error
    return mod.max() < limit and phase.max() < limit and np.mean(mod > 3) < 0.03


def test_estimated_quantities_match_the_exact_responses(study):
    # noise-free multisine: what remains is leakage, which the coherence (and so the
    # random error, here ~0.3 %) accounts for
    path, _ = study
    summary = pipeline.estimate(path)
    spectra = read_spectra(summary["store"])["s1"]
    am, torso = spectra["am"], spectra["torso"]
    T, AM = two_dof_response(am.freq_hz)
    assert np.median(am.random_error) < 0.005
    assert within_random_error(am, AM)              # plate mass and force bias removed
    assert within_random_error(torso, T)            # g -> m/s^2, 128 Hz IMU vs 1 kHz plate
    assert not within_random_error(am, AM + 1.0)    # 1 kg off is detected
    assert not within_random_error(torso, T * np.exp(-2j * np.pi * am.freq_hz / 1000))  # 1 ms
    assert am.units == "kg" and torso.units == "1"


def test_mixed_rate_logs_give_the_single_rate_transmissibility(study):
    path, _ = study
    spectra = read_spectra(pipeline.estimate(path)["store"])["s1"]
    mixed, single = spectra["torso"], spectra["torso_single_rate"]
    np.testing.assert_allclose(mixed.freq_hz, single.freq_hz)
    bound = 3 * np.hypot(mixed.random_error, single.random_error)
    assert np.all(np.abs(mixed.H / single.H - 1) < bound)
    assert np.all(np.abs(mixed.H / single.H - 1) < 0.03)


def test_mixed_rate_with_noise_agrees_within_random_error(tmp_path):
    path, _ = make_study(tmp_path, noise=0.02, seed=5)
    spectra = read_spectra(pipeline.estimate(path)["store"])["s1"]
    mixed, single = spectra["torso"], spectra["torso_single_rate"]
    T = two_dof_response(mixed.freq_hz)[0]
    for frf in (mixed, single):
        dev = np.abs(frf.H / T - 1) / frf.random_error
        assert np.mean(dev < 4) > 0.97


def test_store_has_the_documented_layout_and_attributes(study):
    path, _ = study
    store = pipeline.estimate(path)["store"]
    with h5py.File(store, "r") as f:
        assert f.attrs["study"] == "test-study"
        assert "estimate:" in f.attrs["config"]
        for key in ("seatfit_version", "created", "schema_version"):
            assert key in f.attrs
        g = f["spectra/s1/am"]
        assert {"freq", "H", "coherence", "random_error", "n_avg"} <= set(g)
        assert g.attrs["window"] == "hann" and g.attrs["estimator"] == "H1"
        assert g.attrs["segment"] == 8000 and g.attrs["overlap"] == 4000
        assert g.attrs["units"] == "kg" and g.attrs["plate_mass_kg"] == pytest.approx(32.2)
        assert f["spectra/s1/torso"].attrs["fs"] == 128.0
        # the IMU started 0.25 s later: 16 kHz sample grid, so aligned exactly
        assert f["spectra/s1/torso"].attrs["clock_skew_s"] < 1e-9
        prov = f["provenance"].attrs
        assert "sha256" in prov["inputs"] and prov["stage"] == "estimate"
        assert "numpy" in prov and "scipy" in prov


def test_rerunning_estimate_replaces_only_spectra(study):
    path, _ = study
    store = pipeline.estimate(path)["store"]
    with h5py.File(store, "a") as f:
        f.create_group("fits/earlier").attrs["model"] = "lateral-3dof-B"
        f["spectra"].create_group("stale-session")
    pipeline.estimate(path)
    with h5py.File(store, "r") as f:
        assert f["fits/earlier"].attrs["model"] == "lateral-3dof-B"
        assert "stale-session" not in f["spectra"]


def test_a_failure_in_the_middle_of_a_write_leaves_the_previous_store_intact(study, monkeypatch):
    path, _ = study
    store = pipeline.estimate(path)["store"]
    before = open(store, "rb").read()
    calls = []

    def failing_write(group, tree):
        calls.append(1)
        if len(calls) == 2:
            raise RuntimeError("disk full")
        write_tree(group, tree)

    monkeypatch.setattr(records, "write_tree", failing_write)
    with pytest.raises(RuntimeError):
        pipeline.estimate(path)
    assert open(store, "rb").read() == before
    assert [p.name for p in (path.parent / "results").iterdir()] == ["store.h5"]


def test_transaction_refuses_another_study_unless_forced(tmp_path):
    store = tmp_path / "s.h5"
    with transaction(store, study="a", config_text="") as f:
        f.create_group("spectra")
    from seatfit.errors import StoreError
    with pytest.raises(StoreError, match="holds study 'a'"):
        with transaction(store, study="b", config_text=""):
            pass
    with transaction(store, study="b", config_text="", force=True) as f:
        pass
    with h5py.File(store, "r") as f:
        assert f.attrs["study"] == "b" and "spectra" not in f


def test_averages_setting_gives_nineteen_averages(study):
    path, config = study
    del config["estimate"]["segment_s"]
    config["estimate"]["averages"] = 19
    write_config(path, config)
    summary = pipeline.estimate(path)
    assert all(q["n_avg"] == 19 for q in summary["sessions"]["s1"].values())


def test_irregular_time_base_is_resampled_when_asked(tmp_path):
    t = np.cumsum(np.full(20_000, 1e-3) * (1 + 0.03 * np.sin(np.arange(20_000))))
    write_csv(tmp_path / "log.csv", {"t": t, "a": np.sin(2 * np.pi * 2 * t)})
    from seatfit.config import LogSpec
    log = read_log(LogSpec("plate", tmp_path / "log.csv", time="t", resample=True), ["a"])
    assert log.resampled
    grid = log.t0_s + np.arange(log.n_samples) / log.fs
    np.testing.assert_allclose(log.columns["a"], np.sin(2 * np.pi * 2 * grid), atol=1e-3)


def test_units_are_converted_to_si(tmp_path):
    write_csv(tmp_path / "log.csv", {"a_mm": [1000.0, 2000.0], "a_g": [1.0, 2.0], "f": [1.5, 2.0]})
    from seatfit.config import ChannelSpec, LogSpec
    from seatfit.io.logs import make_channel
    log = read_log(LogSpec("l", tmp_path / "log.csv", fs=100.0), ["a_mm", "a_g", "f"])
    mm = make_channel(ChannelSpec("x", "l", "a_mm", "mm/s^2"), log)
    g = make_channel(ChannelSpec("x", "l", "a_g", "g"), log)
    kn = make_channel(ChannelSpec("x", "l", "f", "kN"), log)
    np.testing.assert_allclose(mm.values, [1.0, 2.0])
    np.testing.assert_allclose(g.values, [G0, 2 * G0])
    np.testing.assert_allclose(kn.values, [1500.0, 2000.0])
    assert (mm.units, kn.units) == ("m/s^2", "N")


def test_config_paths_resolve_relative_to_the_config_file(study, monkeypatch, tmp_path_factory):
    path, _ = study
    monkeypatch.chdir(tmp_path_factory.mktemp("elsewhere"))
    cfg = load_config(path)
    assert cfg.output == path.parent / "results" / "store.h5"
    assert cfg.sessions[0].logs["plate"].path == path.parent / "s1_plate.csv"

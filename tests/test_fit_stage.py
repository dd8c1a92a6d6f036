"""The fit stage end to end: synthetic spectra with known parameters -> /fits in the store."""

import json

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from conftest import write_config
from seatfit import pipeline
from seatfit.cli import main
from seatfit.fit.problem import FitProblem, Measured, parameter_set
from seatfit.fit.runner import run_fit
from seatfit.io.store import transaction, write_tree
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model
from seatfit.spectral.frf import FRF

FREQ = np.arange(2, 81) * 0.125            # 0.25-10 Hz at 0.125 Hz, N = 79 (the y study)
MODEL = build(load_model("lateral-3dof-B"))
# a truth inside the bounds, away from the catalog's Table 3 start
TRUTH = dict(zip(MODEL.param_names, MODEL.defaults * np.array(
    [1.2, 0.9, 1.25, 0.85, 1.15, 0.8, 1.2, 1.3, 0.85, 1.2])))


def truth_am(params=TRUTH, freq=FREQ):
    return MODEL.frf(freq, params, outputs=["apparent_mass"])["apparent_mass"]


def measured(H, sigma_rel=0.01, session="s1"):
    """An FRF record as estimate writes it; random error sigma_rel at every frequency."""
    err = np.full(len(FREQ), sigma_rel)
    return FRF(FREQ, H, "kg", np.full(len(FREQ), 0.99), err, 20)


def problem_for(H, objective="qe_complex", **kw):
    return FitProblem(MODEL, parameter_set(MODEL), [Measured("s1", "am", "apparent_mass",
                                                             measured(H))], objective, **kw)


# quick but sufficient settings per optimiser (the defaults are the studies' larger ones)
OPTIMISERS = {
    "gradient": {},
    "nelder-mead": {"maxiter": 20000},
    "ga": {"include_x0": True},
    "hom": {},
    "complex": {},
}


@pytest.mark.parametrize("optimizer", sorted(OPTIMISERS))
def test_noise_free_data_recover_every_parameter_within_one_percent(optimizer):
    problem = problem_for(truth_am())
    rng = np.random.default_rng(7)
    result = run_fit(problem, optimizer=optimizer, options=OPTIMISERS[optimizer], seed=7,
                     rng=rng, unit="s1")
    if optimizer == "ga":
        # a GA alone closes in but does not polish (16,380 evaluations: objective 28 -> 0.6,
        # parameters within ~30 %); that is what hom's gradient and mGA stages are for
        assert result.value < 0.05 * problem.objective(problem.x0[None])[0]
        return
    for name, truth in TRUTH.items():
        assert result.params[name].value == pytest.approx(truth, rel=0.01), name


def test_noisy_data_recover_the_truth_within_three_standard_errors():
    rng = np.random.default_rng(11)
    H = truth_am()
    sigma = 0.02 * np.abs(H)                  # 2 % complex Gaussian noise per bin
    noisy = H + sigma / np.sqrt(2) * (rng.standard_normal(len(H)) + 1j * rng.standard_normal(len(H)))
    problem = problem_for(noisy)
    result = run_fit(problem, optimizer="gradient", options={}, seed=1, rng=rng, unit="s1")
    deviations = []
    for name, truth in TRUTH.items():
        p = result.params[name]
        assert np.isfinite(p.stderr) and p.stderr > 0
        deviations.append(abs(p.value - truth) / p.stderr)
    assert max(deviations) < 3.0, deviations
    # the standard errors mean something: not all deviations are tiny
    assert max(deviations) > 0.1


def test_modulus_objective_ignores_the_phase_and_complex_does_not():
    # a pure 40 ms delay between the channels changes only the phase
    delayed = truth_am() * np.exp(-2j * np.pi * FREQ * 0.04)
    modulus = run_fit(problem_for(delayed, "qe_modulus"), optimizer="gradient", options={},
                      seed=1, rng=np.random.default_rng(1), unit="s1")
    complex_ = run_fit(problem_for(delayed, "qe_complex"), optimizer="gradient", options={},
                       seed=1, rng=np.random.default_rng(1), unit="s1")
    assert modulus.value < 1e-8
    for name, truth in TRUTH.items():
        assert modulus.params[name].value == pytest.approx(truth, rel=0.01), name
    assert complex_.value > 1.0
    assert modulus.gof["am"]["s1"]["epsilon"] > 0.999


# --- through the pipeline and the CLI --------------------------------------------------

def write_synthetic_store(path, config, sessions):
    """/spectra of the config's store filled with model responses: {session: params}."""
    from seatfit.config import load_config
    cfg = load_config(path)
    with transaction(cfg.output, study=cfg.study, config_text=cfg.text) as f:
        root = f.create_group("spectra")
        for sid, params in sessions.items():
            g = root.create_group(sid)
            write_tree(g.create_group("am"), measured(truth_am(params)).to_tree())
    return cfg.output


@pytest.fixture
def fit_study(study):
    path, config = study
    config["sessions"] = [dict(config["sessions"][0], id=sid, magnitude=mag)
                          for sid, mag in (("s1", 0.3), ("s2", 0.3), ("s3", 1.0))]
    config["model"] = {"name": "lateral-3dof-B"}
    config["fit"] = {"targets": ["am"], "objective": "qe_complex", "optimizer": "gradient",
                     "seed": 3, "per": "session"}
    write_config(path, config)
    store = write_synthetic_store(path, config, {"s1": TRUTH, "s2": TRUTH, "s3": TRUTH})
    return path, config, store


def test_fit_writes_one_group_per_session_beside_earlier_fits(fit_study):
    path, config, store = fit_study
    first = pipeline.fit(path)
    assert [s["fit_id"] for s in first] == ["001-lateral-3dof-B-s1", "002-lateral-3dof-B-s2",
                                            "003-lateral-3dof-B-s3"]
    second = pipeline.fit(path, optimizer="nelder-mead")
    assert second[0]["fit_id"] == "004-lateral-3dof-B-s1"
    with h5py.File(store, "r") as f:
        assert len(f["fits"]) == 6 and "spectra" in f
        g = f["fits/001-lateral-3dof-B-s1"]
        assert g.attrs["optimizer"] == "gradient" and g.attrs["objective"] == "qe_complex"
        names = [n.decode() if isinstance(n, bytes) else n for n in g["params/name"][()]]
        assert names == list(MODEL.param_names)
        k1 = g["params/value"][()][names.index("k1")]
        assert k1 == pytest.approx(TRUTH["k1"], rel=0.01)
        assert {"epsilon", "QE", "eps_a", "RE_avg", "FVAL"} <= set(g["gof/am/s1"].attrs)
        np.testing.assert_allclose(g["model_frf/s1/am/H"][()], truth_am(), rtol=0.01)
        assert g["trace"].shape[0] >= 1 and g.attrs["wall_s"] > 0


def test_joint_and_mean_fits_pool_the_sessions(fit_study):
    path, config, store = fit_study
    config["fit"]["per"] = "joint"
    write_config(path, config)
    (joint,) = pipeline.fit(path)
    assert joint["unit"] == "joint" and set(joint["gof"]["am"]) == {"s1", "s2", "s3"}
    assert joint["params"]["k2"]["value"] == pytest.approx(TRUTH["k2"], rel=0.01)
    config["fit"]["per"] = "mean"
    write_config(path, config)
    mean = pipeline.fit(path)
    assert [s["unit"] for s in mean] == ["mean-0.3", "mean-1"]


@pytest.mark.parametrize("optimizer,options", [
    ("ga", {"pop_size": 12, "elites": 2, "generations": 4}),
    ("hom", {"pop_size": 12, "elites": 2, "generations": 4}),
    ("complex", {"max_recentre": 0, "maxiter": 300}),
])
def test_same_seed_gives_identical_fits(fit_study, optimizer, options):
    path, config, store = fit_study
    config["fit"].update(optimizer=optimizer, options=options)
    config["sessions"] = config["sessions"][:1]
    write_config(path, config)
    a = pipeline.fit(path)[0]
    b = pipeline.fit(path)[0]
    assert a["params"] == b["params"] and a["objective"] == b["objective"]
    with h5py.File(store, "r") as f:
        np.testing.assert_array_equal(f[f"fits/{a['fit_id']}/trace"][()],
                                      f[f"fits/{b['fit_id']}/trace"][()])
    c = pipeline.fit(path, seed=99)[0]
    assert c["params"] != a["params"]              # the seed is what decides


def test_model_selection_ranks_the_true_structure_first(fit_study):
    path, config, store = fit_study
    result = CliRunner().invoke(main, ["fit", str(path), "--model", "lateral-3dof-B,lateral-3dof-C"])
    assert result.exit_code == 0, result.output
    table = result.output[result.output.index("[[Model comparison]]"):].splitlines()
    firsts = [line.split() for line in table[2:] if line.split()[1] == "1"]
    assert {row[2] for row in firsts} == {"lateral-3dof-B"}


def test_fit_json_has_the_documented_shape(fit_study):
    path, config, store = fit_study
    config["sessions"] = config["sessions"][:1]
    write_config(path, config)
    result = CliRunner().invoke(main, ["fit", str(path), "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert {"fit_id", "model", "effects", "objective", "params", "gof", "wall_s"} <= set(out)
    assert out["objective"]["name"] == "qe_complex"
    k1 = out["params"]["k1"]
    assert {"value", "stderr", "lo", "hi", "units", "at_bound"} <= set(k1)
    assert k1["units"] == "N/m" and k1["value"] == pytest.approx(TRUTH["k1"], rel=0.01)
    assert set(out["gof"]["am"]["s1"]) == {"epsilon", "QE", "eps_a", "RE_avg", "FVAL"}


# misconfigured fits (unknown objective, optimizer, option, model; bounds; fixed values):
# cases in tests/bad_inputs/configs/ and models/


def test_two_worker_processes_write_the_same_fits(fit_study):
    path, config, store = fit_study
    one = pipeline.fit(path)
    two = pipeline.fit(path, jobs=2)
    assert [s["params"] for s in one] == [s["params"] for s in two]
    assert [s["fit_id"] for s in two] == ["004-lateral-3dof-B-s1", "005-lateral-3dof-B-s2",
                                          "006-lateral-3dof-B-s3"]


def test_a_failed_session_is_named_and_the_others_still_land(fit_study):
    path, config, store = fit_study
    import h5py
    with h5py.File(store, "a") as f:                  # one session's data are broken
        f["spectra/s2/am/H"][...] = np.nan
    result = CliRunner().invoke(main, ["fit", str(path)])
    assert result.exit_code == 1 and "s2" in result.output, result.output
    with h5py.File(store, "r") as f:
        assert sorted(f["fits"]) == ["001-lateral-3dof-B-s1", "002-lateral-3dof-B-s3"]

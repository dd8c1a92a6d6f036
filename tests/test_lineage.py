"""The chain of accepted effects (lineage) recorded in the store, and read back from it.

The loop runs on a study whose spectra come from vertical-sdof with an attached mass at
the base (8 Hz, 5 kg: the hidden truth) plus 1 % noise: fit the base model, diagnose
with --write-config, fit the written config, diagnose again. Its truths: the run labels
and diagnosis ids the store names things by (``fit-NNN``, ``001``), the effect entry the
written YAML holds, the fits' own values, and the hidden effect's frequency and mass.
"""

import json
import shutil

import h5py
import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from conftest import SDOF_HIDDEN, hidden_effect_study, write_config
from seatfit import pipeline
from seatfit.cli import main
from seatfit.config import load_config
from seatfit.fit.lineage import chain, is_candidate, parent_run, suggested_by, with_lineage
from seatfit.fit.record import FitRecord
from seatfit.stages.diagnose import _baseline_chain



@pytest.fixture(scope="module")
def loop(tmp_path_factory, study_template):
    """fit -> diagnose --write-config -> fit(new config) -> diagnose --json (CLI)."""
    folder = tmp_path_factory.mktemp("lineage")
    path = hidden_effect_study(folder, study_template)
    store = load_config(path).output
    pipeline.fit(path)
    first = pipeline.read_fits(store)
    suggested = folder / "suggested.yaml"
    pipeline.diagnose(path, write_config=suggested)
    after_diagnosis = pipeline.read_fits(store)
    pipeline.fit(suggested)
    result = CliRunner().invoke(main, ["diagnose", str(suggested), "--json"])
    assert result.exit_code == 0, result.output
    return {"path": path, "store": store, "suggested": suggested, "first": first,
            "after_diagnosis": after_diagnosis, "fits": pipeline.read_fits(store),
            "second_diagnosis": json.loads(result.output)}


def _runs(fits):
    return list(dict.fromkeys(f.run for f in fits.values()))


def _second_run(fits):
    """The run label of the fit of the written config (the store's second 'seatfit fit')."""
    (run,) = [r for r in _runs(fits) if r.startswith("fit-") and r != "fit-001"]
    return run


def _diagnosis_attrs(store, name):
    with h5py.File(store, "r") as f:
        return {k: (v.decode() if isinstance(v, bytes) else v)
                for k, v in f[f"diagnoses/{name}"].attrs.items()}


def test_the_refit_of_the_accepted_effect_names_its_parent_and_its_diagnosis(loop):
    fits = loop["fits"]
    accepted = yaml.safe_load(loop["suggested"].read_text())["model"]["effects"][-1]
    # the hidden effect is what was accepted, at its place and near its size
    assert (accepted["effect"], accepted["at"]) == ("attached_mass", "base")
    assert accepted["f0_hz"] == pytest.approx(SDOF_HIDDEN["f0_hz"], rel=0.05)
    assert accepted["mass_kg"] == pytest.approx(SDOF_HIDDEN["mass_kg"], rel=0.15)
    attrs = _diagnosis_attrs(loop["store"], "001")
    assert json.loads(attrs["accepted"]) == accepted and attrs["baseline_run"] == "fit-001"
    second_run = _second_run(fits)
    second = [f for f in fits.values() if f.run == second_run]
    assert second and all(f.parent_run == "fit-001" and f.suggested_by == "001"
                          for f in second)
    assert all(list(f.effects) == [accepted] for f in second)
    assert all(f.parent_run == "" and f.suggested_by == "" for f in loop["first"].values())


def test_the_chain_is_base_then_the_accepted_effect_and_the_error_falls(loop):
    fits = loop["fits"]
    accepted = yaml.safe_load(loop["suggested"].read_text())["model"]["effects"][-1]
    base, added = chain(fits, {"am"})
    assert (base.run, base.effects, base.parent_run) == ("fit-001", (), "")
    assert list(added.effects) == [*base.effects, accepted]
    assert (added.parent_run, added.suggested_by) == ("fit-001", "001")
    assert base.model == added.model == "vertical-sdof"
    for rung in (base, added):
        assert set(rung.fits) == {fid for fid, f in fits.items() if f.run == rung.run}
        assert rung.value == pytest.approx(sum(f.value for f in rung.fits.values()), rel=1e-12)
    assert added.value < 0.2 * base.value       # the hidden effect is real: the error falls


def test_diagnosing_again_starts_from_the_second_run_and_prints_the_chain(loop):
    fits, out = loop["fits"], loop["second_diagnosis"]
    second_run = _second_run(fits)
    attrs = _diagnosis_attrs(loop["store"], "002")
    assert attrs["baseline_run"] == second_run and attrs["accepted"] == "null"
    assert json.loads(attrs["baseline_fits"]) == [fid for fid, f in fits.items()
                                                   if f.run == second_run]
    assert [r["run"] for r in out["chain"]] == ["fit-001", second_run]
    assert [r["suggested_by"] for r in out["chain"]] == ["", "001"]
    assert out["chain"][1]["value"] == pytest.approx(out["baseline"]["value"], rel=1e-12)
    assert [list(b.fits) for b in _baseline_chain(fits, None, loop["store"], {"am"})] == \
        [[fid for fid, f in fits.items() if f.run == r] for r in ("fit-001", second_run)]


def test_a_candidate_run_is_never_a_rung(loop):
    """Right after the diagnosis its candidate runs are the latest in the store; the chain
    still ends at the base fit, and candidates name the baseline they were judged from."""
    fits = loop["after_diagnosis"]
    candidates = [f for f in fits.values() if is_candidate(f.run)]
    assert candidates and is_candidate(list(fits.values())[-1].run)
    (rung,) = chain(fits, {"am"})
    assert rung.run == "fit-001"
    assert all(f.parent_run == "fit-001" and f.suggested_by == "" for f in candidates)
    assert not any(is_candidate(r.run) for r in chain(loop["fits"], {"am"}))


def test_a_store_written_before_lineage_reads_with_empty_fields(loop, tmp_path):
    old = tmp_path / "old.h5"
    shutil.copy(loop["store"], old)
    with h5py.File(old, "r+") as f:
        for g in f["fits"].values():
            del g.attrs["parent_run"], g.attrs["suggested_by"]
    fits = pipeline.read_fits(old)
    assert fits and all(f.parent_run == f.suggested_by == "" for f in fits.values())
    (rung,) = chain(fits, {"am"})           # no lineage stored: none guessed
    assert rung.run == _second_run(fits) and rung.parent_run == ""


# --- the rules, on records made by hand ------------------------------------------------

def record(run, effects=(), model="m", gof=("am",), value=1.0, **fields):
    return FitRecord(model=model, unit="s1", sessions=("s1",), objective="qe_complex",
                     optimizer="multistart", seed=1, value=value, params={}, corr_names=(),
                     corr=None, gof={q: {"s1": {}} for q in gof}, model_frf={},
                     trace=np.zeros(1), nfev=1, n_points=1, aic=0.0, bic=0.0, wall_s=0.0,
                     effects=tuple(effects), run=run, **fields)


A = {"effect": "link", "at": "m1", "k": 1000.0, "c": 10.0}
B = {"effect": "delay", "at": "am", "tau_s": 0.01}


def test_the_parent_is_the_latest_earlier_run_of_the_same_model_targets_and_effects():
    earlier = [record("fit-001"), record("fit-002"), record("fit-003", model="other"),
               record("fit-004", gof=("am", "head")), record("diagnose-005-1"),
               record("fit-006", [B]), record("fit-007", [dict(A, k=1000.5)])]
    assert parent_run(earlier, record("new", [A])) == "fit-002"
    assert parent_run(earlier, record("new", [A], model="other")) == "fit-003"
    assert parent_run(earlier, record("new", [A], gof=("head", "am"))) == "fit-004"
    assert parent_run(earlier, record("new", [B, A])) == "fit-006"
    assert parent_run(earlier, record("new", [dict(A, k=1000.5), B])) == "fit-007"
    assert parent_run(earlier, record("new", [A, B])) == ""      # no run has [A]
    assert parent_run(earlier, record("new")) == ""              # no effects, no parent
    # effects compare as stored, whatever the key order; a candidate is never a parent
    assert parent_run([record("fit-001", [A]), record("diagnose-002-0", [A])],
                      record("new", [A, B])) == "fit-001"
    assert parent_run([record("fit-001", [dict(reversed(list(A.items())))])],
                      record("new", [A, B])) == "fit-001"


def test_suggested_by_needs_the_same_entry_and_the_parent_as_baseline():
    accepted = {"001": (A, "fit-001"), "002": (A, "fit-009"), "003": (B, "fit-001")}
    assert suggested_by(accepted, "fit-001", record("new", [A])) == "001"
    assert suggested_by(accepted, "fit-009", record("new", [A])) == "002"
    assert suggested_by(accepted, "fit-002", record("new", [A])) == ""
    assert suggested_by(accepted, "fit-001", record("new", [dict(A, k=999.0)])) == ""
    assert suggested_by(accepted, "", record("new", [A])) == ""


def test_a_refitted_baseline_stands_in_for_the_run_it_refitted():
    """diagnose 001 refitted fit-001 as diagnose-002-baseline and accepted A from it."""
    fits, accepted = {}, {"001": (A, "diagnose-002-baseline")}
    for i, r in enumerate([record("fit-001", value=9.0), record("diagnose-002-baseline", value=8.0),
                           record("diagnose-002-0", [A], value=2.0),
                           record("fit-004", [A], value=3.0)]):
        fits[f"{i:03d}"] = with_lineage(r, list(fits.values()), accepted)
    assert (fits["003"].parent_run, fits["003"].suggested_by) == ("diagnose-002-baseline", "001")
    assert [(r.run, r.value) for r in chain(fits)] == [("diagnose-002-baseline", 8.0),
                                                       ("fit-004", 3.0)]
    assert [r.run for r in chain(fits, end="002")] == ["diagnose-002-baseline", "diagnose-002-0"]


def test_after_a_refitted_baseline_the_chain_runs_through_the_refit(tmp_path, study_template):
    """A base fit stopped early (Nelder-Mead, 30 iterations): diagnose refits it, judges
    the candidates against the refit (stored as diagnose-002-baseline) and records that
    run as its baseline; the fit of the written config is the refit's child."""
    path = hidden_effect_study(tmp_path, study_template)
    config = yaml.safe_load(path.read_text())
    config["fit"].update(optimizer="nelder-mead", options={"maxiter": 30})
    write_config(path, config)
    pipeline.fit(path)
    out = pipeline.diagnose(path, write_config=tmp_path / "suggested.yaml")
    assert out["baseline"]["refits"]                    # the stopped fit was improved
    store = load_config(path).output
    assert _diagnosis_attrs(store, "001")["baseline_run"] == "diagnose-002-baseline"
    pipeline.fit(tmp_path / "suggested.yaml")
    fits = pipeline.read_fits(store)
    rungs = chain(fits, {"am"})
    assert [(r.run, r.parent_run, r.suggested_by) for r in rungs] == [
        ("diagnose-002-baseline", "", ""), (_second_run(fits), "diagnose-002-baseline", "001")]
    assert rungs[0].value == pytest.approx(out["baseline"]["value"], rel=1e-12)
    assert rungs[0].value < sum(f.value for f in fits.values() if f.run == "fit-001")
    assert rungs[1].value < 0.2 * rungs[0].value

"""`seatfit diagnose` on an impact study: from MS, the effects rung by rung to the
generator's truth (sample_data/make_impact_data.py: a Hunt–Crossley soft-tissue phase,
F = k1 δ^1.5 (1 + α1 δ̇), then a stiffer second phase), the error falling at every rung.

Six participants of the sample (both sexes) keep it to ~15 s; the batched fitter is
checked against scipy's least squares (the impact stage's fit_law) on two of them.
"""

import json
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from seatfit.cli import main
from seatfit.cli.text import impact_diagnosis
from seatfit.config import load_config
from seatfit.impact.search import ImpactPanel, fit_candidate
from seatfit.impact.fit import fit_law
from seatfit.stages.impact import estimate_impacts, impact_quantity, read_participants
from seatfit.models.impact import load_law, participant_values
from test_impact_report import impact_config

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "sample_data"))
import make_impact_data as truth  # noqa: E402

SUBSET = ("p03", "p07", "p12", "p28", "p33", "p41")


@pytest.fixture(scope="module")
def diagnosed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("impact-diagnose")
    path = impact_config(folder, SUBSET)
    result = CliRunner().invoke(main, ["diagnose", str(path), "--json", "--write-config",
                                       str(folder / "next" / "next.yaml")])
    assert result.exit_code == 0, result.output
    return {"path": path, "folder": folder, "out": json.loads(result.stdout)}


def test_the_ladder_from_ms_reaches_the_generators_two_phase_truth(diagnosed):
    out = diagnosed["out"]
    laws = [r["law"] for r in out["ladder"]]
    assert out["start"] == laws[0] == "MS" and out["participants"] == list(SUBSET)
    # the truth's first phase is Hunt-Crossley (a = α1 k1, exponent P1 = 1.5): HC is on
    # the way, then the second phase; the ladder ends with both
    assert truth.P1 == 1.5 and "HC" in laws
    assert laws.index("HC+two_phase") == laws.index("HC") + 1
    assert "two_phase" in out["best"] and out["best"].startswith("HC")
    rmse = [r["mean"]["Err_RMSE"] for r in out["ladder"]]
    assert all(b < a for a, b in zip(rmse, rmse[1:])), rmse
    assert all(r["delta_bic"] < -10 for r in out["ladder"][1:])
    # two phases fit to within the noise of a three-trial mean: a few percent
    assert rmse[-1] < 5.0 < 30.0 < rmse[0]


def test_the_first_step_beats_ms_on_err_rmse_and_err_corr(diagnosed):
    ms, first = diagnosed["out"]["ladder"][:2]
    assert first["added"] == "+damping" and first["like"] == "VG" and first["n_params"] == ms["n_params"] + 1
    assert first["mean"]["Err_RMSE"] < ms["mean"]["Err_RMSE"]
    assert first["mean"]["Err_corr"] < ms["mean"]["Err_corr"]
    step = diagnosed["out"]["steps"][0]
    assert [c["law"] for c in step["candidates"] if c["chosen"]] == [first["law"]]
    assert step["candidates"][0]["law"] == first["law"]          # best BIC first


def test_the_batched_fit_matches_scipy_least_squares(diagnosed):
    cfg = load_config(diagnosed["path"])
    ids = ("p03", "p41")
    corridors = estimate_impacts(cfg, ids)
    people = read_participants(impact_quantity(cfg).impact.participants)
    cohort = ImpactPanel(ids, tuple(corridors.values()), tuple(people[p] for p in ids))
    law = load_law("MS")
    rung = fit_candidate("MS", law, "start", "MS", cohort, None)
    for i, pid in enumerate(ids):
        who = people[pid]
        # the diagnosis fits the contact-time offset and the impact speed as well
        ref = fit_law(law, corridors[pid], who.effective_mass_kg, participant_values(law, who), nuisance=True)
        assert rung.values[i]["k"] == pytest.approx(ref.values["k"], rel=2e-3)
        for name, tol in (("offset_s", 2e-6), ("speed_ms", 2e-4)):
            assert rung.nuisance[i][name] == pytest.approx(ref.nuisance[name], abs=tol)
        assert rung.errors[i]["Err_RMSE"] <= ref.errors["Err_RMSE"] * (1 + 1e-3)


def test_the_written_config_fits_the_ladder_and_reads_the_same_data(diagnosed):
    out = diagnosed["out"]
    written = load_config(out["config"])
    original = load_config(diagnosed["path"])
    assert list(written.impact.laws) == [r["law"] for r in out["ladder"]] and written.impact.fit is True
    assert written.output == original.output
    assert written.quantity("impact").impact.participants == original.quantity("impact").impact.participants
    assert [s.logs["plate"].path for s in written.sessions] == [s.logs["plate"].path for s in original.sessions]


def test_the_diagnosis_is_recorded_in_the_store_and_printed_as_a_ladder(diagnosed):
    out = dict(diagnosed["out"])
    out.pop("config")
    with h5py.File(load_config(diagnosed["path"]).output, "r") as f:
        (key,) = list(f["diagnoses"])
        assert f[f"diagnoses/{key}"].attrs["kind"] == "impact"
        assert json.loads(f[f"diagnoses/{key}"].attrs["json"]) == out
    text = impact_diagnosis(out)
    ladder = text.split("[[Error ladder]]")[1].splitlines()[2:2 + len(out["ladder"])]
    assert [line.split()[1] for line in ladder] == [r["law"] for r in out["ladder"]]
    assert [float(line.split()[-2]) for line in ladder] == [round(r["mean"]["Err_RMSE"], 1) for r in out["ladder"]]
    assert "+two_phase: soft tissue first, then a stiffer structure" in text
    assert f"impact.laws: [{', '.join(r['law'] for r in out['ladder'])}]" in text
    assert np.isfinite([r["mean"]["Err_corr"] for r in out["ladder"]]).all()


@pytest.mark.parametrize("args, code, message", [
    (["--model", "HX"], 1, "error: unknown impact law 'HX'"),
    (["--model", "MS+dampng"], 1, "unknown impact effect 'dampng'"),
    (["--fit", "001-x"], 2, "--fit names a vibration fit"),
])
def test_bad_impact_diagnose_options_fail_before_any_work(diagnosed, tmp_path, args, code, message):
    store = tmp_path / "none.h5"
    result = CliRunner().invoke(main, ["diagnose", str(diagnosed["path"]), "--store", str(store), *args])
    assert result.exit_code == code and message in result.output, result.output
    assert not store.exists()


def test_model_is_refused_for_a_vibration_study():
    result = CliRunner().invoke(main, ["diagnose", str(ROOT / "configs" / "demo.yaml"), "--model", "MS"])
    assert result.exit_code == 2 and "--model applies to impact studies only" in result.output

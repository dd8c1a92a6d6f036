"""The impact study end to end: config, corridors in the store, the CLI, the main finding."""

import json
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from seatfit.cli.impact import impact_command
from seatfit.config import load_config
from seatfit.errors import ConfigError
from seatfit.impact.segment import corridor
from seatfit.models.impact import resolve_laws
from seatfit.stages.impact import check_laws, estimate_impacts, run_impact
from seatfit.io.store import read_group, transaction, write_tree

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT / "sample_data" / "impact"
SUBSET = ("p01", "p10", "p25", "p30", "p40")      # females and males


def _config(tmp_path, subset=SUBSET, **changes):
    """configs/impact.yaml restricted to some participants, paths made absolute."""
    raw = yaml.safe_load((ROOT / "configs" / "impact.yaml").read_text())
    raw["output"] = str(tmp_path / "impact.h5")
    q = raw["estimate"]["quantities"][0]
    q["participants"] = str(SAMPLE / "participants.csv")
    sessions = []
    for s in raw["sessions"]:
        if s["subject"] in subset:
            s["logs"]["plate"]["path"] = str(SAMPLE / Path(s["logs"]["plate"]["path"]).name)
            sessions.append(s)
    raw["sessions"] = sessions
    for key, value in changes.items():
        section, _, name = key.partition("__")
        if section == "quantity":
            if value is None:
                q.pop(name, None)
            else:
                q[name] = value
        else:
            raw.setdefault(section, {})[name] = value
    path = tmp_path / "impact.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def test_sample_config_lists_every_trial():
    cfg = load_config(ROOT / "configs" / "impact.yaml")
    q = cfg.quantity("impact")
    assert q.kind == "impact" and q.output == "Fz" and q.impact.baseline_s == 0.2 and q.impact.n_sd == 2
    assert q.impact.participants == SAMPLE / "participants.csv"
    assert len(cfg.sessions) == 138 and len({s.subject for s in cfg.sessions}) == 46
    assert cfg.impact.laws == ("MS", "VG", "HZ", "HC", "VO") and cfg.impact.fit is False
    assert cfg.estimate.segment_s is None and cfg.estimate.averages is None   # no spectra needed


@pytest.mark.parametrize("changes, match", [
    ({"quantity__baselin_s": 0.2}, r"quantities\[impact\]\.baselin_s: unknown key \(did you mean 'baseline_s'\?\)"),
    ({"quantity__force": "Fy"}, r"quantities\[impact\]\.force: channel 'Fy' is not defined"),
    ({"quantity__participants": None}, r"quantities\[impact\]\.participants: is required"),
    ({"quantity__participants": "people.xlsx"}, r"participants: must be a \.csv table"),
    ({"quantity__n_sd": -1}, r"quantities\[impact\]\.n_sd: must be positive"),
    ({"quantity__baseline_s": "long"}, r"baseline_s: must be a number"),
    ({"impact__laws": ["MS", "HX"]}, r"impact\.laws\[1\]: unknown impact law 'HX'"),
    ({"impact__laws": ["HC+two_phse"]}, r"unknown impact effect 'two_phse' \(did you mean 'two_phase'\?\)"),
    ({"impact__fitted": True}, r"impact\.fitted: unknown key \(did you mean 'fit'\?\)"),
    ({"impact__fit": "yes"}, r"impact\.fit: must be true or false"),
])
def test_bad_impact_config_is_one_line_config_error(tmp_path, changes, match):
    with pytest.raises(ConfigError, match=match) as exc:
        check_laws(load_config(_config(tmp_path, **changes)))
    assert "\n" not in str(exc.value)


def test_resolve_laws_with_effect_variants():
    laws, skipped = resolve_laws(["MS", "impact-HC", "HZ+hertz_exponent"], ["damping"])
    assert list(laws) == ["MS", "HC", "HZ+hertz_exponent", "MS+damping", "HZ+hertz_exponent+damping"]
    assert laws["MS+damping"].damping == "viscous" and skipped == ["HC+damping"]


def test_corridors_stored_match_segment_and_corridor_directly(tmp_path):
    path = _config(tmp_path, subset=SUBSET[:2])
    store = tmp_path / "impact.h5"
    cfg = load_config(path)
    with transaction(store, study=cfg.study, config_text=cfg.text) as f:     # another stage's group
        write_tree(f.create_group("spectra"), {"_attrs": {"keep": 1}, "x": np.arange(3.0)})
    out = run_impact(path, laws="MS,HC")
    assert out["participants"] == list(SUBSET[:2]) and out["laws"] == ["MS", "HC"]
    impacts = read_group(store, "impacts", "no impacts")
    for pid in SUBSET[:2]:
        trials = [pd.read_csv(SAMPLE / f"{pid}_t{j}.csv.gz")["Fz"].to_numpy() for j in (1, 2, 3)]
        direct = corridor(trials, 500.0, n_sd=2.0, baseline_s=0.2)
        got = impacts[pid]
        np.testing.assert_allclose(got["mean"], direct.mean)
        np.testing.assert_allclose(got["lo"], direct.lo)
        np.testing.assert_allclose(got["hi"], direct.hi)
        assert got["_attrs"]["n_trials"] == 3 and got["_attrs"]["f_max_N"] == pytest.approx(direct.reference.f_max)
        seg = got["segmentation"]
        assert list(seg["session"]) == [f"{pid}-t{j}" for j in (1, 2, 3)]
        np.testing.assert_allclose(seg["t_imp_s"], [s.t_imp_s for s in direct.trials])
        np.testing.assert_allclose(seg["impulse_Ns"], [s.impulse_Ns for s in direct.trials])
        np.testing.assert_allclose(seg["bias"], [s.bias for s in direct.trials])
    fits = read_group(store, "impact_fits", "no fits")
    hc = fits["HC"][SUBSET[0]]
    assert set(hc["parameters"]["_attrs"]) == {"k", "n", "a"} and hc["_attrs"]["fitted"] == 0
    assert hc["force"].shape == hc["t_s"].shape and hc["_attrs"]["Err_RMSE"] > 0
    assert set(fits["correlations"]["law"]) == {"MS", "HC"} and len(fits["correlations"]["r"]) == 2 * 5 * 7
    with h5py.File(store) as f:          # the rest of the store survives
        assert f["spectra"].attrs["keep"] == 1 and "impact" in f["provenance"]
    # estimate alone gives the same corridors
    again = estimate_impacts(cfg, [SUBSET[1]])
    np.testing.assert_allclose(again[SUBSET[1]].mean, impacts[SUBSET[1]]["mean"])


def test_cli_on_five_participants_and_hc_beats_ms(tmp_path):
    path = _config(tmp_path)
    r = CliRunner().invoke(impact_command, [str(path), "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    assert out["participants"] == list(SUBSET) and not out["fitted"]
    rows = {row["law"]: row for row in out["comparison"]}
    assert list(rows) == ["MS", "VG", "HZ", "HC", "VO"]
    assert all(v["n"] == 5 for row in rows.values() for k, v in row.items() if k != "law")
    # the study's main finding with Table 2's parameters: HC beats MS on RMSE (and corridor)
    assert rows["HC"]["Err_RMSE"]["mean"] < rows["MS"]["Err_RMSE"]["mean"] - 20
    assert rows["HC"]["Err_corr"]["mean"] < rows["MS"]["Err_corr"]["mean"]
    r = CliRunner().invoke(impact_command, [str(path), "--laws", "MS,HC"])
    assert r.exit_code == 0, r.output
    assert "| model | Err_max (%)" in r.output and "| HC |" in r.output and "| VG |" not in r.output
    assert "strongest correlations" in r.output and "wrote " in r.output
    # config fit: true, overridden back to Table 2 on the command line
    path = _config(tmp_path, subset=SUBSET[:1], impact__fit=True)
    r = CliRunner().invoke(impact_command, [str(path), "--laws", "MS", "--table2", "--json"])
    assert r.exit_code == 0, r.output
    assert json.loads(r.output)["fitted"] is False


def test_cli_bad_law_is_one_line_error(tmp_path):
    path = _config(tmp_path, subset=SUBSET[:1])
    r = CliRunner().invoke(impact_command, [str(path), "--laws", "MS,XY"])
    assert r.exit_code == 1
    err = r.output.strip()
    assert err.startswith("error: unknown impact law 'XY'") and "\n" not in err
    assert not (tmp_path / "impact.h5").exists()
    r = CliRunner().invoke(impact_command, [str(path), "--laws", "HC+damping"])
    assert r.exit_code == 1 and "already has hunt_crossley damping" in r.output


def test_fitted_hc_beats_table2_and_figures_are_deterministic(tmp_path):
    path = _config(tmp_path, subset=SUBSET[:1])
    table2 = run_impact(path, laws=["HC"], store=tmp_path / "a.h5", figures=tmp_path / "f1")
    fitted = run_impact(path, laws=["HC"], fitted=True, store=tmp_path / "b.h5")
    rmse = [o["comparison"][0]["Err_RMSE"]["mean"] for o in (table2, fitted)]
    assert fitted["fitted"] and rmse[1] < rmse[0]
    run_impact(path, laws=["HC"], store=tmp_path / "a.h5", figures=tmp_path / "f2")
    svg, md = [Path(p) for p in table2["figures"]]
    assert md.name == "impact_comparison.md" and "| HC |" in md.read_text()
    assert svg.name == "impact_forces_1.svg" and svg.read_bytes() == (tmp_path / "f2" / svg.name).read_bytes()
    assert b"<svg" in svg.read_bytes()[:400]

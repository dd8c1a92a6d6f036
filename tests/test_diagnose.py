"""Diagnose: the hidden effect is found, ranked first, significant; nothing when nothing is missing."""

import json
import math
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from scipy import optimize

from conftest import hidden_effect_study, welch_expected, write_config
from seatfit import pipeline
from seatfit.cli import main
from seatfit.config import load_config
from seatfit.effects import apply_effects
from seatfit.io.store import transaction, write_tree
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model
from seatfit.spectral.frf import FRF
from seatfit.stages.diagnose import _baseline_chain
from seatfit.stages.records import read_fits

FREQ = np.arange(2, 81) * 0.125
MAGNITUDES = (0.3, 0.98, 1.92)
ERROR = 0.01                                  # normalised random error of the synthetic FRFs


def equivalent_k1(model, params, psd, kn):
    """k_eq of a softening k1 solved independently: k = k0 - 2 sqrt(2/pi) kn sigma(k)."""
    k0 = params["k1"]

    def gap(k):
        stretch = model.frf(FREQ, {**params, "k1": k}, outputs=["stretch"])["stretch"]
        sigma = math.sqrt(np.trapezoid(np.abs(stretch) ** 2 * psd, FREQ))
        return k - (k0 - 2 * math.sqrt(2 / math.pi) * kn * sigma)
    return optimize.brentq(gap, 0.2 * k0, k0)


def synthetic_study(folder: Path, study, effect=None, softening_kn=None, seed=0, fixed=None):
    """A 3-magnitude study whose /spectra come from lateral-3dof-B (+ effect) as a Hann
    Welch estimate on 8 s segments expects them (:func:`welch_expected`), with noise."""
    path, config = study
    config["sessions"] = [dict(config["sessions"][0], id=f"e{i + 1}", magnitude=m)
                          for i, m in enumerate(MAGNITUDES)]
    config["model"] = {"name": "lateral-3dof-B", "fixed": fixed or {}}
    config["fit"] = {"targets": ["am"], "objective": "qe_complex", "optimizer": "multistart",
                     "seed": 3, "per": "session"}
    write_config(path, config)
    spec = load_model("lateral-3dof-B")
    if effect:
        spec = apply_effects(spec, [effect])
    if softening_kn:
        spec = spec.extend(outputs={"stretch": {"kind": "deflection", "across": "k1"}})
    model = build(spec)
    params = {n: p.value for n, p in spec.parameters.items()}
    rng = np.random.default_rng(seed)
    cfg = load_config(path)
    with transaction(cfg.output, study=cfg.study, config_text=cfg.text) as f:
        root = f.create_group("spectra")
        for s in cfg.sessions:
            psd = np.full(len(FREQ), s.magnitude ** 2 / (FREQ[-1] - FREQ[0]))
            p = dict(params)
            if softening_kn:
                p["k1"] = equivalent_k1(model, params, psd, softening_kn)
            H = welch_expected(lambda f, p=p: model.frf(f, p, outputs=["apparent_mass"])
                               ["apparent_mass"], FREQ)
            noise = rng.standard_normal(len(H)) + 1j * rng.standard_normal(len(H))
            H = H + ERROR * np.abs(H) * noise     # e |H| in each part, as diagnose assumes
            frf = FRF(FREQ, H, "kg", np.full(len(FREQ), 0.99), np.full(len(FREQ), ERROR), 20, psd)
            write_tree(root.create_group(s.id).create_group("am"), frf.to_tree())
    pipeline.fit(path)
    return path


CASES = {
    "attached_mass": ({"effect": "attached_mass", "at": "base", "f0_hz": 6.0, "mass_kg": 5.0,
                       "zeta": 0.1}, None, ("attached_mass", "base")),
    "link": ({"effect": "link", "at": "m2", "k": 3000.0, "c": 150.0}, None, ("link", "m2")),
    # the frame mass m_f is itself a rigid mass: a plate mass left in the data shows only
    # where m_f is known (fixed), as when the seat was weighed
    "rigid_mass": ({"effect": "rigid_mass", "mass_kg": 6.0}, None, ("rigid_mass", "base")),
    "delay": ({"effect": "delay", "at": "apparent_mass", "tau_s": 0.02}, None,
              ("delay", "apparent_mass")),
    "hysteretic_damping": ({"effect": "hysteretic_damping", "at": "k1", "eta": 0.3}, None,
                           ("hysteretic_damping", "k1")),
    "softening": (None, 1.0e6, ("softening", "k1")),   # k1 about 4, 11, 20 % lower
}


def test_nothing_missing_means_nothing_significant(study):
    path = synthetic_study(study[0].parent, study)
    out = pipeline.diagnose(path)
    assert not any(s["significant"] for s in out["suggestions"])
    assert all(f["max_sigma"] < 6 for f in out["failures"])
    # each candidate's fits are one run of their own, the one the diagnosis names: the
    # joint softening fits (one fit each) and the per-session ones (one per session)
    store = load_config(path).output
    with h5py.File(store, "r") as f:
        runs = json.loads(f["diagnoses/001"].attrs["candidate_runs"])
    fits = read_fits(store)
    assert len(runs) == len(out["suggestions"]) and len(set(runs)) == len(runs)
    for s, run in zip(out["suggestions"], runs):
        block = [r for r in fits.values() if r.run == run]
        assert block, (s["effect"], s["at"])
        joint = s["effect"] == "softening"
        assert len(block) == (1 if joint else len(MAGNITUDES)), (s["effect"], s["at"])
        assert {(r.effects[-1]["effect"], r.effects[-1].get("at")) for r in block} == \
            {(s["effect"], s["at"])}


def test_json_output_has_exactly_the_documented_shape(tmp_path, study_template):
    path = hidden_effect_study(tmp_path, study_template)
    pipeline.fit(path)
    result = CliRunner().invoke(main, ["diagnose", str(path), "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert set(out) == {"baseline", "failures", "suggestions", "calibration", "chain"}
    (rung,) = out["chain"]                        # the one fit run, the base model
    assert set(rung) == {"run", "model", "effects", "value", "parent_run", "suggested_by"}
    assert (rung["run"], rung["effects"], rung["parent_run"]) == ("fit-001", [], "")
    assert rung["value"] == pytest.approx(out["baseline"]["value"], rel=1e-12)
    assert set(out["baseline"]) == {"objective", "value", "refits", "note", "degenerate"}
    for d in out["baseline"]["degenerate"]:      # baseline.undegenerated's notes
        assert set(d) == {"unit", "at_bound", "before", "after", "kept", "still_at_bound"}
    assert out["baseline"]["objective"] == "qe_complex"
    assert out["failures"] and out["suggestions"]
    for f in out["failures"]:
        assert set(f) == {"session", "quantity", "band_hz", "kind", "max_sigma"}
        assert f["kind"] in {"peak", "notch", "low_frequency", "phase_drift", "offset"}
        assert len(f["band_hz"]) == 2 and f["band_hz"][0] <= f["band_hz"][1]
    for s in out["suggestions"]:
        assert set(s) == {"effect", "at", "to", "direction", "params", "value_before", "value_after", "reduction",
                          "delta_bic", "effect_size_sigma", "implausible", "ambiguous", "shared",
                          "dominated", "footing", "significant"}
        assert s["footing"] in {"judged", "exact"}
        assert isinstance(s["significant"], bool) and isinstance(s["params"], dict)
        assert not (s["significant"] and s["implausible"])
    # best first, the implausible after every plausible one
    order = [(s["implausible"] is not None, s["delta_bic"]) for s in out["suggestions"]]
    assert order == sorted(order)
    c = out["calibration"]                        # the mass is significant: calibrated
    assert c["replicates"] == len(c["null_min_dbic"]) >= 2 and c["threshold"] <= -10


def test_a_record_that_changes_halfway_is_flagged_non_stationary():
    from seatfit.diagnose.residuals import nonstationary
    rng = np.random.default_rng(4)
    H = 60 + 20j * np.sin(FREQ)
    e = np.full(len(FREQ), 0.02)

    def half(h):
        noise = rng.standard_normal(len(h)) + 1j * rng.standard_normal(len(h))
        return {"H": h + e * np.abs(h) / np.sqrt(2) * noise, "random_error": e}
    steady = {"s1": {"am": {"first": half(H), "second": half(H)}}}
    changed = {"s1": {"am": {"first": half(H), "second": half(1.15 * H)}}}   # 15 % stiffer
    assert nonstationary(steady) == []
    (note,) = nonstationary(changed)
    assert note.startswith("s1/am: the two halves")


def test_the_default_baseline_is_the_latest_run_of_the_first_target_set(tmp_path):
    """With fit.target_sets a run stores the joint fits and then each set's; diagnose
    takes the joint ones (the config's first set), not the last set written."""
    store = tmp_path / "s.h5"
    runs = {"001": ("a", {"head", "leg"}), "002": ("a", {"head", "leg"}),
            "003": ("a", {"leg"}), "004": ("b", {"head", "leg"}), "005": ("b", {"head"}),
            "006": ("b", {"leg"})}
    with h5py.File(store, "w") as f:
        for fid, (run, _) in runs.items():
            f.create_group(f"fits/{fid}").attrs["run"] = run
    fits = {fid: SimpleNamespace(gof=dict.fromkeys(gof), model="m", effects=(), run=run,
                                 value=1.0, parent_run="", suggested_by="")
            for fid, (run, gof) in runs.items()}

    def pick(fit_id, primary):
        chosen = _baseline_chain(fits, fit_id, store, primary)[-1].fits.values()
        return [fid for fid, fit in fits.items() if any(fit is b for b in chosen)]

    assert pick(None, {"head", "leg"}) == ["004"]           # latest run, its joint fits
    assert pick(None, {"trunk"}) == ["006"]                 # no such set: the latest fit's
    assert pick("002", {"leg"}) == ["001", "002"]           # --fit: that fit's run and set


def test_a_second_diagnosis_judges_the_baseline_the_first_one_did(tmp_path):
    """After a diagnosis stored its refitted baseline and its candidates' fits, the default
    baseline is that refit, never a candidate run (diagnose run twice gives one answer)."""
    store = tmp_path / "s.h5"
    runs = {"001": "a", "002": "a", "003": "diagnose-003-baseline",
            "004": "diagnose-003-baseline", "005": "diagnose-003-0", "006": "diagnose-003-0",
            "007": "diagnose-003-1", "008": "diagnose-003-1"}
    with h5py.File(store, "w") as f:
        for fid, run in runs.items():
            f.create_group(f"fits/{fid}").attrs["run"] = run
    fits = {fid: SimpleNamespace(gof=dict.fromkeys(["am"]), model="m", run=run,
                                 effects=() if int(fid) < 5 else ("x",), value=1.0,
                                 parent_run="", suggested_by="")
            for fid, run in runs.items()}
    chosen = _baseline_chain(fits, None, store, {"am"})[-1].fits.values()
    assert [fid for fid, fit in fits.items() if any(fit is b for b in chosen)] == ["003", "004"]


def test_a_config_that_cannot_be_written_leaves_the_store_as_it_was(tmp_path, study_template):
    """--write-config is written inside the store's transaction: when it fails (here its
    folder is a file), diagnose exits 1 with one line and the store keeps its bytes."""
    path = hidden_effect_study(tmp_path, study_template)
    pipeline.fit(path)
    store = load_config(path).output
    before = store.read_bytes()
    blocker = path.parent / "not-a-folder"
    blocker.write_text("a file\n")
    result = CliRunner().invoke(main, ["diagnose", str(path), "--write-config",
                                       str(blocker / "suggested.yaml")])
    assert result.exit_code == 1, result.output
    errors = [line for line in result.output.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "not-a-folder" in errors[0], result.output
    assert "Traceback" not in result.output
    assert store.read_bytes() == before
    assert sorted(p.name for p in path.parent.iterdir() if p.name.startswith(".")) == []


def test_a_baseline_that_stopped_early_is_refitted_before_any_effect_is_judged(study):
    """Nothing hidden, and a baseline whose optimiser was stopped after 30 iterations: the
    default strategy refits it first, says so, and no effect is called significant."""
    path = synthetic_study(study[0].parent, study)
    config = yaml.safe_load(path.read_text())
    config["fit"].update(optimizer="nelder-mead", options={"maxiter": 30})
    write_config(path, config)
    pipeline.fit(path)
    out = pipeline.diagnose(path)
    b = out["baseline"]
    assert len(b["refits"]) == 3 and all(r["after"] < 0.99 * r["before"] for r in b["refits"])
    assert "the stored baseline was not the best fit" in b["note"]
    assert not any(s["significant"] for s in out["suggestions"])

"""Cohort statistics as data: /cohort/<label> in the store and ``cohort`` in
``seatfit report --json`` equal scipy.stats recomputed from the stored per-session fits.

The study: 4 subjects x 3 magnitudes of the sample cohort (lateral-3dof-B apparent
masses, a k1 trend), one planted outlier session, fitted by a short multistart.
"""

import json
import sys
from itertools import combinations
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from scipy import stats as sps

from seatfit.cli import main
from seatfit.errors import StoreError
from seatfit.io.store import transaction
from seatfit.stages.fit import fit
from seatfit.stages.records import (cohort_key, read_cohorts, read_fits, read_spectra,
                                    write_cohorts)
from seatfit.stages.report import report
from test_report_helpers import md_tables

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sample_data"))
import make_cohort_data as sample  # noqa: E402

LABEL = "lateral-3dof-B base (qe_complex)"
OUTLIER = ("s02", 1)                       # subject, magnitude index: 20 kg left in
RTOL = 1e-10                               # stored floats against scipy's, same inputs


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cohort-json")
    path, truth = sample.make_cohort(folder, n_subjects=4, outlier=OUTLIER, fit={
        "optimizer": "multistart", "options": {"max_starts": 8}})
    raw = yaml.safe_load(path.read_text())
    raw["report"] = {"formats": ["md"], "fit_sections": False}
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    fit(path)
    store = folder / "results" / "cohort.h5"
    written = report(path, out=folder / "report")
    return {"path": path, "store": store, "truth": truth, "written": written,
            "sessions": raw["sessions"], "folder": folder}


def _expected(made) -> dict:
    """The statistics recomputed from the stored fits and spectra with numpy and scipy."""
    sessions = {s["id"]: s for s in made["sessions"]}
    fits = [f for f in read_fits(made["store"]).values() if f.unit in sessions]
    mags = sorted({s["magnitude"] for s in sessions.values()})
    subjects = sorted({s["subject"] for s in sessions.values()})
    value = {(sessions[f.unit]["subject"], sessions[f.unit]["magnitude"]): f.values
             for f in fits}
    names = list(fits[0].values)
    out = {"fits": sorted(f.fit_id for f in fits), "by_magnitude": {}, "effect": {}}
    for m in mags:
        table = {}
        for n in names:
            v = np.array([value[(s, m)][n] for s in subjects])
            sd = np.std(v, ddof=1)
            table[n] = {"mean": np.mean(v), "sd": sd, "cv_pct": 100 * sd / abs(np.mean(v)),
                        "n": len(v)}
        out["by_magnitude"][f"{m:g}"] = table
    for n in names:
        cols = [np.array([value[(s, m)][n] for s in subjects]) for m in mags]
        fr = sps.friedmanchisquare(*cols)
        pairs = {}
        for (i, a), (j, b) in combinations(enumerate(mags), 2):
            w = sps.wilcoxon(cols[j] - cols[i])
            change = 100 * np.median((cols[j] - cols[i]) / cols[i])
            pairs[(f"{a:g}", f"{b:g}")] = (w.statistic, w.pvalue, len(subjects), change)
        out["effect"][n] = {"friedman": (fr.statistic, fr.pvalue, len(subjects)),
                            "pairs": pairs}
    spectra = read_spectra(made["store"])
    z_of = {}
    for m in mags:
        ids = [sid for sid, s in sessions.items() if s["magnitude"] == m]
        H = np.array([spectra[sid]["am"].H for sid in ids])
        med = np.median(H.real, axis=0) + 1j * np.median(H.imag, axis=0)
        d = np.mean(np.abs(H - med), axis=1) / np.median(np.abs(med))
        z = (d - np.median(d)) / (1.4826 * np.median(np.abs(d - np.median(d))))
        z_of.update({sid: (di, zi) for sid, di, zi in zip(ids, d, z)})
    out["outliers"] = {sid: dz for sid, dz in z_of.items() if dz[1] > 3.5}
    return out


def _check(entry: dict, expected: dict) -> None:
    """One stored / printed cohort entry against the recomputed statistics."""
    assert entry["label"] == LABEL
    assert sorted(entry["fits"]) == expected["fits"]
    assert entry["subjects"] == 4 and entry["magnitudes"] == ["0.3", "0.98", "1.92"]
    assert set(entry["by_magnitude"]) == set(expected["by_magnitude"])
    for mag, table in expected["by_magnitude"].items():
        assert set(entry["by_magnitude"][mag]) == set(table)
        for n, want in table.items():
            got = entry["by_magnitude"][mag][n]
            assert got["n"] == want["n"]
            for k in ("mean", "sd", "cv_pct"):
                assert got[k] == pytest.approx(want[k], rel=RTOL), (mag, n, k)
    assert set(entry["magnitude_effect"]) == set(expected["effect"])
    for n, want in expected["effect"].items():
        got = entry["magnitude_effect"][n]
        chi2, p, k = want["friedman"]
        assert got["friedman"]["statistic"] == pytest.approx(chi2, rel=RTOL)
        assert got["friedman"]["p"] == pytest.approx(p, rel=RTOL)
        assert got["friedman"]["n"] == k
        pairs = {(q["from"], q["to"]): q for q in got["pairs"]}
        assert set(pairs) == set(want["pairs"])
        for key, (w, pw, k, change) in want["pairs"].items():
            q = pairs[key]
            assert q["statistic"] == pytest.approx(w, rel=RTOL), (n, key)
            assert q["p"] == pytest.approx(pw, rel=RTOL), (n, key)
            assert q["n"] == k
            assert q["median_change_pct"] == pytest.approx(change, rel=RTOL)
            assert q["direction"] == ("increase" if change > 0 else "decrease")
            assert q["significant"] == (pw < 0.05)
    flagged = {o["session"]: o for o in entry["outliers"]}
    assert set(flagged) == set(expected["outliers"])
    for sid, (d, z) in expected["outliers"].items():
        assert flagged[sid]["distance"] == pytest.approx(d, rel=RTOL)
        assert flagged[sid]["z"] == pytest.approx(z, rel=RTOL)


def test_the_stored_cohort_statistics_equal_scipy_on_the_stored_fits(made):
    with h5py.File(made["store"], "r") as f:
        assert list(f["cohort"]) == [cohort_key(LABEL)]
        assert f["cohort"][cohort_key(LABEL)].attrs["label"] == LABEL
    entries = read_cohorts(made["store"])
    assert len(entries) == 1
    expected = _expected(made)
    # the planted outlier is the one flagged (and the only one)
    assert list(expected["outliers"]) == [sample.session_id(*OUTLIER)]
    _check(entries[0], expected)
    assert made["written"]["cohort"] == entries


def test_report_json_prints_the_stored_cohort_and_a_rerun_replaces_it(made, tmp_path):
    with h5py.File(made["store"], "r") as f:
        before = {"fits": sorted(f["fits"]), "spectra": sorted(f["spectra"]),
                  "config": f.attrs["config"], "study": f.attrs["study"]}
    result = CliRunner().invoke(main, ["report", str(made["path"]), "--json",
                                       "--out", str(tmp_path / "r")])
    assert result.exit_code == 0, result.output
    printed = json.loads(result.stdout)["cohort"]
    assert len(printed) == 1
    _check(printed[0], _expected(made))
    assert printed == read_cohorts(made["store"])
    with h5py.File(made["store"], "r") as f:
        assert list(f["cohort"]) == [cohort_key(LABEL)]          # replaced, not added
        after = {"fits": sorted(f["fits"]), "spectra": sorted(f["spectra"]),
                 "config": f.attrs["config"], "study": f.attrs["study"]}
    assert after == before


def test_the_magnitude_effect_table_shows_scipy_statistics_n_and_p(made):
    text = Path(made["written"]["markdown"]).read_text(encoding="utf-8")
    table = next(t for t in md_tables(text) if t["h2"] == f"Cohort statistics: {LABEL}"
                 and t["h3"] == "Effect of magnitude")
    assert table["header"][:6] == ["parameter", "test", "magnitudes (m/s²)", "n",
                                   "statistic", "p"]
    rows = {(r[0], r[2]): r for r in table["rows"]}
    for n, want in _expected(made)["effect"].items():
        chi2, p, k = want["friedman"]
        row = rows[(n, "0.3, 0.98, 1.92")]
        assert row[1] == "Friedman χ²"
        assert row[3:6] == [str(k), f"{chi2:.4g}", f"{p:.4g}"]
        for (a, b), (w, pw, k, change) in want["pairs"].items():
            row = rows[(n, f"{a}→{b}")]
            assert row[1] == "Wilcoxon W"
            assert row[3:6] == [str(k), f"{w:.4g}", f"{pw:.4g}"]
            assert float(row[6].split()[1]) == pytest.approx(change, rel=1e-3)


def test_the_across_sessions_table_shows_the_stored_mean_sd_and_cv(made):
    text = Path(made["written"]["markdown"]).read_text(encoding="utf-8")
    table = next(t for t in md_tables(text) if t["h2"] == "Parameters across sessions"
                 and t["h3"] == f"{LABEL}, magnitude 0.98 m/s² rms")
    rows = {r[0]: r for r in table["rows"]}
    want = _expected(made)["by_magnitude"]["0.98"]["k1"]
    col = table["header"].index("k1 (N/m)")
    for label, key in (("Mean", "mean"), ("SD", "sd"), ("CV (%)", "cv_pct")):
        assert float(rows[label][col]) == pytest.approx(want[key], rel=1e-5)


def test_a_failed_cohort_write_leaves_the_store_as_it_was(made, tmp_path, monkeypatch):
    import seatfit.stages.report as stage

    def boom(f, entries):
        raise StoreError("cannot write /cohort")
    monkeypatch.setattr(stage, "write_cohorts", boom)
    data = made["store"].read_bytes()
    result = CliRunner().invoke(main, ["report", str(made["path"]), "--out", str(tmp_path)])
    assert result.exit_code == 1
    assert result.stderr.strip() == "error: cannot write /cohort"
    assert made["store"].read_bytes() == data
    assert not list(made["store"].parent.glob(".*.tmp.h5"))


def test_a_label_with_a_slash_round_trips_and_other_labels_are_kept(tmp_path):
    store = tmp_path / "s.h5"
    one = {"label": "configs/m.yaml base (nie)", "fits": ["001-x-a"], "by_magnitude": {},
           "sd": None}
    two = {"label": "100% b (qe)", "fits": ["002-x-b"], "excluded": ["a"]}
    with transaction(store, study="t", config_text="") as f:
        write_cohorts(f, [one, two])
    changed = {**one, "fits": ["003-x-a"]}
    with transaction(store, study="t", config_text="") as f:
        write_cohorts(f, [changed])
    assert read_cohorts(store) == [two, changed]
    with pytest.raises(ValueError):                    # NaN is not JSON: never stored
        with transaction(store, study="t", config_text="") as f:
            write_cohorts(f, [{**one, "sd": float("nan")}])
    assert read_cohorts(store) == [two, changed]


def test_a_store_that_may_not_be_written_is_reported_with_its_statistics_unstored(
        made, tmp_path, monkeypatch):
    """A shared read-only copy (os.access says no write; the tests run as root, whom
    permissions do not stop): the report and its JSON carry the same statistics, the
    store is left as it was, and the CLI says they were not stored."""
    import seatfit.stages.report as stage

    monkeypatch.setattr(stage, "_writable", lambda store: False)
    data = made["store"].read_bytes()
    result = CliRunner().invoke(main, ["report", str(made["path"]), "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert "not stored: the store is read-only" in result.output
    assert made["store"].read_bytes() == data
    out = CliRunner().invoke(main, ["report", str(made["path"]), "--out", str(tmp_path),
                                    "--json"])
    _check(next(e for e in json.loads(out.output)["cohort"] if e["label"] == LABEL),
           _expected(made))

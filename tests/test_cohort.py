"""Cohorts: the sample cohort's trend and outlier are found; the engines agree bit for bit."""

import dataclasses
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from seatfit.cohort import stats
from seatfit.cohort.engine import JobFailure, run_jobs
from seatfit.stages.fit import plan_jobs, run_fits
from seatfit.stages.records import read_spectra
from seatfit.errors import ConfigError, FitError
from seatfit.fit.record import FitRecord
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sample_data"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import make_cohort_data as sample  # noqa: E402
from outcomes import same_results  # noqa: E402


@pytest.fixture(scope="module")
def cohort(tmp_path_factory):
    """The sample cohort (trend in k1, one planted outlier), fitted in this process."""
    path, truth = sample.make_cohort(tmp_path_factory.mktemp("cohort"))
    run = run_fits(path)
    assert not run.failures, run.failure_message()
    return run, read_spectra(run.store), truth


@pytest.fixture(scope="module")
def control(tmp_path_factory):
    """The same cohort without the trend and without the outlier."""
    path, truth = sample.make_cohort(tmp_path_factory.mktemp("control"), trend=0.0, outlier=None)
    run = run_fits(path)
    assert not run.failures, run.failure_message()
    return run, read_spectra(run.store), truth


def rows_of(run):
    return stats.parameter_rows(run.results, run.cfg.sessions)


# --- statistics ------------------------------------------------------------------------

def test_the_softening_trend_in_k1_is_detected_with_its_direction(cohort):
    run, _, truth = cohort
    assert truth["trend"] == {"param": "k1", "per_step": 0.10}
    effect = stats.magnitude_effect(rows_of(run))
    k1 = effect["k1"]
    assert k1["friedman"]["n"] == 12 and k1["friedman"]["p"] < 0.05
    assert [(p["from"], p["to"]) for p in k1["pairs"]] == [("0.3", "0.98"), ("0.3", "1.92"),
                                                           ("0.98", "1.92")]
    for pair in k1["pairs"]:
        assert pair["p"] < 0.05 and pair["significant"], pair
        assert pair["direction"] == "decrease"
    # about -10 % per step, -19 % over two
    assert k1["pairs"][0]["median_change_pct"] == pytest.approx(-10, abs=4)
    assert k1["pairs"][1]["median_change_pct"] == pytest.approx(-19, abs=4)
    # parameters without a trend stay quiet in the Friedman test
    quiet = [n for n in ("m_f", "m1", "k2", "c1", "k3") if effect[n]["friedman"]["p"] < 0.05]
    assert not quiet, quiet


def test_the_no_trend_control_shows_no_effect_of_magnitude(control):
    run, _, _ = control
    k1 = stats.magnitude_effect(rows_of(run))["k1"]
    assert k1["friedman"]["p"] >= 0.05
    assert not any(p["significant"] for p in k1["pairs"]), k1["pairs"]


def test_the_planted_outlier_is_flagged_and_no_other(cohort, control):
    run, spectra, truth = cohort
    scores = stats.frf_outliers(spectra, run.cfg.sessions, "am")
    assert len(scores) == 36
    flagged = stats.flagged(scores)
    assert [s.session for s in flagged] == [truth["outlier"]] == ["s07-e2"]
    assert flagged[0].magnitude == "0.98" and flagged[0].z > stats.OUTLIER_Z
    assert "s07-e2" not in flagged[0].reason and "robust z" in flagged[0].reason
    c_run, c_spectra, _ = control
    assert stats.flagged(stats.frf_outliers(c_spectra, c_run.cfg.sessions, "am")) == []


def test_outliers_are_listed_always_and_excluded_only_when_asked(cohort):
    run, spectra, _ = cohort
    kept = stats.cohort_statistics(run.cfg.sessions, spectra, run.results, quantity="am")
    assert [o["session"] for o in kept["outliers"]] == ["s07-e2"] and kept["excluded"] == []
    assert kept["by_magnitude"]["0.98"]["k1"]["n"] == 12
    dropped = stats.cohort_statistics(run.cfg.sessions, spectra, run.results, quantity="am",
                                      exclude_outliers=True)
    assert dropped["excluded"] == ["s07-e2"]
    assert dropped["by_magnitude"]["0.98"]["k1"]["n"] == 11
    assert dropped["by_magnitude"]["0.3"]["k1"]["n"] == 12
    # the subject leaves the Friedman test and the pairs with 0.98, not the 0.3-1.92 pair
    k1 = dropped["magnitude_effect"]["k1"]
    assert k1["friedman"]["n"] == 11 and [p["n"] for p in k1["pairs"]] == [11, 12, 11]
    # the wrong plate mass shows in the frame mass of the fit, which exclusion removes
    assert kept["by_magnitude"]["0.98"]["m_f"]["mean"] > \
        dropped["by_magnitude"]["0.98"]["m_f"]["mean"] + 1.0


def test_per_magnitude_tables_are_mean_sd_and_cv_across_subjects(cohort):
    run, _, _ = cohort
    rows = rows_of(run)
    table = stats.by_magnitude(rows, names=["k1", "c2"])
    assert list(table) == ["0.3", "0.98", "1.92"] and list(table["0.3"]) == ["k1", "c2"]
    v = np.array([r["params"]["k1"] for r in rows if r["magnitude"] == 1.92])
    t = table["1.92"]["k1"]
    assert t["n"] == 12 and t["mean"] == pytest.approx(v.mean())
    assert t["sd"] == pytest.approx(v.std(ddof=1))
    assert t["cv_pct"] == pytest.approx(100 * v.std(ddof=1) / v.mean())
    # the softening shows in the means: about 10 % per step
    means = [table[m]["k1"]["mean"] for m in table]
    assert means[0] > means[1] > means[2]


def test_across_vs_mean_compares_averaged_fits_with_the_fit_of_the_mean(tmp_path, cohort):
    run, _, _ = cohort
    path, _ = sample.make_cohort(tmp_path, fit={"per": "mean"})
    mean_run = run_fits(path)
    assert [s.unit for s in mean_run.specs] == ["mean-0.3", "mean-0.98", "mean-1.92"]
    assert all(len(s.sessions) == 12 for s in mean_run.specs)
    table = stats.across_vs_mean(rows_of(run), mean_run.results, exclude=["s07-e2"])
    assert list(table) == ["0.3", "0.98", "1.92"]
    k1 = table["1.92"]["k1"]
    assert k1["mean"] == pytest.approx(k1["across"], rel=0.1)
    assert k1["diff_pct"] == pytest.approx(100 * (k1["mean"] - k1["across"]) / k1["across"])
    # the mean FRF at 0.98 carries the outlier's 20 kg / 12 in its frame mass
    m_f = table["0.98"]["m_f"]
    assert m_f["mean"] - m_f["across"] == pytest.approx(20 / 12, abs=0.6)


def test_stiffness_reduction_cases_shift_the_resonance(cohort):
    run, _, _ = cohort
    model = build(load_model("lateral-3dof-B"))
    freq = np.arange(0.25, 10.0, 0.02)
    out = stats.sensitivity_cases(model, rows_of(run), {"k2": ["k2"], "c3": ["c3"]},
                                  freq_hz=freq, magnitude=0.3)
    k2, c3 = out["cases"]["k2"], out["cases"]["c3"]
    assert k2["n"] == 12 and k2["params"] == ["k2"]
    assert k2["shift_median_hz"] < -0.05 and k2["p"] < 0.05 and k2["significant"]
    # a damper is no stiffness: a 30 % change of c3 barely moves the principal resonance
    assert abs(c3["shift_median_hz"]) < 0.5 * abs(k2["shift_median_hz"])
    assert out["compare"][0]["larger_shift"] == "k2"
    with pytest.raises(ConfigError, match="k9"):
        stats.sensitivity_cases(model, rows_of(run), {"bad": ["k9"]}, freq_hz=freq)


def test_robust_z_and_distance_helpers():
    z = stats.robust_z(np.array([1.0, 1.1, 0.9, 1.0, 5.0]))
    assert z[-1] > 3.5 and abs(z[0]) < 1
    assert np.all(stats.robust_z(np.ones(4)) == 0)
    H = np.array([1 + 1j, 2.0, 3j])
    assert stats.frf_distance(H, H) == 0
    assert stats.frf_distance(2 * H, H) == pytest.approx(np.mean(np.abs(H)) / np.median(np.abs(H)))


# --- the engine ------------------------------------------------------------------------

def broken(spec):
    """The same job with NaN data: the optimiser fails on it."""
    sid = spec.sessions[0]
    frf = spec.spectra[sid]["am"]
    bad = dataclasses.replace(frf, H=np.full_like(frf.H, np.nan))
    return dataclasses.replace(spec, spectra={sid: {"am": bad}})


@pytest.fixture(scope="module")
def few_jobs(cohort):
    """Six jobs of the cohort, the fourth with broken data, and their in-process outcomes."""
    run, _, _ = cohort
    specs = list(run.specs[:6])
    specs[3] = broken(specs[3])
    seen = []
    serial = run_jobs(specs, progress=lambda done, total, r: seen.append((done, total)))
    assert seen == [(k, 6) for k in range(1, 7)]
    return specs, serial


def test_a_failed_session_is_reported_by_name_and_the_others_land(few_jobs, cohort):
    specs, serial = few_jobs
    assert isinstance(serial[3], JobFailure) and serial[3].unit == specs[3].unit == "s02-e1"
    assert "s02-e1" in str(serial[3]) and serial[3].message
    assert all(isinstance(r, FitRecord) for k, r in enumerate(serial) if k != 3)
    assert [r.unit for r in serial] == [s.unit for s in specs]
    # the jobs that did not fail are the cohort run's own fits, bit for bit
    run, _, _ = cohort
    good = [k for k in range(6) if k != 3]
    assert same_results([serial[k] for k in good], [run.outcomes[k] for k in good])


def test_two_local_processes_give_the_in_process_results_bit_for_bit(few_jobs, monkeypatch):
    """With no start-up cost counted, the pool takes every job after the first."""
    import seatfit.cohort.engine as engine

    specs, serial = few_jobs
    pooled = []
    run_processes = engine._run_processes
    monkeypatch.setattr(engine, "POOL_START_S", 0.0)
    monkeypatch.setattr(engine, "_run_processes",
                        lambda left, *a: pooled.append(len(left)) or run_processes(left, *a))
    parallel = run_jobs(specs, jobs=2)
    assert pooled == [5]
    assert same_results(serial, parallel)
    assert isinstance(parallel[3], JobFailure) and parallel[3].unit == "s02-e1"


def test_short_jobs_never_wait_for_a_pool(few_jobs, monkeypatch):
    """Jobs whose total time cannot pay for starting workers run in this process."""
    import seatfit.cohort.engine as engine

    specs, serial = few_jobs
    # 20 jobs of 1 s on 2 workers save 10 s, more than the 3 s start-up; 5 of 0.5 s, 1.25 s
    assert engine._pool_pays(1.0, 20, 2) and not engine._pool_pays(0.5, 5, 2)
    monkeypatch.setattr(engine, "POOL_START_S", 1e9)
    monkeypatch.setattr(engine, "_run_processes", lambda *a: pytest.fail("a pool was started"))
    assert same_results(serial, run_jobs(specs, jobs=2))


def test_a_dask_local_cluster_gives_the_local_process_results(few_jobs):
    pytest.importorskip("distributed", reason="Dask is not installed: pip install "
                                              "'dask[distributed]' to run the Dask engine test")
    specs, serial = few_jobs
    dask = run_jobs(specs, jobs=2, scheduler="local")
    assert same_results(serial, dask)
    assert isinstance(dask[3], JobFailure) and dask[3].unit == "s02-e1"


def test_the_random_stream_of_a_job_is_its_place_not_its_worker(cohort):
    run, _, _ = cohort
    # a seeded stochastic optimiser: job i always draws from SeedSequence(seed, (i,))
    spec = dataclasses.replace(run.specs[0], optimizer="ga",
                               options={"pop_size": 8, "elites": 1, "generations": 2})
    a, b = run_jobs([spec, spec])                   # two jobs, same place (index 0)
    assert same_results([a], [b])
    moved = dataclasses.replace(spec, index=5)
    c, = run_jobs([moved])
    assert not same_results([a], [c])


def test_bad_engine_arguments_fail_before_any_work(cohort):
    run, _, _ = cohort
    with pytest.raises(ConfigError, match="at least 1"):
        run_jobs(run.specs, jobs=0)
    with pytest.raises(FitError, match="unknown optimizer"):
        plan_jobs(run.cfg.path, optimizer="hom2")


# --- the report shows the statistics ---------------------------------------------------

def _config_with(run, folder, **sections):
    """The cohort's config (same store) with ``sections`` replaced."""
    import yaml
    raw = yaml.safe_load(run.cfg.text)
    raw["output"] = str(run.cfg.output)
    raw.update(sections)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


@pytest.fixture(scope="module")
def cohort_report(cohort, tmp_path_factory):
    """The cohort's per-session fits written to its store, plus per: mean fits of the
    same model, and the Markdown report with a stiffness-reduction case."""
    from seatfit.stages.fit import fit, write_run
    from seatfit.stages.report import report
    from test_report_helpers import md_tables
    run, _, truth = cohort
    write_run(run)
    folder = tmp_path_factory.mktemp("cohort-report")
    fit(_config_with(run, folder / "mean", fit={**_fit_section(run), "per": "mean"}))
    path = _config_with(run, folder, report={"formats": ["md"], "fit_sections": False,
                                             "cohort": {"cases": {"legs": ["k2"]}}})
    written = report(path, out=folder / "report")
    text = open(written["markdown"], encoding="utf-8").read()
    return {"path": path, "text": text, "tables": md_tables(text), "truth": truth, "run": run}


def _fit_section(run):
    import yaml
    return yaml.safe_load(run.cfg.text)["fit"]


def _table(made, h3, h2="Cohort statistics: lateral-3dof-B base (qe_complex)"):
    found = [t for t in made["tables"] if t["h2"] == h2 and t["h3"] == h3]
    assert len(found) == 1, (h2, h3, [(t["h2"], t["h3"]) for t in made["tables"]])
    return found[0]


def test_the_report_lists_the_planted_outlier_and_no_other(cohort_report):
    t = _table(cohort_report, "Outlier sessions")
    assert [r[0] for r in t["rows"]] == [cohort_report["truth"]["outlier"]]
    row = dict(zip(t["header"], t["rows"][0]))
    assert row["statistics"] == "kept" and float(row["robust z"]) > stats.OUTLIER_Z


def test_the_report_shows_the_k1_trend_with_its_direction_and_size(cohort_report):
    """Truth: k1 falls 10 % per magnitude step, so -10 %, -19 %, -10 % between pairs."""
    t = _table(cohort_report, "Effect of magnitude")
    rows = {(r[0], r[2]): dict(zip(t["header"], r)) for r in t["rows"]}
    step = cohort_report["truth"]["trend"]["per_step"]
    expected = {"0.3→0.98": -step, "0.3→1.92": (1 - step) ** 2 - 1, "0.98→1.92": -step}
    for pair, change in expected.items():
        row = rows[("k1", pair)]
        cell = row["median change (%)"]
        assert row["test"] == "Wilcoxon W" and row["n"] == "12"
        assert cell.startswith("↓") and cell.endswith("*"), cell
        assert float(cell.split()[1]) == pytest.approx(100 * change, abs=4.0)
        assert float(row["p"]) < 0.05
    friedman = rows[("k1", "0.3, 0.98, 1.92")]
    assert friedman["test"] == "Friedman χ²" and float(friedman["p"]) < 0.05
    # a parameter without a trend is not significant at every pair
    k2 = [r["median change (%)"] for (n, _), r in rows.items()
          if n == "k2" and r["test"] == "Wilcoxon W"]
    assert len(k2) == 3 and sum(c.endswith("*") for c in k2) < 3


def test_the_report_compares_across_with_the_fit_of_the_mean(cohort_report):
    t = _table(cohort_report, "Across vs mean")
    k1 = dict(zip(t["header"], next(r for r in t["rows"] if r[0] == "k1")))
    rows = stats.parameter_rows(cohort_report["run"].results, cohort_report["run"].cfg.sessions)
    for mag in ("0.3", "0.98", "1.92"):
        across = np.mean([r["params"]["k1"] for r in rows if f"{r['magnitude']:g}" == mag])
        assert float(k1[f"across {mag}"]) == pytest.approx(across, rel=1e-5)
        # the fit of the mean FRF lands near the average of the fits (the y study's Table 8)
        assert abs(float(k1[f"diff (%) {mag}"])) < 10


def test_the_report_shows_the_stiffness_reduction_case(cohort_report):
    t = _table(cohort_report, "Stiffness-reduction cases at 0.3 m/s²")
    row = dict(zip(t["header"], t["rows"][0]))
    assert row["case"] == "legs" and row["parameters"] == "k2" and row["n"] == "12"
    # a softer spring: the principal resonance falls, significantly across the subjects
    assert float(row["shift (Hz)"]) < -0.05 and row["p < 0.05"] == "yes"


def test_excluding_outliers_marks_them_and_leaves_them_out_of_the_statistics(cohort_report, tmp_path):
    from seatfit.stages.report import report
    from test_report_helpers import md_tables
    run, outlier = cohort_report["run"], cohort_report["truth"]["outlier"]
    path = _config_with(run, tmp_path, report={"formats": ["md"], "fit_sections": False,
                                               "cohort": {"exclude_outliers": True}})
    tables = md_tables(open(report(path, out=tmp_path / "r")["markdown"], encoding="utf-8").read())
    across = next(t for t in tables if t["h2"] == "Parameters across sessions"
                  and t["h3"].endswith("magnitude 0.98 m/s² rms"))
    rows = {r[0]: r for r in across["rows"]}
    assert rows[outlier][1].endswith("(excluded)")
    k1 = across["header"].index(next(h for h in across["header"] if h.startswith("k1 ")))
    kept = [float(r[k1]) for sid, r in rows.items() if sid.endswith("-e2") and sid != outlier]
    assert len(kept) == 11
    assert float(rows["Mean"][k1]) == pytest.approx(np.mean(kept), rel=1e-5)
    outliers = next(t for t in tables if t["h3"] == "Outlier sessions")
    assert outliers["rows"][0][4] == "excluded"


def test_bad_cohort_options_are_one_line_errors(cohort_report, tmp_path):
    from seatfit.stages.report import report
    run = cohort_report["run"]
    for cohort, message in (({"exclude_outlier": True}, "report.cohort.exclude_outlier: unknown key"),
                            ({"quantity": "amm"}, "report.cohort.quantity: 'amm'"),
                            ({"factor": 1.5}, "report.cohort.factor"),
                            ({"cases": {"x": ["k9"]}}, "k9")):
        path = _config_with(run, tmp_path, report={"formats": ["md"], "fit_sections": False,
                                                   "cohort": cohort})
        with pytest.raises(ConfigError, match=re.escape(message)):
            report(path, out=tmp_path / "r")

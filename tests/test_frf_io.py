"""FRFs in and out: ``kind: frf`` quantities read from CSV tables and UFF 58 records, and
``seatfit export --format uff58|csv``.

Truths: the closed-form apparent mass of vertical-sdof, M = m0 + m1 (k1 + j w c1) /
(k1 - w^2 m1 + j w c1), written in units and conventions a lab uses; pyuff (an
independent reader) for what the exported files hold; hashlib for the provenance; and,
for the round trips, the estimated FRFs and fits they started from.
"""

from __future__ import annotations

import hashlib
import json
import sys

import h5py
import numpy as np
import pandas as pd
import pyuff
import pytest
import yaml
from click.testing import CliRunner

from conftest import make_study, write_config
from seatfit import pipeline
from seatfit.cli import main
from seatfit.config import derived_config, load_config
from seatfit.errors import ConfigError, DataError
from seatfit.io.uff import read_uff

G0 = 9.80665
LBF_N = 4.4482216152605
TRUTH = {"m0": 6.0, "m1": 45.0, "k1": 3.0e4, "c1": 1000.0}
FREQ = np.linspace(0.5, 15.0, 59)
FIT = {"targets": ["am"], "objective": "qe_complex", "weights": "random_error",
       "optimizer": "multistart", "seed": 3, "per": "session"}


def sdof_am(freq_hz, p=TRUTH):
    """Closed-form apparent mass of vertical-sdof (kg), time dependence exp(+j w t)."""
    w = 2 * np.pi * np.asarray(freq_hz)
    z = p["k1"] + 1j * w * p["c1"]
    return p["m0"] + p["m1"] * z / (z - w ** 2 * p["m1"])


def cli(*args):
    result = CliRunner().invoke(main, [str(a) for a in args])
    return result.exit_code, result.output


def frf_config(folder, quantity: dict, sessions=("s1",), fit=None, name="imported"):
    """A study of imported FRFs only: no logs, no channels, no Welch settings."""
    raw = {"study": name, "output": f"{name}.h5",
           "sessions": [{"id": s, "subject": "p1", "magnitude": 1.0} for s in sessions],
           "estimate": {"quantities": [{"name": "am", "kind": "frf", **quantity}]},
           "model": {"name": "vertical-sdof"}, "fit": fit or FIT}
    return write_config(folder / f"{name}.yaml", raw)


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    """A two-session study estimated from logs and fitted (vertical-sdof to am), exported
    as CSV and UFF 58."""
    folder = tmp_path_factory.mktemp("fitted")
    path, raw = make_study(folder, sessions=("s1", "s2"), noise=0.05)
    raw.update(model={"name": "vertical-sdof"}, fit=FIT)
    write_config(path, raw)
    assert cli("run", path, "--quiet")[0] == 0
    for fmt in ("csv", "uff58"):
        code, out = cli("export", path, "--format", fmt, "--out", folder / fmt)
        assert code == 0, out
    return folder, path


def test_an_exported_uff58_file_holds_the_stored_frfs_as_pyuff_reads_them(fitted):
    folder, path = fitted
    store = load_config(path).output
    spectra, fits = pipeline.read_spectra(store), pipeline.read_fits(store)
    sets = pyuff.UFF(str(folder / "uff58" / "s1_am.uff")).read_sets()
    assert [s["func_type"] for s in sets] == [4, 6, 4]           # FRF, its coherence, model
    meas, coh, model = sets
    am = spectra["s1"]["am"]
    np.testing.assert_array_equal(meas["x"], am.freq_hz)
    assert np.max(np.abs(meas["data"] - am.H) / np.abs(am.H)) < 1e-12
    np.testing.assert_array_equal(coh["data"], am.coherence)
    fit = next(f for f in fits.values() if f.unit == "s1")
    np.testing.assert_array_equal(model["data"], fit.model_frf["s1"]["am"].H)
    assert model["id1"] == f"am model {fit.fit_id}" and meas["id1"] == "am measured"
    # apparent mass: a (reaction) force over an acceleration, in N and m/s^2, over Hz
    assert (meas["ordinate_spec_data_type"], meas["orddenom_spec_data_type"]) == (9, 12)
    assert (meas["ordinate_axis_units_lab"], meas["orddenom_axis_units_lab"]) == ("N", "m/s^2")
    assert (meas["abscissa_spec_data_type"], meas["abscissa_axis_units_lab"]) == (18, "Hz")
    assert (meas["rsp_ent_name"], meas["ref_ent_name"]) == ("seat_force", "seat_acc")
    torso = pyuff.UFF(str(folder / "uff58" / "s1_torso.uff")).read_sets()[0]
    assert (torso["ordinate_spec_data_type"], torso["orddenom_spec_data_type"]) == (12, 12)
    assert (torso["rsp_ent_name"], torso["ref_ent_name"]) == ("torso_acc", "seat_acc")
    assert torso["ref_node"] == meas["ref_node"] != meas["rsp_node"]     # one node per channel
    manifest = json.loads((folder / "uff58" / "export.json").read_text())
    assert {(f["session"], f["quantity"], f["fit"]) for f in manifest["files"]} >= {
        ("s1", "am", fit.fit_id), ("s1", "torso", None)}


def test_uff58_export_read_back_as_kind_frf_gives_the_same_frf(fitted, tmp_path):
    folder, path = fitted
    spectra = pipeline.read_spectra(load_config(path).output)
    cfg = frf_config(tmp_path, {"units": "kg", "path": str(folder / "uff58" / "{session}_am.uff"),
                                "record": {"id1": "am measured"}, "band_hz": [0.5, 15.0]},
                     sessions=("s1", "s2"))
    summary = pipeline.estimate(cfg)
    back = pipeline.read_spectra(summary["store"])
    for s in ("s1", "s2"):
        a, b = spectra[s]["am"], back[s]["am"]
        np.testing.assert_allclose(b.freq_hz, a.freq_hz, rtol=1e-12, atol=0)
        assert np.max(np.abs(b.H - a.H) / np.abs(a.H)) < 1e-9
        np.testing.assert_array_equal(b.coherence, a.coherence)     # its coherence record
        assert b.random_error is None and b.units == "kg"
    file = folder / "uff58" / "s1_am.uff"
    with h5py.File(summary["store"], "r") as f:
        attrs = dict(f["spectra/s1/am"].attrs)
        inputs = json.loads(f["provenance/estimate"].attrs["inputs"])
    assert attrs["source"] == "imported" and attrs["estimator"] == "imported"
    assert attrs["source_file"] == str(file) and attrs["source_format"] == "uff58"
    assert attrs["source_sha256"] == hashlib.sha256(file.read_bytes()).hexdigest()
    assert attrs["kind"] == "apparent_mass" and "am measured" in attrs["source_record"]
    assert str(file) in {i["path"] for i in inputs}


def test_a_csv_table_exported_from_an_estimated_study_fits_to_the_same_parameters(fitted,
                                                                                   tmp_path):
    folder, path = fitted
    store = load_config(path).output
    spectra = pipeline.read_spectra(store)
    table = pd.read_csv(folder / "csv" / "s2_am.csv")          # pandas, not seatfit
    am = spectra["s2"]["am"]
    np.testing.assert_array_equal(table["re"] + 1j * table["im"], am.H)
    np.testing.assert_array_equal(table["random_error"], am.random_error)
    cfg = frf_config(tmp_path, {"units": "kg", "path": str(folder / "csv" / "{session}_am.csv")},
                     sessions=("s1", "s2"))
    code, out = cli("run", cfg, "--quiet")
    assert code == 0, out
    before = {f.unit: f for f in pipeline.read_fits(store).values()}
    after = {f.unit: f for f in pipeline.read_fits(load_config(cfg).output).values()}
    assert set(after) == {"s1", "s2"}
    for unit, fit in after.items():
        for name, p in before[unit].params.items():
            assert fit.params[name].value == pytest.approx(p.value, rel=1e-9), (unit, name)
        assert fit.verdict.noise_floor == before[unit].verdict.noise_floor != "unknown"


def test_the_window_blurring_is_taken_out_of_an_estimate_not_of_an_imported_frf(fitted,
                                                                                 tmp_path):
    """Diagnose judges an estimate with its model's window blurring taken out
    (``fit.budget.without_blur``): of the study estimated from logs (Hann) the lines
    around the resonance move, by the blurring of a Hann window over the model there;
    of the same FRFs read back from the CSV tables (``kind: frf``, made by an estimator
    the config does not describe) no line moves. The exact footing
    (``plan(expected=True)``) blurs the model of the one the same way, of the other not."""
    from seatfit.fit.budget import resolution_error, without_blur
    from seatfit.fit.plan import plan
    from seatfit.models.mechanism import build
    from seatfit.models.spec import load_model
    folder, path = fitted
    model = build(load_model("vertical-sdof"))
    imported = frf_config(tmp_path, {"units": "kg", "path": str(folder / "csv" / "{session}_am.csv")},
                          sessions=("s1", "s2"))
    fits = {f.unit: f.values for f in pipeline.read_fits(load_config(path).output).values()}
    for cfg_path, moves in ((path, True), (imported, False)):
        cfg = load_config(cfg_path)
        if not moves:
            pipeline.estimate(cfg_path)             # the CSV tables read into its store
        spectra = pipeline.read_spectra(cfg.output)
        planned = plan(cfg, spectra, model, per="session", starts=fits)
        units = [(p, p.x0) for _, p in planned]
        judged = without_blur(spectra, units, cfg)
        # the exact footing (FitProblem.expected_windows) puts the same blurring on the
        # model of an estimate, and none on the model of an imported FRF
        exact = dict(plan(cfg, spectra, model, per="session", starts=fits, expected=True))
        for unit, problem in planned:
            x = problem.x0
            (m,), (blur,) = problem.measured, resolution_error(problem, x, "hann")
            take = np.searchsorted(spectra[m.session]["am"].freq_hz, m.frf.freq_hz)
            change = spectra[m.session]["am"].H[take] - judged[m.session]["am"].H[take]
            assert np.abs(blur).max() > 1e-3 * np.abs(m.frf.H).max()   # a blurring to take
            np.testing.assert_allclose(change, blur if moves else 0.0, rtol=0,
                                       atol=1e-12 * np.abs(m.frf.H).max())
            (through,), (sharp,) = exact[unit].responses(x[None, :]), problem.responses(x[None, :])
            np.testing.assert_allclose(through[0] - sharp[0], blur if moves else 0.0, rtol=0,
                                       atol=1e-6 * np.abs(m.frf.H).max())


def test_a_lab_table_in_other_units_and_conventions_reads_as_the_closed_form(tmp_path):
    """N/g, phase in degrees with the physicists' exp(-jwt), an absolute random error."""
    H = sdof_am(FREQ)
    to_n_per_g = G0                                     # 1 kg = 9.80665 N/g
    sd = 0.02 * np.abs(H) * to_n_per_g
    pd.DataFrame({"Frequency [Hz]": FREQ, "|AM| [N/g]": np.abs(H) * to_n_per_g,
                  "phase [deg]": -np.degrees(np.angle(H)), "sd [N/g]": sd}).to_csv(
        tmp_path / "s1.csv", index=False, float_format="%.17g")
    cfg = frf_config(tmp_path, {
        "units": "N/g", "path": "{session}.csv", "convention": "exp(-jwt)",
        "columns": {"frequency": "Frequency [Hz]", "modulus": "|AM| [N/g]",
                    "phase": "phase [deg]", "random_error": "sd [N/g]"},
        "phase_units": "deg", "random_error": "absolute"})
    frf = pipeline.read_spectra(pipeline.estimate(cfg)["store"])["s1"]["am"]
    np.testing.assert_allclose(frf.H, H, rtol=1e-12)
    np.testing.assert_allclose(frf.random_error, 0.02, rtol=1e-12)
    assert frf.coherence is None and frf.units == "kg"
    # lbf/g and radians, real time-dependence convention: the same response
    pd.DataFrame({"f": FREQ, "m": np.abs(H) / (LBF_N / G0), "p": np.angle(H)}).to_csv(
        tmp_path / "lb.csv", index=False, float_format="%.17g")
    cfg = frf_config(tmp_path, {"units": "lbf/g", "path": "lb.csv", "phase_units": "rad",
                                "columns": {"frequency": "f", "modulus": "m", "phase": "p"}},
                     name="lb")
    frf = pipeline.read_spectra(pipeline.estimate(cfg)["store"])["s1"]["am"]
    np.testing.assert_allclose(frf.H, H, rtol=1e-12)


def test_n_avg_gives_bendat_and_piersols_random_error_from_the_coherence(tmp_path):
    g2 = np.linspace(0.5, 0.99, FREQ.size)
    H = sdof_am(FREQ)
    pd.DataFrame({"f_hz": FREQ, "re": H.real, "im": H.imag, "coh": g2}).to_csv(
        tmp_path / "t.csv", index=False, float_format="%.17g")
    cfg = frf_config(tmp_path, {"units": "kg", "path": "t.csv", "n_avg": 20, "columns": {
        "frequency": "f_hz", "real": "re", "imag": "im", "coherence": "coh"}})
    frf = pipeline.read_spectra(pipeline.estimate(cfg)["store"])["s1"]["am"]
    np.testing.assert_allclose(frf.random_error, np.sqrt(1 - g2) / np.sqrt(g2 * 2 * 20),
                               rtol=1e-12)
    assert frf.n_avg == 20


def _noisy_table(folder, with_error: bool):
    rng = np.random.default_rng(4)
    H = sdof_am(FREQ)
    H = H + 0.01 * np.abs(H) * (rng.standard_normal(H.size) + 1j * rng.standard_normal(H.size))
    columns = {"f_hz": FREQ, "re": H.real, "im": H.imag}
    if with_error:
        columns["random_error"] = np.full(FREQ.size, 0.01)
    pd.DataFrame(columns).to_csv(folder / "s1_am.csv", index=False, float_format="%.17g")


def test_without_a_random_error_the_noise_floor_is_unknown(tmp_path):
    # 1 % complex noise on the closed form: with its random error the fit reaches the
    # floor; the same numbers without it cannot be judged, and the verdict says so
    _noisy_table(tmp_path, with_error=True)
    cfg = frf_config(tmp_path, {"units": "kg", "path": "{session}_am.csv"})
    assert cli("run", cfg, "--quiet")[0] == 0
    judged = next(iter(pipeline.read_fits(load_config(cfg).output).values()))
    assert judged.verdict.noise_floor == "reached" and judged.warnings == ()
    assert judged.params["k1"].value == pytest.approx(TRUTH["k1"], rel=0.03)

    _noisy_table(tmp_path, with_error=False)
    code, out = cli("run", cfg, "--force")                      # fit.weights: random_error
    assert code == 1 and out.strip().splitlines()[-1].startswith("error: fit.weights: "
                                                                 "random_error needs a random error")
    cfg = frf_config(tmp_path, {"units": "kg", "path": "{session}_am.csv"},
                     fit={**FIT, "weights": "none"})
    code, out = cli("run", cfg, "--force")
    assert code == 0, out
    assert "warning: session 's1', quantity 'am': no random error" in out
    assert "noise floor unknown (no random error in the data)" in out
    unknown = max(pipeline.read_fits(load_config(cfg).output).values(), key=lambda f: f.fit_id)
    assert unknown.verdict.noise_floor == "unknown" and unknown.verdict.chi2_ratio is None
    assert unknown.warnings and "no random error" in unknown.warnings[0]
    with h5py.File(load_config(cfg).output, "r") as f:
        attrs = f[f"fits/{unknown.fit_id}"].attrs
        assert attrs["noise_floor"] == "unknown" and "no random error" in attrs["warnings"]


def test_a_random_error_of_zero_everywhere_does_not_fake_a_noise_floor(tmp_path):
    # no line has a usable random error: the chi-square would be 0 of 0 terms, "reached"
    H = sdof_am(FREQ)
    pd.DataFrame({"f_hz": FREQ, "re": H.real * 1.1, "im": H.imag,
                  "random_error": np.zeros(FREQ.size)}).to_csv(tmp_path / "s1_am.csv",
                                                               index=False)
    cfg = frf_config(tmp_path, {"units": "kg", "path": "{session}_am.csv"},
                     fit={**FIT, "weights": "none"})
    assert cli("run", cfg, "--quiet")[0] == 0
    fit = next(iter(pipeline.read_fits(load_config(cfg).output).values()))
    assert fit.verdict.noise_floor == "unknown"
    assert fit.warnings == ("am, s1: the random error is zero or infinite at every line: "
                            "noise floor unknown",)


def _ascii_uff(path, records):
    """An ASCII UFF 58 file as another tool writes one (pyuff, not seatfit)."""
    sets = [pyuff.prepare_58(binary=0, func_type=t, rsp_node=rn, rsp_dir=rd, ref_node=1,
                             ref_dir=3, id1=id1, data=d, x=FREQ, abscissa_spacing=0,
                             abscissa_spec_data_type=18, ordinate_spec_data_type=num,
                             orddenom_spec_data_type=den)
            for t, rn, rd, id1, d, num, den in records]
    pyuff.UFF(str(path)).write_sets(sets, mode="add")


def test_a_uff_record_is_picked_by_its_dof_labels_with_its_coherence(tmp_path):
    H, T = sdof_am(FREQ), 1.0 + 0.1j * FREQ
    g2 = np.full(FREQ.size, 0.9)
    _ascii_uff(tmp_path / "lab.uff", [
        (4, 2, 3, "Point2:+Z/Point1:+Z", H, 13, 12),    # apparent mass, z
        (6, 2, 3, "Coherence", g2, 0, 0),               # its coherence
        (4, 3, 3, "Point3:+Z/Point1:+Z", T, 12, 12)])   # a transmissibility, node 3
    cfg = frf_config(tmp_path, {"units": "kg", "path": "lab.uff", "n_avg": 10,
                                "record": {"response": "2:+Z", "reference": "1:Z"}})
    frf = pipeline.read_spectra(pipeline.estimate(cfg)["store"])["s1"]["am"]
    # ASCII UFF prints the frequencies to 6 digits (exact here), the ordinates to 12
    np.testing.assert_array_equal(frf.freq_hz, FREQ)
    np.testing.assert_allclose(frf.H, H, rtol=1e-10)
    np.testing.assert_allclose(frf.random_error, np.sqrt(0.1) / np.sqrt(0.9 * 20), rtol=1e-9)
    src = load_config(cfg).estimate.quantities[0].frf
    with pytest.raises(DataError, match="2 FRF records match"):
        read_uff(tmp_path / "lab.uff", "apparent_mass", src, None)
    with pytest.raises(DataError, match=r"is acceleration over acceleration, but the declared "
                                        r"units make the quantity an apparent mass \(force"):
        read_uff(tmp_path / "lab.uff", "apparent_mass", src, {"response": "3:+Z"})
    with pytest.raises(DataError, match="no FRF record matches"):
        read_uff(tmp_path / "lab.uff", "apparent_mass", src, {"id1": "nothing"})


def test_a_config_of_imported_frfs_needs_no_logs_and_survives_rerooting(tmp_path):
    (tmp_path / "frf").mkdir()
    cfg_path = frf_config(tmp_path, {"units": "1", "path": "frf/{subject}-{session}.csv"},
                          sessions=("s1", "s2"))
    raw = yaml.safe_load(cfg_path.read_text())
    raw["sessions"][1]["frf"] = {"am": "other/s2.csv"}
    write_config(cfg_path, raw)
    cfg = load_config(cfg_path)
    q = cfg.estimate.quantities[0]
    assert q.kind == "transmissibility" and q.frf.format == "csv" and not cfg.channels
    assert q.frf.file_for(cfg.sessions[0], "am") == tmp_path / "frf" / "p1-s1.csv"
    assert q.frf.file_for(cfg.sessions[1], "am") == tmp_path / "other" / "s2.csv"
    (tmp_path / "deep" / "er").mkdir(parents=True)
    moved = tmp_path / "deep" / "er" / "suggested.yaml"
    moved.write_text(derived_config(cfg, moved, cfg.output, "moved", lambda raw: None))
    again = load_config(moved)
    for s_old, s_new in zip(cfg.sessions, again.sessions):
        assert (again.estimate.quantities[0].frf.file_for(s_new, "am")
                == q.frf.file_for(s_old, "am"))


@pytest.mark.parametrize("quantity, message", [
    ({"units": "kgs", "path": "a.csv"}, "unknown FRF unit 'kgs' (did you mean 'kg'?)"),
    ({"units": "kg", "path": "a.csv", "phase_units": "grad",
      "columns": {"frequency": "f", "modulus": "m", "phase": "p"}},
     "phase_units: 'grad' is not one of deg, rad"),
    ({"units": "kg", "path": "a.csv", "columns": {"frequency": "f", "modulus": "m", "phase": "p"}},
     "columns.phase: needs phase_units: deg or rad"),
    ({"units": "kg", "path": "a.csv", "columns": {"frequency": "f", "real": "r"}},
     "give either real and imag or modulus and phase columns"),
    ({"units": "kg", "path": "{sesion}.csv"}, "unknown placeholder {sesion}"),
    ({"units": "kg"}, "session 's1' has no file for 'am'"),
    ({"units": "kg", "path": "a.xlsx"}, "cannot tell the format of 'a.xlsx'"),
    ({"units": "kg", "path": "a.uff", "phase_units": "deg"}, "phase_units and random_error "
                                                            "describe columns.phase"),
    ({"units": "kg", "path": "a.csv", "record": 2}, "picks a record of a UFF 58 file"),
])
def test_bad_frf_quantities_are_one_line_config_errors(tmp_path, quantity, message):
    cfg = frf_config(tmp_path, quantity)
    with pytest.raises(ConfigError) as err:
        load_config(cfg)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_uff_without_the_extra_names_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyuff", None)        # import pyuff -> ImportError
    (tmp_path / "s1.uff").write_text("")
    cfg = frf_config(tmp_path, {"units": "kg", "path": "{session}.uff"})
    code, out = cli("estimate", cfg)
    assert code == 1
    assert out.strip() == ("error: reading or writing UFF 58 files needs the 'uff' extra: "
                           "pip install 'seatfit[uff]'")
    assert not (tmp_path / "imported.h5").exists()

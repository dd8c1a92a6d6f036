"""The report's summary page against the store read with h5py (never the report code):
the verdict and failure bands, the candidates with their key parameters, the candidates'
figure; and the pieces it is made of (key parameters, thinned lines, short coordinates).

The summary states four significant digits: numbers compare at rel = 5e-4.
"""

import json
import math
import re

import h5py
import numpy as np
import pytest

from conftest import SDOF_HIDDEN, hidden_effect_study
from seatfit import pipeline
from seatfit.config import load_config
from seatfit.effects.key import key_parameter
from seatfit.report.figures import _short_coordinates, thin
from seatfit.stages.report import report
from test_report_helpers import (as_float, axes_groups, md_tables, stored_fit,
                                 stored_spectrum, svg_line, svg_root, tick_map, to_data)

FOUR = dict(rel=5e-4)


def test_key_parameters_are_the_physical_numbers():
    p = {"m_a_m2": 4.0, "k_a_m2": 4.0 * (2 * math.pi * 6.0) ** 2, "c_a_m2": 10.0}
    key = key_parameter("attached_mass", "m2", p)
    assert (key.name, key.units) == ("f0", "Hz") and key.value == pytest.approx(6.0, rel=1e-12)
    assert key_parameter("delay", "seat_force", {"tau_seat_force": -0.003}).value == -0.003
    assert key_parameter("link", "m1", {"k_l_m1": 800.0}).units == "N/m"
    assert key_parameter("rigid_mass", "base", {"m_rigid": 2.5}).value == 2.5
    assert key_parameter("attached_mass", "m2", {"m_a_m2": 0.0, "k_a_m2": 1.0}) is None
    assert key_parameter("delay", "x", {}) is None


def test_a_long_line_is_thinned_to_its_pixel_columns_keeping_its_extremes():
    rng = np.random.default_rng(0)
    x = np.linspace(0.0, 100.0, 200_001)
    y = rng.standard_normal(x.size)
    y[123_457] = 40.0                         # one narrow spike, one deep dip
    y[7] = -30.0
    tx, ty = thin(x, y, 600)
    assert len(tx) <= 4 * 600 and np.all(np.diff(tx) > 0)
    assert (tx[0], tx[-1]) == (x[0], x[-1])
    assert ty.max() == 40.0 and ty.min() == -30.0
    # in each pixel column the drawn range is the data's range
    col = np.minimum((x / 100.0 * 600).astype(int), 599)
    tcol = np.minimum((tx / 100.0 * 600).astype(int), 599)
    for c in (0, 17, 370, 599):
        assert ty[tcol == c].max() == y[col == c].max()
        assert ty[tcol == c].min() == y[col == c].min()
    short = np.arange(1000.0)
    sx, sy = thin(short, short ** 2, 600)
    assert np.array_equal(sx, short) and np.array_equal(sy, short ** 2)


def test_svg_geometry_is_rounded_to_a_hundredth_of_a_pixel_and_text_is_kept():
    svg = (b'<svg><path d="M 12.345678 -0.001 L 7.125001 3.999999 z"/>'
           b'<use x="1.23456" y="2.5"/><text transform="translate(3.14159 2.71828)">'
           b'0.123456 Hz</text></svg>')
    out = _short_coordinates(svg)
    assert b'd="M 12.35 0.00 L 7.13 4.00 z"' in out
    assert b'x="1.23" y="2.5"' in out and b"translate(3.14 2.72)" in out
    assert b">0.123456 Hz</text>" in out


@pytest.fixture(scope="module")
def diagnosed(tmp_path_factory, study_template):
    """vertical-sdof fitted to data with a hidden attached mass, diagnosed, reported."""
    folder = tmp_path_factory.mktemp("summary")
    path = hidden_effect_study(folder, study_template)
    pipeline.fit(path)
    pipeline.diagnose(path)
    store = load_config(path).output
    written = report(path, formats="md")
    md = open(written["markdown"], encoding="utf-8").read()
    with h5py.File(store, "r") as f:
        g = f["diagnoses/001"]
        diagnosis = json.loads(g.attrs["json"])
        runs = json.loads(g.attrs["candidate_runs"])
        fits = {k: str(v.attrs["run"]) for k, v in f["fits"].items()}
    return {"path": path, "store": store, "written": written, "md": md,
            "diagnosis": diagnosis, "runs": runs, "fits": fits}


def _table(md, h3):
    (t,) = [t for t in md_tables(md) if t["h2"] == "Summary" and t["h3"] == h3]
    return [dict(zip(t["header"], r)) for r in t["rows"]]


def test_the_verdict_and_failure_bands_are_those_of_the_stored_fit(diagnosed):
    store = diagnosed["store"]
    (base_id,) = [k for k, run in diagnosed["fits"].items() if run == "fit-001"]
    fit = stored_fit(store, base_id)
    (row,) = _table(diagnosed["md"], "Where it fails")
    assert as_float(row["χ²/ν"]) == pytest.approx(fit["attrs"]["chi2_ratio"], **FOUR)
    assert row["noise floor"] == fit["attrs"]["noise_floor"] == "not reached"
    # the bands: runs of at least 3 lines beyond 3 random errors, from the stored arrays
    meas = stored_spectrum(store, "e1", "am")
    model = fit["model"]["e1"]["am"]
    z = np.abs(meas["H"] - model) / (meas["random_error"] * np.abs(meas["H"]))
    edges = np.flatnonzero(np.diff(np.concatenate([[0], (z > 3).astype(int), [0]])))
    bands = [(meas["freq"][a], meas["freq"][b - 1]) for a, b in zip(edges[::2], edges[1::2])
             if b - a >= 3]
    shown = re.findall(r"([-\d.e+]+)-([-\d.e+]+) Hz", row["failure bands (beyond 3 σ)"])
    assert bands and len(shown) == len(bands)
    for (lo, hi), (a, b) in zip(bands, shown):
        assert float(a) == pytest.approx(lo, **FOUR) and float(b) == pytest.approx(hi, **FOUR)
    headline = diagnosed["md"].split("### Verdict")[1].split("###")[0]
    assert "reaches the noise floor in 0 of 1 units" in headline


def test_the_candidates_table_is_the_stored_diagnosis(diagnosed):
    suggestions = diagnosed["diagnosis"]["suggestions"]
    rows = _table(diagnosed["md"], "Candidates")
    assert len(rows) == min(8, len(suggestions))
    for row, s in zip(rows, suggestions):
        assert (row["effect"], row["at"].split(" ")[0]) == (s["effect"], s["at"])
        assert as_float(row["ΔBIC"]) == pytest.approx(s["delta_bic"], **FOUR)
        assert as_float(row["reduction (%)"]) == pytest.approx(100 * s["reduction"], **FOUR)
        assert row["mark"].startswith("significant") == bool(s["significant"])
    top, row = suggestions[0], rows[0]
    assert (top["effect"], top["at"]) == (SDOF_HIDDEN["effect"], SDOF_HIDDEN["at"])
    m, k = top["params"]["m_a_base"], top["params"]["k_a_base"]
    f0 = math.sqrt(k / m) / (2 * math.pi)
    assert row["key parameter"] == f"f0 = {f0:.4g} Hz"
    assert f0 == pytest.approx(SDOF_HIDDEN["f0_hz"], rel=0.05)


def test_the_candidates_figure_plots_the_stored_model_responses(diagnosed):
    (path,) = [p for p in diagnosed["written"]["figures"] if p.endswith("summary_candidates.svg")]
    root = svg_root(open(path, "rb").read())
    store, s = diagnosed["store"], diagnosed["diagnosis"]["suggestions"][0]
    (cand_id,) = [k for k, run in diagnosed["fits"].items() if run == diagnosed["runs"][0]]
    (base_id,) = [k for k, run in diagnosed["fits"].items() if run == "fit-001"]
    meas = stored_spectrum(store, "e1", "am")
    band = [f["band_hz"] for f in diagnosed["diagnosis"]["failures"]]
    axes = axes_groups(root)[0]
    x_map, y_map = tick_map(axes, "x"), tick_map(axes, "y")
    for gid, H in (("candidate-0", stored_fit(store, cand_id)["model"]["e1"]["am"]),
                   ("base-0", stored_fit(store, base_id)["model"]["e1"]["am"]),
                   ("measured-0", meas["H"])):
        v = svg_line(root, gid)
        f = to_data(v[:, 0], x_map)
        tol = 1e-3 * np.ptp(meas["freq"])
        sel = (meas["freq"] >= f.min() - tol) & (meas["freq"] <= f.max() + tol)
        np.testing.assert_allclose(f, meas["freq"][sel], atol=tol)     # every line, in order
        np.testing.assert_allclose(to_data(v[:, 1], y_map), np.abs(H[sel]),
                                   atol=2e-3 * np.ptp(np.abs(H[sel])))
    # the panel covers the failing band
    assert f.min() <= min(b[0] for b in band) + tol and f.max() >= max(b[1] for b in band) - tol
    assert s["effect"] in open(path, encoding="utf-8").read()

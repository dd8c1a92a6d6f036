"""The report of an impact store (`seatfit impact` then `seatfit report`): the comparison
table and the correlations parse back to the store, the force figures plot the stored
corridors and every law's curve for every participant, bytes are reproducible.

Truths come from the store read with h5py and from statistics computed here with numpy,
never from the report code. Numbers in tables have six significant digits (rtol 1e-5).
"""

import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from conftest import shipped_config, write_config
from seatfit.cli.report import report_command
from seatfit.stages.impact import run_impact
from seatfit.io.store import transaction
from seatfit.stages.report import report
from test_report_helpers import as_float, axes_groups, md_tables, svg_root, tick_map, to_data

ROOT = Path(__file__).resolve().parents[1]
RTOL = 1e-5
METRICS = ("Err_max", "Err_TTP", "Err_imp", "Err_corr", "Err_RMSE")
LAWS = ("MS", "VG", "HZ", "HC", "VO")
# 13 participants (both sexes): two figures of 12 and 1 panels
SUBSET = tuple(f"p{i:02d}" for i in (1, 3, 5, 8, 12, 17, 22, 25, 28, 31, 36, 41, 45))
SECTION = "Impact: contact laws against the measured corridors"


def impact_config(folder, subset):
    """configs/impact.yaml on some participants of the sample, storing into ``folder``."""
    path, raw = shipped_config("impact.yaml", folder)
    q = raw["estimate"]["quantities"][0]
    q["participants"] = str(ROOT / "sample_data" / "impact" / "participants.csv")
    raw["sessions"] = [s for s in raw["sessions"] if s["subject"] in subset]
    return write_config(path, raw)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    folder = tmp_path_factory.mktemp("impact-report")
    path = impact_config(folder, SUBSET)
    impact = run_impact(path, figures=folder / "figures")
    written = report(path)
    return {"path": path, "store": folder / "store.h5", "written": written, "folder": folder,
            "md": Path(written["markdown"]).read_text(encoding="utf-8"), "impact": impact}


def stored(store):
    """/impacts and /impact_fits read with h5py alone."""
    with h5py.File(store, "r") as f:
        imp = {p: {k: f[f"impacts/{p}/{k}"][()] for k in ("t_s", "mean", "lo", "hi")} for p in f["impacts"]}
        fits = {law: {p: {"t_s": f[f"impact_fits/{law}/{p}/t_s"][()], "force": f[f"impact_fits/{law}/{p}/force"][()],
                          **dict(f[f"impact_fits/{law}/{p}"].attrs)} for p in f[f"impact_fits/{law}"]}
                for law in LAWS}
        comp = {law: dict(f[f"impact_fits/comparison/{law}"].attrs) for law in LAWS}
        c = f["impact_fits/correlations"]
        corr = [(a.decode(), b.decode(), d.decode(), float(r), float(p), int(n)) for a, b, d, r, p, n in
                zip(c["law"][()], c["metric"][()], c["characteristic"][()], c["r"][()], c["p"][()], c["n"][()])]
    return imp, fits, comp, corr


def close(text, value):
    v = as_float(text)
    return math.isnan(v) if math.isnan(value) else v == pytest.approx(value, rel=RTOL, abs=1e-9)


def test_comparison_table_parses_back_to_the_store_and_to_the_participants_errors(made):
    _, fits, comp, _ = stored(made["store"])
    (table,) = [t for t in md_tables(made["md"]) if t["h2"] == SECTION and t["h3"] == "Model comparison"]
    assert table["header"] == ["law", "participants"] + [f"{m} (%)" for m in METRICS]
    assert [r[0] for r in table["rows"]] == list(LAWS)
    for row in table["rows"]:
        law = row[0]
        assert int(row[1]) == len(SUBSET)
        for cell, m in zip(row[2:], METRICS):
            mean_text, sd_text = cell.split(" ± ")
            assert close(mean_text, comp[law][f"{m}_mean"]) and close(sd_text, comp[law][f"{m}_sd"]), (law, m)
            # and the store's summary is the mean and sample SD of the participants' own errors
            values = np.array([fits[law][p][m] for p in SUBSET])
            assert close(mean_text, values.mean()) and close(sd_text, values.std(ddof=1)), (law, m)


def test_correlation_table_lists_the_ten_smallest_p_of_the_store(made):
    _, _, _, corr = stored(made["store"])
    (table,) = [t for t in md_tables(made["md"]) if t["h2"] == SECTION and t["h3"] == "Strongest correlations"]
    expected = sorted((c for c in corr if np.isfinite(c[4])), key=lambda c: (c[4], -abs(c[3])))[:10]
    assert len(table["rows"]) == 10
    for row, (law, m, ch, r, p, n) in zip(table["rows"], expected):
        assert row[:3] == [law, m, ch]
        assert close(row[3], r) and close(row[4], p) and int(row[5]) == n
    assert all(float(a[4]) <= float(b[4]) for a, b in zip(table["rows"], table["rows"][1:]))


def figure_roots(made):
    paths = sorted(p for p in made["written"]["figures"] if Path(p).name.startswith("impact_forces_"))
    return [svg_root(Path(p).read_bytes()) for p in paths]


def panel(roots, gid):
    """The (axes group) of the panel holding the SVG element of id ``gid``; exactly one."""
    svg = "{http://www.w3.org/2000/svg}"
    found = [ax for root in roots for ax in axes_groups(root) if ax.find(f".//{svg}g[@id='{gid}']") is not None]
    assert len(found) == 1, f"{gid} in {len(found)} panels"
    return found[0]


def line(ax, gid):
    from test_report_helpers import _path_vertices

    svg = "{http://www.w3.org/2000/svg}"
    return _path_vertices(ax.find(f".//{svg}g[@id='{gid}']").find(f"{svg}path").get("d"))


def band(ax, gid):
    """Vertices of a filled band: matplotlib writes the polygon in <defs>, placed by a <use>."""
    from test_report_helpers import _path_vertices

    svg, xlink = "{http://www.w3.org/2000/svg}", "{http://www.w3.org/1999/xlink}"
    group = ax.find(f".//{svg}g[@id='{gid}']")
    use = group.find(f".//{svg}use")
    (path,) = [p for p in group.iter(f"{svg}path") if "#" + p.get("id") == use.get(f"{xlink}href")]
    return _path_vertices(path.get("d")) + [float(use.get("x")), float(use.get("y"))]


def test_every_participant_is_plotted_with_its_corridor_mean_and_every_law(made):
    imp, fits, _, _ = stored(made["store"])
    roots = figure_roots(made)
    assert len(roots) == 2                      # 12 panels + 1
    for pid in SUBSET:
        ax = panel(roots, f"mean-{pid}")
        x_map, y_map = tick_map(ax, "x"), tick_map(ax, "y")
        tol = lambda v: 2e-4 * np.ptp(v) + 1e-6  # noqa: E731  SVG keeps 6 decimals of px
        v = line(ax, f"mean-{pid}")
        np.testing.assert_allclose(to_data(v[:, 0], x_map), 1e3 * imp[pid]["t_s"], atol=tol(1e3 * imp[pid]["t_s"]))
        np.testing.assert_allclose(to_data(v[:, 1], y_map), imp[pid]["mean"], atol=tol(imp[pid]["mean"]))
        for law in LAWS:
            v = line(ax, f"{law}-{pid}")
            sim = fits[law][pid]
            np.testing.assert_allclose(to_data(v[:, 0], x_map), 1e3 * sim["t_s"], atol=tol(1e3 * sim["t_s"]))
            np.testing.assert_allclose(to_data(v[:, 1], y_map), sim["force"], atol=tol(imp[pid]["mean"]))
        # the corridor band: every stored (t, lo) and (t, hi) point is a vertex of it
        v = band(ax, f"corridor-{pid}")
        vertices = np.column_stack([to_data(v[:, 0], x_map), to_data(v[:, 1], y_map)])
        t_ms = 1e3 * imp[pid]["t_s"]
        for bound in ("lo", "hi"):
            points = np.column_stack([t_ms, imp[pid][bound]])
            scale = np.array([np.ptp(t_ms), np.ptp(imp[pid]["mean"])])
            gap = np.abs((points[:, None, :] - vertices[None, :, :]) / scale).max(axis=2).min(axis=1)
            assert gap.max() < 2e-4, (pid, bound)


def test_an_impact_store_reports_without_vibration_fits_and_the_same_bytes_twice(made, tmp_path):
    written = made["written"]
    assert written["fits"] == [] and written["html"] is not None
    again = report(made["path"], out=tmp_path)
    assert Path(again["markdown"]).read_bytes() == Path(written["markdown"]).read_bytes()
    assert Path(again["html"]).read_bytes() == Path(written["html"]).read_bytes()
    for a, b in zip(sorted(again["figures"]), sorted(written["figures"])):
        assert Path(a).read_bytes() == Path(b).read_bytes()
    html = Path(written["html"]).read_text(encoding="utf-8")
    assert html.count("<figure") == len(written["figures"]) == 2
    assert len(html) < 1_000_000                  # 13 participants x 5 laws


def test_a_store_with_neither_fits_nor_impacts_is_a_one_line_error(made, tmp_path):
    from seatfit.config import load_config

    cfg = load_config(made["path"])
    empty = tmp_path / "empty.h5"
    with transaction(empty, study=cfg.study, config_text=cfg.text):
        pass
    result = CliRunner().invoke(report_command, [str(made["path"]), "--store", str(empty), "--out",
                                                 str(tmp_path / "out")])
    assert result.exit_code == 1 and result.output.startswith("error: "), result.output
    assert "has no fits" in result.output and str(empty) in result.output


def test_impact_figures_option_writes_the_reports_figures(made):
    """`seatfit impact --figures DIR` draws with the report's code: the same SVG bytes."""
    written = [Path(p) for p in made["impact"]["figures"]]
    svgs = sorted(p.name for p in written if p.suffix == ".svg")
    report_svgs = {Path(p).name: Path(p) for p in made["written"]["figures"]
                   if Path(p).name.startswith("impact_forces_")}
    assert svgs == sorted(report_svgs) == ["impact_forces_1.svg", "impact_forces_2.svg"]
    for p in written:
        if p.suffix == ".svg":
            assert p.read_bytes() == report_svgs[p.name].read_bytes()
    table = next(p for p in written if p.name == "impact_comparison.md").read_text(encoding="utf-8")
    assert all(law in table for law in LAWS)


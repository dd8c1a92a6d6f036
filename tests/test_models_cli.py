"""`seatfit models list|show`, exercised on the click group directly."""

import json

from click.testing import CliRunner

from seatfit.cli.models import models_group


def run(*args):
    return CliRunner().invoke(models_group, list(args))


def test_list_shows_catalog():
    result = run("list")
    assert result.exit_code == 0
    assert "lateral-3dof-B" in result.output and "foreaft-A" in result.output
    rows = json.loads(run("list", "--json").output)
    assert {"name": "vertical-sdof"}.items() <= rows[-1].items()


def test_show_json_modes_sorted_with_overrides():
    result = run("show", "lateral-3dof-B", "--set", "k1=12168", "--set", "m1=40.9",
                 "--set", "m2=12.0", "--set", "m3=14.6", "--set", "c1=543.9", "--set",
                 "k2=4205", "--set", "c2=61.0", "--set", "k3=156.7", "--set", "c3=76.8",
                 "--modes", "--json")
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert set(out) == {"model", "params", "modes"}
    assert out["model"] == "lateral-3dof-B" and out["params"]["k1"] == 12168
    f_hz = [m["f_hz"] for m in out["modes"]]
    assert f_hz == sorted(f_hz)
    assert [round(f, 1) for f in f_hz] == [0.3, 1.9, 3.5]      # Table 9, e3
    assert all(0 < m["damping_ratio"] < 1 for m in out["modes"])


def test_show_text_matrices_and_frf():
    result = run("show", "fa-A", "--matrices", "--freq", "0.25:10:0.125", "--uncoupled")
    assert result.exit_code == 0, result.output
    assert "K =" in result.output and "uncoupled" in result.output
    rows = [l.split() for l in result.output.splitlines() if l[:1] == " " and
            l.split()[0].replace(".", "").isdigit()]
    assert [r[0] for r in rows][:2] == ["0.25", "0.375"] and rows[-1][0] == "10"
    out = json.loads(run("show", "lat-B", "--freq", "0.25:10:0.125", "--json").output)
    assert len(out["frf"]["freq_hz"]) == 79                  # N = 79, as in the y study
    am = out["frf"]["outputs"]["apparent_mass"]
    assert am["units"] == "kg" and 85 < am["real"][0] < 87 and am["imag"][0] < 0


def test_show_errors():
    result = run("show", "lateral-3dof-B", "--set", "k1")
    assert result.exit_code == 2 and "NAME=VALUE" in result.output
    assert run("show", "lateral-3dof-B", "--freq", "1:x:2").exit_code == 2
    # an unknown parameter or model is a one-line error, exit 1: tests/bad_inputs/models/

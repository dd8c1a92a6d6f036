"""Sensitivity matrix P (7-DOF study eq. 27) and `seatfit sensitivity`.

Truths: the study's printed P(+30 %) and P(-30 %) and its Table 9; the closed-form peak
of a base-excited single-degree-of-freedom transmissibility.
"""

import json

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from seatfit.cli.sensitivity import sensitivity_command
from seatfit.errors import FitError
from seatfit.fit.optimizers.base import Evaluator
from seatfit.fit.optimizers.hybrid import sensitivity_scores
from seatfit.fit.problem import FitProblem, Measured, parameter_set
from seatfit.fit.sensitivity import (
    normalise,
    problem_sensitivity,
    rank,
    resonances,
    sensitivity_grid,
    sensitivity_matrix,
)
from seatfit.io.store import transaction, write_tree
from seatfit.models.mechanism import build
from seatfit.models.spec import spec_from_dict
from seatfit.spectral.frf import FRF

PSI = ("k21", "k22", "k31", "k32", "k51", "c21", "c22", "c31", "c32", "c51",
       "k1T", "k2T", "k3T", "k4T", "c1T", "c2T", "c3T", "c4T")
# the study's printed matrices (section 5.3), rows PSI, columns f1, f2, peak
P_PLUS = np.array([
    [0.02, 0.05, 0.00], [0.00, 0.00, 0.00], [1.00, 1.00, 0.09], [0.01, 0.01, 0.00],
    [0.41, 0.31, 0.02], [0.21, 0.05, 0.91], [0.01, 0.00, 0.00], [0.02, 0.01, 1.00],
    [0.00, 0.00, 0.03], [0.09, 0.00, 0.32], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0],
    [0.02, 0.01, 0.05], [0.05, 0.01, 0.04], [0.00, 0.00, 0.86], [0.06, 0.03, 0.01]])
P_MINUS = np.array([
    [0.05, 0.08, 0.00], [0.00, 0.00, 0.00], [1.00, 1.00, 0.05], [0.01, 0.00, 0.00],
    [0.52, 0.49, 0.01], [0.28, 0.06, 0.85], [0.02, 0.00, 0.00], [0.02, 0.01, 1.00],
    [0.00, 0.00, 0.04], [0.05, 0.00, 0.38], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0],
    [0.01, 0.01, 0.03], [0.02, 0.01, 0.02], [0.00, 0.00, 0.78], [0.08, 0.05, 0.01]])
TABLE_9 = {"f1_hz": ["k31", "k51", "c21"], "f2_hz": ["k31", "k51"],
           "peak": ["c31", "c21", "c3T", "c51"]}

SDOF = yaml.safe_load("""
name: sdof
direction: z
coordinates: [z1]
bodies: {m1: {mass: m, position: z1}}
elements: [{type: spring_damper, between: [base, m1], k: k, c: c}]
outputs: {T: {kind: transmissibility, body: m1}}
parameters:
  m: {value: 50.0, bounds: [1, 100], units: kg}
  k: {value: 5.0e4, bounds: [1, 1.0e6], units: N/m}
  c: {value: 600.0, bounds: [0, 1.0e4], units: N s/m}
""")


def test_ranking_of_the_printed_matrices_is_table_9():
    ranked = rank(normalise(P_PLUS), normalise(P_MINUS), PSI, threshold=0.2)
    assert {r: [n for n, _ in v] for r, v in ranked.items()} == TABLE_9


def test_normalise_divides_each_response_by_its_maximum():
    P = np.array([[2.0, 0.5, np.nan], [4.0, 0.25, 3.0]])
    assert np.allclose(normalise(P), [[0.5, 1.0, np.nan], [1.0, 0.5, 1.0]], equal_nan=True)


def sdof_peak(m, k, c):
    """Closed form: frequency (Hz) and height of the maximum of |T| = |(k + jwc)/(k - w^2 m + jwc)|."""
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    r = np.sqrt((np.sqrt(1 + 8 * zeta ** 2) - 1) / (4 * zeta ** 2))
    height = np.sqrt((1 + (2 * zeta * r) ** 2) / ((1 - r ** 2) ** 2 + (2 * zeta * r) ** 2))
    return r * wn / (2 * np.pi), height


def test_sdof_sensitivity_matches_closed_form():
    model = build(spec_from_dict(SDOF, where="<sdof>"))
    p = {"m": 50.0, "k": 5.0e4, "c": 600.0}
    s = sensitivity_matrix(model, p, names=["k", "c"], step=0.3,
                           freq_hz=sensitivity_grid((0.1, 15.0), 0.005))
    f0, h0 = sdof_peak(**p)
    assert s.R[0, 0] == pytest.approx(f0, rel=1e-5)
    assert np.isnan(s.R[0, 1])                      # one resonance: no f2
    assert s.R[0, 2] == pytest.approx(h0, rel=1e-6)
    for j, name in enumerate(("k", "c")):
        for sign, P in ((+1, s.P_plus), (-1, s.P_minus)):
            q = dict(p, **{name: p[name] * (1 + sign * 0.3)})
            f, h = sdof_peak(**q)
            assert P[0, j, 0] == pytest.approx(abs(f - f0) / (0.3 * f0), abs=2e-4), (name, sign)
            assert P[0, j, 2] == pytest.approx(abs(h - h0) / (0.3 * h0), abs=2e-4), (name, sign)
    # stiffness moves the frequency most, damping the peak most
    ranked = s.ranking("T", 0.2)
    assert ranked["f1_hz"][0] == ("k", 1.0) and ranked["peak"][0] == ("c", 1.0)
    assert ranked["f2_hz"] == []


def test_resonances_finds_two_peaks_of_a_sum_of_resonators():
    f = sensitivity_grid((0.1, 20.0), 0.01)
    s = 2j * np.pi * f
    H = 1.0 / (1 + s / 30 + (s / (2 * np.pi * 4)) ** 2) + 0.5 / (1 + s / 150 + (s / (2 * np.pi * 11)) ** 2)
    f1, f2, peak = resonances(f, H)
    dense = np.linspace(0.1, 20, 400001)
    sd = 2j * np.pi * dense
    a = np.abs(1.0 / (1 + sd / 30 + (sd / (2 * np.pi * 4)) ** 2) + 0.5 / (1 + sd / 150 + (sd / (2 * np.pi * 11)) ** 2))
    low, high = dense < 7, dense > 7
    assert f1 == pytest.approx(dense[low][np.argmax(a[low])], abs=2e-4)
    assert f2 == pytest.approx(dense[high][np.argmax(a[high])], abs=2e-4)
    assert peak == pytest.approx(a.max(), rel=1e-5)


def test_modes_option_uses_coupled_damped_frequencies():
    model = build("vertical-7dof")
    s = sensitivity_matrix(model, resonance="modes", outputs=["head"], names=["k31"])
    underdamped = [f for f, z in model.modes() if f > 0 and z < 1]
    assert s.R[0, :2] == pytest.approx(underdamped[:2], rel=1e-12)


def test_bad_arguments_are_errors():
    model = build("vertical-7dof")
    with pytest.raises(FitError, match="step"):
        sensitivity_matrix(model, step=1.5)
    with pytest.raises(FitError, match="unknown parameters"):
        sensitivity_matrix(model, names=["k99"])
    with pytest.raises(FitError, match="no outputs"):
        sensitivity_matrix(model, outputs=["knee"])


def _problem():
    model = build("vertical-7dof")
    f = np.arange(1, 121) * 0.125
    H = model.frf(f)
    measured = [Measured("syn", n, n, FRF(f, H[n], "1")) for n in model.output_names]
    return FitProblem(model, parameter_set(model), measured, "nie")


def test_problem_sensitivity_feeds_hom():
    problem = _problem()
    hook = problem_sensitivity(problem)
    scores = hook(problem.x0)
    assert scores.shape == (18,) and scores.max() == pytest.approx(1.0)
    assert np.all((scores >= 0) & (scores <= 1))
    problem.sensitivity = hook
    used = sensitivity_scores(Evaluator(problem, "hom", need_finite=True), problem.x0, 0.3)
    assert np.allclose(used, scores)
    # the seat stiffness under the pelvis moves the first resonance most
    assert scores[problem.names.index("k31")] == pytest.approx(1.0)


# ---- the command ---------------------------------------------------------------------
CONFIG = """
study: sens-test
output: store.h5
sessions:
  - {id: s1, magnitude: 0.5, logs: {imu: {path: missing.csv, time: time}}}
channels:
  seat: {log: imu, column: seat_z, units: g}
  head: {log: imu, column: head_z, units: g}
  thigh: {log: imu, column: thigh_z, units: g}
estimate:
  averages: 19
  band_hz: [0.125, 15.0]
  quantities:
    - {name: head, kind: transmissibility, input: seat, output: head}
    - {name: thigh, kind: transmissibility, input: seat, output: thigh}
model: {name: 7dof, fixed: {c4T: 15.0}}
fit: {targets: [head, thigh], objective: nie, optimizer: hom}
"""


@pytest.fixture
def config(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text(CONFIG)
    return path


def _store_fit(config, values):
    names = list(values)
    tree = {"_attrs": {"fit_id": "001-x", "model": "vertical-7dof"},
            "params": {"name": np.array(names), "value": [values[n] for n in names]}}
    with transaction(config.parent / "store.h5", study="sens-test", config_text=CONFIG) as f:
        write_tree(f.require_group("fits").create_group("001-x"), tree)


def test_command_defaults_json(config):
    result = CliRunner().invoke(sensitivity_command, [str(config), "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert out["source"] == "defaults" and set(out["outputs"]) == {"head", "thigh"}
    assert "c4T" not in out["parameters"] and len(out["parameters"]) == 17   # fixed in config
    model = build("vertical-7dof")
    direct = sensitivity_matrix(model, names=list(out["parameters"]), outputs=["head"])
    assert np.allclose(np.array(out["outputs"]["head"]["P_plus"], dtype=float),
                       direct.P_plus[0], equal_nan=True)


def test_command_reads_a_stored_fit(config):
    model = build("vertical-7dof")
    values = {n: float(v) for n, v in zip(model.param_names, model.defaults)}
    values.update(k31=60e3, c31=1500.0)
    _store_fit(config, values)
    result = CliRunner().invoke(sensitivity_command, [str(config), "--fit", "001-x", "--json",
                                                      "--step", "0.1"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert out["source"] == "fit 001-x" and out["step"] == 0.1
    assert out["parameters"]["k31"] == 60e3
    nominal = sensitivity_matrix(model, values, names=["k31"], outputs=["head"]).R[0]
    assert out["outputs"]["head"]["nominal"]["f1_hz"] == pytest.approx(nominal[0])
    text = CliRunner().invoke(sensitivity_command, [str(config), "--fit", "001-x"])
    assert text.exit_code == 0 and "most sensitive" in text.output and "k31" in text.output


def test_command_errors_are_one_line(config):
    _store_fit(config, {"k31": 5e4})
    result = CliRunner().invoke(sensitivity_command, [str(config), "--fit", "002-none"])
    assert result.exit_code == 1 and "has no fit '002-none'" in result.output
    result = CliRunner().invoke(sensitivity_command, [str(config), "--step", "2"])
    assert result.exit_code == 1 and result.output.startswith("error: ") and "step" in result.output

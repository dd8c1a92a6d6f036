"""configs/vertical-8dof-localised.yaml: eight quantities, their bands, the fit settings.

The study's bands (section 2.2): 0.25-15 Hz (vertical), 1.5-15 Hz (cross-axis); eq. (1)
(modphase); Complex with half/double start bounds and at most three re-centrings; hard
limits Table 2 / 8 .. x 8 around the model's Table 2 defaults.
"""

from pathlib import Path

import pytest

from seatfit.config import load_config
from seatfit.fit.problem import resolve_output
from seatfit.models.mechanism import build

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "vertical-8dof-localised.yaml"


@pytest.fixture(scope="module")
def config():
    return load_config(CONFIG)


def test_quantities_and_bands(config):
    q = {x.name: x for x in config.estimate.quantities}
    assert sorted(q) == sorted(["AMzz", "AMzx", "AMzzt", "AMzzm", "AMzzf", "AMzxt", "AMzxm", "AMzxf"])
    assert config.estimate.band_hz == (0.25, 15.0)
    for name, spec in q.items():
        assert spec.kind == "apparent_mass" and spec.input == "seat_acc"
        expected = (1.5, 15.0) if name.startswith("AMzx") else None   # None: estimate.band_hz
        assert spec.band_hz == expected, name
    assert config.estimate.segment_s == 4.0                         # 0.25 Hz resolution


def test_targets_map_to_model_outputs(config):
    model = build(config.model.name)
    assert model.name == "vertical-8dof-localised"
    for t in config.fit.targets:
        assert resolve_output(model, t.quantity, "apparent_mass", t.output) == t.quantity


def test_fit_settings(config):
    assert config.fit.objective == "modphase" and config.fit.optimizer == "multistart"
    assert config.fit.options == {} and config.fit.compare_default
    spec = build("8dof").spec
    for name, (lo, hi) in config.model.bounds.items():
        v = spec.parameters[name].value
        assert lo == pytest.approx(v / 8) and hi == pytest.approx(v * 8), name
    assert len(config.model.bounds) == 24

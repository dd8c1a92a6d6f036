"""Where an effect sits, on the fore-aft benchmark studies (seed 0) that showed it named
at the wrong place; the truth is the study's own drawn effect, which diagnose never sees:

- study 39, an attached mass at the base (f0 5.8 Hz, 1.9 kg): from its first guess
  (13.5 Hz, 0.5 kg) its fit stopped in another basin (8 Hz, 5.9 kg, ΔBIC -569) and an
  attached mass at m3 (-963), explored from many starts, was named.

A file of its own: the suite's workers take a file each.
"""

import math

import pytest

from test_diagnose_benchmark_cases import _diagnose


def test_an_attached_mass_at_the_base_is_not_named_at_a_body(tmp_path):
    study, _, out = _diagnose(39, tmp_path)
    assert (study.effect["effect"], study.effect["at"]) == ("attached_mass", "base")
    top = next(s for s in out["suggestions"] if s["significant"])
    assert (top["effect"], top["at"]) == ("attached_mass", "base")
    m, k = top["params"]["m_a_base"], top["params"]["k_a_base"]
    assert (k / m) ** 0.5 / (2 * math.pi) == pytest.approx(study.effect["f0_hz"],
                                                                     rel=0.15)

"""A resonance held in the wrong basin by the search's footing, on the lateral benchmark
study (seed 0) that showed it; the truth is the study's own drawn effect, which diagnose
never sees:

- study 55, an attached mass at m1 (2.28 kg at 14.8 Hz, damping ratio 0.24; 4.7 s
  segments, so the Hann window blurs its peak): the search found it in two sessions of
  three and shared it at 14.8 Hz; the global refit moved it to 12.6 kg at 5.3 Hz, lower
  against the baseline's blurring. Judged against its own blurring, at both fits
  (``refine.own_blur``), the 14.8 Hz fit is the lower.

A file of its own: the suite's workers take a file each.
"""

import math

import pytest

from test_diagnose_benchmark_cases import _diagnose


def test_an_attached_resonance_is_judged_at_its_own_blurring_in_both_basins(tmp_path):
    study, _, out = _diagnose(55, tmp_path, family="lateral")
    assert (study.effect["effect"], study.effect["at"]) == ("attached_mass", "m1")
    top = next(s for s in out["suggestions"] if s["significant"])
    assert (top["effect"], top["at"]) == ("attached_mass", "m1")
    m, k = top["params"]["m_a_m1"], top["params"]["k_a_m1"]
    assert math.sqrt(k / m) / (2 * math.pi) == pytest.approx(study.effect["f0_hz"], rel=0.05)
    assert m == pytest.approx(study.effect["mass_kg"], rel=0.15)

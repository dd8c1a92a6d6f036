"""Two places of one effect that only the estimator's own view of the model tells apart,
on the lateral benchmark study (seed 0) that showed it; the truth is the study's own
drawn effect, which diagnose never sees:

- study 27, an attached mass at m2 (3.16 kg at 4.45 Hz, damping ratio 0.11; 10.7 s
  segments): the search shared an attached mass at m3 at ΔBIC -149.8 and put m2 at
  -142.8, one session left in a heavily damped 1.5 Hz basin along a flat valley, so m2
  was dominated and m3 named. Refitted with the model's expected Welch estimate compared
  with the raw one at every evaluation (``diagnose.exact``), each session from every
  session's fit, m2 shares at about 2.9 kg and 4.5 Hz and leads m3 by 31.7;
- fore-aft study 27, a soft link from m2 to ground (26 N/m, 3.6 N s/m): the links at m2
  and m3 (which these data cannot tell apart) were rescored so, from -1142 on the judged
  footing to -1022 against the baseline refitted on the exact one, while an attached
  mass at m2 stood at -1057 judged and was named. A ΔBIC of one footing is never ranked
  against one of the other: the attached mass is rescored too (-969).

A file of its own: the suite's workers take a file each.
"""

import math

import pytest

from test_diagnose_benchmark_cases import _diagnose


def test_a_rival_on_the_other_footing_is_rescored_before_it_is_ranked(tmp_path):
    study, _, out = _diagnose(27, tmp_path, family="foreaft")
    assert (study.effect["effect"], study.effect["at"]) == ("link", "m2")
    significant = [s for s in out["suggestions"] if s["significant"]]
    top = significant[0]
    assert top["effect"] == "link"
    named = [top] + [s for s in significant[1:] if top["ambiguous"] and s["ambiguous"]]
    link = next(s for s in named if s["at"] == "m2")
    assert link["params"]["k_l_m2"] == pytest.approx(study.effect["k"], rel=0.15)
    # every physical rival that could rank beside the top was judged on its footing
    assert {s["footing"] for s in out["suggestions"] if s["implausible"] is None
            and s["delta_bic"] < top["delta_bic"] + 12} == {"exact"}


def test_close_rivals_are_ranked_by_the_models_own_expected_estimate(tmp_path):
    study, _, out = _diagnose(27, tmp_path, family="lateral")
    assert (study.effect["effect"], study.effect["at"]) == ("attached_mass", "m2")
    top = next(s for s in out["suggestions"] if s["significant"])
    assert (top["effect"], top["at"], top["footing"]) == ("attached_mass", "m2", "exact")
    m, k = top["params"]["m_a_m2"], top["params"]["k_a_m2"]
    assert math.sqrt(k / m) / (2 * math.pi) == pytest.approx(study.effect["f0_hz"], rel=0.05)
    assert m == pytest.approx(study.effect["mass_kg"], rel=0.15)

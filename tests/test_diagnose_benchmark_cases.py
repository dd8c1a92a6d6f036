"""Defects the randomised benchmark (benchmarks/bench_diagnose_random.py, fore-aft family,
seed 0) showed, each on the study where it showed; the truth is the study's own drawn
effect (benchmarks/diagnose_problems.py), which diagnose never sees:

- study 3, a control whose first session's default fit stopped in another basin
  (chi²/nu 109 where its siblings reach 0.94): a shared "attached mass" was named;
- study 4, a loss factor at k1 that the local search fitted at ΔBIC -78 from the
  baseline's optimum while its global fit reaches the noise floor: a mass at the base
  (ΔBIC -224, above the floor) was named;
- study 22, a 12.5 N/m link from m3 to ground that the baseline mimicked with m3 at its
  40 kg bound on a 12 N/m spring in two sessions: from the link at m2's values the link
  at m3 stayed above ΔBIC -29 and the link was named at m2;
- study 11, a softening of k3 whose kn (4.9e5 N/m²) lay above the effect's default
  range (2.7e5: "a 1 mm stretch halves the catalog stiffness"): it sat on that bound,
  implausible, and nothing was named.

Study 3 is drawn as the benchmark drew it then (``welch=False``: the model's own
responses on 8 s lines, before its estimates carried the window's blurring). Drawn
blurred, every session reaches its floor, so its defect cannot show. Diagnose takes out
of these sharp estimates a blurring they do not have (the baseline's, a few random
errors at the peaks); its checks hold through it. Study 4 is drawn blurred, as a lab's
estimate is: its baseline collapsed m3's spring (k3 on its bound; m3 0.1-0.6 kg on
8-74 N/m, truth 8.9 kg on 10 900 N/m), the loss factor's local fits from it stay at
eta = 0 (ΔBIC +20), and a heavily damped mass at the base, three parameters shared,
reached the floor and was named, until the degenerate chi-square fit was refitted over
the whole box first (``baseline.undegenerated``). Study 11 is drawn blurred: its kn
comes out 21 % high (20.5 % under the widened budget, within 15 % on the sharp draw), so
what is checked is the defect: a kn beyond the default range found, and not held at a
bound.

A file of its own: the suite's workers take a file each.
"""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from bench_diagnose_random import write_study                  # noqa: E402
from diagnose_problems import draw                             # noqa: E402
from seatfit import pipeline                                   # noqa: E402
from seatfit.effects import apply_effects                      # noqa: E402
from seatfit.models.spec import load_model                     # noqa: E402


def _diagnose(index, tmp_path, welch=True):
    study = draw(0, index, "foreaft", welch=welch)
    path = write_study(study, tmp_path)
    fits = pipeline.fit(path)
    return study, fits, pipeline.diagnose(path)


def test_a_control_with_one_session_in_another_basin_gets_no_suggestion(tmp_path):
    study, fits, out = _diagnose(3, tmp_path, welch=False)
    assert study.effect is None
    floors = [f["verdict"]["noise_floor"] for f in fits]
    assert floors.count("not reached") == 1          # the defect's condition holds
    assert not any(s["significant"] for s in out["suggestions"])
    (refit,) = out["baseline"]["refits"]
    assert refit["after"] < 0.1 * refit["before"] and "optimum" in refit["how"]


def test_a_loss_factor_that_a_degenerate_baseline_held_at_zero_is_named(tmp_path):
    study, fits, out = _diagnose(4, tmp_path)
    assert study.effect["effect"] == "hysteretic_damping" and study.effect["at"] == "k1"
    at_bound = {n for f in fits for n, e in f["params"].items() if e["at_bound"]}
    assert "k3" in at_bound                           # the defect's condition holds
    top = next(s for s in out["suggestions"] if s["significant"])
    assert (top["effect"], top["at"]) == ("hysteretic_damping", "k1")
    assert top["params"]["eta_k1"] == pytest.approx(study.effect["eta"], rel=0.15)


def test_a_link_that_a_degenerate_baseline_mimicked_is_named_at_its_own_body(tmp_path):
    study, fits, out = _diagnose(22, tmp_path)
    assert (study.effect["effect"], study.effect["at"]) == ("link", "m3")
    at_bound = {n for f in fits for n, e in f["params"].items() if e["at_bound"]}
    assert "m3" in at_bound                           # the defect's condition holds
    top = next(s for s in out["suggestions"] if s["significant"])
    assert (top["effect"], top["at"]) == ("link", "m3")
    assert top["params"]["k_l_m3"] == pytest.approx(study.effect["k"], rel=0.15)


def test_a_softening_beyond_the_default_range_is_found(tmp_path):
    study, _, out = _diagnose(11, tmp_path)
    assert study.effect["effect"] == "softening" and study.effect["at"] == "k3"
    top = out["suggestions"][0]
    assert (top["effect"], top["at"]) == ("softening", "k3") and top["significant"]
    assert top["implausible"] is None
    default_max = apply_effects(load_model("foreaft-C"), [{"effect": "softening", "at": "k3"}]
                                ).parameters["kn_k3"].bounds[1]   # the catalog's range
    assert study.effect["kn"] > default_max and top["params"]["kn_k3"] > default_max
    assert top["params"]["kn_k3"] == pytest.approx(study.effect["kn"], rel=0.25)

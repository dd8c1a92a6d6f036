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

Study 3's condition is made, not waited for: which basin a multistart ends in depends
on the last bits of the machine's arithmetic (where the benchmark found it, session 1's
default fit stopped at chi²/nu 109; on another CPU and BLAS every session reaches its
floor). Session 1's record is replaced by a fit that locked m3 to m2 (k3 held at the top
of its range, then released: the gradient stays there, m3 vanished, chi²/nu near 190),
labelled as the default strategy made it, so only the siblings' optima can mend it.
Study 4 is drawn blurred, as a lab's estimate is: its baseline collapsed m3's spring
(k3 on its bound; m3 0.1-0.6 kg on 8-74 N/m, truth 8.9 kg on 10 900 N/m), the loss
factor's local fits from it stay at eta = 0 (ΔBIC +20), and a heavily damped mass at
the base, three parameters shared, reached the floor and was named, until the
degenerate chi-square fit was refitted over the whole box first
(``baseline.undegenerated``). Study 11 is drawn blurred: its kn
comes out 21 % high (20.5 % under the widened budget, within 15 % on the sharp draw), so
what is checked is the defect: a kn beyond the default range found, and not held at a
bound.

A file of its own: the suite's workers take a file each.
"""

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from bench_diagnose_random import write_study                  # noqa: E402
from diagnose_problems import draw                             # noqa: E402
from seatfit import pipeline                                   # noqa: E402
from seatfit.effects import apply_effects                      # noqa: E402
from seatfit.config import load_config                         # noqa: E402
from seatfit.diagnose.shared import fixed_cfg                  # noqa: E402
from seatfit.fit.plan import plan                              # noqa: E402
from seatfit.fit.runner import run_fit                         # noqa: E402
from seatfit.models.mechanism import build                     # noqa: E402
from seatfit.models.spec import load_model                     # noqa: E402
from seatfit.stages.fit import run_fits, write_run             # noqa: E402
from seatfit.stages.records import read_spectra                # noqa: E402


def _diagnose(index, tmp_path, family="foreaft"):
    study = draw(0, index, family)
    path = write_study(study, tmp_path)
    fits = pipeline.fit(path)
    return study, fits, pipeline.diagnose(path)


def _locked(cfg, run, unit: str, spring: str):
    """``unit``'s fit of ``run`` with ``spring`` held at the top of its range, then
    released (a gradient from there), as the record of the run's own optimizer."""
    spectra = read_spectra(cfg.output)
    model = build(load_model(cfg.model.name))
    problem = dict(plan(cfg, spectra, model, per="session"))[unit]
    top = float(problem.upper[problem.names.index(spring)])
    held = dict(plan(fixed_cfg(cfg, {spring: top}), spectra, model, per="session"))[unit]
    rng = np.random.default_rng(0)
    start = run_fit(held, optimizer="gradient", options={}, seed=0, rng=rng, unit=unit)
    x = np.array([start.params[n].value for n in problem.names])
    fit = run_fit(problem, optimizer="gradient", options={"x_start": x}, seed=0, rng=rng,
                  unit=unit)
    made = next(r for r in run.results if r.unit == unit)
    return replace(fit, optimizer=made.optimizer, options=made.options)


def test_a_control_with_one_session_in_another_basin_gets_no_suggestion(tmp_path):
    study = draw(0, 3, "foreaft")
    assert study.effect is None
    path = write_study(study, tmp_path)
    cfg = load_config(path)
    run = run_fits(path)
    stuck = _locked(cfg, run, "e1", "k3")
    run.outcomes = [stuck if r.unit == "e1" else r for r in run.outcomes]
    write_run(run)
    ratios = {r.unit: r.verdict.chi2_ratio for r in run.results}
    # the defect's condition: one session tens of times its siblings' chi²/nu
    assert ratios["e1"] > 30 * max(ratios["e2"], ratios["e3"])
    assert stuck.verdict.noise_floor == "not reached"
    out = pipeline.diagnose(path)
    assert not any(s["significant"] for s in out["suggestions"])
    (refit,) = out["baseline"]["refits"]
    assert refit["unit"] == "e1" and "optimum" in refit["how"]
    assert refit["after"] < 0.1 * refit["before"]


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

"""A fixed-size subset of the randomised recovery benchmark (benchmarks/bench_recovery.py).

Problem 0 of seed 0 of each lateral and fore-aft model and of vertical-7dof, drawn by
benchmarks/recovery_problems.py (a truth log-uniform in the inner half of the catalog
bounds, a band 0.25 Hz to 10-30 Hz, 0.5-2 % noise; the fit starts from the catalog
start): the default fit's objective is at most 1.02 x the objective at the truth. The
seed and the index were fixed before the first run; the benchmark runs 100 problems a
model (30 for vertical-7dof)."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from recovery_problems import draw, truth_range              # noqa: E402
from seatfit.fit import optimizers                            # noqa: E402
from seatfit.fit.problem import parameter_set                 # noqa: E402
from seatfit.models.mechanism import build                    # noqa: E402

MODELS = ("lateral-3dof-A", "lateral-3dof-B", "lateral-3dof-C", "lateral-3dof-D",
          "foreaft-A", "foreaft-B", "foreaft-C", "vertical-7dof")


@pytest.mark.parametrize("model", MODELS)
def test_the_default_fit_recovers_a_random_truth(model):
    rp = draw(model, 0, 0)
    x = optimizers.minimize("multistart", rp.problem, rp.rng()).x
    assert rp.problem.objective(x[None, :])[0] <= 1.02 * rp.f_truth


def test_truths_lie_in_the_inner_half_of_the_bounds():
    """[0, 100] kg -> 100 x 10^-1.5 .. 100 x 10^-0.5 kg; [2e4, 2e5] N/m -> its inner half
    in log coordinates, 2e4 x 10^0.25 .. 2e4 x 10^0.75; and every drawn truth inside."""
    lo, hi, log = truth_range(np.array([0.0, 2e4]), np.array([100.0, 2e5]))
    np.testing.assert_allclose(lo, [100 * 10 ** -1.5, 2e4 * 10 ** 0.25])
    np.testing.assert_allclose(hi, [100 * 10 ** -0.5, 2e4 * 10 ** 0.75])
    assert log.all()
    params = parameter_set(build("lateral-3dof-B"))
    lo, hi, _ = truth_range(params.lower, params.upper)
    truths = np.array([draw("lateral-3dof-B", 0, i).truth for i in range(5)])
    assert np.all((truths >= lo) & (truths <= hi))

"""The fast paths of issue 7's speed work against their reference paths.

* FitProblem: one model evaluation on the union of the targets' grids against one per
  grid (``union_grids=False``), on the eight-quantity vertical-8dof-localised problem.
* Box's Complex method: several trial points per call against one at a time (the same
  vertices, so the same result).
* DiscreteLTI: a response to a subset of the inputs against the full input matrix with
  zero rows, on the modal and the Schur paths.
* Anderson mixing of the relaxation: its ring-buffered step against the textbook formula
  from the whole history (Walker & Ni 2011, type II), and the relaxation at its default
  tolerance against the same fixed point taken to 1e-13.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from seatfit.fit.optimizers import complex_box
from seatfit.fit.problem import FitProblem, Measured, parameter_set
from seatfit.models.mechanism import build
from seatfit.simulate.response import _Anderson
from seatfit.simulate.state_space import DiscreteLTI
from seatfit.spectral.frf import FRF

from test_8dof_recovery import F_CROSS, F_VERTICAL, TABLE2, TRUTH


@pytest.fixture(scope="module")
def eight_quantities():
    """The 8-DOF problem with all 24 parameters free, both ways of evaluating it."""
    model = build("vertical-8dof-localised")
    measured = []
    for o in model.output_names:
        f = F_VERTICAL if o.startswith("AMzz") else F_CROSS
        measured.append(Measured("synthetic", o, o,
                                 FRF(f, model.frf(f, TRUTH, outputs=[o])[o], "kg")))
    ps = parameter_set(model, bounds={n: (v / 8, v * 8) for n, v in TABLE2.items()})
    union = FitProblem(model, ps, measured, "modphase")
    per_grid = FitProblem(model, ps, measured, "modphase", union_grids=False)
    return union, per_grid


def test_union_grid_is_one_evaluation(eight_quantities):
    union, per_grid = eight_quantities
    assert len(union._groups) == 1 and len(per_grid._groups) == 2
    freq, members = union._groups[0]
    assert np.array_equal(freq, F_VERTICAL)          # the cross-axis grid lies inside it


def test_union_grid_objective_equals_per_grid(eight_quantities):
    union, per_grid = eight_quantities
    rng = np.random.default_rng(3)
    X = union.x0 * rng.uniform(0.5, 2.0, (12, union.x0.size))
    for a, b in zip(union.responses(X), per_grid.responses(X)):
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=0)
    np.testing.assert_allclose(union.objective(X), per_grid.objective(X), rtol=1e-12, atol=0)
    np.testing.assert_allclose(union.residuals(X), per_grid.residuals(X), rtol=1e-12,
                               atol=1e-12 * np.abs(per_grid.residuals(X)).max())
    one = union.x0[None, :]
    np.testing.assert_allclose(union.objective(one), per_grid.objective(one), rtol=1e-12)


def test_complex_trials_per_call_keeps_the_path(eight_quantities):
    union, _ = eight_quantities
    runs = {k: complex_box.minimize(union, np.random.default_rng(1), maxiter=60,
                                    max_recentre=0, trials_per_call=k) for k in (1, 2, 4)}
    for k in (2, 4):
        np.testing.assert_allclose(runs[k].x, runs[1].x, rtol=1e-12)
        np.testing.assert_allclose(runs[k].trace, runs[1].trace, rtol=1e-12)
        assert runs[k].nit == runs[1].nit


def _random_lti(seed, n=6, m=5):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n))
    a -= (np.max(np.linalg.eigvals(a).real) + 1.0) * np.eye(n)       # stable
    return a, rng.standard_normal((n, m)), rng.standard_normal((m, 300)), rng


@pytest.mark.parametrize("modal", [True, False])
def test_response_to_some_inputs_equals_zero_rows(modal):
    a, b, w, rng = _random_lti(5)
    lti = DiscreteLTI(a, b, 0.01)
    if not modal:
        lti.modal = False
        lti.t, lti.q = scipy.linalg.schur(lti.phi.astype(complex), output="complex")
    readout = rng.standard_normal((3, a.shape[0]))
    x0 = rng.standard_normal(a.shape[0])
    for inputs in (slice(2, None), np.array([0, 3])):
        full = np.zeros_like(w)
        full[inputs] = w[inputs]
        ref = lti.simulate(full, x0=x0, readout=readout)
        got = lti.simulate(w[inputs], x0=x0, readout=readout, inputs=inputs)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_anderson_step_is_the_textbook_formula():
    """x_{k+1} = x_k + f_k - (dX + dF) gamma, gamma = argmin |f_k - dF gamma|."""
    rng = np.random.default_rng(7)
    size, depth = 40, 3
    a = rng.standard_normal((size, size))
    a *= 0.6 / np.max(np.abs(np.linalg.eigvals(a)))        # a contraction
    c = rng.standard_normal(size)

    def residual(x):                          # a linear fixed point x = a x + c
        return a @ x + c - x
    mixing = _Anderson(size, depth)
    xs, fs = [], []
    x = np.zeros(size)
    for _ in range(30):
        f = residual(x)
        xs.append(x)
        fs.append(f)
        new = mixing.step(x, f)
        hist = slice(max(0, len(xs) - 1 - depth), len(xs))
        dx = np.diff(np.array(xs[hist]), axis=0).T
        dfm = np.diff(np.array(fs[hist]), axis=0).T
        expected = x + f
        if dfm.size:
            gamma = np.linalg.lstsq(dfm, f, rcond=None)[0]
            expected = expected - (dx + dfm) @ gamma
        np.testing.assert_allclose(new, expected, rtol=1e-9, atol=1e-9)
        x = new
    assert np.max(np.abs(residual(x))) < 1e-6        # and it converges


def test_relaxation_stops_within_its_tolerance_of_the_fixed_point():
    """The collocation solution does not depend on the start or the mixing: the default
    tol (1e-8 of the stretches) lands within a few tol of a run taken to 1e-13."""
    from seatfit.simulate import random_excitation, simulate
    motion = random_excitation(20.0, 100.0, 0.5, np.random.default_rng(11), (0.25, 30.0))
    model = "vertical-8dof-localised-nl"
    loose = simulate(model, motion, outputs=["AMzz"])
    tight = simulate(model, motion, outputs=["AMzz"], tol=1e-13)
    assert tight.iterations > loose.iterations
    for key, d in tight.stretch.items():
        assert np.max(np.abs(loose.stretch[key] - d)) < 1e-7 * np.max(np.abs(d)), key
    am = tight.outputs["AMzz"]
    assert np.max(np.abs(loose.outputs["AMzz"] - am)) < 1e-7 * np.max(np.abs(am))

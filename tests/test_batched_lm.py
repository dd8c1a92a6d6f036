"""Levenberg–Marquardt over many starts at once, against scipy on problems with known
minima."""

import numpy as np
from scipy import optimize

from seatfit.fit.optimizers import batched_lm


def rosenbrock_box(U, starts=None):
    """Rosenbrock's residuals (10 (y - x^2), 1 - x) on x, y = 4 u - 2: minimum at u = 0.75."""
    x, y = 4 * U[:, 0] - 2, 4 * U[:, 1] - 2
    return np.column_stack([10 * (y - x ** 2), 1 - x])


def solve(residuals, U0, **kw):
    opts = dict(max_iter=200, ftol=1e-14, xtol=1e-14, gtol=1e-14, h=1e-8)
    return batched_lm.solve(residuals, np.asarray(U0, float), **{**opts, **kw})


def test_every_start_reaches_rosenbrocks_minimum_with_two_calls_per_iteration():
    calls = []

    def counted(U, starts):
        calls.append(len(U))
        return rosenbrock_box(U)

    U0 = np.random.default_rng(0).uniform(size=(16, 2))
    st = solve(counted, U0)
    np.testing.assert_allclose(st.u, 0.75, atol=1e-6)
    assert set(st.message) <= set(batched_lm.CONVERGED)
    # per iteration: the trial points, then the neighbours of the accepted ones
    assert st.nit.max() + 2 <= len(calls) <= 2 * st.nit.max() + 2
    assert calls[:2] == [16, 16 * 2] and max(calls) == 16 * 2


def test_a_bound_holds_as_scipys_bounded_linear_least_squares_does():
    """min |A u - b|^2 over the unit box, the unconstrained minimum outside it: the same
    point as scipy.optimize.lsq_linear."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(12, 4))
    b = A @ np.array([1.6, 0.3, -0.4, 0.5]) + 0.01 * rng.normal(size=12)
    ref = optimize.lsq_linear(A, b, bounds=(0, 1), tol=1e-14).x
    st = solve(lambda U, s: U @ A.T - b, rng.uniform(size=(5, 4)))
    np.testing.assert_allclose(st.u, np.tile(ref, (5, 1)), atol=1e-7)


def test_a_start_the_model_cannot_evaluate_fails_alone_and_the_screen_stops_starts():
    def partly(U, starts):
        R = rosenbrock_box(U)
        R[starts == 0] = np.nan                  # start 0 cannot be evaluated anywhere
        return R

    st = solve(partly, [[0.1, 0.1], [0.2, 0.9], [0.9, 0.2]],
               screen=lambda s: {2: "stopped by the screen"} if s.nit[2] >= 3 else {})
    assert list(st.message[:1]) == ["failed"] and st.message[2] == "stopped by the screen"
    assert st.nit[2] == 3 and np.all(np.isinf(st.ssr[:1]))
    np.testing.assert_allclose(st.u[1], 0.75, atol=1e-6)


def test_the_budget_ends_a_start():
    st = solve(rosenbrock_box, [[0.1, 0.9]], max_iter=3)
    assert st.message[0] == "budget" and st.nit[0] == 3

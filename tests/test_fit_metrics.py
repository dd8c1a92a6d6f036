"""Goodness-of-fit measures against hand computations; parameter statistics against scipy."""

import numpy as np
import pytest
from scipy import stats

from seatfit.fit import metrics
from seatfit.fit.optimizers.base import fd_jacobian

MEAS = np.array([1.0, 2.0, 3.0, 4.0])
SIM = np.array([1.5, 2.0, 2.0, 4.0])
# differences -0.5, 0, 1, 0: sum of squares 1.25


def test_epsilon_hand_value():
    # 1 - sqrt(1.25 / (4 - 2)) / (10 / 4)
    assert metrics.epsilon(MEAS, SIM) == pytest.approx(1 - np.sqrt(0.625) / 2.5, rel=1e-15)
    assert metrics.epsilon(MEAS, SIM) == pytest.approx(0.683772233983162, rel=1e-12)
    assert metrics.epsilon(MEAS, MEAS) == 1.0


def test_qe_and_eps_a_hand_values():
    assert metrics.qe(MEAS, SIM) == pytest.approx(0.3125, rel=1e-15)
    assert metrics.eps_a(MEAS, SIM) == pytest.approx(0.5590169943749475, rel=1e-14)


def test_re_avg_divides_by_the_simulated_value():
    # |1 - 1.5| / 1.5 = 1/3, 0, |3 - 2| / 2 = 1/2, 0 -> mean 5/24 -> 20.833 %
    assert metrics.re_avg(MEAS, SIM) == pytest.approx(100 * 5 / 24, rel=1e-14)


def test_complex_versus_modulus_measures():
    meas = np.array([1j, 2.0, 3.0])
    sim = np.array([1.0, 2.0 + 1j, 3.0])
    # complex distances squared: 2, 1, 0
    assert metrics.qe(meas, sim) == pytest.approx(1.0)
    # moduli: 1 vs 1, 2 vs sqrt(5), 3 vs 3
    assert metrics.qe(meas, sim, modulus=True) == pytest.approx((np.sqrt(5) - 2) ** 2 / 3)
    # relative to the simulated value: sqrt(2)/1, 1/sqrt(5), 0
    assert metrics.re_avg(meas, sim) == pytest.approx(100 * (np.sqrt(2) + 1 / np.sqrt(5)) / 3)
    assert metrics.re_avg(meas, sim, modulus=True) == pytest.approx(100 * ((np.sqrt(5) - 2) / np.sqrt(5)) / 3)
    # epsilon, complex: 1 - sqrt(3 / 1) / (6 / 3)
    assert metrics.epsilon(meas, sim, modulus=False) == pytest.approx(1 - np.sqrt(3) / 2)


def test_goodness_of_fit_bundle_uses_the_objective_for_fval_and_modulus():
    f = np.array([1.0, 2.0, 3.0, 4.0])
    g = metrics.goodness_of_fit(MEAS, SIM, f, "qe_modulus")
    assert g == pytest.approx({
        "epsilon": 1 - np.sqrt(0.625) / 2.5, "QE": 0.3125, "eps_a": np.sqrt(0.3125),
        "RE_avg": 100 * 5 / 24, "FVAL": 0.3125,
    })
    phase_only = MEAS * np.exp(1j * np.array([0.1, 0.2, 0.3, 0.4]))
    assert metrics.goodness_of_fit(MEAS, phase_only, f, "qe_modulus")["QE"] == pytest.approx(0, abs=1e-28)
    assert metrics.goodness_of_fit(MEAS, phase_only, f, "qe_complex")["QE"] > 0.01


def test_parameter_stats_match_scipy_linregress():
    rng = np.random.default_rng(11)
    t = np.linspace(0, 10, 25)
    y = 2.0 + 0.7 * t + rng.normal(scale=0.3, size=t.size)
    lr = stats.linregress(t, y)
    a, b = lr.intercept, lr.slope

    def res(X):
        X = np.atleast_2d(X)
        return X[:, :1] + X[:, 1:2] * t[None, :] - y[None, :]

    r0, J = fd_jacobian(res, np.array([a, b]), rel_step=1e-6)
    np.testing.assert_allclose(J, np.column_stack([np.ones_like(t), t]), rtol=1e-6)
    st = metrics.parameter_stats(J, r0)
    np.testing.assert_allclose(st.stderr, [lr.intercept_stderr, lr.stderr], rtol=1e-6)
    np.testing.assert_allclose(st.corr[0, 1], -np.mean(t) / np.sqrt(np.mean(t**2)), rtol=1e-6)
    assert st.dof == 23 and st.rank == 2


def test_parameter_stats_flag_unidentifiable_parameters():
    J = np.column_stack([np.ones(5), np.ones(5), np.arange(5.0)])  # p0 and p1 enter only as p0 + p1
    st = metrics.parameter_stats(J, np.array([0.1, -0.1, 0.2, 0.0, -0.2]))
    assert st.rank == 2
    assert np.isnan(st.stderr[0]) and np.isnan(st.stderr[1]) and np.isfinite(st.stderr[2])


def test_at_bound_and_at_initial_flags():
    lo, hi = np.zeros(4), np.array([1.0, 1.0, 1.0, 1000.0])
    x = np.array([0.0005, 0.5, 0.9995, 2.0])
    np.testing.assert_array_equal(metrics.at_bound(x, lo, hi), [True, False, True, False])
    np.testing.assert_array_equal(metrics.at_bound(np.array([0.5]), [0.0], [np.inf]), [False])
    # a positive range over decades is measured in log x: 900 in [3.9, 1.1e6] is free
    # (0.1 % of the linear range is 1100), 3.905 is at the bound, as is 1.1e6 - 1
    wide = (np.full(3, 3.9), np.full(3, 1.1e6))
    np.testing.assert_array_equal(metrics.at_bound(np.array([900.0, 3.905, 1.1e6 - 1]), *wide),
                                  [False, True, True])
    # on a narrow positive range the two measures agree (to within 5 % of the tolerance)
    narrow = np.array([10.0005, 10.002, 10.5, 10.9995, 10.998])
    np.testing.assert_array_equal(metrics.at_bound(narrow, np.full(5, 10.0), np.full(5, 11.0)),
                                  [True, False, False, True, False])
    np.testing.assert_array_equal(metrics.at_initial(x, [0.0005, 0.4, 0.9, 2.0], lo, hi), [True, False, False, True])


def test_parameter_table_from_a_problem_matches_linregress():
    from seatfit.fit.optimizers import ArrayProblem

    rng = np.random.default_rng(5)
    t = np.linspace(0, 5, 30)
    y = 1.0 - 2.0 * t + rng.normal(scale=0.1, size=t.size)
    lr = stats.linregress(t, y)

    def res(X):
        X = np.atleast_2d(X)
        return X[:, :1] + X[:, 1:2] * t[None, :] - y[None, :]

    pb = ArrayProblem(("a", "b"), [-10, -3.0], [10, 0], [0.0, -1.0], lambda X: np.sum(res(X) ** 2, axis=1), res)
    tab = metrics.parameter_table(pb, np.array([lr.intercept, lr.slope]))
    np.testing.assert_allclose(tab["stderr"], [lr.intercept_stderr, lr.stderr], rtol=1e-5)
    np.testing.assert_array_equal(tab["at_bound"], [False, False])
    tab = metrics.parameter_table(pb, np.array([lr.intercept, -2.999]))
    np.testing.assert_array_equal(tab["at_bound"], [False, True])
    np.testing.assert_array_equal(metrics.parameter_table(pb, np.array([0.0, -1.5]))["at_initial"], [True, False])

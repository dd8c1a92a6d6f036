"""Optimisers on problems with known minima, multimodal FRF fits and bad settings.

Test problems (truths independent of the code under test):
- Rosenbrock, minimum 0 at (1, 1);
- a sphere, minimum at its centre;
- an apparent mass of a mass on a spring-damper seen through a channel delay tau
  (the ``delay`` effect): complex QE is multimodal in tau, so a gradient method from
  a far start stops in a local minimum (the 7-DOF study's case for GA and HOM);
- a base-excited 2-DOF chain, transmissibility of both masses (nie over two targets),
  for Complex's bound re-centring.
"""

import numpy as np
import pytest

from seatfit.errors import FitError
from seatfit.fit import objectives as ob
from seatfit.fit import optimizers
from seatfit.fit.optimizers import ArrayProblem

SMALL_GA = dict(pop_size=40, elites=4, generations=40)
SMALL_HOM = dict(pop_size=40, elites=4, generations=40, mga_generations=15)


# -- problems -------------------------------------------------------------------------
def rosenbrock(with_residuals=True, x0=(-1.2, 1.0)):
    def res(X):
        X = np.atleast_2d(X)
        return np.column_stack([10 * (X[:, 1] - X[:, 0] ** 2), 1 - X[:, 0]])

    return ArrayProblem(("a", "b"), [-2, -2], [2, 2], x0, lambda X: np.sum(res(X) ** 2, axis=1),
                        res if with_residuals else None)


def sphere(centre=(0.3, -0.2, 0.1), x0=(0.9, 0.9, 0.9)):
    c = np.asarray(centre)
    return ArrayProblem(("a", "b", "c"), [-1] * 3, [1] * 3, x0, lambda X: np.sum((np.atleast_2d(X) - c) ** 2, axis=1))


def am_delay(P, freq, m=50.0):
    P = np.atleast_2d(P)
    k, c, tau = P[:, 0:1], P[:, 1:2], P[:, 2:3]
    w = 2 * np.pi * freq[None, :]
    return m * (k + 1j * w * c) / (k - w**2 * m + 1j * w * c) * np.exp(-1j * w * tau)


DELAY_TRUTH = np.array([4e4, 800.0, 0.03])
DELAY_FAR = [1.5e5, 3000.0, 0.4]


def delay_problem(x0=DELAY_FAR):
    freq = np.arange(0.25, 10.0001, 0.125)  # the y study's band and step
    meas = am_delay(DELAY_TRUTH, freq)[0]
    return ArrayProblem(
        ("k", "c", "tau"), [5e3, 50, 0.0], [2e5, 5000, 0.5], x0,
        lambda X: ob.evaluate("qe_complex", meas, am_delay(X, freq), freq),
        lambda X: ob.residuals("qe_complex", meas, am_delay(X, freq), freq),
    )


M1, M2 = 30.0, 10.0
CHAIN_TRUTH = np.array([6.0e4, 800.0, 1.2e4, 60.0])


def chain_frf(P, freq):
    """Base-excited chain base-k1,c1-M1-k2,c2-M2; transmissibilities X1/Yb, X2/Yb (closed form)."""
    P = np.atleast_2d(P)
    k1, c1, k2, c2 = (P[:, i : i + 1] for i in range(4))
    w = 2 * np.pi * freq[None, :]
    a11 = k1 + k2 - w**2 * M1 + 1j * w * (c1 + c2)
    a12 = -(k2 + 1j * w * c2)
    a22 = k2 - w**2 * M2 + 1j * w * c2
    b1 = k1 + 1j * w * c1
    det = a11 * a22 - a12**2
    return a22 * b1 / det, -a12 * b1 / det


def chain_problem(x0, lower=(1e2, 1.0, 1e2, 1.0), upper=(1e7, 1e5, 1e7, 1e5)):
    freq = np.linspace(0.5, 15, 59)
    t1, t2 = chain_frf(CHAIN_TRUTH, freq)
    targets = [ob.Target(t1[0], freq), ob.Target(t2[0], freq)]

    def f(X):
        return ob.total("nie", targets, list(chain_frf(X, freq)))

    def r(X):
        return ob.total_residuals("nie", targets, list(chain_frf(X, freq)))

    return ArrayProblem(("k1", "c1", "k2", "c2"), lower, upper, x0, f, r)


def run(name, problem, seed=1, **opts):
    return optimizers.minimize(name, problem, np.random.default_rng(seed), **opts)


# -- registry and contract ------------------------------------------------------------
def test_registry_names_and_study_defaults():
    assert optimizers.names() == ("multistart", "nelder-mead", "gradient", "ga", "hom", "complex")
    ga = optimizers.options("ga")
    assert (ga["pop_size"].default, ga["elites"].default, ga["crossover_prob"].default,
            ga["generations"].default) == (180, 18, 0.85, 100)
    assert optimizers.options("complex")["alpha"].default == 1.3
    assert optimizers.options("complex")["max_recentre"].default == 3


@pytest.mark.parametrize("name, opts", [
    ("nelder-mead", {}), ("gradient", {}), ("gradient", {"method": "lbfgsb"}),
    ("ga", SMALL_GA), ("hom", SMALL_HOM), ("complex", {}), ("multistart", {}),
])
def test_result_contract_on_the_delay_problem(name, opts):
    pb = delay_problem(x0=[6e4, 1000.0, 0.05])
    res = run(name, pb, **opts)
    assert np.all(res.x >= pb.lower) and np.all(res.x <= pb.upper)
    assert res.fun == pytest.approx(float(pb.objective(res.x[None])[0]), rel=1e-9, abs=1e-12)
    assert res.fun <= float(pb.objective(pb.x0[None])[0]) or name in ("ga",)  # never worse than the start
    assert res.nfev > 0 and len(res.trace) >= 2
    assert res.trace[-1] == pytest.approx(res.fun, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("name, opts", [
    ("ga", SMALL_GA), ("hom", SMALL_HOM), ("complex", {}), ("nelder-mead", {}), ("gradient", {}),
    ("multistart", {}),
])
def test_same_seed_same_bits(name, opts):
    a = run(name, delay_problem(), seed=42, **opts)
    b = run(name, delay_problem(), seed=42, **opts)
    assert a.x.tobytes() == b.x.tobytes()
    assert np.array(a.trace).tobytes() == np.array(b.trace).tobytes()
    assert a.nfev == b.nfev


@pytest.mark.parametrize("name, opts", [("ga", SMALL_GA), ("complex", {})])
def test_the_seed_is_used(name, opts):
    assert run(name, delay_problem(), seed=1, **opts).x.tobytes() != run(name, delay_problem(), seed=2, **opts).x.tobytes()


# -- known minima ---------------------------------------------------------------------
def test_gradient_least_squares_finds_rosenbrock_minimum():
    res = run("gradient", rosenbrock())
    assert res.extra["method"].startswith("least_squares")
    np.testing.assert_allclose(res.x, [1, 1], atol=1e-8)


def test_gradient_with_the_lsmr_trust_region_solver_finds_the_same_minima():
    """tr_solver=lsmr (a sparse Jacobian, no SVD) reaches the minima the exact solver
    does: Rosenbrock's (1, 1), and the delay problem's truth from a far start."""
    res = run("gradient", rosenbrock(), tr_solver="lsmr")
    np.testing.assert_allclose(res.x, [1, 1], atol=1e-6)
    res = run("gradient", delay_problem(x0=[5e4, 1000.0, 0.02]), tr_solver="lsmr")
    np.testing.assert_allclose(res.x, DELAY_TRUTH, rtol=1e-6)


def test_gradient_lbfgsb_without_residuals_finds_rosenbrock_minimum():
    res = run("gradient", rosenbrock(with_residuals=False), maxiter=500, max_nfev=5000)
    assert res.extra["method"] == "L-BFGS-B"
    np.testing.assert_allclose(res.x, [1, 1], atol=1e-4)


def test_nelder_mead_finds_rosenbrock_minimum():
    res = run("nelder-mead", rosenbrock(with_residuals=False), maxiter=2000, maxfev=4000)
    np.testing.assert_allclose(res.x, [1, 1], atol=1e-4)


def test_bounded_minimum_ends_on_the_bound():
    pb = ArrayProblem(("a",), [0.0], [2.0], [0.5], lambda X: (np.atleast_2d(X)[:, 0] - 3.0) ** 2,
                      lambda X: np.atleast_2d(X) - 3.0)
    for name in ("gradient", "nelder-mead"):
        assert run(name, pb).x[0] == pytest.approx(2.0, abs=1e-6)


def test_ga_and_complex_find_the_sphere_centre():
    np.testing.assert_allclose(run("ga", sphere(), pop_size=60, elites=6, generations=80).x, [0.3, -0.2, 0.1], atol=0.02)
    np.testing.assert_allclose(run("complex", sphere(), bounds="problem").x, [0.3, -0.2, 0.1], atol=1e-5)


def test_ga_evaluates_a_generation_in_one_call():
    calls = []
    base = delay_problem()

    def f(X):
        calls.append(X.shape[0])
        return base.objective(X)

    pb = ArrayProblem(base.names, base.lower, base.upper, base.x0, f)
    res = run("ga", pb, pop_size=30, elites=3, generations=12, stall_generations=50)
    assert len(calls) == 1 + res.nit == 13
    assert calls == [30] + [27] * 12
    assert res.nfev == sum(calls)


def test_ga_trace_never_rises():
    tr = run("ga", delay_problem(), **SMALL_GA).trace
    assert all(b <= a for a, b in zip(tr, tr[1:]))


# -- the 7-DOF study's claim ------------------------------------------------------------
def test_ga_and_hom_beat_gradient_from_a_far_start_and_hom_is_at_least_as_good_as_ga():
    pb = delay_problem(DELAY_FAR)
    f_start = float(pb.objective(pb.x0[None])[0])
    grad = run("gradient", pb)
    ga = run("ga", pb, seed=3, **SMALL_GA)
    hom = run("hom", pb, seed=3, **SMALL_HOM)
    # the gradient method improves on the start but stops in a local minimum (wrong delay)
    assert grad.fun < f_start and grad.fun > 1000.0
    assert abs(grad.x[2] - DELAY_TRUTH[2]) > 0.1
    assert ga.fun < grad.fun / 100
    assert hom.fun <= ga.fun
    # HOM's gradient stage from the GA's best reaches the true parameters
    np.testing.assert_allclose(hom.x, DELAY_TRUTH, rtol=1e-6)
    assert [s["stage"] for s in hom.extra["stages"]][:3] == ["ga", "gradient", "mga1"]


def _weak_b(X):
    """The objective barely depends on b."""
    X = np.atleast_2d(X)
    return (X[:, 0] - 0.3) ** 2 + 1e-3 * (X[:, 1] - 0.6) ** 2 + 1.0


HOM_TINY = dict(pop_size=20, elites=2, generations=5, mga_generations=10, max_rounds=3, gradient_maxiter=1,
                improve_rtol=0.0)


def test_hom_narrows_the_bounds_of_insensitive_parameters():
    pb = ArrayProblem(("a", "b"), [0, 0], [1, 1], [0.5, 0.5], _weak_b)
    res = run("hom", pb, **HOM_TINY)
    rounds = res.extra["rounds"]
    assert len(rounds) >= 2 and rounds[0]["improved"]
    s = rounds[0]["sensitivity"]
    # eq. (27) on the objective, by hand at the round's best point x:
    x = np.array(res.extra["rounds"][0]["best"])
    f0 = _weak_b(x)[0]
    hand = [max(abs(_weak_b(np.clip(x * (1 + d * 0.3 * np.eye(2)[j]), 0, 1))[0] - f0) for d in (1, -1)) / (0.3 * f0)
            for j in range(2)]
    np.testing.assert_allclose(s, np.array(hand) / max(hand), rtol=1e-9)
    assert s[0] == 1.0 and s[1] < 0.01
    width = np.subtract(rounds[1]["upper"], rounds[1]["lower"])
    np.testing.assert_allclose(width, [1.0, 0.5 + 0.5 * s[1]], rtol=1e-12)
    assert res.fun == min(r["fun"] for r in rounds)


def test_hom_uses_the_problem_sensitivity_when_given():
    seen = []

    def sens(x):
        seen.append(x.copy())
        return np.array([0.0, 2.0])  # says the opposite of the objective: a insensitive

    pb = ArrayProblem(("a", "b"), [0, 0], [1, 1], [0.5, 0.5], _weak_b, sensitivity_fn=sens)
    res = run("hom", pb, **HOM_TINY)
    rounds = res.extra["rounds"]
    assert rounds[0]["improved"] and seen
    assert rounds[0]["sensitivity"] == [0.0, 1.0]
    np.testing.assert_allclose(np.subtract(rounds[1]["upper"], rounds[1]["lower"]), [0.5, 1.0], rtol=1e-12)


# -- Complex with Liu & Qiu's re-centring ----------------------------------------------
def test_complex_recentres_when_the_truth_lies_outside_the_initial_bounds():
    x0 = CHAIN_TRUTH * np.array([0.3, 1.5, 1.4, 3.3])  # k1 and c2: truth outside half/double of the start
    res = run("complex", chain_problem(x0))
    rounds = res.extra["rounds"]
    first = rounds[0]
    assert first["lower"][0] == pytest.approx(x0[0] / 2) and first["upper"][0] == pytest.approx(2 * x0[0])
    assert not (first["lower"][0] <= CHAIN_TRUTH[0] <= first["upper"][0])
    assert "k1" in first["on_bound"] and "c2" in first["on_bound"]
    assert len(rounds) >= 2 and rounds[-1]["on_bound"] == []
    last = rounds[-1]
    assert np.all(np.array(last["lower"]) < res.x) and np.all(res.x < np.array(last["upper"]))
    np.testing.assert_allclose(res.x, CHAIN_TRUTH, rtol=1e-4)
    assert res.success


def test_complex_stops_after_max_recentre_rounds():
    # minimum at 100 x the start: half/double re-centring cannot reach it in 1 round
    pb = ArrayProblem(("a",), [0.0], [1e6], [1.0], lambda X: (np.log(np.atleast_2d(X)[:, 0] / 100.0)) ** 2)
    res = run("complex", pb, max_recentre=1)
    assert len(res.extra["rounds"]) == 2 and not res.success
    assert res.x[0] == pytest.approx(4.0, rel=1e-3)  # the upper bound of the second round, 2 * 2


# -- bad settings ---------------------------------------------------------------------
def _one_line(excinfo):
    msg = str(excinfo.value)
    assert "\n" not in msg
    return msg


def test_unknown_optimizer_lists_valid_with_closest():
    with pytest.raises(FitError) as e:
        optimizers.get("gradeint")
    assert _one_line(e) == (
        "fit.optimizer: unknown optimizer 'gradeint'; valid: complex, ga, gradient, hom, multistart, nelder-mead (closest: 'gradient')"
    )


def test_misspelt_option_is_an_error_listing_valid_options():
    with pytest.raises(FitError) as e:
        run("ga", sphere(), pop_sise=50)
    msg = _one_line(e)
    assert "fit.options (ga): unknown option 'pop_sise'" in msg
    assert "crossover_prob" in msg and "elites" in msg and "closest: 'pop_size'" in msg


@pytest.mark.parametrize("name, opts, match", [
    ("ga", {"elites": 40, "pop_size": 40}, r"elites=40 must be less than pop_size=40"),
    ("ga", {"crossover_prob": 1.5}, r"fit.options.crossover_prob=1.5 must lie in \[0, 1\]"),
    ("ga", {"pop_size": 10.5}, r"fit.options.pop_size=10.5 must be an integer"),
    ("hom", {"generations": 0}, r"fit.options.generations=0 must be an integer >= 1"),
    ("complex", {"bounds": "strat"}, r"unknown bounds mode 'strat'.*closest: 'start'"),
    ("gradient", {"method": "lbfgs"}, r"unknown method 'lbfgs'.*closest: 'lbfgsb'"),
    ("complex", {"n_vertices": 2}, r"n_vertices=2 must be at least n_par \+ 1 = 4"),
])
def test_bad_option_values(name, opts, match):
    with pytest.raises(FitError, match=match) as e:
        run(name, sphere(), **opts)
    _one_line(e)


def test_start_outside_bounds_and_reversed_bounds_are_errors():
    f = sphere().objective_fn
    with pytest.raises(FitError, match=r"start b=3 lies outside its bounds \[-1, 1\]"):
        run("gradient", ArrayProblem(("a", "b"), [-1, -1], [1, 1], [0, 3], f))
    with pytest.raises(FitError, match=r"bounds of a \[1, -1\] need lo < hi"):
        run("nelder-mead", ArrayProblem(("a",), [1], [-1], [0], f))


def test_ga_needs_finite_bounds():
    f = sphere().objective_fn
    with pytest.raises(FitError, match=r"ga needs finite bounds; b .* \(set model.bounds.b\)"):
        run("ga", ArrayProblem(("a", "b"), [-1, 0], [1, np.inf], [0, 1], f))


def test_rng_must_be_a_generator():
    with pytest.raises(FitError, match="numpy.random.Generator"):
        optimizers.minimize("ga", sphere(), 1)

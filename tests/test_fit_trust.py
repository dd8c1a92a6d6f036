"""Fits that can be trusted: the multistart default finds the global basin, and every
fit's verdict says whether it reached the noise floor.

Truths: synthetic apparent masses of lateral-3dof-B at known parameters with complex
Gaussian noise of random error 1 % (independent lines); a resonance the fitted
model lacks (an attached mass on the base) for the fit that must not reach the floor.
"""

from dataclasses import replace

import h5py
import numpy as np
import pytest

from seatfit.effects import apply_effects, parse_effect
from seatfit.fit import optimizers
from seatfit.cli.text import fit_report
from seatfit.fit.problem import FitProblem, Measured, parameter_set
from seatfit.fit.runner import run_fit
from seatfit.stages.records import fit_from_tree, fit_tree
from seatfit.io.store import read_tree, write_tree
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model
from seatfit.spectral.frf import FRF

MODEL = build(load_model("lateral-3dof-B"))
NAMES = MODEL.param_names
FREQ = np.arange(2, 161) * 0.125          # 0.25-20 Hz


def noisy_frf(H, seed, sigma_rel=0.01):
    """H with the random error of the FRF convention: sigma_rel |H| in modulus and
    sigma_rel rad in phase, so sigma_rel |H| in each of the real and imaginary parts."""
    rng = np.random.default_rng(seed)
    z = rng.standard_normal(H.size) + 1j * rng.standard_normal(H.size)
    return FRF(FREQ, H * (1 + sigma_rel * z), "kg", np.full(FREQ.size, 0.99),
               np.full(FREQ.size, sigma_rel), 20)


def am(model, params):
    return model.frf(FREQ, params, outputs=["apparent_mass"])["apparent_mass"]


def problem(frf):
    return FitProblem(MODEL, parameter_set(MODEL), [Measured("s1", "am", "apparent_mass", frf)],
                      "qe_complex")


def test_a_truth_in_another_basin_than_the_catalog_start_is_found():
    factors = {"m1": 0.6, "m2": 1.8, "k1": 0.15, "k2": 4.0, "c2": 5.0, "k3": 3.0}
    truth = MODEL.defaults * np.array([factors.get(n, 1.0) for n in NAMES])
    p = problem(noisy_frf(am(MODEL, dict(zip(NAMES, truth))), seed=11))
    at_truth = float(p.objective(truth[None])[0])
    local = optimizers.minimize("gradient", p, np.random.default_rng(1))
    assert local.fun > 10 * at_truth          # the catalog start lies in another basin
    found = optimizers.minimize("multistart", p, np.random.default_rng(1))
    assert found.fun <= 1.02 * at_truth
    np.testing.assert_allclose(found.x[NAMES.index("k1")], truth[NAMES.index("k1")], rtol=0.05)


def _fit(frf, seed=3):
    return run_fit(problem(frf), optimizer="multistart", options={}, seed=seed,
                   rng=np.random.default_rng(seed), unit="s1")


def test_the_true_model_reaches_the_noise_floor():
    truth = dict(zip(NAMES, MODEL.defaults * np.linspace(0.8, 1.2, len(NAMES))))
    fit = _fit(noisy_frf(am(MODEL, truth), seed=5))
    v = fit.verdict
    assert v.noise_floor == "reached" and v.converged and v.hits >= 3
    assert abs(v.chi2_ratio - 1.0) <= 3 * v.chi2_spread
    assert replace(fit, fit_id="001").as_json()["verdict"]["noise_floor"] == "reached"
    assert "noise floor reached" in fit_report(replace(fit, fit_id="001").as_json())


def test_a_model_missing_a_resonance_says_so_in_the_store_the_json_and_the_report(tmp_path):
    effect = parse_effect("attached_mass:at=base,f0_hz=7,mass_kg=4,zeta=0.1")
    with_cushion = build(apply_effects(load_model("lateral-3dof-B"), [effect]))
    params = dict(zip(with_cushion.param_names, with_cushion.defaults))
    fit = _fit(noisy_frf(am(with_cushion, params), seed=6))
    v = fit.verdict
    assert v.noise_floor == "not reached" and v.chi2_ratio > 1 + 10 * v.chi2_spread
    js = replace(fit, fit_id="001").as_json()["verdict"]
    assert js["noise_floor"] == "not reached" and "run `seatfit diagnose`" in js["line"]
    assert "run `seatfit diagnose`" in fit_report(replace(fit, fit_id="001").as_json())
    with h5py.File(tmp_path / "s.h5", "w") as f:
        write_tree(f.create_group("fit"), fit_tree(replace(fit, fit_id="001")))
    with h5py.File(tmp_path / "s.h5", "r") as f:
        assert f["fit"].attrs["noise_floor"] == "not reached"
        back = fit_from_tree("001", read_tree(f["fit"]))
    assert back.verdict == v


def test_multistart_is_the_default_optimizer():
    from seatfit.config import FitSection
    assert FitSection().optimizer == "multistart"


@pytest.mark.parametrize("bad, message", [
    ({"round_size": 6}, "must be a power of 2"),
    ({"max_starts": 0}, "must be an integer >= 1"),
    ({"near_start": 1.5}, r"near_start=1.5 must lie in \[0, 1\]"),
    ({"max_nfev": 100}, "unknown option 'max_nfev'"),
])
def test_multistart_options_are_checked(bad, message):
    p = problem(noisy_frf(am(MODEL, dict(zip(NAMES, MODEL.defaults))), seed=1))
    with pytest.raises(Exception, match=message):
        optimizers.minimize("multistart", p, np.random.default_rng(1), **bad)


@pytest.mark.parametrize("name, opts", [
    ("nelder-mead", {"maxiter": 50}), ("ga", {"pop_size": 12, "elites": 2, "generations": 3}),
    ("hom", {"pop_size": 12, "elites": 2, "generations": 3, "mga_generations": 2, "max_rounds": 1}),
    ("complex", {"maxiter": 40, "max_recentre": 0}),
])
def test_polish_least_squares_finishes_a_seed_method_that_stopped_short(name, opts):
    """Budgets far too small for the seed method alone: polished from its result and from
    the start, the fit reaches the objective of the truth's basin (noise-free data from
    near the catalog start)."""
    truth = MODEL.defaults * np.linspace(0.9, 1.1, len(NAMES))
    p = problem(FRF(FREQ, am(MODEL, dict(zip(NAMES, truth))), "kg", None, None, 20))
    alone = optimizers.minimize(name, p, np.random.default_rng(2), **opts)
    done = optimizers.minimize(name, p, np.random.default_rng(2), polish="least_squares", **opts)
    assert alone.fun > 1e-3
    assert done.fun < 1e-9 and done.extra["unpolished_fun"] == pytest.approx(alone.fun)
    np.testing.assert_allclose(done.x, truth, rtol=1e-4)


def test_a_seed_method_worse_than_the_default_is_named_in_the_verdict():
    """The far truth of the first test: the gradient method from the catalog start stops
    in another basin; compared with the default, its verdict says so."""
    factors = {"m1": 0.6, "m2": 1.8, "k1": 0.15, "k2": 4.0, "c2": 5.0, "k3": 3.0}
    truth = MODEL.defaults * np.array([factors.get(n, 1.0) for n in NAMES])
    p = problem(noisy_frf(am(MODEL, dict(zip(NAMES, truth))), seed=11))
    fit = run_fit(p, optimizer="gradient", options={}, seed=1, rng=np.random.default_rng(1),
                  unit="s1", compare_default=True)
    v = fit.verdict
    assert v.fit_value == pytest.approx(fit.value) and v.default_value < 0.2 * fit.value
    assert v.worse_than_default and "stopped in a worse basin" in v.line
    assert "stopped in a worse basin" in fit_report(replace(fit, fit_id="001").as_json())
    alone = run_fit(p, optimizer="gradient", options={}, seed=1, rng=np.random.default_rng(1),
                    unit="s1")
    assert alone.verdict.default_value is None and alone.value == fit.value


def test_sets_the_model_cannot_evaluate_do_not_fail_the_search():
    """A residual function that raises ModelError wherever x0 < 0.3 (as a model does for a
    coordinate with no mass, stiffness or damping): those sets count as infinitely bad,
    the starts there fail alone, and the minimum at (0.5, 2) is found."""
    from seatfit.errors import ModelError
    from seatfit.fit.optimizers import ArrayProblem

    def residuals(X):
        if np.any(X[:, 0] < 0.3):
            raise ModelError("no mass")
        return np.column_stack([X[:, 0] - 0.5, X[:, 1] - 2.0, 0.1 * X[:, 0] * X[:, 1] - 0.1])

    p = ArrayProblem(("a", "b"), [0.0, 0.0], [1.0, 10.0], [0.8, 5.0],
                     lambda X: np.sum(residuals(X) ** 2, axis=1), residuals)
    res = optimizers.minimize("multistart", p, np.random.default_rng(4))
    np.testing.assert_allclose(res.x, [0.5, 2.0], atol=1e-6)
    assert res.extra["hits"] >= 3


def test_optimality_is_the_decrease_a_gauss_newton_step_gives():
    """Linear residuals A x - b in a linear box ([-10, 10]: BoxCoordinates is linear for
    negative lower bounds): the Gauss-Newton step from x lands on the least-squares
    solution x*, so optimality(x) = 1 - |A x* - b|^2 / |A x - b|^2 exactly; at x* it is 0."""
    from seatfit.fit import verdict
    from seatfit.fit.optimizers import ArrayProblem

    rng = np.random.default_rng(11)
    A, b = rng.normal(size=(20, 3)), rng.normal(size=20)
    x_star = np.linalg.lstsq(A, b, rcond=None)[0]

    def residuals(X):
        return X @ A.T - b

    p = ArrayProblem(("a", "b", "c"), [-10.0] * 3, [10.0] * 3, np.zeros(3),
                     lambda X: np.sum(residuals(X) ** 2, axis=1), residuals)
    x = x_star + np.array([0.3, -0.2, 0.5])
    f, f_star = np.sum(residuals(x[None]) ** 2), np.sum(residuals(x_star[None]) ** 2)
    assert verdict.optimality(p, x) == pytest.approx(1 - f_star / f, rel=1e-6)
    assert verdict.optimality(p, x_star) <= 1e-12


def test_the_noise_floor_refit_keeps_a_chi_square_optimum_and_improves_another_fit():
    """The noise floor is judged at the chi-square optimum next to a fit: a fit already
    there (found here by scipy's least_squares on the scaled residuals) is kept as it is,
    and an unweighted QE fit (whose optimum weights frequencies otherwise) is moved to a
    chi-square no higher than its own and within 0.1 % of scipy's."""
    from scipy.optimize import least_squares
    from seatfit.fit import verdict

    truth = MODEL.defaults * np.linspace(0.85, 1.15, len(NAMES))
    p = problem(noisy_frf(am(MODEL, dict(zip(NAMES, truth))), seed=21))

    def chi2(x):
        r = verdict.scaled_residuals(p, x)
        return float(r @ r)

    best = least_squares(lambda x: verdict.scaled_residuals(p, x), truth, x_scale="jac",
                         bounds=(p.lower, p.upper), ftol=1e-15, xtol=1e-15, gtol=1e-15)
    assert np.array_equal(verdict.chi2_refit(p, best.x), best.x)
    qe = optimizers.minimize("gradient", p, np.random.default_rng(0), x_start=truth).x
    moved = verdict.chi2_refit(p, qe)
    assert chi2(best.x) < chi2(qe)            # the QE optimum is not the chi-square one
    assert chi2(moved) <= chi2(qe)
    assert chi2(moved) == pytest.approx(chi2(best.x), rel=1e-3)

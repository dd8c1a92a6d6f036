"""`fit.weights: inverse_variance` with a QE objective is the chi-square, over several
targets too: each target's term is its chi-square / N, unscaled, so a fit of targets
measured with different random errors weights each line by its own variance (the
diagnose stage scores candidates by that chi-square and fits them by this objective).

Truth: the chi-square written out by hand, sum |H_meas - H_model|^2 / (e |H_meas|)^2
over every line of every target, with the model's FRF from LinearModel.frf; and a
Gauss-Newton step of the scaled residuals (seatfit.fit.verdict.optimality) gaining
nothing at the fit's end.
"""

import numpy as np

from conftest import write_config
from seatfit.config import load_config
from seatfit.fit.optimizers import minimize
from seatfit.fit.plan import plan
from seatfit.fit.verdict import chi2_refit, optimality, scaled_residuals
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model
from seatfit.spectral.frf import FRF

ERRORS = (0.005, 0.02, 0.05)       # each session's random error: a factor 10 apart
FREQ = np.arange(2, 161) * 0.125


def _joint_problem(study):
    path, config = study
    spec = load_model("lateral-3dof-B")
    model = build(spec)
    values = {n: p.value for n, p in spec.parameters.items()}
    rng = np.random.default_rng(7)
    spectra = {}
    for i, e in enumerate(ERRORS):
        H = model.frf(FREQ, values, outputs=["apparent_mass"])["apparent_mass"]
        z = rng.standard_normal(H.size) + 1j * rng.standard_normal(H.size)
        spectra[f"e{i + 1}"] = {"am": FRF(FREQ, H + e * np.abs(H) * z, "kg",
                                          np.full(H.size, 0.99), np.full(H.size, e), 60)}
    config["sessions"] = [dict(config["sessions"][0], id=s) for s in spectra]
    config["model"] = {"name": "lateral-3dof-B"}
    config["fit"] = {"targets": ["am"], "objective": "qe_complex", "per": "joint"}
    write_config(path, config)
    cfg = load_config(path)
    (_, problem), = plan(cfg, spectra, model, per="joint", objective="qe_complex",
                         weights="inverse_variance")
    return model, spectra, problem


def _chi_square_by_hand(model, spectra, problem, x):
    values = problem.parameters.full(x)
    H = model.frf(FREQ, values, outputs=["apparent_mass"])["apparent_mass"]
    total = 0.0
    for session in spectra.values():
        m = session["am"]
        total += float(np.sum(np.abs(m.H - H) ** 2 / (m.random_error * np.abs(m.H)) ** 2))
    return total


def test_the_objective_is_the_chi_square_over_targets_of_different_errors(study):
    model, spectra, problem = _joint_problem(study)
    assert len(problem.measured) == len(ERRORS)
    rng = np.random.default_rng(3)
    lo, hi = problem.lower, np.minimum(problem.upper, 10 * np.abs(problem.x0) + 1)
    for x in [problem.x0, *(lo + rng.random(lo.size) * (hi - lo) for _ in range(3))]:
        chi2 = _chi_square_by_hand(model, spectra, problem, x)
        assert abs(problem.objective(x[None, :])[0] * FREQ.size / chi2 - 1) < 1e-12
        r = scaled_residuals(problem, x)
        assert abs(float(r @ r) / chi2 - 1) < 1e-12


def test_its_fit_is_the_least_chi_square_and_the_noise_floor_keeps_it(study):
    model, spectra, problem = _joint_problem(study)
    x = minimize("gradient", problem, np.random.default_rng(0), ftol=1e-12).x
    # no Gauss-Newton step of the chi-square gains: the fit is the chi-square fit
    assert optimality(problem, x, residuals=scaled_residuals) < 1e-6
    assert np.array_equal(chi2_refit(problem, x), x)
    # and its chi-square is that of the truth less the fitted parameters' share
    chi2 = _chi_square_by_hand(model, spectra, problem, x)
    n = 2 * FREQ.size * len(ERRORS)
    assert chi2 < _chi_square_by_hand(model, spectra, problem, problem.x0)
    assert abs(chi2 / (n - len(problem.names)) - 1) < 4 * np.sqrt(2 / n)


def test_the_noise_floor_keeps_a_chi_square_fit_without_judging_it_again(study, monkeypatch):
    """A fit by this objective is the chi-square fit, so the noise floor takes it as it
    is: no optimality check (nor refit) of the scaled residuals is made."""
    import seatfit.fit.verdict as verdict
    _, _, problem = _joint_problem(study)
    x = minimize("gradient", problem, np.random.default_rng(0), maxiter=3).x   # not at the end
    calls = []
    monkeypatch.setattr(verdict, "optimality", lambda *a, **k: calls.append(1) or 1.0)
    assert np.array_equal(chi2_refit(problem, x), x) and not calls

"""Synthetic recovery: vertical-7dof FRFs made with known parameters, fitted back by hom.

The data are the model's own transmissibilities at head, chest, thigh and leg on the
study's 0.125..15 Hz grid (0.125 Hz step), evaluated at TRUTH (inside eq. (25)'s bounds,
away from the catalog defaults), optionally with complex Gaussian noise of relative size
NOISE: ``H + NOISE |H| (n_re + j n_im) / sqrt(2)``, n standard normal, seed 7.

Tolerances (written down once, here):

* noise-free, objective nie (modulus, the default): all 18 parameters within 5 %;
* NOISE = 0.5 %, nie on the complex T: the parameters the study calls most sensitive
  (k31, k51, c21, c31, c51, c3T) within 10 %. With this model and band the other ones are
  poorly determined by noisy data (k1T, c1T, c4T, k4T: linearised 1-sigma above 10 % at
  2 % noise), and at a realistic IMU noise of 2 % k51, c51 and c3T also exceed 10 %
  (1-sigma about 19 %, 10 % and 10 % with the complex T; 48 %, 19 % and 12 % with moduli).

hom runs with reduced options (population 60, 40 GA generations, mGA rounds of 20
generations, at most 3 rounds; the gradient stage as in the study); seed 1.
"""

import numpy as np
import pytest

from seatfit.fit.problem import FitProblem, Measured, parameter_set
from seatfit.fit.runner import run_fit
from seatfit.models.mechanism import build
from seatfit.spectral.frf import FRF

TRUTH = dict(k21=70e3, k22=120e3, k31=95e3, k32=35e3, k51=40e3,
             c21=650.0, c22=300.0, c31=1200.0, c32=500.0, c51=300.0,
             k1T=3000.0, k2T=2500.0, k3T=2000.0, k4T=1500.0,
             c1T=30.0, c2T=80.0, c3T=35.0, c4T=20.0)
KEY = ("k31", "k51", "c21", "c31", "c51", "c3T")
FREQ_HZ = np.arange(1, 121) * 0.125
NOISE = 0.005
HOM_OPTIONS = dict(pop_size=60, generations=40, mga_generations=20, max_rounds=3)


def synthetic_fit(noise: float, mode: str):
    model = build("vertical-7dof")
    H = model.frf(FREQ_HZ, TRUTH)
    rng = np.random.default_rng(7)
    measured = []
    for name in model.output_names:
        h = H[name]
        if noise:
            z = rng.standard_normal(h.size) + 1j * rng.standard_normal(h.size)
            h = h + noise * np.abs(h) * z / np.sqrt(2)
        measured.append(Measured("synthetic", name, name, FRF(FREQ_HZ, h, "1")))
    problem = FitProblem(model, parameter_set(model), measured, "nie", {"mode": mode})
    return run_fit(problem, optimizer="hom", options=HOM_OPTIONS, seed=1,
                   rng=np.random.default_rng(1), unit="synthetic")


def relative_errors(result):
    return {n: result.params[n].value / v - 1 for n, v in TRUTH.items()}


def test_truth_is_inside_the_bounds_and_not_the_defaults():
    spec = build("vertical-7dof").spec
    for n, v in TRUTH.items():
        lo, hi = spec.parameters[n].bounds
        assert lo < v < hi and v != spec.parameters[n].value, n


def test_noise_free_recovery_all_parameters():
    result = synthetic_fit(0.0, "modulus")
    errors = relative_errors(result)
    assert max(abs(e) for e in errors.values()) < 0.05, errors
    assert result.value < 1e-12


def test_noisy_recovery_of_the_sensitive_parameters():
    result = synthetic_fit(NOISE, "complex")
    errors = relative_errors(result)
    assert all(abs(errors[n]) < 0.10 for n in KEY), {n: errors[n] for n in KEY}
    # the fit is as good as the truth itself: the noise, not the optimiser, limits it
    # (nie of relative noise of size NOISE is NOISE^2 per target; four targets add up)
    assert result.value == pytest.approx(4 * NOISE ** 2, rel=0.3)

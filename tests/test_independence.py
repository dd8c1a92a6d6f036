"""The effective number of independent Welch lines (seatfit.spectral.independence).

Truths: closed forms (a rectangular window without overlap has uncorrelated lines; a
periodic Hann window without overlap has gamma_1 = |(-1/4)/(3/8)|^2 = 4/9 and
gamma_2 = |(1/16)/(3/8)|^2 = 1/36) and a Monte Carlo of the H1 errors of many
independent records through the estimator itself.
"""

import numpy as np
import pytest
from scipy import signal

from seatfit.spectral.frf import estimate_frf
from seatfit.spectral.independence import bin_correlation, independent_fraction


def test_rectangular_window_without_overlap_has_independent_lines():
    gamma = bin_correlation(np.ones(256), 0, 10)
    np.testing.assert_allclose(gamma[1:], 0.0, atol=1e-12)
    assert independent_fraction(np.ones(256), 0, 10) == pytest.approx(1.0)


def test_hann_without_overlap_matches_its_fourier_coefficients():
    gamma = bin_correlation(signal.get_window("hann", 256), 0, 10)
    np.testing.assert_allclose(gamma[:3], [1.0, 4 / 9, 1 / 36], rtol=1e-12)
    np.testing.assert_allclose(gamma[3:], 0.0, atol=1e-12)
    expected = 1.0 / (1.0 + 2.0 * ((4 / 9) ** 2 + (1 / 36) ** 2))
    assert independent_fraction(signal.get_window("hann", 256), 0, 10) == pytest.approx(expected)


def test_hann_50_percent_matches_a_monte_carlo_of_adjacent_line_correlation():
    """H1 of y = 2 x + white noise: the error at each line, over 400 records, correlated
    with the error at lines 1, 2, 3 away; the fraction from the Monte Carlo correlations
    within 10 % of the closed form."""
    rng = np.random.default_rng(2026)
    nperseg, noverlap, n_records, length = 128, 64, 400, 128 * 10
    errors = []
    for _ in range(n_records):
        x = rng.standard_normal(length)
        y = 2.0 * x + 0.5 * rng.standard_normal(length)
        frf = estimate_frf(x, y, fs=1.0, window="hann", nperseg=nperseg, noverlap=noverlap,
                           detrend="none", estimator="H1")
        errors.append(frf.H[4:-4] - 2.0)                 # interior lines
    E = np.array(errors)
    E = (E - E.mean(axis=0)) / E.std(axis=0)
    rho = [np.mean(np.real(E[:, :-d] * np.conj(E[:, d:]))) for d in (1, 2, 3)]
    monte_carlo = 1.0 / (1.0 + 2.0 * np.sum(np.square(rho)))
    analytic = independent_fraction(signal.get_window("hann", nperseg), noverlap,
                                    (length - nperseg) // (nperseg - noverlap) + 1)
    assert analytic == pytest.approx(0.70, abs=0.01)
    assert monte_carlo == pytest.approx(analytic, rel=0.10)
    assert rho[0] == pytest.approx(bin_correlation(signal.get_window("hann", nperseg),
                                                   noverlap, 19)[1], abs=0.05)


def test_the_estimate_carries_the_fraction_into_the_store_format():
    rng = np.random.default_rng(3)
    x = rng.standard_normal(4096)
    frf = estimate_frf(x, x + 0.1 * rng.standard_normal(4096), fs=100.0, window="hann",
                       nperseg=512, noverlap=256, detrend="constant", estimator="H1")
    assert frf.independent_fraction == pytest.approx(
        independent_fraction(signal.get_window("hann", 512), 256, frf.n_avg))
    back = type(frf).from_tree(frf.to_tree())
    assert back.independent_fraction == frf.independent_fraction

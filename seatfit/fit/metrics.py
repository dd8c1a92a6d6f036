"""Goodness of fit per session and quantity ("per segment"), and parameter statistics.

Shapes: ``measured`` and ``model`` are complex arrays of shape (n_freq,) (a model
may also be (n_sets, n_freq); results then have shape (n_sets,)). ``modulus=True``
compares moduli only (the x study; IMU transmissibility), ``False`` compares complex
values (the y study).

Formulas (N frequencies; M_meas measured, M_sim model; with ``modulus=True`` every
``M`` below is replaced by ``|M|``)::

    epsilon = 1 − sqrt( Σ |M_meas − M_sim|² / (N − 2) ) / ( Σ |M_meas| / N )   7-DOF eq. (26), Wong
    QE      = (1/N) Σ |M_sim − M_meas|²                                      y eq. (3), x eq. (10)
    eps_a   = sqrt(QE)                                                       y study
    RE_avg  = (100/N) Σ |(M_meas − M_sim) / M_sim|   [%]                     y eq. (4), x eq. (11)

Eq. (26) as extracted writes ``(T_exp − T_model)²`` and ``Σ T_exp / N``; for complex
values we use the squared distance and the mean modulus. RE_avg divides by the
simulated value (seeds/NOTES.md); eq. (11) prints no ×100 but its tables are in %.
FVAL is the fit objective at the solution (:func:`fval`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seatfit.errors import FitError
from seatfit.fit import objectives
from seatfit.fit.optimizers.base import fd_jacobian

# A candidate model is significantly better when its BIC is lower by more than 10 ("very
# strong" evidence, Kass & Raftery 1995): the diagnose stages' threshold, vibration and impact.
SIGNIFICANT_DBIC = -10.0

__all__ = [
    "epsilon",
    "qe",
    "eps_a",
    "re_avg",
    "fval",
    "goodness_of_fit",
    "ParameterStats",
    "parameter_stats",
    "at_bound",
    "at_initial",
    "parameter_table",
]


def _pair(measured, model):
    m = np.asarray(measured)
    s = np.asarray(model)
    if m.ndim != 1 or m.size < 1:
        raise FitError(f"measured must have shape (n_freq,), got {m.shape}")
    if s.shape[-1:] != m.shape or s.ndim > 2:
        raise FitError(f"model must have shape ({m.size},) or (n_sets, {m.size}), got {s.shape}")
    return m, s


def _diff2(m, s, modulus):
    return (np.abs(s) - np.abs(m)) ** 2 if modulus else np.abs(s - m) ** 2


def epsilon(measured, model, modulus: bool = True) -> np.ndarray:
    """Wong's goodness of fit ε, 7-DOF study eq. (26); 1 is a perfect fit.

    Needs N > 2.
    """
    m, s = _pair(measured, model)
    n = m.size
    if n <= 2:
        raise FitError(f"epsilon needs more than 2 frequencies, got {n}")
    mean_abs = np.mean(np.abs(m))
    if mean_abs == 0:
        raise FitError("epsilon: the measured FRF is zero everywhere")
    return 1.0 - np.sqrt(np.sum(_diff2(m, s, modulus), axis=-1) / (n - 2)) / mean_abs


def qe(measured, model, modulus: bool = False) -> np.ndarray:
    """Quadratic error QE: y study eq. (3) (complex) or x study eq. (10) (``modulus=True``)."""
    m, s = _pair(measured, model)
    return np.mean(_diff2(m, s, modulus), axis=-1)


def eps_a(measured, model, modulus: bool = False) -> np.ndarray:
    """Standard error ε_a = √QE, in the units of the FRF (kg for apparent mass)."""
    return np.sqrt(qe(measured, model, modulus))


def re_avg(measured, model, modulus: bool = False) -> np.ndarray:
    """Average relative error in %, relative to the SIMULATED value (y eq. 4, x eq. 11).

    A simulated value of exactly 0 gives ``inf``.
    """
    m, s = _pair(measured, model)
    if modulus:
        num, den = np.abs(np.abs(m) - np.abs(s)), np.abs(s)
    else:
        num, den = np.abs(m - s), np.abs(s)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(den > 0, num / np.where(den > 0, den, 1.0), np.where(num > 0, np.inf, 0.0))
    return 100.0 * np.mean(ratio, axis=-1)


def fval(objective, measured, model, freq_hz, weights=None, **options) -> np.ndarray:
    """FVAL: the objective ``objective`` (by name) of this target alone at the solution."""
    return objectives.evaluate(objective, measured, model, freq_hz, weights, **options)


def goodness_of_fit(measured, model, freq_hz, objective: str, weights=None, modulus: bool | None = None,
                    **options) -> dict[str, float]:
    """All per-segment measures for one session and quantity.

    Parameters
    ----------
    measured, model : complex ndarray, shape (n_freq,)
    freq_hz : ndarray, shape (n_freq,)
    objective : str
        The fit objective (for FVAL, and for the default of ``modulus``).
    weights : ndarray, optional
        Frequency weights used in the fit (FVAL only; the other measures are unweighted).
    modulus : bool, optional
        Compare moduli; default: whether ``objective`` ignores the phase
        (``qe_modulus``, ``nie`` in modulus mode).

    Returns
    -------
    dict
        ``epsilon``, ``QE``, ``eps_a``, ``RE_avg`` (%), ``FVAL``.
    """
    obj = objectives.get(objective)
    if modulus is None:
        modulus = obj.compares_modulus(**options)
    return {
        "epsilon": float(epsilon(measured, model, modulus)),
        "QE": float(qe(measured, model, modulus)),
        "eps_a": float(eps_a(measured, model, modulus)),
        "RE_avg": float(re_avg(measured, model, modulus)),
        "FVAL": float(fval(obj, measured, model, freq_hz, weights, **options)),
    }


# -- parameter statistics -------------------------------------------------------------
@dataclass
class ParameterStats:
    """Standard errors and correlations from the residual Jacobian.

    Attributes
    ----------
    stderr : ndarray, shape (p,)
        NaN where the Jacobian does not determine the parameter.
    corr : ndarray, shape (p, p)
    cov : ndarray, shape (p, p)
    s2 : float
        Residual variance ``SSR / (m − p)``.
    dof : int
        ``m − p``.
    rank : int
        Numerical rank of the Jacobian; ``< p`` means some combination of
        parameters is not identifiable (stderr NaN).
    """

    stderr: np.ndarray
    corr: np.ndarray
    cov: np.ndarray
    s2: float
    dof: int
    rank: int


def parameter_stats(jac: np.ndarray, residuals: np.ndarray, rcond: float = 1e-10) -> ParameterStats:
    """Covariance ``s² (JᵀJ)⁻¹`` with ``s² = SSR/(m − p)``, for sum-of-squares objectives.

    Parameters
    ----------
    jac : ndarray, shape (m, p)
        ``∂r/∂x`` at the solution, in parameter units (e.g. :func:`fd_jacobian`).
    residuals : ndarray, shape (m,)
        Residuals at the solution.
    rcond : float
        Singular values below ``rcond · σ_max`` count as zero.
    """
    J = np.asarray(jac, dtype=float)
    r = np.asarray(residuals, dtype=float)
    if J.ndim != 2 or r.shape != (J.shape[0],):
        raise FitError(f"jac must be (m, p) and residuals (m,), got {J.shape} and {r.shape}")
    m, p = J.shape
    dof = m - p
    if dof <= 0:
        raise FitError(f"standard errors need more residuals ({m}) than parameters ({p})")
    s2 = float(r @ r) / dof
    _, sv, Vt = np.linalg.svd(J, full_matrices=False)
    keep = sv > rcond * sv[0] if sv.size and sv[0] > 0 else np.zeros(sv.size, bool)
    rank = int(keep.sum())
    inv = np.where(keep, 1.0 / np.where(keep, sv, 1.0) ** 2, 0.0)
    cov = s2 * (Vt.T * inv) @ Vt
    var = np.diag(cov).copy()
    if rank < p:  # parameters touching the null space are not determined
        null = Vt[~keep]
        undetermined = np.any(np.abs(null) > 1e-8, axis=0)
        var[undetermined] = np.nan
    se = np.sqrt(np.maximum(var, 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    np.fill_diagonal(corr, np.where(np.isfinite(se), 1.0, np.nan))
    return ParameterStats(stderr=se, corr=corr, cov=cov, s2=s2, dof=dof, rank=rank)


def at_bound(x, lower, upper, rtol: float = 1e-3) -> np.ndarray:
    """True where a parameter lies within ``rtol`` (0.1 %) of its range from a finite bound.

    A range of positive values (0 < lower, upper finite) is measured in ``log x``: a scale
    parameter free over decades (an attached mass's stiffness, 4 to 1e6 N/m) is no nearer
    its lower bound at 900 N/m than at 1e6 / 900 below its upper one, where 0.1 % of the
    linear range (1100 N/m) called everything under it "at the bound". On a narrow range
    the two measures agree. With one bound infinite the tolerance is
    ``rtol · max(|x|, 1)``.
    """
    x, lo, hi = (np.asarray(a, dtype=float) for a in (x, lower, upper))
    finite = np.isfinite(lo) & np.isfinite(hi)
    positive = finite & (lo > 0) & (x > 0)
    tol = rtol * np.where(finite, np.where(finite, hi - lo, 0.0), np.maximum(np.abs(x), 1.0))
    near_lo = np.isfinite(lo) & (x - np.where(np.isfinite(lo), lo, 0.0) <= tol)
    near_hi = np.isfinite(hi) & (np.where(np.isfinite(hi), hi, 0.0) - x <= tol)
    with np.errstate(divide="ignore", invalid="ignore"):
        log_tol = rtol * np.log(hi / lo)
        log_lo, log_hi = np.log(x / lo) <= log_tol, np.log(hi / x) <= log_tol
    near_lo = np.where(positive, log_lo, near_lo)
    near_hi = np.where(positive, log_hi, near_hi)
    return near_lo | near_hi


def at_initial(x, x0, lower, upper, rtol: float = 1e-6) -> np.ndarray:
    """True where a parameter did not move from its initial value.

    "Did not move": within ``rtol`` of the range (finite bounds) or of ``max(|x0|, 1)``.
    """
    x, x0, lo, hi = (np.asarray(a, dtype=float) for a in (x, x0, lower, upper))
    scale = np.where(np.isfinite(lo) & np.isfinite(hi), hi - lo, np.maximum(np.abs(x0), 1.0))
    return np.abs(x - x0) <= rtol * scale


def parameter_table(problem, x, x0=None, rel_step: float = 1e-6) -> dict[str, object]:
    """Per-parameter report at the solution: value, bounds, stderr, flags, correlations.

    Parameters
    ----------
    problem : seatfit.fit.optimizers.Problem
        Supplies ``names``, ``lower``, ``upper``, ``x0`` and (optionally) batched
        ``residuals``.
    x : ndarray, shape (n_par,)
        The solution.
    x0 : ndarray, optional
        Initial values for the "at initial value" flag (default ``problem.x0``).
    rel_step : float
        Finite-difference step as a fraction of each parameter's range (or of
        ``max(|x|, 1)`` for an unbounded parameter).

    Returns
    -------
    dict
        ``names``, ``value``, ``lower``, ``upper``, ``at_bound``, ``at_initial`` (arrays)
        and, when the problem gives residuals, ``stderr`` and ``corr`` from
        :func:`parameter_stats` (the Jacobian is one batched residual call of
        ``n_par + 1`` sets); otherwise ``stderr`` and ``corr`` are None.
    """
    x = np.asarray(x, dtype=float)
    lo, hi = np.asarray(problem.lower, dtype=float), np.asarray(problem.upper, dtype=float)
    x0 = np.asarray(problem.x0 if x0 is None else x0, dtype=float)
    out: dict[str, object] = {
        "names": tuple(problem.names), "value": x, "lower": lo, "upper": hi,
        "at_bound": at_bound(x, lo, hi), "at_initial": at_initial(x, x0, lo, hi),
        "stderr": None, "corr": None,
    }
    res_fn = getattr(problem, "residuals", None)
    if res_fn is None or res_fn(x[None, :]) is None:
        return out
    finite = np.isfinite(lo) & np.isfinite(hi)
    step = rel_step * np.where(finite, np.where(finite, hi - lo, 0.0), np.maximum(np.abs(x), 1.0))
    r0, J = fd_jacobian(lambda X: np.asarray(res_fn(X), dtype=float), x, lo, hi, abs_step=step)
    if r0.size > x.size:
        st = parameter_stats(J, r0)
        out["stderr"], out["corr"] = st.stderr, st.corr
    return out

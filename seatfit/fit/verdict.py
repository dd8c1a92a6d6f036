"""Whether a fit can be believed: optimality, agreement of starts, and the noise floor.

Every fit gets a :class:`Verdict`:

* ``converged``: first-order optimality within the bounds. A Gauss-Newton step over the
  parameters not held at a bound (in :class:`~.optimizers.coordinates.BoxCoordinates`),
  or a fraction of it, lowers the sum of squared residuals by less than
  ``OPTIMALITY_RTOL`` of it, measured (``optimality`` is that fraction; it does not
  depend on the parameters' units).
* ``hits`` / ``starts``: how many starts of a multistart search reached the best value
  (None for single-start optimisers).
* ``default_value``: for a fit by another optimiser (a seed's method), the objective the
  default strategy reaches on the same problem; the line says so when it is lower.
* ``noise_floor``: the misfit in units of the measurement's random error e (Bendat &
  Piersol, stored with each FRF): ``r = (H_meas - H_model) / (e |H_meas|)``, real and
  imaginary parts (moduli only where the study's objective ignores the phase), at the
  least chi-square next to the fit (:func:`chi2_refit`: the study's objective may weight
  frequencies otherwise). With N
  residuals and p fitted parameters, chi² = Σ r² has expectation ν = N - p, and, since
  adjacent Welch lines are correlated (:mod:`seatfit.spectral.independence`), the spread
  of a chi-square of ``N_eff`` terms: sd(chi²/ν) = sqrt(2 / N_eff) · N / ν. ``reached``
  when chi²/ν <= 1 + 3 sd; ``not reached`` above, with the ratio; ``unknown`` where a
  target has no random error (an FRF imported without one) or no line has a usable one.

:func:`independent_count` is the one place the effective number of points is counted:
the information criteria (:mod:`.runner`) and the diagnose stage's BIC use it too.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from . import objectives
from .optimizers.base import fd_jacobian
from .optimizers.coordinates import BoxCoordinates

OPTIMALITY_RTOL = 1e-6     # converged: a Gauss-Newton step gains less than this
CHI2_FTOL = 1e-8           # the chi-square refit stops when a step gains less (chi²/ν is
                           # judged against a spread of a few per cent)
STEP_FRACTIONS = 0.5 ** np.arange(8)    # of the Gauss-Newton step, tried at once
FLOOR_SIGMAS = 3.0         # chi²/ν above 1 + this many standard deviations: not reached
ADVICE = ("the model misses something, or the optimiser stopped early: "
          "run `seatfit diagnose`")


@dataclass(frozen=True)
class Verdict:
    converged: bool
    optimality: float                  # relative decrease a Gauss-Newton step would give
    hits: int | None                   # starts that reached the best value
    starts: int | None
    noise_floor: str                   # reached | not reached | unknown
    chi2_ratio: float | None           # chi² / ν
    chi2_spread: float | None          # its expected standard deviation
    n_independent: float               # N_eff: independent residuals
    default_value: float | None = None # the default strategy's objective on the same fit
    fit_value: float | None = None     # this fit's objective (where compared)

    @property
    def worse_than_default(self) -> bool:
        return (self.default_value is not None and self.fit_value is not None
                and self.default_value < self.fit_value * (1 - 1e-6))

    @property
    def line(self) -> str:
        """One plain line: what the verdict means for the user."""
        if self.worse_than_default:
            return (f"the default strategy (multistart) reaches {self.default_value:.6g}, lower "
                    f"than this fit's {self.fit_value:.6g}: this optimiser stopped in a worse basin")
        if self.noise_floor == "reached" and self.converged:
            return "the fit reaches the noise floor"
        if self.noise_floor == "unknown":
            start = "noise floor unknown (no random error in the data)"
            return start if self.converged else start + "; " + ADVICE
        return ADVICE

    def as_dict(self) -> dict:
        return asdict(self) | {"line": self.line}

    @classmethod
    def from_attrs(cls, attrs: dict) -> "Verdict | None":
        """From a stored fit's attributes (None for a store written before verdicts)."""
        if "noise_floor" not in attrs:
            return None
        get = lambda k: None if attrs.get(k) in (None, "null") else attrs[k]  # noqa: E731
        hits, starts = get("hits"), get("starts")
        number = lambda k: None if get(k) is None else float(get(k))  # noqa: E731
        return cls(bool(attrs["converged"]), float(attrs["optimality"]),
                   None if hits is None else int(hits), None if starts is None else int(starts),
                   str(attrs["noise_floor"]), number("chi2_ratio"), number("chi2_spread"),
                   float(attrs["n_independent"]), number("default_value"), number("fit_value"))


def scaled_residuals(problem, x: np.ndarray) -> np.ndarray | None:
    """Residuals of every target in random errors of the measurement (module docstring),
    shape (N,) for one parameter vector ``x`` or (n_sets, N) for a batch. Lines whose
    random error is zero, infinite (zero coherence) or NaN are left out.

    None when a target has no random error.
    """
    if any(m.frf.random_error is None for m in problem.measured):
        return None
    modulus = objectives.get(problem.objective_name).compares_modulus(
        **problem.objective_options)
    X = np.asarray(x, dtype=float)
    responses = problem.responses(np.atleast_2d(X))
    parts = []
    for m, H in zip(problem.measured, responses):
        sigma = m.frf.random_error * np.abs(m.frf.H)
        keep = np.isfinite(sigma) & (sigma > 0)      # lines without a usable random error
        if modulus:
            parts.append(((np.abs(m.frf.H) - np.abs(H)) / np.where(keep, sigma, 1.0))[:, keep])
        else:
            z = ((m.frf.H - H) / np.where(keep, sigma, 1.0))[:, keep]
            parts += [z.real, z.imag]
    r = np.concatenate(parts, axis=1)
    return r[0] if X.ndim == 1 else r


def missing_random_error(problem) -> list[str]:
    """A warning for each target without a random error (an FRF imported without one:
    its lines are weighted alike) or without a usable one (zero or infinite at every
    line): the noise floor cannot be judged (``unknown``)."""
    out = []
    for m in problem.measured:
        e = m.frf.random_error
        if e is None:
            out.append(f"{m.quantity}, {m.session}: no random error in the data: every line "
                       "weighted alike, noise floor unknown")
        elif not np.any(np.isfinite(e) & (np.asarray(e) > 0)):
            out.append(f"{m.quantity}, {m.session}: the random error is zero or infinite at "
                       "every line: noise floor unknown")
    return out


def independent_fraction(problem) -> float:
    """N_eff / N over a problem's targets (lines weighted by count; 1 where unknown)."""
    counts = np.array([m.frf.freq_hz.size for m in problem.measured], dtype=float)
    fractions = np.array([1.0 if m.frf.independent_fraction is None
                          else m.frf.independent_fraction for m in problem.measured])
    return float(counts @ fractions / counts.sum())


def independent_count(problem, n_residuals: int) -> float:
    """The effective number of independent residuals among ``n_residuals``."""
    return n_residuals * independent_fraction(problem)


def optimality(problem, x: np.ndarray, rel_step: float = 1e-7, residuals=None) -> float:
    """Relative decrease of Σr² a bounded Gauss-Newton step from ``x`` gives; ``r`` the
    problem's residuals, or ``residuals(problem, X)`` where given (the scaled ones).

    Forward differences in box coordinates (one batched call of n + 1 sets). Parameters
    held at a bound by the gradient (at 0 with ∂Σr²/∂u > 0, at 1 with < 0) are left out;
    over the others the step is ``δ = lstsq(J, -r)``. The decrease is measured: the
    lowest Σr² at ``x + t δ`` (clipped to the box) for t = 1, 1/2, ..., 1/128, one more
    batched call, relative to Σr²(x); 0 when none is lower.
    """
    lo, hi = np.asarray(problem.lower, float), np.asarray(problem.upper, float)
    finite = np.isfinite(lo) & np.isfinite(hi)
    box = BoxCoordinates(np.where(finite, lo, 0.0), np.where(finite, hi, 1.0))
    x = np.asarray(x, dtype=float)
    scale = np.maximum(np.abs(x), 1.0)
    u = np.where(finite, box.to_u(np.where(finite, x, 0.5)), x / scale)

    def to_x(U):
        return np.where(finite, box.to_x(np.where(finite, U, 0.5)), U * scale)

    def res(X):
        return problem.residuals(X) if residuals is None else residuals(problem, X)

    r, J = fd_jacobian(lambda U: np.asarray(res(to_x(U)), dtype=float), u,
                       np.where(finite, 0.0, -np.inf), np.where(finite, 1.0, np.inf),
                       abs_step=rel_step)
    ssr = float(r @ r)
    if not np.isfinite(ssr) or ssr == 0:
        return 0.0 if ssr == 0 else math.inf
    g = J.T @ r
    edge = 1e-9
    held = finite & (((u <= edge) & (g > 0)) | ((u >= 1 - edge) & (g < 0)))
    if held.all():
        return 0.0
    delta = np.zeros_like(u)
    delta[~held] = np.linalg.lstsq(J[:, ~held], -r, rcond=None)[0]
    # the decrease measured along the step, not the linear model's prediction: in a flat,
    # curved valley (a weakly identified parameter) the prediction |J d|^2 can be large
    # at a minimum, where no step lowers the sum of squares
    lo_u, hi_u = np.where(finite, 0.0, -np.inf), np.where(finite, 1.0, np.inf)
    trial = np.clip(u + STEP_FRACTIONS[:, None] * delta, lo_u, hi_u)
    R = np.asarray(res(to_x(trial)), dtype=float)
    with np.errstate(invalid="ignore", over="ignore"):
        lowest = np.where(np.isfinite(R).all(axis=1), np.sum(R ** 2, axis=1), np.inf).min()
    return float(max(0.0, (ssr - lowest) / ssr))


def chi2_refit(problem, x: np.ndarray) -> np.ndarray:
    """The parameters of least chi-square next to ``x``: a local least-squares refit of
    the scaled residuals from ``x``. A study's objective may weight the frequencies
    otherwise (unweighted QE), and its optimum then has a larger chi-square than the
    model can reach; the noise floor judges the model, so it is judged here. A fit that
    is already there is kept as it is: a fit whose own residuals are the scaled ones times
    a constant (qe_complex weighted by inverse variance: the optimiser minimised this
    chi-square, to its own tolerance), or one where a Gauss-Newton step of the scaled
    residuals gains less than ``OPTIMALITY_RTOL``."""
    x = np.asarray(x, dtype=float)
    if _proportional(problem.residuals(x[None, :])[0], scaled_residuals(problem, x)):
        return x
    if optimality(problem, x, residuals=scaled_residuals) <= OPTIMALITY_RTOL:
        return x
    from .optimizers import ArrayProblem, minimize   # the optimisers import this module's kin

    def residuals(X):
        return scaled_residuals(problem, X)

    chi = ArrayProblem(problem.names, problem.lower, problem.upper, np.asarray(x, float),
                       lambda X: np.sum(residuals(X) ** 2, axis=1), residuals)
    return minimize("gradient", chi, np.random.default_rng(0), maxiter=50, ftol=CHI2_FTOL).x


def _proportional(a: np.ndarray, b: np.ndarray, rtol: float = 1e-9) -> bool:
    """Whether ``a = c b`` for one constant c != 0, to ``rtol`` of |a| (the sign is the
    residual's convention: model - measured or measured - model)."""
    a, b = np.asarray(a, dtype=float).ravel(), np.asarray(b, dtype=float).ravel()
    if a.shape != b.shape or not (np.isfinite(a).all() and np.isfinite(b).all()):
        return False
    bb = float(b @ b)
    if bb == 0.0:
        return False
    c = float(a @ b) / bb
    return c != 0 and float(np.linalg.norm(a - c * b)) <= rtol * float(np.linalg.norm(a))


def noise_floor(problem, x: np.ndarray) -> tuple[str, float | None, float | None, float]:
    """(noise_floor, chi²/ν, its expected sd, N_eff) next to ``x`` (module docstring;
    chi² at :func:`chi2_refit`)."""
    first = scaled_residuals(problem, x)
    if first is None or first.size == 0:     # no random error, or none usable (0 or inf)
        n = sum(m.frf.freq_hz.size for m in problem.measured)
        return "unknown", None, None, independent_count(problem, n)
    at = chi2_refit(problem, x)
    r = first if np.array_equal(at, x) else scaled_residuals(problem, at)
    n, p = r.size, len(problem.names)
    n_eff = independent_count(problem, n)
    nu = max(n - p, 1)
    ratio = float(r @ r) / nu
    spread = math.sqrt(2.0 / n_eff) * n / nu
    return ("reached" if ratio <= 1.0 + FLOOR_SIGMAS * spread else "not reached"), ratio, spread, n_eff


def verdict(problem, x: np.ndarray, extra: dict | None = None,
            compared: tuple[float, float] | None = None) -> Verdict:
    """The verdict of a fit of ``problem`` ending at ``x``; ``extra`` is the optimiser's
    (``hits`` and ``starts`` of a multistart search); ``compared`` is (this fit's
    objective, the default strategy's) where the fit was also made by the default."""
    extra = extra or {}
    decrease = optimality(problem, x)
    floor, ratio, spread, n_eff = noise_floor(problem, x)
    hits, starts = extra.get("hits"), extra.get("starts")
    value, default = compared if compared is not None else (None, None)
    return Verdict(bool(decrease <= OPTIMALITY_RTOL), decrease,
                   None if hits is None else int(hits), None if starts is None else int(starts),
                   floor, ratio, spread, n_eff, default, value)

"""The seeds' objective functions, as array functions.

Every objective is defined by a **residual vector** ``r`` (real) and a finishing map
``g``: ``objective = g(sum(r**2))``, with ``g`` the identity (``nie``, ``qe_complex``,
``qe_modulus``) or the square root (``modphase``). The residual form feeds
least squares and the standard errors; :func:`evaluate` gives the value.

Shapes and conventions
----------------------
measured : complex ndarray, shape (n_freq,)
    Measured FRF (apparent mass in kg, transmissibility dimensionless).
model : complex ndarray, shape (n_freq,) or (n_sets, n_freq)
    Model FRF(s) at the same frequencies, same sign convention.
freq_hz : ndarray, shape (n_freq,)
    Strictly increasing frequencies, Hz.
weights : ndarray, shape (n_freq,), optional
    Non-negative per-frequency weights ``w_i``; ``w_i`` multiplies the squared error at
    ``f_i`` (the residual carries ``sqrt(w_i)``). ``None`` is all ones. See
    :func:`random_error_weights` for ``fit.weights: random_error``.

Returned values have shape ``(n_sets,)`` for a 2-D ``model`` and are 0-d (a float)
for a 1-D ``model``.

Formulas (with ``d_i`` the error at ``f_i``, ``w_i`` the weights)
-----------------------------------------------------------------
``nie`` -- normalised integral error, 7-DOF study eq. (25)::

    ∫ w |T_exp − T_mod|² df / ∫ |T_exp|² df            (mode="complex")
    ∫ w (|T_exp| − |T_mod|)² df / ∫ |T_exp|² df        (mode="modulus", default)

  Integrals by the trapezoidal rule on ``freq_hz``; the denominator is unweighted.
  The study does not say whether T is complex; IMU transmissibility is usually fitted
  as modulus, hence the default (seeds/NOTES.md).

``qe_complex`` -- y study eq. (3), squared distance in the complex plane::

    QE = (1/N) Σ w_i [(Re M_sim − Re M_meas)² + (Im M_sim − Im M_meas)²]

``qe_modulus`` -- x study eq. (10), moduli only (phase ignored)::

    QE = (1/N) Σ w_i (|M_sim| − |M_meas|)²

``modphase`` -- Liu & Qiu eq. (1), modulus and phase, weighted::

    E = sqrt( Σ_i w_i [ W_m (|M_mod| − |M_meas|)² + W_p (φ_mod − φ_meas)² ] )

  The phase difference is wrapped to (−π, π] (``angle(M_mod · conj(M_meas))``), in
  radians. The extracted text lost the weights' definition beyond "W_p made the phase
  into a similar level as the modulus"; we take ``W_m = 1`` and, by default,
  ``W_p = mean(|M_meas|²)`` [modulus² / rad²], so a 1 rad phase error costs as much
  as a modulus error equal to the rms measured modulus. Over several quantities
  (Liu & Qiu's sum over j) the squared terms add inside the root: use :func:`total`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from seatfit.errors import FitError
from seatfit.fit.parameters import choice_error

__all__ = [
    "Objective",
    "Target",
    "Total",
    "OBJECTIVES",
    "get",
    "evaluate",
    "residuals",
    "total",
    "total_residuals",
    "default_scale",
    "random_error_weights",
    "trapezoid_weights",
]


# -- input checks -------------------------------------------------------------------
def _check_measured(measured, freq_hz, weights):
    """Validate one target: (measured complex, freq_hz, weights w all ones for None)."""
    measured = np.asarray(measured)
    if measured.ndim != 1 or measured.size < 2:
        raise FitError(f"measured FRF must have shape (n_freq,) with n_freq >= 2, got {measured.shape}")
    n = measured.size
    freq_hz = np.asarray(freq_hz, dtype=float)
    if freq_hz.shape != (n,):
        raise FitError(f"freq_hz must have shape ({n},), got {freq_hz.shape}")
    if not np.all(np.diff(freq_hz) > 0):
        raise FitError("freq_hz must be strictly increasing")
    if weights is None:
        w = np.ones(n)
    else:
        w = np.asarray(weights, dtype=float)
        if w.shape != (n,):
            raise FitError(f"weights must have shape ({n},), got {w.shape}")
        if not np.all(np.isfinite(w)) or np.any(w < 0):
            raise FitError("weights must be finite and non-negative")
    if not np.all(np.isfinite(measured)):
        raise FitError("measured FRF contains NaN or inf; drop those frequencies first")
    return measured.astype(complex), freq_hz, w


def _check_model(model, n: int):
    """Model FRF(s) for a target of n frequencies: ((n_sets, n) complex, was it 1-D)."""
    model = np.asarray(model)
    squeeze = model.ndim == 1
    model2 = np.atleast_2d(model)
    if model2.ndim != 2 or model2.shape[1] != n:
        raise FitError(f"model FRF must have shape ({n},) or (n_sets, {n}), got {model.shape}")
    return model2.astype(complex, copy=False), squeeze


def trapezoid_weights(freq_hz: np.ndarray) -> np.ndarray:
    """Trapezoidal-rule quadrature weights ``q`` with ``∫ y df ≈ Σ q_i y_i``.

    Parameters
    ----------
    freq_hz : ndarray, shape (n,), strictly increasing, n >= 2

    Returns
    -------
    ndarray, shape (n,), Hz
    """
    f = np.asarray(freq_hz, dtype=float)
    df = np.diff(f)
    q = np.zeros_like(f)
    q[:-1] += df / 2
    q[1:] += df / 2
    return q


# -- residual functions --------------------------------------------------------------
# Each objective has a *prepare* function: (measured, freq_hz, w, **options) -> residual,
# where residual(model2d) -> (n_sets, m) real. Everything that depends on the measurement
# alone (validation of the options, moduli, quadrature and phase weights) is done once in
# prepare; the residual does only the per-model arithmetic.
def _p_nie(measured, freq_hz, w, mode="modulus"):
    if mode not in ("modulus", "complex"):
        raise choice_error("objective option mode", mode, ("modulus", "complex"), "mode")
    q = trapezoid_weights(freq_hz)
    denom = float(np.sum(q * np.abs(measured) ** 2))
    if denom <= 0:
        raise FitError("nie: the measured FRF is zero everywhere; the normalisation ∫|T_exp|² df is 0")
    s = np.sqrt(q * w / denom)
    if mode == "modulus":
        return _modulus_residual(measured, s)
    return _complex_residual(measured, s)


def _p_qe_complex(measured, freq_hz, w):
    return _complex_residual(measured, np.sqrt(w / measured.size))


def _p_qe_modulus(measured, freq_hz, w):
    return _modulus_residual(measured, np.sqrt(w / measured.size))


def _p_modphase(measured, freq_hz, w, w_mod=1.0, w_phase=None):
    w_mod = float(w_mod)
    w_phase = float(np.mean(np.abs(measured) ** 2)) if w_phase is None else float(w_phase)
    if not (np.isfinite(w_mod) and w_mod >= 0 and np.isfinite(w_phase) and w_phase >= 0):
        raise FitError(f"modphase: w_mod={w_mod} and w_phase={w_phase} must be finite and >= 0")
    s_mod, s_phase = np.sqrt(w_mod * w), np.sqrt(w_phase * w)
    modulus, conj = np.abs(measured), np.conj(measured)

    def residual(model):
        dmod = np.abs(model) - modulus
        dphase = np.angle(model * conj)
        return np.concatenate([s_mod * dmod, s_phase * dphase], axis=-1)
    return residual


def _complex_residual(measured, s):
    """``s * [Re d, Im d]`` with ``d = model - measured``."""
    def residual(model):
        d = model - measured
        return np.concatenate([s * d.real, s * d.imag], axis=-1)
    return residual


def _modulus_residual(measured, s):
    """``s * (|model| - |measured|)``."""
    modulus = np.abs(measured)

    def residual(model):
        return s * (np.abs(model) - modulus)
    return residual


def _identity(s):
    return s


@dataclass(frozen=True)
class Objective:
    """A named objective: residual function, finishing map and option defaults.

    Attributes
    ----------
    name : str
    prepare : callable
        ``(measured, freq_hz, w, **options) -> residual``, with
        ``residual(model2d) -> (n_sets, m)`` real; checks the options and precomputes
        what depends on the measurement alone.
    finish : callable
        ``sum of squares -> objective value`` (identity or ``np.sqrt``).
    options : dict
        Allowed keyword options and their defaults.
    sum_of_squares : bool
        True when the value itself is ``sum(r**2)`` (so ``s² = SSR/(m − p)`` applies).
    doc : str
        One-line description with the seed equation.
    """

    name: str
    prepare: Callable[..., Callable[[np.ndarray], np.ndarray]]
    finish: Callable[[np.ndarray], np.ndarray]
    options: Mapping[str, object] = field(default_factory=dict)
    sum_of_squares: bool = True
    doc: str = ""

    def check_options(self, options: Mapping[str, object]) -> dict[str, object]:
        """Merge ``options`` over the defaults; an unknown option is a FitError."""
        for k in options:
            if k not in self.options:
                raise choice_error(f"objective {self.name!r} options", k, self.options or ["(none)"], "option")
        return {**self.options, **options}

    def compares_modulus(self, **options) -> bool:
        """True if the objective ignores the phase."""
        if self.name == "nie":
            return self.check_options(options)["mode"] == "modulus"
        return self.name == "qe_modulus"


OBJECTIVES: dict[str, Objective] = {
    "nie": Objective("nie", _p_nie, _identity, {"mode": "modulus"}, True,
                     "normalised integral error, 7-DOF study eq. (25)"),
    "qe_complex": Objective("qe_complex", _p_qe_complex, _identity, {}, True,
                            "complex-plane quadratic error, y study eq. (3)"),
    "qe_modulus": Objective("qe_modulus", _p_qe_modulus, _identity, {}, True,
                            "modulus quadratic error, x study eq. (10)"),
    "modphase": Objective("modphase", _p_modphase, np.sqrt, {"w_mod": 1.0, "w_phase": None}, False,
                          "weighted modulus-and-phase error, Liu & Qiu eq. (1)"),
}


def get(name: str | Objective) -> Objective:
    """Look up an objective by its config name (``fit.objective``)."""
    if isinstance(name, Objective):
        return name
    try:
        return OBJECTIVES[name]
    except (KeyError, TypeError):
        raise choice_error("fit.objective", name, OBJECTIVES, "objective") from None


def residuals(name, measured, model, freq_hz, weights=None, **options) -> np.ndarray:
    """Residual vector(s) ``r`` with ``objective = g(sum(r**2))``.

    Returns
    -------
    ndarray, shape (n_sets, m) or (m,) for a 1-D ``model``; real.
    """
    obj = get(name)
    opts = obj.check_options(options)
    measured, freq_hz, w = _check_measured(measured, freq_hz, weights)
    model2, squeeze = _check_model(model, measured.size)
    r = obj.prepare(measured, freq_hz, w, **opts)(model2)
    return r[0] if squeeze else r


def evaluate(name, measured, model, freq_hz, weights=None, **options) -> np.ndarray:
    """Objective value(s) for one target.

    Parameters
    ----------
    name : str
        ``nie``, ``qe_complex``, ``qe_modulus`` or ``modphase``.
    measured, model, freq_hz, weights
        See the module docstring.
    **options
        Objective options (``mode`` for nie; ``w_mod``, ``w_phase`` for modphase).

    Returns
    -------
    ndarray, shape (n_sets,), or a 0-d array for a 1-D ``model``.
    """
    obj = get(name)
    r = residuals(obj, measured, model, freq_hz, weights, **options)
    return obj.finish(np.sum(r * r, axis=-1))


# -- several targets ------------------------------------------------------------------
@dataclass(frozen=True)
class Target:
    """One measured quantity of one session, as fitted.

    Attributes
    ----------
    measured : complex ndarray, shape (n_freq,)
    freq_hz : ndarray, shape (n_freq,)
    weights : ndarray or None
    scale : float
        Per-target normalisation: the target's sum of squares is divided by it
        (see :func:`default_scale`).
    name : str
        ``"<session>/<quantity>"``, for messages.
    """

    measured: np.ndarray
    freq_hz: np.ndarray
    weights: np.ndarray | None = None
    scale: float = 1.0
    name: str = ""


def default_scale(name: str | Objective, measured: np.ndarray) -> float:
    """Per-target normalisation used when several targets add up.

    ``nie`` is already normalised by ``∫|T_exp|² df`` and ``modphase`` sums its terms
    raw inside the root (Liu & Qiu), so both get 1. ``qe_complex`` and ``qe_modulus``
    get ``mean(|measured|²)``, making each target's QE relative (dimensionless), so an
    apparent mass in kg and a transmissibility can be added.
    """
    obj = get(name)
    if obj.name in ("qe_complex", "qe_modulus"):
        s = float(np.mean(np.abs(np.asarray(measured)) ** 2))
        if s <= 0:
            raise FitError(f"{obj.name}: the measured FRF is zero everywhere; cannot normalise")
        return s
    return 1.0


class Total:
    """The objective over fixed targets, checked and prepared once; called per model.

    ``Total(name, targets, **options)`` validates the targets, their weights and scales
    and the options (a FitError names what is wrong), and precomputes each target's
    residual (see the prepare functions). Then :meth:`residuals` and :meth:`value` take
    only the model responses -- what an optimiser's objective calls do over and over.
    """

    def __init__(self, name, targets: Sequence[Target], **options):
        self.objective = obj = get(name)
        opts = obj.check_options(options)
        if len(targets) == 0:
            raise FitError("fit.targets is empty; name at least one quantity")
        self._parts = []            # (n_freq, residual function, sqrt(scale))
        for t in targets:
            if not (np.isfinite(t.scale) and t.scale > 0):
                raise FitError(f"target {t.name or '?'}: scale={t.scale} must be finite and > 0")
            measured, freq_hz, w = _check_measured(t.measured, t.freq_hz, t.weights)
            self._parts.append((measured.size, obj.prepare(measured, freq_hz, w, **opts),
                                np.sqrt(t.scale)))

    def residuals(self, models: Sequence[np.ndarray]) -> np.ndarray:
        """Concatenated residuals ``r_t / sqrt(scale_t)``: (n_sets, Σ m_t), or (Σ m_t,)
        if every model is 1-D."""
        if len(models) != len(self._parts):
            raise FitError(f"{len(self._parts)} targets but {len(models)} model responses")
        parts = []
        for (n, residual, root), model in zip(self._parts, models):
            model2, squeeze = _check_model(model, n)
            r = residual(model2)
            parts.append((r[0] if squeeze else r) / root)
        if len({p.ndim for p in parts}) != 1 or len({p.shape[:-1] for p in parts}) != 1:
            raise FitError("model responses of the targets must have the same number of parameter sets")
        return np.concatenate(parts, axis=-1)

    def value(self, models: Sequence[np.ndarray]) -> np.ndarray:
        """``g(Σ_t SSR_t / scale_t)``: (n_sets,), or 0-d if every model is 1-D."""
        r = self.residuals(models)
        return self.objective.finish(np.sum(r * r, axis=-1))


def total_residuals(name, targets: Sequence[Target], models: Sequence[np.ndarray], **options) -> np.ndarray:
    """Concatenated residuals ``r_t / sqrt(scale_t)`` over the targets (see :class:`Total`).

    Returns
    -------
    ndarray, shape (n_sets, Σ m_t) (or (Σ m_t,) if every model is 1-D).
    """
    return Total(name, targets, **options).residuals(models)


def total(name, targets: Sequence[Target], models: Sequence[np.ndarray], **options) -> np.ndarray:
    """Objective over several targets: ``g(Σ_t SSR_t / scale_t)`` (see :class:`Total`).

    With one target of scale 1 this equals :func:`evaluate`.
    """
    return Total(name, targets, **options).value(models)


def random_error_weights(random_error: np.ndarray) -> np.ndarray:
    """Weights for ``fit.weights: random_error``: ``w_i = 1/e_i``, scaled to mean 1.

    Parameters
    ----------
    random_error : ndarray, shape (n_freq,)
        Normalised random error of the FRF estimate at each frequency
        (Bendat & Piersol), > 0.

    Returns
    -------
    ndarray, shape (n_freq,)
        ``w_i`` multiplies the squared error at ``f_i``. Scaling to mean 1 keeps the
        objective on the unweighted scale.
    """
    e = np.asarray(random_error, dtype=float)
    if e.ndim != 1 or e.size == 0:
        raise FitError(f"random_error must have shape (n_freq,), got {e.shape}")
    if not np.all(np.isfinite(e)) or np.any(e <= 0):
        raise FitError("fit.weights: random_error needs a finite, positive random error at every frequency")
    w = 1.0 / e
    return w / np.mean(w)

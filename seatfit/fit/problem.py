"""FitProblem: measurements + model + objective -> a batched objective for any optimiser.

The problem knows nothing of the algorithm (pymoo's split): it gives names, bounds, a
start, ``objective(X)`` and ``residuals(X)`` for a batch of parameter sets X of shape
(n_sets, n_vary). One call evaluates the model once for the whole batch (a GA generation
is one batched eigen-decomposition, not 180 calls) on the union of the targets' frequency
grids, and each target takes its own frequencies from it; with softening elements, once
per session and grid (each is linearised at its own input level). With
``expected_windows`` the Welch estimates are compared with what the estimator expects of
the model (its blurring by the window, :mod:`..spectral.resolution`), not with the model.
"""

from __future__ import annotations

import collections
import functools
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping, Sequence

import numpy as np

from ..config import LINEARISATIONS
from ..errors import FitError
from ..models.nonlinear import envelope_sets, equivalent_parameters, softening_elements
from ..spectral.frf import FRF
from ..spectral.resolution import FIT_STEP_LINES, expected_estimate, folded_grid, unfolded
from . import objectives
from .parameters import Parameter, ParameterSet, choice_error

MEMO = 4             # parameter batches whose responses a problem keeps (responses)


@dataclass(frozen=True)
class Channels:
    """How a measured quantity is formed from log channels (the config's quantity).

    ``input`` is the acceleration in the denominator, ``output`` the force (apparent
    mass, plate-corrected: ``(F - m_p a) / a``) or the response acceleration
    (transmissibility). A model's ``channel_delays`` act on a quantity through these
    (:meth:`skewed`).
    """

    kind: str                       # apparent_mass | transmissibility
    input: str
    output: str
    plate_mass_kg: float = 0.0

    def skewed(self, H: np.ndarray, freq_hz: np.ndarray, tau_in, tau_out) -> np.ndarray:
        """The quantity formed from channels that lag the true signals by ``tau_in`` and
        ``tau_out`` (s; channel(t) = true(t - tau), so X_channel = X exp(-j w tau)):

            (H + m_p) exp(-j w (tau_out - tau_in)) - m_p

        with ``m_p`` the plate mass of an apparent mass (0 for a transmissibility).
        ``H`` is (n_sets, n_freq), the taus scalars or (n_sets,)."""
        m = self.plate_mass_kg if self.kind == "apparent_mass" else 0.0
        tau = np.reshape(np.asarray(tau_out, float) - np.asarray(tau_in, float), (-1, 1))
        return (H + m) * np.exp(-2j * np.pi * freq_hz[None, :] * tau) - m


@dataclass(frozen=True)
class Measured:
    """One fitted target: a session's quantity and the model output it is compared with.

    ``channels``: how the quantity is formed from log channels (needed only by a model
    with channel delays)."""

    session: str
    quantity: str
    output: str
    frf: FRF            # the measurement, already cut to the fit band
    channels: Channels | None = None

    @property
    def label(self) -> str:
        return f"{self.session}/{self.quantity}"


def parameter_set(model, fixed=None, bounds=None, initial=None) -> ParameterSet:
    """The model's parameters, then the config's model.initial, model.bounds, model.fixed.

    Nothing is repaired: a start outside its bounds or reversed bounds is a FitError.
    """
    initial = dict(initial or {})
    for name in initial:
        if name not in model.param_names:
            raise choice_error("model.initial", name, model.param_names, "parameter")
    spec = model.spec.parameters
    ps = ParameterSet(
        Parameter(n, initial.get(n, spec[n].value), spec[n].bounds[0], spec[n].bounds[1],
                  vary=spec[n].vary, units=spec[n].units,
                  key=f"model.initial.{n}" if n in initial else f"model {model.name}: {n}")
        for n in model.param_names)
    return ps.apply_config(fixed=fixed, bounds=bounds)


def _weights(kind: str, frf: FRF, where: str = "") -> np.ndarray | None:
    """Per-frequency weights of a target (see FitProblem)."""
    if kind == "none":
        return None
    if kind not in ("random_error", "inverse_variance"):
        raise FitError(f"fit.weights: {kind!r} is not one of none, random_error, inverse_variance")
    if frf.random_error is None:
        raise FitError(f"fit.weights: {kind} needs a random error, and {where or 'a target'} "
                       "has none (an FRF imported without random_error or n_avg); use "
                       "weights: none, or give its file a random error")
    if kind == "random_error":
        return objectives.random_error_weights(frf.random_error)
    w = 1.0 / (frf.random_error * np.abs(frf.H)) ** 2
    if not np.all(np.isfinite(w)):
        raise FitError("fit.weights: inverse_variance needs a finite random error and a "
                       "non-zero response at every frequency")
    return w        # not normalised: QE is then chi-square / N, the same sum in every target


def resolve_output(model, quantity: str, kind: str, output: str | None) -> str:
    """The model output a quantity is compared with (one of the quantity's kind)."""
    if output is not None:
        if output not in model.output_names:
            raise FitError(f"fit.targets: model {model.name} has no output '{output}'; "
                           f"its outputs: {', '.join(model.output_names)}")
        if model.output_kind(output) != kind:
            raise FitError(f"fit.targets: quantity '{quantity}' is a {kind} but output "
                           f"'{output}' of model {model.name} is a {model.output_kind(output)}")
        return output
    same = [o for o in model.output_names if model.output_kind(o) == kind]
    if len(same) == 1:
        return same[0]
    if quantity in same:
        return quantity
    if not same:
        raise FitError(f"fit.targets: model {model.name} has no {kind} output for quantity "
                       f"'{quantity}'; its outputs: {', '.join(model.output_names)}")
    raise FitError(f"fit.targets: quantity '{quantity}' ({kind}) matches several outputs of "
                   f"model {model.name}: {', '.join(same)}; name one with "
                   f"{{quantity: {quantity}, output: {same[-1]}}}")


def _evaluation_groups(measured: Sequence[Measured], softening: bool,
                       windows: Mapping[str, str]
                       ) -> list[tuple[np.ndarray, list[tuple[int, np.ndarray | None]]]]:
    """Targets that share one model evaluation: [(frequencies, [(target, take)])].

    ``take`` indexes the target's frequencies in the group's (None: the same grid). With
    softening elements the model parameters depend on a target's session and grid
    (:meth:`FitProblem.session_frf`), so each (session, grid) is a group of its own.
    With ``windows`` (FitProblem's ``expected_windows``) a group holds the targets of one
    grid and one window (or none), since the window's blurring is taken over each
    target's own lines. Otherwise one group holds every target on the union of the grids.
    """
    groups: dict[tuple, list[int]] = {}
    for i, m in enumerate(measured):
        grid = np.ascontiguousarray(m.frf.freq_hz).tobytes()
        key = ((grid, m.session) if softening else ()) + (
            (grid, windows.get(m.quantity)) if windows else ())
        groups.setdefault(key, []).append(i)
    out = []
    for indices in groups.values():
        grids = [measured[i].frf.freq_hz for i in indices]
        if all(np.array_equal(g, grids[0]) for g in grids):
            out.append((grids[0], [(i, None) for i in indices]))
            continue
        freq = np.unique(np.concatenate(grids))
        out.append((freq, [(i, np.searchsorted(freq, g)) for i, g in zip(indices, grids)]))
    return out


def _skews(model, measured: Sequence[Measured]) -> dict[int, tuple[int | None, int | None]]:
    """{target: (column of its input channel's delay, of its output channel's)} for the
    targets a model's ``channel_delays`` act on; a delay on a channel that no fitted
    quantity uses is a FitError naming the outputs and the channels."""
    delays = dict(getattr(model.spec, "channel_delays", None) or {})
    if not delays:
        return {}
    used = list(dict.fromkeys(c for m in measured if m.channels is not None
                              for c in (m.channels.input, m.channels.output)))
    for channel in delays:
        if channel not in used:
            raise FitError(
                f"effect delay: at={channel!r} is neither an output of model {model.name} "
                f"(outputs: {', '.join(model.output_names)}) nor a channel of the fitted "
                f"quantities (channels: {', '.join(used) or 'none known'})")
    column = {c: model.param_names.index(p) for c, p in delays.items()}
    out = {}
    for i, m in enumerate(measured):
        if m.channels is not None:
            cols = (column.get(m.channels.input), column.get(m.channels.output))
            if cols != (None, None):
                out[i] = cols
    return out


class FitProblem:
    """Measured targets + a LinearModel + an objective (see module docstring).

    Parameters
    ----------
    model : LinearModel
    parameters : ParameterSet over the model's parameters (vary flags, bounds, values).
    measured : the targets; their residuals add up with a per-target normalisation.
    objective : name in ``objectives.OBJECTIVES``; ``objective_options`` go to it.
    weights : "none", "random_error" (each frequency weighted by the inverse of the
        measurement's normalised random error e) or "inverse_variance" (by 1/(e |H|)^2,
        not normalised: with a QE objective each target's term is its chi-square / N, so
        over targets of equal N the fit is the chi-square fit; the diagnose stage's
        scoring).
    linearisation : how softening springs (``kn``) are evaluated at each session's input
        level: "gaussian" (statistical linearisation, ``equivalent_parameters``) or
        "envelope" (``envelope_sets``: a weighted sum over the response envelope, 8 more
        model evaluations per parameter set, about 1.14x the call; closer at strong
        softening).
    expected_windows : {quantity: window as scipy names it} of the targets estimated by
        Welch's method: for those the model's expected Welch estimate with that window is
        compared with the estimate, at every evaluation (Bendat & Piersol 8.5.1; the exact
        footing of ``diagnose.exact``); the others, and every target where it is empty
        (the default), are compared with the model's FRF. The sign convention is the
        model's; a channel skew is applied after the window.

    A problem does not change after construction (targets a tuple, options read-only),
    so what its first evaluation prepares (``_prepared``) stays valid.
    """

    def __init__(self, model, parameters: ParameterSet, measured: Sequence[Measured],
                 objective: str, objective_options: dict | None = None, weights: str = "none",
                 *, linearisation: str = "gaussian",
                 expected_windows: Mapping[str, str] | None = None):
        if not measured:
            raise FitError("fit.targets: nothing to fit; name at least one quantity")
        if linearisation not in LINEARISATIONS:
            raise FitError(f"model.linearisation: {linearisation!r} is not one of "
                           f"{', '.join(LINEARISATIONS)}")
        self.linearisation = linearisation
        self.expected_windows = MappingProxyType(dict(expected_windows or {}))
        objectives.get(objective)                   # unknown names: a one-line error
        self.model = model
        self.parameters = parameters
        self.measured = tuple(measured)
        self.objective_name = objective
        self.objective_options = MappingProxyType(dict(objective_options or {}))
        self.weights = weights
        # inverse-variance weights make each term dimensionless already (in random
        # errors): the targets then add as one chi-square, unscaled
        several = len(measured) > 1 and weights != "inverse_variance"
        self.targets = tuple(objectives.Target(
            m.frf.H, m.frf.freq_hz, _weights(weights, m.frf, f"{m.quantity} of {m.session}"),
            objectives.default_scale(objective, m.frf.H) if several else 1.0, m.label)
            for m in measured)
        # softening elements are linearised at each session's own input level
        self.softening = softening_elements(model)
        # the model is evaluated once on the union of the targets' grids (with expected
        # windows, once per grid and window)
        self._groups = _evaluation_groups(self.measured, bool(self.softening),
                                          self.expected_windows)
        self._columns = [model.param_names.index(n) for n in parameters]
        self.skews = _skews(model, self.measured)   # {target: channel delay columns}
        self.n_eval = 0                             # model evaluations (parameter sets)
        self._memo: collections.deque = collections.deque(maxlen=MEMO)

    @functools.cached_property
    def _prepared(self) -> tuple[objectives.Total, list]:
        """The objective over the targets and one FRF evaluator per evaluation group, each
        checked once (targets, weights, options; frequencies, outputs) and then reused by
        every call. Made at the first evaluation, not in __init__: a session whose data
        are bad fails its own fit, as before, not the planning of every fit."""
        total = objectives.Total(self.objective_name, self.targets, **self.objective_options)
        evaluators = [self._evaluator(freq, sorted({self.measured[i].output
                                                    for i, _ in members}),
                                      self.expected_windows.get(
                                          self.measured[members[0][0]].quantity))
                      for freq, members in self._groups]
        return total, evaluators

    def _evaluator(self, freq: np.ndarray, outputs: list[str], window: str | None):
        """The model's FRFs at ``freq`` for a parameter batch; with a ``window``, what a
        Welch estimate with that window expects of them at those lines
        (:mod:`..spectral.resolution`), from one evaluation on the window's dense grid
        (``FIT_STEP_LINES``: 33 points a line, that many times the cost)."""
        if window is None:
            return self.model.evaluator(freq, outputs, singular="nan")
        step = FIT_STEP_LINES
        folded, below = folded_grid(freq, window, step)
        evaluate = self.model.evaluator(folded, outputs, singular="nan")
        return lambda P: {k: expected_estimate(unfolded(H, below), freq.size, window, step)
                          for k, H in evaluate(P).items()}

    # the optimiser's view ------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        return self.parameters.names

    @property
    def lower(self) -> np.ndarray:
        return self.parameters.lower

    @property
    def upper(self) -> np.ndarray:
        return self.parameters.upper

    @property
    def x0(self) -> np.ndarray:
        return self.parameters.x0

    def model_params(self, X: np.ndarray) -> np.ndarray:
        """Varying values (n_sets, n_vary) -> all model parameters (n_sets, n_par)."""
        _, P = self.parameters.full_matrix(X)
        out = np.empty_like(P)
        out[:, self._columns] = P
        return out

    def session_frf(self, evaluate, P: np.ndarray, target: int) -> dict[str, np.ndarray]:
        """FRFs (n_sets, n_freq) of a target's group for parameter sets P, its softening
        springs linearised at the input level of the target's session."""
        if not self.softening:
            return evaluate(P)
        frf = self.measured[target].frf
        if self.linearisation == "gaussian":
            return evaluate(equivalent_parameters(self.model, P, frf.freq_hz, frf.input_psd,
                                                  self.softening))
        sets, w = envelope_sets(self.model, P, frf.freq_hz, frf.input_psd, self.softening)
        out = evaluate(sets.reshape(-1, sets.shape[-1]))
        return {k: np.einsum("snf,n->sf", H.reshape(*sets.shape[:2], -1), w)
                for k, H in out.items()}

    def responses(self, X: np.ndarray) -> list[np.ndarray]:
        """Model FRFs of every target, each (n_sets, n_freq), read-only.

        The responses of the last ``MEMO`` parameter batches are kept: an optimiser asks
        again for a point it has just evaluated (the gradient method's trace after its
        Jacobian, a fit's final value), a quarter of a diagnosis's evaluations. A repeat
        is the same bits, since the problem does not change."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        key = (X.shape, X.tobytes())
        for seen, out in self._memo:
            if seen == key:
                return list(out)
        out = self._evaluate(X)
        for H in out:
            H.flags.writeable = False           # shared with the memo
        self._memo.append((key, out))
        return list(out)

    def _evaluate(self, X: np.ndarray) -> list[np.ndarray]:
        """:meth:`responses` computed: each target's model FRF (n_sets, n_freq)."""
        P = self.model_params(X)
        self.n_eval += len(X)
        out: list[np.ndarray | None] = [None] * len(self.measured)
        for (_, members), evaluate in zip(self._groups, self._prepared[1]):
            frf = self.session_frf(evaluate, P, members[0][0])
            for i, take in members:
                H = frf[self.measured[i].output]
                out[i] = H if take is None else H[:, take]
        for i, (col_in, col_out) in self.skews.items():
            m = self.measured[i]
            out[i] = m.channels.skewed(out[i], m.frf.freq_hz,
                                       0.0 if col_in is None else P[:, col_in],
                                       0.0 if col_out is None else P[:, col_out])
        return out

    def objective(self, X: np.ndarray) -> np.ndarray:
        value = self._prepared[0].value(self.responses(X))
        return np.where(np.isfinite(value), value, np.inf)

    def residuals(self, X: np.ndarray) -> np.ndarray:
        return self._prepared[0].residuals(self.responses(X))

"""Amplitude-dependent elements: the quadratic softening spring and its linearisation.

A translational ``spring_damper`` with ``kn`` (N/m^2) has the force of Liu & Qiu's eq. (2)
(plus its damper)::

    T = k delta - kn delta |delta| + c delta'        (tension, N; delta the stretch, m)

``kn > 0`` softens, ``kn < 0`` hardens. The frequency-domain engine uses the stiffness at
``delta = 0`` (``k``); the time-domain simulator (:mod:`seatfit.simulate`) integrates the
full force. For a Gaussian stretch of standard deviation ``sigma`` statistical
linearisation gives the equivalent stiffness ``k - 2 sqrt(2/pi) kn sigma``
(:func:`equivalent_stiffness`).

In the frequency domain (fits), ``sigma`` depends on ``k_eq`` itself, so the two are
iterated to consistency against each session's own input spectrum
(:func:`equivalent_parameters`)::

    sigma^2 = integral |H_d(f; k_eq)|^2 S_aa(f) df

with ``H_d`` the element's stretch per base acceleration (a ``deflection`` output) and
``S_aa`` the one-sided PSD of the base acceleration, (m/s^2)^2/Hz. One k_eq per spring
keeps the apparent-mass peak as sharp as a linear model's; :func:`envelope_sets` spreads
the stiffness over the response envelope (same mean), which broadens it as the nonlinear
body does at strong softening.

:func:`nonlinear_terms` finds, for every element with ``kn``, its linearised stretch
``delta = g . q + g_u u`` and how its force enters each output, from the model engine
itself: a probe spring of unit stiffness is added in parallel to the element, and the
derivatives of ``K``, ``b_k`` and the output terms with respect to it are exactly
``g g^T``, ``-g_u g`` and the element's share of each output.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.special import roots_genlaguerre

from seatfit.errors import ModelError
from seatfit.models.spec import ModelSpec

SQRT_8_OVER_PI = float(np.sqrt(8.0 / np.pi))      # 2 sqrt(2/pi) = E|x|^3 / sigma^3


def softening_force(delta, k, kn):
    """Spring force ``k delta - kn delta |delta|`` (N) of a stretch ``delta`` (m)."""
    delta = np.asarray(delta, dtype=float)
    return k * delta - kn * delta * np.abs(delta)


def equivalent_stiffness(k, kn, sigma_m):
    """Statistically linearised stiffness (N/m) for a zero-mean Gaussian stretch.

    ``E[T delta] / E[delta^2] = k - 2 sqrt(2/pi) kn sigma`` for ``T = k delta - kn delta
    |delta|`` and ``delta ~ N(0, sigma^2)``.
    """
    return k - SQRT_8_OVER_PI * kn * np.asarray(sigma_m, dtype=float)


@dataclass(frozen=True)
class NonlinearTerms:
    """Where the nonlinear parts of the springs with ``kn`` enter a linearised model.

    Attributes
    ----------
    keys : element keys, one per nonlinear element (J of them).
    k0 : (J,) linear stiffness at zero stretch, N/m.
    kn : (J,) quadratic coefficients, N/m^2.
    g : (J, n) stretch per unit coordinate, ``delta = g . q + g_u u``.
    g_u : (J,) stretch per unit base displacement.
    output_share : output name -> (J,) factor ``s_j``: the output holds ``s_j T_j`` for the
        element's tension ``T_j`` (force outputs passing through the element; zero for
        accelerations and for forces found from the momentum balance).
    """

    keys: tuple[str, ...]
    k0: np.ndarray
    kn: np.ndarray
    g: np.ndarray
    g_u: np.ndarray
    output_share: dict[str, np.ndarray]

    @property
    def count(self) -> int:
        return len(self.keys)

    def stretch(self, q: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Stretches (J, N) of coordinates ``q`` (n, N) and base displacement ``u`` (N,)."""
        return self.g @ q + self.g_u[:, None] * u[None, :]


def _value(spec: ModelSpec, ref: str | None, values: dict[str, float]) -> float:
    if ref is None:
        return 0.0
    if ref in values:
        return float(values[ref])
    if ref in spec.parameters:
        return float(spec.parameters[ref].value)
    try:
        return float(ref)
    except ValueError:
        raise ModelError(f"{spec.where}: cannot evaluate {ref!r}") from None


def nonlinear_terms(spec: ModelSpec, values: dict[str, float] | None = None,
                    outputs: Sequence[str] | None = None) -> NonlinearTerms:
    """The stretch vectors and output shares of every element with ``kn`` in ``spec``.

    Parameters
    ----------
    spec : the model.
    values : parameter values (name -> value); missing names take the spec's defaults.
    outputs : output names whose element shares are wanted (default all).
    """
    from seatfit.models.mechanism import build   # below the spec in the house

    values = dict(values or {})
    names = list(spec.outputs if outputs is None else outputs)
    chosen = [e for e in spec.elements if e.kn is not None]
    n = len(spec.coordinates)
    if not chosen:
        return NonlinearTerms((), np.zeros(0), np.zeros(0), np.zeros((0, n)), np.zeros(0),
                              {o: np.zeros(0) for o in names})
    taken = set(spec.parameters) | {e.key for e in spec.elements}
    probes, elements, params = [], [], {}
    for i, e in enumerate(chosen):
        probe = f"kn_probe_{i}"
        while probe in taken:
            probe += "_"
        probes.append(probe)
        entry = {"type": "spring_damper", "name": probe, "between": list(e.between),
                 "k": probe}
        if e.direction is not None:
            entry["direction"] = list(e.direction)
        elements.append(entry)
        params[probe] = {"value": 0.0, "bounds": [0.0, 1.0], "units": "N/m"}
    new_outputs = {}
    for name in names:
        o = spec.outputs[name]
        if o.elements:
            extra = [p for e, p in zip(chosen, probes) if e.key in o.elements]
            if extra:
                entry = {k: (list(v) if isinstance(v, tuple) else v)
                         for k, v in vars(o).items() if k != "name" and v is not None}
                entry["elements"] = list(o.elements) + extra
                new_outputs[name] = entry
    probed = spec.extend(elements=elements, parameters=params, outputs=new_outputs or None)
    model = build(probed)
    base = np.array([0.0 if p in probes else _value(probed, p, values)
                     for p in model.param_names])
    sets = np.repeat(base[None, :], len(chosen) + 1, axis=0)
    for i, p in enumerate(probes):
        sets[i + 1, model.param_names.index(p)] = 1.0
    asm = model.assemble(sets, names)
    g = np.zeros((len(chosen), n))
    g_u = np.zeros(len(chosen))
    for i, e in enumerate(chosen):
        dk = asm.K[i + 1] - asm.K[0]              # = g g^T
        dbk = asm.b_k[i + 1] - asm.b_k[0]         # = -g_u g
        j = int(np.argmax(np.abs(np.diag(dk))))
        if dk[j, j] <= 0:
            raise ModelError(f"{spec.where}: element {e.key!r} with kn does not stretch with "
                             "any coordinate")
        g[i] = dk[j] / np.sqrt(dk[j, j])         # sign is free: the force law is odd
        g_u[i] = -float(dbk @ g[i]) / float(g[i] @ g[i])
    share = {}
    for name in names:
        s = np.zeros(len(chosen))
        for i in range(len(chosen)):
            num0, _ = asm.outputs[name]
            for p, c, d in num0:
                if p != -2:
                    continue
                dc, dd = c[i + 1] - c[0], d[i + 1] - d[0]
                if np.any(dc != 0) or dd != 0:
                    if g[i] @ g[i] > 0:
                        s[i] += float(dc @ g[i]) / float(g[i] @ g[i])
                    else:
                        s[i] += float(dd) / g_u[i]
        share[name] = s
    k0 = np.array([_value(spec, e.k, values) for e in chosen])
    kn = np.array([_value(spec, e.kn, values) for e in chosen])
    return NonlinearTerms(tuple(e.key for e in chosen), k0, kn, g, g_u, share)


# -- frequency domain: statistical linearisation against a session's input spectrum ------

K_FLOOR = 0.05          # k_eq never falls below 5 % of k0 (the fit's bounds should keep it far)


@dataclass(frozen=True)
class Softening:
    """A softening element of a model: parameter columns and its deflection output."""

    element: str
    k_col: int
    kn_col: int
    output: str


def softening_elements(model) -> list[Softening]:
    """The model's elements with a ``kn``; each needs a deflection output across it."""
    out = []
    for e in model.spec.elements:
        if e.kn is None:
            continue
        stretch = [o.name for o in model.spec.outputs.values()
                   if o.kind == "deflection" and o.across == e.key]
        if not stretch:
            raise ModelError(f"model {model.name}: element {e.key} has kn but no deflection "
                             f"output across it; add {{kind: deflection, across: {e.key}}}")
        out.append(Softening(e.key, model.param_names.index(e.k),
                             model.param_names.index(e.kn), stretch[0]))
    return out


def stretch_rms(model, P: np.ndarray, freq_hz: np.ndarray, input_psd: np.ndarray,
                output: str | Sequence[str], singular: str = "raise") -> np.ndarray:
    """rms stretch (m) of elements for each parameter set, from one FRF evaluation.

    ``output``: a deflection output name, giving (n_sets,), or a list of them, giving
    (n_sets, len(output)). ``singular="nan"``: a set whose dynamic stiffness is singular
    gets NaN (``P`` then an (n_sets, n_par) array) instead of raising a ModelError.
    """
    names = [output] if isinstance(output, str) else list(output)
    if singular == "nan":
        H = model.evaluator(freq_hz, names, singular="nan")(np.atleast_2d(np.asarray(P, float)))
    else:
        H = model.frf(freq_hz, P, outputs=names)
    rms = np.stack([np.sqrt(np.trapezoid(np.abs(np.atleast_2d(H[n])) ** 2 * input_psd[None, :],
                                         freq_hz, axis=-1)) for n in names], axis=-1)
    return rms[:, 0] if isinstance(output, str) else rms


ANDERSON_DEPTH = 3      # past steps the fixed-point iteration extrapolates from


def equivalent_parameters(model, P: np.ndarray, freq_hz: np.ndarray, input_psd: np.ndarray,
                          softening: list[Softening], iterations: int = 30,
                          rtol: float = 1e-6) -> np.ndarray:
    """Parameters with each softening stiffness replaced by its k_eq at this input level.

    The fixed point ``x = g(x)`` of ``g(x) = k_eq(sigma(x k0)) / k0`` (``x = k / k0``, all
    springs of a set at once, one FRF evaluation per step), found by Anderson
    acceleration: each step extrapolates from the last ANDERSON_DEPTH steps (a small least
    squares per set), the first is a half step. It stops when no spring's ``g(x) - x``
    exceeds ``rtol``; on the 8-DOF model in 4-7 steps, where the damped iteration
    ``x <- (x + g(x)) / 2`` took about 20 and stopped 1e-6 short.

    Parameters
    ----------
    model : LinearModel.
    P : (n_sets, n_par) parameters, k columns holding k0.
    freq_hz, input_psd : the session's base-acceleration PSD (one-sided).
    softening : from :func:`softening_elements`.
    """
    P = np.array(P, dtype=float, copy=True)
    if not softening:
        return P
    if input_psd is None:
        raise ModelError(f"model {model.name}: softening needs the input spectrum of each "
                         "session; re-run 'seatfit estimate' (older stores lack it)")
    k_cols = [s.k_col for s in softening]
    k0, kn = P[:, k_cols].copy(), P[:, [s.kn_col for s in softening]]
    outputs = [s.output for s in softening]
    x = np.ones_like(k0)
    xs, gs = [], []                                   # the last steps' x and g(x)
    for _ in range(iterations):
        P[:, k_cols] = x * k0
        sigma = stretch_rms(model, P, freq_hz, input_psd, outputs, singular="nan")
        # a set that is singular at these stiffnesses stays there (its response is NaN,
        # as the fit's evaluator gives it): one such set in a batch must not fail the others
        singular = ~np.isfinite(sigma).all(axis=1)
        k_eq = np.maximum(equivalent_stiffness(k0, kn, np.where(singular[:, None], 0.0, sigma)),
                          K_FLOOR * k0)
        # a spring with k0 = 0 (at its lower bound) stays at zero whatever x is
        g = np.divide(k_eq, k0, out=np.ones_like(k0), where=k0 > 0)
        g[singular] = x[singular]
        if np.max(np.abs(g - x)) < rtol:
            break
        xs, gs = (xs + [x])[-ANDERSON_DEPTH - 1:], (gs + [g])[-ANDERSON_DEPTH - 1:]
        x = _anderson_step(np.stack(xs, -1), np.stack(gs, -1))
    else:
        x = g
    P[:, k_cols] = x * k0
    return P


def _anderson_step(X: np.ndarray, G: np.ndarray) -> np.ndarray:
    """Next x from past iterates X and their images G, each (n_sets, J, m)."""
    if X.shape[-1] == 1:
        return np.maximum(0.5 * (X[..., 0] + G[..., 0]), K_FLOOR)
    R = G - X                                         # residuals
    dR, dG = np.diff(R, axis=-1), np.diff(G, axis=-1)
    # gamma = argmin |R_last - dR gamma| per set (normal equations, lightly regularised)
    A = np.einsum("sjk,sjl->skl", dR, dR)
    ridge = 1e-12 * np.trace(A, axis1=1, axis2=2) + 1e-300        # > 0 when dR = 0
    A += ridge[:, None, None] * np.eye(A.shape[-1])
    gamma = np.linalg.solve(A, np.einsum("sjk,sj->sk", dR, R[..., -1])[..., None])[..., 0]
    return np.maximum(G[..., -1] - np.einsum("sjk,sk->sj", dG, gamma), K_FLOOR)


# -- frequency domain: random-amplitude (envelope) linearisation -------------------------

ENVELOPE_NODES = 8      # quadrature nodes over the envelope; 6 already agree to 1e-4 (8-DOF)


def envelope_weights(nodes: int = ENVELOPE_NODES) -> tuple[np.ndarray, np.ndarray]:
    """Normalised envelope amplitudes ``a_i`` and weights ``w_i`` of the envelope mixture.

    ``u = A^2 / (2 sigma^2)`` of a narrow-band Gaussian stretch's envelope ``A`` is
    exponential; weighted by the input power, which grows as ``A^2`` (see
    :func:`envelope_sets`), it is Gamma(2), integrated here by Gauss-Laguerre (alpha = 1).
    ``a_i = sqrt(u_i) / sum_j w_j sqrt(u_j)``, so that ``sum w_i a_i = 1`` exactly.
    """
    a, w = _envelope_nodes(int(nodes))
    return a.copy(), w.copy()


@functools.lru_cache(maxsize=8)
def _envelope_nodes(nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """The quadrature of envelope_weights, worked out once (about 0.1 ms) per node count."""
    u, w = roots_genlaguerre(nodes, 1.0)
    w = w / w.sum()
    a = np.sqrt(u)
    return a / float(w @ a), w


def envelope_sets(model, P: np.ndarray, freq_hz: np.ndarray, input_psd: np.ndarray,
                  softening: list[Softening], nodes: int = ENVELOPE_NODES
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Parameter sets and weights whose weighted FRF is the envelope-linearised model.

    Statistical linearisation (:func:`equivalent_parameters`) gives one stiffness per
    spring, so its apparent-mass peak is as sharp as a linear model's. Here the nonlinear
    body under random vibration is treated as a linear system whose stiffness follows the
    envelope ``A`` of the response (assumed slowly varying): the describing function of
    eq. (2) is ``k(A) = k0 - (8 / 3 pi) kn A``. An H1 (CSD) estimate averages
    ``H(f; k(A))`` over time weighted by the input power at each moment, and near the
    resonance that power grows as ``A^2``. With the Rayleigh envelope of a Gaussian stretch
    this weighting gives the mean stiffness ``k0 - 2 sqrt(2/pi) kn sigma``: statistical
    linearisation's k_eq, exactly (before the K_FLOOR clip). So the mixture keeps k_eq on
    average and adds the spread that broadens and lowers the peak::

        H(f) = sum_i w_i H(f; k_i),   k_i = k0 - (k0 - k_eq) a_i    (a_i, w_i: envelope_weights)

    All springs share one normalised envelope (one mode dominates their stretches near the
    principal resonance); sigma and k_eq are those of :func:`equivalent_parameters`. This
    is a refinement beyond Liu & Qiu (who integrated eq. 2 in time). On the 8-DOF
    model at 0.45 x Table 4's kn and 1.0 m/s^2 it is within 3.3 % of time domain + CSD
    (16 records pooled) where statistical linearisation is 6.5 % off at the peak; at 0.25
    and 0.5 m/s^2 both are within 1.3 % (``tests/test_8dof_nonlinear.py``).

    Parameters
    ----------
    model, P, freq_hz, input_psd, softening : as :func:`equivalent_parameters` (k columns
        of ``P`` hold k0).
    nodes : quadrature nodes over the envelope.

    Returns
    -------
    sets : (n_sets, nodes, n_par) parameters, the softening k columns at ``k_i``.
    weights : (nodes,) summing to 1.
    """
    P = np.atleast_2d(np.asarray(P, dtype=float))
    a, w = envelope_weights(nodes)
    sets = np.repeat(P[:, None, :], len(a), axis=1)
    if softening:
        P_eq = equivalent_parameters(model, P, freq_hz, input_psd, softening)
        for s in softening:
            k0 = P[:, s.k_col, None]
            drop = k0 - P_eq[:, s.k_col, None]                 # k0 - k_eq
            sets[:, :, s.k_col] = np.maximum(k0 - drop * a[None, :], K_FLOOR * k0)
    return sets, w

"""Time-domain response of a model (catalog name, path or spec) to a base motion.

The linearised equations ``M q'' + C q' + K q = b_c u' + b_k u`` (from the model
engine, never typed in) become ``x' = A x + B w`` with ``x = [q, q']`` and inputs
``w = [u, u', phi_1..phi_J]``; the record is computed exactly for inputs that are linear
between samples (:mod:`seatfit.simulate.state_space`).

Springs with ``kn`` (the quadratic softening of Liu & Qiu, eq. 2: tension
``k d - kn d|d| + c d'``) add the generalised force ``-sum_j (T_j - k_j' d_j) g_j`` to a
linear system whose stiffness ``k_j'`` is the statistically linearised one. Two fixed-step
schemes integrate it:

* ``"relaxation"`` (default): the residual forces ``phi_j = -(T_j - k_j' d_j)`` are inputs
  of the exactly discretised linear system, held linear between samples, and the whole
  record is iterated to a fixed point (waveform relaxation with Anderson mixing), starting
  from the response of the statistically linearised system. Every iteration is one
  vectorised linear simulation of the residual forces alone (the response to the base
  motion is computed once); no Python loop over samples. The result is the fixed-step
  collocation solution: second order in the step. It does not depend on the start or the
  mixing, only on ``k'``; ``tol`` bounds how far from it the record stops.
* ``"rk4"``: the classical 4th-order Runge-Kutta method at the sample step, as the
  Liu & Qiu study solved its model (base inputs linear between samples); a Python loop.

Outputs are what the instruments see: for a transmissibility output the absolute
acceleration of its body or point (m/s^2; rad/s^2 for a rotation), for an apparent mass
the force through the interface (N), i.e. the numerators of the model's FRFs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from seatfit.models.mechanism import build
from seatfit.models.nonlinear import NonlinearTerms, equivalent_stiffness, nonlinear_terms
from seatfit.models.spec import ModelSpec, load_model
from seatfit.simulate.signals import BaseMotion, SimulationError
from seatfit.simulate.state_space import DiscreteLTI

METHODS = ("auto", "relaxation", "rk4")


@dataclass(frozen=True)
class Response:
    """A simulated record.

    Attributes
    ----------
    fs : sampling rate, Hz.
    base : the base motion that drove it.
    outputs : output name -> signal (m/s^2 for transmissibility outputs, N for apparent
        mass outputs).
    units : output name -> units of the signal.
    stretch : key of each element with ``kn`` -> its stretch, m.
    iterations : fixed-point iterations used (0 for a linear model or RK4).
    """

    fs: float
    base: BaseMotion
    outputs: dict[str, np.ndarray]
    units: dict[str, str]
    stretch: dict[str, np.ndarray] = field(default_factory=dict)
    iterations: int = 0

    @property
    def t(self) -> np.ndarray:
        return self.base.t


class _System:
    """The model's matrices and output terms for one parameter set."""

    def __init__(self, spec: ModelSpec, outputs: Sequence[str]):
        self.spec = spec
        model = build(spec)
        self.kinds = {o: model.output_kind(o) for o in outputs}
        self.units = {o: ("N" if self.kinds[o] == "apparent_mass" else
                          "rad/s^2" if spec.outputs[o].direction == "rotation" else "m/s^2")
                      for o in outputs}
        asm = model.assemble(model.defaults[None, :], list(outputs))
        self.m, self.c, self.k = asm.M[0], asm.C[0], asm.K[0]
        self.b_k, self.b_c = asm.b_k[0], asm.b_c[0]
        self.terms = {o: [(p, c[0], float(d[0])) for p, c, d in asm.outputs[o][0]]
                      for o in outputs}
        n = self.m.shape[0]
        cond = np.linalg.cond(self.m)
        if not (np.isfinite(cond) and cond < 1e12):
            raise SimulationError(f"model {spec.name}: the mass matrix is singular (a "
                                  "coordinate without mass); it cannot be simulated in time")
        self.m_inv = np.linalg.inv(self.m)
        self.n = n
        self.nl: NonlinearTerms = nonlinear_terms(spec, outputs=list(outputs))

    # the state space for linearised stiffnesses k_lin (J,) of the nonlinear elements
    def state_space(self, k_lin: np.ndarray):
        n, nl = self.n, self.nl
        dk = k_lin - nl.k0
        k = self.k + np.einsum("j,ji,jk->ik", dk, nl.g, nl.g)
        b_k = self.b_k - np.einsum("j,j,ji->i", dk, nl.g_u, nl.g)
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -self.m_inv @ k
        a[n:, n:] = -self.m_inv @ self.c
        forcing = np.column_stack([b_k, self.b_c, nl.g.T]) if nl.count else \
            np.column_stack([b_k, self.b_c])
        b = np.zeros((2 * n, forcing.shape[1]))
        b[n:] = self.m_inv @ forcing
        return a, b, forcing, k

    def readout(self, k: np.ndarray, forcing: np.ndarray, outputs: Sequence[str]):
        """Rows (R, D, d0) with signal = R x + D w + d0 u'' (+ shares of nonlinear forces)."""
        n = self.n
        rows, dw, d0s = [], [], []
        for o in outputs:
            r = np.zeros(2 * n)
            d = np.zeros(forcing.shape[1])
            d0 = 0.0
            for p, c, dd in self.terms[o]:
                if p == 0:          # c . q'' + d u''
                    r[:n] -= c @ self.m_inv @ k
                    r[n:] -= c @ self.m_inv @ self.c
                    d += c @ self.m_inv @ forcing
                    d0 += dd
                elif p == -1:       # c . q' + d u'
                    r[n:] += c
                    d[1] += dd
                else:               # c . q + d u
                    r[:n] += c
                    d[0] += dd
            rows.append(r)
            dw.append(d)
            d0s.append(d0)
        for j in range(self.nl.count):     # stretches of the nonlinear elements
            r = np.zeros(2 * n)
            r[:n] = self.nl.g[j]
            d = np.zeros(forcing.shape[1])
            d[0] = self.nl.g_u[j]
            rows.append(r)
            dw.append(d)
            d0s.append(0.0)
        return np.array(rows), np.array(dw), np.array(d0s)

    def rest_state(self, u0: float, v0: float) -> np.ndarray:
        """State moving with the base as at zero frequency: ``q = K^+ b_k u`` (static)."""
        h0 = np.linalg.lstsq(self.k, self.b_k, rcond=None)[0]
        return np.concatenate([h0 * u0, h0 * v0])

    def slowest_decay_s(self) -> float:
        a, _, _, _ = self.state_space(self.nl.k0)
        lam = np.linalg.eigvals(a)
        rate = -lam.real
        rate = rate[rate > 1e-9]
        return float("inf") if rate.size < lam.size else 1.0 / float(rate.min())


def _spec(model, params: Mapping[str, float] | None) -> ModelSpec:
    spec = model if isinstance(model, ModelSpec) else load_model(model)
    if params:
        spec = spec.with_values(dict(params))
    return spec


def simulate(model, motion: BaseMotion, params: Mapping[str, float] | None = None, *,
             outputs: Sequence[str] | None = None, method: str = "auto",
             lead_in_s: float | None = None, tol: float = 1e-8,
             max_iter: int = 200) -> Response:
    """Simulate a model's outputs for a base motion.

    Parameters
    ----------
    model : ModelSpec, catalog name or path.
    motion : the base motion (its ``fs`` is the integration and output rate).
    params : parameter values (name -> value, SI); others take the spec's values.
    outputs : output names (default all).
    method : ``"auto"`` (exact linear; ``"relaxation"`` when an element has ``kn``),
        ``"relaxation"`` or ``"rk4"`` (see the module docstring).
    lead_in_s : for a periodic motion, seconds of its end run first so that the record
        starts in the steady state; default ten times the slowest decay time, at most
        the record. Ignored (0) for a motion that is not periodic (it starts at rest).
    tol : relative change of the stretches at which the relaxation stops.
    max_iter : most relaxation iterations.
    """
    if method not in METHODS:
        raise SimulationError(f"{method=} must be one of {', '.join(METHODS)}")
    spec = _spec(model, params)
    names = list(spec.outputs if outputs is None else outputs)
    unknown = [o for o in names if o not in spec.outputs]
    if unknown:
        raise SimulationError(f"model {spec.name}: unknown outputs {unknown}; outputs are "
                              f"{list(spec.outputs)}")
    sys_ = _System(spec, names)
    nl = sys_.nl
    fs = motion.fs
    n_rec = motion.n_samples
    if motion.periodic:
        if lead_in_s is None:
            lead_in_s = min(10.0 * sys_.slowest_decay_s(), motion.duration_s)
        lead = min(int(round(lead_in_s * fs)), n_rec - 1)
    else:
        lead = 0
    idx = np.r_[np.arange(n_rec - lead, n_rec), np.arange(n_rec)]
    u, v, acc = motion.displacement[idx], motion.velocity[idx], motion.acceleration[idx]
    keep = slice(lead, None)
    linear = nl.count == 0 or not np.any(nl.kn)
    x0 = sys_.rest_state(u[0], v[0])     # start with every spring unstretched
    if method == "rk4":
        sig, iters = _rk4(sys_, names, u, v, acc, fs, x0), 0
    elif linear:
        sig, iters = _linear_pass(sys_, names, nl.k0, u, v, acc, fs, None, x0), 0
    else:
        sig, iters = _relaxation(sys_, names, u, v, acc, fs, keep, tol, max_iter, x0)
    outs = {o: sig[i][keep].copy() for i, o in enumerate(names)}
    stretch = {key: sig[len(names) + j][keep].copy() for j, key in enumerate(nl.keys)}
    return Response(fs, motion, outs, {o: sys_.units[o] for o in names}, stretch, iters)


def _linear_pass(sys_, names, k_lin, u, v, acc, fs, phi, x0):
    a, b, forcing, k = sys_.state_space(k_lin)
    r, dw, d0 = sys_.readout(k, forcing, names)
    w = np.vstack([u, v] + ([phi] if phi is not None else
                            [np.zeros((sys_.nl.count, u.size))] if sys_.nl.count else []))
    x_part = DiscreteLTI(a, b, 1.0 / fs).simulate(w, x0=x0, readout=r)
    sig = x_part + dw @ w + d0[:, None] * acc[None, :]
    return sig


def _relaxation(sys_, names, u, v, acc, fs, keep, tol, max_iter, x0):
    nl = sys_.nl
    count = len(names)
    # 1: the linear response at k0 sets the statistically linearised stiffness
    sig = _linear_pass(sys_, names, nl.k0, u, v, acc, fs, None, x0)
    sigma = sig[count:, keep].std(axis=1)
    k_lin = equivalent_stiffness(nl.k0, nl.kn, sigma)
    if np.any(k_lin <= 0.05 * nl.k0):
        bad = [key for key, kl, k0 in zip(nl.keys, k_lin, nl.k0) if kl <= 0.05 * k0]
        raise SimulationError(f"model {sys_.spec.name}: the softening of {bad} removes "
                              "nearly all their stiffness at this vibration magnitude; "
                              "lower kn or the magnitude")
    a, b, forcing, k = sys_.state_space(k_lin)
    r, dw, d0 = sys_.readout(k, forcing, names)
    lti = DiscreteLTI(a, b, 1.0 / fs)
    base_w = np.vstack([u, v])
    forces = slice(2, None)                     # the inputs phi_j of the state space
    stretch_rows = slice(count, count + nl.count)
    # the response to the base inputs alone is fixed; the residual forces are iterated
    x_base = lti.simulate(base_w, x0=x0, readout=r, inputs=slice(0, 2))
    # a stretch row of the readout is g q + g_u u: no force feeds through (readout())
    base_stretch = x_base[stretch_rows] + dw[stretch_rows, :2] @ base_w
    r_stretch = r[stretch_rows]

    def residual_force(d):
        return (k_lin - nl.k0)[:, None] * d + nl.kn[:, None] * d * np.abs(d)

    def stretch_of(phi):
        return base_stretch + lti.simulate(phi, readout=r_stretch, inputs=forces)

    # fixed point d = F(d) on the stretches, from the statistically linearised response
    delta = base_stretch
    mixing = _Anderson(delta.size, depth=5)
    first = None
    iters = 0
    for iters in range(1, max_iter + 1):
        with np.errstate(all="ignore"):
            f = (stretch_of(residual_force(delta)) - delta).ravel()
        x = delta.ravel()
        size = float(np.max(np.abs(f)))
        first = size if first is None else first
        scale = max(float(np.max(np.abs(x))), 1e-300)
        if not np.isfinite(size) or size > 1e3 * first:
            raise SimulationError(f"model {sys_.spec.name}: the softening springs "
                                  f"{list(nl.keys)} lose their stiffness at this vibration "
                                  "magnitude (the response diverges); lower kn or the "
                                  "magnitude")
        if size <= tol * scale:
            break
        delta = mixing.step(x, f).reshape(delta.shape)
    else:
        raise SimulationError(f"model {sys_.spec.name}: the nonlinear relaxation did not "
                              f"converge in {max_iter} iterations; use method='rk4'")
    phi = residual_force(delta)
    sig = (x_base + lti.simulate(phi, readout=r, inputs=forces) + dw[:, :2] @ base_w
           + dw[:, forces] @ phi + d0[:, None] * acc[None, :])
    tension_nl = -nl.kn[:, None] * delta * np.abs(delta)
    for i, o in enumerate(names):
        share = nl.output_share[o]
        if np.any(share):
            sig[i] += share @ tension_nl
    sig[stretch_rows] = delta
    return sig, iters


class _Anderson:
    """Anderson mixing for a fixed point ``x = x + f(x)`` (Walker & Ni 2011, type II).

    ``step(x, f)`` returns the next iterate from the last ``depth`` changes of x and f.
    The history lives in two preallocated (depth, L) arrays, the changes of f (``df``)
    and of x + f (``s``), used as a ring; the Gram matrix ``df df^T`` gains one row per
    step. A step costs a few passes over the history, never a copy of it.
    """

    def __init__(self, size: int, depth: int):
        self.df = np.empty((depth, size))
        self.s = np.empty((depth, size))
        self.gram = np.empty((depth, depth))
        self.filled = 0             # history rows in use
        self.row = -1               # the newest one
        self.prev = None            # (x, f) of the previous step

    def step(self, x: np.ndarray, f: np.ndarray) -> np.ndarray:
        if self.prev is None:
            self.prev = x, f
            return x + f
        px, pf = self.prev
        self.prev = x, f
        depth = self.df.shape[0]
        self.row = row = (self.row + 1) % depth
        self.filled = m = min(self.filled + 1, depth)
        np.subtract(f, pf, out=self.df[row])
        np.add(x - px, self.df[row], out=self.s[row])
        # one product gives the new Gram row and the right-hand side df f
        dots = self.df[:m] @ np.stack([self.df[row], f], axis=1)
        self.gram[row, :m] = self.gram[:m, row] = dots[:, 0]
        gamma = np.linalg.lstsq(self.gram[:m, :m], dots[:, 1], rcond=1e-12)[0]
        return x + f - gamma @ self.s[:m]


def _rk4(sys_, names, u, v, acc, fs, x0):
    """Classical RK4 at the sample step, base inputs linear between samples."""
    nl = sys_.nl
    a, b, forcing, k = sys_.state_space(nl.k0)
    r, dw, d0 = sys_.readout(k, forcing, names)
    n2 = a.shape[0]
    n = n2 // 2
    h = 1.0 / fs
    bu = b[:, :2]
    bphi = b[:, 2:]
    g, g_u, kn = nl.g, nl.g_u, nl.kn
    count = u.size
    x = np.zeros((count, n2))
    phi = np.zeros((count, nl.count))
    w_mid_u = 0.5 * (u[:-1] + u[1:])
    w_mid_v = 0.5 * (v[:-1] + v[1:])

    def rhs(state, uu, vv):
        out = a @ state + bu[:, 0] * uu + bu[:, 1] * vv
        if nl.count:
            d = g @ state[:n] + g_u * uu
            out += bphi @ (kn * d * np.abs(d))
        return out

    state = np.array(x0, dtype=float)
    x[0] = state
    with np.errstate(over="ignore", invalid="ignore"):
        for i in range(count - 1):
            k1 = rhs(state, u[i], v[i])
            k2 = rhs(state + 0.5 * h * k1, w_mid_u[i], w_mid_v[i])
            k3 = rhs(state + 0.5 * h * k2, w_mid_u[i], w_mid_v[i])
            k4 = rhs(state + h * k3, u[i + 1], v[i + 1])
            state = state + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
            if not np.all(np.isfinite(state)):
                raise SimulationError(f"model {sys_.spec.name}: the response diverges at "
                                      f"t = {i * h:.3f} s (a softening spring loses its "
                                      "stiffness, or the step is too long); lower kn or "
                                      "the magnitude")
            x[i + 1] = state
    delta = g @ x[:, :n].T + g_u[:, None] * u[None, :] if nl.count else np.zeros((0, count))
    if nl.count:
        phi = (kn[:, None] * delta * np.abs(delta))
    w = np.vstack([u, v] + ([phi] if nl.count else []))
    sig = r @ x.T + dw @ w + d0[:, None] * acc[None, :]
    tension_nl = -kn[:, None] * delta * np.abs(delta)
    for i, o in enumerate(names):
        share = nl.output_share[o]
        if np.any(share):
            sig[i] += share @ tension_nl
    return sig

"""Exact discretisation of ``x' = A x + B w`` and a vectorised state recursion.

With the input held piecewise linear between samples (first-order hold), the state at
the samples is exact::

    x[k+1] = Phi x[k] + G0 w[k] + G1 w[k+1]

``Phi = expm(A h)`` and ``G0``, ``G1`` come from one matrix exponential of the augmented
matrix ``[[A, B, 0], [0, 0, I], [0, 0, 0]] h`` (Franklin, Powell & Workman, *Digital
Control of Dynamic Systems*, section 6.3).

The recursion is not a Python loop over samples. In modal coordinates of ``Phi`` every
mode is a first-order recursive filter (``scipy.signal.lfilter``, compiled); only one
mode of each complex-conjugate pair is filtered. The modal drive of all modes is one
matrix product, and so is the readout, each taken in blocks of samples
(:func:`_blocked_product`). If the eigenvectors are ill
conditioned (repeated or nearly defective eigenvalues) the complex Schur form
``Phi = Q T Q^H`` is used instead: ``z = Q^H x`` is solved from the last component up,
each component a first-order filter driven by the input and the components below it.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from scipy import signal

COND_MAX = 1e8      # eigenvector conditioning above which the Schur path is taken
BLOCK_WORK = 1 << 17    # multiply-adds per block of a product with a short inner dimension


def discretise_foh(a: np.ndarray, b: np.ndarray, dt_s: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """First-order-hold discretisation: ``(Phi, G0, G1)`` with
    ``x[k+1] = Phi x[k] + G0 w[k] + G1 w[k+1]``.

    Parameters
    ----------
    a : (n, n) state matrix, 1/s.
    b : (n, m) input matrix.
    dt_s : sampling interval, s.
    """
    n, m = b.shape
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = a * dt_s
    big[:n, n:n + m] = b * dt_s
    big[n:n + m, n + m:] = np.eye(m)
    e = scipy.linalg.expm(big)
    phi, gam0, gam1 = e[:n, :n], e[:n, n:n + m], e[:n, n + m:]
    # x1 = phi x0 + gam0 w0 + gam1 (w1 - w0)
    return phi, gam0 - gam1, gam1


class DiscreteLTI:
    """A continuous LTI system ``x' = A x + B w`` sampled at ``dt_s`` (first-order hold).

    Parameters
    ----------
    a : (n, n) state matrix.
    b : (n, m) input matrix.
    dt_s : sampling interval, s.
    """

    def __init__(self, a: np.ndarray, b: np.ndarray, dt_s: float):
        self.n, self.m = b.shape
        self.dt_s = float(dt_s)
        self.phi, self.g0, self.g1 = discretise_foh(np.asarray(a, float),
                                                    np.asarray(b, float), dt_s)
        lam, vec = np.linalg.eig(self.phi)
        cond = np.linalg.cond(vec) if np.all(np.isfinite(vec)) else np.inf
        self.modal = bool(np.isfinite(cond) and cond < COND_MAX)
        if self.modal:
            vinv = np.linalg.inv(vec)
            scale = np.max(np.abs(lam)) if lam.size else 1.0
            keep = lam.imag >= -1e-12 * scale          # real modes and one of each pair
            self.lam = lam[keep].astype(complex)
            self.weight = np.where(np.abs(self.lam.imag) > 1e-12 * scale, 2.0, 1.0)
            self.vec = vec[:, keep].astype(complex) * self.weight
            self.vinv = vinv[keep].astype(complex)
            if self.weight.sum() != self.n:           # unpaired complex eigenvalues
                self.modal = False
        if self.modal:
            real_mode = np.abs(self.lam.imag) <= 1e-12 * max(scale, 1.0)
            self._reals = np.flatnonzero(real_mode)
            self._pairs = np.flatnonzero(~real_mode)      # the complex modes
            # modal drive d[k] = [P0 P1] [w[k]; w[k+1]]: the real parts of every mode,
            # then the imaginary parts of the complex ones
            p01 = np.hstack([self.vinv @ self.g0, self.vinv @ self.g1])
            self._p = np.vstack([p01.real, p01.imag[self._pairs]])
        if not self.modal:
            self.t, self.q = scipy.linalg.schur(self.phi.astype(complex), output="complex")

    def _modal(self, w: np.ndarray, x0: np.ndarray, r: np.ndarray,
               inputs: slice | np.ndarray | None) -> np.ndarray:
        """Modal path in real arithmetic: one product for the drive of every mode, a
        compiled first-order filter per mode, one product for the readout."""
        count = w.shape[1]
        modes, pairs = self.lam.size, self._pairs
        p = self._p
        if inputs is not None:
            cols = np.arange(self.m)[inputs]
            p = p[:, np.concatenate([cols, self.m + cols])]
        d = _blocked_product(p, np.vstack([w[:, :-1], w[:, 1:]]))   # (modes + pairs, N - 1)
        z0 = self.vinv @ x0
        # rows of z as those of d: real parts of every mode, imaginary parts of the pairs
        z = np.empty((modes + pairs.size, count))
        for i in self._reals:
            a = self.lam[i].real
            z[i, 0] = z0[i].real
            z[i, 1:] = signal.lfilter([1.0], [1.0, -a], d[i], zi=[a * z0[i].real])[0]
        for row, i in enumerate(pairs, start=modes):
            drive = np.empty(count - 1, complex)
            drive.real, drive.imag = d[i], d[row]
            zi = _first_order(self.lam[i], drive, z0[i], count)
            z[i], z[row] = zi.real, zi.imag
        rb = r @ self.vec
        return _blocked_product(np.hstack([rb.real, -rb.imag[:, pairs]]), z)

    def simulate(self, w: np.ndarray, x0: np.ndarray | None = None,
                 readout: np.ndarray | None = None,
                 inputs: slice | np.ndarray | None = None) -> np.ndarray:
        """``readout @ x`` (default the states ``x``), shape (p, N), for inputs ``w``.

        ``w`` is (m, N), or (len(inputs), N) with ``inputs`` the indices of the inputs it
        holds (the others are zero). ``x[0] = x0`` (default 0); the input is linear
        between samples.
        """
        w = np.asarray(w, dtype=float)
        count = w.shape[1]
        r = np.eye(self.n) if readout is None else np.atleast_2d(readout)
        x0 = np.zeros(self.n) if x0 is None else np.asarray(x0, dtype=float)
        if self.modal:
            return self._modal(w, x0, r, inputs)
        g0, g1 = (self.g0, self.g1) if inputs is None else \
            (self.g0[:, inputs], self.g1[:, inputs])
        qh = self.q.conj().T
        drive = qh @ (g0 @ w[:, :-1] + g1 @ w[:, 1:])
        z = np.empty((self.n, count), complex)
        z0 = qh @ x0.astype(complex)
        t = self.t
        for i in range(self.n - 1, -1, -1):
            a = t[i, i]
            z[i] = _first_order(a, drive[i], z0[i], count)
            if i > 0:        # this component drives the ones above it
                drive[:i] += t[:i, i, None] * z[i, None, :count - 1]
        return (r @ self.q @ z).real


def _blocked_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` for a short inner dimension and many columns, in blocks of columns.

    The same arithmetic as one product (each output column is its own dot products),
    but each block is too small for BLAS to start threads: for these memory-bound shapes
    (a few dozen rows by thousands of samples) waking threads on a busy machine costs far
    more than the product (measured on two shared cores: 13 ms against 0.23 ms for
    16 x 14 by 14 x 6000).
    """
    out = np.empty((a.shape[0], b.shape[1]), dtype=np.result_type(a, b))
    step = max(1, BLOCK_WORK // max(1, a.size))
    for j in range(0, b.shape[1], step):
        np.matmul(a, b[:, j:j + step], out=out[:, j:j + step])
    return out


def _first_order(a: complex, drive: np.ndarray, z0: complex, count: int) -> np.ndarray:
    """``z[0] = z0``, ``z[k+1] = a z[k] + drive[k]`` for k < count - 1."""
    out = np.empty(count, complex)
    out[0] = z0
    if count > 1:
        out[1:] = signal.lfilter([1.0], [1.0, -a], drive, zi=[a * z0])[0]
    return out


def simulate_lti(a: np.ndarray, b: np.ndarray, w: np.ndarray, dt_s: float,
                 x0: np.ndarray | None = None) -> np.ndarray:
    """States (n, N) of ``x' = A x + B w`` for inputs ``w`` (m, N) held piecewise linear."""
    return DiscreteLTI(a, b, dt_s).simulate(w, x0)

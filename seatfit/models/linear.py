"""Frequency responses and modes of a linearised model, batched over frequencies and
parameter sets.

Equations of motion (``q`` the coordinates, ``u`` the base displacement along the
excitation direction)::

    M q'' + C q' + K q = b_c u' + b_k u

Sign convention: time dependence ``exp(+j w t)``, ``s = j w``; an FRF is the complex
amplitude ratio output/input, so a pure delay ``tau`` has phase ``-w tau`` (the same as
``H1 = Pxy / Pxx`` from ``scipy.signal.csd`` with ``x`` the input). Transmissibility is
acceleration over base acceleration (dimensionless); apparent mass is force over base
acceleration in kg, real and equal to the supported mass as ``f -> 0``.

Every output is a sum of terms ``s**p * (c . H(s) + d)`` with ``p`` in {0, -1, -2},
``H = Q/U`` the coordinate response to unit base displacement, optionally divided by
another such sum (a reference acceleration). ``H`` is evaluated by modal superposition:
one batched eigen-decomposition of the state matrix per parameter set, then
``H(s) = sum_r V_r rho_r / (s - lambda_r)`` over all frequencies at once. Parameter sets
whose mass matrix or eigenvectors are ill-conditioned fall back to one stacked complex
solve over all frequencies (never a Python loop over frequencies).
"""

from __future__ import annotations

from typing import Callable, Mapping, NamedTuple, Sequence

import numpy as np
import scipy.linalg

from seatfit.errors import ModelError

#: (power of s, c: (n_sets, n), d: (n_sets,))
Term = tuple[int, np.ndarray, np.ndarray]

_COND_M_MAX = 1e12       # mass matrix conditioning limit for modal superposition
_COND_V_MAX = 1e8        # eigenvector-matrix conditioning limit (1-norm estimate)
_CHUNK_ELEMENTS = 1 << 17  # complex numbers per pole-sum chunk (~2 MB): stays in cache


class Matrices(NamedTuple):
    """Linearised equations ``M q'' + C q' + K q = b_c u' + b_k u``.

    Shapes (n, n) and (n,) for one parameter set, with a leading n_sets axis for many.
    Units follow the coordinates (kg, N s/m, N/m for translations; kg m^2, N m s/rad,
    N m/rad for angles).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    b_k: np.ndarray
    b_c: np.ndarray


class Assembled(NamedTuple):
    """Numeric model for a batch of parameter sets (what a mechanism assembler returns)."""

    M: np.ndarray                      # (S, n, n)
    C: np.ndarray
    K: np.ndarray
    b_k: np.ndarray                    # (S, n)
    b_c: np.ndarray
    outputs: Mapping[str, tuple[list[Term], list[Term] | None]]
    delays: Mapping[str, np.ndarray] = {}   # output -> (n_sets,) time delay, s


class LinearModel:
    """A model ready to evaluate: parameters in, FRFs, matrices and modes out.

    Made by :func:`seatfit.models.mechanism.build`; ``param_names`` follows the order of
    the spec's parameters.
    """

    def __init__(self, *, name: str, spec, param_names: Sequence[str],
                 coordinate_names: Sequence[str], output_kinds: Mapping[str, str],
                 output_units: Mapping[str, str],
                 assemble: Callable[[np.ndarray, Sequence[str]], Assembled],
                 uncoupled_labels: Sequence[str]):
        self.name = name
        self.spec = spec
        self.param_names = tuple(param_names)
        self.coordinate_names = tuple(coordinate_names)
        self.output_names = tuple(output_kinds)
        self._kinds = dict(output_kinds)
        self._units = dict(output_units)
        self._assemble = assemble
        self._uncoupled_labels = tuple(uncoupled_labels)
        self.defaults = np.array([spec.parameters[p].value for p in self.param_names])

    def __repr__(self) -> str:
        return (f"LinearModel({self.name!r}, n_dof={len(self.coordinate_names)}, "
                f"outputs={list(self.output_names)})")

    @property
    def n_dof(self) -> int:
        return len(self.coordinate_names)

    def output_kind(self, name: str) -> str:
        """``"transmissibility"`` or ``"apparent_mass"``."""
        self._check_outputs([name])
        return self._kinds[name]

    def output_units(self, name: str) -> str:
        """Units of an output: ``"1"`` (transmissibility), ``"kg"``, or ``"rad/m"``."""
        self._check_outputs([name])
        return self._units[name]

    def assemble(self, params, outputs: Sequence[str] = ()) -> Assembled:
        """Numeric M, C, K, base inputs and output terms for (n_sets, n_par) parameters."""
        array, _ = self.param_array(params)
        self._check_outputs(list(outputs))
        return self._assemble(array, list(outputs))

    # ---- parameters -------------------------------------------------------------
    def param_array(self, params=None) -> tuple[np.ndarray, bool]:
        """Parameters as an (n_sets, n_par) array, and whether one set was given.

        ``params`` is None (the spec's defaults), a mapping name -> value (missing names
        take the defaults; unknown names are an error), or an array of shape (n_par,) or
        (n_sets, n_par) in ``param_names`` order.
        """
        if params is None:
            return self.defaults[None, :].copy(), True
        if isinstance(params, Mapping):
            unknown = sorted(set(params) - set(self.param_names))
            if unknown:
                raise ModelError(f"model {self.name}: unknown parameters {unknown}; "
                                 f"known: {list(self.param_names)}")
            values = self.defaults.copy()
            for i, name in enumerate(self.param_names):
                if name in params:
                    values[i] = float(params[name])
            array, single = values[None, :], True
        else:
            array = np.asarray(params, dtype=float)
            single = array.ndim == 1
            if single:
                array = array[None, :]
            if array.ndim != 2 or array.shape[1] != len(self.param_names):
                raise ModelError(f"model {self.name}: params has shape "
                                 f"{np.shape(params)}; expected ({len(self.param_names)},) "
                                 f"or (n_sets, {len(self.param_names)}) in the order "
                                 f"{list(self.param_names)}")
        if not np.all(np.isfinite(array)):
            raise ModelError(f"model {self.name}: parameters must be finite")
        return array, single

    def _check_outputs(self, names) -> None:
        unknown = [n for n in names if n not in self._kinds]
        if unknown:
            raise ModelError(f"model {self.name}: unknown outputs {unknown}; "
                             f"outputs are {list(self.output_names)}")

    # ---- matrices ---------------------------------------------------------------
    def matrices(self, params=None) -> Matrices:
        """The linearised M, C, K and base-input vectors b_k, b_c (see :class:`Matrices`)."""
        array, single = self.param_array(params)
        asm = self._assemble(array, ())
        parts = (asm.M, asm.C, asm.K, asm.b_k, asm.b_c)
        return Matrices(*(p[0] for p in parts)) if single else Matrices(*parts)

    # ---- frequency response -----------------------------------------------------
    def frf(self, freq_hz, params=None, *, outputs: Sequence[str] | None = None,
            method: str = "auto") -> dict[str, np.ndarray]:
        """Complex frequency responses of the outputs.

        Parameters
        ----------
        freq_hz : array_like, shape (n_freq,)
            Frequencies in Hz, all > 0.
        params : mapping, array (n_par,) or (n_sets, n_par), optional
            See :meth:`param_array`; default the spec's values.
        outputs : sequence of str, optional
            Output names (default all).
        method : {"auto", "modal", "solve"}
            ``auto``: modal superposition, falling back to a stacked solve for
            ill-conditioned parameter sets; ``modal``: no fallback; ``solve``: stacked
            complex solve over all frequencies.

        Returns
        -------
        dict
            output name -> complex array (n_freq,) for one parameter set, or
            (n_sets, n_freq). Convention ``exp(+j w t)``: output/input amplitude ratio.
        """
        evaluate = self.evaluator(freq_hz, outputs, method=method)
        array, single = self.param_array(params)
        result = evaluate(array)
        return {name: h[0] for name, h in result.items()} if single else result

    def evaluator(self, freq_hz, outputs: Sequence[str] | None = None, *,
                  method: str = "auto", singular: str = "raise") -> "FrfEvaluator":
        """:meth:`frf` at fixed frequencies and outputs, checked once: the evaluator takes
        an (n_sets, n_par) parameter array and returns output -> (n_sets, n_freq).
        ``singular``: a set whose dynamic stiffness is singular (a coordinate with no
        mass, stiffness or damping) raises a ModelError (``"raise"``) or gets NaN
        responses (``"nan"``: an optimiser's batch, where one such set must not fail
        the others)."""
        if singular not in ("raise", "nan"):
            raise ModelError(f"{singular=} must be 'raise' or 'nan'")
        names = list(self.output_names if outputs is None else outputs)
        self._check_outputs(names)
        if method not in ("auto", "modal", "solve"):
            raise ModelError(f"{method=} must be one of 'auto', 'modal', 'solve'")
        freq = np.atleast_1d(np.array(freq_hz, dtype=float))      # a copy: fixed from here
        if freq.ndim != 1 or freq.size == 0 or not np.all(np.isfinite(freq)) or \
                np.any(freq <= 0):
            raise ModelError("freq_hz must be a non-empty 1-D array of finite frequencies "
                             "> 0 Hz")
        return FrfEvaluator(self, freq, tuple(names), method, singular)

    # ---- modes ------------------------------------------------------------------
    def poles(self, params=None) -> np.ndarray:
        """Finite eigenvalues (rad/s, complex) of one parameter set, sorted by |Im|, Re."""
        m = self.matrices(self._one(params))
        n = self.n_dof
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-m.K, -m.C]])
        b = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), m.M]])
        lam = scipy.linalg.eigvals(a, b)
        lam = lam[np.isfinite(lam)]
        return lam[np.lexsort((lam.real, np.abs(lam.imag)))]

    def modes(self, params=None) -> list[tuple[float, float]]:
        """Coupled damped natural frequencies (Hz) and damping ratios, sorted by frequency.

        An oscillatory pole pair ``-zeta w_n +/- j w_d`` gives ``(w_d / 2 pi, zeta)``.
        Real (overdamped) poles are paired in order of magnitude and reported as
        ``(0.0, zeta >= 1)``; a pair at zero (a free coordinate) as ``(0.0, nan)``.
        """
        lam = self.poles(params)
        scale = max(float(np.max(np.abs(lam))), 1.0) if lam.size else 1.0
        oscillatory = lam[lam.imag > 1e-9 * scale]
        real = np.sort(np.abs(lam[np.abs(lam.imag) <= 1e-9 * scale].real))
        out = [(float(l.imag / (2 * np.pi)), float(-l.real / abs(l))) for l in oscillatory]
        for a, b in zip(real[0::2], real[1::2]):
            zeta = (a + b) / (2 * np.sqrt(a * b)) if a * b > 0 else float("nan")
            out.append((0.0, float(zeta)))
        return sorted(out)

    def uncoupled_modes(self, params=None) -> list[tuple[str, float, float]]:
        """Per-coordinate ("uncoupled") damped frequency (Hz) and damping ratio.

        For coordinate i: ``k = K_ii``, ``c = C_ii``, ``m = M_ii``,
        ``zeta = c / (2 sqrt(k m))``, ``f_d = sqrt(k/m) sqrt(1 - zeta^2) / 2 pi``
        (0 when ``zeta >= 1``). In a chain this is each mass with everything attached to
        it held still: the figures of the fore-and-aft study's Tables 5 and 6.
        Labels are the body on the coordinate (chain) or the coordinate name.
        """
        m = self.matrices(self._one(params))
        out = []
        for i, label in enumerate(self._uncoupled_labels):
            mass, k, c = m.M[i, i], m.K[i, i], m.C[i, i]
            if mass <= 0 or k <= 0:
                out.append((label, float("nan"), float("nan")))
                continue
            zeta = c / (2.0 * np.sqrt(k * mass))
            f_d = np.sqrt(k / mass) * np.sqrt(max(1.0 - zeta ** 2, 0.0)) / (2 * np.pi)
            out.append((label, float(f_d), float(zeta)))
        return out

    def _one(self, params):
        array, single = self.param_array(params)
        if not single:
            raise ModelError(f"model {self.name}: modes take one parameter set")
        return array[0]


class FrfEvaluator:
    """Frequency responses of chosen outputs at fixed frequencies (see
    :meth:`LinearModel.evaluator`); frequencies, outputs and method are checked once.

    ``evaluator(P)`` with P of shape (n_sets, n_par) in ``param_names`` order returns
    output name -> complex (n_sets, n_freq), the values :meth:`LinearModel.frf` gives.
    """

    def __init__(self, model: LinearModel, freq_hz: np.ndarray, outputs: tuple[str, ...],
                 method: str, singular: str = "raise"):
        self.model = model
        self.singular = singular
        self.freq_hz = freq_hz
        self.outputs = outputs
        self.method = method
        self._s = 2j * np.pi * freq_hz
        self._powers = {0: 1.0, -1: 1.0 / self._s, -2: 1.0 / self._s ** 2}

    def __call__(self, params: np.ndarray) -> dict[str, np.ndarray]:
        array, _ = self.model.param_array(params)
        asm = self.model._assemble(array, self.outputs)
        s, powers = self._s, self._powers
        terms: list[Term] = []
        layout: dict[str, tuple[list[tuple[int, int]], list[tuple[int, int]] | None]] = {}
        for name in self.outputs:
            num, den = asm.outputs[name]
            entry = []
            for group in (num, den):
                if group is None:
                    entry.append(None)
                    continue
                entry.append([(p, len(terms) + i) for i, (p, _, _) in enumerate(group)])
                terms.extend(group)
            layout[name] = (entry[0], entry[1])
        cmat = np.stack([c for _, c, _ in terms], axis=1)        # (S, T, n)
        dvec = np.stack([d for _, _, d in terms], axis=1)        # (S, T)
        values = _coordinate_functionals(asm, cmat, s, self.method)  # (S, T, F)
        if self.singular == "raise":
            bad = np.flatnonzero(np.isnan(values).any(axis=(1, 2)))
            if bad.size:
                raise ModelError("the dynamic stiffness K + jwC - w^2 M is singular at some "
                                 "frequency: a coordinate has no mass, stiffness or damping, "
                                 "or an undamped resonance falls on a frequency line "
                                 f"(parameter sets {bad.tolist()})")
        values += dvec[:, :, None]
        result = {}
        for name, (num, den) in layout.items():
            top = sum(powers[p] * values[:, t] for p, t in num)     # (S, F) complex
            if den is not None:
                bottom = sum(powers[p] * values[:, t] for p, t in den)
                with np.errstate(divide="ignore", invalid="ignore"):
                    top = top / bottom
            if name in asm.delays:      # a pure delay tau: phase -w tau
                top = top * np.exp(-s[None, :] * asm.delays[name][:, None])
            result[name] = top
        return result


def _coordinate_functionals(asm: Assembled, cmat: np.ndarray, s: np.ndarray,
                            method: str) -> np.ndarray:
    """``c_t . H(s)`` for every term t, set and frequency: (S, T, F) complex."""
    n_sets, n_terms, _ = cmat.shape
    out = np.empty((n_sets, n_terms, s.size), dtype=complex)
    todo = np.ones(n_sets, dtype=bool)
    if np.iscomplexobj(asm.K):        # hysteretic damping: no real state matrix
        if method == "modal":
            raise ModelError("modal superposition needs real stiffness; a model with a "
                             "hysteretic loss factor (eta) is evaluated by method='solve'")
        method = "solve"
    if method in ("auto", "modal"):
        done = _modal(asm, cmat, s, out)
        if method == "modal" and not done.all():
            raise ModelError(f"modal superposition is ill-conditioned for parameter sets "
                             f"{np.flatnonzero(~done).tolist()}; use method='auto'")
        todo = ~done
    if todo.any():
        idx = np.flatnonzero(todo)
        out[idx] = _stacked_solve(asm.M[idx], asm.C[idx], asm.K[idx], asm.b_k[idx],
                                  asm.b_c[idx], cmat[idx], s)
    return out


def _modal(asm: Assembled, cmat: np.ndarray, s: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Pole-residue evaluation into ``out``; returns the mask of sets it handled."""
    m_all = asm.M
    n_sets, n = m_all.shape[:2]
    cond_m = np.linalg.cond(m_all)
    good = np.flatnonzero(np.isfinite(cond_m) & (cond_m < _COND_M_MAX))
    done = np.zeros(n_sets, dtype=bool)
    if good.size == 0:
        return done
    m_inv = np.linalg.inv(m_all[good])
    a = np.zeros((good.size, 2 * n, 2 * n))
    a[:, :n, n:] = np.eye(n)
    a[:, n:, :n] = -m_inv @ asm.K[good]
    a[:, n:, n:] = -m_inv @ asm.C[good]
    lam, vec = np.linalg.eig(a)
    lam, vec = lam.astype(complex), vec.astype(complex)
    try:
        vinv = np.linalg.inv(vec)
    except np.linalg.LinAlgError:
        vinv = np.stack([_safe_inv(v) for v in vec])
    cond_v = np.abs(vec).sum(axis=1).max(axis=1) * np.abs(vinv).sum(axis=1).max(axis=1)
    ok = np.isfinite(cond_v) & (cond_v < _COND_V_MAX)
    wk = np.einsum("srn,sn->sr", vinv[:, :, n:], np.einsum("sij,sj->si", m_inv,
                                                            asm.b_k[good]))
    wc = np.einsum("srn,sn->sr", vinv[:, :, n:], np.einsum("sij,sj->si", m_inv,
                                                            asm.b_c[good]))
    rho = wk + lam * wc
    residues = (cmat[good] @ vec[:, :n, :]) * rho[:, None, :]      # (G, T, 2n)
    step = max(1, _CHUNK_ELEMENTS // (2 * n * s.size))
    sel = np.flatnonzero(ok)
    for start in range(0, sel.size, step):
        rows = sel[start:start + step]
        with np.errstate(divide="ignore", invalid="ignore"):     # an undamped pole on a line
            out[good[rows]] = residues[rows] @ _pole_terms(s, lam[rows])
    done[good[ok]] = True
    return done


def _pole_terms(s: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """``1 / (s - lam)`` (G, P, F) for imaginary ``s = j w`` (F,) and poles ``lam`` (G, P),
    in real arithmetic: with ``s - lam = a + j c``, ``1 / (a + j c) = (a - j c) / (a² + c²)``,
    8x faster than numpy's complex division (which guards against overflow that pole
    and frequency magnitudes here, below 1e8 rad/s, never reach)."""
    a = -lam.real[:, :, None]
    c = s.imag[None, None, :] - lam.imag[:, :, None]
    den = a * a + c * c
    out = np.empty(den.shape, dtype=complex)
    out.real = a / den
    out.imag = -c / den
    return out


def _safe_inv(v: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.inv(v)
    except np.linalg.LinAlgError:
        return np.full_like(v, np.nan)


def _stacked_solve(m, c, k, b_k, b_c, cmat, s) -> np.ndarray:
    """``c . H`` by solving ``(K + sC + s^2 M) H = b_k + s b_c`` for all (set, freq) at once.
    A set whose dynamic stiffness is singular at some frequency (a coordinate with no mass,
    stiffness or damping) gets NaN, the others their values."""
    n_sets, n = m.shape[:2]
    out = np.empty((n_sets, cmat.shape[1], s.size), dtype=complex)
    f_step = max(1, min(s.size, 8192 // max(1, n_sets)))
    for f0 in range(0, s.size, f_step):
        sf = s[f0:f0 + f_step]
        z = (k[:, None] + sf[None, :, None, None] * c[:, None]
             + (sf ** 2)[None, :, None, None] * m[:, None])
        rhs = b_k[:, None, :] + sf[None, :, None] * b_c[:, None, :]
        try:
            h = np.linalg.solve(z, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:           # one set at a time: NaN for the singular ones
            h = np.stack([_solve_or_nan(zi, ri) for zi, ri in zip(z, rhs)])
        out[:, :, f0:f0 + f_step] = np.einsum("stn,sfn->stf", cmat, h)
    return out


def _solve_or_nan(z: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.solve(z, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return np.full(rhs.shape, np.nan, dtype=complex)

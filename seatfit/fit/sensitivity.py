"""Parameter sensitivity matrix P of the 7-DOF study, eq. (27).

For each parameter ``psi_j`` (nominal value) and each examined response ``R_i``::

    P_ij = (dR_i / R_i) / (dpsi_j / psi_j),   dpsi_j = alpha psi_j,
    dR_i = |R_i(psi_j (1 +/- alpha)) - R_i(psi)|          (others at their nominal values)

so ``P_ij = |R_i(psi_j (1 +/- alpha)) - R_i| / (alpha R_i)``, one matrix for ``+alpha``
and one for ``-alpha`` (the study: alpha = 30 %). The study then normalises each
response by its largest entry over the parameters ("normalized based on the maximum
value in each row", its printed matrices have 1.00 in every response column), separately
for +alpha and -alpha, and ranks the parameters per response (Table 9).

Responses (our reading; the study only names them). For one transmissibility output T:

* ``f1_hz``, ``f2_hz``: the first and second resonance frequencies, read as the
  frequencies of the first two local maxima of ``|T(f)|`` (lowest frequency first) with a
  prominence of at least ``prominence`` times ``max |T|`` (so numerical ripples are not
  resonances), refined by a parabola through the three grid points around each maximum;
  ``resonance="modes"`` uses instead the two lowest coupled damped natural frequencies of
  underdamped modes (output independent, and defined even when a peak is not visible);
* ``peak``: the peak magnitude, ``max |T|`` over the resonance maxima (parabolic
  refinement), dimensionless.

A response that does not exist at the nominal values (e.g. an output with one visible
peak has no ``f2``) gives NaN in its row; a perturbation that makes a peak vanish gives
NaN in that entry ("lost"). NaNs never take part in the normalisation.

Ranking (Table 9): per response, a parameter's score is ``max(Pn+, Pn-)`` (the
normalised matrices); parameters are listed in decreasing score, and the "key" ones are
those with a score of at least ``threshold`` (default 0.2). With the study's printed
matrices this reproduces Table 9 exactly (tests/test_sensitivity.py).

:func:`problem_sensitivity` gives a callable for ``FitProblem.sensitivity`` (the
optional hook of the ``hom`` optimiser): the score of each varying parameter is its
largest normalised entry over responses, signs and the problem's target outputs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from scipy.signal import find_peaks

from seatfit.errors import FitError
from seatfit.jsonable import finite

RESPONSES = ("f1_hz", "f2_hz", "peak")
RESONANCE_METHODS = ("peaks", "modes")
DEFAULT_BAND_HZ = (0.125, 15.0)      # the 7-DOF study's 0-15 Hz (0 Hz excluded)
DEFAULT_DF_HZ = 0.01


def sensitivity_grid(band_hz: Sequence[float] = DEFAULT_BAND_HZ,
                     df_hz: float = DEFAULT_DF_HZ) -> np.ndarray:
    """A fine frequency grid (Hz) on which resonance peaks are located.

    Parameters
    ----------
    band_hz : (lo, hi), Hz, ``0 <= lo < hi``; a lower limit of 0 starts at ``df_hz``.
    df_hz : grid step, Hz, > 0.
    """
    lo, hi = (float(v) for v in band_hz)
    if not (0 <= lo < hi and np.isfinite(hi)):
        raise FitError(f"sensitivity band_hz={list(band_hz)} must be [lo, hi] with 0 <= lo < hi")
    if not (df_hz > 0 and df_hz < hi - lo):
        raise FitError(f"sensitivity {df_hz=} must be > 0 and smaller than the band")
    lo = max(lo, df_hz)
    return lo + df_hz * np.arange(int(np.floor((hi - lo) / df_hz + 1e-9)) + 1)


def resonances(freq_hz: np.ndarray, H: np.ndarray, prominence: float = 0.02) -> np.ndarray:
    """First and second resonance frequency and peak magnitude of ``|H|``.

    Parameters
    ----------
    freq_hz : (n_freq,) increasing, evenly spaced, Hz.
    H : complex (n_freq,) or (n_sets, n_freq).
    prominence : minimum prominence of a resonance, fraction of ``max |H|``.

    Returns
    -------
    ndarray (3,) or (n_sets, 3): ``f1_hz``, ``f2_hz`` (Hz) and ``peak`` (units of H);
    NaN where the response has fewer maxima.
    """
    a_all = np.abs(np.atleast_2d(H))
    out = np.full((a_all.shape[0], 3), np.nan)
    df = freq_hz[1] - freq_hz[0]
    for s, a in enumerate(a_all):
        if not np.all(np.isfinite(a)):
            continue
        idx, _ = find_peaks(a, prominence=prominence * a.max())
        if idx.size == 0:
            continue
        y0, y1, y2 = a[idx - 1], a[idx], a[idx + 1]
        den = y0 - 2 * y1 + y2
        with np.errstate(divide="ignore", invalid="ignore"):
            shift = np.where(den < 0, 0.5 * (y0 - y2) / den, 0.0)
        f_peak = freq_hz[idx] + shift * df
        a_peak = y1 - 0.25 * (y0 - y2) * shift
        out[s, 0] = f_peak[0]
        if idx.size > 1:
            out[s, 1] = f_peak[1]
        out[s, 2] = a_peak.max()
    return out if np.ndim(H) == 2 else out[0]


def _mode_frequencies(model, params: np.ndarray) -> np.ndarray:
    """(n_sets, 2): the two lowest damped frequencies (Hz) of underdamped modes."""
    out = np.full((params.shape[0], 2), np.nan)
    for s, p in enumerate(params):
        freqs = [f for f, zeta in model.modes(p) if f > 0 and zeta < 1]
        out[s, :min(2, len(freqs))] = freqs[:2]
    return out


@dataclass(frozen=True)
class Sensitivity:
    """The sensitivity matrices of eq. (27) for several outputs.

    Attributes
    ----------
    names : perturbed parameters (n_par,).
    values : their nominal values, SI units.
    outputs : model outputs examined (n_out,).
    step : the perturbation factor alpha (0.3 = 30 %).
    R : (n_out, 3) nominal responses, columns :data:`RESPONSES` (Hz, Hz, units of T).
    P_plus, P_minus : (n_out, n_par, 3) raw eq. (27) at ``psi_j (1 + alpha)`` and
        ``psi_j (1 - alpha)``; NaN where a response is absent or lost.
    resonance : "peaks" or "modes" (how f1, f2 were found).
    """

    names: tuple[str, ...]
    values: np.ndarray
    outputs: tuple[str, ...]
    step: float
    R: np.ndarray
    P_plus: np.ndarray
    P_minus: np.ndarray
    resonance: str = "peaks"

    @property
    def normalised_plus(self) -> np.ndarray:
        """``P_plus`` with each (output, response) column divided by its maximum."""
        return normalise(self.P_plus)

    @property
    def normalised_minus(self) -> np.ndarray:
        return normalise(self.P_minus)

    def ranking(self, output: str, threshold: float = 0.2) -> dict[str, list[tuple[str, float]]]:
        """Per response, the parameters in decreasing sensitivity (see :func:`rank`)."""
        if output not in self.outputs:
            raise FitError(f"sensitivity: no output {output!r}; examined: {list(self.outputs)}")
        i = self.outputs.index(output)
        return rank(self.normalised_plus[i], self.normalised_minus[i], self.names, threshold)

    def to_dict(self, threshold: float = 0.2) -> dict:
        """A JSON-ready summary (what ``seatfit sensitivity --json`` prints)."""
        def clean(a):
            return [[finite(v) for v in row] for row in a]
        out = {"step": self.step, "resonance": self.resonance, "responses": list(RESPONSES),
               "parameters": {n: float(v) for n, v in zip(self.names, self.values)},
               "outputs": {}}
        for i, o in enumerate(self.outputs):
            out["outputs"][o] = {
                "nominal": {r: finite(v)
                            for r, v in zip(RESPONSES, self.R[i])},
                "P_plus": clean(self.P_plus[i]), "P_minus": clean(self.P_minus[i]),
                "P_plus_normalised": clean(self.normalised_plus[i]),
                "P_minus_normalised": clean(self.normalised_minus[i]),
                "ranking": {r: [{"parameter": n, "score": s} for n, s in ranked]
                            for r, ranked in self.ranking(o, threshold).items()},
            }
        return out


def normalise(P: np.ndarray) -> np.ndarray:
    """Divide each response column by its largest finite entry over the parameters.

    ``P`` has shape (..., n_par, n_resp); a column that is all zero or NaN stays as is.
    """
    P = np.asarray(P, dtype=float)
    with np.errstate(invalid="ignore"):
        finite = np.where(np.isfinite(P), P, -np.inf)
        top = finite.max(axis=-2, keepdims=True)
        top = np.where(np.isfinite(top) & (top > 0), top, 1.0)
    return P / top


def rank(Pn_plus: np.ndarray, Pn_minus: np.ndarray, names: Sequence[str],
         threshold: float = 0.2, responses: Sequence[str] = RESPONSES
         ) -> dict[str, list[tuple[str, float]]]:
    """Key parameters per response in decreasing sensitivity (the study's Table 9).

    Parameters
    ----------
    Pn_plus, Pn_minus : (n_par, n_resp) normalised sensitivity matrices (+/- alpha).
    names : parameter names (n_par,).
    threshold : a parameter is listed when ``max(Pn+, Pn-) >= threshold``.

    Returns
    -------
    dict response -> [(name, score), ...], highest score first (ties keep the order of
    ``names``). A perturbation that made the response vanish (NaN) scores as 1.
    """
    Pn_plus, Pn_minus = np.asarray(Pn_plus, float), np.asarray(Pn_minus, float)
    if Pn_plus.shape != Pn_minus.shape or Pn_plus.shape != (len(names), len(responses)):
        raise FitError(f"sensitivity matrices have shapes {Pn_plus.shape} and "
                       f"{Pn_minus.shape}; expected ({len(names)}, {len(responses)})")
    score = np.fmax(Pn_plus, Pn_minus)
    lost = np.isnan(Pn_plus) | np.isnan(Pn_minus)
    out = {}
    for i, r in enumerate(responses):
        col = score[:, i]
        if np.all(np.isnan(col)):
            out[r] = []
            continue
        s = np.where(lost[:, i], 1.0, np.nan_to_num(col, nan=0.0))
        order = sorted(range(len(names)), key=lambda j: (-s[j], j))
        out[r] = [(names[j], float(s[j])) for j in order if s[j] >= threshold]
    return out


def _responses(model, freq_hz, params, outputs, resonance, prominence) -> np.ndarray:
    """(n_sets, n_out, 3) responses of every parameter set."""
    frf = model.frf(freq_hz, params, outputs=list(outputs))
    R = np.stack([resonances(freq_hz, np.atleast_2d(frf[o]), prominence) for o in outputs],
                 axis=1)
    if resonance == "modes":
        R[:, :, :2] = _mode_frequencies(model, params)[:, None, :]
    return R


def sensitivity_matrix(model, params=None, *, names: Sequence[str] | None = None,
                       outputs: Sequence[str] | None = None, step: float = 0.3,
                       freq_hz: np.ndarray | None = None, resonance: str = "peaks",
                       prominence: float = 0.02) -> Sensitivity:
    """Eq. (27) at ``params`` for every parameter in ``names`` and every output.

    Parameters
    ----------
    model : LinearModel
    params : mapping or array (n_par_model,), optional
        Nominal values (default the model's); see ``LinearModel.param_array``.
    names : parameters to perturb; default those the model spec lets vary.
    outputs : transmissibility outputs; default all of the model's.
    step : alpha, the relative perturbation, ``0 < step < 1`` (0.3 in the study).
    freq_hz : grid on which peaks are located; default :func:`sensitivity_grid`.
    resonance : "peaks" (local maxima of |T|) or "modes" (coupled damped frequencies).
    prominence : see :func:`resonances`.

    Returns
    -------
    Sensitivity
        All ``1 + 2 n_par`` parameter sets are evaluated in one batched FRF call.
    """
    if not (isinstance(step, (int, float)) and 0 < step < 1):
        raise FitError(f"sensitivity {step=} must be a number in (0, 1), e.g. 0.3 for 30 %")
    if resonance not in RESONANCE_METHODS:
        raise FitError(f"sensitivity resonance={resonance!r} must be one of "
                       f"{', '.join(RESONANCE_METHODS)}")
    base, _ = model.param_array(params)
    base = base[0]
    if names is None:
        names = [n for n in model.param_names if model.spec.parameters[n].vary]
    unknown = [n for n in names if n not in model.param_names]
    if unknown:
        raise FitError(f"sensitivity: unknown parameters {unknown}; the model's: "
                       f"{', '.join(model.param_names)}")
    outputs = list(model.output_names if outputs is None else outputs)
    bad = [o for o in outputs if o not in model.output_names]
    if bad:
        raise FitError(f"sensitivity: model {model.name} has no outputs {bad}; its outputs: "
                       f"{', '.join(model.output_names)}")
    freq_hz = sensitivity_grid() if freq_hz is None else np.asarray(freq_hz, dtype=float)
    cols = [model.param_names.index(n) for n in names]
    n = len(cols)
    sets = np.tile(base, (1 + 2 * n, 1))
    for j, c in enumerate(cols):
        sets[1 + j, c] *= 1 + step
        sets[1 + n + j, c] *= 1 - step
    R = _responses(model, freq_hz, sets, outputs, resonance, prominence)
    R0 = R[0]
    with np.errstate(invalid="ignore", divide="ignore"):
        plus = np.abs(R[1:1 + n] - R0) / (step * np.abs(R0))
        minus = np.abs(R[1 + n:] - R0) / (step * np.abs(R0))
    return Sensitivity(tuple(names), base[cols].copy(), tuple(outputs), float(step), R0,
                       plus.transpose(1, 0, 2), minus.transpose(1, 0, 2), resonance)


def problem_sensitivity(problem, step: float = 0.3, resonance: str = "peaks",
                        df_hz: float = DEFAULT_DF_HZ) -> Callable[[np.ndarray], np.ndarray]:
    """A ``sensitivity(x)`` callable for a :class:`~seatfit.fit.problem.FitProblem`.

    ``x`` holds the problem's varying parameters (n_vary,); the callable returns a
    non-negative score per varying parameter: its largest normalised eq. (27) entry over
    the three responses, +/- ``step`` and the problem's target outputs (peaks located on
    a ``df_hz`` grid over the targets' band). Attach it with
    ``problem.sensitivity = problem_sensitivity(problem)``; ``hom`` then narrows its
    bounds with these scores instead of the objective-based ones.
    """
    outputs = list(dict.fromkeys(m.output for m in problem.measured))
    lo = min(float(m.frf.freq_hz[0]) for m in problem.measured)
    hi = max(float(m.frf.freq_hz[-1]) for m in problem.measured)
    grid = sensitivity_grid((lo, hi), df_hz)
    names = list(problem.names)

    def sensitivity(x: np.ndarray) -> np.ndarray:
        params = problem.model_params(np.asarray(x, dtype=float)[None, :])[0]
        s = sensitivity_matrix(problem.model, params, names=names, outputs=outputs,
                               step=step, freq_hz=grid, resonance=resonance)
        both = np.stack([s.normalised_plus, s.normalised_minus])     # (2, out, par, resp)
        # a lost response (NaN where the nominal exists) counts as most sensitive
        present = np.isfinite(s.R)[None, :, None, :]
        both = np.where(np.isnan(both), np.where(present, 1.0, 0.0), both)
        return both.max(axis=(0, 1, 3))

    return sensitivity

"""The impact study's five error metrics (Table 4), the model comparison and correlations.

A simulated curve ``sim`` is compared with a participant's :class:`~seatfit.impact.segment.Corridor`
sample by sample, ``sim[i]`` at the time of the mean curve's sample ``i`` (from the impact
start). Errors are percentages, signed (model − reference)/reference except where noted::

    Err_max  = 100 (F_max,sim − F_max,ref) / F_max,ref
    Err_TTP  = 100 (TTP_sim − TTP_ref) / TTP_ref           each curve's own T_imp..T_max
    Err_imp  = 100 (I_sim − I_ref) / I_ref                 each curve's own T_imp..T_min
    Err_corr = 100 · (simulated points outside mean ± 2 SD) / (points in the window)
    Err_RMSE = 100 · sqrt(mean((sim − ref)²)) / mean(ref)   over the window

The window is the reference's ``T_imp .. T_min`` (``Corridor.window``). The simulated
curve is segmented with the same rule (:func:`~seatfit.impact.segment.segment_curve`)
from its sample 0, over its whole length: a simulated curve is given as long as it takes
to reach its own first minimum (:func:`seatfit.impact.fit.simulate_own_window`). When the
curve given has not reached it (:func:`own_minimum_reached`), Err_imp is NaN: its own
window is not known, and integrating to wherever the curve stops is not Err_imp.
(DESIGN.md lists these under ``fit/metrics.py``; they live here.)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from scipy import stats

from seatfit.errors import FitError
from seatfit.impact.segment import Corridor, segment_curve

__all__ = ["METRICS", "err_max", "err_ttp", "err_imp", "err_corr", "err_rmse", "impact_errors",
           "own_minimum_reached",
           "comparison_table", "format_comparison", "correlations", "top_correlations"]

METRICS = ("Err_max", "Err_TTP", "Err_imp", "Err_corr", "Err_RMSE")


def _pct(sim: float, ref: float, what: str) -> float:
    if ref == 0:
        raise FitError(f"{what}: the reference is 0; the percent error is undefined")
    return 100.0 * (sim - ref) / ref


def err_max(f_max_ref: float, f_max_sim: float) -> float:
    """Peak-force error, % (positive: the model over-predicts)."""
    return _pct(f_max_sim, f_max_ref, "Err_max")


def err_ttp(ttp_ref_s: float, ttp_sim_s: float) -> float:
    """Time-to-peak error, % (positive: the model peaks late)."""
    return _pct(ttp_sim_s, ttp_ref_s, "Err_TTP")


def err_imp(impulse_ref_Ns: float, impulse_sim_Ns: float) -> float:
    """Impulse error, %."""
    return _pct(impulse_sim_Ns, impulse_ref_Ns, "Err_imp")


def _window_pair(ref, sim):
    r = np.asarray(ref, dtype=float)
    s = np.asarray(sim, dtype=float)
    if r.ndim != 1 or s.shape[-1] != r.size:
        raise FitError(f"simulated curve of shape {s.shape} does not match the reference's {r.shape}")
    return r, s


def err_corr(lo, hi, sim) -> np.ndarray | float:
    """Percent of simulated points outside the corridor ``[lo, hi]`` (same samples).

    ``sim`` may be (n,) or (n_sets, n).
    """
    lo, s = _window_pair(lo, sim)
    hi = np.asarray(hi, dtype=float)
    out = (s < lo) | (s > hi)
    return 100.0 * out.mean(axis=-1)


def err_rmse(ref, sim) -> np.ndarray | float:
    """RMSE between the curves as a percent of the reference's mean force (same samples)."""
    r, s = _window_pair(ref, sim)
    mean = r.mean()
    if mean == 0:
        raise FitError("Err_RMSE: the reference's mean force is 0")
    return 100.0 * np.sqrt(np.mean((s - r) ** 2, axis=-1)) / mean


def own_minimum_reached(sim, fs: float, *, min_window_s: float = 0.01) -> bool:
    """Whether a simulated curve (from contact, sample 0) holds its own first minimum after
    its peak: the minimum the segmentation finds has its whole ±``min_window_s`` inside
    the curve, or the force there is 0 (out of contact; a force is never below 0).
    Otherwise the segmentation's "minimum" is only where the curve stops."""
    s = np.asarray(sim, dtype=float)
    seg = segment_curve(s, fs, i_imp=0, min_window_s=min_window_s, where="simulated curve")
    w = max(int(round(min_window_s * fs)), 1)
    return bool(seg.i_min + w <= s.size - 1 or seg.f_min <= 0.0)


def impact_errors(reference: Corridor, sim, *, min_window_s: float = 0.01) -> dict[str, float]:
    """The five errors of one simulated curve against a participant's corridor.

    Parameters
    ----------
    reference : Corridor
    sim : array_like, shape (n_sim,)
        Simulated force (N) at the reference's sample times, ``n_sim >= reference.i_min + 1``;
        samples past the window are used only for the simulated curve's own peak and
        minimum. Err_imp is NaN if the curve ends before its own first minimum.
    """
    s = np.asarray(sim, dtype=float)
    ref = reference.reference
    w = reference.window
    if s.ndim != 1 or s.size < w.stop:
        raise FitError(f"simulated curve needs at least {w.stop} samples (the reference window), got {s.shape}")
    seg = segment_curve(s, reference.fs, i_imp=0, min_window_s=min_window_s, where="simulated curve")
    return {
        "Err_max": err_max(ref.f_max, seg.f_max),
        "Err_TTP": err_ttp(ref.ttp_s, seg.ttp_s),
        "Err_imp": (err_imp(ref.impulse_Ns, seg.impulse_Ns)
                    if own_minimum_reached(s, reference.fs, min_window_s=min_window_s) else np.nan),
        "Err_corr": float(err_corr(reference.lo[w], reference.hi[w], s[w])),
        "Err_RMSE": float(err_rmse(reference.mean[w], s[w])),
    }


def comparison_table(errors: Mapping[str, Mapping[str, Mapping[str, float]]]) -> dict[str, dict[str, tuple[float, float, int]]]:
    """Mean ± SD (ddof = 1) of each error across participants, per model (as Table 5's data).

    Over the participants where the error is defined (finite; Err_imp is NaN where a
    curve has no first minimum): ``n`` counts them.

    Parameters
    ----------
    errors : {model: {participant: {metric: value}}}

    Returns
    -------
    {model: {metric: (mean, sd, n)}}
    """
    out = {}
    for model, per in errors.items():
        row = {}
        for m in METRICS:
            v = np.array([e[m] for e in per.values() if m in e], dtype=float)
            v = v[np.isfinite(v)]
            row[m] = (float(v.mean()) if v.size else np.nan,
                      float(v.std(ddof=1)) if v.size > 1 else np.nan, int(v.size))
        out[model] = row
    return out


def format_comparison(table: Mapping[str, Mapping[str, tuple[float, float, int]]], digits: int = 1) -> str:
    """A Markdown table: one row per model, ``mean ± SD`` per metric (%)."""
    head = "| model | " + " | ".join(f"{m} (%)" for m in METRICS) + " |"
    rule = "|---|" + "---|" * len(METRICS)
    rows = [f"| {model} | " + " | ".join(f"{row[m][0]:.{digits}f} ± {row[m][1]:.{digits}f}" for m in METRICS) + " |"
            for model, row in table.items()]
    return "\n".join([head, rule, *rows])


def correlations(errors: Mapping[str, Mapping[str, Mapping[str, float]]],
                 characteristics: Mapping[str, Mapping[str, float]],
                 names: Sequence[str] | None = None) -> dict[tuple[str, str, str], tuple[float, float, int]]:
    """Two-tailed Pearson correlation of each error with each characteristic (Tables 6–7).

    Parameters
    ----------
    errors : {model: {participant: {metric: value}}}
    characteristics : {participant: {name: value}}
    names : characteristics to use (default: every one of the first participant's).

    Returns
    -------
    {(model, metric, characteristic): (r, p, n)}; participants missing a value are left out.
    """
    if not characteristics:
        raise FitError("correlations: no participant characteristics")
    names = list(names) if names is not None else list(next(iter(characteristics.values())))
    out = {}
    for model, per in errors.items():
        ids = [p for p in per if p in characteristics]
        for m in METRICS:
            for c in names:
                x = np.array([characteristics[p].get(c, np.nan) for p in ids], dtype=float)
                y = np.array([per[p].get(m, np.nan) for p in ids], dtype=float)
                ok = np.isfinite(x) & np.isfinite(y)
                if ok.sum() < 3 or np.ptp(x[ok]) == 0 or np.ptp(y[ok]) == 0:
                    out[(model, m, c)] = (np.nan, np.nan, int(ok.sum()))
                    continue
                r, p = stats.pearsonr(x[ok], y[ok])
                out[(model, m, c)] = (float(r), float(p), int(ok.sum()))
    return out


def top_correlations(corr: Mapping[tuple[str, str, str], tuple[float, float, int]],
                     n: int = 10) -> list[tuple[str, str, str, float, float, int]]:
    """The ``n`` correlations of :func:`correlations` with the smallest p (then largest |r|).

    Returns [(model, metric, characteristic, r, p, n_participants)]; undefined ones (NaN p) left out.
    """
    rows = [(*k, *v) for k, v in corr.items() if np.isfinite(v[1])]
    rows.sort(key=lambda r: (r[4], -abs(r[3])))
    return rows[:n]

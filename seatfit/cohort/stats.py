"""Statistics across subjects and magnitudes: pure functions on fits and spectra.

* ``parameter_rows`` / ``by_magnitude``: each parameter's mean, SD (n - 1) and CV % across
  subjects at each magnitude (the y study's Tables 5-7);
* ``across_vs_mean``: "across" (fit each subject, then average) against "mean" (fit the
  mean apparent mass) per magnitude (its Table 8);
* ``frf_outliers``: robust z-score (median / MAD) of each session's distance to the median
  FRF of its magnitude, ``d = mean_f |H - H_med| / median_f |H_med|`` over the band (the
  y study dropped one subject per magnitude);
* ``magnitude_effect``: Friedman across all magnitudes and Wilcoxon matched pairs between
  each pair of magnitudes, with the direction of change (Liu & Qiu's Table 3; p-values are
  not corrected for multiple comparisons, as there);
* ``sensitivity_cases``: reduce a group of stiffnesses by 30 % in each subject's fitted
  model, compare the principal resonance before and after across subjects (Wilcoxon), and
  the cases' shifts with each other (Liu & Qiu, section 3.3).

``cohort_statistics`` gathers them into one JSON-able mapping (no NaN: a value that is
undefined is None), which the report stage stores at ``/cohort/<label>``, prints with
``seatfit report --json`` and renders (:mod:`seatfit.report.cohort`). Sessions are given as objects with ``id``, ``subject`` and ``magnitude``
(the config's SessionSpecs).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass
from itertools import combinations
from typing import Iterable, Mapping, Sequence

import numpy as np
from scipy import stats as sps

from ..jsonable import finite

MAD_SCALE = 1.4826          # MAD -> standard deviation of a normal distribution
OUTLIER_Z = 3.5             # Iglewicz & Hoaglin's cut-off for the robust (modified) z-score
DEFAULT_CASE_FACTOR = 0.7   # Liu & Qiu: stiffnesses reduced by 30 %


def magnitude_key(m) -> str:
    """A magnitude (m/s^2, or None) as the statistics' key: ``f"{m:g}"``, ``all`` for None."""
    return "all" if m is None else f"{m:g}"


# --- parameter tables ------------------------------------------------------------------

def parameter_rows(results: Iterable, sessions: Iterable) -> list[dict]:
    """One row per per-session fit: {session, subject, magnitude, params: {name: value}}.

    Fits whose unit is not a session of ``sessions`` (mean or joint fits) are skipped.
    """
    info = {s.id: s for s in sessions}
    rows = []
    for r in results:
        s = info.get(r.unit)
        if s is None:
            continue
        rows.append({"session": s.id, "subject": s.subject, "magnitude": s.magnitude,
                     "params": r.values})
    return rows


def _names(rows, names):
    if names is not None:
        return list(names)
    return list(dict.fromkeys(n for r in rows for n in r["params"]))


def magnitudes(rows) -> list:
    """The magnitudes present, in increasing order (None last)."""
    mags = {r["magnitude"] for r in rows}
    return sorted((m for m in mags if m is not None)) + ([None] if None in mags else [])


def by_magnitude(rows: Sequence[dict], names: Sequence[str] | None = None,
                 exclude: Iterable[str] = ()) -> dict[str, dict[str, dict]]:
    """{magnitude: {parameter: {mean, sd, cv_pct, n}}} across subjects (Tables 5-7).

    SD is the sample standard deviation (n - 1); CV % = 100 SD / |mean|; None where
    undefined (`mean_sd_cv`), so the tables are JSON as they are.
    """
    excluded = set(exclude)
    out = {}
    for mag in magnitudes(rows):
        group = [r for r in rows if r["magnitude"] == mag and r["session"] not in excluded]
        table = {}
        for n in _names(rows, names):
            v = [r["params"][n] for r in group if n in r["params"]]
            mean, sd, cv = mean_sd_cv(v)
            table[n] = {"mean": finite(mean), "sd": finite(sd), "cv_pct": finite(cv),
                        "n": len(v)}
        out[magnitude_key(mag)] = table
    return out


def mean_sd_cv(values) -> tuple[float, float, float]:
    """Mean, sample SD (n - 1) and CV % = 100 SD / |mean| of ``values``; NaN where undefined
    (no values; one value for SD and CV; a zero mean for CV)."""
    v = np.asarray(values, dtype=float)
    mean = float(np.mean(v)) if v.size else math.nan
    sd = float(np.std(v, ddof=1)) if v.size > 1 else math.nan
    cv = 100.0 * sd / abs(mean) if v.size > 1 and mean != 0 else math.nan
    return mean, sd, cv


def across_vs_mean(rows: Sequence[dict], mean_results: Iterable,
                   names: Sequence[str] | None = None, exclude: Iterable[str] = ()
                   ) -> dict[str, dict[str, dict]]:
    """{magnitude: {parameter: {across, mean, diff_pct}}} (the y study's Table 8).

    ``across``: the average of the per-subject fits; ``mean``: the fit of the mean FRF
    (a FitRecord with unit ``mean-<magnitude>``); ``diff_pct = 100 (mean - across) / across``.
    """
    across = by_magnitude(rows, names, exclude)
    fitted = {r.unit.removeprefix("mean-"): r for r in mean_results
              if r.unit.startswith("mean-")}
    out = {}
    for mag, table in across.items():
        r = fitted.get(mag)
        if r is None:
            continue
        out[mag] = {}
        values = r.values
        for n, s in table.items():
            m = values.get(n, math.nan)
            diff = 100.0 * (m - s["mean"]) / s["mean"] if s["mean"] else math.nan
            out[mag][n] = {"across": s["mean"], "mean": finite(m), "diff_pct": finite(diff)}
    return out


# --- outliers --------------------------------------------------------------------------

@dataclass(frozen=True)
class OutlierScore:
    session: str
    magnitude: str
    quantity: str
    distance: float          # mean |H - H_med| / median |H_med| over the band
    z: float                 # robust z of the distance within its magnitude
    flagged: bool
    reason: str = ""


def frf_distance(H: np.ndarray, H_median: np.ndarray) -> float:
    """mean_f |H - H_med| / median_f |H_med|: the relative distance to the median FRF."""
    scale = float(np.median(np.abs(H_median)))
    return float(np.mean(np.abs(H - H_median))) / scale if scale > 0 else math.inf


def robust_z(values: np.ndarray) -> np.ndarray:
    """(x - median) / (1.4826 MAD); zeros when the MAD is 0 (then nothing stands out)."""
    v = np.asarray(values, dtype=float)
    med = np.median(v)
    mad = MAD_SCALE * np.median(np.abs(v - med))
    if not mad > 0:
        return np.zeros_like(v)
    return (v - med) / mad


def frf_outliers(spectra: Mapping[str, Mapping], sessions: Iterable, quantity: str,
                 threshold: float = OUTLIER_Z) -> list[OutlierScore]:
    """Every session's distance to the median FRF of its magnitude, and whether it stands out.

    The median is taken over the complex H of the sessions at that magnitude (real and
    imaginary parts separately), on their common frequency grid. A session is flagged when
    its robust z exceeds ``threshold`` (one-sided: only unusually far sessions).
    """
    groups: dict[str, list] = {}
    for s in sessions:
        if s.id in spectra and quantity in spectra[s.id]:
            groups.setdefault(magnitude_key(s.magnitude), []).append(s.id)
    out = []
    for mag, ids in groups.items():
        H = np.array([spectra[i][quantity].H for i in ids])
        med = np.median(H.real, axis=0) + 1j * np.median(H.imag, axis=0)
        d = np.array([frf_distance(h, med) for h in H])
        z = robust_z(d) if len(ids) >= 3 else np.zeros(len(ids))
        med_d = float(np.median(d))
        for sid, di, zi in zip(ids, d, z):
            flagged = bool(zi > threshold)
            reason = (f"{quantity} at {mag} m/s^2 is {di:.3f} of the median FRF away "
                      f"(median session {med_d:.3f}; robust z {zi:.1f} > {threshold:g})"
                      if flagged else "")
            out.append(OutlierScore(sid, mag, quantity, float(di), float(zi), flagged, reason))
    return out


def flagged(scores: Iterable[OutlierScore]) -> list[OutlierScore]:
    return [s for s in scores if s.flagged]


# --- effect of magnitude ---------------------------------------------------------------

def _wilcoxon(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Two-sided Wilcoxon signed-rank statistic and p of b - a; NaN when undefined."""
    d = b - a
    if d.size < 2 or np.all(d == 0):
        return math.nan, math.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = sps.wilcoxon(b, a)
    return float(res.statistic), float(res.pvalue)


def _direction(change: float) -> str:
    """The sign of the median paired change, as a word (none for 0 or undefined)."""
    return "increase" if change > 0 else "decrease" if change < 0 else "none"


def magnitude_effect(rows: Sequence[dict], names: Sequence[str] | None = None,
                     exclude: Iterable[str] = (), alpha: float = 0.05) -> dict[str, dict]:
    """Effect of the vibration magnitude on each parameter (Liu & Qiu's Table 3).

    Returns {parameter: {"friedman": {statistic, p, n} | None, "pairs": [{from, to, n,
    statistic, p, median_change_pct, direction, significant}]}}. Subjects are matched by
    ``subject``; Friedman uses the subjects with a (non-excluded) fit at every magnitude,
    each Wilcoxon pair the subjects with both. ``direction`` is the sign of the median
    relative paired change from the lower to the higher magnitude (``median_change_pct``).
    """
    excluded = set(exclude)
    mags = magnitudes(rows)
    table: dict[tuple, dict] = {}
    for r in rows:
        if r["session"] not in excluded:
            table[(r["subject"], r["magnitude"])] = r["params"]
    subjects = sorted({s for s, _ in table})
    out = {}
    for n in _names(rows, names):
        def values(mag, subs):
            return np.array([table[(s, mag)][n] for s in subs], dtype=float)
        complete = [s for s in subjects if all((s, m) in table and n in table[(s, m)]
                                               for m in mags)]
        friedman = None
        if len(mags) >= 3 and len(complete) >= 2:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = sps.friedmanchisquare(*(values(m, complete) for m in mags))
            friedman = {"statistic": finite(res.statistic), "p": finite(res.pvalue),
                        "n": len(complete)}
        pairs = []
        for a, b in combinations(mags, 2):
            both = [s for s in subjects if (s, a) in table and (s, b) in table]
            va, vb = values(a, both), values(b, both)
            stat, p = _wilcoxon(va, vb)
            with np.errstate(divide="ignore", invalid="ignore"):
                change = 100.0 * np.median((vb - va) / va) if both else math.nan
            pairs.append({"from": magnitude_key(a), "to": magnitude_key(b), "n": len(both),
                          "statistic": finite(stat), "p": finite(p),
                          "median_change_pct": finite(change),
                          "direction": _direction(change),
                          "significant": bool(np.isfinite(p) and p < alpha)})
        out[n] = {"friedman": friedman, "pairs": pairs}
    return out


# --- sensitivity cases -----------------------------------------------------------------

def principal_resonance(freq_hz: np.ndarray, H: np.ndarray) -> np.ndarray:
    """Frequency of the largest |H| (parabolic interpolation); H (n_freq,) or (n_sets, n_freq)."""
    a = np.abs(np.atleast_2d(H))
    i = np.clip(np.argmax(a, axis=1), 1, a.shape[1] - 2)
    rows = np.arange(a.shape[0])
    y0, y1, y2 = a[rows, i - 1], a[rows, i], a[rows, i + 1]
    den = y0 - 2 * y1 + y2
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(den < 0, 0.5 * (y0 - y2) / den, 0.0)
    f = freq_hz[i] + shift * (freq_hz[1] - freq_hz[0])
    return f if np.ndim(H) == 2 else f[0]


def sensitivity_cases(model, rows: Sequence[dict], cases: Mapping[str, Sequence[str]], *,
                      freq_hz: np.ndarray, output: str = "apparent_mass",
                      factor: float = DEFAULT_CASE_FACTOR, magnitude=None,
                      exclude: Iterable[str] = (), alpha: float = 0.05) -> dict:
    """Reduce each case's stiffnesses by ``1 - factor`` in every subject's fitted model.

    Returns {"cases": {case: {params, n, f_base_median_hz, f_reduced_median_hz,
    shift_median_hz, statistic, p, significant, per_session: {session: [f0, f1]}}},
    "compare": [{a, b, statistic, p, larger_shift}]} where ``compare`` pits the cases'
    shifts against each other (Wilcoxon). ``magnitude`` restricts to one magnitude.
    """
    excluded = set(exclude)
    group = [r for r in rows if r["session"] not in excluded
             and (magnitude is None or r["magnitude"] == magnitude)]
    names = list(model.param_names)
    freq_hz = np.asarray(freq_hz, dtype=float)
    base = np.array([[r["params"][n] for n in names] for r in group], dtype=float)
    out, shifts = {}, {}
    if len(group) == 0:
        return {"cases": {}, "compare": []}
    f0 = principal_resonance(freq_hz, model.frf(freq_hz, base, outputs=[output])[output])
    for case, params in cases.items():
        unknown = [p for p in params if p not in names]
        if unknown:
            from ..errors import ConfigError
            raise ConfigError(f"sensitivity case '{case}': {', '.join(unknown)} not parameters "
                              f"of {model.name}; its parameters: {', '.join(names)}")
        reduced = base.copy()
        for p in params:
            reduced[:, names.index(p)] *= factor
        f1 = principal_resonance(freq_hz, model.frf(freq_hz, reduced, outputs=[output])[output])
        stat, p = _wilcoxon(f0, f1)
        shifts[case] = f1 - f0
        out[case] = {"params": list(params), "n": len(group),
                     "f_base_median_hz": float(np.median(f0)),
                     "f_reduced_median_hz": float(np.median(f1)),
                     "shift_median_hz": float(np.median(f1 - f0)),
                     "statistic": finite(stat), "p": finite(p),
                     "significant": bool(np.isfinite(p) and p < alpha),
                     "per_session": {r["session"]: [float(a), float(b)]
                                     for r, a, b in zip(group, f0, f1)}}
    compare = []
    for a, b in combinations(shifts, 2):
        stat, p = _wilcoxon(np.abs(shifts[a]), np.abs(shifts[b]))
        larger = a if np.median(np.abs(shifts[a])) > np.median(np.abs(shifts[b])) else b
        compare.append({"a": a, "b": b, "statistic": finite(stat), "p": finite(p),
                        "larger_shift": larger})
    return {"cases": out, "compare": compare}


def _only_output(model) -> str:
    names = list(model.output_names)
    if len(names) != 1:
        from ..errors import ConfigError
        raise ConfigError(f"sensitivity cases: {model.name} has outputs {', '.join(names)}; "
                          "name the one to compare")
    return names[0]


# --- everything, for the report --------------------------------------------------------

def cohort_statistics(sessions: Sequence, spectra: Mapping[str, Mapping], results: Sequence,
                      *, quantity: str, mean_results: Sequence = (), model=None,
                      cases: Mapping[str, Sequence[str]] | None = None,
                      exclude_outliers: bool = False, outlier_z: float = OUTLIER_Z,
                      names: Sequence[str] | None = None, alpha: float = 0.05,
                      factor: float = DEFAULT_CASE_FACTOR, output: str | None = None) -> dict:
    """Per-magnitude tables, outliers, magnitude effects and (with ``model`` and ``cases``)
    the sensitivity cases of one run of per-session fits; JSON-able. ``output`` is the
    model output whose principal resonance the cases compare (default: the model's only
    output).

    Outliers are always listed; they are left out of the statistics only when
    ``exclude_outliers`` (the config says so).

    Keys: ``quantity``, ``n_sessions``, ``alpha``, ``outlier_z``, ``subjects`` (count),
    ``magnitudes`` (keys, m/s^2 as ``f"{m:g}"``), ``outliers`` (the flagged
    `OutlierScore` fields: session, magnitude, quantity, distance, z, flagged, reason),
    ``excluded`` (sessions), ``by_magnitude``, ``across_vs_mean``, ``magnitude_effect``
    (as their functions return them) and, with cases, ``sensitivity_cases``.
    """
    scores = frf_outliers(spectra, sessions, quantity, outlier_z)
    excluded = [s.session for s in scores if s.flagged] if exclude_outliers else []
    rows = parameter_rows(results, sessions)
    out = {
        "quantity": quantity, "n_sessions": len(rows), "alpha": alpha, "outlier_z": outlier_z,
        "subjects": len({r["subject"] for r in rows}),
        "magnitudes": [magnitude_key(m) for m in magnitudes(rows)],
        "outliers": [{**asdict(s), "distance": finite(s.distance), "z": finite(s.z)}
                     for s in scores if s.flagged],
        "excluded": excluded,
        "by_magnitude": by_magnitude(rows, names, excluded),
        "across_vs_mean": across_vs_mean(rows, mean_results, names, excluded),
        "magnitude_effect": magnitude_effect(rows, names, excluded, alpha),
    }
    if model is not None and cases:
        freq = next(iter(next(iter(spectra.values())).values())).freq_hz
        fine = np.arange(freq[0], freq[-1], min(0.02, freq[1] - freq[0]))
        out["sensitivity_cases"] = {
            magnitude_key(m): sensitivity_cases(model, rows, cases, freq_hz=fine, magnitude=m,
                                           factor=factor, exclude=excluded, alpha=alpha,
                                           output=output or _only_output(model))
            for m in magnitudes(rows)}
    return out


def report_options(cfg) -> dict:
    """The ``report.cohort`` options of a study config (checked when it was loaded,
    `seatfit.config.ReportSection`) with the defaults: ``exclude_outliers`` false
    (outliers are listed, not excluded), ``outlier_z`` 3.5, ``cases`` {}, ``factor`` 0.7
    (a 30 % reduction) and ``alpha`` 0.05.
    """
    return {"exclude_outliers": False, "outlier_z": OUTLIER_Z, "cases": {},
            "factor": DEFAULT_CASE_FACTOR, "alpha": 0.05, **cfg.report.cohort}

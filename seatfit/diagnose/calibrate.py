"""How negative a BIC change chance alone buys: a parametric bootstrap of the baseline.

A BIC threshold of -10 assumes independent Gaussian residuals and one model tried. The
search tries many, some (an attached mass with a free frequency) able to fit a noise
bump anywhere in the band, and adjacent Welch lines are correlated. So the threshold is
calibrated on data where nothing is missing:

1. replicate data sets are drawn from the baseline's chi-square fit: its model FRF on
   every fitted line (what the judged estimates hold once the window's blurring is
   taken out, ``fit.budget``) plus complex Gaussian noise with the random error's
   standard deviation (``e |H|`` in the real and in the imaginary part) and the correlation of
   adjacent lines of the study's window, overlap and averages
   (:func:`seatfit.spectral.independence.bin_correlation`);
2. on each replicate the baseline and the candidates are refitted by chi-square, warm
   started where they stood on the real data, and the lowest ΔBIC is kept. A candidate
   kept shared across sessions (:mod:`.shared`) is refitted shared: per session it pays
   its parameters once per session, ``(n_units - 1) p ln N'`` more, which noise alone
   (about one unit of chi-square per parameter) never buys back, so its per-session
   refit could not give the replicate's lowest ΔBIC;
3. the threshold is the 5 % quantile of those lowest ΔBICs, from their mean and
   standard deviation (a normal approximation: a few replicates then suffice), and never
   less strict than ``SIGNIFICANT_DBIC``. Replicates are drawn until every candidate's
   decision is settled (its ΔBIC more than ``SETTLED_SE`` standard errors of the
   threshold from it), from ``MIN_REPLICATES`` to ``REPLICATES``: a candidate that
   lowers the BIC by thousands needs no more than two.

Only the candidates that pass the fixed bar are replicated: the threshold can only make
the bar stricter, so it matters for them alone (the search over the others is not
replicated; the calibration is the false-alarm rate of the suggestions the user sees).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np
from scipy import linalg, signal, stats

from ..effects import apply_effects
from ..fit.metrics import SIGNIFICANT_DBIC
from ..models.mechanism import build
from ..spectral.independence import bin_correlation
from .search import refit, score_fits
from .shared import shared_by_chi2

MIN_REPLICATES = 2             # replicates drawn before a decision may be settled
REPLICATES = 8                 # at most
SETTLED_SE = 3.0
FALSE_ALARM_RATE = 0.05
WINDOW_SAMPLES = 256           # the window's shape in lines does not depend on its length


@dataclass
class Calibration:
    replicates: int
    threshold: float               # ΔBIC below which a suggestion is significant
    null_min_dbic: list[float]     # the lowest ΔBIC of each replicate
    candidates: int                # how many candidates were replicated
    false_alarm_rate: float = FALSE_ALARM_RATE

    def as_json(self) -> dict:
        return {"replicates": self.replicates, "threshold": self.threshold,
                "false_alarm_rate": self.false_alarm_rate, "candidates": self.candidates,
                "null_min_dbic": self.null_min_dbic}


@functools.lru_cache(maxsize=32)
def _correlation_factor(n_lines: int, window: str, overlap: float, n_avg: int) -> np.ndarray:
    """L with L Lᵀ the lines' error correlation (a banded Toeplitz matrix)."""
    w = signal.get_window(window, WINDOW_SAMPLES, fftbins=True)
    gamma = bin_correlation(w, int(round(overlap * WINDOW_SAMPLES)), max(int(n_avg), 1))
    column = np.zeros(n_lines)
    column[:min(n_lines, gamma.size)] = gamma[:n_lines]
    try:
        return linalg.cholesky(linalg.toeplitz(column), lower=True)
    except linalg.LinAlgError:      # a truncated correlation that is not positive definite
        return np.eye(n_lines)      # lines taken as independent (the BIC counts N_eff still)


def replicate(spectra: dict, reference_pairs, rng: np.random.Generator, window: str,
              overlap: float) -> dict:
    """``spectra`` with every fitted line replaced by the baseline model plus noise
    (module docstring, step 1)."""
    out = {s: dict(by_q) for s, by_q in spectra.items()}
    for problem, fit in reference_pairs:
        x = np.array([[fit.params[n].value for n in problem.names]])
        for m, H in zip(problem.measured, problem.responses(x)):
            frf = out.get(m.session, {}).get(m.quantity)
            if frf is None or frf.random_error is None:
                continue
            take = np.searchsorted(frf.freq_hz, m.frf.freq_hz)
            L = _correlation_factor(take.size, window, overlap, frf.n_avg or 1)
            sigma = np.asarray(frf.random_error)[take] * np.abs(frf.H[take])
            noise = L @ rng.standard_normal(take.size) + 1j * (L @ rng.standard_normal(take.size))
            h = np.array(frf.H, dtype=complex)
            h[take] = H[0] + np.nan_to_num(sigma) * noise
            out[m.session][m.quantity] = replace(frf, H=h)
    return out


def threshold_from(null_min_dbic: list[float], floor: float) -> tuple[float, float]:
    """(the FALSE_ALARM_RATE quantile of the replicates' lowest ΔBIC, by the normal
    approximation and never above ``floor``; its standard error). The quantile
    ``mean + z sd`` of r normal draws has variance ``sd² (1/r + z²/(2(r-1)))``."""
    d = np.asarray(null_min_dbic, dtype=float)
    if d.size < 2 or not np.all(np.isfinite(d)):
        return floor, math.inf
    z, sd = stats.norm.ppf(FALSE_ALARM_RATE), float(d.std(ddof=1))
    q = float(d.mean() + z * sd)
    se = sd * math.sqrt(1 / d.size + z * z / (2 * (d.size - 1)))
    return (min(floor, q), se) if math.isfinite(q) else (floor, math.inf)


def settled(threshold: float, se: float, delta_bics: list[float]) -> bool:
    """Whether more replicates could change a decision: every ΔBIC lies more than
    ``SETTLED_SE`` standard errors of the threshold away from it."""
    return all(abs(d - threshold) > SETTLED_SE * se for d in delta_bics)


def calibrate(ctx, passing: list) -> Calibration:
    """The significance threshold from a parametric bootstrap of the baseline (module
    docstring; ``ctx`` the diagnosis's context in :mod:`.run`): each replicate drawn from the chi-square baseline (the joint one
    for joint candidates), the baseline and ``passing`` refitted from where they stood."""
    window, overlap = ctx.cfg.estimate.window, ctx.cfg.estimate.overlap
    null = []
    for r in range(REPLICATES):
        rng = np.random.default_rng(np.random.SeedSequence(ctx.seed, spawn_key=(7, r)))
        best = math.inf
        for joint in (False, True):
            group = [c for c in passing if c.joint == joint]
            if not group:
                continue
            ref_pairs = ctx.joint_pairs if joint else ctx.reference_pairs
            per = "joint" if joint else ctx.per
            rep = replicate(ctx.spectra, ref_pairs, rng, window, overlap)
            base = score_fits(refit(ctx.cfg, rep, ctx.model,
                                    {f.unit: f.values for _, f in ref_pairs},
                                    per=per, seed=ctx.seed, chi2=True))
            for c in group:
                model_c = build(apply_effects(ctx.spec, [c.effect]))
                starts = {f.unit: f.values for _, f in c.pairs}
                if c.shared:            # kept shared on the data: shared here too
                    pairs, values, _ = shared_by_chi2(
                        ctx.cfg, rep, model_c, starts, list(c.shared), per=per,
                        seed=ctx.seed)
                    bic = score_fits(pairs, len(values)).bic
                else:
                    bic = score_fits(refit(ctx.cfg, rep, model_c, starts, per=per,
                                           seed=ctx.seed, chi2=True)).bic
                best = min(best, bic - base.bic)
        null.append(float(best))
        threshold, se = threshold_from(null, SIGNIFICANT_DBIC)
        if len(null) >= MIN_REPLICATES and settled(threshold, se,
                                                   [c.delta_bic for c in passing]):
            break
    return Calibration(len(null), threshold, null, len(passing))

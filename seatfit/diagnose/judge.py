"""Whether a fitted candidate is believable: it matters, it is physical, it is unique.

Three judgements beyond the BIC (:mod:`.search`), each stored with the suggestion:

* **effect size** (:func:`effect_size`): how far the candidate's model curve moves from
  the baseline's, in units of the error budget, over a band and not at one line: the
  largest root-mean-square of ``|H_cand - H_base| / sigma`` over any run of
  ``MIN_BAND_INDEPENDENT`` independent lines (more lines where adjacent lines are
  correlated). Below ``MIN_EFFECT_SIGMA`` the effect is too small to matter whatever its
  BIC: a chance band that any extra freedom absorbs.
* **plausible** (:func:`implausible`): a fitted effect outside its physical range, as
  declared here per effect, is marked ``implausible`` and never ranked first: an attached
  resonance outside the band (below it the "mass" is a static stiffness, above it a
  constant), an attached or rigid mass over half the body's, a loss factor over 1, or an effect's parameter at
  a bound of its range (other than a lower bound of zero, which just removes the term: a null effect,
  judged by its size).
* **ambiguous** (:func:`ambiguity`): significant candidates within ``AMBIGUOUS_DBIC`` of
  the best are all named, with what measurement would tell them apart.
"""

from __future__ import annotations

import math

import numpy as np

from typing import TYPE_CHECKING

from ..fit.metrics import SIGNIFICANT_DBIC, at_bound

if TYPE_CHECKING:
    from .search import Candidate

MIN_BAND_INDEPENDENT = 5       # independent lines a change must cover to matter
MIN_EFFECT_SIGMA = 1.0         # ... with this rms change in units of the error budget
AMBIGUOUS_DBIC = 6.0           # "strong" evidence on Kass & Raftery's scale (2 ln B > 6)
MAX_MASS_FRACTION = 0.5        # of the body's moving mass
MAX_LOSS_FACTOR = 1.0


def effect_size(base_pairs, cand_pairs) -> float:
    """Largest band rms of the change of the model curves in error-budget units (module
    docstring); ``*_pairs`` are [(problem, FitRecord)] per unit, the same units and
    targets in both."""
    best = 0.0
    for (pb, fb), (pc, fc) in zip(base_pairs, cand_pairs):
        hb = pb.responses(np.array([[fb.params[n].value for n in pb.names]]))
        hc = pc.responses(np.array([[fc.params[n].value for n in pc.names]]))
        for m, b, c in zip(pb.measured, hb, hc):
            if m.frf.random_error is None:
                continue
            best = max(best, band_size(c[0] - b[0], m.frf))
    return best


def band_size(change: np.ndarray, frf) -> float:
    """The largest rms of ``|change| / sigma`` over ``MIN_BAND_INDEPENDENT`` independent
    lines of the measurement ``frf`` (sigma: its random error times |H|)."""
    sigma = np.asarray(frf.random_error) * np.abs(frf.H)
    with np.errstate(divide="ignore", invalid="ignore"):
        z2 = np.nan_to_num(np.abs(change) ** 2 / sigma ** 2, nan=0.0, posinf=0.0)
    fraction = frf.independent_fraction or 1.0
    width = min(z2.size, max(1, math.ceil(MIN_BAND_INDEPENDENT / fraction)))
    run = np.convolve(z2, np.ones(width) / width, mode="valid")
    return float(np.sqrt(run.max())) if run.size else 0.0


def _body_mass(spec, values: dict) -> float:
    return float(sum(values.get(b.mass, 0.0) for b in spec.bodies.values()
                     if b.moves_with is None and isinstance(b.mass, str)))


def implausible(name: str, at: str, fits, spec, baseline_values: dict,
                band_hz: tuple[float, float]) -> str | None:
    """Why a fitted effect (``name`` at ``at``; its FitRecords, one per unit) is not
    physical (module docstring), or None. Each unit's fit is judged."""
    body = _body_mass(spec, baseline_values)
    for fit in fits:
        p = {n: e.value for n, e in fit.params.items()}
        if name == "attached_mass" and f"m_a_{at}" in p:
            m, k = p[f"m_a_{at}"], p[f"k_a_{at}"]
            f0 = math.sqrt(k / m) / (2 * math.pi) if m > 0 and k > 0 else 0.0
            if not band_hz[0] <= f0 <= band_hz[1]:
                return (f"its resonance ({f0:.4g} Hz) lies outside the band "
                        f"{band_hz[0]:.4g}-{band_hz[1]:.4g} Hz")
            if body and m > MAX_MASS_FRACTION * body:
                return f"its mass ({m:.4g} kg) is over half the body's ({body:.4g} kg)"
        if name == "rigid_mass" and body and abs(p.get("m_rigid", 0.0)) > MAX_MASS_FRACTION * body:
            return f"its mass ({p['m_rigid']:.4g} kg) is over half the body's ({body:.4g} kg)"
        if name == "hysteretic_damping" and p.get(f"eta_{at}", 0.0) > MAX_LOSS_FACTOR:
            return f"its loss factor ({p[f'eta_{at}']:.4g}) is over {MAX_LOSS_FACTOR:g}"
        for n, e in fit.params.items():
            if n in baseline_values or not e.vary or not e.at_bound:
                continue                # the base model's own, fixed, or inside its range
            if not _null_term(e.value, e.lo, e.hi):
                return (f"{n} is at a bound of its range ({e.value:.4g} in "
                        f"[{e.lo:.4g}, {e.hi:.4g}])")
    return None


def _null_term(value: float, lo: float, hi: float) -> bool:
    """A parameter at a lower bound of 0 is a null term (no spring, no damper), judged
    by the effect's size, not by the bound."""
    return lo == 0 and abs(value) <= abs(hi - value)


def at_edge(value: float, lo: float, hi: float) -> bool:
    """Whether an added parameter sits on a bound of its range other than a null 0
    (``metrics.at_bound``'s tolerance): implausible, as for a fit's own flag."""
    on = bool(at_bound(np.array([value]), np.array([lo]), np.array([hi]))[0])
    return on and not _null_term(value, lo, hi)


def _separates(a, b, band_hz) -> str:
    """What measurement would tell two candidates apart (one line)."""
    if a.at != b.at and "base" not in (a.at, b.at):
        return (f"a transmissibility to {a.at} and to {b.at} would separate "
                f"{a.name} at {a.at} from {b.name} at {b.at}")
    if a.name != b.name:
        return (f"a wider band (below {band_hz[0]:.4g} Hz or above {band_hz[1]:.4g} Hz) or a "
                f"second measured quantity would separate {a.name} from {b.name}")
    return f"a second measured quantity would separate {a.name} at {a.at} from {b.at}"


def ambiguity(ranked, is_significant, band_hz) -> dict[int, str]:
    """{index in ranked: why it is ambiguous} for the significant candidates within
    ``AMBIGUOUS_DBIC`` of the best significant one (both named, module docstring)."""
    sig = [i for i, c in enumerate(ranked) if is_significant(c)]
    if len(sig) < 2:
        return {}
    best = ranked[sig[0]]
    close = [i for i in sig[1:] if ranked[i].delta_bic - best.delta_bic < AMBIGUOUS_DBIC]
    out = {i: _separates(best, ranked[i], band_hz) for i in close}
    if out:
        out[sig[0]] = "; ".join(out.values())
    return out


def significant(c: Candidate, threshold: float = SIGNIFICANT_DBIC) -> bool:
    """BIC falls by more than the threshold, the gain holds out of sample (where that can
    be checked), the effect matters (``judge.effect_size``), is physical, and no credible
    rival explains the data strongly better (:func:`mark_dominated`)."""
    return (c.delta_bic < threshold and c.holds_out is not False
            and c.effect_size >= MIN_EFFECT_SIGMA and c.implausible is None
            and c.dominated is None)


def mark_dominated(cands: list[Candidate]) -> None:
    """Mark each candidate whose BIC is more than ``AMBIGUOUS_DBIC`` above the best
    credible one's (physical, and holding out where that was checked): the data prefer
    that rival by a Bayes factor over e^3, so the weaker one is not named, even where the
    rival itself is too small to matter. A wrong effect that reshapes the model more
    than the right one and gains less (a mass at the base fitted to a loss factor's
    footprint) is then never the top suggestion."""
    credible = [c for c in cands if c.implausible is None and c.holds_out is not False
                and math.isfinite(c.delta_bic)]
    if not credible:
        return
    best = min(credible, key=lambda c: c.delta_bic)
    for c in cands:
        gap = c.delta_bic - best.delta_bic
        if c is not best and gap > AMBIGUOUS_DBIC:
            c.dominated = f"{best.name} at {best.at} fits better (ΔBIC {gap:+.1f})"


def degenerate(fits) -> bool:
    """Whether a baseline's structure degenerated in some unit (``fits``: FitRecords):
    :func:`degenerated` names a parameter of one of them."""
    return any(degenerated(f) for f in fits)


def degenerated(fit) -> list[str]:
    """A fit's masses (kg) and translational stiffnesses (N/m) on a bound of their range
    (``metrics.at_bound``): a body vanished or run to its limit to mimic what the model
    lacks (a 40 kg m3 on a 12 N/m spring for a 12.5 N/m link to ground). Dampers at 0
    are a null, not a degeneration; rotational springs (N m/rad) are not looked at."""
    return [n for n, e in fit.params.items()
            if e.vary and e.at_bound and e.units in ("kg", "N/m")]


def at_floor(cand: Candidate) -> bool:
    """Whether every unit's chi-square fit of a candidate reaches its noise floor."""
    return all(reached(f) for _, f in cand.pairs)


def reached(fit) -> bool:
    """Whether a fit's verdict says it reaches its noise floor."""
    return fit.verdict is not None and fit.verdict.noise_floor == "reached"

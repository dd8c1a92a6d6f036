"""Does a candidate's gain hold out of sample? Leave one magnitude out.

With sessions at three or more magnitudes, the baseline and a candidate are each fitted
jointly on all but one magnitude (chi-square, warm started) and score the held-out
sessions without refitting; a candidate whose held-out chi-square is not lower at every
held-out magnitude does not hold out (``Candidate.holds_out``). With two magnitudes a
held-out one is an extrapolation from a single level, at which an amplitude effect
cannot even be identified: nothing is checked.
"""

from __future__ import annotations

from ..fit.plan import plan
from ..fit.verdict import scaled_residuals
from .search import SEARCH_OBJECTIVE, clipped_start, refit


class HoldOut:
    """Leave-one-magnitude-out: fit jointly on the others, score the held-out sessions."""

    def __init__(self, cfg, spectra, seed):
        self.cfg, self.spectra, self.seed = cfg, spectra, seed
        mags = sorted({s.magnitude for s in cfg.sessions if s.magnitude is not None})
        # with two magnitudes a held-out one is an extrapolation from a single level, at
        # which an amplitude effect cannot even be identified: checked from three on
        self.folds = mags if len(mags) >= 3 else []
        self._cache: dict[str, list[float]] = {}

    def errors(self, key: str, model, start: dict) -> list[float]:
        """Held-out chi-square per magnitude for a model warm-started at ``start``."""
        if key in self._cache:
            return self._cache[key]
        out = []
        for mag in self.folds:
            train = [s for s in self.cfg.sessions if s.magnitude != mag]
            test = [s for s in self.cfg.sessions if s.magnitude == mag]
            (_, fit), = refit(self.cfg, self.spectra, model, {"*": start}, per="joint",
                              sessions=train, seed=self.seed, chi2=True)
            (_, held), = plan(self.cfg, self.spectra, model, per="joint", sessions=test,
                              starts={"*": clipped_start(model, fit.values)},
                              objective=SEARCH_OBJECTIVE, weights="inverse_variance")
            r = scaled_residuals(held, held.x0)
            out.append(float(r @ r))
        self._cache[key] = out
        return out

"""Box coordinates in which a parameter spanning decades is searched evenly.

A stiffness bounded by [0, 1e5] N/m may be 400 or 40,000: uniform starts in the linear
box almost never fall in the lower decades, and a step of a fixed size means a 1 %
change at the top and a 100 % change at the bottom. In these coordinates ``u`` in [0, 1]
(per parameter, exactly onto the bounds)::

    x = lo + (hi - lo) (b**u - 1) / (b - 1)

with ``b = hi / lo`` for ``lo > 0`` (then ``x = lo (hi/lo)**u``: log-uniform) and
``b = 10**DECADES`` for ``lo = 0`` (log-uniform over the top DECADES decades, the
bottom one compressed onto u near 0, and ``x = 0`` still reachable at ``u = 0``). A
parameter whose box spans less than a decade (``b < 10``), or that may be negative, is
linear: ``x = lo + (hi - lo) u``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BoxCoordinates", "DECADES"]

DECADES = 4.0      # the decades a [0, hi] parameter is spread over


class BoxCoordinates:
    """The map between parameters ``x`` (SI units) and ``u`` in the unit box (module doc).

    Parameters
    ----------
    lower, upper : ndarray, shape (n,), finite, lower < upper.
    """

    def __init__(self, lower: np.ndarray, upper: np.ndarray):
        lo = np.asarray(lower, dtype=float)
        hi = np.asarray(upper, dtype=float)
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo < hi)):
            raise ValueError("BoxCoordinates needs finite bounds with lower < upper")
        with np.errstate(divide="ignore"):
            base = np.where(lo > 0, hi / np.where(lo > 0, lo, 1.0), 10.0 ** DECADES)
        self.log = (lo >= 0) & (base >= 10.0)
        self.lower, self.upper = lo, hi
        self.ln_base = np.where(self.log, np.log(np.where(self.log, base, np.e)), 1.0)

    def to_x(self, u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        span = self.upper - self.lower
        curved = np.expm1(self.ln_base * u) / np.expm1(self.ln_base)
        return self.lower + span * np.where(self.log, curved, u)

    def to_u(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        t = (x - self.lower) / (self.upper - self.lower)
        curved = np.log1p(t * np.expm1(self.ln_base)) / self.ln_base
        return np.where(self.log, curved, t)

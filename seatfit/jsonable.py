"""Numbers for JSON: NaN and infinities become null, numpy scalars Python floats."""

from __future__ import annotations

import math


def finite(x) -> float | None:
    """``float(x)``, or None for None, NaN and +-inf (JSON has no such numbers)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None

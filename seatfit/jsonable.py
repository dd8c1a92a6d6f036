"""JSON-safe numbers: the one conversion every ``--json`` output and JSON record uses.

JSON has no NaN or infinity, and :mod:`json` does not know numpy scalars. :func:`finite`
turns a number (Python or numpy) into a float, or None where it is missing, NaN or
infinite. Standard library only, so that every module of the package may import it.
"""

from __future__ import annotations

import math

__all__ = ["finite"]


def finite(x) -> float | None:
    """``x`` as a Python float; None if ``x`` is None, NaN or infinite."""
    if x is None:
        return None
    value = float(x)
    return value if math.isfinite(value) else None

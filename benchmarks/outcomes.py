"""Reference code the tests and benchmarks compare seatfit with, kept out of the package:
whether two runs of the same jobs came back the same (bit for bit, wall times aside),
and the per-grid evaluation the union grid replaced."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from seatfit.cohort.engine import JobFailure
from seatfit.fit.problem import FitProblem


def same_results(a: Sequence, b: Sequence) -> bool:
    """True when two runs' outcomes (FitRecord or JobFailure each) agree bit for bit."""
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        if type(x) is not type(y):
            return False
        if isinstance(x, JobFailure):
            if (x.unit, x.message) != (y.unit, y.message):
                return False
            continue
        if (x.unit, x.model, x.value, x.nfev) != (y.unit, y.model, y.value, y.nfev):
            return False
        if x.values != y.values or not np.array_equal(x.trace, y.trace):
            return False
    return True


class PerGridProblem(FitProblem):
    """A FitProblem that evaluates the model once per distinct frequency grid: the path
    before the union grid, kept here as the reference of its equality test and the
    baseline of benchmarks/bench_8dof.py (models without softening elements)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        if not self.softening:
            by_grid: dict[bytes, list[int]] = {}
            for i, m in enumerate(self.measured):
                by_grid.setdefault(np.ascontiguousarray(m.frf.freq_hz).tobytes(), []).append(i)
            self._groups = [(self.measured[ix[0]].frf.freq_hz, [(i, None) for i in ix])
                            for ix in by_grid.values()]

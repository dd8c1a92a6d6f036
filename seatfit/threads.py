"""One BLAS thread per seatfit process.

seatfit's matrices are small (a fit's Jacobian is about 1000 x 80 at most, a model's
state matrix 16 x 16), and on them a multithreaded BLAS spends more time handing work
between threads than it saves; where processes already share the cores (two pytest
workers, cohort workers, a benchmark beside a fit) the threads oversubscribe them and
busy-wait. Measured on this 2-core machine with two other seatfit processes running:
a 1029 x 81 SVD (the shared fit's trust-region step) 15 ms with one OpenBLAS thread,
229 ms with two; the demo's second diagnose 22 s of CPU against 38.5 s.

The command line asks for one thread before numpy loads (:func:`prefer_one_blas_thread`);
a variable the user set is left as it is. Library users choose for their own process.
"""

from __future__ import annotations

import os

BLAS_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
            "VECLIB_MAXIMUM_THREADS": "1", "NUMEXPR_NUM_THREADS": "1",
            "BLIS_NUM_THREADS": "1"}


def prefer_one_blas_thread() -> None:
    """One thread for every BLAS/OpenMP library not told otherwise (read when it loads)."""
    for key, value in BLAS_ENV.items():
        os.environ.setdefault(key, value)

"""Many sessions: independent fits fanned out (local processes or Dask), statistics across
subjects and magnitudes.

``engine.run_jobs`` runs picklable :class:`engine.JobSpec` descriptions anywhere and
returns one FitRecord (or :class:`engine.JobFailure`) per job, in job order; the fit
stage (``seatfit.stages.fit``) plans them from a study config and its store.
``stats`` holds the pure statistics (per-magnitude tables, outliers, magnitude effects,
stiffness-reduction cases) the report shows.
"""

from .engine import JobFailure, JobSpec, run_jobs

__all__ = ["JobFailure", "JobSpec", "run_jobs"]

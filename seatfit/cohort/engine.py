"""Fan independent fits out to local processes or a Dask cluster; one writer keeps the store.

A job is a small, picklable :class:`JobSpec`: the config (path and YAML text), the model
name and effects, the fit unit, the optimiser and its options, the seed and the job's
place (spawn index), and the spectra the unit needs. The worker rebuilds the LinearModel
and the FitProblem itself (``models.mechanism.build`` caches derivations per process;
compiled sympy functions do not pickle), so nothing heavy crosses a process boundary.

Job ``i`` (the fit stage, ``seatfit.stages.fit``, numbers them) always draws from
``np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))``, so the results
are bit-identical whether they run in this process, in N local processes or on a Dask
cluster. Results come back in job order whatever order they finish in. A job that raises
comes back as a :class:`JobFailure` naming its unit; the other jobs still run.

Engines (``run_jobs``):

* ``jobs=1, scheduler=None``: in this process, one after the other (no overhead);
* ``jobs=N``: ``concurrent.futures.ProcessPoolExecutor`` with N workers ("forkserver"
  with seatfit preloaded on POSIX, else "spawn"), each limited to one BLAS thread (set in
  the environment before the workers start);
* ``scheduler="local"``: a ``dask.distributed.LocalCluster`` of ``jobs`` single-threaded
  worker processes; ``scheduler="tcp://host:8786"``: an existing Dask scheduler (its
  workers need seatfit installed and, for a model given as a file, the same path).
  Dask is an optional extra (``pip install "seatfit[cohort]"``), imported only here.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from ..config import StudyConfig, parse_config
from ..errors import ConfigError, FitError, SeatfitError
from ..effects import apply_effects
from ..fit.plan import plan
from ..fit.record import FitRecord
from ..fit.runner import run_fit
from ..models.mechanism import build
from ..models.spec import load_model
from ..threads import BLAS_ENV     # one BLAS thread per worker: N workers on N cores scale



@dataclass(frozen=True)
class JobSpec:
    """Everything a worker needs to run one fit; small and picklable.

    ``index`` is the job's place in the run (its random stream's spawn key);
    ``sessions`` the session ids the unit draws on and ``spectra`` their FRFs
    ({session: {quantity: FRF}}); ``targets`` the target set (TargetSpecs; None: the
    config's first).
    """

    index: int
    unit: str
    model: str
    effects: tuple[dict, ...]
    optimizer: str
    options: dict
    seed: int
    config_path: str
    config_text: str
    sessions: tuple[str, ...]
    spectra: dict = field(repr=False, default_factory=dict)
    targets: tuple | None = None

    @property
    def label(self) -> str:
        return f"{self.model} {self.unit}"


@dataclass(frozen=True)
class JobFailure:
    """A job that raised: its unit, model and place, and the one-line message."""

    unit: str
    message: str
    model: str = ""
    index: int = -1

    def __str__(self) -> str:
        return f"{self.unit} ({self.model}): {self.message}" if self.model else \
            f"{self.unit}: {self.message}"


# --- the worker side -------------------------------------------------------------------

_CONFIGS: dict[tuple[str, str], StudyConfig] = {}
_MODELS: dict[tuple[str, str], object] = {}


def _config(path: str, text: str) -> StudyConfig:
    """The study config from its text (no file access on the worker), cached per process."""
    key = (path, hashlib.sha256(text.encode()).hexdigest())
    cfg = _CONFIGS.get(key)
    if cfg is None:
        import yaml
        cfg = _CONFIGS[key] = parse_config(yaml.safe_load(text), path=Path(path), text=text)
    return cfg


def model_for(name: str, effects: tuple[dict, ...]):
    """The built model of catalog ``name`` with ``effects``, cached per process."""
    key = (name, json.dumps(list(effects), sort_keys=True, default=str))
    model = _MODELS.get(key)
    if model is None:
        model = _MODELS[key] = build(apply_effects(load_model(name), list(effects)))
    return model


def run_job(spec: JobSpec) -> FitRecord | JobFailure:
    """Rebuild the problem of one job and fit it; any exception becomes a JobFailure."""
    try:
        cfg = _config(spec.config_path, spec.config_text)
        model = model_for(spec.model, spec.effects)
        wanted = set(spec.sessions)
        sessions = [s for s in cfg.sessions if s.id in wanted]
        problems = dict(plan(cfg, spec.spectra, model, sessions=sessions,
                             chosen=spec.targets))
        if spec.unit not in problems:
            raise FitError(f"unit '{spec.unit}' is not a fit unit of the config "
                           f"(units: {', '.join(problems)})")
        rng = np.random.default_rng(np.random.SeedSequence(spec.seed, spawn_key=(spec.index,)))
        return run_fit(problems[spec.unit], optimizer=spec.optimizer, options=dict(spec.options),
                       seed=spec.seed, rng=rng, unit=spec.unit, effects=tuple(spec.effects),
                       compare_default=cfg.fit.compare_default)
    except Exception as exc:                      # noqa: BLE001 - reported, not swallowed
        return JobFailure(spec.unit, _one_line(exc), spec.model, spec.index)


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    head = text[0] if text else ""
    return head if isinstance(exc, SeatfitError) else f"{type(exc).__name__}: {head}"


def _init_worker() -> None:
    os.environ.update(BLAS_ENV)


@contextlib.contextmanager
def _blas_env():
    """Workers started inside inherit one BLAS thread (read when numpy loads in them)."""
    saved = {k: os.environ.get(k) for k in BLAS_ENV}
    os.environ.update(BLAS_ENV)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


# --- the parent side -------------------------------------------------------------------

def _progress(progress, total: int):
    """progress: None, True (a tqdm bar of finished fits on stderr) or a callable
    ``(done, total, result)``. Returns (update(result), close())."""
    if progress is None or progress is False:
        return (lambda r: None), (lambda: None)
    if callable(progress):
        done = [0]

        def update(r):
            done[0] += 1
            progress(done[0], total, r)
        return update, (lambda: None)
    from tqdm import tqdm
    bar = tqdm(total=total, desc="fits", unit=" fit", file=sys.stderr, disable=None,
               leave=False, dynamic_ncols=True)

    def update(r):
        bar.update(1)
        if isinstance(r, JobFailure):
            bar.write(f"failed: {r}", file=sys.stderr)
    return update, bar.close


def run_jobs(job_specs: Sequence[JobSpec], *, jobs: int = 1, scheduler: str | None = None,
             progress=None) -> list[FitRecord | JobFailure]:
    """Run the jobs; one FitRecord or JobFailure per job, in the order of ``job_specs``.

    ``jobs``: local worker processes (1: in this process; more: the jobs run here until
    the time of one shows that a pool would finish the rest sooner, see
    :func:`_pool_pays`), or the number of workers of a ``scheduler="local"`` Dask
    LocalCluster. ``scheduler``: None (local processes),
    "local" or a Dask scheduler address. ``progress``: see ``_progress``.
    """
    specs = list(job_specs)
    if jobs < 1:
        raise ConfigError(f"--jobs {jobs}: give at least 1 worker")
    update, close = _progress(progress, len(specs))
    try:
        if not specs:
            return []
        if scheduler is not None:
            return _run_dask(specs, jobs, scheduler, update)
        out = []
        for spec in specs:
            t0 = time.perf_counter()
            out.append(run_job(spec))
            update(out[-1])
            left = specs[len(out):]
            if jobs > 1 and left and _pool_pays(time.perf_counter() - t0, len(left), jobs):
                return out + _run_processes(left, jobs, update)
        return out
    finally:
        close()


POOL_START_S = 3.0      # starting worker processes with seatfit loaded (measured 2-4 s here)


def _pool_pays(job_s: float, left: int, jobs: int) -> bool:
    """Whether ``jobs`` workers would finish ``left`` jobs of about ``job_s`` seconds
    sooner than this process, counting their start-up: ``left job_s (1 - 1/w) >
    POOL_START_S`` for w = min(jobs, left) workers. The jobs run here until it does (a
    short study never waits for a pool; the first job times the others)."""
    workers = min(jobs, left)
    return left * job_s * (1.0 - 1.0 / workers) > POOL_START_S


def _mp_context():
    """forkserver with seatfit preloaded where there is one (workers start in ~0.2 s
    instead of importing seatfit each; the server starts once per process, inside
    ``_blas_env``), else spawn. Never fork: BLAS and threads do not survive it."""
    import multiprocessing
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["seatfit.cohort.engine"])
        return ctx
    return multiprocessing.get_context("spawn")


def _collect(finished, index_of, specs, update) -> list:
    """Each finished future's FitRecord (or a JobFailure) in its job's place."""
    results: list = [None] * len(specs)
    for fut in finished:
        k = index_of(fut)
        try:
            results[k] = fut.result()
        except Exception as exc:             # noqa: BLE001 - a worker died
            results[k] = JobFailure(specs[k].unit, _one_line(exc), specs[k].model,
                                    specs[k].index)
        update(results[k])
    return results


def _run_processes(specs, jobs, update):
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with _blas_env(), ProcessPoolExecutor(max_workers=min(jobs, len(specs)),
                                          mp_context=_mp_context(),
                                          initializer=_init_worker) as pool:
        futures = {pool.submit(run_job, spec): k for k, spec in enumerate(specs)}
        return _collect(as_completed(futures), futures.__getitem__, specs, update)


def _dask():
    try:
        import distributed
    except ImportError:
        raise ConfigError("--scheduler needs Dask: pip install \"dask[distributed]\" "
                          "(or the seatfit[cohort] extra)") from None
    return distributed


def _run_dask(specs, jobs, scheduler, update):
    distributed = _dask()
    import logging

    import dask

    with contextlib.ExitStack() as stack:
        if scheduler == "local":
            stack.enter_context(_blas_env())
            # the workers' statistical profiler samples every 10 ms: on small machines it
            # takes a good part of a core from the fits (nannies pass this to the workers)
            stack.enter_context(dask.config.set({"distributed.worker.profile.enabled": False}))
            cluster = stack.enter_context(distributed.LocalCluster(
                n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None,
                silence_logs=logging.ERROR))
            client = stack.enter_context(distributed.Client(cluster))
        else:
            try:
                client = stack.enter_context(distributed.Client(scheduler, timeout="20s"))
            except (OSError, TimeoutError) as exc:
                raise ConfigError(f"--scheduler {scheduler}: cannot reach the Dask scheduler "
                                  f"({exc}); start it or check the address") from None
        token = f"{time.time_ns():x}"
        futures = [client.submit(run_job, spec, key=f"seatfit-fit-{token}-{k}", pure=False)
                   for k, spec in enumerate(specs)]
        where = {f.key: k for k, f in enumerate(futures)}
        return _collect(distributed.as_completed(futures), lambda f: where[f.key], specs,
                        update)

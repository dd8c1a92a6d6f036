"""The fit stage: /spectra -> /fits/<fit_id> for every target set x model x fit unit.

Planning reads the config and the store (every config error fails here, before any
work); the jobs run on any engine (:func:`seatfit.cohort.engine.run_jobs`: this
process, local workers or Dask, the same bits); the finished fits are written in one
transaction.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from ..cohort.engine import JobFailure, JobSpec, model_for, run_jobs
from ..config import StudyConfig, load_config
from ..effects import parse_effect
from ..errors import FitError
from ..fit import optimizers
from ..fit.optimizers.base import check_options
from ..fit.plan import model_names, plan, target_sets
from ..fit.record import FitRecord
from ..io.store import transaction, write_provenance
from .records import next_fit_number, read_spectra, write_fits


@dataclass
class FitRun:
    """The jobs of one ``seatfit fit`` run and what came back, in job order."""

    cfg: StudyConfig
    store: Path
    seed: int
    optimizer: str
    effects: list
    specs: list[JobSpec]
    outcomes: list = field(default_factory=list)       # FitRecord | JobFailure per spec

    @property
    def results(self) -> list[FitRecord]:
        return [r for r in self.outcomes if isinstance(r, FitRecord)]

    @property
    def failures(self) -> list[JobFailure]:
        return [r for r in self.outcomes if isinstance(r, JobFailure)]

    def failure_message(self) -> str:
        """One line naming every failed unit, or ''."""
        if not self.failures:
            return ""
        n = len(self.failures)
        return (f"{n} of {len(self.outcomes)} fit{'s' if len(self.outcomes) > 1 else ''} "
                f"failed: " + "; ".join(str(f) for f in self.failures))


def plan_jobs(config_path: str | Path, models: str | None = None, optimizer: str | None = None,
              seed: int | None = None, store: str | Path | None = None,
              add_effects: tuple[str, ...] = (), spectra: dict | None = None) -> FitRun:
    """The job specs of ``seatfit fit``: every target set x model x fit unit; job i has
    random stream i.

    Everything that can fail on the config (unknown optimiser, option, model, target)
    fails here, before any work. ``fit.options`` belong to the config's optimiser: an
    ``optimizer`` other than the config's runs with its own defaults. ``spectra``
    (default: the store's) lets ``seatfit run`` plan before the store is written.
    """
    cfg = load_config(config_path)
    store = Path(store) if store is not None else cfg.output
    spectra = read_spectra(store) if spectra is None else spectra
    options = cfg.fit.options if optimizer in (None, cfg.fit.optimizer) else {}
    optimizer = optimizer or cfg.fit.optimizer
    seed = cfg.fit.seed if seed is None else seed
    check_options(optimizer, options, optimizers.options(optimizer))
    effects = [*cfg.model.effects, *(parse_effect(e) for e in add_effects)]
    specs = []
    for chosen in target_sets(cfg):
        for name in model_names(cfg, models):
            model = model_for(name, tuple(effects))
            for unit, problem in plan(cfg, spectra, model, chosen=chosen):
                used = _unit_sessions(cfg, unit, problem)
                specs.append(JobSpec(
                    index=len(specs), unit=unit, model=name, effects=tuple(effects),
                    optimizer=optimizer, options=dict(options), seed=seed,
                    config_path=str(cfg.path), config_text=cfg.text, sessions=used,
                    spectra={s: spectra[s] for s in used}, targets=tuple(chosen)))
    return FitRun(cfg, store, seed, optimizer, effects, specs)


def _unit_sessions(cfg: StudyConfig, unit: str, problem) -> tuple[str, ...]:
    """The config sessions a unit is made of (a mean unit: those at its magnitude)."""
    ids = {m.session for m in problem.measured}
    if ids <= {s.id for s in cfg.sessions}:
        return tuple(s.id for s in cfg.sessions if s.id in ids)
    mag = unit.removeprefix("mean-")
    return tuple(s.id for s in cfg.sessions
                 if ("all" if s.magnitude is None else f"{s.magnitude:g}") == mag)


def run_fits(config_path: str | Path, models: str | None = None,
             optimizer: str | None = None, seed: int | None = None,
             store: str | Path | None = None, add_effects: tuple[str, ...] = (),
             *, jobs: int = 1, scheduler: str | None = None, progress=None) -> FitRun:
    """Plan the fits of a config and run them on the chosen engine (nothing is written)."""
    run = plan_jobs(config_path, models, optimizer, seed, store, add_effects)
    run.outcomes = run_jobs(run.specs, jobs=jobs, scheduler=scheduler, progress=progress)
    return run


def write_run(run: FitRun, argv: list[str] | None = None) -> list[str]:
    """The finished fits of a run -> /fits/<fit_id>, in one transaction (every finished
    fit lands, whatever failed). Returns the new fit ids."""
    if not run.results:
        return []
    with transaction(run.store, study=run.cfg.study, config_text=run.cfg.text) as f:
        label = f"fit-{next_fit_number(f):03d}"        # the run is named by its first fit
        ids = write_fits(f, run.results, [label] * len(run.results))
        write_provenance(f, "fit", [run.cfg.path], run.seed, argv)
    return ids


def fit(config_path: str | Path, models: str | None = None, optimizer: str | None = None,
        seed: int | None = None, store: str | Path | None = None,
        argv: list[str] | None = None, progress: bool = False,
        add_effects: tuple[str, ...] = (), jobs: int = 1,
        scheduler: str | None = None) -> list[dict]:
    """/spectra -> /fits/<fit_id> for every target set x model x fit unit.

    ``add_effects`` are CLI effect specs ('attached_mass:at=base,f0_hz=22') applied after
    the config's model.effects. The fits run in this process, in ``jobs`` local worker
    processes, or on a Dask ``scheduler`` ('local' starts a LocalCluster); the results are
    the same bits whatever the engine. ``progress`` counts finished fits on stderr
    (terminals only). A failed fit is reported by name; the others still land.
    Returns the JSON summaries.
    """
    run = run_fits(config_path, models, optimizer, seed, store, add_effects,
                   jobs=jobs, scheduler=scheduler, progress=True if progress else None)
    ids = write_run(run, argv)
    if run.failures:
        kept = f"; the other {len(run.results)} are in {run.store}" if run.results else ""
        raise FitError(run.failure_message() + kept)
    return [replace(r, fit_id=i).as_json() for i, r in zip(ids, run.results)]

"""From a study config and the store's spectra to the FitProblems of one model.

Shared by ``seatfit fit`` and ``seatfit diagnose`` (which refits candidate models).
"""

from __future__ import annotations

from ..config import StudyConfig, TargetSpec
from ..errors import ConfigError
from ..spectral.frf import FRF
from ..spectral.reference import response_kind
from .budget import welch_quantities
from .problem import Channels, FitProblem, parameter_set, resolve_output
from .runner import fit_units


def model_names(cfg: StudyConfig, names: str | None = None) -> list[str]:
    """--model (comma-separated), else fit.models, else model.name."""
    if names:
        return [n.strip() for n in names.split(",") if n.strip()]
    if cfg.fit.models:
        return list(cfg.fit.models)
    if cfg.model.name:
        return [cfg.model.name]
    raise ConfigError(f"{cfg.path}: model.name: no model given; name one in the config or "
                      "with --model (see 'seatfit models list')")


def target_sets(cfg: StudyConfig) -> list[tuple[TargetSpec, ...]]:
    """The target sets to fit in turn: fit.target_sets, else [fit.targets or every quantity]."""
    if cfg.fit.target_sets:
        return list(cfg.fit.target_sets)
    return [cfg.fit.targets or tuple(TargetSpec(q.name) for q in cfg.estimate.quantities
                                     if q.kind != "impact")]


def targets(cfg: StudyConfig, model, chosen=None) -> list[tuple[str, str]]:
    """(quantity, model output) pairs to fit: ``chosen``, else the first target set."""
    chosen = chosen or target_sets(cfg)[0]
    return [(t.quantity, resolve_output(model, t.quantity, response_kind(cfg.quantity(t.quantity)),
                                        t.output)) for t in chosen]


def channels(cfg: StudyConfig) -> dict[str, Channels]:
    """How each vibration quantity of the config is formed from log channels (its
    input/acceleration and output/force channels and its plate mass), for channel delays.
    A reference curve is formed from no channel."""
    return {q.name: Channels(q.kind, q.input, q.output, float(q.plate_mass_kg))
            for q in cfg.estimate.quantities if q.kind not in ("impact", "reference")}


def plan(cfg: StudyConfig, spectra: dict[str, dict[str, FRF]], model, *,
         per: str | None = None, sessions=None, starts: dict[str, dict] | None = None,
         objective: str | None = None, weights: str | None = None, chosen=None,
         expected: bool = False) -> list[tuple[str, FitProblem]]:
    """[(unit, FitProblem)] for ``model``: fit.per (or ``per``) over ``sessions``.

    ``starts`` maps a unit (or ``"*"``, every unit) to start values that override
    model.initial: a warm start from an earlier fit. ``objective`` and ``weights``
    override the config's (the diagnose stage scores by chi-square); ``chosen`` is the
    target set (default: the first); ``expected``: each problem compares the model's
    expected Welch estimate by the config's window with each quantity the config's logs
    estimate by Welch's method (FitProblem's ``expected_windows``; an FRF read from a file
    is compared as it is).
    """
    units = fit_units(per or cfg.fit.per, cfg.sessions if sessions is None else sessions,
                      spectra, targets(cfg, model, chosen), channels(cfg))
    out = []
    for unit, measured in units:
        start = {**cfg.model.initial, **(starts or {}).get("*", {}),
                 **(starts or {}).get(unit, {})}
        start = {k: v for k, v in start.items() if k in model.param_names}
        parameters = parameter_set(model, cfg.model.fixed, cfg.model.bounds, start)
        out.append((unit, FitProblem(
            model, parameters, measured, objective or cfg.fit.objective,
            {} if objective else cfg.fit.objective_options, weights or cfg.fit.weights,
            linearisation=cfg.model.linearisation,
            expected_windows={q: cfg.estimate.window for q in welch_quantities(cfg)}
            if expected else None)))
    return out

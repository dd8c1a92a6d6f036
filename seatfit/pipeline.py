"""One function per stage: read the config and the store, call the stage code, write.

Each stage computes everything in memory first and writes the store last, in one
transaction, so bad input never creates or changes a store.
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np

from .config import QuantitySpec, SessionSpec, StudyConfig, TargetSpec, load_config, rerooted
from .errors import ConfigError, DataError, FitError, StoreError
from .io.logs import Log, common_clock, make_channel, read_log, si_units
from .io.files import write_atomic
from .io.store import check_store, read_group, transaction, write_provenance, write_tree
from .spectral.frf import FRF, frfs_from_tree, noverlap_for, nperseg_for
from .spectral.quality import check_apparent_mass, warnings_for
from .spectral.quantities import Settings, estimate_quantity
from .cohort.engine import fit_jobs_from_config, plan_jobs
from .fit.plan import target_sets
from .fit.runner import FitResult, result_from_tree, result_tree, summary
from .diagnose.run import diagnose as run_diagnosis
from .diagnose.residuals import nonstationary
from .diagnose.search import config_entry
from .effects.catalog import EFFECTS

# SI units each role of a quantity must have
ROLE_UNITS = {
    ("transmissibility", "input"): "m/s^2", ("transmissibility", "output"): "m/s^2",
    ("apparent_mass", "acceleration"): "m/s^2", ("apparent_mass", "force"): "N",
}


def frf_quantities(cfg: StudyConfig) -> list[QuantitySpec]:
    """The quantities estimated as FRFs (impact quantities have their own stage)."""
    return [q for q in cfg.estimate.quantities if q.kind != "impact"]


def _check_units(cfg: StudyConfig) -> None:
    problems = []
    for q in frf_quantities(cfg):
        roles = (("input", q.input), ("output", q.output)) if q.kind == "transmissibility" \
            else (("acceleration", q.input), ("force", q.output))
        for role, name in roles:
            have, _ = si_units(cfg.channels[name])
            need = ROLE_UNITS[(q.kind, role)]
            if have != need:
                problems.append(f"estimate.quantities[{q.name}].{role}: channel '{name}' is in "
                                f"{cfg.channels[name].units} but a {q.kind} {role} must be "
                                f"convertible to {need}")
    if problems:
        raise ConfigError(f"{cfg.path}: " + "; ".join(problems))


def _settings(cfg: StudyConfig) -> Settings:
    e = cfg.estimate
    return Settings(window=e.window, overlap=e.overlap, estimator=e.estimator,
                    detrend=e.detrend, segment_s=e.segment_s, averages=e.averages)


def _band(cfg: StudyConfig, q: QuantitySpec, fs: float, where: str) -> tuple[float, float]:
    band, key = (q.band_hz, f"estimate.quantities[{q.name}].band_hz") if q.band_hz \
        else (cfg.estimate.band_hz, "estimate.band_hz")
    nyquist = fs / 2.0
    if band is None:
        return 0.0, nyquist
    if band[1] > nyquist:
        raise ConfigError(f"{cfg.path}: {key}: upper limit {band[1]:g} Hz is above the Nyquist "
                          f"frequency {nyquist:g} Hz of {where} (sampled at {fs:g} Hz); "
                          "lower it")
    return band


def _quantity_frf(cfg: StudyConfig, session: SessionSpec, q: QuantitySpec,
                  logs: dict[str, Log]) -> tuple[FRF, dict]:
    where = f"session '{session.id}', quantity '{q.name}'"
    specs = [cfg.channels[q.input], cfg.channels[q.output]]
    channels = [make_channel(s, logs[s.log]) for s in specs]
    fs, (x, y), skew = common_clock(channels, where)
    settings = _settings(cfg)
    lo, hi = _band(cfg, q, fs, where)
    nperseg = nperseg_for(len(x), fs=fs, overlap=settings.overlap,
                          segment_s=settings.segment_s, averages=settings.averages)
    if nperseg > len(x) or nperseg < 8:
        raise DataError(f"{where}: the record is {len(x) / fs:.2f} s at {fs:g} Hz, too short "
                        f"for segments of {nperseg / fs:.2f} s; record longer or reduce "
                        "estimate.segment_s / estimate.averages")
    frf = estimate_quantity(q.kind, x, y, fs=fs, settings=settings,
                            plate_mass_kg=q.plate_mass_kg).band(lo, hi)
    halves = _halves(q, x, y, fs, nperseg, settings, lo, hi)
    if q.kind == "apparent_mass":
        check_apparent_mass(where, frf, q.output)
    warnings = warnings_for(where, {q.input: x, q.output: y}, frf)
    if len(frf.freq_hz) == 0:
        raise ConfigError(f"{cfg.path}: band [{lo:g}, {hi:g}] Hz of {where} holds no frequency "
                          f"line at the resolution {fs / nperseg:g} Hz; widen the band")
    attrs = {
        "kind": q.kind, "input": q.input, "output": q.output, "plate_mass_kg": q.plate_mass_kg,
        "window": settings.window, "segment": nperseg, "segment_s": nperseg / fs,
        "overlap": noverlap_for(nperseg, settings.overlap), "estimator": settings.estimator,
        "detrend": settings.detrend, "fs": fs, "df_hz": fs / nperseg, "band_hz": [lo, hi],
        "duration_s": len(x) / fs, "clock_skew_s": skew,
        "resampled_logs": ",".join(sorted(n for n in {s.log for s in specs} if logs[n].resampled)),
        "warnings": warnings,
    }
    return frf, attrs, halves


def _halves(q: QuantitySpec, x, y, fs, nperseg, settings: Settings, lo, hi) -> dict | None:
    """The FRF of each half of the record (same segment length), for the stationarity check."""
    half = len(x) // 2
    if half < 2 * nperseg:
        return None
    s = dataclasses.replace(settings, segment_s=nperseg / fs, averages=None)
    out = {}
    for name, sl in (("first", slice(0, half)), ("second", slice(half, 2 * half))):
        f = estimate_quantity(q.kind, x[sl], y[sl], fs=fs, settings=s,
                              plate_mass_kg=q.plate_mass_kg).band(lo, hi)
        out[name] = {"H": f.H, "random_error": f.random_error}
    return out


def compute_spectra(cfg: StudyConfig) -> tuple[dict[str, dict[str, tuple[FRF, dict]]], list[Path]]:
    """Every session's quantities, in memory: ({session: {quantity: (FRF, attrs)}}, inputs)."""
    _check_units(cfg)
    quantities = frf_quantities(cfg)
    if not quantities:
        raise ConfigError(f"{cfg.path}: estimate.quantities: only impact quantities here; "
                          "run 'seatfit impact' for them")
    results, inputs = {}, []
    for session in cfg.sessions:
        needed: dict[str, set[str]] = {}
        for q in quantities:
            for name in (q.input, q.output):
                ch = cfg.channels[name]
                needed.setdefault(ch.log, set()).add(ch.column)
        logs = {name: read_log(session.logs[name], sorted(cols)) for name, cols in needed.items()}
        inputs += [session.logs[name].path for name in needed]
        results[session.id] = {q.name: _quantity_frf(cfg, session, q, logs)
                               for q in quantities}
    return results, inputs


def _summary(frf: FRF, attrs: dict) -> dict:
    return {"band_hz": [float(frf.freq_hz[0]), float(frf.freq_hz[-1])],
            "df_hz": float(attrs["df_hz"]), "n_avg": int(frf.n_avg),
            "coherence_min": float(np.min(frf.coherence)),
            "coherence_median": float(np.median(frf.coherence))}


def estimate(config_path: str | Path, out: str | Path | None = None, force: bool = False,
             argv: list[str] | None = None, check=None) -> dict:
    """Raw logs -> /spectra of the store. Returns the summary the CLI prints.

    ``check`` (optional) is called with the new spectra, {session: {quantity: FRF}},
    before anything is written: 'seatfit run' plans its fits there, so a bad fit
    config fails before the store is created or changed.
    """
    cfg = load_config(config_path)
    store = Path(out) if out is not None else cfg.output
    if store.exists():
        check_store(store)          # fail before the work, not after it
    results, inputs = compute_spectra(cfg)
    if check is not None:
        check({sid: {q: frf for q, (frf, _, _) in qs.items()} for sid, qs in results.items()})
    with transaction(store, study=cfg.study, config_text=cfg.text, replace=("spectra",),
                     force=force) as f:
        root = f.create_group("spectra")
        for sid, quantities in results.items():
            group = root.create_group(sid)
            for qname, (frf, attrs, halves) in quantities.items():
                tree = frf.to_tree(attrs)
                if halves:
                    tree["halves"] = halves
                write_tree(group.create_group(qname), tree)
        write_provenance(f, "estimate", [cfg.path, *inputs], cfg.fit.seed, argv)
    return {"store": str(store),
            "sessions": {sid: {q: _summary(frf, attrs) for q, (frf, attrs, _) in qs.items()}
                         for sid, qs in results.items()},
            "warnings": [w for qs in results.values() for _, attrs, _ in qs.values()
                         for w in attrs["warnings"]]}


def plan_fits(config_path: str | Path, models: str | None = None,
              store: str | Path | None = None, spectra: dict | None = None) -> None:
    """Plan the fits of 'seatfit fit' without running them: every config error raises."""
    plan_jobs(config_path, models, store=store, spectra=spectra)


def read_spectra(store: str | Path) -> dict[str, dict[str, FRF]]:
    """/spectra of a store as {session: {quantity: FRF}}."""
    tree = read_group(Path(store), "spectra", "has no spectra; run 'seatfit estimate' first")
    return frfs_from_tree(tree)


def _existing_fits(store: Path) -> list[str]:
    import h5py
    with h5py.File(store, "r") as f:
        return list(f["fits"]) if "fits" in f else []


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
    run = fit_jobs_from_config(config_path, models, optimizer, seed, store, add_effects,
                               jobs=jobs, scheduler=scheduler,
                               progress=True if progress else None)
    ids = write_run(run, argv)
    if run.failures:
        kept = f"; the other {len(run.results)} are in {run.store}" if run.results else ""
        raise FitError(run.failure_message() + kept)
    return [summary(r, fit_id) for fit_id, r in zip(ids, run.results)]


def write_run(run, argv: list[str] | None = None) -> list[str]:
    """The finished fits of a cohort run -> /fits/<fit_id>, in one transaction (the one
    writer: every finished fit lands, whatever failed). Returns the new fit ids."""
    cfg, store, results = run.cfg, run.store, run.results
    first = len(_existing_fits(store)) + 1
    ids = [f"{first + i:03d}-{r.model}-{r.unit}" for i, r in enumerate(results)]
    if results:
        with transaction(store, study=cfg.study, config_text=cfg.text) as f:
            group = f.require_group("fits")
            for fit_id, r in zip(ids, results):
                write_tree(group.create_group(fit_id), result_tree(r, fit_id))
                group[fit_id].attrs["run"] = f"fit-{first:03d}"
                group[fit_id].attrs["targets"] = ",".join(sorted(r.gof))
            write_provenance(f, "fit", [cfg.path], run.seed, argv)
    return ids


def read_halves(store: str | Path) -> dict:
    """The half-record FRFs of /spectra (for the stationarity check), where stored."""
    tree = read_group(Path(store), "spectra", "has no spectra; run 'seatfit estimate' first")
    return {sid: {q: t["halves"] for q, t in qs.items() if q != "_attrs" and "halves" in t}
            for sid, qs in tree.items() if sid != "_attrs"}


def read_fits(store: Path) -> dict[str, "FitResult"]:
    """/fits as {fit_id: FitResult}, in the order they were made."""
    tree = read_group(Path(store), "fits", "has no fits; run 'seatfit fit' first")
    return {fid: result_from_tree(t) for fid, t in sorted(tree.items()) if fid != "_attrs"}


CANDIDATE_RUN = re.compile(r"diagnose-\d+-\d+")     # a diagnosis's candidate fits


def _baseline(fits: dict, fit_id: str | None, store: Path, primary: set[str]) -> list:
    """The fits of one run (same batch, model, effects and targets) as the chosen fit.

    Without ``fit_id``: the latest run's fits of the ``primary`` targets (the config's
    first target set: with fit.target_sets, the joint fit the others follow), else of
    the latest fit's targets. A diagnosis's candidate runs (``diagnose-NNN-K``) are never
    a default baseline (its refitted baseline, ``diagnose-NNN-baseline``, may be): a
    second ``diagnose`` judges the same baseline as the first, and gives its answer.
    """
    if fit_id is not None and fit_id not in fits:
        raise StoreError(f"{store}: no fit '{fit_id}'; fits: {', '.join(fits) or 'none'}")
    runs = _runs(store, fits)
    if fit_id is None:
        own = [fid for fid in fits if not CANDIDATE_RUN.fullmatch(runs[fid])] or list(fits)
        in_run = [fid for fid in own if runs[fid] == runs[own[-1]]]
        fit_id = ([fid for fid in in_run if set(fits[fid].gof) == primary] or in_run)[-1]
    chosen = fits[fit_id]
    return [f for fid, f in fits.items() if runs[fid] == runs[fit_id]
            and f.model == chosen.model and f.effects == chosen.effects
            and set(f.gof) == set(chosen.gof)]


def _runs(store: Path, fit_ids) -> dict[str, str]:
    """fit id -> the run it came from (its ``run`` attribute), read in one opening."""
    import h5py
    with h5py.File(store, "r") as f:
        return {fid: str(f[f"fits/{fid}"].attrs.get("run", fid)) for fid in fit_ids}


def _config_with_effect(cfg: StudyConfig, entry: dict, path: Path, store: Path) -> str:
    """The study config YAML with ``entry`` appended to model.effects, paths re-rooted;
    its output is ``store``, the store diagnosed (``--store`` or the config's output)."""
    import yaml
    raw = rerooted(cfg, path, store)
    model = raw["model"] = raw.get("model") or {}
    model["effects"] = [*(model.get("effects") or []), entry]
    header = f"# {cfg.study}: written by 'seatfit diagnose' with the effect {entry['effect']} added\n"
    return header + yaml.safe_dump(raw, sort_keys=False)


def diagnose(config_path: str | Path, fit_id: str | None = None, store: str | Path | None = None,
             write_config: str | Path | None = None, argv: list[str] | None = None,
             progress=None) -> dict:
    """Diagnose the latest fit run (or the run of ``fit_id``); keep every candidate's fit."""
    cfg = load_config(config_path)
    store = Path(store) if store is not None else cfg.output
    spectra = read_spectra(store)
    fits = read_fits(store)
    baseline = _baseline(fits, fit_id, store, {t.quantity for t in target_sets(cfg)[0]})
    # the baseline's own targets (one of fit.target_sets, say)
    specs = {t.quantity: t for ts in (cfg.fit.targets, *cfg.fit.target_sets) for t in ts}
    chosen = tuple(specs.get(q, TargetSpec(q)) for q in baseline[0].gof)
    fit_cfg = dataclasses.replace(cfg, fit=dataclasses.replace(cfg.fit, targets=chosen,
                                                               target_sets=()))
    result = run_diagnosis(fit_cfg, spectra, baseline, seed=cfg.fit.seed, progress=progress)
    stationarity = nonstationary(read_halves(store))
    out = result.as_json()
    significant = [s for s, c in zip(out["suggestions"], result.suggestions) if s["significant"]]
    text = None
    if write_config is not None:
        if not significant:
            raise FitError("diagnose: no significant suggestion, so no config was written; "
                           "the model explains the data within their random error")
        top = next(c for c in result.suggestions if c.name == significant[0]["effect"]
                   and c.at == significant[0]["at"])
        text = _config_with_effect(cfg, config_entry(top), Path(write_config), store)
    first = len(fits) + 1
    ids = [f"{first + i:03d}-{r.model}-{r.unit}" for i, r in enumerate(result.new_fits)]
    with transaction(store, study=cfg.study, config_text=cfg.text) as f:
        group = f.require_group("fits")
        block = max(len(baseline), 1)
        shift = block if result.refits else 0     # the refitted baseline comes first
        for i, (fid, r) in enumerate(zip(ids, result.new_fits)):
            write_tree(group.create_group(fid), result_tree(r, fid))
            group[fid].attrs["run"] = (f"diagnose-{first:03d}-baseline" if i < shift else
                                       f"diagnose-{first:03d}-{(i - shift) // block}")
        diag = f.require_group("diagnoses").create_group(f"{len(f['diagnoses']) + 1:03d}")
        diag.attrs.update({"json": json.dumps(out), "baseline_fits": json.dumps(
            [fid for fid, fit in fits.items() if any(fit is b for b in baseline)]),
            "trends": json.dumps(result.trends), "nonstationary": json.dumps(stationarity),
            "identifiability": json.dumps(result.identifiability)})
        write_provenance(f, "diagnose", [cfg.path], cfg.fit.seed, argv)
        if text is not None:        # inside the transaction: if it fails, the store is kept
            write_atomic(write_config, text)
    out["_notes"] = {"trends": result.trends, "identifiability": result.identifiability,
                     "nonstationary": stationarity,
                     "readings": {s["effect"]: EFFECTS[s["effect"]].reading
                                  for s in out["suggestions"]}}
    return out

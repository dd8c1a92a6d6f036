"""The impact stage: trials -> corridors -> contact laws -> errors -> store.

* :func:`estimate_impacts`: every session is a trial, its ``subject`` the participant
  id; each participant's trials give a :class:`~seatfit.impact.segment.Corridor`.
* :func:`run_impact`: the corridors, each law per participant
  (:func:`seatfit.impact.study.fit_impacts`: Table 2's parameters or fitted), then one
  store transaction replacing ``/impacts`` and ``/impact_fits`` (layout in
  :mod:`.records`; the rest of the store survives); figures only when asked for.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path

import pandas as pd

from seatfit.checks import Problems
from seatfit.config import QuantitySpec, StudyConfig, load_config
from seatfit.errors import ConfigError, DataError
from seatfit.impact.metrics import format_comparison
from seatfit.impact.segment import Corridor, corridor
from seatfit.impact.study import CHARACTERISTICS, fit_impacts
from seatfit.io.files import write_atomic
from seatfit.io.logs import make_channel, read_log, si_units
from seatfit.io.store import check_store, transaction, write_provenance
from seatfit.models.impact import Participant, law_spec_problems, resolve_laws
from seatfit.stages.records import read_impacts, write_impacts

_FLOATS = ("mass_kg",) + tuple(c for c in CHARACTERISTICS if c != "mass_kg")


def check_laws(cfg: StudyConfig) -> None:
    """Every law and effect name of the config's ``impact.laws`` and ``impact.effects`` is
    known: else one ConfigError naming each key (checked by every impact stage before
    its work; config.py knows no model names)."""
    problems = Problems(str(cfg.path), ConfigError, "config")
    for key, message in law_spec_problems(cfg.impact.laws, cfg.impact.effects):
        problems.add(key, message)
    problems.raise_if_any()


def impact_quantity(cfg: StudyConfig) -> QuantitySpec:
    """The config's one ``kind: impact`` quantity."""
    qs = [q for q in cfg.estimate.quantities if q.kind == "impact"]
    if len(qs) != 1:
        raise ConfigError(f"{cfg.path}: estimate.quantities: the impact study needs exactly one quantity "
                          f"of kind impact, found {len(qs)}")
    q = qs[0]
    units, _ = si_units(cfg.channels[q.output])
    if units != "N":
        raise ConfigError(f"{cfg.path}: estimate.quantities[{q.name}].force: channel '{q.output}' is in "
                          f"{cfg.channels[q.output].units}; an impact force must be convertible to N")
    return q


def read_participants(path: Path) -> dict[str, Participant]:
    """The participants table: ``id``, ``sex`` (male/female), ``mass_kg`` and characteristics."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: participants table not found; check estimate.quantities[].participants")
    try:
        table = pd.read_csv(path, dtype={"id": str})
    except (ValueError, pd.errors.ParserError) as exc:
        raise DataError(f"{path}: cannot be read as CSV ({str(exc).splitlines()[0]})") from None
    missing = [c for c in ("id", "sex", "mass_kg") if c not in table.columns]
    if missing:
        raise DataError(f"{path}: participants table lacks column(s) {', '.join(missing)}; "
                        f"columns: id, sex, mass_kg, {', '.join(CHARACTERISTICS[:1] + CHARACTERISTICS[2:])}")
    out = {}
    for line, row in enumerate(table.to_dict("records"), start=2):
        pid = str(row["id"]).strip()
        if not pid or "/" in pid or pid == "nan":
            raise DataError(f"{path}: line {line}: participant id {row['id']!r} must be non-empty, without '/'")
        if pid in out:
            raise DataError(f"{path}: line {line}: participant '{pid}' appears twice")
        sex = str(row["sex"]).strip().lower()
        if sex not in ("male", "female"):
            raise DataError(f"{path}: line {line}: sex {row['sex']!r} must be male or female")
        vals = {}
        for col in _FLOATS:
            v = row.get(col, math.nan)
            try:
                vals[col] = float(v)
            except (TypeError, ValueError):
                raise DataError(f"{path}: line {line}, column {col}: {v!r} is not a number") from None
        if not vals["mass_kg"] > 0:
            raise DataError(f"{path}: line {line}: mass_kg must be > 0, got {row['mass_kg']!r}")
        out[pid] = Participant(pid, sex, **vals)
    return out


def _trials(cfg: StudyConfig, q: QuantitySpec) -> tuple[dict[str, list], list[Path]]:
    """{participant: [(session id, force N, fs), ...]} in config order, and the log paths."""
    ch = cfg.channels[q.output]
    out: dict[str, list] = {}
    inputs = []
    for s in cfg.sessions:
        log = read_log(s.logs[ch.log], [ch.column])
        inputs.append(s.logs[ch.log].path)
        c = make_channel(ch, log)
        out.setdefault(s.subject, []).append((s.id, c.values, c.fs))
    return out, inputs


def estimate_impacts(cfg: StudyConfig, participants: Iterable[str] | None = None, *,
                     sessions: dict | None = None, inputs: list | None = None) -> dict[str, Corridor]:
    """Each participant's corridor from its trials (the sessions whose subject it is).

    ``participants`` restricts the work to some ids (default: every subject). If given,
    ``sessions`` receives {participant: (session ids of its trials, in corridor order)}
    and ``inputs`` the files read (for provenance).
    """
    q = impact_quantity(cfg)
    table = read_participants(q.impact.participants)
    trials, paths = _trials(cfg, q)
    if inputs is not None:
        inputs += [q.impact.participants, *paths]
    unknown = [p for p in trials if p not in table]
    if unknown:
        raise DataError(f"{q.impact.participants}: no row for subject(s) {', '.join(unknown[:5])}"
                        f"{' ...' if len(unknown) > 5 else ''}; every session's subject must be a participant id")
    wanted = list(trials) if participants is None else [p for p in participants]
    out = {}
    for pid in wanted:
        if pid not in trials:
            raise DataError(f"participant '{pid}' has no sessions in {cfg.path}")
        rows = trials[pid]
        rates = {fs for _, _, fs in rows}
        if len(rates) > 1:
            raise DataError(f"participant {pid}: trials sampled at different rates {sorted(rates)} Hz; "
                            "resample the logs to one rate")
        fs = rates.pop()
        c = corridor([f for _, f, _ in rows], fs, n_sd=q.impact.n_sd, baseline_s=q.impact.baseline_s,
                     where=f"participant {pid}")
        if sessions is not None:
            sessions[pid] = tuple(sid for sid, _, _ in rows)
        out[pid] = c
    return out


def run_impact(config_path: str | Path, store: str | Path | None = None, laws: str | Iterable[str] | None = None,
               fitted: bool | None = None, figures: str | Path | None = None,
               participants: Iterable[str] | None = None, force: bool = False,
               argv: list[str] | None = None) -> dict:
    """Config -> /impacts and /impact_fits of the store (one transaction). Returns the summary.

    ``laws`` (comma-separated or a list) and ``fitted`` override the config's ``impact``
    section; ``figures`` is a directory for the report's force figures (12 participants to an SVG) and the comparison table (none by default);
    ``participants`` restricts the run to some ids.
    """
    cfg = load_config(config_path)
    store = Path(store) if store is not None else cfg.output
    if store.exists():
        check_store(store)              # fail before the work, not after it
    q = impact_quantity(cfg)
    if isinstance(laws, str):
        laws = [s for s in laws.split(",") if s.strip()]
    check_laws(cfg)
    law_map, skipped = resolve_laws(laws if laws is not None else cfg.impact.laws, cfg.impact.effects)
    fitted = cfg.impact.fit if fitted is None else bool(fitted)
    inputs: list[Path] = []
    sessions: dict = {}
    corridors = estimate_impacts(cfg, participants, sessions=sessions, inputs=inputs)
    table = read_participants(q.impact.participants)
    res = fit_impacts(corridors, law_map, table, fitted=fitted, optimizer=cfg.impact.optimizer,
                      seed=cfg.impact.seed, skipped=skipped)
    with transaction(store, study=cfg.study, config_text=cfg.text, replace=("impacts", "impact_fits"),
                     force=force) as f:
        write_impacts(f, corridors, sessions, res,
                      {pid: table[pid].effective_mass_kg for pid in corridors})
        write_provenance(f, "impact", [cfg.path, *dict.fromkeys(inputs)], cfg.impact.seed, argv)
    out = res.as_json(corridors) | {"store": str(store)}
    if figures is not None:
        out["figures"] = _write_figures(Path(figures), store, res, len(corridors))
    return out


def _write_figures(folder: Path, store: Path, res, n_participants: int) -> list[str]:
    """The report's force figures (:func:`seatfit.report.impact.force_figures`, from the
    store just written) and the comparison table as Markdown, into ``folder``."""
    from seatfit.report.impact import force_figures

    paths = [write_atomic(folder / f.name, f.svg) for f in force_figures(read_impacts(store))]
    how = "fitted to each mean curve" if res.fitted else "Table 2's regressions"
    paths.append(write_atomic(folder / "impact_comparison.md",
                              f"# Model comparison ({n_participants} participants; parameters: {how})\n\n"
                              f"Mean ± SD across participants, %.\n\n{format_comparison(res.table)}\n"))
    return [str(p) for p in paths]

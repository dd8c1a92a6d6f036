"""The impact study end to end: trials -> corridors -> contact laws -> errors -> store.

* :func:`estimate_impacts` — every session is a trial, its ``subject`` the participant
  id; each participant's trials give a :class:`~seatfit.impact.segment.Corridor`.
* :func:`fit_impacts` — each law per participant, with Table 2's parameters
  (:func:`~seatfit.models.impact.participant_values`) or fitted to the mean curve
  (:func:`~seatfit.impact.fit.fit_law`, started from Table 2's values); the five errors,
  the comparison table (mean ± SD across participants) and Pearson correlations of each
  error with each participant characteristic (Tables 6–7).
* :func:`run_impact` — both, then one store transaction replacing ``/impacts`` and
  ``/impact_fits`` (the rest of the store survives); figures only when asked for.

Store layout::

    /impacts/<participant>            Corridor.to_tree(): t_s, mean, sd, lo, hi, trials/<i>
    /impacts/<participant>/segmentation   one row per trial: session, t_imp_s, ... (datasets)
    /impact_fits                      attrs: fitted, laws; comparison/<law> attrs <metric>_mean/_sd/_n
    /impact_fits/correlations         law, metric, characteristic, r, p, n (datasets)
    /impact_fits/<law>/<participant>  attrs: law, fitted, mass_kg, the five errors;
                                      parameters (attrs), t_s, force (the simulated curve, N)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from seatfit.config import QuantitySpec, StudyConfig, load_config
from seatfit.errors import ConfigError, DataError, ModelError
from seatfit.impact.fit import LawResult, evaluate_law, fit_law
from seatfit.impact.metrics import (METRICS, comparison_table, correlations, format_comparison,
                                    top_correlations)
from seatfit.impact.segment import Corridor, corridor
from seatfit.io.logs import make_channel, read_log, si_units
from seatfit.io.store import check_store, transaction, write_provenance, write_tree
from seatfit.jsonable import finite
from seatfit.models.impact import ContactLaw, Participant, add_effect, load_law, participant_values

__all__ = ["CHARACTERISTICS", "impact_quantity", "read_participants", "resolve_laws", "estimate_impacts",
           "fit_impacts", "ImpactResults", "run_impact"]

# Table 6-7's individual characteristics (the contact profile H0-H2 is not measured here)
CHARACTERISTICS = ("height_m", "mass_kg", "bmi_kg_m2", "tstt_cm", "pw_cm", "circ_hip_cm", "bf_pct")
_FLOATS = ("mass_kg",) + tuple(c for c in CHARACTERISTICS if c != "mass_kg")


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


def _short(name: str) -> str:
    return name.removeprefix("impact-")


def resolve_laws(specs: Iterable[str], effects: Iterable[str] = ()) -> tuple[dict[str, ContactLaw], list[str]]:
    """Law specs (``MS``, ``impact-HC``, ``HC+two_phase``) -> ({label: law}, skipped variants).

    Each of ``effects`` also makes a variant ``<law>+<effect>`` of every law; a variant the
    effect does not apply to (damping on a damped law) is skipped and listed.
    """
    laws: dict[str, ContactLaw] = {}
    for spec in specs:
        spec = str(spec).strip()
        if not spec:
            continue
        base, *chain = spec.split("+")
        law = load_law(base)
        for e in chain:
            law = add_effect(law, e)
        laws[_short(law.name)] = law
    if not laws:
        raise ModelError("no impact laws given; name some of MS, VG, HZ, HC, VO")
    skipped = []
    for label, law in list(laws.items()):
        for e in effects:
            try:
                variant = add_effect(law, e)
            except ModelError:
                skipped.append(f"{label}+{e}")
                continue
            laws.setdefault(_short(variant.name), variant)
    return laws, skipped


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


@dataclass(frozen=True)
class ImpactResults:
    """Every law's result per participant, the comparison table and the correlations."""

    fitted: bool
    laws: dict[str, ContactLaw]
    results: dict[str, dict[str, LawResult]]          # {law: {participant: LawResult}}
    errors: dict[str, dict[str, dict[str, float]]]    # {law: {participant: {metric: %}}}
    table: dict[str, dict[str, tuple[float, float, int]]]
    correlations: dict[tuple[str, str, str], tuple[float, float, int]]
    skipped: tuple[str, ...] = ()

    def top_correlations(self, n: int = 10) -> list[tuple[str, str, str, float, float, int]]:
        """The ``n`` correlations with the smallest p (then largest |r|)."""
        return top_correlations(self.correlations, n)


def fit_impacts(cfg: StudyConfig, corridors: Mapping[str, Corridor], laws: Mapping[str, ContactLaw] | Iterable[str],
                fitted: bool = False, skipped: Iterable[str] = ()) -> ImpactResults:
    """Each law against each participant's corridor: Table 2 values, or fitted."""
    q = impact_quantity(cfg)
    table = read_participants(q.impact.participants)
    if not isinstance(laws, Mapping):
        laws, more = resolve_laws(laws)
        skipped = (*skipped, *more)
    opts = cfg.impact
    results: dict[str, dict[str, LawResult]] = {}
    for label, law in laws.items():
        per = {}
        for pid, ref in corridors.items():
            who = table[pid]
            start = participant_values(law, who)
            if fitted:
                per[pid] = fit_law(law, ref, who.effective_mass_kg, start, optimizer=opts.optimizer, seed=opts.seed)
            else:
                per[pid] = evaluate_law(law, ref, who.effective_mass_kg, start)
        results[label] = per
    errors = {law: {pid: r.errors for pid, r in per.items()} for law, per in results.items()}
    chars = {pid: {c: getattr(table[pid], c) for c in CHARACTERISTICS} for pid in corridors}
    corr = correlations(errors, chars, CHARACTERISTICS)
    return ImpactResults(bool(fitted), dict(laws), results, errors, comparison_table(errors), corr,
                         tuple(skipped))


def _impact_tree(c: Corridor, sessions: tuple[str, ...] | None = None) -> dict:
    tree = c.to_tree()
    sessions = sessions or tuple(str(i) for i in range(len(c.trials)))
    fields = ("bias", "baseline_sd", "threshold", "t_imp_s", "t_max_s", "t_min_s", "f_max", "f_min",
              "ttp_s", "impulse_Ns")
    seg = {"session": np.array(sessions, dtype=str)}
    seg.update({f: np.array([getattr(s, f) for s in c.trials], dtype=float) for f in fields})
    seg["_attrs"] = {"units": "bias/baseline_sd/threshold/f_max/f_min N; t_* and ttp s (from the record start); "
                              "impulse N*s"}
    tree["segmentation"] = seg
    return tree


def _fit_tree(r: LawResult, ref: Corridor, mass_kg: float, fitted: bool) -> dict:
    attrs = {"law": r.law.name, "fitted": fitted, "mass_kg": mass_kg, **r.errors}
    if r.result is not None:
        attrs["objective"] = float(r.result.fun)
    return {"_attrs": attrs, "parameters": {"_attrs": dict(r.values)},
            "t_s": ref.t_s[:len(r.sim)], "force": r.sim}


def summary(res: ImpactResults, corridors: Mapping[str, Corridor], store: Path | None = None,
            n_top: int = 10) -> dict:
    """JSON-able: the comparison rows (law, mean ± SD of each error) and the top correlations."""
    rows = [{"law": law, **{m: {"mean": finite(v[0]), "sd": finite(v[1]), "n": v[2]} for m, v in row.items()}}
            for law, row in res.table.items()]
    top = [{"law": law, "metric": m, "characteristic": c, "r": r, "p": p, "n": n}
           for law, m, c, r, p, n in res.top_correlations(n_top)]
    out = {"fitted": res.fitted, "participants": list(corridors), "laws": list(res.laws),
           "comparison": rows, "correlations": top, "skipped": list(res.skipped)}
    if store is not None:
        out["store"] = str(store)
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
    impact_quantity(cfg)
    if isinstance(laws, str):
        laws = [s for s in laws.split(",") if s.strip()]
    law_map, skipped = resolve_laws(laws if laws is not None else cfg.impact.laws, cfg.impact.effects)
    fitted = cfg.impact.fit if fitted is None else bool(fitted)
    inputs: list[Path] = []
    sessions: dict = {}
    corridors = estimate_impacts(cfg, participants, sessions=sessions, inputs=inputs)
    res = fit_impacts(cfg, corridors, law_map, fitted, skipped)
    table = read_participants(impact_quantity(cfg).impact.participants)
    with transaction(store, study=cfg.study, config_text=cfg.text, replace=("impacts", "impact_fits"),
                     force=force) as f:
        root = f.create_group("impacts")
        for pid, c in corridors.items():
            write_tree(root.create_group(pid), _impact_tree(c, sessions.get(pid)))
        fits = f.create_group("impact_fits")
        fits.attrs.update({"fitted": res.fitted, "laws": ",".join(res.laws),
                           "metrics": ",".join(METRICS), "units": "%"})
        comp = fits.create_group("comparison")
        for law, row in res.table.items():
            write_tree(comp.create_group(law), {"_attrs": {
                **{f"{m}_mean": v[0] for m, v in row.items()}, **{f"{m}_sd": v[1] for m, v in row.items()},
                **{f"{m}_n": v[2] for m, v in row.items()}}})
        keys = sorted(res.correlations)
        write_tree(fits.create_group("correlations"), {
            "law": np.array([k[0] for k in keys], dtype=str), "metric": np.array([k[1] for k in keys], dtype=str),
            "characteristic": np.array([k[2] for k in keys], dtype=str),
            "r": np.array([res.correlations[k][0] for k in keys]), "p": np.array([res.correlations[k][1] for k in keys]),
            "n": np.array([res.correlations[k][2] for k in keys], dtype=int)})
        for law, per in res.results.items():
            g = fits.create_group(law)
            for pid, r in per.items():
                write_tree(g.create_group(pid), _fit_tree(r, corridors[pid], table[pid].effective_mass_kg, res.fitted))
        write_provenance(f, "impact", [cfg.path, *dict.fromkeys(inputs)], cfg.impact.seed, argv)
    out = summary(res, corridors, store)
    if figures is not None:
        out["figures"] = _write_figures(Path(figures), store, res, len(corridors))
    return out


def _write_figures(folder: Path, store: Path, res: "ImpactResults", n_participants: int) -> list[str]:
    """The report's force figures (:func:`seatfit.report.impact.force_figures`, from the
    store just written) and the comparison table as Markdown, into ``folder``."""
    from seatfit.io.files import write_atomic
    from seatfit.io.store import read_group
    from seatfit.report.impact import ImpactTrees, force_figures

    trees = ImpactTrees(read_group(store, "impacts", "has no impacts"),
                        read_group(store, "impact_fits", "has no impact fits"))
    paths = [write_atomic(folder / f.name, f.svg) for f in force_figures(trees)]
    how = "fitted to each mean curve" if res.fitted else "Table 2's regressions"
    paths.append(write_atomic(folder / "impact_comparison.md",
                              f"# Model comparison ({n_participants} participants; parameters: {how})\n\n"
                              f"Mean ± SD across participants, %.\n\n{format_comparison(res.table)}\n"))
    return [str(p) for p in paths]

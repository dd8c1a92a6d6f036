"""The chain of accepted effects: base model -> +effect1 -> +effect2, as the store records it.

The user's loop fits a model, diagnoses it, accepts the top effect (``diagnose
--write-config``) and fits the new config. Every stored fit says where it came from:

``parent_run``
    the run it adds one effect to: the latest earlier run, not a diagnose candidate
    run (``diagnose-NNN-K``), of the same model and target set whose effects are this
    fit's effects without the last one. "" for a fit without effects, or whose parent
    is not in the store.
``suggested_by``
    the diagnosis (``"002"``) that accepted this fit's last effect, exactly as stored,
    from that parent as its baseline; "" where none did (an effect the user added).

A rung is one run's block of fits (same run, model, effects and target set, e.g. the
per-session units); :func:`chain` follows ``parent_run`` back from the latest rung. A
refitted baseline (``diagnose-NNN-baseline``) is a run of its own and so a rung: it
stands in for the run it refitted. Pure: records in, records out.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, replace
from typing import Iterable

from ..jsonable import finite
from .record import FitRecord

CANDIDATE_RUN = re.compile(r"diagnose-\d+-\d+")     # a diagnosis's candidate fits


def is_candidate(run: str) -> bool:
    """Whether ``run`` is a diagnose candidate run (``diagnose-NNN-K``)."""
    return CANDIDATE_RUN.fullmatch(run) is not None


def canonical(effects) -> str:
    """Effects (or one effect entry) as canonical JSON: equal iff equal as stored."""
    return json.dumps(effects if isinstance(effects, dict) else list(effects),
                      sort_keys=True)


def _matches(f: FitRecord, model: str, targets: set[str], effects: str) -> bool:
    """Whether ``f`` is of ``model``, fitted to ``targets``, with ``effects`` (canonical)."""
    return f.model == model and set(f.gof) == targets and canonical(f.effects) == effects


def _in_run(fits: dict[str, FitRecord], run: str, model: str, targets: set[str],
            effects: str) -> dict[str, FitRecord]:
    return {fid: f for fid, f in fits.items()
            if f.run == run and _matches(f, model, targets, effects)}


def block(fits: dict[str, FitRecord], fit: FitRecord) -> dict[str, FitRecord]:
    """The fits of ``fit``'s run with its model, effects and target set (its rung)."""
    return _in_run(fits, fit.run, fit.model, set(fit.gof), canonical(fit.effects))


def parent_run(earlier: Iterable[FitRecord], record: FitRecord) -> str:
    """The run ``record`` adds its last effect to (module docstring), among ``earlier``
    (the store's fits in the order they were made); "" if none."""
    if not record.effects:
        return ""
    key = (record.model, set(record.gof), canonical(record.effects[:-1]))
    runs = [f.run for f in earlier if not is_candidate(f.run) and _matches(f, *key)]
    return runs[-1] if runs else ""


def suggested_by(accepted: dict[str, tuple[dict, str]], parent: str,
                 record: FitRecord) -> str:
    """The latest diagnosis whose accepted entry is ``record``'s last effect and whose
    baseline run is ``parent``; "" if none. ``accepted``: {diagnosis id: (the entry
    written to the config, the baseline run)}, for the diagnoses that wrote one."""
    if not (parent and record.effects):
        return ""
    last = canonical(record.effects[-1])
    ids = [d for d, (entry, base) in sorted(accepted.items())
           if base == parent and canonical(entry) == last]
    return ids[-1] if ids else ""


def with_lineage(record: FitRecord, earlier: list[FitRecord],
                 accepted: dict[str, tuple[dict, str]]) -> FitRecord:
    """``record`` with its ``parent_run`` and ``suggested_by`` (see the functions)."""
    parent = parent_run(earlier, record)
    return replace(record, parent_run=parent,
                   suggested_by=suggested_by(accepted, parent, record))


@dataclass(frozen=True)
class Rung:
    """One rung of the chain: a run's block of fits and where it came from.

    ``value`` is the sum of its fits' objective values (every unit's), the error the
    chain shows falling; ``effects`` are the model's effects at this rung.
    """

    run: str
    model: str
    effects: tuple[dict, ...]
    fits: dict[str, FitRecord]
    parent_run: str
    suggested_by: str
    value: float

    @classmethod
    def of(cls, fits: dict[str, FitRecord]) -> "Rung":
        """The rung of a block of fits (:func:`block`)."""
        first = next(iter(fits.values()))
        return cls(first.run, first.model, tuple(first.effects), fits, first.parent_run,
                   first.suggested_by, float(sum(f.value for f in fits.values())))

    def as_json(self) -> dict:
        return {"run": self.run, "model": self.model, "effects": list(self.effects),
                "value": finite(self.value), "parent_run": self.parent_run,
                "suggested_by": self.suggested_by}


def chain(fits: dict[str, FitRecord], targets: set[str] | None = None,
          end: str | None = None) -> list[Rung]:
    """The chain of rungs, first (the base model) to last, that ends at fit ``end``'s
    rung; [] if there is none.

    ``fits``: the store's fits in the order they were made (``read_fits``); ``end``: a
    fit id among them (``diagnose --fit``). Without ``end`` the chain ends at the latest
    run that is not a diagnose candidate run, at its fits of ``targets`` (the config's
    first target set) if it has any, else at its latest fit's. A rung's parent is the
    block of its ``parent_run`` with its model and target set and its effects but the
    last; the chain starts at the first rung without one in ``fits``.
    """
    if end is None:
        own = [fid for fid, f in fits.items() if not is_candidate(f.run)]
        if not own:
            return []
        in_run = [fid for fid in own if fits[fid].run == fits[own[-1]].run]
        end = ([fid for fid in in_run if set(fits[fid].gof) == targets] or in_run)[-1]
    rungs = [Rung.of(block(fits, fits[end]))]
    quantities = set(fits[end].gof)
    while rungs[0].parent_run and rungs[0].effects:
        r = rungs[0]
        parent = _in_run(fits, r.parent_run, r.model, quantities, canonical(r.effects[:-1]))
        if not parent or r.parent_run in {q.run for q in rungs}:   # (a hand-edited loop)
            break
        rungs.insert(0, Rung.of(parent))
    return rungs

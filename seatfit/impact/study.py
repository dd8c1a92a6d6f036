"""The impact study's comparison: each contact law against each participant's corridor.

Pure (no files): corridors, laws and the participants table in, an
:class:`ImpactResults` out: every law's result per participant (Table 2's regressions or
fitted), the five errors, the comparison table (mean ± SD across participants) and the
Pearson correlations of each error with each characteristic (Tables 6–7).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from seatfit.impact.fit import LawResult, evaluate_law, fit_law
from seatfit.impact.metrics import comparison_table, correlations, top_correlations
from seatfit.impact.segment import Corridor
from seatfit.jsonable import finite
from seatfit.models.impact import ContactLaw, Participant, participant_values

# Table 6-7's individual characteristics (the contact profile H0-H2 is not measured here)
CHARACTERISTICS = ("height_m", "mass_kg", "bmi_kg_m2", "tstt_cm", "pw_cm", "circ_hip_cm", "bf_pct")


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

    def as_json(self, participants: Iterable[str], n_top: int = 10) -> dict:
        """JSON-able: the comparison rows (law, mean ± SD of each error) and the top
        correlations (``seatfit impact --json``)."""
        rows = [{"law": law, **{m: {"mean": finite(v[0]), "sd": finite(v[1]), "n": v[2]}
                                for m, v in row.items()}}
                for law, row in self.table.items()]
        top = [{"law": law, "metric": m, "characteristic": c, "r": r, "p": p, "n": n}
               for law, m, c, r, p, n in self.top_correlations(n_top)]
        notes = [{"law": law, "participant": pid, "note": note}
                 for law, per in self.results.items() for pid, r in per.items() for note in r.notes]
        return {"fitted": self.fitted, "participants": list(participants), "laws": list(self.laws),
                "comparison": rows, "correlations": top, "skipped": list(self.skipped), "notes": notes}


def fit_impacts(corridors: Mapping[str, Corridor], laws: Mapping[str, ContactLaw],
                table: Mapping[str, Participant], *, fitted: bool = False, optimizer: str = "",
                seed: int = 0, skipped: Iterable[str] = ()) -> ImpactResults:
    """Each law against each participant's corridor: Table 2 values, or fitted (by
    ``optimizer`` with ``seed``, started from Table 2's values)."""
    results: dict[str, dict[str, LawResult]] = {}
    for label, law in laws.items():
        per = {}
        for pid, ref in corridors.items():
            who = table[pid]
            start = participant_values(law, who)
            if fitted:
                per[pid] = fit_law(law, ref, who.effective_mass_kg, start, optimizer=optimizer,
                                   seed=seed)
            else:
                per[pid] = evaluate_law(law, ref, who.effective_mass_kg, start)
        results[label] = per
    errors = {law: {pid: r.errors for pid, r in per.items()} for law, per in results.items()}
    chars = {pid: {c: getattr(table[pid], c) for c in CHARACTERISTICS} for pid in corridors}
    corr = correlations(errors, chars, CHARACTERISTICS)
    return ImpactResults(bool(fitted), dict(laws), results, errors, comparison_table(errors), corr,
                         tuple(skipped))

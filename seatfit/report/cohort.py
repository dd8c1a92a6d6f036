"""The report's cohort statistics: stored per-session fits -> `seatfit.cohort.stats` -> blocks.

A cohort is a group of per-session fits of one model (with the same effects and
objective, `tables.fit_label`) spanning at least two subjects. For each, the report shows
(after the per-magnitude tables of "Parameters across sessions"):

* outlier sessions: robust z of each session's distance to the median FRF of its
  magnitude; always listed, left out of the statistics only when the config's
  ``report.cohort.exclude_outliers`` says so;
* "across" (average of the per-subject fits) against "mean" (the fit of the mean FRF,
  units ``mean-<magnitude>`` of the same model) per magnitude (the y study's Table 8);
* the effect of magnitude on each parameter: Friedman across all magnitudes, Wilcoxon
  matched pairs between each pair, each with its statistic (χ², W), n (subjects) and p
  to 4 significant digits, and the direction (Liu & Qiu's Table 3);
* the stiffness-reduction cases of ``report.cohort.cases`` (Liu & Qiu, section 3.3).

`cohort_statistics` computes (pure, given a model builder); `cohort_blocks` renders. The
report stage stores each `Cohort` at ``/cohort/<label>`` (`Cohort.as_json`) and renders
the entries read back (`Cohort.from_json`), so the tables show the stored values.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from ..cohort import stats
from ..spectral.frf import FRF
from .blocks import Heading, Paragraph
from ..fit.record import FitRecord
from .tables import Table, fmt, per_session_fits

ARROW = {"decrease": "↓", "increase": "↑", "none": "="}


@dataclass(frozen=True)
class Session:
    """What the statistics need of a session."""

    id: str
    subject: str
    magnitude: float | None


@dataclass(frozen=True)
class Cohort:
    """The statistics of one group of per-session fits (``stats.cohort_statistics``) and
    the ids of those fits."""

    label: str
    statistics: dict
    fits: tuple[str, ...] = ()

    @property
    def excluded(self) -> frozenset[str]:
        return frozenset(self.statistics["excluded"])

    def as_json(self) -> dict:
        """{label, fits, **statistics}: as stored at /cohort/<label> and printed by
        ``seatfit report --json`` under ``cohort``."""
        return {"label": self.label, "fits": list(self.fits), **self.statistics}

    @classmethod
    def from_json(cls, entry: Mapping) -> "Cohort":
        rest = {k: v for k, v in entry.items() if k not in ("label", "fits")}
        return cls(str(entry["label"]), rest, tuple(entry["fits"]))


def cohort_statistics(fits: list[FitRecord], spectra: Mapping[str, Mapping[str, FRF]],
                      magnitudes: Mapping[str, float | None], subjects: Mapping[str, str],
                      options: Mapping, model_of: Callable[[FitRecord], object] | None = None,
                      output_of: Callable[[object], str] | None = None) -> list[Cohort]:
    """One `Cohort` per group of per-session fits spanning at least two subjects.

    ``options`` is ``stats.report_options(cfg)``; ``model_of(fit)`` builds the fit's
    model and ``output_of(model)`` names the output whose principal resonance the
    stiffness-reduction cases compare (both needed only when cases are configured).
    """
    sessions = [Session(s, subjects.get(s, ""), magnitudes[s]) for s in magnitudes]
    mean_units = {f.unit for f in fits if f.unit.startswith("mean-")}
    means = per_session_fits(fits, mean_units)
    out = []
    for label, per_session in sorted(per_session_fits(fits, magnitudes).items()):
        if len({subjects.get(s, "") for s in per_session}) < 2:
            continue
        results = list(per_session.values())
        model = None
        if options["cases"] and model_of is not None:
            model = model_of(results[0])
        s = stats.cohort_statistics(
            sessions, spectra, results, quantity=options["quantity"],
            mean_results=list(means.get(label, {}).values()), model=model,
            cases=options["cases"], exclude_outliers=options["exclude_outliers"],
            outlier_z=options["outlier_z"], alpha=options["alpha"], factor=options["factor"],
            output=output_of(model) if model is not None and output_of else None)
        out.append(Cohort(label, s, tuple(f.fit_id for f in results)))
    return out


def _outlier_table(s: dict) -> Table:
    rows = [[o["session"], o["magnitude"], fmt(o["distance"]), fmt(o["z"]),
             "excluded" if o["session"] in s["excluded"] else "kept", o["reason"]]
            for o in s["outliers"]]
    return Table(("session", "magnitude (m/s²)", "distance", "robust z", "statistics", "reason"),
                 tuple(map(tuple, rows)), (False, True, True, True, False, False),
                 "distance = mean |H − H_median| / median |H_median| over the band; robust z "
                 "= (d − median d) / (1.4826 MAD) among the sessions of that magnitude.")


def _across_table(s: dict) -> Table:
    table = s["across_vs_mean"]
    mags = list(table)
    names = list(next(iter(table.values())))
    header = ["parameter"] + [f"{h} {m}" for m in mags for h in ("across", "mean", "diff (%)")]
    rows = [[n] + [fmt(table[m][n][k]) for m in mags for k in ("across", "mean", "diff_pct")]
            for n in names]
    return Table(tuple(header), tuple(map(tuple, rows)), (False,) + (True,) * (3 * len(mags)),
                 "across: the average of the per-subject fits; mean: the fit of the mean "
                 "FRF at that magnitude (m/s²); diff = 100 (mean − across) / across.")


TEST_DIGITS = 4                 # the magnitude-effect table's statistics, p and changes


def _effect_table(s: dict) -> Table:
    """One row per parameter and test: Friedman across all magnitudes, then each
    Wilcoxon pair, with its statistic, n (subjects) and p (4 significant digits)."""
    rows = []
    for n, e in s["magnitude_effect"].items():
        fr = e["friedman"]
        if fr is not None:
            rows.append([n, "Friedman χ²", ", ".join(s["magnitudes"]), fmt(fr["n"]),
                         fmt(fr["statistic"], TEST_DIGITS), fmt(fr["p"], TEST_DIGITS), ""])
        for p in e["pairs"]:
            change = (f"{ARROW[p['direction']]} {fmt(p['median_change_pct'], TEST_DIGITS)}"
                      + (" *" if p["significant"] else ""))
            rows.append([n, "Wilcoxon W", f"{p['from']}→{p['to']}", fmt(p["n"]),
                         fmt(p["statistic"], TEST_DIGITS), fmt(p["p"], TEST_DIGITS), change])
    return Table(("parameter", "test", "magnitudes (m/s²)", "n", "statistic", "p",
                  "median change (%)"), tuple(map(tuple, rows)),
                 (False, False, False, True, True, True, False),
                 "n: subjects with a fit at every magnitude of the test. Friedman χ² "
                 "(scipy.stats.friedmanchisquare) across all magnitudes; Wilcoxon W, the "
                 "signed-rank statistic (the smaller rank sum; scipy.stats.wilcoxon, "
                 "two-sided). Change: the median paired change from the lower to the higher "
                 f"magnitude (↓ decrease, ↑ increase); * Wilcoxon p < {s['alpha']:g}, "
                 "uncorrected for multiple comparisons. Statistics, p and change to "
                 f"{TEST_DIGITS} significant digits.")


def _cases_table(mag: str, sc: dict, alpha: float) -> Table:
    rows = [[case, ", ".join(c["params"]), fmt(c["n"]), fmt(c["f_base_median_hz"]),
             fmt(c["f_reduced_median_hz"]), fmt(c["shift_median_hz"]), fmt(c["p"]),
             "yes" if c["significant"] else "no"] for case, c in sc["cases"].items()]
    compare = "".join(f" {c['a']} vs {c['b']}: larger shift {c['larger_shift']} "
                      f"(Wilcoxon p {fmt(c['p'])})." for c in sc["compare"])
    return Table(("case", "parameters", "n", "f0 median (Hz)", "reduced (Hz)", "shift (Hz)",
                  "Wilcoxon p", f"p < {alpha:g}"), tuple(map(tuple, rows)),
                 (False, False, True, True, True, True, True, False),
                 f"At {mag} m/s²: the principal resonance of each subject's fitted model before "
                 "and after the reduction." + compare)


def cohort_blocks(cohort: Cohort, anchor: str) -> list:
    """The headings, paragraphs and tables of one cohort."""
    s = cohort.statistics
    out = [Heading(2, f"Cohort statistics: {cohort.label}", anchor),
           Paragraph(f"{s['subjects']} subjects × {len(s['magnitudes'])} magnitudes "
                     f"({s['n_sessions']} per-session fits); outliers judged on {s['quantity']}.")]
    out.append(Heading(3, "Outlier sessions", f"{anchor}-outliers"))
    if s["outliers"]:
        out.append(_outlier_table(s))
    else:
        out.append(Paragraph(f"None: no session's robust z exceeds {s['outlier_z']:g}."))
    if s["excluded"]:
        out.append(Paragraph("Excluded from the statistics (report.cohort.exclude_outliers): "
                             + ", ".join(s["excluded"]) + "."))
    if s["across_vs_mean"]:
        out.append(Heading(3, "Across vs mean", f"{anchor}-across"))
        out.append(_across_table(s))
    if s["magnitude_effect"] and len(s["magnitudes"]) > 1:
        out.append(Heading(3, "Effect of magnitude", f"{anchor}-magnitude"))
        out.append(_effect_table(s))
    for mag, sc in (s.get("sensitivity_cases") or {}).items():
        if sc["cases"]:
            out.append(Heading(3, f"Stiffness-reduction cases at {mag} m/s²",
                               f"{anchor}-cases-{mag}"))
            out.append(_cases_table(mag, sc, s["alpha"]))
    return out

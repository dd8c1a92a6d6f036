"""Every console table and text block of the command line: the commands only print these.

One table formatter (:func:`table`: columns padded to their widest cell) and one number
formatter (:func:`num`); the fit report in the manner of lmfit's ``fit_report``, the model
comparison, the diagnosis, the estimate and exposure tables, ``seatfit models show``, the
sensitivity matrices and the impact study's comparison and error ladder. Functions take what the
stage functions return (JSON-able summaries) and return the text, without the final newline.
"""

from __future__ import annotations

import math

import numpy as np

from ..fit.metrics import SIGNIFICANT_DBIC
from ..fit.sensitivity import RESPONSES
from ..impact.metrics import METRICS, format_comparison


def num(value, spec: str = ".5g", missing: str = "-") -> str:
    """``value`` formatted with ``spec``; ``missing`` if it is None or a NaN or infinite float."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return missing
    return format(value, spec)


def _g(value, digits: int = 5) -> str:
    return num(value, f".{digits}g")


def table(rows: list[tuple[str, ...]], indent: str = "    ") -> list[str]:
    """The rows (the first a header) as lines, each column padded to its widest cell."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return [indent + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]


# -- estimate, fit, diagnose ---------------------------------------------------------------
def estimate(summary: dict) -> str:
    """`seatfit estimate`: a row per session and quantity (band, resolution, coherence)."""
    rows = [("session", "quantity", "band (Hz)", "df (Hz)", "averages", "coh min", "coh median")]
    for sid, quantities in summary["sessions"].items():
        for q, s in quantities.items():
            lo, hi = s["band_hz"]
            coh = ["-" if s[k] is None else f"{s[k]:.3f}"  # a reference curve, an imported FRF
                   for k in ("coherence_min", "coherence_median")]
            rows.append((sid, q, f"{lo:g}-{hi:g}", f"{s['df_hz']:.4g}",
                         "-" if s["n_avg"] is None else str(s["n_avg"]), *coh))
    return "\n".join(table(rows, indent=""))


def exposure(out: dict) -> str:
    """`seatfit exposure`: a row per session and weighted channel, SI units, k stated."""
    rows = [("session", "channel", "weighting", "axis", "k", "a_w (m/s^2)", "MTVV (m/s^2)",
             "VDV (m/s^1.75)", "eVDV (m/s^1.75)", "crest")]
    for r in out["rows"]:
        rows.append((r["session"], r["channel"], r["weighting"], r["axis"] or "-", _g(r["k"], 3),
                     _g(r["a_w"], 4), _g(r["mtvv"], 4), _g(r["vdv"], 4), _g(r["evdv"], 4),
                     _g(r["crest_factor"], 3)))
    notes = [f"k: {out['k_basis']}; a_w, MTVV, VDV and eVDV include k.",
             f"MTVV: maximum of the {out['running_rms_s']:g} s running rms; "
             "eVDV = 1.4 a_w T^(1/4) beside the measured VDV."]
    return "\n".join(table(rows, indent="") + notes)


def fit_report(s: dict) -> str:
    """One fit's summary (as `runner.summary` makes it) as text."""
    lines = [f"[[Fit {s['fit_id']}]]",
             f"    model        {s['model']}   unit {s['unit']}",
             f"    objective    {s['objective']['name']} = {_g(s['objective']['value'], 6)}",
             f"    evaluations  {s['nfev']}   wall {s['wall_s']:.2f} s",
             f"    AIC {_g(s['aic'], 6)}   BIC {_g(s['bic'], 6)}"]
    lines += verdict_lines(s.get("verdict"))
    lines += [f"    warning: {w}" for w in s.get("warnings", [])]
    lines.append("[[Goodness of fit]]")
    rows = [("quantity", "session", "epsilon", "QE", "eps_a", "RE_avg %", "FVAL")]
    for q, by_session in s["gof"].items():
        for session, g in by_session.items():
            rows.append((q, session, _g(g["epsilon"], 4), _g(g["QE"], 4), _g(g["eps_a"], 4),
                         _g(g["RE_avg"], 4), _g(g["FVAL"], 4)))
    lines += table(rows)
    lines.append("[[Parameters]]")
    rows = [("name", "value", "stderr", "units", "bounds", "flags")]
    for name, p in s["params"].items():
        flags = [] if p["vary"] else ["fixed"]
        if p["at_bound"]:
            flags.append("at boundary")
        if p.get("at_initial"):
            flags.append("at initial value")
        se = p["stderr"]
        rel = f" ({100 * se / abs(p['value']):.1f} %)" if se is not None and p["value"] else ""
        rows.append((name, _g(p["value"], 6), ("+/- " + _g(se, 3) + rel) if se is not None else "-",
                     p["units"], f"[{_g(p['lo'])}, {_g(p['hi'])}]", ", ".join(flags)))
    lines += table(rows)
    return "\n".join(lines)


def verdict_lines(v: dict | None) -> list[str]:
    """The verdict (``fit.verdict``) in two lines: the evidence, and what it means."""
    if not v:
        return []
    parts = ["converged" if v["converged"] else
             f"NOT converged (a Gauss-Newton step would still gain {_g(v['optimality'], 2)})"]
    if v.get("hits") is not None:
        parts.append(f"{v['hits']} of {v['starts']} starts reached the best value")
    if v["noise_floor"] == "unknown":
        parts.append("noise floor unknown")
    else:
        parts.append(f"noise floor {v['noise_floor']} (chi2/nu {_g(v['chi2_ratio'], 4)}, "
                     f"expected 1 +/- {_g(v['chi2_spread'], 2)})")
    return [f"    verdict      {'; '.join(parts)}", f"                 {v['line']}"]


def comparison(summaries: list[dict]) -> str:
    """Rank models fitted to the same targets (the y study's Table 4): per unit, by BIC."""
    by_unit: dict[str, list[dict]] = {}
    for s in summaries:
        by_unit.setdefault(s["unit"], []).append(s)
    lines = ["[[Model comparison]] (best first: lowest BIC)"]
    rows = [("unit", "rank", "model", "objective", "eps_a", "RE_avg %", "BIC", "dBIC")]
    for unit, fits in by_unit.items():
        fits = sorted(fits, key=lambda s: s["bic"])
        best = fits[0]["bic"]
        for rank, s in enumerate(fits, 1):
            gofs = [g for by_s in s["gof"].values() for g in by_s.values()]
            eps_a = sum(g["eps_a"] for g in gofs) / len(gofs)
            re = sum(g["RE_avg"] for g in gofs) / len(gofs)
            rows.append((unit, str(rank), s["model"], _g(s["objective"]["value"], 5),
                         _g(eps_a, 4), _g(re, 4), _g(s["bic"], 6), f"{s['bic'] - best:+.1f}"))
    return "\n".join(lines + table(rows))


def diagnosis(out: dict, notes: dict) -> str:
    """`seatfit diagnose` as text: failures, trends, identifiability, ranked suggestions."""
    b = out["baseline"]
    lines = [f"[[Diagnosis]] baseline {b['objective']} = {_g(b['value'], 6)}"]
    if b.get("note"):
        lines.append(f"    {b['note']}:")
        lines += [f"      {r['unit']}: {_g(r['before'], 6)} ({r['optimizer']}) -> "
                  f"{_g(r['after'], 6)} ({r.get('how', 'the default strategy')})"
                  for r in b["refits"]]
    if b.get("degenerate"):
        lines.append("    its chi-square fit degenerated (a body vanished or at its limit, as "
                     "if to mimic what the model lacks); refitted over the whole box:")
        lines += [f"      {d['unit']}: {', '.join(d['at_bound'])} on a bound; chi-square "
                  f"{_g(d['before'], 6)} -> {_g(d['after'], 6)}, "
                  + ("kept" if d["kept"] else "not lower, not kept")
                  + (f" ({', '.join(d['still_at_bound'])} still on a bound)"
                     if d["still_at_bound"] else "")
                  for d in b["degenerate"]]
    lines.append("[[Failures]]")
    if out["failures"]:
        rows = [("session", "quantity", "band (Hz)", "kind", "max sigma")]
        for f in out["failures"]:
            lo, hi = f["band_hz"]
            rows.append((f["session"], f["quantity"], f"{lo:g}-{hi:g}", f["kind"],
                         f"{f['max_sigma']:.1f}"))
        lines += table(rows)
    else:
        lines.append("    none: the model is within 3 random-error sigma everywhere")
    if notes.get("trends"):
        lines.append("[[Trends with magnitude]] (t of the slope of per-session fits against magnitude)")
        lines += [f"    {k}: {v:+.2f}" for k, v in notes["trends"].items()]
    if notes.get("nonstationary"):
        lines.append("[[Stationarity]]")
        lines += [f"    {n}" for n in notes["nonstationary"]]
    if notes.get("identifiability"):
        lines.append("[[Identifiability]]")
        lines += [f"    {n}" for n in notes["identifiability"]]
    lines.append("[[Suggestions]] (best first)")
    if not out["suggestions"]:
        lines.append("    none")
    rows = [("rank", "effect", "at", "before", "after", "reduction", "dBIC", "size (sigma)",
             "significant")]
    for i, s in enumerate(out["suggestions"], 1):
        mark = "implausible" if s.get("implausible") else (
            ("yes, ambiguous" if s.get("ambiguous") else "yes") if s["significant"] else
            "no, dominated" if s.get("dominated") else "no")
        rows.append((str(i), s["effect"], s["at"], _g(s["value_before"], 5),
                     _g(s["value_after"], 5), f"{100 * s['reduction']:.0f} %",
                     f"{s['delta_bic']:.1f}", _g(s.get("effect_size_sigma"), 3), mark))
    if out["suggestions"]:
        lines += table(rows)
        for s in out["suggestions"]:
            if s.get("implausible"):
                lines.append(f"    {s['effect']} at {s['at']} is implausible: {s['implausible']}")
        top_significant = next((s for s in out["suggestions"] if s["significant"]), None)
        if top_significant and top_significant.get("ambiguous"):
            lines.append(f"    ambiguous: {top_significant['ambiguous']}")
        if out.get("calibration"):
            c = out["calibration"]
            lines.append(f"    significance: dBIC below {c['threshold']:.1f} (parametric "
                         f"bootstrap of the baseline, {c['replicates']} replicates: "
                         f"threshold at the {100 * c['false_alarm_rate']:.0f} % false-alarm quantile)")
        top = out["suggestions"][0]
        params = ", ".join(f"{k} = {_g(v, 4)}" for k, v in top["params"].items())
        lines.append(f"    top: {top['effect']} at {top['at']}: {params}")
        lines.append(f"    reading: {notes['readings'][top['effect']]}")
    return "\n".join(lines)


# -- seatfit export ------------------------------------------------------------------------
def export(summary: dict) -> str:
    """`seatfit export`: a row per file written (session, quantity, units, the fit)."""
    rows = [("file", "session", "quantity", "units", "model of fit")]
    rows += [(f["file"], f["session"], f["quantity"], f["units"], f["fit"] or "-")
             for f in summary["files"]]
    return "\n".join([*table(rows, indent=""),
                      f"wrote {len(summary['files'])} {summary['format']} files and "
                      f"export.json to {summary['out']}"])


# -- seatfit models ------------------------------------------------------------------------
def model_list(rows: list[dict]) -> str:
    """`seatfit models list`: name, degrees of freedom, description (aliases)."""
    width = max(len(r["name"]) for r in rows)
    lines = []
    for r in rows:
        alias = f" ({', '.join(r['aliases'])})" if r["aliases"] else ""
        lines.append(f"{r['name']:<{width}}  {r['n_dof']} dof  {r['description']}{alias}")
    return "\n".join(lines)


def model_show(spec, lin, out: dict) -> str:
    """`seatfit models show`: the description, parameters, outputs, and what ``out`` holds
    of modes, matrices and frequency responses."""
    lines = [f"{spec.name}: {spec.description}"]
    if spec.source:
        lines.append(f"source: {spec.source}")
    axis = f"direction {spec.direction}" if spec.direction else \
        f"plane {spec.plane}, excitation {spec.excitation}"
    lines.append(f"{axis}; coordinates: {', '.join(spec.coordinate_names)}")
    lines.append("parameters:")
    for p in spec.parameters.values():
        fixed = "" if p.vary else "  (fixed)"
        lines.append(f"  {p.name:<10} {p.value:>12.6g} {p.units:<10} "
                     f"[{p.bounds[0]:.6g}, {p.bounds[1]:.6g}]{fixed}")
    lines.append("outputs: " + ", ".join(f"{n} ({lin.output_kind(n)})" for n in lin.output_names))
    if "modes" in out:
        lines.append("coupled modes:")
        for mode in out["modes"]:
            lines.append(f"  f_d = {mode['f_hz']:8.4f} Hz   zeta = {num(mode['damping_ratio'], '.4f', 'n/a')}")
    if "uncoupled_modes" in out:
        lines.append("uncoupled (per-mass) modes:")
        for mode in out["uncoupled_modes"]:
            lines.append(f"  {mode['body']:<8} f_d = {num(mode['f_hz'], '.4f', 'n/a')} Hz   "
                         f"zeta = {num(mode['damping_ratio'], '.4f', 'n/a')}")
    if "matrices" in out:
        with np.printoptions(precision=6, suppress=True, linewidth=120):
            for key in ("M", "C", "K", "b_k", "b_c"):
                lines.append(f"{key} =\n{np.array(out['matrices'][key])}")
    if "frf" in out:
        names = list(out["frf"]["outputs"])
        lines.append("freq_hz  " + "  ".join(f"|{n}|  phase_deg" for n in names))
        for i, f in enumerate(out["frf"]["freq_hz"]):
            cells = []
            for n in names:
                o = out["frf"]["outputs"][n]
                h = complex(o["real"][i], o["imag"][i])
                cells.append(f"{abs(h):10.5g} {np.degrees(np.angle(h)):8.2f}")
            lines.append(f"{f:7.4g}  " + "  ".join(cells))
    return "\n".join(lines)


# -- seatfit sensitivity -------------------------------------------------------------------
RESPONSE_LABELS = {"f1_hz": "first resonance frequency", "f2_hz": "second resonance frequency",
                   "peak": "peak magnitude"}


def _cell(v: float, nominal: float) -> str:
    if not np.isfinite(nominal):
        return f"{'-':>9}"                 # no such response at the nominal values
    return f"{'lost':>9}" if not np.isfinite(v) else f"{v:9.2f}"


def sensitivity(result, context: dict, threshold: float) -> str:
    """`seatfit sensitivity`: per output, the responses, P (+/- step) and the ranking."""
    pct = f"{100 * result.step:g}%"
    lines = [f"sensitivity of {context['model']} ({context['source']}), +/-{pct}, "
             f"resonances from {result.resonance}, band {context['band_hz'][0]:g}-"
             f"{context['band_hz'][1]:g} Hz; P normalised per response (eq. 27)"]
    for i, out in enumerate(result.outputs):
        f1, f2, peak = result.R[i]
        fmt = lambda v, u: "none" if not np.isfinite(v) else f"{v:.3f}{u}"  # noqa: E731
        lines.append(f"\noutput {out}: f1 = {fmt(f1, ' Hz')}, f2 = {fmt(f2, ' Hz')}, "
                     f"peak = {fmt(peak, '')}")
        head = "  ".join(f"{r.replace('_hz', '') + ' +' + pct:>9} "
                         f"{r.replace('_hz', '') + ' -' + pct:>9}" for r in RESPONSES)
        lines.append(f"  {'parameter':<10} {head}".rstrip())
        pp, pm = result.normalised_plus[i], result.normalised_minus[i]
        for j, name in enumerate(result.names):
            cells = "  ".join(f"{_cell(pp[j, r], result.R[i, r])} "
                              f"{_cell(pm[j, r], result.R[i, r])}" for r in range(len(RESPONSES)))
            lines.append(f"  {name:<10} {cells}".rstrip())
        lines.append(f"  most sensitive (score >= {threshold:g}, decreasing):")
        for r, ranked in result.ranking(out, threshold).items():
            ranking = ", ".join(f"{n} ({s:.2f})" for n, s in ranked) or "-"
            lines.append(f"    {RESPONSE_LABELS[r]}: {ranking}")
    return "\n".join(lines)


# -- the impact study ----------------------------------------------------------------------
def impact(out: dict, top: int, figures) -> str:
    """`seatfit impact`: the model-comparison table, the strongest correlations, the files."""
    comparison_rows = {row["law"]: {m: (v["mean"] if v["mean"] is not None else math.nan,
                                        v["sd"] if v["sd"] is not None else math.nan, v["n"])
                                    for m, v in row.items() if m != "law"}
                       for row in out["comparison"]}
    how = "fitted to each mean curve" if out["fitted"] else "Table 2's regressions"
    lines = [f"{len(out['participants'])} participants; parameters: {how}",
             format_comparison(comparison_rows)]
    if out["skipped"]:
        lines.append(f"skipped (effect does not apply): {', '.join(out['skipped'])}")
    for law in dict.fromkeys(n["law"] for n in out.get("notes", ())):
        notes = [n for n in out["notes"] if n["law"] == law]
        lines.append(f"note: {law}, {', '.join(n['participant'] for n in notes)}: {notes[0]['note']}")
    if out["correlations"][:top]:
        lines += ["", "strongest correlations (Pearson r, two-tailed p):"]
        for c in out["correlations"][:top]:
            lines.append(f"  {c['law']:<16} {c['metric']:<9} {c['characteristic']:<12} "
                         f"r = {num(c['r'], '.3f', 'nan')}  p = {c['p']:.2g}  (n = {c['n']})")
    if out.get("figures"):
        lines.append(f"wrote {len(out['figures']) - 1} figures and the comparison table to {figures}")
    lines.append(f"wrote {out['store']}")
    return "\n".join(lines)


def impact_diagnosis(out: dict) -> str:
    """`seatfit diagnose` on an impact study: the ladder, each rung's candidates, the next config."""
    head = ("rung", "law", "added", "like", "params") + tuple(f"{m} (%)" for m in METRICS) + ("dBIC",)
    lines = [f"[[Impact diagnosis]] from {out['start']}: {len(out['participants'])} participants, "
             "every law fitted to each mean curve; errors are means across participants (%)",
             "[[Error ladder]]"]
    rows = [head]
    for k, r in enumerate(out["ladder"]):
        rows.append((str(k), r["law"], r["added"], r["like"] or "-", str(r["n_params"]))
                    + tuple(num(r["mean"][m], ".1f") for m in METRICS)
                    + (num(r.get("delta_bic"), ".1f"),))
    lines += table(rows)
    lines += [f"    {k}: {r['added']}: {r['reading']}" for k, r in enumerate(out["ladder"]) if r["reading"]]
    lines += [f"    {k}: note: {note}" for k, r in enumerate(out["ladder"]) for note in r.get("notes", ())]
    if out["ladder"] and "n_nuisance" in out["ladder"][0]:
        lines.append("    every law also fits each trial's contact-time offset and impact speed "
                     "(nuisance, in BIC; not in params)")
    for s in out["steps"]:
        lines.append(f"[[Rung {s['rung']}: candidates from {s['from']}]] (best BIC first)")
        if not s["candidates"]:
            lines.append("    none: no effect or switch left to try")
            continue
        rows = [("law", "added", "like", "params", "Err_RMSE (%)", "Err_corr (%)", "dBIC", "chosen")]
        for c in s["candidates"]:
            rows.append((c["law"], c["added"], c["like"] or "-", str(c["n_params"]),
                         num(c["mean"]["Err_RMSE"], ".1f"), num(c["mean"]["Err_corr"], ".1f"),
                         num(c["delta_bic"], ".1f"), "yes" if c["chosen"] else "no"))
        lines += table(rows)
    laws = [r["law"] for r in out["ladder"]]
    if len(laws) > 1:
        lines.append(f"[[Next]] impact.laws: [{', '.join(laws)}], impact.fit: true "
                     f"(best: {out['best']}; --write-config PATH writes that config)")
    else:
        lines.append(f"[[Next]] no candidate lowers Err_RMSE with dBIC < {SIGNIFICANT_DBIC:g}: "
                     f"{out['start']} is as far as these effects go")
    return "\n".join(lines)

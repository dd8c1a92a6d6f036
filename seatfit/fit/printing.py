"""Console fit reports in the manner of lmfit's ``fit_report``, and the model comparison."""

from __future__ import annotations

import math


def _g(value, digits: int = 5) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}g}"


def _table(rows: list[tuple[str, ...]], indent: str = "    ") -> list[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return [indent + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]


def fit_report(s: dict) -> str:
    """One fit's summary (as `runner.summary` makes it) as text."""
    lines = [f"[[Fit {s['fit_id']}]]",
             f"    model        {s['model']}   unit {s['unit']}",
             f"    objective    {s['objective']['name']} = {_g(s['objective']['value'], 6)}",
             f"    evaluations  {s['nfev']}   wall {s['wall_s']:.2f} s",
             f"    AIC {_g(s['aic'], 6)}   BIC {_g(s['bic'], 6)}"]
    lines += verdict_lines(s.get("verdict"))
    lines.append("[[Goodness of fit]]")
    rows = [("quantity", "session", "epsilon", "QE", "eps_a", "RE_avg %", "FVAL")]
    for q, by_session in s["gof"].items():
        for session, g in by_session.items():
            rows.append((q, session, _g(g["epsilon"], 4), _g(g["QE"], 4), _g(g["eps_a"], 4),
                         _g(g["RE_avg"], 4), _g(g["FVAL"], 4)))
    lines += _table(rows)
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
    lines += _table(rows)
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
    return "\n".join(lines + _table(rows))


def diagnosis(out: dict, notes: dict) -> str:
    """`seatfit diagnose` as text: failures, trends, identifiability, ranked suggestions."""
    b = out["baseline"]
    lines = [f"[[Diagnosis]] baseline {b['objective']} = {_g(b['value'], 6)}"]
    if b.get("note"):
        lines.append(f"    {b['note']}:")
        lines += [f"      {r['unit']}: {_g(r['before'], 6)} ({r['optimizer']}) -> {_g(r['after'], 6)}"
                  for r in b["refits"]]
    lines.append("[[Failures]]")
    if out["failures"]:
        rows = [("session", "quantity", "band (Hz)", "kind", "max sigma")]
        for f in out["failures"]:
            lo, hi = f["band_hz"]
            rows.append((f["session"], f["quantity"], f"{lo:g}-{hi:g}", f["kind"],
                         f"{f['max_sigma']:.1f}"))
        lines += _table(rows)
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
    rows = [("rank", "effect", "at", "before", "after", "reduction", "dBIC", "significant")]
    for i, s in enumerate(out["suggestions"], 1):
        rows.append((str(i), s["effect"], s["at"], _g(s["value_before"], 5),
                     _g(s["value_after"], 5), f"{100 * s['reduction']:.0f} %",
                     f"{s['delta_bic']:.1f}", "yes" if s["significant"] else "no"))
    if out["suggestions"]:
        lines += _table(rows)
        top = out["suggestions"][0]
        params = ", ".join(f"{k} = {_g(v, 4)}" for k, v in top["params"].items())
        lines.append(f"    top: {top['effect']} at {top['at']}: {params}")
        lines.append(f"    reading: {notes['readings'][top['effect']]}")
    return "\n".join(lines)

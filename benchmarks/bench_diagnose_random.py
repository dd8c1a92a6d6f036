"""Does ``seatfit diagnose`` name a hidden effect it was never tuned for? (issue #19)

Each study is drawn at random (diagnose_problems.py: a random truth of the family's
model -- lateral-3dof-B, foreaft-C or vertical-7dof --, band, noise level, and one
hidden effect of random kind, place and size, visible but modest, or none), written as a
study config and a store with its /spectra, fitted with the config's defaults
(`multistart`, per session) and diagnosed, exactly as a user runs `seatfit fit` and
`seatfit diagnose`. The apparent-mass families fit ``am`` by qe_complex; vertical7 fits
the four IMU transmissibilities of configs/vertical-7dof.yaml (head, trunk, thigh, leg)
as that config does (nie on the moduli). Printed:

* the confusion matrix: hidden effect (kind) x top significant suggestion (kind, or
  "none"), and how often the top suggestion also names the right place (a link: the
  right body; whether its far end and direction agree too is counted apart);
* the key parameter's error where the top suggestion is right (f0, k, mass, delay, loss
  factor; softening: the fitted kn against the one hidden);
* how many the top names with their place or names among the rivals it marks
  ambiguous (the issue's "both named, marked ambiguous");
* where the right effect is named at another place, the place oracle's chi-square
  (identifiable.place_rival: under AMBIGUOUS_DBIC these data cannot tell the places
  apart) and the share named at their place or at one so indistinguishable;
* the false-alarm rate on the controls (a significant suggestion where nothing is hidden);
* per study, how many baseline (per-session) fits reach the noise floor: where all do,
  the base model absorbs the hidden effect session by session and only a search across
  sessions (a joint fit) can find it;
* time per study and candidate fits.

The impact family (impact_problems.py: random participants, a random contact law -- MS,
HZ, VG or HC --, one hidden effect of the ladder -- damping, hertz_exponent, two_phase --
or none, and random nuisance: the contact within a sample, drop-height scatter, force
noise; trials simulated by solve_ivp) writes the trials as CSV with the config and runs
`seatfit diagnose` from the base law; the first accepted rung is the answer (none for a
control), the key parameter its median error over the participants (damping b or a,
exponent n, second-phase depth d2).

Run: python benchmarks/bench_diagnose_random.py [--family lateral|foreaft|vertical7|impact]
     [--studies 12] [--seed 0] [--out JSON]
The issue's target: >= 60 studies; right effect and place in >= 90 %, key parameter
within 15 %; controls clean in >= 95 %.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from diagnose_problems import (FAMILIES, MAGNITUDES, DiagnoseStudy, draw,  # noqa: E402
                               fixed_masses, link_agrees)
from identifiable import oracle, place_rival                        # noqa: E402
import impact_problems as IP                                        # noqa: E402
import seatfit.stages.diagnose as diagnose_stage                    # noqa: E402
from seatfit.effects.key import key_parameter                       # noqa: E402
from seatfit.models.spec import load_model                          # noqa: E402
from seatfit import pipeline                                        # noqa: E402
from seatfit.config import load_config                              # noqa: E402
from seatfit.diagnose.judge import AMBIGUOUS_DBIC                   # noqa: E402
from seatfit.io.store import transaction, write_provenance          # noqa: E402
from seatfit.stages.records import write_spectra                    # noqa: E402

SAMPLE = HERE.parent / "sample_data"
# per family: the log the config's sessions name (a sample file: the stages read only the
# store here, its paths need only exist), its time column and each channel's column
LOGS = {
    "lateral": ("plate", "lateral/data/s01-e{}_plate.csv.gz", "t_s",
                {"seat_acc": ("Ay_plate", "m/s^2"), "seat_force": ("Fy_total", "N")}),
    "vertical7": ("imu", "vertical/data/s01-e{}_imu.csv.gz", "time",      # as the shipped
                  {"seat_acc": ("seat_z", "g"), "head_acc": ("head_z", "g"),   # config
                   "chest_acc": ("trunk_z", "g"), "thigh_acc": ("thigh_z", "g"),
                   "leg_acc": ("leg_z", "g")}),
}
LOGS["foreaft"] = LOGS["lateral"]


def _log_path(pattern: str, i: int) -> Path:
    """Session i's sample log, the last one where the sample has fewer sessions."""
    for n in range(i + 1, 0, -1):
        if (SAMPLE / pattern.format(n)).exists():
            return SAMPLE / pattern.format(n)
    raise FileNotFoundError(SAMPLE / pattern.format(1))


def write_study(study: DiagnoseStudy, folder: Path) -> Path:
    """The study config (three sessions of one subject, the sample logs' paths: the
    stages read only the store here; each fitted quantity declared with its channels, so
    a channel delay resolves) and a store holding the study's /spectra."""
    family = FAMILIES[study.family]
    log, pattern, time_column, columns = LOGS[study.family]
    sessions = [{"id": sid, "subject": "s01", "magnitude": m,
                 "logs": {log: {"path": str(_log_path(pattern, i)), "time": time_column}}}
                for i, (sid, m) in enumerate(zip(study.spectra, MAGNITUDES))]
    quantities = []
    for q in family.quantities:
        if q.kind == "apparent_mass":
            quantities.append({"name": q.name, "kind": q.kind, "force": q.output,
                               "acceleration": q.input, "plate_mass_kg": 0.0})
        else:
            quantities.append({"name": q.name, "kind": q.kind, "input": q.input,
                               "output": q.output})
    fit = {"targets": [q.name for q in family.quantities], "objective": family.objective}
    if family.objective_options:
        fit["objective_options"] = dict(family.objective_options)
    config = {
        "study": f"random-{study.index}", "output": str(folder / "store.h5"),
        "sessions": sessions,
        "channels": {c: {"log": log, "column": col, "units": u}
                     for c, (col, u) in columns.items()},
        "estimate": {"window": "hann", "segment_s": float(study.segment_s), "overlap": 0.5,
                     "estimator": "H1", "detrend": "constant",
                     "band_hz": [0.25, float(study.f_hi)],
                     "quantities": quantities},
        "model": {"name": study.model,
                  "fixed": {m: float(study.truth[m]) for m in fixed_masses(load_model(study.model))}},
        "fit": {**fit, "seed": 3, "per": "session"},
    }
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    cfg = load_config(path)
    with transaction(cfg.output, study=cfg.study, config_text=cfg.text) as f:
        write_spectra(f, {sid: {q: (frf, {}, None) for q, frf in by_q.items()}
                          for sid, by_q in study.spectra.items()})
        write_provenance(f, "estimate", [path], cfg.fit.seed, ["bench_diagnose_random"])
    return path


def key_error(study: DiagnoseStudy, top: dict) -> float | None:
    """Relative error of the top suggestion's key parameter, where it names the hidden
    effect and place (its parameters are named by diagnose's place, ``study.at``)."""
    e, at = study.effect, study.at
    truth = e["kn"] if e["effect"] == "softening" else e.get(
        {"attached_mass": "f0_hz", "link": "k", "rigid_mass": "mass_kg", "delay": "tau_s",
         "hysteretic_damping": "eta"}[e["effect"]])
    key = key_parameter(e["effect"], at, top["params"])
    fitted = None if key is None else key.value
    return None if fitted is None else abs(fitted / truth - 1)


def _link(effect: dict | None) -> str:
    """A link's far end and direction ('' for a chain's or no link)."""
    if not effect or effect.get("direction") is None:
        return ""
    return f"{effect.get('to') or 'ground'} {effect['direction']}"


def run_one(study: DiagnoseStudy) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        path = write_study(study, Path(tmp))
        t0 = time.perf_counter()
        fits = pipeline.fit(path)
        t_fit = time.perf_counter() - t0
        out = pipeline.diagnose(path)
        wall = time.perf_counter() - t0
        cfg = load_config(path)
        seen = oracle(cfg, study,
                      {f["unit"]: {n: p["value"] for n, p in f["params"].items()} for f in fits})
        significant = [s for s in out["suggestions"] if s["significant"]]
        top = significant[0] if significant else None
        found = "none" if top is None else f"{top['effect']} at {top['at']}"
        right = found == study.hidden
        # the right kind at another place: could these data have told the places apart?
        rival = None if right or top is None else place_rival(cfg, study, top)
    # the baseline fits' verdicts: an effect the base model absorbs leaves nothing to find
    floor = sum(f["verdict"]["noise_floor"] == "reached" for f in fits)
    # the hidden effect among the rivals diagnose names with the top as ambiguous
    rivals = [s for s in significant if s.get("ambiguous")] if top and top.get("ambiguous") else []
    among = not right and any(f"{s['effect']} at {s['at']}" == study.hidden for s in rivals)
    hidden_kind = "none" if study.effect is None else study.effect["effect"]
    # a link at the right body: do its far end and direction agree too (planar)?
    spec = load_model(study.model)
    excitation = spec.excitation if spec.planar else None
    link_right = (link_agrees(study.effect, top, excitation)
                  if right and hidden_kind == "link" else None)
    return {"index": study.index, "hidden": study.hidden, "found": found,
            "hidden_link": _link(study.effect), "found_link": _link(top),
            "hidden_kind": hidden_kind,
            "found_kind": "none" if top is None else top["effect"],
            "right": right, "ambiguous_right": among, "link_right": link_right,
            "place_rival_chi2": rival, "change": study.change,
            "noise": study.noise, "f_hi": study.f_hi, "segment_s": study.segment_s,
            "key_error": key_error(study, top) if right and study.effect else None,
            "delta_bic": None if top is None else top["delta_bic"],
            "candidates": len(out["suggestions"]), "baseline_at_floor": f"{floor}/{len(fits)}",
            "identifiable": seen["identifiable"], "chi2_bias": seen["chi2_bias"],
            "size_sigma": seen["size_sigma"], "shared": bool(top and top.get("shared")),
            # the baseline's chi-square fits that degenerated, refitted over the box (and kept)
            "degenerate": [f"{d['unit']}{'' if d['kept'] else ' (not kept)'}"
                           for d in out["baseline"].get("degenerate", [])],
            "fit_s": t_fit, "wall_s": wall}


def print_confusion(rows: list[dict], kinds, what: str = "top significant suggestion") -> None:
    """Hidden effect (rows) x what diagnose named (columns), counts."""
    kinds = list(kinds)
    found_kinds = kinds + sorted({r["found_kind"] for r in rows} - set(kinds))
    counts = Counter((r["hidden_kind"], r["found_kind"]) for r in rows)
    width = max(len(k) for k in found_kinds) + 1
    print(f"confusion (rows: hidden effect; columns: {what})")
    print(" " * width + "".join(f"{k[:10]:>11}" for k in found_kinds))
    for h in kinds:
        if any(r["hidden_kind"] == h for r in rows):
            print(f"{h:<{width}}" + "".join(f"{counts[(h, f)]:>11}" for f in found_kinds))


def run_one_impact(study: IP.ImpactStudy) -> dict:
    """Write the study, run `seatfit diagnose` from its base law; the first accepted rung
    against the hidden effect. The search's rungs (per-participant values, which the
    JSON answer does not carry) are caught on their way out of the stage."""
    caught = {}

    def catch(*args, **kwargs):
        caught["steps"] = steps = search(*args, **kwargs)
        return steps
    search = diagnose_stage.search
    with tempfile.TemporaryDirectory() as tmp:
        path = IP.write_study(study, Path(tmp))
        t0 = time.perf_counter()
        diagnose_stage.search = catch
        try:
            out = pipeline.diagnose(path)
        finally:
            diagnose_stage.search = search
        wall = time.perf_counter() - t0
    ladder = out["ladder"]
    first = ladder[1] if len(ladder) > 1 else None
    found = IP.found_kind(first and first["added"], study.base)
    steps = caught["steps"]
    right = found == study.hidden
    cands = out["steps"][0]["candidates"] if out["steps"] else []
    best = min(cands, key=lambda c: c["delta_bic"]) if cands else None
    return {"index": study.index, "base": study.base, "hidden": study.hidden, "hidden_kind": study.hidden,
            "effect": study.effect, "found": first["law"] if first else "none", "found_kind": found,
            "right": right, "change": study.change, "noise_n": study.noise_n,
            "height_half_mm": 1e3 * study.height_half_m, "participants": len(study.people),
            "key_error": IP.key_error(study, steps[0].chosen.values) if right and first else None,
            "delta_bic": first["delta_bic"] if first else None,
            "best_candidate": best and {"law": best["law"], "delta_bic": best["delta_bic"],
                                        "err_rmse": best["mean"]["Err_RMSE"]},
            "ladder": [r["law"] for r in ladder],
            # rungs past the answer: any rung after the hidden effect's (or a control's start)
            "extra_rungs": max(len(ladder) - 1 - (study.effect is not None), 0) if right else None,
            "err_rmse": [r["mean"]["Err_RMSE"] for r in ladder],
            "candidates": sum(len(s["candidates"]) for s in out["steps"]), "wall_s": wall,
            "fit_s": 0.0, "identifiable": False, "ambiguous_right": False, "link_right": None}


def _split(rows: list[dict]) -> tuple[list, list, list, list]:
    """(hidden, controls, named right, right with the key parameter within 15 %)."""
    hidden = [r for r in rows if r["hidden_kind"] != "none"]
    controls = [r for r in rows if r["hidden_kind"] == "none"]
    right = [r for r in hidden if r["right"]]
    within = [r for r in right if r["key_error"] is not None and r["key_error"] <= 0.15]
    return hidden, controls, right, within


def _found_at(row: dict) -> str:
    """The place of a row's top suggestion ("attached_mass at m2" -> "m2")."""
    return row["found"].split(" at ")[1]


def _equivalent(row: dict) -> bool:
    """The right effect named at a place the study's data cannot tell from the hidden one."""
    chi2 = row.get("place_rival_chi2")
    return chi2 is not None and chi2 < AMBIGUOUS_DBIC


def rescore(rows: list[dict], family: str, seed: int) -> None:
    """Fill in ``place_rival_chi2`` where rows written before it existed name the right
    kind at another place (the study redrawn from its seed and index with blurred
    estimates, the default: rows of a ``--sharp`` run are not rescored so; the top
    suggestion's place from the row)."""
    for row in rows:
        if "place_rival_chi2" in row or row["right"] or row["found_kind"] != row["hidden_kind"]:
            continue
        study = draw(seed, row["index"], family)
        to, _, direction = row["found_link"].partition(" ")
        found = {"effect": row["found_kind"], "at": _found_at(row),
                 "to": to or None, "direction": direction or None}
        with tempfile.TemporaryDirectory() as tmp:
            row["place_rival_chi2"] = place_rival(load_config(write_study(study, Path(tmp))),
                                                  study, found)


def print_impact_summary(rows: list[dict]) -> None:
    print_confusion(rows, IP.KINDS, "first accepted rung")
    hidden, controls, right, within = _split(rows)
    if hidden:
        print(f"hidden effects: {len(right)} of {len(hidden)} named ({100 * len(right) / len(hidden):.0f} %); "
              f"key parameter within 15 % (median over participants): {len(within)} of {len(right)}")
        for kind in IP.EFFECTS:
            ks = [r for r in hidden if r["hidden_kind"] == kind]
            if ks:
                print(f"  {kind}: {sum(r['right'] for r in ks)} of {len(ks)}")
        over = [r for r in right if r.get("extra_rungs")]
        if over:
            print(f"named, then climbed on past the truth: {len(over)} of {len(right)} "
                  f"({', '.join(' -> '.join(r['ladder']) for r in over)})")
    if controls:
        alarms = [r for r in controls if r["found_kind"] != "none"]
        print(f"controls: {len(controls) - len(alarms)} of {len(controls)} clean; false alarms "
              f"{100 * len(alarms) / len(controls):.0f} % ({', '.join(r['found'] for r in alarms) or 'none'})")
    walls = sorted(r["wall_s"] for r in rows)
    print(f"time per study (diagnose): median {walls[len(walls) // 2]:.0f} s, max {walls[-1]:.0f} s; "
          f"candidate fits per diagnosis: {sorted({r['candidates'] for r in rows})}")


def print_summary(rows: list[dict], kinds=None) -> None:
    kinds = list(kinds or FAMILIES["lateral"].kinds)
    print_confusion(rows, kinds)
    hidden, controls, right, within = _split(rows)
    if hidden:
        print(f"hidden effects: {len(right)} of {len(hidden)} named with their place "
              f"({100 * len(right) / len(hidden):.0f} %); key parameter within 15 %: "
              f"{len(within)} of {len(right)}")
        among = [r for r in hidden if r.get("ambiguous_right")]
        if among:
            print(f"named among ambiguous rivals (the top is another): {len(among)} "
                  f"({', '.join(r['hidden'] for r in among)})")
        seen = [r for r in hidden if r["identifiable"]]
        if seen:
            ok = [r for r in seen if r["right"]]
            print(f"identifiable (identifiable.py: the truth's own effect would pass the "
                  f"bar): {len(seen)} of {len(hidden)}; named with their place "
                  f"{len(ok)} of {len(seen)} ({100 * len(ok) / len(seen):.0f} %); found in "
                  f"the others: {sum(r['right'] for r in hidden if not r['identifiable'])} "
                  f"of {len(hidden) - len(seen)}")
            both = [r for r in seen if r["right"] or r.get("ambiguous_right")]
            print(f"identifiable named with their place as the top or among the rivals "
                  f"diagnose names with it as ambiguous (issue #19: both named): "
                  f"{len(both)} of {len(seen)} ({100 * len(both) / len(seen):.0f} %)")
        rivals = [r for r in hidden if r.get("place_rival_chi2") is not None]
        if rivals:
            print("the right effect at another place, and the chi-square of that place's fit "
                  "to the noiseless truth (identifiable.place_rival; below "
                  f"{AMBIGUOUS_DBIC:g}, these data cannot tell the places apart): "
                  + ", ".join(f"{r['index']} {r['hidden']} -> {_found_at(r)} "
                              f"{r['place_rival_chi2']:.1f}" for r in rivals))
            if seen:
                told = [r for r in seen if r["right"] or _equivalent(r)]
                print(f"identifiable named at their place or one these data cannot tell "
                      f"from it: {len(told)} of {len(seen)} ({100 * len(told) / len(seen):.0f} %)")
        links = [r for r in right if r["link_right"] is not None and r["hidden_link"]]
        if links:
            pairs = ", ".join(f"{r['hidden_link']} -> {r['found_link']}" for r in links)
            print(f"links at the right body: far end and direction right too in "
                  f"{sum(r['link_right'] for r in links)} of {len(links)} ({pairs})")
    if controls:
        alarms = [r for r in controls if r["found_kind"] != "none"]
        print(f"controls: {len(alarms)} of {len(controls)} with a significant suggestion "
              f"(false alarms: {', '.join(r['found'] for r in alarms) or 'none'})")
    degenerate = [r for r in rows if r.get("degenerate")]
    if degenerate:
        print(f"degenerate baselines refitted over the box: {len(degenerate)} of {len(rows)} "
              f"(studies {', '.join(str(r['index']) for r in degenerate)}), right in "
              f"{sum(r['right'] for r in degenerate)}")
    walls = sorted(r["wall_s"] for r in rows)
    fits = sorted(r["fit_s"] for r in rows)
    print(f"time per study (fit + diagnose): median {walls[len(walls) // 2]:.0f} s, "
          f"max {walls[-1]:.0f} s (the baseline fit: median {fits[len(fits) // 2]:.0f} s); "
          f"candidates per diagnosis: {sorted({r['candidates'] for r in rows})}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--studies", type=int, default=12)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--family", choices=sorted(FAMILIES) + ["impact"], default="lateral")
    parser.add_argument("--first", type=int, default=0,
                        help="index of the first study (a family split over several runs)")
    parser.add_argument("--out", type=Path,
                        help="write every study's row as JSON (after each study)")
    parser.add_argument("--sharp", action="store_true",
                        help="the model's own responses on 8 s lines (the estimates without "
                             "the window's blurring, as drawn before: diagnose_problems.draw); "
                             "no Welch estimate is so, and diagnose takes out of them a "
                             "blurring they do not have")
    parser.add_argument("--summarize", type=Path, nargs="+", metavar="JSON",
                        help="print the summary of rows written by --out (several runs "
                             "of one family together) and exit")
    parser.add_argument("--rescore", action="store_true",
                        help="with --summarize: fill in the place oracle where older rows "
                             "lack it (identifiable.place_rival), written to --out if given")
    args = parser.parse_args(argv)
    if args.summarize:
        rows = sorted((r for path in args.summarize for r in json.loads(path.read_text())),
                      key=lambda r: r["index"])
        if args.rescore and args.family != "impact":
            rescore(rows, args.family, args.seed)
            if args.out:
                args.out.write_text(json.dumps(rows, indent=1))
        if args.family == "impact":
            print_impact_summary(rows)
        else:
            print_summary(rows, FAMILIES[args.family].kinds)
        return
    if args.family == "impact":
        return main_impact(args)
    rows = []
    for i in range(args.first, args.first + args.studies):
        study = draw(args.seed, i, args.family, welch=not args.sharp)
        row = run_one(study)
        rows.append(row)
        key = "" if row["key_error"] is None else f"  key off {100 * row['key_error']:.1f} %"
        link = "" if row["link_right"] is None else \
            f"  ({row['hidden_link']} -> {row['found_link']})"
        print(f"{i:3d}  hidden {row['hidden']:<28} change {100 * row['change']:4.1f} %  "
              f"baseline at floor {row['baseline_at_floor']}  "
              f"{'identifiable' if row['identifiable'] else 'absorbed':<12}  found {row['found']:<28} "
              f"{'right' if row['right'] else 'WRONG'}{link}{key}  {row['wall_s']:.0f} s"
              + (f"  degenerate: {', '.join(row['degenerate'])}" if row["degenerate"] else ""),
              flush=True)
        if args.out:
            args.out.write_text(json.dumps(rows, indent=1))
    print_summary(rows, FAMILIES[args.family].kinds)


def main_impact(args) -> None:
    rows = []
    for i in range(args.first, args.first + args.studies):
        study = IP.draw(args.seed, i)
        row = run_one_impact(study)
        rows.append(row)
        key = "" if row["key_error"] is None else f"  key off {100 * row['key_error']:.1f} %"
        best = row["best_candidate"] or {}
        print(f"{i:3d}  {row['base']:<3} hidden {row['hidden']:<15} change {100 * row['change']:4.1f} %  "
              f"found {row['found']:<16} {'right' if row['right'] else 'WRONG'}{key}  "
              f"(best candidate {best.get('law')} dBIC {best.get('delta_bic', float('nan')):.0f}; "
              f"ladder {' -> '.join(row['ladder'])})  {row['wall_s']:.0f} s", flush=True)
        if args.out:
            args.out.write_text(json.dumps(rows, indent=1))
    print_impact_summary(rows)


if __name__ == "__main__":
    main()

"""Diagnose speed on the sample lateral study (6 sessions, lateral-3dof-B baseline).

Counts the candidate fits (every fit the search, the polish, the hold-out check and the
bootstrap calibration make) and times the whole diagnosis. Target: under 60 s on this 2-core machine.

The same diagnosis runs first without the fit problems' memo of their last responses
(``seatfit.fit.problem.MEMO = 0``), in the same process: the ratio of the two times is what
the memo saves, and the answer must be the same JSON, bit for bit.

Run: python benchmarks/bench_diagnose.py
"""

import json
import shutil
import tempfile
import time
from pathlib import Path

import yaml

from seatfit import pipeline
from seatfit.fit import problem, runner

ROOT = Path(__file__).resolve().parents[1]


def main():
    raw = yaml.safe_load((ROOT / "configs" / "demo.yaml").read_text())
    with tempfile.TemporaryDirectory() as tmp:
        for s in raw["sessions"]:
            for log in s["logs"].values():
                log["path"] = str((ROOT / "configs" / log["path"]).resolve())
        raw["output"] = str(Path(tmp) / "store.h5")
        config = Path(tmp) / "study.yaml"
        config.write_text(yaml.safe_dump(raw, sort_keys=False))
        pipeline.estimate(config)
        t0 = time.perf_counter()
        pipeline.fit(config)
        t_fit = time.perf_counter() - t0
        calls = []
        original = runner.run_fit
        from seatfit.diagnose import baseline, refine, run, search, shared

        def counted(*args, **kwargs):
            calls.append(1)
            return original(*args, **kwargs)
        for module in (baseline, refine, run, search, shared):    # every module that fits
            module.run_fit = counted
        # each diagnosis on its own copy of the fitted store (a second diagnosis of one
        # store reads the first one's fits too)
        raw["output"] = str(Path(tmp) / "bare.h5")
        shutil.copy(Path(tmp) / "store.h5", raw["output"])
        bare_config = Path(tmp) / "bare.yaml"
        bare_config.write_text(yaml.safe_dump(raw, sort_keys=False))
        memo, problem.MEMO = problem.MEMO, 0          # first without the memo
        t0 = time.perf_counter()
        bare = pipeline.diagnose(bare_config)
        t_bare = time.perf_counter() - t0
        problem.MEMO = memo
        n_bare = len(calls)
        t0 = time.perf_counter()
        out = pipeline.diagnose(config)
        t_diag = time.perf_counter() - t0
        n_fits = len(calls) - n_bare
    same = _answer(out) == _answer(bare)
    print(f"without the responses memo: {t_bare:.1f} s; with it / without: "
          f"{t_diag / t_bare:.2f}; the same answer: {same}")
    top = out["suggestions"][0]
    print(f"baseline fit (6 sessions, gradient): {t_fit:.1f} s")
    print(f"diagnose: {t_diag:.1f} s, {n_fits} candidate fits, "
          f"{len(out['suggestions'])} candidates, {len(out['failures'])} failure bands")
    print(f"top: {top['effect']} at {top['at']}, reduction {100 * top['reduction']:.0f} %, "
          f"dBIC {top['delta_bic']:.0f}, significant {top['significant']}")
    c = out["calibration"]
    if c:
        print(f"calibration: {c['replicates']} bootstrap replicates of {c['candidates']} "
              f"passing candidates, threshold dBIC {c['threshold']:.1f}")


def _answer(out: dict) -> str:
    """A diagnosis's JSON without its wall times."""
    return json.dumps({k: v for k, v in out.items() if not k.endswith("_s")}, sort_keys=True,
                      default=str)


if __name__ == "__main__":
    main()

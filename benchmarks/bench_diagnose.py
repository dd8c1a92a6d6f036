"""Diagnose speed on the sample lateral study (6 sessions, lateral-3dof-B baseline).

Counts the candidate fits (every fit the search, the polish, the hold-out check and the
bootstrap calibration make) and times the whole diagnosis. Target: under 60 s on this 2-core machine.

Run: python benchmarks/bench_diagnose.py
"""

import tempfile
import time
from pathlib import Path

import yaml

from seatfit import pipeline
from seatfit.fit import runner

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
        t0 = time.perf_counter()
        out = pipeline.diagnose(config)
        t_diag = time.perf_counter() - t0
    top = out["suggestions"][0]
    print(f"baseline fit (6 sessions, gradient): {t_fit:.1f} s")
    print(f"diagnose: {t_diag:.1f} s, {len(calls)} candidate fits, "
          f"{len(out['suggestions'])} candidates, {len(out['failures'])} failure bands")
    print(f"top: {top['effect']} at {top['at']}, reduction {100 * top['reduction']:.0f} %, "
          f"dBIC {top['delta_bic']:.0f}, significant {top['significant']}")
    c = out["calibration"]
    if c:
        print(f"calibration: {c['replicates']} bootstrap replicates of {c['candidates']} "
              f"passing candidates, threshold dBIC {c['threshold']:.1f}")


if __name__ == "__main__":
    main()

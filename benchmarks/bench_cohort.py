"""Cohort fan-out speed: 14 subjects x 3 magnitudes of lateral-3dof-B fits.

The sample cohort's generator (sample_data/make_cohort_data.py) writes 42 sessions of
apparent mass (0.25-10 Hz, 0.25 Hz); each is fitted with hom (the config's default
options, ~25,000 model evaluations a fit). Timed, in wall seconds, including every
engine's start-up (spawning workers, importing seatfit, the first model build):

* in this process (``jobs=1``), and a 1-worker process pool (the pool's own overhead);
* 2 local worker processes (``jobs=2``);
* a 2-worker Dask LocalCluster (``scheduler="local"``), when Dask is installed.

Speed-up = in-process time / engine time (target >= 1.7 on 2 workers). Per-fit overhead
= (workers x engine wall time - the fits' own time inside run_fit) / fits: the
worker-seconds each fit costs beyond its computation (start-up, shipping the job,
rebuilding the problem, scheduling). All engines must give the same bits. On a shared
machine the wall times depend on the load: the load average is printed with each line.

Run: python benchmarks/bench_cohort.py [--subjects 14] [--optimizer hom]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sample_data"))


def main():
    import make_cohort_data as sample
    from outcomes import same_results
    from seatfit.cohort.engine import run_jobs
    from seatfit.stages.fit import plan_jobs

    ap = argparse.ArgumentParser()
    ap.add_argument("--subjects", type=int, default=14)
    ap.add_argument("--optimizer", default="hom")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path, _ = sample.make_cohort(tmp, n_subjects=args.subjects,
                                     fit={"optimizer": args.optimizer})
        run = plan_jobs(path)
        specs = run.specs
        n = len(specs)
        print(f"{n} fits of {specs[0].model} with {args.optimizer}; {os.cpu_count()} CPUs; "
              f"load average {os.getloadavg()[0]:.2f}")
        timings = {}

        inside = {}

        def timed(label, call=None, **kw):
            t0 = time.perf_counter()
            out = call() if call else run_jobs(specs, **kw)
            timings[label] = time.perf_counter() - t0
            # seconds spent inside run_fit, summed over the fits (FitRecord.wall_s)
            inside[label] = sum(getattr(r, "wall_s", 0.0) for r in out)
            failed = [r for r in out if not hasattr(r, "params")]
            print(f"  {label:<28} {timings[label]:7.2f} s wall  (fits themselves "
                  f"{inside[label]:6.2f} s; load average {os.getloadavg()[0]:.2f})"
                  + (f"  ({len(failed)} failed)" if failed else ""), flush=True)
            return out

        serial = timed("in process (jobs=1)")
        # a 1-worker pool: run_jobs(jobs=1) stays in process, so call the pool directly
        from seatfit.cohort import engine
        pool1 = timed("1 local worker process",
                      call=lambda: engine._run_processes(specs, 1, lambda r: None))
        two = timed("2 local worker processes", jobs=2)
        engines = {"1 local worker process": pool1, "2 local worker processes": two}
        try:
            import distributed  # noqa: F401
            engines["Dask LocalCluster, 2 workers"] = timed("Dask LocalCluster, 2 workers",
                                                            jobs=2, scheduler="local")
        except ImportError:
            print("  Dask LocalCluster: skipped (pip install 'dask[distributed]')")
        t1 = timings["in process (jobs=1)"]
        print(f"\n  per fit in process: {1e3 * t1 / n:.0f} ms")
        for label, out in engines.items():
            workers = 1 if label.startswith("1 ") else 2
            t = timings[label]
            print(f"  {label:<28} speed-up {t1 / t:5.2f}x   per-fit overhead "
                  f"{1e3 * (workers * t - inside[label]) / n:6.0f} ms   "
                  f"identical: {same_results(serial, out)}")
        print("\n  (wall-time speed-ups need idle cores: compare the load average with the "
              "CPU count)")


if __name__ == "__main__":
    main()

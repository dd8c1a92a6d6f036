"""vertical-8dof-localised: model evaluation, Complex fits, time domain vs linearisation.

Run: python benchmarks/bench_8dof.py

Issue 7's two speed targets, each with a baseline in this process (the machine is shared:
compare the ratios, not the seconds):

1. One objective call of the eight-quantity problem (two grids: 0.25-15 Hz and
   1.5-15 Hz at 0.25 Hz), ms: one model evaluation on the union of the grids against
   one per grid (``outcomes.PerGridProblem``, the path before), and against the
   code of commit OVERHEAD_BEFORE (bench_models.code_before: per-call validation of the
   targets, assembly and output terms built per call) on the same union grid.
2. Box's Complex method (Liu & Qiu's re-centring, at most 3 rounds), seed 1, from Table 2
   on noise-free synthetic data at TRUTH (Table 4's k0 for the seven interface and viscera
   stiffnesses, Table 2 for the rest): (a) the five stiffnesses of
   tests/test_8dof_recovery.py free; (b) all 24 free, maxiter 1500 per run -- target
   under 30 s -- against the path before (one grid per evaluation, one trial point per
   call); (c) all 24 free with the shipped config's options (maxiter 500, finished by the
   gradient method: ``polish``). Reported: wall and CPU time, objective calls, final
   objective, worst relative parameter error.
3. vertical-8dof-localised-nl at Table 4's kn x KN_SCALE (tests/test_8dof_nonlinear.py):
   time-domain simulation (60 s, 100 Hz) at 0.25, 0.5, 1.0 m/s^2 rms -- target under
   0.5 s -- against the relaxation before issue 7's speed work
   (bench_simulate.simulate_before; best of 3, interleaved); statistical linearisation
   (all springs per FRF evaluation) against commit LINEARISATION_BEFORE's (one evaluation
   per spring and step); one objective call of the AMzz fit with the envelope
   linearisation against the Gaussian one.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
sys.path.insert(0, str(HERE))

from bench_models import OVERHEAD_BEFORE, code_before, module_at, ms_per_call  # noqa: E402
from bench_simulate import BEFORE, best_of, simulate_before             # noqa: E402
from outcomes import PerGridProblem                                     # noqa: E402
from seatfit.fit.optimizers import complex_box                         # noqa: E402
from seatfit.fit.problem import FitProblem, Measured, parameter_set     # noqa: E402
from seatfit.models.mechanism import build                              # noqa: E402
from seatfit.models.nonlinear import equivalent_parameters, softening_elements  # noqa: E402
from seatfit.simulate import random_excitation, simulate                # noqa: E402
from seatfit.spectral.frf import FRF                                    # noqa: E402
from test_8dof_nonlinear import KN_SCALE                                # noqa: E402
from test_8dof_recovery import TABLE2, problem                          # noqa: E402

TRUTH = dict(TABLE2, ktz=86423.0, kmz=18873.0, kfz=64537.0, kv=27216.0, ktx=23217.0,
             kmx=18328.0, kfx=20052.0)
FIT_TARGET_S = 30.0
SIM_TARGET_S = 0.5
BEFORE_FIT = {"union_grids": False, "trials_per_call": 1}   # the evaluation before
# (union_grids=False: benchmarks/outcomes.PerGridProblem)
LINEARISATION_BEFORE = "75fd5c2"    # statistical linearisation one spring at a time


def linearisation_before():
    """equivalent_parameters as of LINEARISATION_BEFORE, or None without the git history."""
    try:
        return module_at(LINEARISATION_BEFORE, "seatfit/models/nonlinear.py",
                         "nonlinear_before", "seatfit.models").equivalent_parameters
    except (OSError, subprocess.CalledProcessError):
        return None


def make_problem(free, union_grids=True, code=(build, FitProblem)):
    """The eight-quantity problem at TRUTH; ``code`` = (build, FitProblem) of the code to
    time; ``union_grids=False``: one model evaluation per grid (PerGridProblem)."""
    if not union_grids:
        code = (code[0], PerGridProblem)
    return problem(TRUTH, free, *code)


def timed(fn):
    """(result, wall s, CPU s of this process)."""
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - wall, time.process_time() - cpu


def fit(free, union_grids=True, label="", **options):
    prob = make_problem(free, union_grids)
    r, wall, cpu = timed(lambda: complex_box.minimize(prob, np.random.default_rng(1), **options))
    err = {n: x / TRUTH[n] - 1 for n, x in zip(prob.names, r.x)}
    worst = max(err, key=lambda n: abs(err[n]))
    print(f"  {len(free):2d} free{label}: {wall:6.1f} s (CPU {cpu:5.1f} s), {r.nfev} points, "
          f"E = {r.fun:.4g}, worst {worst} {err[worst]:+.1%}; {r.message}")
    return r, wall, err


def objective_ms(problems, x, calls=50, rounds=4):
    """(wall ms, CPU ms) per call of each problem, in interleaved rounds."""
    wall, cpu = np.zeros(len(problems)), np.zeros(len(problems))
    for prob in problems:
        prob.objective(x)
    for _ in range(rounds):
        for i, prob in enumerate(problems):
            _, w, c = timed(lambda: [prob.objective(x) for _ in range(calls)])
            wall[i] += w
            cpu[i] += c
    n = calls * rounds
    return [(w / n * 1e3, c / n * 1e3) for w, c in zip(wall, cpu)]


def main():
    new, old = make_problem(tuple(TABLE2)), make_problem(tuple(TABLE2), union_grids=False)
    problems = [new, old]
    before_code = code_before()
    if before_code is not None:
        problems.append(make_problem(tuple(TABLE2), code=before_code))
    x = new.x0[None, :]
    times = objective_ms(problems, x)
    (t_new, c_new), (t_old, c_old) = times[:2]
    same = abs(new.objective(x)[0] / old.objective(x)[0] - 1)
    print(f"objective call: {t_new:.2f} ms (CPU {c_new:.2f}) on the union grid; "
          f"{t_old:.2f} ms (CPU {c_old:.2f}) one grid at a time: {t_old / t_new:.2f}x; "
          f"values differ by {same:.1e}")
    if before_code is not None:
        (t_b, c_b), before = times[2], problems[2]
        X = new.x0 * np.random.default_rng(2).uniform(0.5, 2.0, (6, new.x0.size))
        identical = np.array_equal(new.objective(X), before.objective(X))
        print(f"  per-call overhead: before ({OVERHEAD_BEFORE}, union grid) {t_b:.2f} ms "
              f"(CPU {c_b:.2f}): now {c_b / c_new:.2f}x less CPU per call; objective "
              f"bit-identical on 6 sets: {identical}")
    print("Complex from Table 2:")
    fit(("ktz", "kmz", "kfz", "kv", "ktx"), ftol=1e-7)
    r_new, wall_new, err = fit(tuple(TABLE2), maxiter=1500)
    r_old, wall_old, _ = fit(tuple(TABLE2), label=" (before)", maxiter=1500,
                             union_grids=BEFORE_FIT["union_grids"],
                             trials_per_call=BEFORE_FIT["trials_per_call"])
    off = sorted((n for n in err if abs(err[n]) > 0.01), key=lambda n: -abs(err[n]))
    print(f"  24-free target < {FIT_TARGET_S:.0f} s: {wall_new:.1f} s "
          f"({'met' if wall_new < FIT_TARGET_S else 'NOT met'}), {wall_old / wall_new:.2f}x "
          f"the path before; same result: {np.allclose(r_new.x, r_old.x, rtol=1e-9)}; "
          f"{len(off)} of 24 parameters off their truth by > 1 %: {', '.join(off)}")
    r_pol, wall_pol, err_pol = fit(tuple(TABLE2), label=" (shipped config's options)",
                                   maxiter=500, polish="gradient")
    print(f"  with the gradient polish (configs/vertical-8dof-localised.yaml): {wall_pol:.1f} s, "
          f"E {r_pol.extra['complex_fun']:.3g} -> {r_pol.fun:.3g}, worst parameter error "
          f"{max(abs(e) for e in err_pol.values()):.1e}")
    base = build("vertical-8dof-localised-nl")
    keys = ("ktz", "kmz", "kfz", "ktx", "kmx", "kfx", "kv")
    spec = base.spec.with_values({f"kn_{k}": base.spec.parameters[f"kn_{k}"].value * KN_SCALE
                                  for k in keys})
    model = build(spec)
    soft = softening_elements(model)
    before = simulate_before()
    el_before = linearisation_before()
    worst = 0.0
    for rms in (0.25, 0.5, 1.0):
        motion = random_excitation(60.0, 100.0, rms, np.random.default_rng(11), (0.25, 30.0))
        simulate(spec, motion, outputs=["AMzz"])           # derivation of the structure
        runs = [lambda: simulate(spec, motion, outputs=["AMzz"])]
        if before is not None:
            runs.append(lambda: before(spec, motion, outputs=["AMzz"]))
        timings = best_of(*runs)
        t_td, r = timings[0]
        worst = max(worst, t_td)
        line = f"nl {rms} m/s^2: time domain {t_td:.3f} s ({r.iterations} relaxation iterations)"
        if before is not None:
            t_old, r_old = timings[1]
            diff = np.max(np.abs(r.outputs["AMzz"] - r_old.outputs["AMzz"]))
            line += (f", before ({BEFORE}) {t_old:.3f} s: {t_old / t_td:.1f}x; AMzz differs "
                     f"by {diff / np.max(np.abs(r_old.outputs['AMzz'])):.0e} of its peak")
        print(line)
        f = np.arange(1, 121) * 0.25
        psd = np.full(f.size, rms ** 2 / 29.75)
        fns = [lambda: equivalent_parameters(model, model.defaults[None, :], f, psd, soft)]
        if el_before is not None:
            fns.append(lambda: el_before(model, model.defaults[None, :], f, psd, soft))
        ms = ms_per_call(fns, calls=5, rounds=3)
        line = f"  statistical linearisation {ms[0]:.1f} ms"
        if el_before is not None:
            k_now, k_then = (fn()[0, [s.k_col for s in soft]] for fn in fns)
            line += (f", before ({LINEARISATION_BEFORE}) {ms[1]:.1f} ms: {ms[1] / ms[0]:.1f}x;"
                     f" k_eq differ by {np.max(np.abs(k_now / k_then - 1)):.0e}")
        print(line)
    print(f"time-domain target < {SIM_TARGET_S} s: worst {worst:.3f} s "
          f"({'met' if worst < SIM_TARGET_S else 'NOT met'})")
    f = np.arange(1, 61) * 0.25
    frf = FRF(f, model.frf(f, outputs=["AMzz"])["AMzz"], "kg",
              input_psd=np.full(f.size, 1.0 / 29.75))
    fixed = {n: v for n, v in zip(model.param_names, model.defaults) if not n.startswith("kn_")}
    problems = [FitProblem(model, parameter_set(model, fixed=fixed),
                           [Measured("s", "am", "AMzz", frf)], "modphase", linearisation=lin)
                for lin in ("gaussian", "envelope")]
    x = problems[0].x0[None, :]
    (t_g, _), (t_e, _) = objective_ms(problems, x, calls=5, rounds=3)
    print(f"nl objective call at 1.0 m/s^2 (7 kn free): gaussian {t_g:.1f} ms, envelope "
          f"{t_e:.1f} ms ({t_e / t_g:.2f}x)")


if __name__ == "__main__":
    main()

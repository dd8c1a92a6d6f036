"""Frequency-response evaluation speed: seatfit's batched FRF against a naive loop.

Run: python benchmarks/bench_models.py

Figures are frequency points x parameter sets per second. The naive baseline is what a
user writes: assemble K + jwC - w^2 M and call numpy.linalg.solve once per frequency
(matrices pre-assembled, so only the solves are timed). Ratios are measured in this
process. DESIGN.md section 9 targets: >= 30x the naive loop, >= 2e6 points/s (7x7).

Per-call overhead: ms per ``LinearModel.frf`` call of one parameter set, now against the
code of commit OVERHEAD_BEFORE (its mechanism.py on its linear.py, read with ``git show``),
the last before assembly from index plans made once per structure and FRF evaluators
checked once; same process, calls interleaved, best of 5 rounds.
"""

from __future__ import annotations

import subprocess
import sys
import time
import types
from pathlib import Path

import numpy as np
import yaml

from seatfit.models.mechanism import build
from seatfit.models.spec import spec_from_dict

# A 7-dof planar seated model (hip x_h, z_h and five segment angles) with the structure of
# the 7-DOF seed: seat, backrest and floor as translational spring-dampers on the base,
# hip/neck/knee/ankle as torsional ones. Values are plausible, not the seed's fit.
PLANAR_7DOF = yaml.safe_load("""
name: bench-planar-7dof
plane: xz
excitation: z
coordinates:
  x_h: {units: m}
  z_h: {units: m}
  th1: {reference: a1, units: rad}
  th2: {reference: a2, units: rad}
  th3: {reference: a3, units: rad}
  th4: {reference: a4, units: rad}
  th5: {reference: a5, units: rad}
bodies:
  head:  {mass: m1, inertia: J1, angle: th1, x: x_h + L1/2*cos(th1) + L2*cos(th2),
          z: z_h + L1/2*sin(th1) + L2*sin(th2)}
  trunk: {mass: m2, inertia: J2, angle: th2, x: x_h + L2/2*cos(th2), z: z_h + L2/2*sin(th2)}
  thigh: {mass: m3, inertia: J3, angle: th3, x: x_h + L3/2*cos(th3), z: z_h + L3/2*sin(th3)}
  leg:   {mass: m4, inertia: J4, angle: th4, x: x_h + L3*cos(th3) + L4/2*cos(th4),
          z: z_h + L3*sin(th3) + L4/2*sin(th4)}
  foot:  {mass: m5, inertia: J5, angle: th5, x: x_h + L3*cos(th3) + L4*cos(th4) + L5/2*cos(th5),
          z: z_h + L3*sin(th3) + L4*sin(th4) + L5/2*sin(th5)}
points:
  B21: {x: x_h - T2/2*sin(th2) + d21*cos(th2), z: z_h + T2/2*cos(th2) + d21*sin(th2)}
  B22: {x: x_h - T2/2*sin(th2) + d22*cos(th2), z: z_h + T2/2*cos(th2) + d22*sin(th2)}
  B31: {x: x_h + T3/2*sin(th3) + d31*cos(th3), z: z_h - T3/2*cos(th3) + d31*sin(th3)}
  B32: {x: x_h + T3/2*sin(th3) + d32*cos(th3), z: z_h - T3/2*cos(th3) + d32*sin(th3)}
  B51: {x: x_h + L3*cos(th3) + L4*cos(th4) + d51*cos(th5),
        z: z_h + L3*sin(th3) + L4*sin(th4) + d51*sin(th5)}
elements:
  - {type: spring_damper, between: [base, B21], direction: [-sin(a2), cos(a2)], k: k21, c: c21}
  - {type: spring_damper, between: [base, B22], direction: [-sin(a2), cos(a2)], k: k22, c: c22}
  - {type: spring_damper, between: [base, B31], direction: [-sin(a3), cos(a3)], k: k31, c: c31}
  - {type: spring_damper, between: [base, B32], direction: [-sin(a3), cos(a3)], k: k32, c: c32}
  - {type: spring_damper, between: [base, B51], direction: [-sin(a5), cos(a5)], k: k51, c: c51}
  - {type: torsional_spring_damper, between: [trunk, head], k: kt1, c: ct1}
  - {type: torsional_spring_damper, between: [thigh, trunk], k: kt2, c: ct2}
  - {type: torsional_spring_damper, between: [thigh, leg], k: kt3, c: ct3}
  - {type: torsional_spring_damper, between: [leg, foot], k: kt4, c: ct4}
outputs:
  T_head: {kind: transmissibility, body: head}
  T_trunk: {kind: transmissibility, body: trunk}
  T_thigh: {kind: transmissibility, body: thigh}
  T_leg: {kind: transmissibility, body: leg}
parameters:
""")
_P = dict(m1=5.0, m2=36.0, m3=12.0, m4=7.0, m5=2.0, J1=0.03, J2=1.2, J3=0.15, J4=0.1,
          J5=0.01, L1=0.25, L2=0.6, L3=0.45, L4=0.45, L5=0.25, T2=0.2, T3=0.15,
          a1=1.57, a2=1.75, a3=0.1, a4=-1.3, a5=-0.05, d21=0.1, d22=0.4, d31=0.1, d32=0.35,
          d51=0.12, k21=3.0e4, c21=300.0, k22=2.0e4, c22=200.0, k31=8.0e4, c31=1500.0,
          k32=5.0e4, c32=900.0, k51=1.0e5, c51=800.0, kt1=2000.0, ct1=20.0, kt2=1500.0,
          ct2=50.0, kt3=1200.0, ct3=30.0, kt4=1000.0, ct4=10.0)
PLANAR_7DOF["parameters"] = {k: {"value": v, "bounds": [min(-10.0, 2 * v), max(10.0, 2 * v)],
                                 "units": "SI"} for k, v in _P.items()}


ROOT = Path(__file__).resolve().parents[1]
OVERHEAD_BEFORE = "0bbbaf6"   # the last commit before the per-call overhead work


def module_at(commit: str, path: str, name: str, package: str) -> types.ModuleType:
    """The module ``path`` as of ``commit`` (``git show``), its relative imports resolved
    in ``package`` (so they reach today's modules unless rebound afterwards)."""
    source = subprocess.run(["git", "show", f"{commit}:{path}"], cwd=ROOT, check=True,
                            capture_output=True, text=True).stdout
    module = types.ModuleType(name)
    module.__file__, module.__package__ = f"{commit}:{path}", package
    sys.modules[name] = module              # dataclasses look their module up
    exec(compile(source, module.__file__, "exec"), module.__dict__)
    return module


def code_before():
    """``(build, FitProblem)`` as of OVERHEAD_BEFORE -- its mechanism.py on its linear.py,
    its problem.py on its objectives.py -- or None where the git history is not at hand."""
    try:
        linear = module_at(OVERHEAD_BEFORE, "seatfit/models/linear.py", "linear_before",
                           "seatfit.models")
        mechanism = module_at(OVERHEAD_BEFORE, "seatfit/models/mechanism.py",
                              "mechanism_before", "seatfit.models")
        objectives = module_at(OVERHEAD_BEFORE, "seatfit/fit/objectives.py",
                               "objectives_before", "seatfit.fit")
        problem = module_at(OVERHEAD_BEFORE, "seatfit/fit/problem.py", "problem_before",
                            "seatfit.fit")
    except (OSError, subprocess.CalledProcessError):
        return None
    mechanism.Assembled, mechanism.LinearModel = linear.Assembled, linear.LinearModel
    problem.objectives = objectives
    return mechanism.build, problem.FitProblem


def ms_per_call(fns, calls=200, rounds=5) -> list[float]:
    """Best-of-rounds ms per call of each function, the rounds interleaved (a-b-a-b) so
    that a shared machine's load changes hit them alike."""
    best = [np.inf] * len(fns)
    for fn in fns:
        fn()
    for _ in range(rounds):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            for _ in range(calls):
                fn()
            best[i] = min(best[i], (time.perf_counter() - t0) / calls * 1e3)
    return best


def overhead(label, spec, freq_hz, before) -> None:
    """ms per single-set frf call, now and before (same values, checked bit for bit)."""
    now = build(spec)
    p = now.defaults
    line = f"  {label}, one set, {freq_hz.size} frequencies: "
    if before is None:
        [t_now] = ms_per_call([lambda: now.frf(freq_hz, p)])
        print(line + f"{t_now:.3f} ms/call (no git history: no baseline)")
        return
    old = before(spec)
    t_now, t_old = ms_per_call([lambda: now.frf(freq_hz, p), lambda: old.frf(freq_hz, p)])
    a, b = now.frf(freq_hz, p), old.frf(freq_hz, p)
    same = all(np.array_equal(a[k], b[k]) for k in a)
    print(line + f"{t_now:.3f} ms/call, before ({OVERHEAD_BEFORE}) {t_old:.3f} ms: "
          f"{t_old / t_now:.2f}x; {freq_hz.size / t_now * 1e3:.3e} points/s; "
          f"bit-identical: {same}")


def best_time(fn, repeat=5) -> float:
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def naive_rate(model, freq_hz, params, output_row) -> float:
    """Points/s of a per-frequency numpy.linalg.solve loop (one parameter set)."""
    m = model.matrices(params)
    w = 2 * np.pi * freq_hz

    def loop():
        out = np.empty(freq_hz.size, dtype=complex)
        for i, wi in enumerate(w):
            h = np.linalg.solve(m.K + 1j * wi * m.C - wi**2 * m.M, m.b_k + 1j * wi * m.b_c)
            out[i] = output_row @ h
        return out
    return freq_hz.size / best_time(loop, repeat=3)


def report(label, model, freq_hz, n_sets, output_row, rng) -> None:
    base = model.defaults
    sets = base * rng.uniform(0.8, 1.2, size=(n_sets, base.size))
    points = freq_hz.size * n_sets
    t_modal = best_time(lambda: model.frf(freq_hz, sets))
    t_solve = best_time(lambda: model.frf(freq_hz, sets, method="solve"), repeat=2)
    naive = naive_rate(model, freq_hz, base, output_row)
    modal = points / t_modal
    print(f"{label}: {freq_hz.size} frequencies x {n_sets} parameter sets, "
          f"{len(model.output_names)} outputs")
    print(f"  naive loop (np.linalg.solve per frequency): {naive:12.3e} points/s")
    print(f"  stacked solve (method='solve'):             {points / t_solve:12.3e} points/s"
          f"  ({points / t_solve / naive:6.1f}x)")
    print(f"  modal superposition (default):              {modal:12.3e} points/s"
          f"  ({modal / naive:6.1f}x)")


def main() -> None:
    rng = np.random.default_rng(1)
    lateral = build("lateral-3dof-B")
    planar = build(spec_from_dict(PLANAR_7DOF, where="<bench 7-dof>"))
    row3 = np.array([0.0, 0.0, 1.0])                 # H3b, for the naive loop
    row7 = np.zeros(7)
    row7[1] = 1.0
    band = np.arange(0.25, 10.0 + 1e-9, 0.125)       # the y study's N = 79 points
    report("lateral-3dof-B (3x3), GA population", lateral, band, 180, row3, rng)
    report("lateral-3dof-B (3x3), one set, dense", lateral, np.linspace(0.1, 30, 2400), 1,
           row3, rng)
    dense = np.linspace(0.5, 40.0, 2400)
    report("planar 7-dof (7x7), GA population", planar, dense, 180, row7, rng)
    report("planar 7-dof (7x7), one set", planar, dense, 1, row7, rng)
    loaded = code_before()
    before = loaded[0] if loaded is not None else None
    print("per-call overhead (LinearModel.frf, one parameter set):")
    overhead("lateral-3dof-B (3x3)", "lateral-3dof-B", band, before)
    overhead("vertical-8dof-localised (8x8), 8 outputs", "vertical-8dof-localised",
             np.arange(1, 61) * 0.25, before)
    overhead("planar 7-dof (7x7)", spec_from_dict(PLANAR_7DOF, where="<bench 7-dof>"), dense,
             before)


if __name__ == "__main__":
    main()

"""HOM on the 7-DOF vertical study: wall time and final objective.

Run: python benchmarks/bench_7dof.py

Data: synthetic transmissibilities of vertical-7dof (head, chest, thigh, leg) at known
parameters on the study's 0.125..15 Hz grid (0.125 Hz step, 120 lines), with 2 % complex
Gaussian noise (seed 7), fitted with objective nie (modulus) by hom with the study's
settings (GA 180 / 18 elites / 0.85 / 100 generations -> gradient 50 iterations, 2700
evaluations -> mGA rounds), seed 1: once with the four segments jointly and once per
segment (as the study's Table 8, about 1,500 s per segment in MATLAB).

Baseline, measured in this process: the objective as a user writes it, one
``numpy.linalg.solve`` per frequency and per parameter set over matrices assembled per set
(no batching, no modal superposition), timed on a sample of parameter sets and scaled to
the evaluations hom made. The ratio is baseline time / hom wall time. Target: joint fit
under 10 s on this machine.
"""

from __future__ import annotations

import time

import numpy as np

from seatfit.fit import objectives
from seatfit.fit.problem import FitProblem, Measured, parameter_set
from seatfit.fit.runner import run_fit
from seatfit.models.mechanism import build
from seatfit.spectral.frf import FRF

TRUTH = dict(k21=70e3, k22=120e3, k31=95e3, k32=35e3, k51=40e3,
             c21=650.0, c22=300.0, c31=1200.0, c32=500.0, c51=300.0,
             k1T=3000.0, k2T=2500.0, k3T=2000.0, k4T=1500.0,
             c1T=30.0, c2T=80.0, c3T=35.0, c4T=20.0)
FREQ_HZ = np.arange(1, 121) * 0.125
NOISE = 0.02
KEY = ("k31", "k51", "c21", "c31", "c51", "c3T")   # the study's most sensitive parameters
STUDY_S_PER_SEGMENT = 1500.0          # Table 8, HOM total per body segment (MATLAB)


def synthetic(model):
    H = model.frf(FREQ_HZ, TRUTH)
    rng = np.random.default_rng(7)
    out = {}
    for name in model.output_names:
        z = rng.standard_normal(FREQ_HZ.size) + 1j * rng.standard_normal(FREQ_HZ.size)
        out[name] = H[name] + NOISE * np.abs(H[name]) * z / np.sqrt(2)
    return out


def naive_seconds_per_set(model, problem, n_sets=20) -> float:
    """Seconds per parameter set of a per-frequency solve objective over all targets."""
    rng = np.random.default_rng(3)
    X = problem.lower + rng.random((n_sets, len(problem.names))) * (problem.upper - problem.lower)
    P = problem.model_params(X)
    outputs = [m.output for m in problem.measured]
    w = 2 * np.pi * FREQ_HZ
    t0 = time.perf_counter()
    for p in P:
        m = model.matrices(p)
        # output functionals (z of each sensor point per unit coordinate; a user would
        # write the Jacobian rows by hand): taken from the engine's assembly
        asm = model._assemble(p[None, :], outputs)
        rows = {o: asm.outputs[o][0][0][1][0] for o in outputs}
        H = np.empty((w.size, model.n_dof), dtype=complex)
        for i, wi in enumerate(w):
            H[i] = np.linalg.solve(m.K + 1j * wi * m.C - wi ** 2 * m.M, m.b_k + 1j * wi * m.b_c)
        for meas, t in zip(problem.measured, problem.targets):
            objectives.evaluate("nie", t.measured, H @ rows[meas.output], t.freq_hz)
    return (time.perf_counter() - t0) / n_sets


def fit(model, data, outputs):
    measured = [Measured("bench", o, o, FRF(FREQ_HZ, data[o], "1")) for o in outputs]
    problem = FitProblem(model, parameter_set(model), measured, "nie", {"mode": "modulus"})
    t0 = time.perf_counter()
    r = run_fit(problem, optimizer="hom", options={}, seed=1, rng=np.random.default_rng(1),
                unit="bench")
    wall = time.perf_counter() - t0
    worst = max(abs(r.params[n].value / TRUTH[n] - 1) for n in KEY)
    x = np.array([TRUTH[n] for n in problem.names])
    floor = float(problem.objective(x[None, :])[0])
    return problem, r, wall, (worst, floor)


def main() -> None:
    model = build("vertical-7dof")
    data = synthetic(model)
    print(f"vertical-7dof, hom (study settings), {FREQ_HZ.size} lines 0.125-15 Hz, "
          f"{NOISE:.0%} noise")
    problem, r, wall, worst = fit(model, data, list(model.output_names))
    per_set = naive_seconds_per_set(model, problem)
    print(f"  joint (4 segments): wall {wall:6.2f} s  FVAL {r.value:.5f}  nfev {r.nfev}  "
          f"(at the truth {worst[1]:.5f})  worst of {', '.join(KEY)}: {worst[0]:.1%}")
    print(f"    naive per-frequency solve: {per_set * 1e3:.2f} ms per set -> "
          f"{per_set * r.nfev:8.1f} s for the same evaluations ({per_set * r.nfev / wall:5.1f}x)")
    print(f"    the study (MATLAB, per segment): {STUDY_S_PER_SEGMENT:.0f} s "
          f"({STUDY_S_PER_SEGMENT / wall:5.0f}x)")
    total = 0.0
    for name in model.output_names:
        _, r1, wall1, worst1 = fit(model, data, [name])
        total += wall1
        print(f"  {name:<6} alone:        wall {wall1:6.2f} s  FVAL {r1.value:.5f}  "
              f"nfev {r1.nfev}  (at the truth {worst1[1]:.5f})  worst key: {worst1[0]:.1%}")
    print(f"  four segments alone: {total:.2f} s (the study: {4 * STUDY_S_PER_SEGMENT:.0f} s, "
          f"{4 * STUDY_S_PER_SEGMENT / total:.0f}x)")


if __name__ == "__main__":
    main()

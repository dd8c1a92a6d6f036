"""Time-domain simulation speed: 60 s of random vibration at a 1 kHz output rate.

Run: python benchmarks/bench_simulate.py

Model: an 8-DOF vertical tree of the size of Liu & Qiu's model (pelvis on the ischial,
mid-thigh and front-thigh seat springs; viscera, trunk, head, thighs and legs above it),
with quadratic softening (eq. 2) on seven springs, tuned so that the equivalent
stiffnesses fall by about 15 % at 1 m/s^2 rms. Targets (the simulate issue): linear
< 0.2 s, nonlinear < 0.5 s. Baselines in this process: scipy.integrate.solve_ivp (RK45,
rtol 1e-6) on the same equations with the base inputs linear between samples, the
plain-numpy fixed-step RK4 (``method="rk4"``), and the relaxation as it was before issue
7's speed work (``simulate_before``: the code of commit BEFORE, read with ``git show``),
for the ratios. The model derivation (sympy, once per model structure, cached) is timed
separately.
"""

from __future__ import annotations

import subprocess
import sys
import time
import types
from pathlib import Path

import numpy as np
import yaml
from scipy.integrate import solve_ivp

from seatfit.models.spec import spec_from_dict
from seatfit.simulate import random_excitation, simulate
from seatfit.simulate.response import _System

MODEL = yaml.safe_load("""
name: bench-8dof-softening
direction: z
coordinates: [z1, z2, z3, z4, z5, z6, z7, z8]
bodies:
  frame:   {mass: m0, moves_with: base}
  pelvis:  {mass: m1, position: z1}
  viscera: {mass: m2, position: z2}
  trunk:   {mass: m3, position: z3}
  head:    {mass: m4, position: z4}
  thighs:  {mass: m5, position: z5}
  legs:    {mass: m6, position: z6}
  arms:    {mass: m7, position: z7}
  feet:    {mass: m8, position: z8}
elements:
  - {type: spring_damper, name: ischial, between: [base, pelvis], k: k1, c: c1, kn: kn1}
  - {type: spring_damper, name: mid_thigh, between: [base, thighs], k: k2, c: c2, kn: kn2}
  - {type: spring_damper, name: front_thigh, between: [base, legs], k: k3, c: c3, kn: kn3}
  - {type: spring_damper, name: viscera, between: [pelvis, viscera], k: k4, c: c4, kn: kn4}
  - {type: spring_damper, name: lumbar, between: [pelvis, trunk], k: k5, c: c5, kn: kn5}
  - {type: spring_damper, name: neck, between: [trunk, head], k: k6, c: c6}
  - {type: spring_damper, name: hip, between: [pelvis, thighs], k: k7, c: c7, kn: kn7}
  - {type: spring_damper, name: knee, between: [thighs, legs], k: k8, c: c8, kn: kn8}
  - {type: spring_damper, name: shoulder, between: [trunk, arms], k: k9, c: c9}
  - {type: spring_damper, name: ankle, between: [legs, feet], k: k10, c: c10}
  - {type: spring_damper, name: floor, between: [base, feet], k: k11, c: c11}
outputs:
  am: {kind: apparent_mass}
  am_ischial: {kind: apparent_mass, elements: [ischial]}
  head: {kind: transmissibility, body: head}
  trunk: {kind: transmissibility, body: trunk}
  thighs: {kind: transmissibility, body: thighs}
parameters: {}
""")
VALUES = {"m0": 4, "m1": 12, "m2": 8, "m3": 20, "m4": 5, "m5": 10, "m6": 6, "m7": 5,
          "m8": 2, "k1": 86423, "k2": 18873, "k3": 64537, "k4": 27216, "k5": 60000,
          "k6": 40000, "k7": 50000, "k8": 30000, "k9": 15000, "k10": 80000, "k11": 100000,
          "c1": 900, "c2": 300, "c3": 500, "c4": 400, "c5": 600, "c6": 300, "c7": 500,
          "c8": 300, "c9": 150, "c10": 400, "c11": 800}
SOFT = ("ischial", "mid_thigh", "front_thigh", "viscera", "lumbar", "hip", "knee")
KN = {"ischial": "kn1", "mid_thigh": "kn2", "front_thigh": "kn3", "viscera": "kn4",
      "lumbar": "kn5", "hip": "kn7", "knee": "kn8"}


ROOT = Path(__file__).resolve().parents[1]
BEFORE = "ab4fff1"      # the last commit before issue 7's speed work


def _module_at(commit: str, path: str, name: str) -> types.ModuleType:
    source = subprocess.run(["git", "show", f"{commit}:{path}"], cwd=ROOT, check=True,
                            capture_output=True, text=True).stdout
    module = types.ModuleType(name)
    module.__file__ = f"{commit}:{path}"
    sys.modules[name] = module              # dataclasses look their module up
    exec(compile(source, module.__file__, "exec"), module.__dict__)
    return module


def simulate_before():
    """``simulate`` as of commit BEFORE (its response.py on its state_space.py), or None
    where the git history is not at hand."""
    try:
        state_space = _module_at(BEFORE, "seatfit/simulate/state_space.py",
                                 "state_space_before")
        response = _module_at(BEFORE, "seatfit/simulate/response.py", "response_before")
    except (OSError, subprocess.CalledProcessError):
        return None
    response.DiscreteLTI = state_space.DiscreteLTI
    return response.simulate


def spec_with(kn: dict[str, float]):
    data = dict(MODEL)
    params = {k: {"value": float(v), "bounds": [0, 1e6], "units": "-"} for k, v in
              VALUES.items()}
    for name, p in KN.items():
        params[p] = {"value": float(kn.get(name, 0.0)), "bounds": [-1e12, 1e12],
                     "units": "N/m^2"}
    data["parameters"] = params
    return spec_from_dict(data)


def best_of(*fns, repeats=3):
    """[(best wall time, last result)] of each function, the runs interleaved
    (a-b-a-b...) so that a shared machine's load changes hit them alike."""
    times = [[] for _ in fns]
    outs = [None] * len(fns)
    for _ in range(repeats):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            outs[i] = fn()
            times[i].append(time.perf_counter() - t0)
    return [(min(t), out) for t, out in zip(times, outs)]


def main() -> None:
    motion = random_excitation(60.0, 1000.0, 1.0, np.random.default_rng(1), (0.25, 30.0))
    linear = spec_with({})
    t0 = time.perf_counter()
    simulate(linear, motion, lead_in_s=0)          # derivation (sympy) happens here
    derive = time.perf_counter() - t0
    [(t_lin, res)] = best_of(lambda: simulate(linear, motion, lead_in_s=0))
    # kn so that each spring softens by ~15 % at this magnitude (statistical linearisation)
    stretches = {}
    probe = spec_with({k: 1e-9 for k in SOFT})
    sig = simulate(probe, motion, lead_in_s=0).stretch
    for name in SOFT:
        k0 = VALUES[f"k{list(KN).index(name) + 1}" if name not in ("hip", "knee") else
                    ("k7" if name == "hip" else "k8")]
        stretches[name] = 0.15 * k0 / (np.sqrt(8 / np.pi) * sig[name].std())
    nonlinear = spec_with(stretches)
    simulate(nonlinear, motion, lead_in_s=0)       # derivation of the probed structure
    old = simulate_before()
    if old is None:
        [(t_nl, res_nl)] = best_of(lambda: simulate(nonlinear, motion, lead_in_s=0))
    else:
        (t_nl, res_nl), (t_old, res_old) = best_of(
            lambda: simulate(nonlinear, motion, lead_in_s=0),
            lambda: old(nonlinear, motion, lead_in_s=0))
    [(t_rk4, res_rk4)] = best_of(
        lambda: simulate(nonlinear, motion, lead_in_s=0, method="rk4"), repeats=1)
    # solve_ivp on the same first-order system (the same matrices, inputs linear between
    # samples)
    sys_ = _System(nonlinear, ["am"])
    a, b, _, _ = sys_.state_space(sys_.nl.k0)
    nl, n = sys_.nl, sys_.n
    t = motion.t
    u, v = motion.displacement, motion.velocity
    bu, bphi = b[:, :2], b[:, 2:]

    def rhs(tt, x):
        uu, vv = np.interp(tt, t, u), np.interp(tt, t, v)
        d = nl.g @ x[:n] + nl.g_u * uu
        return a @ x + bu[:, 0] * uu + bu[:, 1] * vv + bphi @ (nl.kn * d * np.abs(d))
    x0 = sys_.rest_state(u[0], v[0])
    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0, t[-1]), x0, t_eval=t, rtol=1e-6, atol=1e-10)
    t_ivp = time.perf_counter() - t0
    d_ivp = nl.g @ sol.y[:n] + nl.g_u[:, None] * u[None, :]
    d_nl = np.array([res_nl.stretch[k] for k in nl.keys])
    d_rk4 = np.array([res_rk4.stretch[k] for k in nl.keys])
    err_nl = np.max(np.abs(d_nl - d_ivp)) / np.max(np.abs(d_ivp))
    err_rk4 = np.max(np.abs(d_rk4 - d_ivp)) / np.max(np.abs(d_ivp))
    print(f"60 s at 1 kHz, 8 DOF (16 states), {len(res.outputs)} outputs")
    print(f"  model derivation (once per structure): {derive:.2f} s")
    print(f"  linear, exact FOH + modal recursion : {t_lin:.3f} s   (target < 0.2 s)")
    print(f"  nonlinear, 7 softening springs      : {t_nl:.3f} s   (target < 0.5 s), "
          f"{res_nl.iterations} relaxation iterations")
    if old is not None:
        d_old = np.array([res_old.stretch[k] for k in nl.keys])
        print(f"  nonlinear, relaxation before ({BEFORE}): {t_old:.3f} s, "
              f"{res_old.iterations} iterations: now {t_old / t_nl:.1f}x faster; max stretch "
              f"difference {np.max(np.abs(d_nl - d_old)) / np.max(np.abs(d_old)):.1e} "
              "(relaxation tol 1e-8)")
    print(f"  nonlinear, plain-numpy RK4          : {t_rk4:.2f} s")
    print(f"  scipy solve_ivp RK45 rtol 1e-6      : {t_ivp:.2f} s   ({sol.nfev} evaluations)")
    print(f"  ratio solve_ivp / relaxation        : {t_ivp / t_nl:.0f}x;  "
          f"RK4 / relaxation: {t_rk4 / t_nl:.0f}x")
    print(f"  max stretch difference vs solve_ivp : relaxation {err_nl:.1e}, rk4 {err_rk4:.1e}"
          " (of the largest stretch)")


if __name__ == "__main__":
    main()

"""Random recovery problems for bench_recovery.py: a random truth, band and noise level.

One problem of a model, drawn from its own ``numpy.random.SeedSequence``:

* truth: every varying parameter log-uniform in the inner half of its catalog bounds
  (:func:`truth_range`): [lo, hi] with lo > 0 in log coordinates, lo^0.75 hi^0.25 ..
  lo^0.25 hi^0.75; a parameter bounded by [0, hi] (every lateral and fore-aft one) is
  taken to span the two decades below its bound, [hi/100, hi], so its inner half is
  hi x 0.032..0.32 (lateral-3dof-B: m1 3.2-32 kg, k1 3.2-32 kN/m, c2 63-630 N s/m,
  around the catalog's 48 kg, 25 kN/m, 58 N s/m); a parameter spanning less than a
  decade is uniform in its linear inner half. A draw whose moving body is not a seated
  adult's (BODY_MASS_KG, the masses less those moving with the base), whose FRF is not
  finite over the band or whose lowest mode is not damped is drawn again (counted in
  ``rejected``);
* band 0.25 Hz .. f_hi, f_hi uniform in 10..30 Hz, on the Welch grid (df = 0.125 Hz);
* data: the model FRF at the truth plus complex circular Gaussian noise of relative
  standard deviation ``noise`` (uniform in 0.5..2 %), ``random_error = noise`` and the
  coherence that gives that random error with N_AVG averages (bench_recovery.py says
  why not simulated time histories);
* fitted quantities: the model's apparent-mass outputs by ``qe_complex``, or, without
  one, its transmissibility outputs by ``nie`` (the defaults of ``seatfit simulate``'s
  study config); no weights; start: the catalog start, never the truth.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np

from seatfit.fit.problem import FitProblem, Measured, parameter_set
from seatfit.models.mechanism import build
from seatfit.spectral.frf import FRF

DF_HZ = 0.125
F_LO_HZ = 0.25
F_HI_HZ = (10.0, 30.0)
NOISE = (0.005, 0.02)
ZERO_LOWER_DECADES = 2.0   # a [0, hi] parameter's truth: the two decades below hi
N_AVG = 15                  # 65 s records, 8 s Hann segments, 50 % overlap
MAX_DRAWS = 1000
BODY_MASS_KG = (30.0, 120.0)    # the moving body of a seated adult (the seeds' 50-90 kg)


@dataclass
class RecoveryProblem:
    model: str
    index: int
    problem: FitProblem
    truth: np.ndarray           # varying parameters, in problem.names order
    f_truth: float              # the objective at the truth
    f_hi: float
    noise: float
    rejected: int               # truths drawn again (not finite / lowest mode undamped)
    optimizer_seed: np.random.SeedSequence

    def rng(self) -> np.random.Generator:
        """A fresh generator from this problem's optimiser stream, the same for each
        optimiser: made from a copy of the SeedSequence (a generator that spawns, as
        scipy's Sobol does, advances the sequence it was made from)."""
        seq = self.optimizer_seed
        return np.random.default_rng(np.random.SeedSequence(seq.entropy, spawn_key=seq.spawn_key))


def problem_seed(seed: int, model: str, index: int) -> np.random.SeedSequence:
    """The child of ``SeedSequence(seed)`` for (model, problem): keyed by the model's name,
    so a problem does not change with the other models or the number of problems run."""
    root = np.random.SeedSequence(seed)
    return np.random.SeedSequence(root.entropy, spawn_key=(zlib.crc32(model.encode()), index))


def fitted_outputs(model) -> tuple[list[str], str]:
    """(outputs, objective): the apparent masses by qe_complex, else the transmissibilities
    by nie."""
    for kind, objective in (("apparent_mass", "qe_complex"), ("transmissibility", "nie")):
        outputs = [o for o in model.output_names if model.output_kind(o) == kind]
        if outputs:
            return outputs, objective
    raise ValueError(f"model {model.name} has no apparent-mass or transmissibility output")


def body_mass_kg(model, full: dict) -> float:
    """The moving body's mass: the bodies' masses, less those moving with the base (a seat
    frame above the force plate)."""
    return float(sum(full[b.mass] for b in model.spec.bodies.values()
                     if b.moves_with is None and isinstance(b.mass, str)))


def physical(model, full: dict, freq: np.ndarray, outputs: list[str]) -> bool:
    """A seated adult's body mass (BODY_MASS_KG), a finite FRF over the band and a damped
    lowest mode."""
    if not BODY_MASS_KG[0] <= body_mass_kg(model, full) <= BODY_MASS_KG[1]:
        return False
    H = model.frf(freq, full, outputs=outputs)
    if not all(np.all(np.isfinite(h)) for h in H.values()):
        return False
    modes = model.modes(full)
    return bool(modes) and np.isfinite(modes[0][1]) and modes[0][1] > 0


def noisy_frf(H: np.ndarray, freq: np.ndarray, noise: float, units: str,
              rng: np.random.Generator, n_avg: int = N_AVG) -> FRF:
    """``H`` plus complex circular Gaussian noise, sd ``noise |H|`` in the real and in the
    imaginary part: |H| and the phase then have the relative sd ``noise`` that the FRF's
    random_error states (Bendat & Piersol's normalised random error), from ``n_avg``
    Welch averages."""
    z = rng.standard_normal(H.size) + 1j * rng.standard_normal(H.size)
    coherence = 1.0 / (1.0 + 2.0 * n_avg * noise ** 2)       # random_error(coherence) = noise
    return FRF(freq, H + noise * np.abs(H) * z, units, np.full(H.size, coherence),
               np.full(H.size, noise), n_avg)


def truth_range(lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lo, hi, log) of the truth draw per parameter: the inner half of the bounds, in log
    coordinates (``log`` True) for a positive range spanning a decade or more and for a
    [0, hi] range (taken as [hi / 10**ZERO_LOWER_DECADES, hi]), linear otherwise."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    a = np.where(lower > 0, lower, upper * 10.0 ** -ZERO_LOWER_DECADES)
    log = (lower >= 0) & (upper >= 10 * a)
    with np.errstate(divide="ignore", invalid="ignore"):
        la, lb = np.log(np.where(log, a, 1.0)), np.log(np.where(log, upper, 1.0))
    lo = np.where(log, np.exp(0.75 * la + 0.25 * lb), 0.75 * lower + 0.25 * upper)
    hi = np.where(log, np.exp(0.25 * la + 0.75 * lb), 0.25 * lower + 0.75 * upper)
    return lo, hi, log


def draw_truth(lo: np.ndarray, hi: np.ndarray, log: np.ndarray,
               rng: np.random.Generator) -> np.ndarray:
    """One truth: log-uniform in [lo, hi] where ``log``, uniform elsewhere."""
    t = rng.uniform(size=lo.size)
    with np.errstate(divide="ignore", invalid="ignore"):
        geometric = lo * (hi / np.where(log, lo, 1.0)) ** t
    return np.where(log, geometric, lo + (hi - lo) * t)


def draw(name: str, seed: int, index: int) -> RecoveryProblem:
    """Problem ``index`` of model ``name`` (module docstring)."""
    model = build(name)
    params = parameter_set(model)
    lo, hi, log = truth_range(params.lower, params.upper)
    outputs, objective = fitted_outputs(model)
    data_seed, optimizer_seed = problem_seed(seed, name, index).spawn(2)
    rng = np.random.default_rng(data_seed)
    f_hi = rng.uniform(*F_HI_HZ)
    noise = rng.uniform(*NOISE)
    freq = np.arange(round(F_LO_HZ / DF_HZ), int(f_hi / DF_HZ) + 1) * DF_HZ
    for rejected in range(MAX_DRAWS):
        truth = draw_truth(lo, hi, log, rng)
        full = params.full(truth)
        if physical(model, full, freq, outputs):
            break
    else:
        raise RuntimeError(f"{name}: no physical truth in {MAX_DRAWS} draws")
    H = model.frf(freq, full, outputs=outputs)
    measured = [Measured("s01", "am" if o == "apparent_mass" else o, o,
                         noisy_frf(H[o], freq, noise, model.output_units(o), rng))
                for o in outputs]
    problem = FitProblem(model, params, measured, objective, weights="none")
    f_truth = float(problem.objective(truth[None, :])[0])
    return RecoveryProblem(name, index, problem, truth, f_truth, f_hi, noise, rejected,
                           optimizer_seed)

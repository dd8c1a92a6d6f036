"""Random diagnose studies for bench_diagnose_random.py: a random truth with one hidden
physical effect, or none.

One study of an apparent-mass family (``FAMILIES``: lateral on lateral-3dof-B, fore-aft
on foreaft-C), drawn from its own ``numpy.random.SeedSequence`` (issue #19's benchmark;
vertical 7-DOF and impact families come later):

* truth: the family's model, every varying parameter as in the recovery benchmark
  (:func:`recovery_problems.draw_truth`: log-uniform in the inner half of the bounds, a
  seated adult's body mass, a damped lowest mode); the masses moving with the base (a
  seat frame: ``m_f``, fore-aft ``m1``) are fixed at their truth in the config, as when
  the seat was weighed;
* band 0.25 Hz .. f_hi, f_hi uniform in 10..30 Hz (df = 0.125 Hz); three sessions at
  0.3, 0.98 and 1.92 m/s² rms (flat input spectrum over the band);
* hidden effect: none, or one drawn uniformly from the kinds below, its place uniformly
  from where it applies, its size drawn from the ranges below and drawn again until the
  largest change of the apparent mass over the band (at the top magnitude for
  softening) is 5-30 % of |H| (``VISIBLE``; a kind and place that no size in its range
  makes visible at this truth is drawn again, kind and place too):

  ======================  ============================================================
  attached_mass at base,  f0 log-uniform in [2 f_lo, 0.8 f_hi] (f_lo = 1 Hz), mass
  every moving body       2-15 % of the body mass, zeta 0.05-0.3
  link at a moving body   to ground: k log-uniform 10-20 000 N/m, c 1-2 000 N s/m (a
                          link stiffer than ~50 N/m changes the AM by more than 30 %
                          at 0.25 Hz: the visible-but-modest ones are soft)
  rigid_mass at base      +-1..8 kg
  delay at the AM         +-2..20 ms
  hysteretic_damping      at every stiffness: eta 0.05-0.4
  softening               at every stiffness: kn that lowers k by 5-30 % at the top
                          magnitude by the linear response's stretch (each session's
                          k_eq then solved by statistical linearisation; no solution,
                          a collapsing spring, is drawn again)
  ======================  ============================================================

* data: the model FRF plus complex circular Gaussian noise of relative sd ``noise``
  (uniform in 0.5..2 %), with that random error stored, as the recovery benchmark makes
  them (not time histories: the estimator's own bias is #19's calibration question).

The hidden effect's "name at place" is what a correct top suggestion names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import optimize

from recovery_problems import DF_HZ, F_HI_HZ, F_LO_HZ, NOISE, MAX_DRAWS, body_mass_kg, \
    draw_truth, noisy_frf, physical, problem_seed, truth_range
from seatfit.effects import apply_effects
from seatfit.fit.problem import parameter_set
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model

FAMILIES = {"lateral": "lateral-3dof-B", "foreaft": "foreaft-C"}   # apparent-mass chains
MAGNITUDES = (0.3, 0.98, 1.92)
VISIBLE = (0.05, 0.30)
SIZE_DRAWS = 100            # sizes tried before the effect's kind and place are drawn again
KINDS = ("none", "attached_mass", "link", "rigid_mass", "delay", "hysteretic_damping",
         "softening")


def places(spec) -> dict[str, tuple[str, ...]]:
    """Where each kind applies on a chain model: masses at the base and every moving
    body, links at every moving body, loss and softening at every stiffness."""
    moving = tuple(b for b, body in spec.bodies.items() if body.moves_with is None)
    springs = tuple(e.key for e in spec.elements if e.k is not None)
    return {"attached_mass": ("base", *moving), "link": moving, "rigid_mass": ("base",),
            "delay": ("apparent_mass",), "hysteretic_damping": springs, "softening": springs}


def fixed_masses(spec) -> tuple[str, ...]:
    """The masses moving with the base (a seat frame): fixed at their truth in the
    config, as when the seat was weighed (a rigid mass is otherwise unidentifiable)."""
    return tuple(b.mass for b in spec.bodies.values() if b.moves_with is not None)
KEY = {"attached_mass": "f0_hz", "link": "k", "rigid_mass": "mass_kg", "delay": "tau_s",
       "hysteretic_damping": "eta", "softening": "kn"}


@dataclass
class DiagnoseStudy:
    model: str
    index: int
    truth: dict[str, float]
    f_hi: float
    noise: float
    effect: dict | None                    # as in model.effects, None for a control
    key_value: float | None                # the effect's key parameter (KEY)
    change: float                          # largest relative change of the AM in band
    spectra: dict = field(repr=False)      # {session: FRF}
    redraws: int = 0
    clean: dict = field(default_factory=dict, repr=False)   # {session: H without noise}

    @property
    def hidden(self) -> str:
        return "none" if self.effect is None else f"{self.effect['effect']} at {self.effect['at']}"


def _log_uniform(rng, lo, hi):
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _size(kind: str, rng, body_kg: float, f_hi: float) -> dict:
    if kind == "attached_mass":
        return {"f0_hz": _log_uniform(rng, 2.0, 0.8 * f_hi),
                "mass_kg": rng.uniform(0.02, 0.15) * body_kg, "zeta": rng.uniform(0.05, 0.3)}
    if kind == "link":
        return {"k": _log_uniform(rng, 10.0, 2e4), "c": _log_uniform(rng, 1.0, 2e3)}
    if kind == "rigid_mass":
        return {"mass_kg": float(rng.choice([-1, 1]) * rng.uniform(1.0, 8.0))}
    if kind == "delay":
        return {"tau_s": float(rng.choice([-1, 1]) * rng.uniform(0.002, 0.02))}
    if kind == "hysteretic_damping":
        return {"eta": rng.uniform(0.05, 0.4)}
    if kind == "softening":
        return {"drop": rng.uniform(0.05, 0.30)}
    raise ValueError(kind)


def _equivalent_k(model, full: dict, at: str, kn: float, freq, psd) -> float | None:
    """k_eq = k0 - 2 sqrt(2/pi) kn sigma(k_eq) of element ``at``, solved independently
    (None: no equilibrium above 0.1 % of k0, the spring collapses)."""
    k_name = model.spec.element(at).k
    k0 = full[k_name]

    def gap(k):
        stretch = model.frf(freq, {**full, k_name: k}, outputs=[f"stretch_{at}"])[f"stretch_{at}"]
        sigma = math.sqrt(np.trapezoid(np.abs(stretch) ** 2 * psd, freq))
        return k - (k0 - 2 * math.sqrt(2 / math.pi) * kn * sigma)
    try:
        return optimize.brentq(gap, 1e-3 * k0, k0)
    except ValueError:
        return None


def _psds(freq: np.ndarray) -> list[np.ndarray]:
    """Each session's input spectrum: its magnitude's rms flat over the band, (m/s²)²/Hz."""
    return [np.full(freq.size, m ** 2 / (freq[-1] - freq[0])) for m in MAGNITUDES]


def _responses(kind, at, size, spec, full, freq) -> tuple[list[np.ndarray], dict | None]:
    """The apparent mass of each session with the effect, and the effect's config entry."""
    psds = _psds(freq)
    if kind == "none":
        H = build(spec).frf(freq, full, outputs=["apparent_mass"])["apparent_mass"]
        return [H] * len(MAGNITUDES), None
    if kind == "softening":
        soft = build(apply_effects(spec, [{"effect": "softening", "at": at}]))
        k_name = soft.spec.element(at).k
        stretch = soft.frf(freq, full, outputs=[f"stretch_{at}"])[f"stretch_{at}"]
        sigma = math.sqrt(np.trapezoid(np.abs(stretch) ** 2 * psds[-1], freq))
        # a first kn from the linear response's stretch; the drop is then what k_eq gives
        kn = size["drop"] * full[k_name] / (2 * math.sqrt(2 / math.pi) * sigma)
        out = []
        for psd in psds:
            k = _equivalent_k(soft, full, at, kn, freq, psd)
            if k is None:
                return None, None
            H = soft.frf(freq, {**full, k_name: k}, outputs=["apparent_mass"])
            out.append(H["apparent_mass"])
        return out, {"effect": "softening", "at": at, "kn": kn}
    entry = {"effect": kind, "at": at, **{k: v for k, v in size.items()}}
    model = build(apply_effects(spec, [entry]))
    values = dict(full)
    for name in model.param_names:
        if name not in values:
            values[name] = model.spec.parameters[name].value
    H = model.frf(freq, values, outputs=["apparent_mass"])["apparent_mass"]
    return [H] * len(MAGNITUDES), entry


def draw(seed: int, index: int, family: str = "lateral") -> DiagnoseStudy:
    """Study ``index`` of a family (module docstring)."""
    name = FAMILIES[family]
    spec = load_model(name)
    model = build(spec)
    params = parameter_set(model)
    lo, hi, log = truth_range(params.lower, params.upper)
    rng = np.random.default_rng(problem_seed(seed, f"diagnose-{name}", index))
    where = places(spec)
    f_hi = rng.uniform(*F_HI_HZ)
    noise = rng.uniform(*NOISE)
    freq = np.arange(round(F_LO_HZ / DF_HZ), int(f_hi / DF_HZ) + 1) * DF_HZ
    for _ in range(MAX_DRAWS):
        full = params.full(draw_truth(lo, hi, log, rng))
        if physical(model, full, freq, ["apparent_mass"]):
            break
    else:
        raise RuntimeError(f"{name}: no physical truth in {MAX_DRAWS} draws")
    base = model.frf(freq, full, outputs=["apparent_mass"])["apparent_mass"]
    body = body_mass_kg(model, full)
    redraws = 0
    while True:
        kind = KINDS[rng.integers(len(KINDS))]
        at = None if kind == "none" else where[kind][rng.integers(len(where[kind]))]
        for _ in range(SIZE_DRAWS):
            size = {} if kind == "none" else _size(kind, rng, body, f_hi)
            H, entry = _responses(kind, at, size, spec, full, freq)
            if H is None:
                continue
            change = float(np.max(np.abs(H[-1] - base) / np.abs(base)))
            if kind == "none" or (VISIBLE[0] <= change <= VISIBLE[1]
                                  and all(np.all(np.isfinite(h)) for h in H)):
                break
            redraws += 1
        else:
            continue            # no size of this kind and place is visible here: redraw
        break
    psds = _psds(freq)
    spectra = {f"e{i + 1}": replace(noisy_frf(h, freq, noise, "kg", rng), input_psd=psd)
               for i, (h, psd) in enumerate(zip(H, psds))}
    key = None if entry is None else entry["kn" if kind == "softening" else KEY[kind]]
    return DiagnoseStudy(name, index, full, f_hi, noise, entry, key, change, spectra, redraws,
                         dict(zip(spectra, H)))

"""Random diagnose studies for bench_diagnose_random.py: a random truth with one hidden
physical effect, or none.

One study of a family (``FAMILIES``), drawn from its own ``numpy.random.SeedSequence``
(issue #19's benchmark; the impact family: impact_problems.py):

==========  ===================  =========================================================
family      model                fitted quantities
==========  ===================  =========================================================
lateral     lateral-3dof-B       the apparent mass ``am`` (seat_force / seat_acc)
foreaft     foreaft-C            the apparent mass ``am``
vertical7   vertical-7dof        the transmissibilities of vertical-7dof.yaml: ``head``,
                                 ``trunk``, ``thigh``, ``leg`` (seat_acc -> head_acc,
                                 chest_acc, thigh_acc, leg_acc: IMU channels)
==========  ===================  =========================================================

* truth: the family's model, every varying parameter as in the recovery benchmark
  (:func:`recovery_problems.draw_truth`: log-uniform in the inner half of the bounds, a
  seated adult's body mass, a damped lowest mode); the masses moving with the base (a
  seat frame: ``m_f``, fore-aft ``m1``) are fixed at their truth in the config, as when
  the seat was weighed (vertical-7dof has none; its segment masses, inertias and
  geometry are fixed in the catalog, Table 2);
* band 0.25 Hz .. f_hi, f_hi uniform in 10..30 Hz (sizes judged visible on 0.125 Hz
  lines); three sessions at 0.3, 0.98 and 1.92 m/s² rms (flat input spectrum over the
  band);
* hidden effect: none, or one drawn uniformly from the family's kinds (``Family.kinds``),
  its place uniformly from where it applies (:func:`places`), its size drawn from the
  ranges below and drawn again until the largest relative change of any fitted quantity
  over the band (at the top magnitude for softening) is 5-30 % of |H| (``VISIBLE``; a
  kind and place that no size in its range makes visible at this truth is drawn again,
  kind and place too):

  ======================  ============================================================
  attached_mass           f0 log-uniform in [2 f_lo, 0.8 f_hi] (f_lo = 1 Hz), mass
                          2-15 % of the body mass, zeta 0.05-0.3. Chains: at the base
                          and every moving body. Planar: at every moving body's centre
                          of mass, moving along a direction uniform in [0, 180) deg
                          (from +x towards +z); not at the base, whose motion is
                          prescribed: a mass on it changes no transmissibility
  link                    k log-uniform 10-20 000 N/m, c 1-2 000 N s/m (a link stiffer
                          than ~50 N/m changes the AM by more than 30 % at 0.25 Hz: the
                          visible-but-modest ones are soft). Chains: every moving body
                          to ground. Planar: every moving body's centre of mass to
                          ground along the excitation, to the base along it, and to the
                          base across it (to ground across it is the same model: the
                          base does not move across its excitation)
  rigid_mass at base      +-1..8 kg (apparent-mass families only: a transmissibility
                          does not see it)
  delay                   +-2..20 ms: AM families at the apparent mass (the model
                          output); vertical7 at one IMU output channel (head_acc,
                          chest_acc, thigh_acc, leg_acc: ``at=<channel>``)
  hysteretic_damping      at every stiffness (planar: the torsional joints too): eta
                          0.05-0.4
  softening               at every translational stiffness (softening needs one; the
                          planar model's torsional joints are left out): kn that lowers
                          k by 5-30 % at the top magnitude by the linear response's
                          stretch (each session's k_eq then solved by statistical
                          linearisation from the ``stretch_<element>`` output; no
                          solution, a collapsing spring, is drawn again)
  ======================  ============================================================

* data: what a Welch H1 estimate of each quantity expects (Hann segments of a length
  log-uniform in 4..16 s, from a seed stream of its own: lines 1/segment apart, the
  response averaged over the window's spectral window, :func:`_estimated`) plus complex
  circular Gaussian noise of relative sd ``noise[quantity]`` (each uniform in 0.5..2 %),
  with that random error and the averages of a 64 s record stored. A lab's estimate is
  blurred so: by 5 random errors at a lateral apparent-mass peak on 8 s segments, and
  the estimate of a fore-aft study on 4.6 s segments misses its own sharp response by
  up to 17 (noise included).
  ``draw(..., welch=False)`` gives the studies as first drawn: the model's own responses
  on 8 s lines, the same truths, effects and sizes.

The hidden effect's "name at place" (:attr:`DiagnoseStudy.hidden`) is what a correct top
suggestion names, in diagnose's own terms (its ``effect`` and ``at``): a delay on a channel
that only one fitted quantity is formed from (as output, no plate mass) is that quantity's
model output's delay, the same model, and diagnose names it by the output
(``delay at head`` for a skew of ``head_acc``). A link is at the right place when it is at
the right body; whether its far end (``to``) and direction agree too is
:func:`link_agrees`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import optimize

from recovery_problems import DF_HZ, F_HI_HZ, F_LO_HZ, MAX_DRAWS, N_AVG, NOISE, \
    body_mass_kg, draw_truth, noisy_frf, physical, problem_seed, truth_range
from seatfit.effects import apply_effects
from seatfit.fit.problem import parameter_set
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model
from seatfit.spectral.resolution import blurred

MAGNITUDES = (0.3, 0.98, 1.92)
SEGMENT_S = (4.0, 16.0)     # Welch segment length, log-uniform: lines 0.06-0.25 Hz apart
WINDOW = "hann"
RECORD_S = 64.0             # each session's record (15 averages of 8 s segments)
VISIBLE = (0.05, 0.30)
SIZE_DRAWS = 100            # sizes tried before the effect's kind and place are drawn again
KINDS = ("none", "attached_mass", "link", "rigid_mass", "delay", "hysteretic_damping",
         "softening")      # the apparent-mass families'


@dataclass(frozen=True)
class Quantity:
    """A fitted quantity as the study config declares it: formed from log channels
    ``input`` (the acceleration of the denominator) and ``output`` (force or response
    acceleration), compared with model output ``model_output``."""

    name: str
    kind: str                   # apparent_mass | transmissibility
    model_output: str
    input: str
    output: str


@dataclass(frozen=True)
class Family:
    model: str
    quantities: tuple[Quantity, ...]
    kinds: tuple[str, ...]
    delays: tuple[str, ...]     # where a delay is hidden: model outputs or log channels
    objective: str              # the study config's fit objective (and its options)
    objective_options: dict = field(default_factory=dict)

    @property
    def outputs(self) -> list[str]:
        return [q.model_output for q in self.quantities]


_AM = (Quantity("am", "apparent_mass", "apparent_mass", "seat_acc", "seat_force"),)
# the quantities of configs/vertical-7dof.yaml (its IMU channels, the chest IMU's trunk)
_VERTICAL = tuple(Quantity(name, "transmissibility", name, "seat_acc", channel)
                  for name, channel in (("head", "head_acc"), ("trunk", "chest_acc"),
                                        ("thigh", "thigh_acc"), ("leg", "leg_acc")))
FAMILIES = {
    "lateral": Family("lateral-3dof-B", _AM, KINDS, ("apparent_mass",), "qe_complex"),
    "foreaft": Family("foreaft-C", _AM, KINDS, ("apparent_mass",), "qe_complex"),
    # fitted as the shipped config fits them: nie on the moduli (IMU transmissibilities)
    "vertical7": Family("vertical-7dof", _VERTICAL,
                        ("none", "attached_mass", "link", "delay", "hysteretic_damping",
                         "softening"),
                        tuple(q.output for q in _VERTICAL), "nie", {"mode": "modulus"}),
}


def places(spec, family: Family | None = None) -> dict[str, tuple[dict, ...]]:
    """Where each kind applies, as the effect entry's place fields (``at``, and on planar
    models a link's ``to`` and ``direction``; module docstring): masses at the base (chains)
    and every moving body, links at every moving body, loss at every stiffness, softening
    at every translational one, delays at ``family.delays`` (default: the model's
    apparent-mass output)."""
    moving = tuple(b for b, body in spec.bodies.items() if body.moves_with is None)
    springs = tuple(e.key for e in spec.elements if e.k is not None)
    translational = tuple(e.key for e in spec.elements
                          if e.k is not None and e.type == "spring_damper")
    delays = family.delays if family else ("apparent_mass",)
    if spec.planar:
        across = "x" if spec.excitation == "z" else "z"
        ends = (("ground", spec.excitation), ("base", spec.excitation), ("base", across))
        links = tuple({"at": b, "to": to, "direction": d} for b in moving for to, d in ends)
        masses = moving                 # the base's motion is prescribed (docstring)
    else:
        links = tuple({"at": b} for b in moving)
        masses = ("base", *moving)
    return {"attached_mass": tuple({"at": b} for b in masses), "link": links,
            "rigid_mass": ({"at": "base"},), "delay": tuple({"at": d} for d in delays),
            "hysteretic_damping": tuple({"at": s} for s in springs),
            "softening": tuple({"at": s} for s in translational)}


def fixed_masses(spec) -> tuple[str, ...]:
    """The masses moving with the base (a seat frame): fixed at their truth in the
    config, as when the seat was weighed (a rigid mass is otherwise unidentifiable)."""
    return tuple(b.mass for b in spec.bodies.values() if b.moves_with is not None)


KEY = {"attached_mass": "f0_hz", "link": "k", "rigid_mass": "mass_kg", "delay": "tau_s",
       "hysteretic_damping": "eta", "softening": "kn"}


def named_at(entry: dict, family: Family) -> str:
    """Where diagnose names effect ``entry``: its ``at``, except a delay on a channel that
    exactly one fitted quantity is formed from, as its output and without a plate mass
    (every transmissibility's response channel): that quantity's model output (the same
    model; diagnose keeps the output's delay, :func:`seatfit.diagnose.search.candidates`)."""
    at = entry["at"]
    if entry["effect"] != "delay":
        return at
    uses = [q for q in family.quantities if at in (q.input, q.output)]
    if len(uses) == 1 and uses[0].output == at and uses[0].kind == "transmissibility":
        return uses[0].model_output
    return at


def link_agrees(hidden: dict, found: dict, excitation: str | None) -> bool:
    """Whether a found link's far end and direction are the hidden one's (a planar link
    across the excitation reaches the same model to ground or to the base; a chain link
    has neither: always)."""
    if excitation is None:
        return True
    d_h, d_f = hidden.get("direction", excitation), found.get("direction") or excitation
    if d_h != d_f:
        return False
    return d_h != excitation or hidden.get("to", "ground") == (found.get("to") or "ground")


@dataclass
class DiagnoseStudy:
    model: str
    index: int
    truth: dict[str, float]
    f_hi: float
    noise: dict[str, float]                # {quantity: relative random error}
    effect: dict | None                    # as in model.effects, None for a control
    key_value: float | None                # the effect's key parameter (KEY)
    change: float                          # largest relative change of a quantity in band
    spectra: dict = field(repr=False)      # {session: {quantity: FRF}}
    redraws: int = 0
    family: str = "lateral"
    at: str | None = None                  # where diagnose names the effect (named_at)
    clean: dict = field(default_factory=dict, repr=False)   # {session: {quantity: H}}, noiseless
    segment_s: float = 8.0                 # the Welch segment: lines 1 / segment_s apart

    @property
    def hidden(self) -> str:
        return "none" if self.effect is None else f"{self.effect['effect']} at {self.at}"


def _log_uniform(rng, lo, hi):
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _size(kind: str, rng, body_kg: float, f_hi: float, planar: bool = False) -> dict:
    if kind == "attached_mass":
        size = {"f0_hz": _log_uniform(rng, 2.0, 0.8 * f_hi),
                "mass_kg": rng.uniform(0.02, 0.15) * body_kg, "zeta": rng.uniform(0.05, 0.3)}
        if planar:              # at a moving body: a direction (rad from +x towards +z)
            size["direction"] = float(rng.uniform(0.0, math.pi))
        return size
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


def _quantities(model, values: dict, freq, family: Family) -> dict[str, np.ndarray]:
    """Each fitted quantity: its model output, skewed by the model's channel delays as
    the quantity is formed from its channels (channel(t) = true(t - tau): the output
    channel's skew multiplies by exp(-j w tau), the input's by exp(+j w tau); plate mass 0,
    as write_study declares it)."""
    H = model.frf(freq, values, outputs=family.outputs)
    delays = dict(getattr(model.spec, "channel_delays", None) or {})
    out = {}
    for q in family.quantities:
        tau = values.get(delays.get(q.output), 0.0) - values.get(delays.get(q.input), 0.0)
        out[q.name] = H[q.model_output] * np.exp(-2j * np.pi * freq * tau)
    return out


def _sessions(kind, place, size, spec, full, freq) -> tuple[list[tuple] | None, dict | None]:
    """Each session's (model, parameter values) with the effect, and the effect's config
    entry (softening: each session's k_eq at its level, solved on ``freq``)."""
    psds = _psds(freq)
    if kind == "none":
        return [(build(spec), full)] * len(MAGNITUDES), None
    at = place["at"]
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
            out.append((soft, {**full, k_name: k}))
        return out, {"effect": "softening", "at": at, "kn": kn}
    entry = {"effect": kind, **place, **size}
    model = build(apply_effects(spec, [entry]))
    values = dict(full)
    for name in model.param_names:
        if name not in values:
            values[name] = model.spec.parameters[name].value
    return [(model, values)] * len(MAGNITUDES), entry


def _estimated(model, values: dict, freq, family: Family) -> dict[str, np.ndarray]:
    """What a Welch H1 estimate with ``WINDOW`` segments of line spacing ``freq``'s
    expects of each quantity: the response averaged over the window's spectral window
    (:func:`seatfit.spectral.resolution.blurred`, Bendat & Piersol 8.5.1; checked
    against scipy's Welch estimate of a time history in tests/test_diagnose_judged.py)."""
    names = [q.name for q in family.quantities]
    def H_of(f):                    # every quantity from one evaluation of the model
        H = _quantities(model, values, f, family)
        return np.stack([H[n] for n in names])
    expected, _ = blurred(H_of, freq, WINDOW)
    return dict(zip(names, expected))


def _n_avg(segment_s: float) -> int:
    """Welch averages of a RECORD_S record in segments of ``segment_s``, 50 % overlap."""
    return int((RECORD_S - segment_s) // (segment_s / 2)) + 1


def draw(seed: int, index: int, family: str = "lateral", welch: bool = True) -> DiagnoseStudy:
    """Study ``index`` of a family (module docstring); ``welch=False``: the model's own
    responses on 8 s lines, as the benchmark drew them before its estimates carried the
    window's blurring."""
    fam = FAMILIES[family]
    name = fam.model
    spec = load_model(name)
    model = build(spec)
    params = parameter_set(model)
    lo, hi, log = truth_range(params.lower, params.upper)
    rng = np.random.default_rng(problem_seed(seed, f"diagnose-{name}", index))
    where = places(spec, fam)
    f_hi = rng.uniform(*F_HI_HZ)
    noise = {q.name: rng.uniform(*NOISE) for q in fam.quantities}
    freq = np.arange(round(F_LO_HZ / DF_HZ), int(f_hi / DF_HZ) + 1) * DF_HZ
    for _ in range(MAX_DRAWS):
        full = params.full(draw_truth(lo, hi, log, rng))
        if physical(model, full, freq, fam.outputs):
            break
    else:
        raise RuntimeError(f"{name}: no physical truth in {MAX_DRAWS} draws")
    base = _quantities(model, full, freq, fam)
    body = body_mass_kg(model, full)
    redraws = 0
    while True:
        kind = fam.kinds[rng.integers(len(fam.kinds))]
        place = None if kind == "none" else where[kind][rng.integers(len(where[kind]))]
        for _ in range(SIZE_DRAWS):
            size = {} if kind == "none" else _size(kind, rng, body, f_hi,
                                                    spec.planar and place["at"] != "base")
            sessions, entry = _sessions(kind, place, size, spec, full, freq)
            if sessions is None:
                continue
            H = [_quantities(m, v, freq, fam) for m, v in sessions]
            change = max(float(np.max(np.abs(H[-1][q] - base[q]) / np.abs(base[q])))
                         for q in base)
            if kind == "none" or (VISIBLE[0] <= change <= VISIBLE[1]
                                  and all(np.all(np.isfinite(h)) for hs in H
                                          for h in hs.values())):
                break
            redraws += 1
        else:
            continue            # no size of this kind and place is visible here: redraw
        break
    # the Welch segment from a stream of its own: the truth, the effect and its size are
    # those drawn without it (welch=False: 8 s lines, the model's own responses)
    segment_s = 8.0
    if welch:
        segment_s = _log_uniform(np.random.default_rng(problem_seed(
            seed, f"diagnose-segment-{name}", index)), *SEGMENT_S)
        df = 1.0 / segment_s
        freq = np.arange(math.ceil(F_LO_HZ / df - 1e-9), int(f_hi / df) + 1) * df
        H = [_quantities(m, v, freq, fam) for m, v in sessions]
    measured = [_estimated(m, v, freq, fam) for m, v in sessions] if welch else H
    psds = _psds(freq)
    units = {q.name: model.output_units(q.model_output) for q in fam.quantities}
    n_avg = _n_avg(segment_s) if welch else N_AVG
    spectra = {f"e{i + 1}": {q: replace(noisy_frf(h, freq, noise[q], units[q], rng, n_avg),
                                        input_psd=psd) for q, h in hs.items()}
               for i, (hs, psd) in enumerate(zip(measured, psds))}
    key = None if entry is None else entry["kn" if kind == "softening" else KEY[kind]]
    return DiagnoseStudy(name, index, full, f_hi, noise, entry, key, change, spectra, redraws,
                         family, None if entry is None else named_at(entry, fam),
                         dict(zip(spectra, H)), segment_s)

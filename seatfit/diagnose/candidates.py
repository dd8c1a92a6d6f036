"""Which effects to try, from the failures' signatures, and where to start each.

:func:`candidates` lists the effects worth trying on a model (with first guesses from
the failures, or neutral ones where nothing fails), :func:`variants` the other starts
a candidate is explored from, :func:`softening_starts` and :func:`softening_guess` the
starts of a joint softening fit, :func:`trends` the per-session stiffness trends that
point at softening, and :func:`config_entry` the model.effects entry of a fitted
candidate. Fitting and scoring are in :mod:`.search`.
"""

from __future__ import annotations

import math

import numpy as np

from ..effects.catalog import EFFECTS
from ..errors import ModelError
from ..fit.record import FitRecord
from ..models.nonlinear import stretch_rms
from .residuals import Failure
from .search import Candidate

TREND_T = 3.0              # |t| of a parameter's slope against magnitude that makes a trend

# -- signatures -> candidates ----------------------------------------------------------

def trends(baseline: list[FitRecord], sessions) -> dict[str, float]:
    """t statistic of the slope of each varying stiffness against magnitude.

    Weighted least squares of the per-session fitted values on the session magnitudes,
    weights 1/stderr^2; |t| > TREND_T is a trend (negative: softening with magnitude).
    Needs at least two magnitudes and finite standard errors.
    """
    mags = {s.id: s.magnitude for s in sessions}
    for s in sessions:                  # per: mean units are named by their magnitude
        if s.magnitude is not None:
            mags[f"mean-{s.magnitude:g}"] = s.magnitude
    per_session = [f for f in baseline if len(f.sessions) == 1 and mags.get(f.sessions[0])]
    x = np.array([mags[f.sessions[0]] for f in per_session], dtype=float)
    if len(set(x)) < 2:
        return {}
    out = {}
    for name, p in per_session[0].params.items():
        if not p.vary or p.units != "N/m":
            continue
        y = np.array([f.params[name].value for f in per_session])
        se = np.array([f.params[name].stderr for f in per_session])
        if not np.all(np.isfinite(se) & (se > 0)):
            continue
        w = 1.0 / se ** 2
        xm = np.sum(w * x) / np.sum(w)
        sxx = np.sum(w * (x - xm) ** 2)
        slope = np.sum(w * (x - xm) * (y - np.sum(w * y) / np.sum(w))) / sxx
        out[name] = float(slope / np.sqrt(1.0 / sxx))
    return out


def candidates(spec, failures: list[Failure], quantity_kinds: dict[str, str],
               output_of: dict[str, str], stiffness_trends: dict[str, float],
               channels: dict | None = None, n_magnitudes: int = 0,
               band_hz: tuple[float, float] | None = None) -> list[Candidate]:
    """Effects worth trying, with first guesses from the failures (deduplicated).

    Where nothing fails (every unit at its noise floor) the same effects are tried from
    neutral guesses (an attached resonance at the band's geometric centre ``band_hz``,
    small delays and masses): each session alone can absorb an effect that all of them
    together show once it is shared (:mod:`.shared`).

    ``channels`` ({quantity: seatfit.fit.problem.Channels} of the fitted quantities)
    adds a delay at each log channel of a failing quantity, besides the delay of its
    model output. Delays that make the same model are tried once: each acts on the
    fitted quantities as a set of (quantity, sign, plate mass) in
    ``(H + m_p) exp(-s j w tau) - m_p``, the same set up to the sign of tau (its bounds
    are symmetric) is the same model, and the first kept wins (the output's delay, then
    the output channel's, then the input's). With no plate mass, the output channel of
    a quantity no other fitted quantity shares is its output delay.

    On planar models an attached mass is tried at the base (along the excitation) and at
    every moving body's centre of mass along a fitted direction (:func:`_attached`); a
    link from every moving body's centre of mass to the base along the excitation and
    across it (the other in-plane axis: a backrest at the trunk, the seat at the thigh,
    the floor at the foot, a headrest) and to fixed ground along the excitation (hands on
    a wheel or a rail off the platform): 3 links per body, 15 on the 7-DOF model. Named
    points and the links' other directions are left to the user (``model.effects``):
    they multiply the candidates without a failure signature that tells them apart.
    """
    moving = [b for b, body in spec.bodies.items() if body.moves_with is None]
    out: dict[tuple, Candidate] = {}
    channels = {q: c for q, c in (channels or {}).items() if q in output_of and c is not None}
    delay_models: set = set()

    def add(effect: dict, joint: bool = False):
        key = (effect["effect"], effect.get("at"), effect.get("to"), effect.get("direction"))
        if key in out:
            return
        try:                            # an effect the model already has there is none
            EFFECTS[effect["effect"]].apply(spec, **{k: v for k, v in effect.items()
                                                     if k != "effect"})
        except ModelError:
            return
        out[key] = Candidate(effect, joint)

    def same_model(acts: set) -> bool:
        """Whether a delay acting as ``acts`` is one already kept (else keep it)."""
        key = min(tuple(sorted(acts)), tuple(sorted((q, -s, m) for q, s, m in acts)))
        if not acts or key in delay_models:
            return True
        delay_models.add(key)
        return False

    def add_delays(q: str, tau: float):
        """The delay of quantity q's model output, then of each of its channels."""
        tau = float(np.clip(tau, -0.049, 0.049))
        o = output_of[q]
        same_model({(p, 1, 0.0) for p, op in output_of.items() if op == o})
        add({"effect": "delay", "at": o, "tau_s": tau})
        if q not in channels:
            return
        for c, sign in ((channels[q].output, 1), (channels[q].input, -1)):
            acts = set()
            for p, ch in channels.items():
                s_ = (c == ch.output) - (c == ch.input)
                if s_:
                    acts.add((p, s_, ch.plate_mass_kg if ch.kind == "apparent_mass" else 0.0))
            # (a channel named as a model output would be that output's delay)
            if c not in spec.outputs and not same_model(acts):
                add({"effect": "delay", "at": c, "tau_s": sign * tau})

    if spec.planar:
        across = "x" if spec.excitation == "z" else "z"
        places = (("base", spec.excitation), ("base", across), ("ground", spec.excitation))
        # a first guess a tenth of the model's own translational stiffnesses
        ks = [spec.parameters[e.k].value for e in spec.elements if e.type == "spring_damper"
              and e.k in spec.parameters]
        k_planar = float(np.clip(0.1 * np.median(ks), 50.0, 1e5)) if ks else 2000.0

    def add_links(k: float, c: float):
        for at in moving:
            if spec.planar:
                for to, d in places:
                    add({"effect": "link", "at": at, "to": to, "direction": d,
                         "k": k_planar, "c": k_planar / 20})
            else:
                add({"effect": "link", "at": at, "k": k, "c": c})

    for f in sorted(failures, key=lambda f: -f.max_sigma):
        am = quantity_kinds.get(f.quantity) == "apparent_mass"
        if f.kind in ("peak", "notch"):
            mass = float(np.clip(0.4 * abs(f.detail["delta"]), 0.5, 30.0)) if am else 5.0
            for at in ["base", *moving]:
                add(_attached(spec, at, f.detail["f_hz"], mass, band_hz))
        elif f.kind == "low_frequency":
            w = 2 * np.pi * f.detail["f_hz"]
            k = float(np.clip(w ** 2 * abs(f.detail["delta"]), 50.0, 1e5)) if am else 2000.0
            add_links(k, k / 20)
        elif f.kind == "phase_drift":
            add_delays(f.quantity, f.detail["tau_s"])
        elif f.kind == "offset" and am:
            add({"effect": "rigid_mass", "at": "base",
                 "mass_kg": float(np.clip(f.detail["delta"].real, -59, 59))})
    # effects that act over the whole range are always worth a try where anything fails
    worst = {}
    for f in failures:
        if f.quantity not in worst or f.max_sigma > worst[f.quantity].max_sigma:
            worst[f.quantity] = f
    for q, f in worst.items():
        add_delays(q, f.detail["tau_s"])
        if quantity_kinds.get(q) == "apparent_mass":
            add({"effect": "rigid_mass", "at": "base",
                 "mass_kg": float(np.clip(f.detail["offset"].real, -59, 59))})
    search = bool(failures) or band_hz is not None
    if not failures and band_hz is not None:
        f_mid = math.sqrt(max(band_hz[0], 0.5) * band_hz[1])
        for at in ["base", *moving]:
            add(_attached(spec, at, f_mid, 5.0, band_hz))
        for q in output_of:
            add_delays(q, 0.002)
            if quantity_kinds.get(q) == "apparent_mass":
                add({"effect": "rigid_mass", "at": "base", "mass_kg": 1.0})
    if search:
        # a contact to ground (hands on a wheel, a backrest) stiffens the whole response;
        # a baseline that fits well without it shows no low-frequency signature, so it
        # is always tried, from a stiffness that the variants scale by 0.1 and 10
        add_links(2000.0, 100.0)
    if search and spec.planar and spec.gravity is None:
        add({"effect": "gravity", "at": "model"})
    if search:
        for e in spec.elements:
            if e.k is not None and e.eta is None:
                add({"effect": "hysteretic_damping", "at": e.key, "eta": 0.1})
    # softening shows across magnitudes, in a joint fit: per-session fits absorb it (each
    # session its own stiffness, and the others move with it), so their trend test can be
    # weak or even of the wrong sign. From three magnitudes every stiffness is tried; with
    # two (where a held-out magnitude cannot check it), where the per-session values fall
    # significantly (|t| > TREND_T)
    keys = {e.k: e.key for e in spec.elements if e.k is not None and e.kn is None}
    for k_name, key in keys.items():
        t = stiffness_trends.get(k_name)
        if n_magnitudes >= 3 or (t is not None and t <= -TREND_T):
            add({"effect": "softening", "at": key}, joint=True)
    return list(out.values())


def attached_f0s(f0_hz: float, band_hz: tuple[float, float]) -> list[float]:
    """The resonances an attached mass is tried from: its guess ``f0_hz`` and four spread
    over the band, twice its lower edge (0.5 Hz at least) to 0.8 of its upper, each more
    than 15 % from those before it."""
    lo, hi = band_hz
    kept: list[float] = []
    for f in [f0_hz, *np.geomspace(max(lo, 0.5) * 2, hi * 0.8, 4)]:
        if all(abs(f / k - 1) > 0.15 for k in kept):
            kept.append(float(f))
    return kept


def _attached(spec, at: str, f0_hz: float, mass_kg: float, band_hz) -> dict:
    """An attached-mass candidate whose stiffness range holds every resonance it is
    tried from (:func:`attached_f0s`): each start must be reachable from the others.
    A range set by the first guess alone (a resonance a factor 5 either way) held a
    2.2 Hz mass out of reach of a search that started from a failure at 22 Hz.
    On a planar model a mass at a body moves along a fitted direction (``free``): no
    failure tells which, and one fixed to the excitation axis cannot take the place of
    an oblique one (a 143 deg mass at the head was named a link at the trunk)."""
    effect = {"effect": "attached_mass", "at": at, "f0_hz": f0_hz, "mass_kg": mass_kg}
    if spec.planar and at != "base":
        effect["direction"] = "free"
    if band_hz is not None:
        f0s = attached_f0s(f0_hz, band_hz)
        effect["f0_range_hz"] = [min(f0s), max(f0s)]
    return effect


def variants(cand: Candidate, band_hz: tuple[float, float], failures: list[Failure]) -> list[dict]:
    """Starting guesses to try for a candidate: its own, plus the other plausible ones.

    An attached mass is tried at every failure frequency and at a few frequencies
    spread over the band (a baseline fit often absorbs an unmodelled resonance and
    moves the visible failure away from it); a link at four stiffness scales, 0.01 to
    10 times its guess (a soft contact of tens of N/m shows only below a few Hz).
    """
    e = cand.effect
    if e["effect"] == "attached_mass":
        return [{**e, "f0_hz": f} for f in attached_f0s(e["f0_hz"], band_hz)]
    if e["effect"] == "link":
        return [{**e, "k": e["k"] * s, "c": e["c"] * s} for s in (0.01, 0.1, 1.0, 10.0)]
    return [e]


def config_entry(candidate: Candidate) -> dict:
    """The model.effects entry that reproduces a fitted candidate (fitted values as guesses)."""
    e, p, at = dict(candidate.effect), candidate.params, candidate.at
    if e["effect"] == "attached_mass" and p:
        m, k, c = p[f"m_a_{at}"], p[f"k_a_{at}"], p[f"c_a_{at}"]
        e.update(mass_kg=m, f0_hz=math.sqrt(k / m) / (2 * math.pi),
                 zeta=min(max(c / (2 * math.sqrt(k * m)), 1e-3), 1.9))
        if f"th_a_{at}" in p:                    # direction: free, from where it stood
            e.update(angle_rad=p[f"th_a_{at}"])
    elif e["effect"] == "link" and p:
        e.update(k=p[f"k_l_{at}"], c=p[f"c_l_{at}"])
    elif e["effect"] == "rigid_mass" and p:
        e.update(mass_kg=p["m_rigid"])
    elif e["effect"] == "softening" and p:
        e.update(kn=p[f"kn_{at}"])
    elif e["effect"] == "delay" and p:           # at an output or a log channel: tau_<at>
        e.update(tau_s=p[f"tau_{at}"])
    elif e["effect"] == "hysteretic_damping" and p:
        e.update(eta=p[f"eta_{at}"])
    return {k: (float(v) if isinstance(v, (int, float, np.floating)) else v) for k, v in e.items()}


SOFTENING_DROPS = (0.05, 0.15, 0.3)     # stiffness lost at the top level, as starts


def top_stretch(model, spec, element: str, values: dict, problems) -> float:
    """The largest rms stretch of ``element`` over the sessions (``problems``, each with
    its input PSD) at ``values``; 0 where no session has an input PSD."""
    P = np.array([[values.get(n, spec.parameters[n].value) for n in model.param_names]])
    return max((float(stretch_rms(model, P, m.frf.freq_hz, m.frf.input_psd,
                                  f"stretch_{element}")[0])
                for p in problems for m in p.measured if m.frf.input_psd is not None),
               default=0.0)


def softening_kn_max(model, spec, element: str, values: dict, problems) -> float | None:
    """An upper bound of kn from the data: the softening that takes all of twice the
    baseline's stiffness at the top level's rms stretch (``top_stretch``), where the
    effect's default (a 1 mm stretch halving the catalog stiffness) knows neither the
    fitted stiffness nor the study's levels (None without a stretch)."""
    sigma, k = top_stretch(model, spec, element, values, problems), values[spec.element(element).k]
    if not (sigma > 0 and k > 0):
        return None
    return 2 * k / (2 * math.sqrt(2 / math.pi) * sigma)


def softening_starts(model, spec, element: str, values: dict, problems) -> list[dict]:
    """Starts of a joint softening fit that span the plausible range: k_eq at the highest
    input level ``SOFTENING_DROPS`` below k0 (k_eq = k0 - 2 sqrt(2/pi) kn sigma, sigma the
    largest rms stretch of the sessions at ``values``), k0 raised by half the drop so that
    the middle level keeps the baseline's stiffness. Where the per-session trend is weak
    (every session absorbed its own stiffness), a start at kn = 0 sits on the bound."""
    e = spec.element(element)
    sigma = top_stretch(model, spec, element, values, problems)
    k = values[e.k]
    if not (sigma > 0 and k > 0):
        return []
    return [{e.k: k * (1 + d / 2), f"kn_{element}": d * k * (1 + d / 2) /
             (2 * math.sqrt(2 / math.pi) * sigma)} for d in SOFTENING_DROPS]


def softening_guess(model, spec, element: str, fits: list[FitRecord], problems, sessions):
    """k0 and kn from the per-session stiffness against each session's rms stretch."""
    e = spec.element(element)
    mags = {s.id: s.magnitude for s in sessions}
    mags.update({f"mean-{s.magnitude:g}": s.magnitude for s in sessions if s.magnitude})
    sig, ks = [], []
    for (problem, fit) in zip(problems, fits):
        m = problem.measured[0]
        values = np.array([[fit.params[n].value if n in fit.params else
                            spec.parameters[n].value for n in model.param_names]])
        out = f"stretch_{element}"
        sig.append(float(stretch_rms(model, values, m.frf.freq_hz, m.frf.input_psd, out)[0]))
        ks.append(fit.params[e.k].value)
    if len(set(sig)) < 2 or not all(mags.get(f.sessions[0]) for f in fits):
        return None
    slope, intercept = np.polyfit(sig, ks, 1)
    kn = max(-slope / (2 * math.sqrt(2 / math.pi)), 0.0)
    return {e.k: float(intercept), f"kn_{element}": float(kn)}

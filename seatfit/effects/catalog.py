"""The physical effects: each a function ModelSpec -> ModelSpec, with first guesses.

Every effect adds parameters with bounds and a first guess (``value``), usually taken
from a failure signature of the residual (the frequency of an unmodelled peak gives
``f0_hz``). Parameter and body names carry the attachment point, so the same effect can
be added at several places: ``attached_mass`` at ``base`` adds body ``ma_base`` and
parameters ``m_a_base``, ``k_a_base``, ``c_a_base``.

=====================  ====================================================================
effect                 physical reading
=====================  ====================================================================
attached_mass          a mass on a spring-damper at a body or the base: a seat or cushion
                       resonance, an unmodelled body segment, a loose sensor mount
link                   a spring-damper from a body to fixed ground or the base: hands on a
                       steering wheel, backrest contact
rigid_mass             mass moving rigidly with the base: uncorrected plate or frame mass
softening              the element's stiffness falls with vibration magnitude, k0 and kn
                       shared by all sessions (soft-tissue nonlinearity)
delay                  a pure time delay on a log channel (through every quantity formed
                       from it) or a model output: DAQ skew, wireless IMU clocks
hysteretic_damping     frequency-independent (structural) damping on an element: foam and
                       tissue loss (complex stiffness k (1 + j eta))
gravity                gravity's geometric stiffness in a planar model: the inverted-
                       pendulum effect of the upper body
=====================  ====================================================================
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Callable

from ..errors import ModelError
from ..models.spec import ModelSpec, spec_from_dict

G0 = 9.80665
_PLAIN_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class Effect:
    name: str
    reading: str                               # one sentence: what it means physically
    targets: str                               # what `at` names: bodies, elements, outputs
    apply: Callable[..., ModelSpec]


def _param(value, lo, hi, units, description=""):
    """A new parameter; a first guess outside its bounds is an error, never clipped."""
    if not lo <= value <= hi:
        raise ModelError(f"{description}: {value:g} {units} lies outside [{lo:g}, {hi:g}]")
    return {"value": float(value), "bounds": [float(lo), float(hi)], "units": units,
            "description": description}


def _body_or_base(spec: ModelSpec, at: str, effect: str) -> None:
    if at != "base" and at not in spec.bodies:
        raise ModelError(f"effect {effect}: at={at!r} is not a body of {spec.name}; use base "
                         f"or one of {', '.join(spec.bodies)}")


def _planar_direction(spec: ModelSpec, direction, effect: str) -> tuple[tuple[str, str], str]:
    """A planar effect's direction as unit ([ex, ez] expressions, label for names).

    ``None`` is the model's excitation axis; ``x`` and ``z`` the axes; a number an angle
    in rad from +x towards +z (the convention of the catalog's segment angles); a pair
    ``[ex, ez]`` of numbers or expressions of parameters (e.g. the backrest normal
    ``[-sin(th2_0), cos(th2_0)]``), normalised here."""
    direction = spec.excitation if direction is None else direction
    if direction in ("x", "z"):
        return (("1", "0") if direction == "x" else ("0", "1")), direction
    if isinstance(direction, (int, float)) and not isinstance(direction, bool) and \
            math.isfinite(direction):
        return (repr(math.cos(direction)), repr(math.sin(direction))), \
            f"a{round(math.degrees(direction)) % 360}"
    if isinstance(direction, (list, tuple)) and len(direction) == 2 and \
            all(isinstance(d, (str, int, float)) and not isinstance(d, bool)
                for d in direction):
        if all(isinstance(d, (int, float)) for d in direction) and \
                not math.hypot(*direction) > 0:
            raise ModelError(f"effect {effect}: direction={list(direction)!r} has no length")
        ex, ez = (f"({d})" for d in direction)
        norm = f"sqrt({ex}**2 + {ez}**2)"
        return (f"{ex}/{norm}", f"{ez}/{norm}"), "d"
    raise ModelError(f"effect {effect}: direction={direction!r}: expected x, z, an angle "
                     f"(rad, from +x towards +z) or [ex, ez]")


def _planar_end(spec: ModelSpec, at: str, point, effect: str) -> str:
    """The element end on body ``at``: its named point, else the body (centre of mass)."""
    if point is None:
        return at
    moving = [p for p, pt in spec.points.items() if pt.on is None]
    if point not in moving:
        raise ModelError(f"effect {effect}: point={point!r} is not a moving point of "
                         f"{spec.name}; points: {', '.join(moving) or 'none'}")
    return point


def _taken(spec: ModelSpec) -> set[str]:
    return {*spec.parameters, *spec.bodies, *spec.points, *spec.coordinate_names,
            *(e.key for e in spec.elements), *(e.name for e in spec.elements if e.name)}


def _names(spec: ModelSpec, patterns: dict[str, str], at: str, tag: str, effect: str) -> dict:
    """The names of an effect's new entries: ``pattern.format(at)`` (the chain names, kept
    for the first effect of its kind at ``at``); if one is taken (a second link or mass at
    the same place), ``at_tag`` in place of ``at``, ``tag`` saying what differs."""
    taken = _taken(spec)
    for place in (at, f"{at}_{tag}" if tag else None):
        if place is None:
            continue
        names = {key: pattern.format(place) for key, pattern in patterns.items()}
        if not taken & set(names.values()):
            return names
    clash = ", ".join(sorted(taken & set(names.values())))
    raise ModelError(f"effect {effect}: {spec.name} already has it at {at}"
                     f"{f' ({tag})' if tag else ''}: {clash} exist")


def attached_mass(spec: ModelSpec, at: str = "base", f0_hz: float = 8.0,
                  mass_kg: float = 5.0, zeta: float = 0.2, point: str | None = None,
                  direction=None, f0_range_hz=None, angle_rad: float | None = None
                  ) -> ModelSpec:
    """A mass on a spring-damper joined to ``at``; resonance near ``f0_hz`` (guess).

    The stiffness may range over 1/25 to 25 times the guess's, ``mass_kg (2 pi f0_hz)^2``
    (the resonance a factor 5 either way at the guessed mass); ``f0_range_hz: [lo, hi]``
    widens that to the stiffnesses of resonances from ``lo`` to ``hi`` at the guessed mass,
    the same factors beyond (a search over the band must reach a resonance far below or
    above its first guess), and the damping's range with it.

    Planar models: the mass sits at ``point`` of body ``at`` (default the body's centre of
    mass) and moves on the spring along ``direction`` (default the excitation axis; see
    :func:`_planar_direction`), carried by the point across it; its coordinate is the
    spring's stretch. ``direction: free`` fits it: a parameter ``th_a_<at>`` (rad, from +x
    towards +z) starting at ``angle_rad`` (default the excitation axis), free over 0.6 pi
    either way (a spring's axis and its opposite are one). At the base (which translates
    along the excitation only) the mass moves along the excitation axis.
    """
    _body_or_base(spec, at, "attached_mass")
    if not 0 < f0_hz < 1000 or mass_kg <= 0 or not 0 <= zeta < 2:
        raise ModelError(f"effect attached_mass: needs 0 < f0_hz, 0 < mass_kg, 0 <= zeta < 2; "
                         f"got f0_hz={f0_hz}, mass_kg={mass_kg}, zeta={zeta}")
    if spec.planar and at != "base" and spec.bodies[at].moves_with is not None:
        raise ModelError(f"effect attached_mass: body {at!r} moves with the base; use at=base")
    if spec.planar and at == "base" and point is not None:
        raise ModelError(f"effect attached_mass: at=base, point={point!r}: the base translates "
                         "rigidly, every point of it alike (omit point)")
    k = mass_kg * (2 * math.pi * f0_hz) ** 2
    c = 2 * zeta * math.sqrt(k * mass_kg)
    f_lo, f_hi = _f0_range(f0_range_hz, f0_hz)
    k_lo, k_hi = (mass_kg * (2 * math.pi * f) ** 2 for f in (f_lo, f_hi))
    free = direction == "free"
    if angle_rad is not None and not free:
        raise ModelError("effect attached_mass: angle_rad is the first guess of "
                         "direction=free; give the direction itself otherwise")
    if free and (not spec.planar or at == "base"):
        raise ModelError("effect attached_mass: direction=free needs a planar model and a "
                         "moving body (the base moves along its excitation only)")
    if free:
        label = "free"
        tag = "_".join(filter(None, (point, label)))
    elif spec.planar:
        (ex, ez), label = _planar_direction(spec, direction, "attached_mass")
        tag = "_".join(filter(None, (point, label)))
    else:
        if point is not None or direction is not None:
            raise ModelError(f"effect attached_mass: {spec.name} is a chain (one direction, "
                             "bodies without points); omit point and direction")
        label, tag = spec.direction, ""
    patterns = {"body": "ma_{}", "coord": f"{label}_a_{{}}", "m": "m_a_{}", "k": "k_a_{}",
                "c": "c_a_{}", **({"th": "th_a_{}"} if free else {})}
    n = _names(spec, patterns, at, tag, "attached_mass")
    angle = {}
    if free:
        th0 = (0.0 if spec.excitation == "x" else math.pi / 2) if angle_rad is None \
            else float(angle_rad)
        angle = {n["th"]: _param(th0, th0 - 0.6 * math.pi, th0 + 0.6 * math.pi, "rad",
                                 f"attached-mass direction at {at}, from +x towards +z")}
        (ex, ez), _ = _planar_direction(spec, [f"cos({n['th']})", f"sin({n['th']})"],
                                        "attached_mass")
    coord = n["coord"]
    element = {"type": "spring_damper", "between": [at, n["body"]], "k": n["k"], "c": n["c"]}
    if not spec.planar:
        body = {"mass": n["m"], "position": coord}
    elif at == "base":
        if label != spec.excitation:
            raise ModelError(f"effect attached_mass: at=base, direction={direction!r}: the "
                             f"base moves along {spec.excitation} only; a mass on it moves "
                             f"along {spec.excitation} (omit direction)")
        body = {"mass": n["m"], "x": f"({ex})*{coord}", "z": f"({ez})*{coord}"}
        element["direction"] = [ex, ez]
    else:
        end = _planar_end(spec, at, point, "attached_mass")
        where = spec.points[end] if point is not None else spec.bodies[at]
        body = {"mass": n["m"], "x": f"{where.x} + ({ex})*{coord}",
                "z": f"{where.z} + ({ez})*{coord}"}
        element.update(between=[end, n["body"]], direction=[ex, ez])
    return spec.extend(
        coordinates={coord: {"units": "m"}} if spec.planar else [coord],
        bodies={n["body"]: body},
        elements=[element],
        parameters={
            n["m"]: _param(mass_kg, 0.05, 60.0, "kg", f"attached mass at {at}"),
            n["k"]: _param(k, k_lo / 25, k_hi * 25, "N/m", f"attached-mass stiffness at {at}"),
            n["c"]: _param(c, 0.0, 40 * zeta * math.sqrt(k_hi * mass_kg) + 100, "N s/m",
                           f"attached-mass damping at {at}"),
            **angle,
        })


def _f0_range(f0_range_hz, f0_hz: float) -> tuple[float, float]:
    """``f0_range_hz`` as (lo, hi) Hz, widened to hold the guess ``f0_hz``."""
    if f0_range_hz is None:
        return f0_hz, f0_hz
    try:
        lo, hi = (float(f) for f in f0_range_hz)
    except (TypeError, ValueError):
        raise ModelError(f"effect attached_mass: f0_range_hz must be [lo, hi] in Hz; got "
                         f"{f0_range_hz!r}") from None
    if not 0 < lo <= hi < 1000:
        raise ModelError(f"effect attached_mass: f0_range_hz needs 0 < lo <= hi < 1000 Hz; "
                         f"got [{lo:g}, {hi:g}]")
    return min(lo, f0_hz), max(hi, f0_hz)


def link(spec: ModelSpec, at: str, to: str = "ground", k: float = 2000.0,
         c: float = 200.0, point: str | None = None, direction=None) -> ModelSpec:
    """A spring-damper from body ``at`` to fixed ``ground`` (or the ``base``).

    Planar models: from ``point`` of body ``at`` (default the body's centre of mass)
    along ``direction`` (default the excitation axis; x, z, an angle in rad from +x
    towards +z, or [ex, ez]); with ``to=base`` the far end moves with the base. The
    parameters are ``k_l_<at>``, ``c_l_<at>`` as in a chain; a second link at the same
    body gets ``k_l_<at>_<point>_<to>_<direction>`` (e.g. ``k_l_trunk_base_x``).
    """
    moving = [b for b, body in spec.bodies.items() if body.moves_with is None]
    if at not in moving:
        raise ModelError(f"effect link: at={at!r} is not a moving body of {spec.name}; use "
                         f"one of {', '.join(moving)}")
    if to not in ("ground", "base"):
        raise ModelError(f"effect link: to={to!r} must be ground or base")
    if spec.planar:
        (ex, ez), label = _planar_direction(spec, direction, "link")
        end = _planar_end(spec, at, point, "link")
        element = {"between": [to, end], "direction": [ex, ez]}
        tag = "_".join(filter(None, (point, to, label)))
    else:
        if point is not None or direction is not None:
            raise ModelError(f"effect link: {spec.name} is a chain (one direction, bodies "
                             "without points); omit point and direction")
        element, tag = {"between": [at, to]}, to
    n = _names(spec, {"name": "link_{}", "k": "k_l_{}", "c": "c_l_{}"}, at, tag, "link")
    return spec.extend(
        elements=[{"type": "spring_damper", "name": n["name"], **element, "k": n["k"],
                   "c": n["c"]}],
        # a zero guess (a pure spring or damper) keeps room to fit: the chain's default
        parameters={n["k"]: _param(k, 0.0, 200 * k or 4.0e5, "N/m",
                                   f"link stiffness {at}-{to}"),
                    n["c"]: _param(c, 0.0, 200 * c or 4.0e4, "N s/m", f"link damping {at}-{to}")})


def rigid_mass(spec: ModelSpec, at: str = "base", mass_kg: float = 1.0) -> ModelSpec:
    """Mass moving rigidly with the base (adds a constant to the apparent mass)."""
    if at != "base":
        raise ModelError(f"effect rigid_mass: at={at!r}; a rigid mass moves with the base")
    name = "m_rigid"
    return spec.extend(
        bodies={"rigid": {"mass": name, "moves_with": "base"}},
        parameters={name: _param(mass_kg, -60.0, 60.0, "kg",
                                 "mass moving with the base (plate or frame)")})


def softening(spec: ModelSpec, at: str, kn: float = 0.0, kn_max: float | None = None) -> ModelSpec:
    """Element ``at`` becomes k0 d - kn d|d|: stiffness falls with the response level.

    Adds the parameter ``kn_<at>`` (N/m^2) and a deflection output ``stretch_<at>``;
    the fit evaluates the element by statistical linearisation against each session's
    own input spectrum (``k_eq = k0 - 2 sqrt(2/pi) kn sigma_delta``).
    """
    try:
        element = spec.element(at)
    except (KeyError, ModelError):
        raise ModelError(f"effect softening: at={at!r} is not an element of {spec.name}; "
                         f"elements: {', '.join(e.key for e in spec.elements)}") from None
    if element.type != "spring_damper" or element.k is None:
        raise ModelError(f"effect softening: element {at!r} needs a translational stiffness")
    k0 = spec.parameters[element.k].value
    # default upper bound: a 1 mm rms stretch may at most halve the stiffness
    kn_max = kn_max or max(k0 / (2 * math.sqrt(2 / math.pi) * 0.001) / 2, 4 * kn)
    name = f"kn_{at}"
    entry = _element_entry(spec, at, "softening")
    return spec.extend(
        elements=[{**entry, "kn": name}],        # replaces the element of the same key
        outputs={f"stretch_{at}": {"kind": "deflection", "across": at}},
        parameters={name: _param(kn, 0.0, kn_max, "N/m^2", f"quadratic softening of {at}")})


def hysteretic_damping(spec: ModelSpec, at: str, eta: float = 0.1) -> ModelSpec:
    """Element ``at`` gets frequency-independent (structural) damping: k (1 + j eta)."""
    entry = _element_entry(spec, at, "hysteretic_damping")
    if entry.get("k") is None:
        raise ModelError(f"effect hysteretic_damping: element {at!r} has no stiffness")
    name = f"eta_{at}"
    return spec.extend(elements=[{**entry, "eta": name}],
                       parameters={name: _param(eta, 0.0, 2.0, "1", f"loss factor of {at}")})


def _element_entry(spec: ModelSpec, at: str, effect: str) -> dict:
    """The YAML mapping of element ``at`` (to replace it, changed, through extend)."""
    for e in spec.to_dict()["elements"]:
        if (e.get("name") or e.get("k") or e.get("c")) == at:
            return e
    raise ModelError(f"effect {effect}: at={at!r} is not an element of {spec.name}; elements: "
                     f"{', '.join(e.key for e in spec.elements)}")


def gravity(spec: ModelSpec, at: str = "model", g: float = G0) -> ModelSpec:
    """Gravity's geometric stiffness in a planar model (g fixed, no free parameter)."""
    if not spec.planar:
        raise ModelError(f"effect gravity: model {spec.name} is a chain; gravity's geometric "
                         "stiffness needs a planar model")
    if spec.gravity is not None:
        raise ModelError(f"effect gravity: model {spec.name} already has gravity")
    data = spec.to_dict()
    data.pop("aliases", None)
    data["gravity"] = "g_gravity"
    data["parameters"]["g_gravity"] = {"value": float(g), "bounds": [0.0, 20.0],
                                       "units": "m/s^2", "vary": False,
                                       "description": "gravity (geometric stiffness)"}
    return spec_from_dict(data, where=f"{spec.where} (+gravity)")


def delay(spec: ModelSpec, at: str, tau_s: float = 0.0) -> ModelSpec:
    """A pure time delay ``tau_<at>`` (bounds +-50 ms) on a model output or a log channel.

    ``at`` an output of the model: that output becomes ``H exp(-j w tau)``, wherever it is
    compared with a measurement (``outputs.<at>.delay``).

    ``at`` any other name: a log channel (force, acceleration, an IMU channel) whose
    samples are skewed. Convention: ``tau > 0`` means the channel lags the true signal,
    ``channel(t) = true(t - tau)``, i.e. ``X_channel = X_true exp(-j w tau)``. The skew is
    propagated through the formula of every fitted quantity formed from that channel, in
    every session (one parameter), by the fit problem (``channel_delays`` of the spec;
    :class:`seatfit.fit.problem.Channels`), with ``H`` the model output and ``m_p`` the
    quantity's plate mass:

    * apparent mass, force channel: ``(F e^-jwt - m_p a) / a = (H + m_p) e^(-j w tau) - m_p``
      (the skewed force carries the plate's inertia too);
    * apparent mass, acceleration channel: ``(H + m_p) e^(+j w tau) - m_p`` (the
      acceleration is both the denominator and the plate correction's input);
    * transmissibility, output channel ``T e^(-j w tau)``; input channel ``T e^(+j w tau)``.

    Skews on both channels of a quantity add: ``e^(-j w (tau_out - tau_in))``. A name
    that is neither an output nor a channel of the fitted quantities is an error when
    the fit is planned (:class:`seatfit.fit.problem.FitProblem`), naming both.
    """
    name = f"tau_{at}"
    parameters = {name: _param(tau_s, -0.05, 0.05, "s", f"delay of {at}")}
    if at not in spec.outputs:
        if not isinstance(at, str) or not _PLAIN_NAME.match(at):
            raise ModelError(f"effect delay: at={at!r} is not an output of {spec.name} "
                             f"(outputs: {', '.join(spec.outputs)}) nor a channel name "
                             "(letters, digits, _)")
        return spec.extend(channel_delays={at: name}, parameters={
            name: {**parameters[name], "description": f"skew of channel {at}"}})
    output = spec.outputs[at]
    fields = {k: getattr(output, k) for k in ("kind", "body", "point", "across", "interface",
                                              "elements", "direction", "reference")
              if getattr(output, k) is not None}
    fields = {k: list(v) if isinstance(v, tuple) else v for k, v in fields.items()}
    return spec.extend(outputs={at: {**fields, "delay": name}}, parameters=parameters)


EFFECTS = {e.name: e for e in (
    Effect("attached_mass", "a mass on a spring-damper: a seat or cushion resonance, an "
           "unmodelled body segment or a loose sensor mount", "bodies or base", attached_mass),
    Effect("link", "a spring-damper to fixed ground or the base: hands on a steering "
           "wheel or backrest contact", "bodies (planar: a point of one)", link),
    Effect("rigid_mass", "mass moving with the base: an uncorrected force-plate or seat-frame "
           "mass", "base", rigid_mass),
    Effect("softening", "stiffness falling with vibration magnitude: soft-tissue "
           "nonlinearity", "elements", softening),
    Effect("delay", "a time delay between the channels: DAQ skew or a wireless IMU clock",
           "outputs or log channels", delay),
    Effect("hysteretic_damping", "frequency-independent (structural) damping: foam and "
           "tissue loss", "elements", hysteretic_damping),
    Effect("gravity", "gravity's geometric stiffness: the inverted-pendulum effect of the "
           "upper body", "model", gravity),
)}

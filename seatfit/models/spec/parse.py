"""Validating a model mapping: :func:`spec_from_dict` reads every section, then checks
the names and references between them, and reports every problem in one ModelError."""

from __future__ import annotations

import keyword
from types import MappingProxyType
from typing import Mapping

from seatfit.checks import closest
from seatfit.errors import ModelError

from .sections import (_is_number, _parse_bodies, _parse_coordinates, _parse_elements,
                       _parse_outputs, _parse_parameters, _parse_points, _Problems, _text,
                       expression_names)
from .types import _NAME_RE, _RESERVED, _TOP_KEYS, OUTPUT_KINDS, Body, ModelSpec


def spec_from_dict(data: Mapping, where: str = "<model>") -> ModelSpec:
    """Validate a model mapping (the YAML format, ``extends`` already resolved)."""
    if not isinstance(data, Mapping):
        raise ModelError(f"{where}: a model must be a mapping")
    problems = _Problems(where)
    name, aliases = _check_top(data, problems)
    planar = "plane" in data
    direction, plane, excitation = _frame(data, planar, problems)

    parameters = _parse_parameters(data.get("parameters"), problems)   # invalid -> None
    coordinates = _parse_coordinates(data.get("coordinates"), planar, problems)
    bodies = _parse_bodies(data.get("bodies"), planar, problems)
    points = _parse_points(data.get("points"), problems) if planar else {}
    elements = _parse_elements(data.get("elements"), planar, problems)
    outputs = _parse_outputs(data.get("outputs"), problems)
    gravity = _gravity(data.get("gravity"), problems)

    refs = _References(parameters, {c.name for c in coordinates}, problems)
    _check_names(refs.coordinates, bodies, points, parameters, problems)
    for c in coordinates:
        refs.expr(c.reference, f"coordinates.{c.name}.reference", False)
    if gravity is not None:
        refs.param(gravity, "gravity")
    rigid = _check_bodies_and_points(bodies, points, planar, refs)
    keys = _check_elements(elements, bodies, points, rigid, planar, refs)
    for o in outputs.values():
        _check_output(o, planar, bodies, points, elements, keys, refs)
    channel_delays = _channel_delays(data.get("channel_delays"), refs)
    for n in parameters:
        if n not in refs.used:
            problems.add(f"parameters.{n}", "unused parameter (nothing refers to it)")
    if not coordinates:
        problems.add("coordinates", "at least one coordinate is required")
    if not outputs:
        problems.add("outputs", "at least one output is required")
    problems.raise_if_any()
    parameters = {k: v for k, v in parameters.items() if v is not None}
    return ModelSpec(
        name=name, aliases=tuple(aliases), description=str(data.get("description") or ""),
        source=str(data.get("source") or ""), direction=direction, plane=plane,
        excitation=excitation, gravity=gravity, coordinates=tuple(coordinates),
        bodies=MappingProxyType(bodies), points=MappingProxyType(points),
        elements=tuple(elements), outputs=MappingProxyType(outputs),
        parameters=MappingProxyType(parameters), where=where,
        channel_delays=MappingProxyType(channel_delays))


def _channel_delays(raw, refs: "_References") -> dict[str, str]:
    """``channel_delays: {channel: parameter}``: the channel names are the study's (the
    spec cannot check them); each value must be a parameter of the model."""
    out = {}
    if raw is None:
        return out
    if not isinstance(raw, Mapping):
        refs.problems.add("channel_delays", "expected a mapping channel -> parameter")
        return out
    for channel, param in raw.items():
        key = f"channel_delays.{channel}"
        if not isinstance(channel, str) or not _NAME_RE.match(channel):
            refs.problems.add(key, "a channel name must be a plain name (letters, digits, _)")
        elif not isinstance(param, str):
            refs.problems.add(key, f"expected a parameter name, got {param!r}")
        else:
            refs.param(param, key)
            out[channel] = param
    return out


def _check_top(data, problems) -> tuple[str, list]:
    """The top-level keys; returns the name and aliases."""
    if "extends" in data:
        problems.add("extends", "resolve extends with load_model() before spec_from_dict()")
    for key in data:
        if key not in _TOP_KEYS:
            problems.add(str(key), f"unknown key{closest(key, _TOP_KEYS)}; expected one of "
                         f"{list(_TOP_KEYS)}")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        problems.add("name", "required, a non-empty string")
        name = "?"
    aliases = data.get("aliases") or []
    if not isinstance(aliases, list) or not all(isinstance(a, str) for a in aliases):
        problems.add("aliases", "expected a list of names")
        aliases = []
    return name, aliases


def _frame(data, planar, problems) -> tuple[str | None, str | None, str]:
    """A chain's direction or a planar model's plane and excitation."""
    direction = plane = None
    if planar:
        plane = data.get("plane")
        if plane != "xz":
            problems.add("plane", f"{plane!r}: only 'xz' is supported")
        excitation = data.get("excitation", "z")
        if excitation not in ("x", "z"):
            problems.add("excitation", f"{excitation!r}: expected x or z")
        if "direction" in data:
            problems.add("direction", "a planar model (plane: xz) takes excitation, not direction")
    else:
        direction = data.get("direction")
        if direction not in ("x", "y", "z"):
            problems.add("direction", f"{direction!r}: expected x, y or z (or give plane: xz)")
        excitation = direction if direction in ("x", "y", "z") else "z"
        for key in ("excitation", "gravity", "points"):
            if key in data:
                problems.add(key, "only planar models (plane: xz) take this key")
    return direction, plane, excitation


def _gravity(gravity, problems) -> str | None:
    if gravity is None:
        return None
    if _is_number(gravity) or isinstance(gravity, str):
        return _text(gravity)
    problems.add("gravity", f"expected a parameter name or a number, got {gravity!r}")
    return None


class _References:
    """Checks the parameters and coordinates an entry refers to; records those used."""

    def __init__(self, parameters, coordinates: set[str], problems: _Problems):
        self.parameters = parameters
        self.coordinates = coordinates
        self.problems = problems
        self.used: set[str] = set()

    def expr(self, value, key, allow_coords) -> frozenset[str]:
        """Check an expression; returns the coordinates it uses."""
        if value is None:
            return frozenset()
        try:
            found = expression_names(value)
        except ValueError as exc:
            self.problems.add(key, str(exc))
            return frozenset()
        for n in sorted(found):
            if n in self.parameters:
                self.used.add(n)
            elif n in self.coordinates:
                if not allow_coords:
                    self.problems.add(key, f"{n!r} is a coordinate; only parameters may "
                                      "appear here")
            else:
                self.problems.add(key, f"undefined parameter {n!r}"
                                  f"{closest(n, self.parameters)}")
        return found & self.coordinates

    def param(self, value, key) -> None:
        """Check a parameter name or a number."""
        if value is None or _is_number(value):
            return
        if not isinstance(value, str):
            self.problems.add(key, f"expected a parameter name or a number, got {value!r}")
        elif value in self.parameters:
            self.used.add(value)
        else:
            self.problems.add(key, f"undefined parameter {value!r}"
                              f"{closest(value, self.parameters)}")


def _check_names(coord_names, bodies, points, parameters, problems) -> None:
    """Each name is one thing (a body's mass may share its name) and a valid identifier."""
    names_taken: dict[str, str] = {}
    for kind, group in (("coordinate", coord_names), ("body", bodies), ("point", points),
                        ("parameter", parameters)):
        for n in group:
            if n in names_taken and not (kind == "parameter" and names_taken[n] == "body"):
                problems.add(n, f"name used for both a {names_taken[n]} and a {kind}")
            names_taken.setdefault(n, kind)
            if n in _RESERVED or keyword.iskeyword(n) or not _NAME_RE.match(n):
                problems.add(n, f"{n!r} is not a valid {kind} name")


def _check_bodies_and_points(bodies, points, planar, refs: _References) -> set[str]:
    """Masses, positions and point expressions; returns the rigid ends (prescribed motion)
    and reports coordinates no body uses."""
    problems = refs.problems
    coords_used: set[str] = set()
    rigid = {"base", "ground"}
    for b in bodies.values():
        key = f"bodies.{b.name}"
        refs.param(b.mass, f"{key}.mass")
        refs.param(b.inertia, f"{key}.inertia")
        if b.moves_with is not None:
            rigid.add(b.name)
            continue
        if planar:
            for axis in ("x", "z", "angle"):
                coords_used |= refs.expr(getattr(b, axis), f"{key}.{axis}", True)
        elif b.position is not None:
            if b.position not in refs.coordinates:
                problems.add(f"{key}.position", f"{b.position!r} is not a coordinate; "
                             f"coordinates are {sorted(refs.coordinates)}")
            coords_used.add(b.position)
    for p in points.values():
        for axis in ("x", "z"):
            refs.expr(getattr(p, axis), f"points.{p.name}.{axis}", p.on is None)
        if p.on is not None:
            rigid.add(p.name)
    for c in sorted(refs.coordinates - coords_used):
        problems.add(f"coordinates.{c}", "no body uses this coordinate")
    return rigid


def _check_elements(elements, bodies, points, rigid, planar, refs: _References) -> dict:
    """Element keys, parameters and ends; returns {key: index}."""
    problems = refs.problems
    angled = {b.name for b in bodies.values() if b.angle is not None} | {"base", "ground"}
    ends = set(bodies) | set(points) | {"base", "ground"}
    keys: dict[str, int] = {}
    for i, e in enumerate(elements):
        key = f"elements[{i}]"
        if e.key:
            if e.key in keys:
                problems.add(key, f"key {e.key!r} already used by elements[{keys[e.key]}]; "
                             f"give one a name")
            keys.setdefault(e.key, i)
        if e.k is None and e.c is None:
            problems.add(key, "needs k or c (or both)")
        for field in ("k", "c", "kn", "eta"):
            refs.param(getattr(e, field), f"{key}.{field}")
        if e.eta is not None and e.k is None:
            problems.add(f"{key}.eta", "a loss factor needs a stiffness k")
        if e.kn is not None and (e.type != "spring_damper" or e.k is None):
            problems.add(f"{key}.kn", "a softening coefficient needs a translational "
                         "spring_damper with k")
        for end in e.between:
            if end not in ends:
                problems.add(f"{key}.between", f"undefined body or point {end!r}")
            elif e.type == "torsional_spring_damper" and end not in angled:
                problems.add(f"{key}.between", f"{end!r} has no angle (torsional elements "
                             f"join bodies with an angle, the base or ground)")
        if e.between[0] == e.between[1]:
            problems.add(f"{key}.between", "an element needs two different ends")
        elif e.between[0] in rigid and e.between[1] in rigid:
            problems.add(f"{key}.between", f"both ends ({e.between[0]}, {e.between[1]}) are "
                         f"prescribed; the element has no effect")
        if e.direction is not None:
            if not planar or e.type != "spring_damper":
                problems.add(f"{key}.direction", "only planar spring_damper elements take a "
                             "direction")
            for j, comp in enumerate(e.direction):
                refs.expr(comp, f"{key}.direction[{j}]", False)
        elif planar and e.type == "spring_damper" and \
                any(end in ("base", "ground") for end in e.between):
            problems.add(f"{key}.direction", "required when an end is base or ground "
                         "(or attach the element to a point on the base or ground)")
    return keys


def _check_output(o, planar, bodies, points, elements, keys, refs: _References) -> None:
    problems = refs.problems
    key = f"outputs.{o.name}"
    if o.kind not in OUTPUT_KINDS:
        problems.add(f"{key}.kind", f"{o.kind!r}: expected one of {list(OUTPUT_KINDS)}")
        return
    direction = o.direction
    if direction is not None:
        if planar:
            if isinstance(direction, tuple) and len(direction) == 2:
                for j, comp in enumerate(direction):
                    refs.expr(comp, f"{key}.direction[{j}]", False)
            elif direction == "rotation":
                if o.kind != "transmissibility" or o.body is None or \
                        bodies.get(o.body, Body("", "0")).angle is None:
                    problems.add(f"{key}.direction", "rotation needs the transmissibility of "
                                 "a body with an angle")
            elif direction not in ("x", "z"):
                problems.add(f"{key}.direction", f"{direction!r}: expected x, z, rotation or "
                             "[ex, ez]")
        else:
            problems.add(f"{key}.direction", "chain models have one direction; omit it")
    for field in ("body", "point", "reference"):
        value = getattr(o, field)
        if value is None:
            continue
        if value not in bodies and value not in points:
            problems.add(f"{key}.{field}", f"undefined body or point {value!r}")
    if o.delay is not None:
        refs.expr(o.delay, f"{key}.delay", False)
    if o.kind == "deflection":
        if o.across not in keys:
            problems.add(f"{key}.across", f"a deflection needs across: <element>; undefined "
                         f"element {o.across!r}")
        if any(getattr(o, f) is not None for f in ("body", "point", "interface", "elements",
                                                    "direction", "reference")):
            problems.add(key, "a deflection takes only across: <element> (and delay)")
        return
    if o.kind == "transmissibility":
        given = [f for f in ("body", "point", "across") if getattr(o, f) is not None]
        if len(given) != 1:
            problems.add(key, "a transmissibility needs exactly one of body, point, across")
        if o.interface is not None or o.elements is not None:
            problems.add(key, "interface/elements belong to apparent_mass outputs")
        if o.across is not None:
            if o.across not in keys:
                problems.add(f"{key}.across", f"undefined element {o.across!r}")
            else:
                e = elements[keys[o.across]]
                if e.type != "spring_damper":
                    problems.add(f"{key}.across", "needs a translational spring_damper")
                if "ground" in e.between:
                    problems.add(f"{key}.across", "an element on fixed ground has no "
                                 "acceleration at one end")
            if o.direction is not None or o.reference is not None:
                problems.add(key, "across-element transmissibility is along the element; "
                             "omit direction/reference")
    else:
        if o.body is not None or o.point is not None or o.across is not None:
            problems.add(key, "an apparent_mass takes interface or elements, not body/point")
        if o.interface is not None and o.elements is not None:
            problems.add(key, "give interface or elements, not both")
        if o.interface not in (None, "base"):
            problems.add(f"{key}.interface", f"{o.interface!r}: only 'base' is supported "
                         "(use elements: [...] for a localised apparent mass)")
        for name in o.elements or ():
            if name not in keys:
                problems.add(f"{key}.elements", f"undefined element {name!r}")
            elif elements[keys[name]].type != "spring_damper":
                problems.add(f"{key}.elements", f"{name!r} is torsional; a force needs "
                             "translational elements")

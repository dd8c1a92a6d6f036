"""Reading each section of a model mapping into spec types (no cross-references yet).

Each ``_parse_*`` records what is wrong in a :class:`_Problems` and returns what it could
read; :func:`~seatfit.models.spec.parse.spec_from_dict` then checks the references.
"""

from __future__ import annotations

import ast
import math
from typing import Any

from seatfit.checks import Problems, bounds_problem
from seatfit.errors import ModelError

from .types import (CONSTANTS, ELEMENT_TYPES, FUNCTIONS, _OUTPUT_KEYS, Body, Coordinate,
                    Element, Output, Parameter, Point)


class _Problems(Problems):
    """Every problem in a model, raised together as one ModelError."""

    def __init__(self, where: str):
        super().__init__(where, ModelError)


def expression_names(text: Any) -> frozenset[str]:
    """Names (coordinates, parameters) used by an arithmetic expression.

    Raises ValueError if the text is not an expression of numbers, names, + - * / **,
    and the functions in :data:`FUNCTIONS`.
    """
    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        raise ValueError(f"expected an expression or a number, got {text!r}")
    try:
        tree = ast.parse(str(text), mode="eval")
    except SyntaxError:
        raise ValueError(f"cannot parse expression {text!r}") from None
    names: set[str] = set()
    allowed = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Add, ast.Sub, ast.Mult, ast.Div,
               ast.Pow, ast.USub, ast.UAdd, ast.Load)
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            if not (isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS) or node.keywords:
                raise ValueError(f"only {sorted(FUNCTIONS)} may be called in {text!r}")
        elif isinstance(node, ast.Name):
            if node.id not in FUNCTIONS and node.id not in CONSTANTS:
                names.add(node.id)
        elif isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise ValueError(f"unexpected constant {node.value!r} in {text!r}")
        elif not isinstance(node, allowed):
            raise ValueError(f"unsupported syntax {type(node).__name__} in {text!r}")
    return frozenset(names)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _number(value: Any) -> float | None:
    """A finite number from a YAML scalar (YAML 1.1 reads ``1e6`` as text), else None."""
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            return None
    if not _is_number(value) or not math.isfinite(value):
        return None
    return float(value)


def _text(value: Any) -> str:
    return value if isinstance(value, str) else repr(float(value))


def _mapping(value, key, problems) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        problems.add(key, "expected a mapping")
        return {}
    return value


def _parse_parameters(raw, problems) -> dict[str, Parameter | None]:
    out = {}
    for name, entry in _mapping(raw, "parameters", problems).items():
        key = f"parameters.{name}"
        if not isinstance(entry, dict):
            problems.add(key, "expected {value, bounds, units}")
            continue
        extra = set(entry) - {"value", "bounds", "units", "vary", "description"}
        if extra:
            problems.add(key, f"unknown keys {sorted(extra)}")
        value, bounds, units = _number(entry.get("value")), entry.get("bounds"), \
            entry.get("units")
        ok = True
        if value is None:
            problems.add(f"{key}.value", f"expected a finite number, got {entry.get('value')!r}")
            ok = False
        if isinstance(bounds, list) and len(bounds) == 2:
            bounds = [_number(b) for b in bounds]
        if not (isinstance(bounds, list) and len(bounds) == 2 and None not in bounds):
            problems.add(f"{key}.bounds", f"expected [lo, hi], got {entry.get('bounds')!r}")
            ok = False
        elif problem := bounds_problem(*bounds):
            problems.add(f"{key}.bounds", problem)
            ok = False
        if not isinstance(units, str):
            problems.add(f"{key}.units", "required (e.g. kg, N/m, N s/m, m, rad)")
            ok = False
        vary = entry.get("vary", True)
        if not isinstance(vary, bool):
            problems.add(f"{key}.vary", "expected true or false")
            ok = False
        if ok and not bounds[0] <= value <= bounds[1]:
            problems.add(f"{key}.value", f"{value} lies outside bounds {bounds}")
        if ok:
            out[str(name)] = Parameter(str(name), value, (bounds[0], bounds[1]), units, vary,
                                       str(entry.get("description") or ""))
        else:
            out[str(name)] = None
    return out


def _parse_coordinates(raw, planar, problems) -> list[Coordinate]:
    out = []
    if isinstance(raw, list):
        names = raw
        for n in names:
            if not isinstance(n, str):
                problems.add("coordinates", f"expected names, got {n!r}")
            else:
                out.append(Coordinate(n))
    elif isinstance(raw, dict):
        for n, entry in raw.items():
            entry = entry or {}
            if not isinstance(entry, dict) or set(entry) - {"reference", "units"}:
                problems.add(f"coordinates.{n}", "expected {reference: expr, units: m|rad}")
                continue
            units = entry.get("units", "m")
            if units not in ("m", "rad"):
                problems.add(f"coordinates.{n}.units", f"{units!r}: expected m or rad")
            out.append(Coordinate(str(n), _text(entry.get("reference", "0")), units))
    elif raw is not None:
        problems.add("coordinates", "expected a list of names or a mapping")
    if len({c.name for c in out}) != len(out):
        problems.add("coordinates", "duplicate coordinate names")
    return out


def _parse_bodies(raw, planar, problems) -> dict[str, Body]:
    out = {}
    for name, entry in _mapping(raw, "bodies", problems).items():
        key = f"bodies.{name}"
        if not isinstance(entry, dict):
            problems.add(key, "expected a mapping")
            continue
        allowed = {"mass", "moves_with", "x", "z", "angle", "inertia"} if planar else \
            {"mass", "moves_with", "position"}
        extra = set(entry) - allowed
        if extra:
            problems.add(key, f"unknown keys {sorted(extra)} (allowed: {sorted(allowed)})")
        if "mass" not in entry:
            problems.add(f"{key}.mass", "required")
        moves = entry.get("moves_with")
        if moves not in (None, "base"):
            problems.add(f"{key}.moves_with", f"{moves!r}: only 'base' is supported")
        fields = {k: (_text(v) if _is_number(v) else v) for k, v in entry.items()
                  if k in allowed}
        if moves is None:
            if planar and (fields.get("x") is None or fields.get("z") is None):
                problems.add(key, "a planar body needs x and z (or moves_with: base)")
            if not planar and fields.get("position") is None:
                problems.add(key, "needs position (a coordinate) or moves_with: base")
            if planar and fields.get("angle") is not None and fields.get("inertia") is None:
                problems.add(f"{key}.inertia", "required for a body with an angle")
        elif any(fields.get(k) is not None for k in ("position", "x", "z", "angle")):
            problems.add(key, "a body moving with the base takes no position")
        fields.setdefault("mass", "0")
        out[str(name)] = Body(str(name), **fields)
    return out


def _parse_points(raw, problems) -> dict[str, Point]:
    out = {}
    for name, entry in _mapping(raw, "points", problems).items():
        key = f"points.{name}"
        if not isinstance(entry, dict) or "x" not in entry or "z" not in entry or \
                set(entry) - {"x", "z", "on"}:
            problems.add(key, "expected {x: expr, z: expr, on: base|ground (optional)}")
            continue
        if entry.get("on") not in (None, "base", "ground"):
            problems.add(f"{key}.on", f"{entry['on']!r}: expected base or ground")
            continue
        out[str(name)] = Point(str(name), _text(entry["x"]), _text(entry["z"]), entry.get("on"))
    return out


def _parse_elements(raw, planar, problems) -> list[Element]:
    out = []
    if raw is None:
        raw = []
    if not isinstance(raw, list):
        problems.add("elements", "expected a list")
        return out
    for i, entry in enumerate(raw):
        key = f"elements[{i}]"
        if not isinstance(entry, dict):
            problems.add(key, "expected a mapping")
            continue
        extra = set(entry) - {"type", "between", "k", "c", "kn", "eta", "name", "direction"}
        if extra:
            problems.add(key, f"unknown keys {sorted(extra)}")
        etype = entry.get("type")
        if etype not in ELEMENT_TYPES:
            problems.add(f"{key}.type", f"unknown element type {etype!r}; expected one of "
                         f"{list(ELEMENT_TYPES)}")
            continue
        if etype == "torsional_spring_damper" and not planar:
            problems.add(f"{key}.type", "torsional elements need a planar model (plane: xz)")
        between = entry.get("between")
        if not (isinstance(between, list) and len(between) == 2 and
                all(isinstance(b, str) for b in between)):
            problems.add(f"{key}.between", "expected [end, end] (body, point, base or ground)")
            continue
        direction = entry.get("direction")
        if direction is not None:
            if not (isinstance(direction, list) and len(direction) == 2):
                problems.add(f"{key}.direction", "expected [ex, ez]")
                direction = None
            else:
                direction = tuple(_text(d) for d in direction)
        kc = {k: (_text(entry[k]) if _is_number(entry[k]) else entry[k])
              for k in ("k", "c", "kn", "eta") if entry.get(k) is not None}
        name = entry.get("name")
        if name is not None and not isinstance(name, str):
            problems.add(f"{key}.name", "expected a string")
            name = None
        out.append(Element(etype, tuple(between), name=name, direction=direction, **kc))
    return out


def _parse_outputs(raw, problems) -> dict[str, Output]:
    out = {}
    for name, entry in _mapping(raw, "outputs", problems).items():
        key = f"outputs.{name}"
        if not isinstance(entry, dict):
            problems.add(key, "expected a mapping with kind")
            continue
        extra = set(entry) - set(_OUTPUT_KEYS)
        if extra:
            problems.add(key, f"unknown keys {sorted(extra)}")
        fields = {k: entry.get(k) for k in _OUTPUT_KEYS}
        if fields["elements"] is not None:
            if not isinstance(fields["elements"], list) or not fields["elements"]:
                problems.add(f"{key}.elements", "expected a non-empty list of element keys")
                fields["elements"] = None
            else:
                fields["elements"] = tuple(fields["elements"])
        if isinstance(fields["direction"], list):
            fields["direction"] = tuple(_text(d) for d in fields["direction"])
        out[str(name)] = Output(str(name), **fields)
    return out

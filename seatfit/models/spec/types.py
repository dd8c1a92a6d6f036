"""The spec types: :class:`ModelSpec` and its parts, and the names a model may use."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import yaml

from seatfit.errors import ModelError

FUNCTIONS = frozenset({"sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "exp",
                       "log", "radians"})
CONSTANTS = frozenset({"pi"})
SUPPORTS = ("base", "ground")
ELEMENT_TYPES = ("spring_damper", "torsional_spring_damper")
OUTPUT_KINDS = ("transmissibility", "apparent_mass", "deflection")

_TOP_KEYS = ("name", "aliases", "description", "source", "extends", "direction", "plane",
             "excitation", "gravity", "coordinates", "bodies", "points", "elements",
             "outputs", "parameters", "channel_delays", "remove")
_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_RESERVED = frozenset(SUPPORTS) | FUNCTIONS | CONSTANTS


@dataclass(frozen=True)
class Parameter:
    """One model parameter: default value, bounds (lo, hi) and units (SI)."""

    name: str
    value: float
    bounds: tuple[float, float]
    units: str
    vary: bool = True
    description: str = ""


@dataclass(frozen=True)
class Coordinate:
    """A generalised coordinate; ``reference`` is the expression it is linearised about."""

    name: str
    reference: str = "0"
    units: str = "m"


@dataclass(frozen=True)
class Body:
    """A rigid body: mass, and either a chain position, planar x/z/angle, or the base."""

    name: str
    mass: str
    position: str | None = None
    moves_with: str | None = None
    x: str | None = None
    z: str | None = None
    angle: str | None = None
    inertia: str | None = None


@dataclass(frozen=True)
class Point:
    """A massless point (planar models): x/z expressions; ``on`` base, ground or None."""

    name: str
    x: str
    z: str
    on: str | None = None


@dataclass(frozen=True)
class Element:
    """A spring-damper; its key is ``name``, else the stiffness, else the damping name."""

    type: str
    between: tuple[str, str]
    k: str | None = None
    c: str | None = None
    name: str | None = None
    direction: tuple[str, str] | None = None
    kn: str | None = None    # quadratic softening, N/m^2: force k d - kn d|d| (time domain only)
    eta: str | None = None   # hysteretic loss factor: complex stiffness k (1 + j eta), FRFs only

    @property
    def key(self) -> str:
        """The name effects and diagnoses use for this element."""
        return self.name or self.k or self.c or ""


@dataclass(frozen=True)
class Output:
    """A model output: ``kind`` plus the fields that say what is measured (see README)."""

    name: str
    kind: str
    body: str | None = None
    point: str | None = None
    across: str | None = None
    interface: str | None = None
    elements: tuple[str, ...] | None = None
    direction: Any = None
    reference: str | None = None
    delay: Any = None           # time delay (s, parameter or number): output x exp(-j w tau)


_BODY_KEYS = ("mass", "position", "moves_with", "x", "z", "angle", "inertia")
_OUTPUT_KEYS = ("kind", "body", "point", "across", "interface", "elements", "direction",
                "reference", "delay")


@dataclass(frozen=True)
class ModelSpec:
    """A validated, immutable model description. Build with :func:`load_model`,
    :func:`spec_from_dict`, or by transforming another spec."""

    name: str
    aliases: tuple[str, ...]
    description: str
    source: str
    direction: str | None
    plane: str | None
    excitation: str
    gravity: str | None
    coordinates: tuple[Coordinate, ...]
    bodies: Mapping[str, Body]
    points: Mapping[str, Point]
    elements: tuple[Element, ...]
    outputs: Mapping[str, Output]
    parameters: Mapping[str, Parameter]
    where: str = ""
    # time skews of measured channels: channel name -> parameter (s). The model does not
    # use them and knows no channels; the fit problem applies each to the quantities
    # formed from that channel (seatfit.fit.problem.Channels)
    channel_delays: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))

    @property
    def planar(self) -> bool:
        """True for a planar rigid-body model, False for a 1-D chain."""
        return self.plane is not None

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.coordinates)

    def element(self, key: str) -> Element:
        """The element known by ``key`` (its name, else its k, else its c)."""
        for element in self.elements:
            if element.key == key:
                return element
        raise ModelError(f"{self.where}: no element {key!r}; elements are "
                         f"{[e.key for e in self.elements]}")

    # ---- writing -----------------------------------------------------------------
    def to_dict(self) -> dict:
        """A plain mapping in the YAML format (round-trips through :func:`spec_from_dict`)."""
        out: dict[str, Any] = {"name": self.name}
        if self.aliases:
            out["aliases"] = list(self.aliases)
        for key in ("description", "source"):
            if getattr(self, key):
                out[key] = getattr(self, key)
        if self.planar:
            out["plane"] = self.plane
            out["excitation"] = self.excitation
            if self.gravity is not None:
                out["gravity"] = self.gravity
        else:
            out["direction"] = self.direction
        if all(c.reference == "0" and c.units == "m" for c in self.coordinates):
            out["coordinates"] = [c.name for c in self.coordinates]
        else:
            out["coordinates"] = {c.name: {"reference": c.reference, "units": c.units}
                                  for c in self.coordinates}
        out["bodies"] = {b.name: {k: getattr(b, k) for k in _BODY_KEYS
                                  if getattr(b, k) is not None} for b in self.bodies.values()}
        if self.points:
            out["points"] = {p.name: {k: getattr(p, k) for k in ("x", "z", "on")
                                      if getattr(p, k) is not None}
                             for p in self.points.values()}
        out["elements"] = [_element_dict(e) for e in self.elements]
        out["outputs"] = {o.name: _output_dict(o) for o in self.outputs.values()}
        if self.channel_delays:
            out["channel_delays"] = dict(self.channel_delays)
        out["parameters"] = {
            p.name: {"value": p.value, "bounds": list(p.bounds), "units": p.units,
                     **({} if p.vary else {"vary": False}),
                     **({"description": p.description} if p.description else {})}
            for p in self.parameters.values()}
        return out

    def to_yaml(self) -> str:
        """The spec as YAML text, one line per body, point, element, output and parameter
        (the layout of the catalog files; order is kept)."""
        def flow(value) -> str:
            text = yaml.safe_dump(value, default_flow_style=True, sort_keys=False,
                                  width=10**6, allow_unicode=True)
            return text.removesuffix("\n...\n").strip()     # scalars end the document
        lines = []
        for key, value in self.to_dict().items():
            if key in ("bodies", "points", "outputs", "parameters", "channel_delays"):
                lines.append(f"{key}:")
                lines.extend(f"  {flow(name)}: {flow(entry)}" for name, entry in value.items())
            elif key == "elements":
                lines.append(f"{key}:")
                lines.extend(f"  - {flow(entry)}" for entry in value)
            elif key == "coordinates" and isinstance(value, dict):
                lines.append(f"{key}:")
                lines.extend(f"  {flow(name)}: {flow(entry)}" for name, entry in value.items())
            else:
                lines.append(f"{flow(key)}: {flow(value)}")
        return "\n".join(lines) + "\n"

    # ---- transforming (each returns a new validated spec) ------------------------
    def extend(self, *, name: str | None = None, coordinates=None, bodies=None, points=None,
               elements=None, outputs=None, parameters=None, channel_delays=None,
               description: str | None = None) -> "ModelSpec":
        """Add (or replace, by key) coordinates, bodies, points, elements, outputs,
        parameters and channel delays, with the same merge rules as ``extends:`` in YAML.
        Add parameters together with what uses them: the result is validated as a whole."""
        child: dict[str, Any] = {}
        if coordinates:
            child["coordinates"] = coordinates
        for key, value in (("bodies", bodies), ("points", points), ("outputs", outputs),
                           ("parameters", parameters), ("channel_delays", channel_delays)):
            if value:
                child[key] = value
        if elements:
            child["elements"] = list(elements)
        data = _merged(self.to_dict(), child, self.where)
        data.pop("aliases", None)
        if name is not None:
            data["name"] = name
        if description is not None:
            data["description"] = description
        return _validated(data, where=f"{self.where} (extended)" if name is None else
                          f"<model {name}>")

    def remove(self, *, elements=(), bodies=(), coordinates=(), parameters=(), outputs=(),
               points=()) -> "ModelSpec":
        """Remove entries by key/name; the result must still validate."""
        data = self.to_dict()
        data.pop("aliases", None)
        data = _merged(data, {"remove": {"elements": list(elements),
                                         "coordinates": list(coordinates)},
                              **{k: {n: None for n in v} for k, v in
                                 (("bodies", bodies), ("parameters", parameters),
                                  ("outputs", outputs), ("points", points)) if v}}, self.where)
        return _validated(data, where=self.where)

    def replace_element(self, key: str, **changes) -> "ModelSpec":
        """A copy with element ``key`` changed (e.g. ``k="k1_soft"``)."""
        old = self.element(key)
        fields = {**_element_dict(old), **changes}
        data = self.to_dict()
        data["elements"] = [fields if e.key == key else _element_dict(e) for e in self.elements]
        return _validated(data, where=self.where)

    def with_values(self, values: Mapping[str, float]) -> "ModelSpec":
        """A copy with new parameter default values (bounds are kept and checked)."""
        unknown = sorted(set(values) - set(self.parameters))
        if unknown:
            raise ModelError(f"{self.where}: unknown parameters {unknown}; "
                             f"known: {list(self.parameters)}")
        data = self.to_dict()
        for key, value in values.items():
            data["parameters"][key]["value"] = float(value)
        return _validated(data, where=self.where)

    def with_parameter(self, name: str, **changes) -> "ModelSpec":
        """A copy with one parameter's value/bounds/units/vary/description changed."""
        if name not in self.parameters:
            raise ModelError(f"{self.where}: unknown parameter {name!r}")
        data = self.to_dict()
        data["parameters"][name].update(changes)
        return _validated(data, where=self.where)


def _validated(data: dict, where: str) -> ModelSpec:
    from .parse import spec_from_dict      # parse builds on these types: import when used
    return spec_from_dict(data, where=where)


def _merged(parent: dict, child: dict, where: str) -> dict:
    from .load import _merge
    return _merge(parent, child, where)


def _element_dict(e: Element) -> dict:
    out: dict[str, Any] = {"type": e.type}
    if e.name:
        out["name"] = e.name
    out["between"] = list(e.between)
    for key in ("k", "c", "kn", "eta"):
        if getattr(e, key) is not None:
            out[key] = getattr(e, key)
    if e.direction is not None:
        out["direction"] = list(e.direction)
    return out


def _output_dict(o: Output) -> dict:
    out: dict[str, Any] = {}
    for key in _OUTPUT_KEYS:
        value = getattr(o, key)
        if value is not None:
            out[key] = list(value) if isinstance(value, tuple) else value
    return out

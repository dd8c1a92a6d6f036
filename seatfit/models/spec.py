"""The model description: a lumped-parameter model as data (DESIGN.md section 3).

A model is a YAML mapping; ``seatfit/models/catalog/README.md`` documents the format
in full. In short::

    name: lateral-3dof-B            # catalog name; `aliases: [...]` adds short names
    direction: y                    # a 1-D chain along y (x | y | z) ...
    # plane: xz                     # ... or a planar rigid-body model in the x-z plane,
    # excitation: z                 #     base excitation along x or z (default z)
    coordinates: [y1, y2, y3]       # absolute displacements (planar: name -> {reference, units})
    bodies:
      frame: {mass: m_f, moves_with: base}
      m1: {mass: m1, position: y1}  # planar: {mass, inertia, x: expr, z: expr, angle: expr}
    points: {}                      # planar: {x: expr, z: expr, on: base | ground} (omit `on`:
                                    #          the point moves with the coordinates)
    elements:
      - {type: spring_damper, between: [base, m1], k: k1, c: c1}
      # - {..., k: k1, kn: kn1}       # kn (N/m^2): force k d - kn d|d| + c d' in the time
      #                               # domain (seatfit.simulate); FRFs use k (at d = 0)
      # - {type: torsional_spring_damper, between: [trunk, thigh], k: kt2, c: ct2}
    outputs:
      am: {kind: apparent_mass, interface: base}
      T1: {kind: transmissibility, body: m1}
    parameters:
      m1: {value: 48.3, bounds: [0, 120], units: kg}

`extends: other-model` starts from another model; mappings (bodies, points, outputs,
parameters) merge by key (``null`` deletes), an element replaces the parent element of
the same key, and ``remove: {elements: [...], coordinates: [...]}`` drops list entries.

A :class:`ModelSpec` is an immutable value. :meth:`ModelSpec.extend`,
:meth:`ModelSpec.remove`, :meth:`ModelSpec.replace_element` and
:meth:`ModelSpec.with_values` return new, fully validated specs; :meth:`ModelSpec.to_yaml`
writes one back. Every problem found is reported at once in one :class:`ModelError` line
that names the model file and key.
"""

from __future__ import annotations

import ast
import copy
import functools
import keyword
import math
import re
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import yaml

from seatfit.errors import ModelError

CATALOG_DIR = Path(__file__).resolve().parent / "catalog"

FUNCTIONS = frozenset({"sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "exp",
                       "log", "radians"})
CONSTANTS = frozenset({"pi"})
SUPPORTS = ("base", "ground")
ELEMENT_TYPES = ("spring_damper", "torsional_spring_damper")
OUTPUT_KINDS = ("transmissibility", "apparent_mass", "deflection")

_TOP_KEYS = ("name", "aliases", "description", "source", "extends", "direction", "plane",
             "excitation", "gravity", "coordinates", "bodies", "points", "elements",
             "outputs", "parameters", "remove")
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


class _Problems:
    """Collects every problem in a model before raising one ModelError."""

    def __init__(self, where: str):
        self.where = where
        self.items: list[str] = []

    def add(self, key: str, message: str) -> None:
        self.items.append(f"{key}: {message}")

    def raise_if_any(self) -> None:
        if self.items:
            raise ModelError(f"{self.where}: " + "; ".join(self.items))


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
            if key in ("bodies", "points", "outputs", "parameters"):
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
               elements=None, outputs=None, parameters=None, description: str | None = None
               ) -> "ModelSpec":
        """Add (or replace, by key) coordinates, bodies, points, elements, outputs and
        parameters, with the same merge rules as ``extends:`` in YAML. Add parameters
        together with what uses them: the result is validated as a whole."""
        child: dict[str, Any] = {}
        if coordinates:
            child["coordinates"] = coordinates
        for key, value in (("bodies", bodies), ("points", points), ("outputs", outputs),
                           ("parameters", parameters)):
            if value:
                child[key] = value
        if elements:
            child["elements"] = list(elements)
        data = _merge(self.to_dict(), child, self.where)
        data.pop("aliases", None)
        if name is not None:
            data["name"] = name
        if description is not None:
            data["description"] = description
        return spec_from_dict(data, where=f"{self.where} (extended)" if name is None else
                              f"<model {name}>")

    def remove(self, *, elements=(), bodies=(), coordinates=(), parameters=(), outputs=(),
               points=()) -> "ModelSpec":
        """Remove entries by key/name; the result must still validate."""
        data = self.to_dict()
        data.pop("aliases", None)
        data = _merge(data, {"remove": {"elements": list(elements),
                                        "coordinates": list(coordinates)},
                             **{k: {n: None for n in v} for k, v in
                                (("bodies", bodies), ("parameters", parameters),
                                 ("outputs", outputs), ("points", points)) if v}}, self.where)
        return spec_from_dict(data, where=self.where)

    def replace_element(self, key: str, **changes) -> "ModelSpec":
        """A copy with element ``key`` changed (e.g. ``k="k1_soft"``)."""
        old = self.element(key)
        fields = {**_element_dict(old), **changes}
        data = self.to_dict()
        data["elements"] = [fields if e.key == key else _element_dict(e) for e in self.elements]
        return spec_from_dict(data, where=self.where)

    def with_values(self, values: Mapping[str, float]) -> "ModelSpec":
        """A copy with new parameter default values (bounds are kept and checked)."""
        unknown = sorted(set(values) - set(self.parameters))
        if unknown:
            raise ModelError(f"{self.where}: unknown parameters {unknown}; "
                             f"known: {list(self.parameters)}")
        data = self.to_dict()
        for key, value in values.items():
            data["parameters"][key]["value"] = float(value)
        return spec_from_dict(data, where=self.where)

    def with_parameter(self, name: str, **changes) -> "ModelSpec":
        """A copy with one parameter's value/bounds/units/vary/description changed."""
        if name not in self.parameters:
            raise ModelError(f"{self.where}: unknown parameter {name!r}")
        data = self.to_dict()
        data["parameters"][name].update(changes)
        return spec_from_dict(data, where=self.where)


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


# ---- merging (extends) ---------------------------------------------------------------
def _merge(parent: dict, child: dict, where: str) -> dict:
    """Child over parent: scalars replace, mappings merge by key (None deletes),
    coordinates and elements merge by name/key; ``remove`` drops list entries."""
    out = copy.deepcopy(parent)
    child = copy.deepcopy(child)
    removal = child.pop("remove", None) or {}
    if not isinstance(removal, dict) or set(removal) - {"elements", "coordinates"}:
        raise ModelError(f"{where}: remove: expected a mapping with 'elements' and/or "
                         f"'coordinates' lists")
    for key, value in child.items():
        if key in ("bodies", "points", "outputs", "parameters"):
            merged = dict(out.get(key) or {})
            if not isinstance(value, dict):
                raise ModelError(f"{where}: {key}: expected a mapping")
            for name, entry in value.items():
                if entry is None:
                    merged.pop(name, None)
                else:
                    merged[name] = entry
            out[key] = merged
        elif key == "coordinates":
            out[key] = _merge_coordinates(out.get(key), value, where)
        elif key == "elements":
            elements = list(out.get(key) or [])
            if not isinstance(value, list):
                raise ModelError(f"{where}: elements: expected a list")
            for entry in value:
                ekey = _raw_element_key(entry)
                index = next((i for i, e in enumerate(elements)
                              if ekey and _raw_element_key(e) == ekey), None)
                if index is None:
                    elements.append(entry)
                else:
                    elements[index] = entry
            out[key] = elements
        else:
            out[key] = value
    drop = set(removal.get("elements") or ())
    unknown = drop - {_raw_element_key(e) for e in out.get("elements") or ()}
    if unknown:
        raise ModelError(f"{where}: remove.elements: no elements {sorted(unknown)}")
    out["elements"] = [e for e in out.get("elements") or () if _raw_element_key(e) not in drop]
    drop_coords = set(removal.get("coordinates") or ())
    if drop_coords:
        coords = out.get("coordinates") or []
        if isinstance(coords, dict):
            out["coordinates"] = {k: v for k, v in coords.items() if k not in drop_coords}
        else:
            out["coordinates"] = [c for c in coords if c not in drop_coords]
    return out


def _merge_coordinates(parent, child, where):
    def as_map(value):
        if value is None:
            return {}
        if isinstance(value, list):
            return {str(v): None for v in value}
        if isinstance(value, dict):
            return dict(value)
        raise ModelError(f"{where}: coordinates: expected a list or a mapping")
    merged = {**as_map(parent), **as_map(child)}
    if all(v is None for v in merged.values()):
        return list(merged)
    return {k: (v if v is not None else {}) for k, v in merged.items()}


def _raw_element_key(entry) -> str | None:
    if not isinstance(entry, dict):
        return None
    return entry.get("name") or entry.get("k") or entry.get("c")


# ---- loading -------------------------------------------------------------------------
def catalog_names() -> tuple[str, ...]:
    """Names of the built-in models (file stems in ``seatfit/models/catalog``), sorted."""
    return tuple(sorted(p.stem for p in CATALOG_DIR.glob("*.yaml")))


@functools.lru_cache(maxsize=1)
def _alias_map() -> dict[str, str]:
    aliases: dict[str, str] = {}
    for name in catalog_names():
        raw = _read_yaml(CATALOG_DIR / f"{name}.yaml")
        for alias in raw.get("aliases") or ():
            aliases[str(alias)] = name
    return aliases


def _read_yaml(path: Path) -> dict:
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ModelError(f"{path}: cannot read model file ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        raise ModelError(f"{path}: invalid YAML{line}") from None
    if not isinstance(data, dict):
        raise ModelError(f"{path}: a model file must hold a mapping")
    return data


def _resolve(name_or_path: str | Path, relative_to: Path | None = None) -> Path:
    text = str(name_or_path)
    if text in catalog_names():
        return CATALOG_DIR / f"{text}.yaml"
    aliases = _alias_map()
    if text in aliases:
        return CATALOG_DIR / f"{aliases[text]}.yaml"
    path = Path(text)
    if relative_to is not None and not path.is_absolute():
        path = relative_to / path
    if path.is_file():
        return path.resolve()
    raise ModelError(f"unknown model {text!r}: not a catalog name, alias or file; "
                     f"catalog: {', '.join(catalog_names())}")


def _load_raw(path: Path, chain: tuple[Path, ...]) -> dict:
    if path in chain:
        cycle = " extends ".join(p.stem for p in (*chain[chain.index(path):], path))
        raise ModelError(f"{chain[0]}: extends cycle: {cycle}")
    raw = _read_yaml(path)
    parent = raw.pop("extends", None)
    if parent is None:
        return raw
    if not isinstance(parent, str):
        raise ModelError(f"{path}: extends: expected a model name or path")
    try:
        parent_path = _resolve(parent, path.parent)
    except ModelError as exc:
        raise ModelError(f"{path}: extends: {exc}") from None
    parent_raw = _load_raw(parent_path, (*chain, path))
    parent_raw.pop("aliases", None)
    return _merge(parent_raw, raw, str(path))


def load_model(name_or_path: str | Path) -> ModelSpec:
    """Load a model by catalog name, declared alias, or path to a YAML file.

    Raises
    ------
    ModelError
        Unknown name, unreadable file, or an invalid description (the message names the
        file and key).
    """
    path = _resolve(name_or_path)
    return spec_from_dict(_load_raw(path, ()), where=str(path))


# ---- validation ----------------------------------------------------------------------
def spec_from_dict(data: Mapping, where: str = "<model>") -> ModelSpec:
    """Validate a model mapping (the YAML format, ``extends`` already resolved)."""
    if not isinstance(data, Mapping):
        raise ModelError(f"{where}: a model must be a mapping")
    problems = _Problems(where)
    if "extends" in data:
        problems.add("extends", "resolve extends with load_model() before spec_from_dict()")
    for key in data:
        if key not in _TOP_KEYS:
            problems.add(str(key), f"unknown key; expected one of {list(_TOP_KEYS)}")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        problems.add("name", "required, a non-empty string")
        name = "?"
    aliases = data.get("aliases") or []
    if not isinstance(aliases, list) or not all(isinstance(a, str) for a in aliases):
        problems.add("aliases", "expected a list of names")
        aliases = []
    planar = "plane" in data
    direction = plane = None
    excitation = "z"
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

    parameters = _parse_parameters(data.get("parameters"), problems)   # invalid -> None
    coordinates = _parse_coordinates(data.get("coordinates"), planar, problems)
    coord_names = {c.name for c in coordinates}
    bodies = _parse_bodies(data.get("bodies"), planar, problems)
    points = _parse_points(data.get("points"), problems) if planar else {}
    elements = _parse_elements(data.get("elements"), planar, problems)
    outputs = _parse_outputs(data.get("outputs"), problems)
    gravity = data.get("gravity")
    if gravity is not None:
        if _is_number(gravity) or isinstance(gravity, str):
            gravity = _text(gravity)
        else:
            problems.add("gravity", f"expected a parameter name or a number, got {gravity!r}")
            gravity = None

    used: set[str] = set()
    names_taken: dict[str, str] = {}
    for kind, group in (("coordinate", coord_names), ("body", bodies), ("point", points),
                        ("parameter", parameters)):
        for n in group:
            if n in names_taken and not (kind == "parameter" and names_taken[n] == "body"):
                problems.add(n, f"name used for both a {names_taken[n]} and a {kind}")
            names_taken.setdefault(n, kind)
            if n in _RESERVED or keyword.iskeyword(n) or not _NAME_RE.match(n):
                problems.add(n, f"{n!r} is not a valid {kind} name")

    def check_expr(value, key, allow_coords):
        if value is None:
            return frozenset()
        try:
            found = expression_names(value)
        except ValueError as exc:
            problems.add(key, str(exc))
            return frozenset()
        for n in sorted(found):
            if n in parameters:
                used.add(n)
            elif n in coord_names:
                if not allow_coords:
                    problems.add(key, f"{n!r} is a coordinate; only parameters may appear here")
            else:
                problems.add(key, f"undefined parameter {n!r}")
        return found & coord_names

    def check_param(value, key):
        if value is None or _is_number(value):
            return
        if not isinstance(value, str):
            problems.add(key, f"expected a parameter name or a number, got {value!r}")
        elif value in parameters:
            used.add(value)
        else:
            problems.add(key, f"undefined parameter {value!r}")

    for c in coordinates:
        check_expr(c.reference, f"coordinates.{c.name}.reference", False)
    if gravity is not None:
        check_param(gravity, "gravity")
    coords_used: set[str] = set()
    rigid = {"base", "ground"}
    for b in bodies.values():
        key = f"bodies.{b.name}"
        check_param(b.mass, f"{key}.mass")
        check_param(b.inertia, f"{key}.inertia")
        if b.moves_with is not None:
            rigid.add(b.name)
            continue
        if planar:
            for axis in ("x", "z", "angle"):
                coords_used |= check_expr(getattr(b, axis), f"{key}.{axis}", True)
        elif b.position is not None:
            if b.position not in coord_names:
                problems.add(f"{key}.position", f"{b.position!r} is not a coordinate; "
                             f"coordinates are {sorted(coord_names)}")
            coords_used.add(b.position)
    for p in points.values():
        for axis in ("x", "z"):
            check_expr(getattr(p, axis), f"points.{p.name}.{axis}", p.on is None)
        if p.on is not None:
            rigid.add(p.name)
    for c in sorted(coord_names - coords_used):
        problems.add(f"coordinates.{c}", "no body uses this coordinate")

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
        check_param(e.k, f"{key}.k")
        check_param(e.c, f"{key}.c")
        check_param(e.kn, f"{key}.kn")
        check_param(e.eta, f"{key}.eta")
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
                check_expr(comp, f"{key}.direction[{j}]", False)
        elif planar and e.type == "spring_damper" and \
                any(end in ("base", "ground") for end in e.between):
            problems.add(f"{key}.direction", "required when an end is base or ground "
                         "(or attach the element to a point on the base or ground)")
    for o in outputs.values():
        _check_output(o, planar, bodies, points, elements, keys, rigid, problems, check_expr)

    for n in parameters:
        if n not in used:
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
        parameters=MappingProxyType(parameters), where=where)


def _check_output(o, planar, bodies, points, elements, keys, rigid, problems, check_expr):
    key = f"outputs.{o.name}"
    if o.kind not in OUTPUT_KINDS:
        problems.add(f"{key}.kind", f"{o.kind!r}: expected one of {list(OUTPUT_KINDS)}")
        return
    direction = o.direction
    if direction is not None:
        if planar:
            if isinstance(direction, tuple) and len(direction) == 2:
                for j, comp in enumerate(direction):
                    check_expr(comp, f"{key}.direction[{j}]", False)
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
        check_expr(o.delay, f"{key}.delay", False)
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
        elif not bounds[0] <= bounds[1]:
            problems.add(f"{key}.bounds", f"lo={bounds[0]} must not exceed hi={bounds[1]}")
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

"""Loading models: catalog names and aliases, files, and ``extends`` (merging a child
mapping over its parent's)."""

from __future__ import annotations

import copy
import functools
from pathlib import Path

import yaml

from seatfit.errors import ModelError

from .parse import spec_from_dict
from .types import ModelSpec

CATALOG_DIR = Path(__file__).resolve().parent.parent / "catalog"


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
        if key in ("bodies", "points", "outputs", "parameters", "channel_delays"):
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

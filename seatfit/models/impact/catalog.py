"""The catalog of impact laws (``seatfit/models/catalog/impact/*.yaml``): `law_names`,
`load_law` (a catalog name or a law file), `resolve_laws` (the ``impact.laws`` specs of
a study, effects chained by ``+``, and their variants) and `law_spec_problems` (every
unknown law or effect name of a config, before any work)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml

from seatfit.checks import closest
from seatfit.errors import ModelError

from .effects import LAW_EFFECTS, add_effect
from .laws import ContactLaw, ImpactParameter

CATALOG_DIR = Path(__file__).parent.with_name("catalog") / "impact"


def law_names() -> tuple[str, ...]:
    """Catalog impact laws (``impact-MS`` ...)."""
    return tuple(sorted(p.stem for p in CATALOG_DIR.glob("*.yaml")))


def _law_from_dict(raw: Mapping[str, Any], where: str) -> ContactLaw:
    try:
        law = raw["law"]
        params = {}
        for name, p in raw["parameters"].items():
            bounds = tuple(float(b) for b in p["bounds"])
            params[name] = ImpactParameter(
                name=name, value=float(p["value"]), bounds=bounds, units=str(p["units"]),
                vary=bool(p.get("vary", True)), regression=p.get("regression"),
                description=str(p.get("description", "")))
        return ContactLaw(name=str(raw["name"]), elastic=law["elastic"], damping=law["damping"],
                          two_phase=bool(law.get("two_phase", False)), parameters=params,
                          description=str(raw.get("description", "")))
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelError(f"{where}: invalid impact law ({type(exc).__name__}: {exc}); see "
                         "seatfit/models/catalog/impact/README.md") from None


def load_law(name_or_path: str | Path) -> ContactLaw:
    """A catalog impact law (``impact-HC``, or ``HC``) or a law YAML file."""
    text = str(name_or_path)
    path = Path(text)
    if not path.suffix:
        stem = text if text.startswith("impact-") else f"impact-{text}"
        path = CATALOG_DIR / f"{stem}.yaml"
        if not path.is_file():
            raise ModelError(f"unknown impact law {text!r}; valid: {', '.join(law_names())}")
    if not path.is_file():
        raise ModelError(f"{path}: impact law file not found")
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ModelError(f"{path}: not valid YAML: {str(exc).splitlines()[0]}") from None
    if not isinstance(raw, dict):
        raise ModelError(f"{path}: expected a mapping with name, law and parameters")
    return _law_from_dict(raw, str(path))


def resolve_laws(specs: Iterable[str], effects: Iterable[str] = ()) -> tuple[dict[str, ContactLaw], list[str]]:
    """Law specs (``MS``, ``impact-HC``, ``HC+two_phase``) -> ({label: law}, skipped variants).

    Each of ``effects`` also makes a variant ``<law>+<effect>`` of every law; a variant the
    effect does not apply to (damping on a damped law) is skipped and listed.
    """
    laws: dict[str, ContactLaw] = {}
    for spec in specs:
        spec = str(spec).strip()
        if not spec:
            continue
        base, *chain = spec.split("+")
        law = load_law(base)
        for e in chain:
            law = add_effect(law, e)
        laws[law.name.removeprefix("impact-")] = law
    if not laws:
        raise ModelError("no impact laws given; name some of MS, VG, HZ, HC, VO")
    skipped = []
    for label, law in list(laws.items()):
        for e in effects:
            try:
                variant = add_effect(law, e)
            except ModelError:
                skipped.append(f"{label}+{e}")
                continue
            laws.setdefault(variant.name.removeprefix("impact-"), variant)
    return laws, skipped


def law_spec_problems(laws: Iterable[str], effects: Iterable[str] = ()) -> list[tuple[str, str]]:
    """(config key, problem) for every unknown law or effect name in the ``impact.laws``
    specs (``HC+two_phase``) and ``impact.effects`` of a study config."""
    known = [n.removeprefix("impact-") for n in law_names()]
    problems = []
    for i, spec in enumerate(laws):
        base_law, *chain = spec.split("+")
        short = base_law.removeprefix("impact-")
        if short not in known:
            problems.append((f"impact.laws[{i}]", f"unknown impact law '{base_law}'"
                             f"{closest(short, known)}; valid: {', '.join(known)}"))
        problems += [(f"impact.laws[{i}]", _unknown_effect(e)) for e in chain
                     if e not in LAW_EFFECTS]
    problems += [(f"impact.effects[{i}]", _unknown_effect(e)) for i, e in enumerate(effects)
                 if e not in LAW_EFFECTS]
    return problems


def _unknown_effect(name: str) -> str:
    return (f"unknown impact effect '{name}'{closest(name, LAW_EFFECTS)}; "
            f"valid: {', '.join(LAW_EFFECTS)}")

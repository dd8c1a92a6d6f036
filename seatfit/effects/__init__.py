"""Physical effects a model may be missing, as spec transformations (DESIGN.md section 3).

``apply_effects(spec, [{"effect": "attached_mass", "at": "base", "f0_hz": 22}])`` returns
the extended spec; ``parse_effect("attached_mass:at=base,f0_hz=22")`` reads the CLI form.
"""

from __future__ import annotations

from ..checks import closest
from ..errors import ConfigError, ModelError
from .catalog import EFFECTS, Effect

__all__ = ["EFFECTS", "Effect", "apply_effects", "parse_effect"]


def parse_effect(text: str) -> dict:
    """'attached_mass:at=base,f0_hz=22' -> {'effect': 'attached_mass', 'at': 'base', 'f0_hz': 22.0}."""
    name, _, rest = text.strip().partition(":")
    out: dict = {"effect": name.strip()}
    for part in filter(None, (p.strip() for p in rest.split(","))):
        key, eq, value = part.partition("=")
        if not eq or not key.strip():
            raise ConfigError(f"--add-effect {text!r}: expected NAME:key=value,key=value")
        value = value.strip()
        try:
            out[key.strip()] = float(value)
        except ValueError:
            out[key.strip()] = value
    return out


def apply_effects(spec, effects, where: str = "model.effects"):
    """Apply a list of effect mappings in order; errors name the list entry."""
    for i, entry in enumerate(effects):
        entry = dict(entry)
        name = entry.pop("effect", None)
        if name not in EFFECTS:
            raise ConfigError(f"{where}[{i}]: unknown effect {name!r}{closest(name, EFFECTS)}; "
                              f"effects: {', '.join(EFFECTS)}")
        try:
            spec = EFFECTS[name].apply(spec, **entry)
        except TypeError as exc:
            raise ConfigError(f"{where}[{i}] ({name}): {exc}") from None
        except ModelError as exc:
            raise ConfigError(f"{where}[{i}]: {exc}") from None
    return spec

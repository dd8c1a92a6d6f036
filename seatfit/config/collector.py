"""The problem collector of a study config: `_Collector` records every problem as
'key: what is wrong; what to do' and holds the checks of single values (mapping,
required key, type, choice, a (low, high) pair, a frequency band) that the section
parsers use; each check records a problem and returns None when the value is bad."""

from __future__ import annotations

from seatfit.checks import Problems, bounds_problem, closest
from seatfit.errors import ConfigError


class _Collector(Problems):
    """The config's problems, each 'key: what is wrong; what to do', and the checks of
    its values (each records a problem and returns None when the value is bad)."""

    def __init__(self, source: str):
        super().__init__(source, ConfigError, "config")

    def unknown_keys(self, key: str, mapping: dict, allowed) -> None:
        for k in mapping:
            if k not in allowed:
                where = f"{key}.{k}" if key else str(k)
                self.add(where, f"unknown key{closest(k, allowed)}; allowed: {', '.join(allowed)}")

    def mapping(self, key: str, value) -> dict:
        if not isinstance(value, dict):
            self.add(key, f"must be a mapping, got {type(value).__name__}")
            return {}
        return value

    def required(self, key: str, mapping: dict, name: str, kind=str):
        if name not in mapping or mapping[name] is None:
            self.add(f"{key}.{name}" if key else name, "is required")
            return None
        return self.typed(f"{key}.{name}" if key else name, mapping[name], kind)

    def typed(self, key: str, value, kind):
        if kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                self.add(key, f"must be a number, got {value!r}")
                return None
            return float(value)
        if kind is int:
            if isinstance(value, bool) or not isinstance(value, int):
                self.add(key, f"must be a whole number, got {value!r}")
                return None
            return value
        if kind is bool:
            if not isinstance(value, bool):
                self.add(key, f"must be true or false, got {value!r}")
                return None
            return value
        if kind is str:
            if isinstance(value, (dict, list)) or value is None:
                self.add(key, f"must be a string, got {value!r}")
                return None
            return str(value)
        return value

    def choice(self, key: str, value, choices):
        if value not in choices:
            self.add(key, f"{value!r} is not one of {', '.join(choices)}{closest(value, choices)}")
            return None
        return value

    def pair(self, key: str, value, what: str = "[low, high]", fixed: str | None = None):
        """A (low, high) pair of numbers with low < high, or None (problem recorded);
        ``fixed``: the advice for low == high (see `checks.bounds_problem`)."""
        if (not isinstance(value, (list, tuple)) or len(value) != 2
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
            self.add(key, f"must be {what}, got {value!r}")
            return None
        lo, hi = float(value[0]), float(value[1])
        if problem := bounds_problem(lo, hi, fixed):
            self.add(key, problem)
            return None
        return (lo, hi)

    def band(self, key: str, value):
        """A frequency band [low, high] in Hz, 0 <= low < high."""
        band = self.pair(key, value, "[low, high] in Hz")
        if band is not None and band[0] < 0:
            self.add(key, f"needs 0 <= low, got [{band[0]:g}, {band[1]:g}]")
            return None
        return band

"""Checks shared by the config, the model description and the fit parameters.

:func:`closest` is the one "did you mean" hint for an unknown name; :func:`bounds_problem`
is the one rule for bounds: ``lo < hi``, and a fixed value is ``vary: false``, never
``lo == hi``; :class:`Problems` collects every problem of a file before one error names
them all. Standard library only, so every layer can use it.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

CUTOFF = 0.6          # difflib similarity a name needs to be suggested
FIXED = "for a fixed value give vary: false with bounds around it"


def close_match(word: object, choices: Iterable[object]) -> str | None:
    """The choice most like ``word`` (similarity >= :data:`CUTOFF`), else None."""
    match = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=CUTOFF)
    return match[0] if match else None


def closest(word: object, choices: Iterable[object]) -> str:
    """`` (did you mean 'X'?)`` when a close match exists, else ''."""
    match = close_match(word, choices)
    return f" (did you mean '{match}'?)" if match is not None else ""


def bounds_problem(lo: float, hi: float, fixed: str | None = FIXED) -> str:
    """What is wrong with the bounds ``[lo, hi]``, or '' when ``lo < hi``.

    ``fixed`` is the advice when ``lo == hi`` (how to hold a value fixed instead);
    None gives the increasing-order advice for equal limits too.
    """
    if lo < hi:
        return ""
    todo = fixed if fixed and lo == hi else "give them in increasing order"
    return f"needs low < high, got [{lo:g}, {hi:g}]; {todo}"


class Problems:
    """Every problem found in one file, raised together as one ``error`` (a one-line
    message: ``<where>: [N problems in the <noun>: ]key: what is wrong; ...``)."""

    def __init__(self, where: str, error: type[Exception], noun: str | None = None):
        self.where, self.error, self.noun = where, error, noun
        self.items: list[str] = []

    def add(self, key: str, message: str) -> None:
        self.items.append(f"{key}: {message}")

    def raise_if_any(self) -> None:
        if not self.items:
            return
        head = self.where
        if self.noun:
            n = len(self.items)
            head += f": {n} problem{'s' if n > 1 else ''} in the {self.noun}"
        raise self.error(head + ": " + "; ".join(self.items))

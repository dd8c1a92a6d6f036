"""The report's text blocks (tables are `tables.Table`, figures `figures.Figure`) and
the names made safe for files and anchors."""

from __future__ import annotations

import re
from dataclasses import dataclass


@dataclass(frozen=True)
class Heading:
    level: int
    text: str
    anchor: str = ""


@dataclass(frozen=True)
class Paragraph:
    text: str


def slug(text: str) -> str:
    """A file- and anchor-safe name: letters, digits, '.', '_', '-'."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_") or "x"


"""The house's rules, read from the source (seatfit/README.md):

* a room imports only from the rooms listed above it (lazy imports inside functions too);
* only ``stages/``, ``io/`` and ``cli/`` open the results store or write files;
* no module is over 400 lines unless it is one cohesive algorithm (named here, with why).
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "seatfit"
ROOMS = ("errors", "checks", "jsonable", "threads", "standards", "config", "io", "spectral",
         "models", "simulate", "fit", "effects", "diagnose", "impact", "cohort", "report",
         "stages", "pipeline", "cli")
# names that open the store or write a file
FILE_WRITERS = {"h5py", "write_atomic", "transaction", "read_group", "write_tree", "to_csv",
                "write_text", "write_bytes", "savefig"}
MAY_TOUCH_FILES = {"stages", "io", "cli"}
# over 400 lines, and why that is right
COHESIVE = {
    "models/mechanism.py": "kinematics and automatic linearisation of a planar mechanism",
    "models/linear.py": "the batched frequency response of a LinearModel",
    "fit/objectives.py": "the seeds' objectives, each a few lines, one registry",
    "fit/optimizers/base.py": "what every optimiser shares: scaling, options, results",
    "impact/search.py": "the impact error ladder's search",
}
MAX_LINES = 400


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = list(rel.parts[:-1] if rel.name == "__init__" else rel.parts)
        yield path, ".".join(parts), path.name == "__init__.py"


def _room(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def _imports(path: Path, module: str, is_package: bool):
    """(line, imported seatfit module) of every import in the file, lazy ones too."""
    package = module if is_package else module.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            names = [name] if node.module else [f"{name}.{a.name}" for a in node.names]
        else:
            continue
        yield from ((node.lineno, n) for n in names if n.startswith("seatfit."))


def test_every_room_is_listed():
    rooms = {_room(m) for _, m, _ in _modules()} - {None}
    assert rooms <= set(ROOMS), sorted(rooms - set(ROOMS))


def test_a_room_imports_only_from_the_rooms_above_it():
    upward = []
    for path, module, is_package in _modules():
        here = _room(module)
        if here not in ROOMS:
            continue
        for line, name in _imports(path, module, is_package):
            there = _room(name)
            if there in ROOMS and ROOMS.index(there) > ROOMS.index(here):
                upward.append(f"{path.relative_to(PACKAGE)}:{line} imports {name}")
    assert not upward, upward


def test_only_stages_io_and_cli_touch_the_store_or_write_files():
    found = []
    for path, module, _ in _modules():
        if _room(module) in MAY_TOUCH_FILES:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            name = (node.id if isinstance(node, ast.Name) else
                    node.attr if isinstance(node, ast.Attribute) else None)
            if name in FILE_WRITERS and not (name == "savefig" and _in_memory(path)):
                found.append(f"{path.relative_to(PACKAGE)}:{node.lineno} {name}")
    assert not found, found


def _in_memory(path: Path) -> bool:
    """Figures are saved to an in-memory buffer (io.BytesIO/StringIO), never a file."""
    text = path.read_text()
    return "BytesIO" in text or "StringIO" in text


def test_no_module_is_long_unless_it_is_one_algorithm():
    long = {str(p.relative_to(PACKAGE)): len(p.read_text().splitlines())
            for p in PACKAGE.rglob("*.py")}
    assert {m: n for m, n in long.items() if n > MAX_LINES and m not in COHESIVE} == {}

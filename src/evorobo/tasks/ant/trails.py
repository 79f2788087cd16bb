"""Ant trails: toroidal grids of food pellets.

Text format (the one of `evorobo/data/trails/`): one line per row, row 0 at the top, `#` food,
`.` empty. Blank lines at the end are ignored. The ant starts at row 0, column 0, facing east.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from importlib import resources
from pathlib import Path

import numpy as np

from evorobo.errors import UserError

BUILTIN = {
    "santafe": "santafe.txt",
    "johnmuir": "johnmuir.txt",
    "losaltos": "losaltos.txt",
}
ALIASES = {
    "santa-fe": "santafe",
    "santa_fe": "santafe",
    "john-muir": "johnmuir",
    "john_muir": "johnmuir",
    "los-altos": "losaltos",
    "losaltoshills": "losaltos",
    "los-altos-hills": "losaltos",
}


@dataclass(frozen=True)
class Trail:
    """A trail: its name and grid (1 = food); the ant starts at the top-left corner facing east."""
    name: str
    grid: np.ndarray  # uint8[H, W], 1 = food

    @cached_property
    def food(self) -> int:
        """The number of pellets (computed once: the kernel asks for it every batch)."""
        return int(self.grid.sum())

    @property
    def shape(self) -> tuple[int, int]:
        return self.grid.shape


def parse_trail(text: str, name: str = "trail") -> Trail:
    """A `Trail` from the text of a trail file; a malformed file is a one-line `UserError` saying
    what is wrong."""
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise UserError(f"trail {name}: the file is empty")
    width = len(lines[0])
    rows = []
    for r, line in enumerate(lines):
        if len(line) != width:
            raise UserError(
                f"trail {name}: line {r + 1} has {len(line)} cells, line 1 has {width} "
                "(the grid must be rectangular)"
            )
        bad = set(line) - {"#", "."}
        if bad:
            c = line.index(sorted(bad)[0])
            raise UserError(
                f"trail {name}: line {r + 1}, column {c + 1}: unknown character {line[c]!r} "
                "(use '#' for food and '.' for empty)"
            )
        rows.append([ch == "#" for ch in line])
    grid = np.array(rows, dtype=np.uint8)
    if width == 0:
        raise UserError(f"trail {name}: the grid has no columns")
    if not grid.any():
        raise UserError(f"trail {name}: the grid has no food")
    return Trail(name=name, grid=grid)


def is_builtin(name_or_path: str | Path) -> bool:
    """True when `name_or_path` names a built-in trail (or one of its aliases)."""
    key = str(name_or_path).strip().lower()
    return ALIASES.get(key, key) in BUILTIN


def load_trail(name_or_path: str | Path) -> Trail:
    """A built-in trail by name (santafe, johnmuir, losaltos) or a trail file by path."""
    key = str(name_or_path).strip().lower()
    key = ALIASES.get(key, key)
    if key in BUILTIN:
        text = resources.files("evorobo").joinpath("data/trails", BUILTIN[key]).read_text()
        return parse_trail(text, key)
    path = Path(name_or_path)
    if not path.is_file():
        names = ", ".join(BUILTIN)
        raise UserError(f"trail {str(name_or_path)!r}: not a built-in trail ({names}) nor a file")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"trail {path}: cannot read it ({exc})") from None
    return parse_trail(text, path.stem)

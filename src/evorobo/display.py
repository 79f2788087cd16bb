"""User strings (experiment names, paths, file contents) shown on a terminal.

`shown(s)` makes a string safe to print: control characters (escape sequences, carriage
returns, bells) appear as Python escapes instead of acting on the terminal. `markup(s)` also
escapes Rich markup, for strings that go through a Rich console or table: a name such as
``[/x]`` or ``[link=...]`` is printed as written, never parsed.
"""

from __future__ import annotations

import re

_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")


def shown(text: object) -> str:
    """`text` with control characters written as escapes, so a name cannot move the cursor or
    recolour the terminal."""
    return _CONTROL.sub(lambda m: repr(m.group())[1:-1], str(text))


def markup(text: object) -> str:
    """`shown(text)` escaped for rich markup (a name with brackets stays text)."""
    from rich.markup import escape

    return escape(shown(text))

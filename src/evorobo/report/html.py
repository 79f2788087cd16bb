"""HTML building blocks. Every string from a config or a database goes through `esc`; JSON for
the replays goes into `<script type="application/json">` through `json_script`, which cannot
close the script element."""

from __future__ import annotations

import csv
import html
import io
import json
import math
import re
import unicodedata
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Iterable

ASSET_VERSION = "4"


def esc(x: object) -> str:
    """`x` as HTML text (None as empty), quotes escaped too."""
    return html.escape("" if x is None else str(x), quote=True)


def json_script(element_id: str, obj: Any) -> str:
    """`obj` as JSON in a `<script type="application/json">` element that no content can close
    early."""
    text = json.dumps(obj, separators=(",", ":"), allow_nan=False)
    # "<", ">" and "&" as \u escapes: no "</script>" or "<!--" can appear in the element.
    text = text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    return f'<script type="application/json" id="{esc(element_id)}">{text}</script>'


def fmt(x: Any, digits: int = 4) -> str:
    """A number for a table cell; None/NaN as an en dash."""
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return f"{x:,}"
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if math.isnan(v):
        return "–"
    if math.isinf(v):
        return "∞" if v > 0 else "−∞"
    if v != 0 and (abs(v) >= 1e6 or abs(v) < 1e-3):
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}g}" if abs(v) < 1e4 else f"{v:,.0f}"


def table(headers: list[str], rows: list[list], cls: str = "data", raw: bool = False,
          csv_href: str | None = None) -> str:
    """A table; cells are escaped unless `raw` (then the caller built them from `esc`).
    With `csv_href`, a link to the table's CSV file follows it."""
    head = "".join(f"<th>{esc(h)}</th>" for h in headers)
    body = []
    for row in rows:
        cells = "".join(f"<td>{c if raw else esc(c)}</td>" for c in row)
        body.append(f"<tr>{cells}</tr>")
    link = (f'<div class="download"><a class="csv" href="{esc(csv_href)}" download>'
            "download this table as CSV</a></div>" if csv_href else "")
    return (f'<table class="{esc(cls)}"><thead><tr>{head}</tr></thead>'
            f"<tbody>{''.join(body)}</tbody></table>{link}")


_TAGS = re.compile(r"<[^>]*>")


def plain(cell: object) -> str:
    """A raw HTML cell as text (tags dropped, entities decoded)."""
    return html.unescape(_TAGS.sub("", str(cell)))


def csv_cell(x: object) -> str | float | int:
    """A value for a CSV cell: numbers as they are, text guarded against spreadsheet formulas
    (a name from the database such as "=HYPERLINK(...)" must stay text)."""
    if x is None:
        return ""
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        return "" if isinstance(x, float) and math.isnan(x) else x
    try:  # numpy scalars
        import numpy as np

        if isinstance(x, np.generic):
            return csv_cell(x.item())
    except ImportError:  # pragma: no cover
        pass
    text = str(x)
    if text[:1] in ("=", "+", "-", "@", "\t", "\r") and not _is_number(text):
        text = "'" + text
    return text


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def csv_text(headers: list[str], rows: list[list]) -> str:
    """A CSV file's text: the header row, then the rows (cells made safe for spreadsheets by
    `csv_cell`)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([csv_cell(h) for h in headers])
    for row in rows:
        w.writerow([csv_cell(c) for c in row])
    return buf.getvalue()


def slug(text: object, limit: int = 60) -> str:
    """Lower-case ASCII letters, digits and single hyphens; "" when nothing is left."""
    t = unicodedata.normalize("NFKD", str(text)).encode("ascii", "ignore").decode()
    t = re.sub(r"[^a-z0-9]+", "-", t.lower()).strip("-")
    return t[:limit].rstrip("-")


def unique_slugs(names: Iterable[str], fallback: str = "experiment",
                 limit: int = 60) -> dict:
    """name -> a slug unique among `names` (stable: names keep their order), never empty."""
    out, used = {}, set()
    for name in names:
        base = slug(name, limit) or fallback
        s, k = base, 2
        while s in used:
            s, k = f"{base}-{k}", k + 1
        used.add(s)
        out[name] = s
    return out


def page(title: str, body: str, nav: list[tuple[str, str]] | None = None,
         scripts: bool = False, extra: tuple[str, ...] = ()) -> str:
    """A whole page; `title` is escaped here, `body` is already HTML. `scripts`: the replay
    players; `extra`: more of the report's scripts after them (static/NAME)."""
    links = "".join(f'<a href="{esc(href)}">{esc(label)}</a>' for href, label in (nav or []))
    # the tasks' players first (they register themselves), then the generic player
    names = (["players.js", "replay.js"] if scripts else []) + list(extra)
    js = "".join(f'<script src="static/{esc(n)}?v={ASSET_VERSION}"></script>' for n in names)
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{esc(title)}</title>"
        f'<link rel="stylesheet" href="static/report.css?v={ASSET_VERSION}">'
        "</head><body>"
        f'<nav class="top"><a href="index.html">evorobo report</a>{links}</nav>'
        f'<main><h1>{esc(title)}</h1>{body}</main>{js}</body></html>\n'
    )


def better_text(maximize: bool | None) -> str:
    """The fitness direction in words (None: the task could not be loaded)."""
    return {True: "higher is better", False: "lower is better"}.get(maximize,
                                                                   "direction unknown")


def robot_title(name: object, run: object, fitness: float | None,
                maximize: bool | None) -> str:
    """The one fitness number shown with a robot: its run's best fitness, as stored."""
    return f"{name}, run {run}: best fitness {fmt(fitness)} ({better_text(maximize)})"

"""Small hand-written SVG charts (no matplotlib start-up per page; text is escaped): line charts
with quartile bands (`line_chart`), scatter plots of point sets with markers (`scatter_chart`),
and the axes they share: round ticks, and a log axis where the values span decades."""

from __future__ import annotations

import math

from evorobo.report.html import esc

COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
          "#7f7f7f", "#bcbd22", "#17becf")
MARKERS = ("circle", "square", "triangle", "diamond", "down", "cross")
DECADES = 2  # a log axis where every value is positive and the largest is 10**DECADES the least
LEGEND_ROWS = 14


STYLE = ("text{font:11px sans-serif;fill:#333}.ctitle{font-weight:600}.frame{fill:#fff;stroke:#999}"
         ".grid{stroke:#e4e4e4}.tick{stroke:#999}")


def _ticks(lo: float, hi: float, n: int = 5, integer: bool = False) -> list[float]:
    if not math.isfinite(lo) or not math.isfinite(hi):
        return []
    if hi <= lo:
        return [lo]
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    # the round step whose tick count is closest to n (ties: the coarser step)
    step = min((m * mag for m in (0.5, 1, 2, 2.5, 5, 10)),
               key=lambda st: (abs((hi - lo) / st - n), -st))
    if integer:
        step = max(1, round(step))
    first = math.ceil(lo / step) * step
    out = []
    v = first
    while v <= hi + 1e-9 * step:
        out.append(round(v, 12))
        v += step
    return out


def _label(v: float) -> str:
    if v == int(v) and abs(v) < 1e6:
        return f"{int(v)}"
    return f"{v:.3g}"


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def log_label(v: float) -> str:
    """A tick of a log axis: 0.001 to 1,000 as plain numbers, else 10 with an exponent."""
    k = round(math.log10(v))
    if abs(v - 10.0 ** k) > 1e-9 * v:  # a 2 or 5 between decades
        return _label(v) if 1e-3 <= v < 1e3 else f"{v:.0e}".replace("e-0", "e-").replace(
            "e+0", "e").replace("e+", "e")
    return _label(10.0 ** k) if -3 <= k <= 3 else "10" + str(k).translate(_SUPERSCRIPT)


def log_ticks(lo: float, hi: float) -> list[float]:
    """Round ticks of a log axis over [lo, hi] (both > 0): decades (every other one over many
    decades), with 2 and 5 between them where the range is short."""
    a, b = math.floor(math.log10(lo) + 1e-9), math.ceil(math.log10(hi) - 1e-9)
    step = max(1, math.ceil((b - a) / 8))
    out = [10.0 ** k for k in range(a, b + 1) if (k - a) % step == 0]
    if math.log10(hi / lo) <= 2.5:
        out += [m * 10.0 ** k for k in range(a, b + 1) for m in (2, 5)]
    return sorted(v for v in out if lo * (1 - 1e-9) <= v <= hi * (1 + 1e-9))


def wants_log(values: list[float]) -> bool:
    """Whether `values` call for a log axis: all positive and spanning DECADES or more."""
    return bool(values) and min(values) > 0 and max(values) >= min(values) * 10 ** DECADES


def _finite(v) -> bool:
    return v is not None and math.isfinite(v)


def has_data(series: list[dict]) -> bool:
    """Whether any series has a finite point (a chart without one is not drawn)."""
    return any(_finite(y) for s in series for y in s["y"])


def y_range(values: list[float]) -> tuple[float, float]:
    """An axis range that fits `values`: 4 % padding, never below 0 for data that is not
    negative, and a sensible band around a constant (0 -> 0..1, v -> v ± 10 %)."""
    lo, hi = min(values), max(values)
    if hi == lo:
        if lo == 0:
            return 0.0, 1.0
        d = 0.1 * abs(lo)
        a, b = lo - d, hi + d
        return (max(a, 0.0) if lo >= 0 else a), (min(b, 0.0) if hi <= 0 else b)
    pad = 0.04 * (hi - lo)
    a, b = lo - pad, hi + pad
    if lo >= 0 > a:
        a = 0.0
    if hi <= 0 < b:
        b = 0.0
    return a, b


class Axis:
    """One axis of a chart: value -> pixel between `p0` and `p1`, its ticks and their labels;
    linear, or logarithmic (`log`, every value positive)."""

    def __init__(self, values: list[float], p0: float, p1: float, log: bool = False,
                 integer: bool = False, pad: bool = True):
        self.log, self.p0, self.p1 = log, p0, p1
        if log:
            a, b = math.log10(min(values)), math.log10(max(values))
            d = 0.04 * (b - a) if b > a else 0.5
            self.lo, self.hi = 10 ** (a - d), 10 ** (b + d)
            self.ticks = log_ticks(self.lo, self.hi)
            self.labels = [log_label(t) for t in self.ticks]
            return
        if pad:
            self.lo, self.hi = y_range(values)
        else:
            self.lo, self.hi = min(values), max(values)
            if self.hi == self.lo:
                self.lo, self.hi = self.lo - 0.5, self.hi + 0.5
        self.ticks = _ticks(self.lo, self.hi, integer=integer)
        self.labels = [_label(t) for t in self.ticks]

    def __call__(self, v: float) -> float:
        if self.log:
            t = (math.log10(v) - math.log10(self.lo)) / (math.log10(self.hi) - math.log10(self.lo))
        else:
            t = (v - self.lo) / (self.hi - self.lo)
        return self.p0 + t * (self.p1 - self.p0)

    def ok(self, v: float | None) -> bool:
        """Whether `v` can be drawn on this axis (finite; positive on a log axis)."""
        return _finite(v) and (v > 0 or not self.log)


def _frame(parts: list, title: str, xlabel: str, ylabel: str, sx: Axis, sy: Axis, box) -> None:
    """The plot's frame, its ticks and grid, the axis labels (into `parts`)."""
    ml, mt, pw, ph, height = box
    parts.append(f'<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" class="frame"/>')
    for t, text in zip(sx.ticks, sx.labels):
        parts.append(f'<line x1="{sx(t):.1f}" y1="{mt + ph}" x2="{sx(t):.1f}" '
                     f'y2="{mt + ph + 4}" class="tick"/><text x="{sx(t):.1f}" '
                     f'y="{mt + ph + 16}" text-anchor="middle">{esc(text)}</text>')
    for t, text in zip(sy.ticks, sy.labels):
        parts.append(f'<line x1="{ml - 4}" y1="{sy(t):.1f}" x2="{ml + pw}" y2="{sy(t):.1f}" '
                     f'class="grid"/><text x="{ml - 6}" y="{sy(t) + 4:.1f}" '
                     f'text-anchor="end">{esc(text)}</text>')
    parts.append(f'<text x="{ml + pw / 2}" y="{height - 8}" text-anchor="middle">'
                 f"{esc(xlabel)}</text>")
    log = " (log scale)" if sy.log else ""
    parts.append(f'<text transform="translate(14 {mt + ph / 2}) rotate(-90)" '
                 f'text-anchor="middle">{esc(ylabel + log)}</text>')


def _open(width: int, height: int, title: str, ml: int) -> list[str]:
    return [f'<svg xmlns="http://www.w3.org/2000/svg" class="chart" width="{width}" '
            f'height="{height}" viewBox="0 0 {width} {height}" role="img">',
            f"<title>{esc(title)}</title><style>{STYLE}</style>",
            f'<text x="{ml}" y="16" class="ctitle">{esc(title)}</text>']


def line_chart(series: list[dict], title: str, xlabel: str, ylabel: str,
               width: int = 640, height: int = 320, legend_width: int = 150,
               log_y: bool | None = None) -> str | None:
    """An <svg> line chart, or None when no series has a finite point (say why instead).

    `series`: [{"label", "x": [...], "y": [...], "dash": bool, "color", "thin": bool (a faint
    line without a legend entry), "band": {"lo": [...], "hi": [...]} (a shaded band under the
    line, same x)}]. `log_y`: a log y axis (None: where the values call for one, `wants_log`)."""
    if not has_data(series):
        return None
    ml, mr, mt, mb = 64, legend_width, 28, 44
    pw, ph = width - ml - mr, height - mt - mb
    xs = [x for s in series for x, y in zip(s["x"], s["y"]) if _finite(y)]
    ys = [y for s in series for y in s["y"] if _finite(y)]
    ys += [v for s in series if s.get("band") for k in ("lo", "hi") for v in s["band"][k]
           if _finite(v)]
    if log_y is None:
        log_y = wants_log(ys)
    if log_y:
        ys = [y for y in ys if y > 0] or [1.0]
    parts = _open(width, height, title, ml)
    sx = Axis(xs, ml, ml + pw, integer=all(float(x).is_integer() for x in xs), pad=False)
    sy = Axis(ys, mt + ph, mt, log=log_y)
    _frame(parts, title, xlabel, ylabel, sx, sy, (ml, mt, pw, ph, height))
    colors = {}
    k = 0
    for s in series:  # colours in legend order; thin lines are grey unless given one
        if not s.get("thin"):
            colors[id(s)] = s.get("color") or COLORS[k % len(COLORS)]
            k += 1
        else:
            colors[id(s)] = s.get("color") or "#9aa5ad"
    n_bands = sum(1 for s in series if s.get("band"))
    band_opacity = 0.18 if n_bands <= 3 else 0.10  # many bands overlaid: lighter each
    for s in series:  # bands first, under every line
        b = s.get("band")
        if not b:
            continue
        pts = [(x, lo, hi) for x, lo, hi in zip(s["x"], b["lo"], b["hi"])
               if sy.ok(lo) and sy.ok(hi)]
        if pts:
            poly = [f"{sx(x):.1f},{sy(hi):.1f}" for x, _, hi in pts]
            poly += [f"{sx(x):.1f},{sy(lo):.1f}" for x, lo, _ in reversed(pts)]
            parts.append(f'<polygon points="{" ".join(poly)}" fill="{colors[id(s)]}" '
                         f'fill-opacity="{band_opacity}" stroke="none" class="band"/>')
    for s in sorted(series, key=lambda s: not s.get("thin")):  # thin lines under the others
        pts = " ".join(f"{sx(x):.1f},{sy(y):.1f}" for x, y in zip(s["x"], s["y"]) if sy.ok(y))
        dash = ' stroke-dasharray="4 3"' if s.get("dash") else ""
        width_ = "0.8" if s.get("thin") else "1.8"
        opacity = ' stroke-opacity="0.6"' if s.get("thin") else ""
        parts.append(f'<polyline points="{pts}" fill="none" stroke="{colors[id(s)]}" '
                     f'stroke-width="{width_}"{opacity}{dash}/>')
    shown = [s for s in series if not s.get("thin") or s.get("legend")]
    for k, s in enumerate(shown[:LEGEND_ROWS]):
        ly = mt + 12 + 15 * k
        color = colors[id(s)]
        dash = ' stroke-dasharray="4 3"' if s.get("dash") else ""
        if s.get("band"):
            parts.append(f'<rect x="{ml + pw + 10}" y="{ly - 9}" width="18" height="10" '
                         f'fill="{color}" fill-opacity="0.18"/>')
        parts.append(f'<line x1="{ml + pw + 10}" y1="{ly - 4}" x2="{ml + pw + 28}" '
                     f'y2="{ly - 4}" stroke="{color}" stroke-width="2"{dash}/>'
                     f'<text x="{ml + pw + 32}" y="{ly}">'
                     f'{esc(_clip(str(s["label"]), legend_width))}</text>')
    _more(parts, len(shown), ml + pw + 10, mt)
    parts.append("</svg>")
    return "".join(parts)


def _more(parts: list, n: int, x: float, mt: float) -> None:
    if n > LEGEND_ROWS:
        parts.append(f'<text x="{x}" y="{mt + 12 + 15 * LEGEND_ROWS}">'
                     f"(+{n - LEGEND_ROWS} more)</text>")


def marker(kind: str, x: float, y: float, r: float, color: str, title: str = "") -> str:
    """One point of a scatter as an SVG shape (`MARKERS`), filled with `color`."""
    if kind == "circle":
        tag, attrs = "circle", f'cx="{x:.1f}" cy="{y:.1f}" r="{r:.1f}"'
    elif kind == "square":
        s = r * 0.9
        tag, attrs = "rect", (f'x="{x - s:.1f}" y="{y - s:.1f}" width="{2 * s:.1f}" '
                              f'height="{2 * s:.1f}"')
    else:
        s, w = r * 1.25, r * 0.45
        pts = {"triangle": [(0, -s), (s, s * 0.8), (-s, s * 0.8)],
               "down": [(0, s), (s, -s * 0.8), (-s, -s * 0.8)],
               "diamond": [(0, -s), (s, 0), (0, s), (-s, 0)],
               "cross": [(-w, -s), (w, -s), (w, -w), (s, -w), (s, w), (w, w), (w, s), (-w, s),
                         (-w, w), (-s, w), (-s, -w), (-w, -w)]}[kind]
        tag = "polygon"
        attrs = 'points="' + " ".join(f"{x + dx:.1f},{y + dy:.1f}" for dx, dy in pts) + '"'
    if not title:
        return f'<{tag} {attrs} fill="{color}"/>'
    return f'<{tag} {attrs} fill="{color}"><title>{esc(title)}</title></{tag}>'


def scatter_chart(groups: list[dict], title: str, xlabel: str, ylabel: str, width: int = 800,
                  height: int = 440, legend_width: int = 200) -> str | None:
    """An <svg> scatter of point sets told apart by colour and marker, each joined by a thin line
    in x order (a front), with a legend; None when no point is finite.

    `groups`: [{"label", "x": [...], "y": [...], "emph": bool (drawn larger, on top)}]; a
    group's colour and marker come from its position (COLORS and MARKERS)."""
    pts_all = [(x, y) for g in groups for x, y in zip(g["x"], g["y"]) if _finite(x) and _finite(y)]
    if not pts_all:
        return None
    ml, mr, mt, mb = 72, legend_width, 28, 44
    pw, ph = width - ml - mr, height - mt - mb
    xs, ys = [p[0] for p in pts_all], [p[1] for p in pts_all]
    sx = Axis(xs, ml, ml + pw)
    sy = Axis(ys, mt + ph, mt)
    parts = _open(width, height, title, ml)
    _frame(parts, title, xlabel, ylabel, sx, sy, (ml, mt, pw, ph, height))
    # colour and marker both change from group to group: 30 groups before a pair repeats,
    # and groups stay apart in grey print
    styled = [(g, COLORS[k % len(COLORS)], MARKERS[k % len(MARKERS)])
              for k, g in enumerate(groups)]
    for g, color, kind in sorted(styled, key=lambda t: bool(t[0].get("emph"))):
        pts = sorted((x, y) for x, y in zip(g["x"], g["y"]) if _finite(x) and _finite(y))
        if not pts:
            continue
        line = " ".join(f"{sx(x):.1f},{sy(y):.1f}" for x, y in pts)
        parts.append(f'<polyline points="{line}" fill="none" stroke="{color}" '
                     f'stroke-width="{1.4 if g.get("emph") else 0.8}" stroke-opacity="0.7"/>')
        r = 4.2 if g.get("emph") else 3.0
        for x, y in pts:
            parts.append(marker(kind, sx(x), sy(y), r, color,
                                f"{g['label']}: {_label(x)}, {_label(y)}"))
    for k, (g, color, kind) in enumerate(styled[:LEGEND_ROWS]):
        ly = mt + 12 + 15 * k
        parts.append(marker(kind, ml + pw + 18, ly - 4, 4.2 if g.get("emph") else 3.2, color)
                     + f'<text x="{ml + pw + 30}" y="{ly}">'
                     f'{esc(_clip(str(g["label"]), legend_width))}</text>')
    _more(parts, len(styled), ml + pw + 10, mt)
    parts.append("</svg>")
    return "".join(parts)


def _clip(text: str, legend_width: int) -> str:
    n = max(8, (legend_width - 36) // 6)  # about 6 px a character at 11 px
    return text if len(text) <= n else text[: n - 1] + "…"

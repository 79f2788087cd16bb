"""What a MAP-Elites experiment's page shows of its archive (the run with the highest QD score):

- a heatmap over the first two descriptors (one descriptor: a strip; more: each cell of the map
  the best over the others), with its axes' ticks and labels and a colour bar with ticks;
- beside it, a viewer of one cell: every filled cell can be clicked (or named in the address,
  `#cell=N`) and shows its elite: the cell and its bins, the descriptors, the score, the
  generation it entered, the genome, and its replay where the task has one. The elites are
  embedded once in the page (a JSON element), not a page per cell, so a map of 10,000 cells is
  one page; replays, the heavy part, are computed for the best MAX_CELL_REPLAYS cells and kept
  in script files of REPLAYS_PER_FILE that the page loads when one of their cells is shown;
- the archive's elites as a table (the best, with their descriptors; the CSV has every elite
  of every run), coverage and QD score over generations, and each run's numbers.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING

from evorobo.report import blocks
from evorobo.report.html import esc, fmt, json_script, slug
from evorobo.report.page_parts import _table_with_csv_headers, metric_chart
from evorobo.report.strategy_info import last_metric
from evorobo.report.svg import _ticks, log_label

if TYPE_CHECKING:
    import pandas as pd

    from evorobo.report.page_parts import ExperimentView, Writer

MAX_CELL_REPLAYS = 1000  # the best cells of the shown archive that get a replay
REPLAYS_PER_FILE = 50
MAX_ELITE_ROWS = 60
# viridis (matplotlib's), worst to best: perceptually even, readable in grey and by most
# colour-blind readers
VIRIDIS = ("#440154", "#472c7a", "#3b518b", "#2c718e", "#21908d", "#27ad81", "#5cc863",
           "#aadc32", "#fde725")
EMPTY = "#e9e9e9"


def color(t: float) -> str:
    """The colour of `t` in [0, 1] (0 worst, 1 best) on the viridis ramp."""
    t = min(1.0, max(0.0, t)) * (len(VIRIDIS) - 1)
    k = min(int(t), len(VIRIDIS) - 2)
    a, b = VIRIDIS[k], VIRIDIS[k + 1]
    mix = [round(int(a[i:i + 2], 16) + (int(b[i:i + 2], 16) - int(a[i:i + 2], 16)) * (t - k))
           for i in (1, 3, 5)]
    return "#" + "".join(f"{c:02x}" for c in mix)


def score_text(maximize: bool | None) -> str:
    """The colour bar's caption: which way the score is better, when the task says."""
    return {True: "score (higher is better)", False: "score (lower is better)"}.get(
        maximize, "score")


def archive_part(e: ExperimentView, w: Writer, notes: list[str]) -> dict:
    """{"top": the archive with its viewer, "after": the charts and the runs' table, "elites":
    the archive's elites} for experiment `e`'s page."""
    arch, lay = e.archive, e.layouts
    if arch is None or not len(arch) or lay is None or not len(lay):
        return {"top": "<h2>Archive</h2><p>No archive stored yet.</p>", "after": "",
                "elites": None}
    qd, cov, count = (last_metric(e.metrics, k) for k in ("qd_score", "coverage", "elites"))
    run = max(qd, key=lambda r: (qd[r], -r)) if qd else int(arch["run"].iloc[0])
    grid = lay[lay["run"] == run]["data"].iloc[0]
    mine = arch[arch["run"] == run].sort_values("cell").reset_index(drop=True)
    cells = math.prod(grid["bins"])
    vid = f"arch-{e.slug}"
    elites, files, kind = _elite_data(e, w, notes, vid, mine)
    top = [f"<h2>Archive</h2><p>Run {esc(run)} (the highest QD score): {len(mine):,} of "
           f"{cells:,} cells filled (coverage {fmt(cov.get(run))}), QD score "
           f"{fmt(qd.get(run))}. Each cell is coloured by the {esc(score_text(e.maximize))} of "
           "its elite, the best genome found there"
           + (" (over the descriptors after the first two: the best of them)"
              if len(grid["bins"]) > 2 else "")
           + ". Click a cell (or give <code>#cell=N</code> in the address) to see its elite, "
           "its genome and its replay.</p>"]
    svg = heatmap_svg(grid, mine, e.maximize)
    name = w._name("figures", f"archive-{e.slug}", "svg")
    (w.stage / name).write_text(svg)
    replay_note = ""
    if files:
        shown = min(len(mine), MAX_CELL_REPLAYS)
        which = "every cell" if shown == len(mine) else f"the {shown:,} best cells"
        replay_note = f" Replays: {which} (a replay reruns the elite on the task)."
    data = {"run": int(run), "descriptors": list(grid["descriptors"]), "bins": grid["bins"],
            "low": grid["low"], "high": grid["high"], "score": score_text(e.maximize),
            "maximize": e.maximize,
            "files": files, "kind": kind, "elites": elites}
    top.append(f'<div class="archive-viewer" id="{esc(vid)}"><div class="archive-map">'
               f'{svg}<div class="cell-hover note">&nbsp;</div></div>'
               '<div class="cell-view"><p class="note">Click a cell of the map to see its '
               "elite.</p></div>" + json_script(vid + "-data", data) + "</div>"
               f'<p class="note figlinks">The map as <a href="{esc(name)}" download>SVG</a>.'
               f"{esc(replay_note)}</p>")
    after = [_charts(e, w), _runs_table(e, w, qd, cov, count)]
    return {"top": "".join(top), "after": "".join(after),
            "elites": _elites_table(e, w, grid, mine, run, vid)}


def _elite_data(e, w, notes, vid: str, rows) -> tuple[list, list, str | None]:
    """The elites as the viewer reads them, the replay files written (the best cells') and the
    replays' kind (their player)."""
    order = rows.sort_values("fitness", ascending=e.maximize is False, kind="stable").index
    with_replay = list(order[:MAX_CELL_REPLAYS])
    replays, failed = {}, False
    for k in with_replay:
        try:
            rep = blocks.replay(e.cfg, rows.at[k, "genome"])
        except Exception as exc:  # a view: its failure must not stop the report
            notes.append(f"experiment {e.name}: no replays of its archive's elites "
                         f"({type(exc).__name__}: {exc})")
            failed = True
            break
        if rep is None:  # the task has no replay
            break
        replays[k] = rep
    if failed:
        replays = {}
    files, chunk = [], {}
    elites = []
    rank = {k: n for n, k in enumerate(with_replay)}
    for k, cell, pos, desc, f, gen, text in zip(
            rows.index, rows["cell"], rows["position"], rows["descriptors"], rows["fitness"],
            rows["generation"], rows["text"]):
        item = {"c": int(cell), "p": [int(v) for v in pos], "d": [_finite(v) for v in desc],
                "f": _finite(f), "g": None if gen is None or gen != gen else int(gen),
                "t": "" if text is None else str(text)}
        if k in replays:
            item["r"] = rank[k] // REPLAYS_PER_FILE
            chunk.setdefault(item["r"], {})[str(item["c"])] = replays[k]
        elites.append(item)
    for n in sorted(chunk):
        name = w._name("figures", f"cells-{slug(vid, 60)}-{n}", "js")
        text = json.dumps(chunk[n], separators=(",", ":"), allow_nan=False)
        (w.stage / name).write_text(
            f"// replays of the archive's cells (evorobo report)\n(window.evoroboCells = "
            f"window.evoroboCells || {{}})[{json.dumps(f'{vid}/{n}')}] = {text};\n")
        files.append(name)
    kind = next((rep.get("kind") for rep in replays.values()), None)
    return elites, files, kind


def _finite(v):
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _tick_text(v: float) -> str:
    return log_label(v) if v > 0 and (v >= 1e4 or v < 1e-3) else (
        f"{int(v)}" if v == int(v) else f"{v:.3g}")


def heatmap_svg(grid: dict, rows: pd.DataFrame, maximize: bool | None, size: int = 480) -> str:
    """The archive as an SVG map over the first two descriptors (one: a strip): each filled cell
    coloured by its elite's score (the best over the other descriptors), `data-i` the elite's
    index in `rows`; axis ticks in the descriptors' units and a colour bar with ticks."""
    bins, names = grid["bins"], grid["descriptors"]
    low, high = grid["low"], grid["high"]
    two = len(bins) > 1
    nx, ny = bins[0], (bins[1] if two else 1)
    pw, ph = size, (size if two else 56)
    ml, mt, mb = (64 if two else 16), 10, 46
    bar_x = ml + pw + 24
    bar_h = ph if two else 120
    width, height = bar_x + 90, mt + max(ph, bar_h) + mb
    best: dict[tuple[int, int], tuple[float, int]] = {}
    for k, (pos, f) in enumerate(zip(rows["position"], rows["fitness"])):
        f = _finite(f)
        key = (int(pos[0]), int(pos[1]) if two else 0)
        old = best.get(key)
        if old is None or (f is not None and (old[0] is None or (
                f > old[0] if maximize is not False else f < old[0]))):
            best[key] = (f, k)
    vals = [v for v, _ in best.values() if v is not None]
    lo, hi = (min(vals), max(vals)) if vals else (0.0, 1.0)
    cw, ch = pw / nx, ph / ny
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" class="heatmap" width="{width}" '
           f'height="{height}" viewBox="0 0 {width} {height}" role="img">',
           "<style>text{font:11px sans-serif;fill:#333}.cells rect{cursor:pointer}</style>",
           f'<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="{EMPTY}" stroke="#999"/>',
           '<g class="cells" shape-rendering="crispEdges">']
    for (i, j), (f, k) in sorted(best.items()):
        t = 0.5 if hi == lo or f is None else (f - lo) / (hi - lo)
        if maximize is False:
            t = 1 - t
        fill = "#bbbbbb" if f is None else color(t)
        out.append(f'<rect x="{ml + i * cw:.2f}" y="{mt + ph - (j + 1) * ch:.2f}" '
                   f'width="{cw:.2f}" height="{ch:.2f}" fill="{fill}" data-i="{k}"/>')
    out.append("</g>")
    out.append('<rect class="sel" x="0" y="0" width="0" height="0" fill="none" '
               'stroke="#e8112d" stroke-width="2" visibility="hidden"/>')
    _axis_ticks(out, low[0], high[0], ml, pw, mt + ph, horizontal=True)
    out.append(f'<text x="{ml + pw / 2}" y="{mt + ph + 36}" text-anchor="middle" '
               f'font-size="13">{esc(names[0])} ({nx:,} bins)</text>')
    if two:
        _axis_ticks(out, low[1], high[1], mt + ph, -ph, ml, horizontal=False)
        out.append(f'<text transform="translate(14 {mt + ph / 2}) rotate(-90)" '
                   f'text-anchor="middle" font-size="13">{esc(names[1])} ({ny:,} bins)</text>')
    _colour_bar(out, bar_x, mt, bar_h, lo, hi, maximize)
    out.append("</svg>")
    return "".join(out)


def _axis_ticks(out: list, lo: float, hi: float, p0: float, span: float, at: float,
                horizontal: bool) -> None:
    for t in _ticks(lo, hi):
        p = p0 + (t - lo) / (hi - lo) * span
        if horizontal:
            out.append(f'<line x1="{p:.1f}" y1="{at}" x2="{p:.1f}" y2="{at + 5}" stroke="#666"/>'
                       f'<text x="{p:.1f}" y="{at + 17}" text-anchor="middle">'
                       f"{esc(_tick_text(t))}</text>")
        else:
            out.append(f'<line x1="{at - 5}" y1="{p:.1f}" x2="{at}" y2="{p:.1f}" stroke="#666"/>'
                       f'<text x="{at - 7}" y="{p + 4:.1f}" text-anchor="end">'
                       f"{esc(_tick_text(t))}</text>")


def _colour_bar(out: list, x: float, y: float, h: float, lo: float, hi: float,
                maximize: bool | None) -> None:
    """A vertical bar, best at the top, with ticks in score units."""
    steps = 64
    for k in range(steps):  # top (k = 0) is the best end
        out.append(f'<rect x="{x}" y="{y + k * h / steps:.2f}" width="14" '
                   f'height="{h / steps + 0.6:.2f}" fill="{color(1 - (k + 0.5) / steps)}"/>')
    out.append(f'<rect x="{x}" y="{y}" width="14" height="{h}" fill="none" stroke="#999"/>')
    if hi == lo:
        ticks = [lo]
    else:
        ticks = _ticks(lo, hi, n=4) or [lo, hi]
    for t in ticks:
        frac = 0.5 if hi == lo else (t - lo) / (hi - lo)
        if maximize is False:
            frac = 1 - frac
        py = y + (1 - frac) * h
        out.append(f'<line x1="{x + 14}" y1="{py:.1f}" x2="{x + 19}" y2="{py:.1f}" '
                   f'stroke="#666"/><text x="{x + 22}" y="{py + 4:.1f}">'
                   f"{esc(_tick_text(t))}</text>")
    better = {True: "higher is better", False: "lower is better"}.get(maximize, "")
    out.append(f'<text transform="translate({x + 74} {y + h / 2}) rotate(-90)" '
               f'text-anchor="middle">score{(" (" + better + ")") if better else ""}</text>')


def _elites_table(e, w, grid, rows, run: int, vid: str) -> str:
    """The archive's best elites with their descriptors (each a link that shows it in the
    viewer); the CSV has every elite of every run."""
    names = list(grid["descriptors"])
    order = rows.sort_values("fitness", ascending=e.maximize is False, kind="stable")
    html_rows = []
    for _, r in order.head(MAX_ELITE_ROWS).iterrows():
        cell = int(r["cell"])
        html_rows.append([f'<a href="#cell={cell}" data-cell="{cell}">{cell}</a>',
                          esc(", ".join(str(int(p)) for p in r["position"])),
                          *(esc(fmt(v)) for v in r["descriptors"]), esc(fmt(r["fitness"])),
                          esc(r["generation"]), esc(_short(r["text"]))])
    a = e.archive.sort_values(["run", "cell"])
    csv_rows = [[int(run_), int(cell), " ".join(str(int(p)) for p in pos),
                 *(_finite(v) for v in desc), _finite(f), gen, "" if text is None else text]
                for run_, cell, pos, desc, f, gen, text in zip(
                    a["run"], a["cell"], a["position"], a["descriptors"], a["fitness"],
                    a["generation"], a["text"])]
    headers = ["cell", "bins", *names, score_text(e.maximize), "generation entered", "genome"]
    n = len(rows)
    note = (f'<p class="note">Run {esc(run)}: the {min(n, MAX_ELITE_ROWS)} best of its {n:,} '
            "elites (a cell's number shows it in the map's viewer); the CSV has every elite of "
            "every run.</p>")
    return ("<h2>The archive's elites</h2>" + note + _table_with_csv_headers(
        w, f"{e.slug}-archive", headers, html_rows,
        ["run", "cell", "bins", *names, "score", "generation entered", "genome"], csv_rows))


def _charts(e, w) -> str:
    return (metric_chart(e, w, "coverage", f"{e.name}: coverage", "share of cells",
                         "Share of the archive's cells holding an elite (median over runs; "
                         "thin lines: runs).")
            + metric_chart(e, w, "qd_score", f"{e.name}: QD score", "QD score",
                           "The QD score (pyribs: sum over elites of the score above "
                           "strategy.qd_worst; median over runs; thin lines: runs)."))


def _runs_table(e, w, qd, cov, count) -> str:
    best = last_metric(e.metrics, "archive_best")
    rows = [[r, int(count.get(r, 0)), fmt(cov.get(r)), fmt(qd.get(r)), fmt(best.get(r))]
            for r in sorted(qd)]
    return w.table(f"{e.slug}-archives", ["run", "elites", "coverage", "QD score",
                                          "best elite"], rows)


def _short(text, n: int = 100) -> str:
    text = "" if text is None else str(text)
    return text if len(text) <= n else text[: n - 1] + "…"

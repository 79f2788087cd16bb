"""What an experiment page shows of a strategy other than the GA (`evolution.strategy`):

- CMA-ES: the step size over generations (median over runs) and each run's restarts;
- MAP-Elites: the archive of the run with the highest QD score as a heatmap (best score per
  cell; with more than two descriptors, the best over the others), coverage and QD score over
  generations, each run's numbers; every cell links to its elite's own page (descriptors,
  score, genome, and its replay where the task has one);
- NSGA-II: every run's front (the first two objectives), the hypervolume over generations, the
  best run's front as a table.
"""

from __future__ import annotations

import json
import math

from evorobo.report import blocks
from evorobo.report.html import esc, fmt, page, slug

MAX_ELITE_PAGES = 400  # cells of the shown archive that get a page of their own
COLD, HOT = (239, 243, 255), (8, 48, 107)  # the heatmap's colour ramp: worst to best


def strategy_part(e, w, notes: list[str], player) -> str:
    """The strategy's part of experiment `e`'s page; `player(id, replay)` draws a replay (the
    pages' own, handed over: this module is below them)."""
    strategy = (e.cfg.get("evolution") or {}).get("strategy", "ga")
    if strategy == "ga":
        return ""
    if strategy == "map-elites":
        return _map_elites(e, w, notes, player)
    fn = {"cmaes": _cmaes, "nsga2": _nsga2}.get(strategy)
    return "" if fn is None else fn(e, w, notes)


def _median_curve(metrics, name: str) -> tuple[list, list]:
    m = metrics[metrics["name"] == name]
    if not len(m):
        return [], []
    g = m.groupby("generation")["value"].median()
    return [int(x) for x in g.index], [float(v) for v in g.values]


def _metric_chart(e, w, name: str, title: str, ylabel: str, caption: str) -> str:
    x, y = _median_curve(e.metrics, name)
    series = [{"label": "median over runs", "x": x, "y": y}]
    for run, m in e.metrics[e.metrics["name"] == name].groupby("run"):
        series.append({"label": f"run {run}", "x": m["generation"].tolist(),
                       "y": m["value"].tolist(), "thin": True})
    return w.chart(f"{e.slug}-{name}", series, title, "generation", ylabel, caption,
                   f"No {name} stored yet.", data=(["generation", name], list(zip(x, y))))


def _last(metrics, name: str) -> dict:
    m = metrics[metrics["name"] == name]
    if not len(m):
        return {}
    top = m.groupby("run")["generation"].transform("max")
    return dict(zip(m[m["generation"] == top]["run"], m[m["generation"] == top]["value"]))


# -- CMA-ES -------------------------------------------------------------------------------------
def _cmaes(e, w, notes) -> str:
    s = e.cfg.get("strategy") or {}
    out = [f"<h2>CMA-ES</h2><p>pycma with population {esc(e.cfg['evolution']['population'])}"
           f", initial step {esc(s.get('sigma'))} of each gene's range, "
           f"{esc(s.get('restarts'))} restarts ({'BIPOP' if s.get('bipop') else 'IPOP'}).</p>",
           _metric_chart(e, w, "sigma", f"{e.name}: step size", "sigma",
                         "pycma's step size each generation (median over runs; thin lines: "
                         "runs). A jump up is a restart.")]
    restarts, sigma = _last(e.metrics, "restart"), _last(e.metrics, "sigma")
    rows = [[run, int(restarts.get(run, 0)), fmt(sigma.get(run))] for run in sorted(sigma)]
    if rows:
        out.append(w.table(f"{e.slug}-cmaes", ["run", "restarts", "last sigma"], rows))
    return "".join(out)


# -- MAP-Elites --------------------------------------------------------------------------------
def _map_elites(e, w, notes, player) -> str:
    arch, lay = e.archive, e.layouts
    qd, cov, elites = (_last(e.metrics, k) for k in ("qd_score", "coverage", "elites"))
    out = ["<h2>Archive</h2>"]
    if not len(arch) or not len(lay):
        return "".join(out) + "<p>No archive stored yet.</p>"
    run = max(qd, key=lambda r: (qd[r], -r)) if qd else int(arch["run"].iloc[0])
    grid = lay[lay["run"] == run]["data"].iloc[0]
    mine = arch[arch["run"] == run]
    pages = _elite_pages(e, w, notes, run, grid, mine, player)
    out.append(f"<p>Run {esc(run)} (the highest QD score): {len(mine)} of "
               f"{math.prod(grid['bins'])} cells filled (coverage {fmt(cov.get(run))}), QD "
               f"score {fmt(qd.get(run))}. Each cell is the best {esc(_fitness(e))} found "
               f"there; click a cell for its elite.</p>")
    out.append(heatmap_figure(e, w, grid, mine, pages))
    out.append(_metric_chart(e, w, "coverage", f"{e.name}: coverage", "share of cells",
                             "Share of the archive's cells holding an elite."))
    out.append(_metric_chart(e, w, "qd_score", f"{e.name}: QD score", "QD score",
                             "The QD score (pyribs: sum over elites of the score above "
                             "strategy.qd_worst)."))
    best = _last(e.metrics, "archive_best")
    rows = [[r, int(elites.get(r, 0)), fmt(cov.get(r)), fmt(qd.get(r)), fmt(best.get(r))]
            for r in sorted(qd)]
    out.append(w.table(f"{e.slug}-archives", ["run", "elites", "coverage", "QD score",
                                              "best elite"], rows))
    return "".join(out)


def _fitness(e) -> str:
    return {True: "score (higher is better)", False: "score (lower is better)"}.get(
        e.maximize, "score")


def _color(t: float) -> str:
    t = min(1.0, max(0.0, t))
    r, g, b = (round(a + (b - a) * t) for a, b in zip(COLD, HOT))
    return f"#{r:02x}{g:02x}{b:02x}"


def heatmap_svg(grid: dict, rows, maximize: bool | None, links: dict | None = None,
                size: int = 420) -> str:
    """The archive as an SVG grid: the first two descriptors (one: a strip), each cell the best
    score found there (over the other descriptors), darker = better; cells link to `links`."""
    bins, names = grid["bins"], grid["descriptors"]
    nx, ny = bins[0], (bins[1] if len(bins) > 1 else 1)
    best: dict[tuple[int, int], tuple[float, int]] = {}
    for _, r in rows.iterrows():
        pos = r["position"]
        key = (int(pos[0]), int(pos[1]) if len(pos) > 1 else 0)
        f = float(r["fitness"])
        old = best.get(key)
        if old is None or (f > old[0] if maximize is not False else f < old[0]):
            best[key] = (f, int(r["cell"]))
    vals = [v for v, _ in best.values()]
    lo, hi = (min(vals), max(vals)) if vals else (0.0, 1.0)
    pad, cw, ch = 56, size / nx, size / ny
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" class="heatmap" width="{size + pad + 110}"'
             f' height="{size + pad}" viewBox="0 0 {size + pad + 110} {size + pad}" role="img">',
             f'<rect x="{pad}" y="0" width="{size}" height="{size}" fill="#fafafa" '
             f'stroke="#999"/>']
    for (i, j), (f, cell) in sorted(best.items()):
        t = 0.5 if hi == lo else (f - lo) / (hi - lo)
        if maximize is False:
            t = 1 - t
        x, y = pad + i * cw, size - (j + 1) * ch
        rect = (f'<rect x="{x:.2f}" y="{y:.2f}" width="{cw:.2f}" height="{ch:.2f}" '
                f'fill="{_color(t)}"><title>cell {cell}: {esc(fmt(f))}</title></rect>')
        href = (links or {}).get(cell)
        parts.append(f'<a href="{esc(href)}">{rect}</a>' if href else rect)
    low, high = grid["low"], grid["high"]
    parts.append(f'<text x="{pad + size / 2}" y="{size + 36}" text-anchor="middle" '
                 f'font-size="13">{esc(names[0])} [{fmt(low[0])}, {fmt(high[0])}]</text>')
    if len(names) > 1:
        parts.append(f'<text x="14" y="{size / 2}" text-anchor="middle" font-size="13" '
                     f'transform="rotate(-90 14 {size / 2})">{esc(names[1])} '
                     f'[{fmt(low[1])}, {fmt(high[1])}]</text>')
    for k, t in enumerate((1.0, 0.0)):  # the legend: best at the top
        f = hi if (t == 1.0) == (maximize is not False) else lo
        parts.append(f'<rect x="{pad + size + 12}" y="{k * 24 + 4}" width="14" height="14" '
                     f'fill="{_color(t)}"/><text x="{pad + size + 30}" y="{k * 24 + 16}" '
                     f'font-size="11">{esc(fmt(f))}</text>')
    parts.append("</svg>")
    return "".join(parts)


def heatmap_figure(e, w, grid, rows, links) -> str:
    """The MAP-Elites archive of experiment `e` as an SVG heatmap (kept beside the page) in a
    figure, each cell linking to its elite."""
    svg = heatmap_svg(grid, rows, e.maximize, links)
    name = w._name("figures", f"archive-{e.slug}", "svg")
    (w.stage / name).write_text(svg)
    return (f'<figure>{svg}<figcaption>The archive: each cell holds the best genome found '
            f'with its descriptors; darker is better. <a href="{esc(name)}" download>SVG</a>'
            f"</figcaption></figure>")


def _elite_pages(e, w, notes, run, grid, rows, player) -> dict:
    """A page per elite of the shown archive (its replay where the task has one)."""
    links = {}
    replays = True
    order = rows.sort_values("fitness", ascending=e.maximize is False)
    for k, (_, r) in enumerate(order.iterrows()):
        if k >= MAX_ELITE_PAGES:
            break
        name = f"elite-{e.slug}-r{run}-c{int(r['cell'])}.html"
        body = [f"<p>Experiment <a href=\"{esc(e.page)}\">{esc(e.name)}</a>, run {esc(run)}, "
                f"cell {esc(r['cell'])} at {esc(r['position'])}.</p>",
                "<table class=\"data\"><tr><th>descriptor</th><th>value</th></tr>"
                + "".join(f"<tr><td>{esc(d)}</td><td>{esc(fmt(v))}</td></tr>"
                          for d, v in zip(grid["descriptors"], r["descriptors"])) + "</table>",
                f"<p>{esc(_fitness(e))}: <b>{esc(fmt(r['fitness']))}</b>, entered in "
                f"generation {esc(r['generation'])}.</p>",
                f"<pre class=\"config\">{esc(r['text'])}</pre>"]
        rep = None
        try:
            rep = blocks.replay(e.cfg, r["genome"]) if replays else None
        except Exception as exc:  # a view: its failure must not stop the report
            replays = False  # said once, not once a cell
            notes.append(f"experiment {e.name}: no replays of its archive's elites "
                         f"({type(exc).__name__}: {exc})")
        if rep is not None:
            rep["title"] = f"{e.name}, run {run}, cell {r['cell']}: {fmt(r['fitness'])}"
            body.append("<h2>Replay</h2>" + player(f"c{slug(name, 40)}", rep))
        (w.stage / name).write_text(page(f"Elite of cell {r['cell']}", "".join(body),
                                         [(e.page, e.name)], scripts=True))
        getattr(w, "extra_pages", []).append(name)
        links[int(r["cell"])] = name
    return links


# -- NSGA-II -----------------------------------------------------------------------------------
def scatter_svg(points: list[dict], xlabel: str, ylabel: str, size=(560, 360)) -> str | None:
    """An SVG scatter of fronts: [{"label", "x": [...], "y": [...], "color"}] (steps joined)."""
    xs = [x for p in points for x in p["x"] if x is not None and math.isfinite(x)]
    ys = [y for p in points for y in p["y"] if y is not None and math.isfinite(y)]
    if not xs or not ys:
        return None
    W, H = size  # noqa: N806
    pad = 72
    x0, x1 = min(xs), max(xs)
    y0, y1 = min(ys), max(ys)
    x1, y1 = (x1 if x1 > x0 else x0 + 1), (y1 if y1 > y0 else y0 + 1)

    def sx(v):
        return pad + (v - x0) / (x1 - x0) * (W - pad - 130)

    def sy(v):
        return H - pad + 10 - (v - y0) / (y1 - y0) * (H - pad - 20)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" class="chart" width="{W}" height="{H}" '
           f'viewBox="0 0 {W} {H}" role="img">',
           f'<line x1="{pad}" y1="{H - pad + 10}" x2="{W - 130}" y2="{H - pad + 10}" '
           f'stroke="#333"/><line x1="{pad}" y1="10" x2="{pad}" y2="{H - pad + 10}" '
           f'stroke="#333"/>']
    for v in (x0, (x0 + x1) / 2, x1):
        out.append(f'<text x="{sx(v):.1f}" y="{H - pad + 26}" font-size="11" '
                   f'text-anchor="middle">{esc(fmt(v))}</text>')
    for v in (y0, (y0 + y1) / 2, y1):
        out.append(f'<text x="{pad - 6}" y="{sy(v) + 4:.1f}" font-size="11" '
                   f'text-anchor="end">{esc(fmt(v))}</text>')
    out.append(f'<text x="{(pad + W - 130) / 2}" y="{H - 8}" font-size="13" '
               f'text-anchor="middle">{esc(xlabel)}</text>')
    out.append(f'<text x="14" y="{H / 2}" font-size="13" text-anchor="middle" '
               f'transform="rotate(-90 14 {H / 2})">{esc(ylabel)}</text>')
    for k, p in enumerate(points):
        color = p.get("color", "#999")
        pts = [(x, y) for x, y in zip(p["x"], p["y"])
               if x is not None and y is not None and math.isfinite(x) and math.isfinite(y)]
        for x, y in pts:
            out.append(f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="{3 if k == 0 else 2}" '
                       f'fill="{color}"><title>{esc(p["label"])}: {esc(fmt(x))}, '
                       f'{esc(fmt(y))}</title></circle>')
        if k < 6:
            out.append(f'<circle cx="{W - 118}" cy="{20 + 16 * k}" r="4" fill="{color}"/>'
                       f'<text x="{W - 108}" y="{24 + 16 * k}" font-size="11">'
                       f'{esc(p["label"])}</text>')
    out.append("</svg>")
    return "".join(out)


def _nsga2(e, w, notes) -> str:
    front, lay = e.front, e.layouts
    out = ["<h2>Pareto front</h2>"]
    if not len(front) or not len(lay):
        return "".join(out) + "<p>No front stored yet.</p>"
    info = lay["data"].iloc[0]
    names = info["objectives"]
    s = e.cfg.get("strategy") or {}
    senses = s.get("senses") or []
    hv = _last(e.metrics, "hypervolume")
    best_run = max(hv, key=lambda r: (hv[r], -r)) if hv else int(front["run"].iloc[0])
    points = []
    for run, f in sorted(front.groupby("run"), key=lambda t: t[0] != best_run):
        o = f["objectives"].tolist()
        points.append({"label": f"run {run}" + (" (best HV)" if run == best_run
                                                else ""),
                       "x": [v[0] for v in o], "y": [v[1] for v in o],
                       "color": "#c0392b" if run == best_run else "#9aa"})
    label = [f"{n} ({senses[k]})" if k < len(senses) else n for k, n in enumerate(names)]
    svg = scatter_svg(points, label[0], label[1])
    if svg is not None:
        name = w._name("figures", f"front-{e.slug}", "svg")
        (w.stage / name).write_text(svg)
        out.append(f'<figure>{svg}<figcaption>Each run\'s first front at its end (the first '
                   f'two objectives); red: the run with the largest hypervolume. '
                   f'<a href="{esc(name)}" download>SVG</a></figcaption></figure>')
    out.append(_metric_chart(e, w, "hypervolume", f"{e.name}: hypervolume", "hypervolume",
                             f"Hypervolume of the population's first front against the "
                             f"reference point {json.dumps(info.get('reference'))}."))
    mine = front[front["run"] == best_run]
    rows = [[*(fmt(v) for v in r["objectives"]), _short(r["text"])] for _, r in mine.iterrows()]
    out.append(w.table(f"{e.slug}-front", [*label, "genome"], rows))
    return "".join(out)


def _short(text, n: int = 120) -> str:
    text = "" if text is None else str(text)
    return text if len(text) <= n else text[: n - 1] + "…"

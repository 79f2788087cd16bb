"""What the report's pages share: an experiment as the pages see it (`ExperimentView`), the
writer of the files beside them (`Writer`), the replay player, small formatting helpers."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from evorobo.report.html import csv_text, esc, fmt, json_script, plain, slug, table
from evorobo.report.svg import line_chart

if TYPE_CHECKING:
    from collections.abc import Iterable


@dataclass
class ExperimentView:
    """An experiment as the pages see it: its config, runs, generations, elites and what the report
    derived from them."""
    name: str
    cfg: dict
    runs: object
    gens: object
    elites: object
    slug: str
    study: object = None
    maximize: bool | None = None
    curve: dict | None = None  # best in generation, median and quartiles over runs
    mean_curve: dict | None = None
    so_far: dict | None = None  # the runs' best so far
    headline: list | None = None  # the strategy's headline numbers (strategy_info.headline)
    success_test: bool | None = None  # whether the task can call a run successful
    final: dict = field(default_factory=dict)
    best: object = None  # the best run's row
    replay: dict | None = None
    provenance: object = None  # the store's provenance rows of this experiment
    cfg_hash: str | None = None
    non_finite: int = 0  # NaN or infinite scores over its runs
    stopped: dict = field(default_factory=dict)  # {evolution's stop: runs it ended}
    stop_reasons: dict = field(default_factory=dict)  # {run index: the stop that ended it}
    metrics: object = None  # a strategy's numbers per generation (CMA-ES, MAP-Elites, NSGA-II)
    archive: object = None
    front: object = None
    layouts: object = None

    @property
    def page(self) -> str:
        return f"exp-{self.slug}.html"

    @property
    def strategy(self) -> str:
        from evorobo.evolve.strategies.registry import name_of

        return name_of(self.cfg)

    @property
    def kind(self) -> str:
        return str(self.cfg.get("task", {}).get("kind"))

    @property
    def done(self) -> int:
        return int((self.runs["status"] == "done").sum())

    @property
    def successes(self) -> int:
        r = self.runs[self.runs["status"] == "done"]
        return int(r["first_success_generation"].notna().sum())


class Writer:
    """Files beside the pages: CSV tables, SVG charts and their data, with unique safe names."""

    def __init__(self, stage: Path):
        self.stage = stage
        self.used: set[str] = set()
        self.extra_pages: list[str] = []  # pages beside the main ones (a MAP-Elites cell's)
        (stage / "tables").mkdir(exist_ok=True)
        (stage / "figures").mkdir(exist_ok=True)

    def _name(self, folder: str, base: str, ext: str) -> str:
        b = slug(base, 70) or "table"
        name, k = f"{folder}/{b}.{ext}", 2
        while name in self.used:
            name, k = f"{folder}/{b}-{k}.{ext}", k + 1
        self.used.add(name)
        return name

    def table(self, base: str, headers: Iterable[str], rows: list[list],
              csv_rows: list[list] | None = None, cls: str = "data",
              raw: bool = False) -> str:
        """An HTML table and its CSV (`csv_rows`: the values for the file, default the cells
        as shown, tags dropped)."""
        if csv_rows is None:
            csv_rows = [[plain(c) for c in r] for r in rows] if raw else rows
        name = self._name("tables", base, "csv")
        (self.stage / name).write_text(csv_text(list(headers), csv_rows))
        return table(list(headers), rows, cls, raw, csv_href=name)

    def chart(self, base: str, series: list[dict], title: str, xlabel: str, ylabel: str,
              caption: str, empty: str, data: tuple[list[str], list] | None = None,
              **kw: Any) -> str:
        """A chart (SVG file, shown as an image) with its caption and links, or the sentence
        `empty` when there is nothing to draw."""
        return self.figure("chart-" + base, line_chart(series, title, xlabel, ylabel, **kw),
                           title, caption, empty, data)

    def figure(self, base: str, svg: str | None, title: str, caption: str, empty: str,
               data: tuple[list[str], list] | None = None) -> str:
        """An SVG (`svg`, None: nothing to draw, the sentence `empty` instead) kept as a file
        and shown as an image, with its caption, its download link and its data as CSV."""
        if svg is None:
            return f'<p class="nofig">{esc(empty)}</p>'
        name = self._name("figures", base, "svg")
        (self.stage / name).write_text(svg)
        links = [f'<a href="{esc(name)}" download>SVG</a>']
        if data is not None:
            dname = self._name("figures", base + "-data", "csv")
            (self.stage / dname).write_text(csv_text(*data))
            links.append(f'<a href="{esc(dname)}" download>data (CSV)</a>')
        return (f'<figure><img class="fig chart" src="{esc(name)}" alt="{esc(title)}">'
                f"<figcaption>{esc(caption)} <span class=\"figlinks\">"
                f"{' · '.join(links)}</span></figcaption></figure>")


def _missing(v) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v))


def _num(v):
    return None if _missing(v) else float(v)


def _short(text, n: int = 90) -> str:
    if _missing(text):
        return "–"
    text = str(text)
    return text if len(text) <= n else text[: n - 1] + "…"


def replay_html(rid: str, rep: dict, width: int = 560, height: int = 420,
                autoplay: bool = False, trial_score: bool = True) -> str:
    """A player: a canvas, play/pause, a slider and a frame counter (data-frame attribute).
    A noisy task's replay is one fresh trial with its own score: said in words where
    `trial_score`, left out where only one number per robot should show (the index)."""
    rep = dict(rep)
    title = rep.pop("title", rep.get("label", ""))
    sub = ""
    if trial_score and "trial" in rep:
        sub = (f'<div class="rsub">This replay is one fresh trial; it scores '
               f"{esc(fmt(rep['trial']['fitness']))} (the run's best fitness is over the trials "
               "it was evolved on).</div>")
    auto = ' data-autoplay="1"' if autoplay else ""
    return (f'<div class="replay" id="{esc(rid)}" data-kind="{esc(rep["kind"])}" '
            f'data-frame="0"{auto}>'
            f'<div class="rtitle" style="max-width:{width}px">{esc(title)}</div>{sub}'
            f'<canvas width="{width}" height="{height}"></canvas><div class="controls">'
            f'<button type="button" class="play">play</button>'
            f'<input type="range" class="seek" min="0" max="0" value="0">'
            f'<span class="counter">0</span><span class="status"></span></div>'
            f"{json_script(rid + '-data', rep)}</div>")


def _iqr_text(d: dict) -> str:
    if not d.get("n"):
        return "–"
    if d["n"] == 1:
        return fmt(d["median"])
    return f"{fmt(d['median'])} [{fmt(d['q25'])}, {fmt(d['q75'])}]"


def _group_key(e: ExperimentView) -> tuple[str, bool | None]:
    return (e.kind, e.maximize)


def _group_anchor(e: ExperimentView) -> str:
    d = {True: "max", False: "min"}.get(e.maximize, "unknown")
    return f"task-{slug(e.kind) or 'task'}-{d}"


def _table_with_csv_headers(w: Writer, base, headers, rows, csv_headers, csv_rows) -> str:
    name = w._name("tables", base, "csv")
    (w.stage / name).write_text(csv_text(csv_headers, csv_rows))
    return table(headers, rows, raw=True, csv_href=name)


def success_cell(e: ExperimentView) -> str:
    """Runs that succeeded, "k/n"; "no success test" where the task has none."""
    return "no success test" if e.success_test is False else f"{e.successes}/{e.done}"


def _median_curve(metrics, name: str) -> tuple[list, list]:
    m = metrics[metrics["name"] == name]
    if not len(m):
        return [], []
    g = m.groupby("generation")["value"].median()
    return [int(x) for x in g.index], [float(v) for v in g.values]


def metric_chart(e: ExperimentView, w: Writer, name: str, title: str, ylabel: str,
                 caption: str) -> str:
    """A strategy's number over generations: the median over runs and each run (thin)."""
    x, y = _median_curve(e.metrics, name)
    series = [{"label": "median over runs", "x": x, "y": y}]
    for run, m in e.metrics[e.metrics["name"] == name].groupby("run"):
        series.append({"label": f"run {run}", "x": m["generation"].tolist(),
                       "y": m["value"].tolist(), "thin": True})
    return w.chart(f"{e.slug}-{name}", series, title, "generation", ylabel, caption,
                   f"No {name} stored yet.", data=(["generation", name], list(zip(x, y))))

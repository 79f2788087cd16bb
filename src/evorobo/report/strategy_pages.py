"""What an experiment page shows of a strategy other than the GA (`evolution.strategy`), as three
parts the page places: `top` (under the headline: the strategy's own figure), `after` (under the
fitness curves: its numbers over generations and per run) and `elites` (in place of the final
population's elites, where the strategy keeps better ones; None: the page's own). The strategy's
class names the function that makes them (`Strategy.page`, "module:function" called with
(e, w, notes)); those of the built-in strategies:

- CMA-ES (`cmaes_part`): pycma's settings; the step size over generations and each run's
  restarts;
- MAP-Elites: the archive as a map with a viewer of every cell (`evorobo.report.archive_page`);
- NSGA-II (`nsga2_part`): every run's final front (the first two objectives, each run its
  colour and marker), the hypervolume over generations, each run's numbers, the best run's
  front as a table.
"""

from __future__ import annotations

import importlib
import json
from typing import TYPE_CHECKING

from evorobo.report.html import esc, fmt
from evorobo.report.page_parts import _table_with_csv_headers, metric_chart
from evorobo.report.strategy_info import last_metric, strategy_class
from evorobo.report.svg import scatter_chart

if TYPE_CHECKING:
    from evorobo.report.page_parts import ExperimentView, Writer

EMPTY = {"top": "", "after": "", "elites": None}


def strategy_part(e: ExperimentView, w: Writer, notes: list[str]) -> dict:
    """The strategy's parts of experiment `e`'s page: {"top", "after", "elites"}."""
    page = strategy_class(e.cfg).page
    if not page:
        return dict(EMPTY)
    module, _, attr = page.partition(":")
    return getattr(importlib.import_module(module), attr)(e, w, notes)


# -- CMA-ES -------------------------------------------------------------------------------------
def cmaes_part(e: ExperimentView, w: Writer, notes: list[str]) -> dict:
    """CMA-ES's parts of experiment `e`'s page (nothing without stored metrics)."""
    if e.metrics is None:
        return dict(EMPTY)
    s = e.cfg.get("strategy") or {}
    top = (f"<p>pycma with population {esc(e.cfg['evolution']['population'])}, initial step "
           f"{esc(s.get('sigma'))} of each gene's range, up to {esc(s.get('restarts'))} "
           f"restart{'s' if s.get('restarts') != 1 else ''} "
           f"({'BIPOP' if s.get('bipop') else 'IPOP'}).</p>")
    after = [metric_chart(e, w, "sigma", f"{e.name}: step size", "sigma",
                          "pycma's step size each generation (median over runs; thin lines: "
                          "runs). A jump up is a restart.")]
    restarts, sigma, popsize = (last_metric(e.metrics, k) for k in ("restart", "sigma",
                                                                    "popsize"))
    rows = [[run, int(restarts.get(run, 0)), fmt(sigma.get(run)),
             fmt(None if popsize.get(run) is None else int(popsize[run]))]
            for run in sorted(sigma)]
    if rows:
        after.append(w.table(f"{e.slug}-cmaes", ["run", "restarts", "last sigma",
                                                 "last population"], rows))
    return {"top": top, "after": "".join(after), "elites": None}


# -- NSGA-II -----------------------------------------------------------------------------------
def _objective_labels(e, names: list[str]) -> list[str]:
    senses = (e.cfg.get("strategy") or {}).get("senses") or []
    return [f"{n} ({senses[k]})" if k < len(senses) else n for k, n in enumerate(names)]


def nsga2_part(e: ExperimentView, w: Writer, notes: list[str]) -> dict:
    """NSGA-II's parts of experiment `e`'s page (nothing without stored metrics)."""
    if e.metrics is None:
        return dict(EMPTY)
    front, lay = e.front, e.layouts
    if front is None or not len(front) or lay is None or not len(lay):
        return {"top": "<h2>Pareto front</h2><p>No front stored yet.</p>", "after": "",
                "elites": None}
    info = lay["data"].iloc[0]
    names = list(info["objectives"])
    label = _objective_labels(e, names)
    hv, size = last_metric(e.metrics, "hypervolume"), last_metric(e.metrics, "front_size")
    best_run = max(hv, key=lambda r: (hv[r], -r)) if hv else int(front["run"].iloc[0])
    groups, data = [], []
    for run, f in sorted(front.groupby("run"), key=lambda t: (t[0] != best_run, t[0])):
        o = [list(v) for v in f["objectives"]]
        groups.append({"label": f"run {run}" + (f", best HV {fmt(hv.get(run))}"
                                                if run == best_run else
                                                f", HV {fmt(hv.get(run))}"),
                       "x": [_num(v[0]) for v in o], "y": [_num(v[1]) for v in o],
                       "emph": run == best_run})
        data += [[int(run), *[_num(x) for x in v]] for v in o]
    more = f" of {len(names)}" if len(names) > 2 else ""
    svg = scatter_chart(groups, f"{e.name}: final fronts", label[0], label[1])
    top = ["<h2>Pareto front</h2>", w.figure(
        f"front-{e.slug}", svg, f"{e.name}: final fronts",
        f"Each run's first front at its end (the first two objectives{more}), joined in the "
        "first objective's order; each run its colour and marker, the run with the largest "
        "hypervolume (HV) drawn larger and listed first.",
        "No finite objective values to draw.", data=(["run", *names], data))]
    after = [metric_chart(e, w, "hypervolume", f"{e.name}: hypervolume", "hypervolume",
                          "Hypervolume of the population's first front against the reference "
                          f"point {json.dumps(info.get('reference'))} (median over runs; thin "
                          "lines: runs).")]
    rows = [[r, fmt(hv.get(r)), fmt(None if size.get(r) is None else int(size[r]))]
            for r in sorted(hv)]
    if rows:
        after.append(w.table(f"{e.slug}-nsga2", ["run", "hypervolume", "front size"], rows))
    mine = front[front["run"] == best_run]
    rows = [[*(fmt(v) for v in r["objectives"]), _short(r["text"])] for _, r in mine.iterrows()]
    csv_rows = [[int(r["run"]), int(r["rank"]), *(_num(v) for v in r["objectives"]),
                 "" if r["text"] is None else r["text"]] for _, r in front.iterrows()]
    elites = (f"<h2>The best run's front</h2><p class=\"note\">Run {esc(best_run)} (the largest "
              f"hypervolume): its {len(mine)} non-dominated genomes; the CSV has every run's "
              "front.</p>" + _table_with_csv_headers(
                  w, f"{e.slug}-front", [*label, "genome"],
                  [[esc(c) for c in r] for r in rows], ["run", "rank", *names, "genome"],
                  csv_rows))
    return {"top": "".join(top), "after": "".join(after), "elites": elites}


def _num(v):
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if v == v and abs(v) != float("inf") else None


def _short(text, n: int = 120) -> str:
    text = "" if text is None else str(text)
    return text if len(text) <= n else text[: n - 1] + "…"

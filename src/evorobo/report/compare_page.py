"""The comparison page (compare.html): experiments of the same task overlaid."""

from __future__ import annotations

import json

from evorobo.report.html import better_text, esc, fmt
from evorobo.report.page_parts import (
    ExperimentView,
    Writer,
    _group_anchor,
    _group_key,
    _iqr_text,
    _num,
    _short,
    _table_with_csv_headers,
)

PER_COMPARISON = 8  # experiments overlaid in one comparison chart


def _settings(cfg: dict) -> dict:
    out = {}
    for sec in ("task", "genome", "evolution"):
        for k, v in (cfg.get(sec) or {}).items():
            out[f"{sec}.{k}"] = json.dumps(v, sort_keys=True)
    return out


def _chunks(exps: list[ExperimentView]) -> list[list[ExperimentView]]:
    """At most PER_COMPARISON experiments a chart; experiments with the same task settings
    (adjacent in `exps`) stay in one chart where they fit."""
    runs: list[list[ExperimentView]] = []
    for e in exps:
        if runs and runs[-1][0].cfg.get("task") == e.cfg.get("task"):
            runs[-1].append(e)
        else:
            runs.append([e])
    out: list[list[ExperimentView]] = []
    for same in runs:  # greedy: a block joins the current chart when it fits whole
        for k in range(0, len(same), PER_COMPARISON):
            part = same[k:k + PER_COMPARISON]
            if out and len(out[-1]) + len(part) <= PER_COMPARISON:
                out[-1].extend(part)
            else:
                out.append(list(part))
    return out


def _compare_body(exps: list[ExperimentView], w: Writer) -> str:
    if not exps:
        return '<p class="nofig">The database holds no experiments: nothing to compare.</p>'
    parts = ['<p class="lead">Experiments of the same task overlaid: for each, the median over '
             "its runs of the best fitness by generation (line) and the interquartile range "
             "(band). Fitness values compare only where the task's settings agree: the table "
             "lists the settings in which the experiments of a task differ.</p>"]
    groups: dict[tuple, list[ExperimentView]] = {}
    for e in exps:
        groups.setdefault(_group_key(e), []).append(e)
    for key, members in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1] is not True,
                                                                kv[0][1] is None)):
        kind, maximize = key
        first = members[0]
        parts.append(f'<h2 id="{_group_anchor(first)}">{esc(kind)} task '
                     f"<small>({esc(better_text(maximize))}, {len(members)} experiment"
                     f"{'s' if len(members) != 1 else ''})"
                     "</small></h2>")
        # experiments with the same task settings side by side, so that a chart of several
        # holds comparable ones where it can
        members.sort(key=lambda e: (json.dumps(e.cfg.get("task"), sort_keys=True), e.name))
        first = members[0]
        drawable = [e for e in members if e.curve is not None]
        if len(members) == 1:
            parts.append(f'<p class="nofig">Only one {esc(kind)} experiment in the database '
                         f'(<a href="{esc(first.page)}">{esc(first.name)}</a>): nothing to '
                         "overlay; its own page has its curve.</p>")
        elif len(drawable) < 2:
            parts.append(f'<p class="nofig">Fewer than two {esc(kind)} experiments have stored '
                         "generations yet: nothing to overlay.</p>")
        else:
            chunks = _chunks(drawable)
            for k, chunk in enumerate(chunks):
                part = f" ({k + 1} of {len(chunks)})" if len(chunks) > 1 else ""
                series, data = [], []
                for e in chunk:
                    c = e.curve
                    many = max(c["n"]) > 1
                    series.append({"label": e.name, "x": c["generation"], "y": c["median"],
                                   **({"band": {"lo": c["q25"], "hi": c["q75"]}}
                                      if many else {})})
                    data += [[e.name, g, n, m, a, b] for g, n, m, a, b in zip(
                        c["generation"], c["n"], c["median"], c["q25"], c["q75"])]
                parts.append(w.chart(
                    f"compare-{_group_anchor(first)}-{k + 1}", series,
                    f"{kind}: median best fitness{part}", "generation",
                    f"fitness ({better_text(maximize)})",
                    "Median best fitness over each experiment's runs by generation, with its "
                    "interquartile band (none for an experiment of one run).",
                    "No finite fitness values to draw.",
                    data=(["experiment", "generation", "runs", "median best", "q25 best",
                           "q75 best"], data), width=1000, height=420, legend_width=300))
        settings = [_settings(e.cfg) for e in members]
        keys = sorted({k for s in settings for k in s})
        differ = [k for k in keys if len({s.get(k) for s in settings}) > 1]
        rows, csv_rows = [], []
        for e, s in zip(members, settings):
            diff = ", ".join(f"{k}={s.get(k, '–')}" for k in differ) or "–"
            rows.append([f'<a href="{esc(e.page)}">{esc(e.name)}</a>', f"{e.done}/{len(e.runs)}",
                         esc(_iqr_text(e.final)),
                         esc(fmt(None if e.best is None else e.best["best_fitness"])),
                         esc(f"{e.successes}/{e.done}"),
                         esc(_short(diff, 160))])
            csv_rows.append([e.name, e.done, len(e.runs), e.final.get("median"),
                             e.final.get("q25"), e.final.get("q75"),
                             None if e.best is None else _num(e.best["best_fitness"]),
                             e.successes, diff])
        parts.append(_table_with_csv_headers(
            w, f"compare-{_group_anchor(first)}",
            ["experiment", "runs done", "final best, median [IQR]", "best run's fitness",
             "runs that succeeded", "settings that differ"], rows,
            ["experiment", "runs done", "runs", "final best median", "final best q25",
             "final best q75", "best run's fitness", "successes", "settings that differ"],
            csv_rows))
    return "".join(parts)

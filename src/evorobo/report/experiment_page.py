"""An experiment's page (exp-<slug>.html): summary, curves, elites, replay, provenance."""

from __future__ import annotations

import json
import math

from evorobo.report import blocks, curves, strategy_info
from evorobo.report.html import better_text, esc, fmt, robot_title
from evorobo.report.page_parts import (
    ExperimentView,
    Writer,
    _group_anchor,
    _iqr_text,
    _missing,
    _num,
    _short,
    _table_with_csv_headers,
    replay_html,
)

MAX_RUN_CURVES = 30  # single-run lines drawn under the median on an experiment page
MAX_ELITE_ROWS = 60


def _best_run(runs, maximize):
    done = runs[runs["best_genome"].notna() & runs["best_fitness"].notna()]
    if not len(done) or maximize is None:  # an unknown direction: no run is called best
        return None
    col = done["best_fitness"].astype(float)
    return done.loc[col.idxmin() if maximize is False else col.idxmax()]


def _direction_note(e: ExperimentView) -> str:
    if e.maximize is None:
        return ("Fitness direction unknown: the database does not record it (written before "
                "evorobo stored it) and the task could not be loaded here, so no run is called "
                "the best.")
    where = ("set by <code>evolution.maximize</code>"
             if e.cfg.get("evolution", {}).get("maximize") is not None
             else f"the {esc(e.kind)} task's own direction")
    return f"Fitness: <b>{better_text(e.maximize)}</b> ({where})."


def _fitness_label(e: ExperimentView) -> str:
    return f"fitness ({better_text(e.maximize)})"


def _experiment_body(e: ExperimentView, w: Writer, notes: list[str]) -> str:
    from evorobo.report.strategy_pages import strategy_part

    cfg = e.cfg
    part = strategy_part(e, w, notes)
    parts = [f'<p class="lead">Task <b>{esc(e.kind)}</b>, genome '
             f'<b>{esc(cfg["genome"].get("kind"))}</b>, strategy '
             f"<b>{esc(strategy_info.label(cfg))}</b>, {len(e.runs)} "
             f'run{"s" if len(e.runs) != 1 else ""}, seed '
             f'{esc(cfg["experiment"].get("seed"))}. '
             f'{esc(cfg["experiment"].get("description", ""))}</p>',
             f"<p>{_direction_note(e)} Runs done: {e.done} of {len(e.runs)}"
             + (f"; best run: run {esc(e.best['index'])} with best fitness "
                f"{esc(fmt(e.best['best_fitness']))}"
                if e.best is not None and strategy_info.best_is_fitness(cfg) else "")
             + (f"; {_success_text(e)}" if e.success_test is not None else "") + ".</p>",
             _headline_table(e, w), part["top"]]
    axis = "evaluations" if strategy_info.population_varies(cfg) else "generations"
    parts.append(f"<h2>Fitness over {axis}</h2>" + _experiment_chart(e, w, axis))
    parts.append(part["after"])
    parts.append(f'<p class="note"><a href="compare.html#{_group_anchor(e)}">Compare with the '
                 f"other {esc(e.kind)} experiments</a>.</p>")
    parts.append(_runs_part(e, w))
    parts.append(part["elites"] if part["elites"] is not None else _final_elites(e, w))
    # replay of the best run
    if e.best is not None:
        try:
            rep = blocks.replay(cfg, json.loads(e.best["best_genome"]))
        except Exception as exc:  # a replay is a view: its failure must not stop the report
            rep = None
            notes.append(f"experiment {e.name}: no replay ({type(exc).__name__}: {exc})")
        if rep is not None:
            rep["title"] = robot_title(e.name, e.best["index"], e.best["best_fitness"],
                                       e.maximize)
            e.replay = rep
            parts.append("<h2>Replay of the best run</h2>" + replay_html(f"r{e.slug}", rep))
    parts.append(_reproduce_part(e, w))
    parts.append("<h2>Config</h2><pre class=\"config\">"
                 f"{esc(json.dumps(cfg, indent=2, sort_keys=True))}</pre>")
    return "".join(parts)


def _success_text(e: ExperimentView) -> str:
    if not e.success_test:
        return "the task has no success test"
    return f"runs that succeeded: {e.successes} of {e.done}"


def _headline_table(e: ExperimentView, w: Writer) -> str:
    """The strategy's headline numbers over the finished runs (its class's `headlines`)."""
    rows = e.headline or []
    n = max((r["n"] for r in rows), default=0)
    if not n:
        return ""
    html_rows = [[esc(r["label"]), esc(_iqr_text(r)),
                  "–" if r["best_run"] is None else f"run {esc(r['best_run'])}: "
                  f"{esc(fmt(r['best']))}"] for r in rows]
    csv_rows = [[r["label"], r["n"], r["median"], r["q25"], r["q75"], r["best_run"], r["best"]]
                for r in rows]
    return (f'<p class="note">Over the {n} finished run{"s" if n != 1 else ""}: the median '
            "and, in brackets, the 25th and 75th percentiles.</p>"
            + _table_with_csv_headers(w, f"{e.slug}-headline",
                                      ["measure", "median [25th, 75th percentile]", "best run"],
                                      html_rows, ["measure", "runs", "median", "q25", "q75",
                                                  "best run", "best run's value"], csv_rows)
            .replace('<table class="data">', '<table class="data headline">', 1))


def _stop_reason(e: ExperimentView, r) -> str | None:
    """Why a run ended before its last generation, where a stop recorded it in the run's
    checkpoint (`evolve.stops`: evaluations, time, stagnation or a callback); None otherwise."""
    why = e.stop_reasons.get(int(r["index"]))
    return None if why is None else ("a callback" if why == "callback" else f"evolution.{why}")


def _runs_part(e: ExperimentView, w: Writer) -> str:
    reasons = [_stop_reason(e, r) for _, r in e.runs.iterrows()]
    show_reason = any(x is not None for x in reasons)
    show_success = e.success_test is not False
    rows, csv_rows = [], []
    for (_, r), why in zip(e.runs.iterrows(), reasons):
        fs = r["first_success_generation"]
        fs = None if fs is None or (isinstance(fs, float) and math.isnan(fs)) else int(fs)
        rows.append([r["index"], r["status"], *([why or "–"] if show_reason else []),
                     fmt(r["best_fitness"]), *(["–" if fs is None else fs] if show_success
                                               else []),
                     r["generations_run"], f"{r['evaluations']:,}", fmt(r["seconds"], 3),
                     _short(r["best_text"])])
        csv_rows.append([r["index"], r["status"], *([why] if show_reason else []),
                         _num(r["best_fitness"]), *([fs] if show_success else []),
                         r["generations_run"], r["evaluations"], _num(r["seconds"]),
                         "" if _missing(r["best_text"]) else r["best_text"]])
    headers = ["run", "status", *(["stopped by"] if show_reason else []), "best fitness",
               *(["first success"] if show_success else []), "generations", "evaluations",
               "seconds", "best genome"]
    notes_runs = []
    if e.non_finite:
        rule = ("stopped the run" if e.cfg.get("evolution", {}).get("non_finite") == "error"
                else "counted as the worst fitness and stored as missing")
        notes_runs.append(f"{e.non_finite:,} NaN or infinite scores ({rule}; "
                          f"<code>evolution.non_finite</code>).")
    if e.stopped:  # evorobo.evolve.stops: the reason each such run ended
        said = ", ".join(f"{n} by a callback" if why == "callback" else
                         f"{n} by <code>evolution.{why}</code>" for why, n in e.stopped.items())
        timed = (" (a wall-time limit: those results depend on the machine)"
                 if "max_seconds" in e.stopped else "")
        notes_runs.append(f"Runs ended before their last generation: {said}{timed}.")
    numba = _numba_seconds(e)
    if numba:
        notes_runs.append(f"Seconds are compute time without Numba's compilation ({fmt(numba)} "
                          "s in all, reported apart).")
    return ("<h2>Runs</h2>" + "".join(f'<p class="note">{t}</p>' for t in notes_runs)
            + w.table(f"{e.slug}-runs", headers, rows, csv_rows))


def _final_elites(e: ExperimentView, w: Writer) -> str:
    top = e.elites[e.elites["kind"] == "top"]
    erows = [[x["run"], x["rank"], fmt(x["fitness"]), _short(x["text"], 200)]
             for _, x in top.head(MAX_ELITE_ROWS).iterrows()]
    ecsv = [[x["run"], x["rank"], _num(x["fitness"]), "" if _missing(x["text"]) else x["text"]]
            for _, x in top.iterrows()]
    out = ["<h2>Final elites</h2>"]
    if not erows:
        return out[0] + ("<p>None stored yet (a run stores its final elites when it "
                         "finishes).</p>")
    if len(top) > MAX_ELITE_ROWS:
        out.append(f'<p class="note">The first {MAX_ELITE_ROWS} of {len(top)} shown; the '
                   "CSV has them all.</p>")
    out.append(w.table(f"{e.slug}-elites", ["run", "rank", "fitness", "genome"], erows, ecsv))
    return "".join(out)


def _numba_seconds(e: ExperimentView) -> float:
    rows = e.provenance
    if rows is None or len(rows) == 0:
        return 0.0
    return float(sum(float(d.get("numba_seconds", 0) or 0) for d in rows["data"]
                     if isinstance(d, dict)))


PROVENANCE_ROWS = (("evorobo version", "evorobo"), ("git commit", "git_commit"),
                   ("Python", "python"), ("numpy", "numpy"), ("numba", "numba"),
                   ("scipy", "scipy"), ("pandas", "pandas"), ("mujoco", "mujoco"),
                   ("platform", "platform"), ("command line", "command"))


def _reproduce_part(e: ExperimentView, w: Writer) -> str:
    """The software and command that created the experiment, its config hash, and a warning
    when a later command resumed it with other software (from `Store.provenance()`)."""
    from evorobo.runs.provenance import describe, describe_code, same_software

    head = "<h2>Reproduce</h2>"
    digest = e.cfg_hash or "–"
    rows = e.provenance
    if rows is None or len(rows) == 0:
        return (head + "<p>No record of the software that made this experiment (a database "
                "written before evorobo recorded it). Config hash: "
                f"<code>{esc(digest)}</code>.</p>")
    data = rows["data"].tolist()
    events = rows["event"].tolist()
    created = next((d for d, ev in zip(data, events) if ev == "created"), data[0])
    table_rows = [[label, "–" if created.get(key) is None else str(created.get(key))]
                  for label, key in PROVENANCE_ROWS]
    table_rows.append(["config hash", digest])
    if "code" in created:  # the user's own task code (built-in tasks: the version above)
        table_rows.append(["task code", describe_code(created.get("code"))])
    other = [d for d in data if not same_software(created, d)]
    changed = [c for d in data for c in d.get("changed_code") or []]
    parts = [head, "<p>The software and command that created this experiment; the same "
                   "versions, this command and the config below give the same runs.</p>",
             w.table(f"{e.slug}-reproduce", ["what", "value"], table_rows)]
    if other:
        parts.append(f'<p class="warning">Warning: resumed with other software: '
                     f"{esc(', '.join(dict.fromkeys(describe(d) for d in other)))} "
                     f"(created with {esc(describe(created))}).</p>")
    if changed:
        parts.append('<p class="warning">Warning: resumed with other task code '
                     "(--allow-changed-code): its runs do not all measure the same function: "
                     f"{esc('; '.join(dict.fromkeys(changed)))}.</p>")
    if len(data) > 1:
        parts.append(f'<p class="note">{len(data)} commands created or resumed it; '
                     "<code>evorobo status --json</code> lists them.</p>")
    return "".join(parts)


def curves_of(e: ExperimentView, axis: str) -> tuple:
    """(best in generation, best so far, population mean) summaries of `e` against `axis`
    ("generations" or "evaluations"); None where there is nothing."""
    if axis == "generations":
        return e.curve, e.so_far, e.mean_curve
    return (curves.by_evaluations(e.gens, e.runs, "best", False, e.maximize),
            curves.by_evaluations(e.gens, e.runs, "best", True, e.maximize),
            curves.by_evaluations(e.gens, e.runs, "mean", False, e.maximize))


def _experiment_chart(e: ExperimentView, w: Writer, axis: str = "generations") -> str:
    c, so_far, mean = curves_of(e, axis)
    if c is None:
        why = ("No generation has been stored yet: no run has finished a segment."
               if len(e.gens) == 0 else "No generation has a finite best fitness to draw.")
        return f'<p class="nofig">{esc(why)}</p>'
    x = c["x"]
    unit = axis[:-1]  # generation, evaluation: the x axis
    series = []
    runs = sorted(c["runs"])
    nruns = max(c["n"])
    many = nruns > 1
    same = so_far is None or so_far["median"] == c["median"]
    if many:
        for k, run in enumerate(runs[:MAX_RUN_CURVES]):
            series.append({"label": "single runs", "x": x, "y": c["runs"][run], "thin": True,
                           "legend": k == 0})
    word = "median best" if many else "best"
    series.append({"label": f"{word} (= best so far)" if same
                   else f"{word} in generation", "x": x, "y": c["median"], "color": "#1f5fa8",
                   **({"band": {"lo": c["q25"], "hi": c["q75"]}} if many else {})})
    if not same:
        series.append({"label": f"{word} so far", "x": so_far["x"], "y": so_far["median"],
                       "color": "#e8601c"})
    if mean is not None:
        series.append({"label": "median of population mean" if many else "population mean",
                       "x": mean["x"], "y": mean["median"], "dash": True, "color": "#444"})
    where = "by generation" if axis == "generations" else (
        "against the evaluations done (the population changes between restarts)")
    so_far_text = (f"; the {word} so far is the same line, value for value" if same else
                   "; orange: the best so far (the best any generation up to there reached)"
                   + (", its median over runs" if many else ""))
    if many:
        first = f" (the first {MAX_RUN_CURVES})" if len(runs) > MAX_RUN_CURVES else ""
        caption = (f"Best fitness in the population {where}: median over {nruns} runs "
                   f"(blue line) with the interquartile range, 25th to 75th percentile (band)"
                   f"{so_far_text}; thin grey lines: single runs{first};"
                   " dashed: median over runs of the population's mean fitness. A finished run "
                   "that stopped early keeps its last value.")
    else:
        caption = (f"Best fitness in the population {where}, one run (no spread to show)"
                   f"{so_far_text}; dashed: the population's mean fitness.")
    sf = so_far or {"median": [None] * len(x), "q25": [None] * len(x), "q75": [None] * len(x)}
    data = ([unit, "runs", "median best", "q25 best", "q75 best", "median best so far",
             "q25 best so far", "q75 best so far"],
            [list(row) for row in zip(x, c["n"], c["median"], c["q25"], c["q75"],
                                      sf["median"], sf["q25"], sf["q75"])])
    return w.chart(f"{e.slug}-fitness", series, f"{e.name}: best fitness", axis[:-1] if
                   axis == "generations" else axis,
                   _fitness_label(e), caption, "No finite fitness values to draw.", data=data,
                   width=800, height=360, legend_width=220)

"""The report's pages, written into a staging folder by `site.build`.

Pages: index.html (what the database holds: one's own experiments first, then the built-in
studies that are there), study-<slug>.html, exp-<slug>.html (one per experiment; the slug comes
from the experiment's name, unique and safe), compare.html (experiments of the same task
overlaid). Every table has a CSV beside it (tables/), every chart its SVG and its data as CSV
(figures/). A chart without data is not drawn: a sentence says why instead.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from evorobo.report import sections as blocks
from evorobo.report.curves import final_best, summarise
from evorobo.report.html import (
    better_text,
    csv_text,
    esc,
    fmt,
    json_script,
    page,
    plain,
    robot_title,
    slug,
    table,
    unique_slugs,
)
from evorobo.report.svg import line_chart

MAX_RUN_CURVES = 30  # single-run lines drawn under the median on an experiment page
MAX_ELITE_ROWS = 60
PER_COMPARISON = 8  # experiments overlaid in one comparison chart
GALLERY = 4  # robots on the index


@dataclass
class Exp:
    name: str
    cfg: dict
    runs: object
    gens: object
    elites: object
    slug: str
    study: object = None
    maximize: bool | None = None
    curve: dict | None = None
    mean_curve: dict | None = None
    final: dict = field(default_factory=dict)
    best: object = None  # the best run's row
    replay: dict | None = None
    provenance: object = None  # the store's provenance rows of this experiment
    cfg_hash: str | None = None
    non_finite: int = 0  # NaN or infinite scores over its runs
    metrics: object = None  # a strategy's numbers per generation (CMA-ES, MAP-Elites, NSGA-II)
    archive: object = None
    front: object = None
    layouts: object = None

    @property
    def page(self) -> str:
        return f"exp-{self.slug}.html"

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

    def table(self, base: str, headers, rows, csv_rows=None, cls: str = "data",
              raw: bool = False) -> str:
        """An HTML table and its CSV (`csv_rows`: the values for the file, default the cells
        as shown, tags dropped)."""
        if csv_rows is None:
            csv_rows = [[plain(c) for c in r] for r in rows] if raw else rows
        name = self._name("tables", base, "csv")
        (self.stage / name).write_text(csv_text(list(headers), csv_rows))
        return table(list(headers), rows, cls, raw, csv_href=name)

    def chart(self, base: str, series, title: str, xlabel: str, ylabel: str, caption: str,
              empty: str, data=None, **kw) -> str:
        """A chart (SVG file, shown as an image) with its caption and links, or the sentence
        `empty` when there is nothing to draw."""
        svg = line_chart(series, title, xlabel, ylabel, **kw)
        if svg is None:
            return f'<p class="nofig">{esc(empty)}</p>'
        name = self._name("figures", "chart-" + base, "svg")
        (self.stage / name).write_text(svg)
        links = [f'<a href="{esc(name)}" download>SVG</a>']
        if data is not None:
            dname = self._name("figures", "chart-" + base + "-data", "csv")
            (self.stage / dname).write_text(csv_text(*data))
            links.append(f'<a href="{esc(dname)}" download>data (CSV)</a>')
        return (f'<figure><img class="fig chart" src="{esc(name)}" alt="{esc(title)}">'
                f"<figcaption>{esc(caption)} <span class=\"figlinks\">"
                f"{' · '.join(links)}</span></figcaption></figure>")


# -- the whole site -------------------------------------------------------------------------------


def write(db: Path, data: dict, stage: Path, notes: list[str], studies=()) -> list[str]:
    """Write every page into `stage`; returns the page names (index first). `studies`: the study
    pages to write (`evorobo.report.site.build`'s `pages`)."""
    w = Writer(stage)
    exps = _experiments(data)
    found = list(studies)
    groups = _group(data["experiments"], found)
    pages = []
    for e in exps:
        e.study = next((s for s, names in groups.items() if e.name in names), None)
        body = _experiment_body(e, w, notes)
        nav = [(f"study-{e.study.slug}.html", e.study.title)] if e.study else []
        nav.append(("compare.html", "compare experiments"))
        (stage / e.page).write_text(page(f"Experiment {e.name}", body, nav, scripts=True))
        pages.append(e.page)
    by_name = {e.name: e for e in exps}
    sections = []
    for study in found:
        names = groups.get(study, [])
        sec = _section(study, db, names, data, stage / "figures")
        notes.extend(f"{study.title}: {m}" for m in sec.get("errors", []))
        fname = f"study-{study.slug}.html"
        (stage / fname).write_text(page(study.title, _study_body(
            study, sec, [by_name[n] for n in names if n in by_name], w), scripts=True))
        pages.append(fname)
        sections.append((study, sec, fname, names))
    (stage / "compare.html").write_text(page("Experiments compared", _compare_body(exps, w),
                                             [("index.html", "index")]))
    pages.append("compare.html")
    (stage / "index.html").write_text(page("evorobo report", _index_body(
        db, sections, exps, notes, data, w), scripts=True))
    pages.insert(0, "index.html")
    pages += w.extra_pages
    return pages


def _group(exps, found: list) -> dict:
    """{study: [its experiment names]} by the studies' name prefixes (first match wins)."""
    out: dict = {}
    for name in exps["name"]:
        s = next((s for s in found if s.owns(name)), None)
        if s is not None:
            out.setdefault(s, []).append(name)
    return out


def _section(study, db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """The study's own section; if its analysis fails, the generic per-experiment table and why
    (a failing study costs only its own section)."""
    if not names:
        return {"tables": [], "errors": []}
    try:
        return study.module.report_section(db, names, data, figdir)
    except Exception as exc:
        return {"tables": [blocks.generic_table(names, data, "Per experiment")],
                "errors": [f"the study's analysis failed ({type(exc).__name__}: {exc}); "
                           "showing per-experiment statistics instead"]}


def _experiments(data: dict) -> list[Exp]:
    frame = data["experiments"]
    slugs = unique_slugs(list(frame["name"]))
    out = []
    for _, row in frame.iterrows():
        name, cfg = row["name"], row["config"]
        if not isinstance(cfg, dict):  # a config that is not JSON: named in the notes
            continue
        e = Exp(name=name, cfg=cfg, slug=slugs[name],
                runs=data["runs"][data["runs"]["experiment"] == name],
                gens=data["generations"][data["generations"]["experiment"] == name],
                elites=data["elites"][data["elites"]["experiment"] == name])
        e.cfg_hash = row.get("config_hash")
        for key in ("metrics", "archive", "front", "layouts"):
            t = data.get(key)
            if t is not None:
                setattr(e, key, t[t["experiment"] == name])
        e.non_finite = int((data.get("non_finite") or {}).get(name) or 0)
        prov = data.get("provenance")
        if prov is not None and len(prov):
            e.provenance = prov[prov["experiment"] == name]
        e.maximize = blocks.task_maximizes(cfg, row.get("maximize"))
        e.curve = summarise(e.gens, e.runs, "best")
        e.mean_curve = summarise(e.gens, e.runs, "mean")
        e.final = final_best(e.runs)
        e.best = _best_run(e.runs, e.maximize)
        out.append(e)
    return out


def _best_run(runs, maximize):
    done = runs[runs["best_genome"].notna() & runs["best_fitness"].notna()]
    if not len(done) or maximize is None:  # an unknown direction: no run is called best
        return None
    col = done["best_fitness"].astype(float)
    return done.loc[col.idxmin() if maximize is False else col.idxmax()]


def _direction_note(e: Exp) -> str:
    if e.maximize is None:
        return ("Fitness direction unknown: the database does not record it (written before "
                "evorobo stored it) and the task could not be loaded here, so no run is called "
                "the best.")
    where = ("set by <code>evolution.maximize</code>"
             if e.cfg.get("evolution", {}).get("maximize") is not None
             else f"the {esc(e.kind)} task's own direction")
    return f"Fitness: <b>{better_text(e.maximize)}</b> ({where})."


def _iqr_text(d: dict) -> str:
    if not d.get("n"):
        return "–"
    if d["n"] == 1:
        return fmt(d["median"])
    return f"{fmt(d['median'])} [{fmt(d['q25'])}, {fmt(d['q75'])}]"


def _fitness_label(e: Exp) -> str:
    return f"fitness ({better_text(e.maximize)})"


# -- experiment pages -----------------------------------------------------------------------------


def _experiment_body(e: Exp, w: Writer, notes: list[str]) -> str:
    cfg = e.cfg
    parts = [f'<p class="lead">Task <b>{esc(e.kind)}</b>, genome '
             f'<b>{esc(cfg["genome"].get("kind"))}</b>, {len(e.runs)} '
             f'run{"s" if len(e.runs) != 1 else ""}, seed '
             f'{esc(cfg["experiment"].get("seed"))}. '
             f'{esc(cfg["experiment"].get("description", ""))}</p>',
             f"<p>{_direction_note(e)} Runs done: {e.done} of {len(e.runs)}"
             + (f"; final best fitness of the finished runs, median [25th, 75th percentile]: "
                f"{esc(_iqr_text(e.final))}" if e.final.get("n") else "")
             + (f"; best run: run {esc(e.best['index'])} with {esc(fmt(e.best['best_fitness']))}"
                if e.best is not None else "") + ".</p>"]
    parts.append("<h2>Fitness over generations</h2>" + _experiment_chart(e, w))
    if e.metrics is not None:
        from evorobo.report.strategy_pages import section as strategy_section

        parts.append(strategy_section(e, w, notes, replay_html))
    parts.append(f'<p class="note"><a href="compare.html#{_group_anchor(e)}">Compare with the '
                 f"other {esc(e.kind)} experiments</a>.</p>")
    # runs
    rows, csv_rows = [], []
    for _, r in e.runs.iterrows():
        fs = r["first_success_generation"]
        fs = None if fs is None or (isinstance(fs, float) and math.isnan(fs)) else int(fs)
        rows.append([r["index"], r["status"], fmt(r["best_fitness"]),
                     "–" if fs is None else fs, r["generations_run"],
                     f"{r['evaluations']:,}", fmt(r["seconds"], 3), _short(r["best_text"])])
        csv_rows.append([r["index"], r["status"], _num(r["best_fitness"]), fs,
                         r["generations_run"], r["evaluations"], _num(r["seconds"]),
                         "" if _missing(r["best_text"]) else r["best_text"]])
    headers = ["run", "status", "best fitness", "first success", "generations", "evaluations",
               "seconds", "best genome"]
    notes_runs = []
    if e.non_finite:
        rule = ("stopped the run" if e.cfg.get("evolution", {}).get("non_finite") == "error"
                else "counted as the worst fitness and stored as missing")
        notes_runs.append(f"{e.non_finite:,} NaN or infinite scores ({rule}; "
                          f"<code>evolution.non_finite</code>).")
    numba = _numba_seconds(e)
    if numba:
        notes_runs.append(f"Seconds are compute time without Numba's compilation ({fmt(numba)} "
                          "s in all, reported apart).")
    parts.append("<h2>Runs</h2>" + "".join(f'<p class="note">{t}</p>' for t in notes_runs)
                 + w.table(f"{e.slug}-runs", headers, rows, csv_rows))
    # final elites
    top = e.elites[e.elites["kind"] == "top"]
    erows = [[x["run"], x["rank"], fmt(x["fitness"]), _short(x["text"], 200)]
             for _, x in top.head(MAX_ELITE_ROWS).iterrows()]
    ecsv = [[x["run"], x["rank"], _num(x["fitness"]), "" if _missing(x["text"]) else x["text"]]
            for _, x in top.iterrows()]
    parts.append("<h2>Final elites</h2>")
    if erows:
        if len(top) > MAX_ELITE_ROWS:
            parts.append(f'<p class="note">The first {MAX_ELITE_ROWS} of {len(top)} shown; the '
                         "CSV has them all.</p>")
        parts.append(w.table(f"{e.slug}-elites", ["run", "rank", "fitness", "genome"], erows,
                             ecsv))
    else:
        parts.append("<p>None stored yet (a run stores its final elites when it finishes).</p>")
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
    parts.append(_reproduce_section(e, w))
    parts.append("<h2>Config</h2><pre class=\"config\">"
                 f"{esc(json.dumps(cfg, indent=2, sort_keys=True))}</pre>")
    return "".join(parts)


def _numba_seconds(e: Exp) -> float:
    rows = e.provenance
    if rows is None or len(rows) == 0:
        return 0.0
    return float(sum(float(d.get("numba_seconds", 0) or 0) for d in rows["data"]
                     if isinstance(d, dict)))


PROVENANCE_ROWS = (("evorobo version", "evorobo"), ("git commit", "git_commit"),
                   ("Python", "python"), ("numpy", "numpy"), ("numba", "numba"),
                   ("scipy", "scipy"), ("pandas", "pandas"), ("mujoco", "mujoco"),
                   ("platform", "platform"), ("command line", "command"))


def _reproduce_section(e: Exp, w: Writer) -> str:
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


def _experiment_chart(e: Exp, w: Writer) -> str:
    c = e.curve
    if c is None:
        why = ("No generation has been stored yet: no run has finished a segment."
               if len(e.gens) == 0 else "No generation has a finite best fitness to draw.")
        return f'<p class="nofig">{esc(why)}</p>'
    x = c["generation"]
    series = []
    runs = sorted(c["runs"])
    nruns = max(c["n"])
    many = nruns > 1
    if many:
        for k, run in enumerate(runs[:MAX_RUN_CURVES]):
            series.append({"label": "single runs", "x": x, "y": c["runs"][run], "thin": True,
                           "legend": k == 0})
    series.append({"label": "median best, band: quartiles" if many else "best", "x": x,
                   "y": c["median"], "color": "#1f5fa8",
                   **({"band": {"lo": c["q25"], "hi": c["q75"]}} if many else {})})
    if e.mean_curve is not None:
        series.append({"label": "median of population mean" if many else "population mean",
                       "x": e.mean_curve["generation"], "y": e.mean_curve["median"],
                       "dash": True, "color": "#444"})
    if many:
        first = f" (the first {MAX_RUN_CURVES})" if len(runs) > MAX_RUN_CURVES else ""
        caption = (f"Best fitness in the population by generation: median over {nruns} runs "
                   "(line) with the interquartile range, 25th to 75th percentile (band); thin "
                   f"grey lines: single runs{first}; dashed: median over runs of the "
                   "population's mean fitness. A finished run that stopped early keeps its "
                   "last value.")
    else:
        caption = ("Best fitness in the population by generation, one run (no spread to show);"
                   " dashed: the population's mean fitness.")
    data = (["generation", "runs", "median best", "q25 best", "q75 best"],
            [[g, n, m, a, b] for g, n, m, a, b in zip(x, c["n"], c["median"], c["q25"],
                                                     c["q75"])])
    return w.chart(f"{e.slug}-fitness", series, f"{e.name}: best fitness", "generation",
                   _fitness_label(e), caption, "No finite fitness values to draw.", data=data,
                   width=800, height=360, legend_width=220)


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


# -- study pages ----------------------------------------------------------------------------------


def _headline(sec: dict, w: Writer, base: str) -> str:
    out = []
    for t in sec.get("tables", []):
        out.append(f"<h3>{esc(t['title'])}</h3>"
                   + w.table(f"{base}-{t['title']}", t["headers"], t["rows"], cls="headline"))
        if t.get("note"):
            out.append(f'<p class="note">{esc(t["note"])}</p>')
    return "".join(out)


def _study_body(study, sec, exps: list[Exp], w: Writer) -> str:
    parts = [f'<p class="lead">{esc(study.summary)}</p>']
    if sec.get("errors"):
        parts.append('<div class="problems"><b>Problems:</b><ul>' + "".join(
            f"<li>{esc(m)}</li>" for m in sec["errors"]) + "</ul></div>")
    if not exps:
        parts.append(f'<p class="missing">No experiments of this study in the database. Run '
                     f'<code>{esc(study.command)}</code> (or <code>evorobo reproduce</code>).</p>')
    parts.append(_headline(sec, w, f"study-{study.slug}"))
    for line in sec.get("findings", []):
        parts.append(f"<p>{esc(line)}</p>")
    for fig in sec.get("figures", []):
        if not fig.get("file"):  # a figure the study could not fill: the sentence why
            parts.append(f'<p class="nofig">{esc(fig["caption"])}</p>')
            continue
        parts.append(f'<figure><img class="fig" src="figures/{esc(fig["file"])}" '
                     f'alt="{esc(fig["caption"])}"><figcaption>{esc(fig["caption"])}'
                     "</figcaption></figure>")
    for k, rep in enumerate(sec.get("replays", [])):
        parts.append(replay_html(f"s{study.slug}{k}", rep))
    if exps:
        parts.append("<h2>Experiments</h2>" + _experiments_table(exps, w, f"study-{study.slug}"
                                                                 "-experiments"))
    return "".join(parts)


def _experiments_table(exps: list[Exp], w: Writer, base: str, study_col: bool = False) -> str:
    headers = ["experiment"] + (["study"] if study_col else []) + [
        "task", "genome", "runs done", "fitness direction", "best run's fitness",
        "final best, median [IQR]", "runs that succeeded"]
    rows, csv_rows = [], []
    for e in exps:
        study = [esc(e.study.title.split(":")[0] if e.study else "—")] if study_col else []
        succ = f"{e.successes}/{e.done}"
        best = None if e.best is None else e.best["best_fitness"]
        rows.append([f'<a href="{esc(e.page)}">{esc(e.name)}</a>'] + study + [
            esc(e.kind), esc(e.cfg["genome"].get("kind")), f"{e.done}/{len(e.runs)}",
            esc(better_text(e.maximize)), esc(fmt(best)), esc(_iqr_text(e.final)), esc(succ)])
        csv_rows.append([e.name] + ([plain(study[0])] if study_col else []) + [
            e.kind, e.cfg["genome"].get("kind"), e.done, better_text(e.maximize), _num(best),
            e.final.get("median"), e.final.get("q25"), e.final.get("q75"),
            e.successes, len(e.runs)])
    csv_headers = [h for h in headers if h not in ("final best, median [IQR]",
                                                  "runs that succeeded")]
    csv_headers += ["final best median", "final best q25", "final best q75", "successes",
                    "runs"]
    return _table_with_csv_headers(w, base, headers, rows, csv_headers, csv_rows)


def _table_with_csv_headers(w: Writer, base, headers, rows, csv_headers, csv_rows) -> str:
    name = w._name("tables", base, "csv")
    (w.stage / name).write_text(csv_text(csv_headers, csv_rows))
    return table(headers, rows, raw=True, csv_href=name)


# -- comparison -----------------------------------------------------------------------------------


def _group_key(e: Exp) -> tuple[str, bool | None]:
    return (e.kind, e.maximize)


def _group_anchor(e: Exp) -> str:
    d = {True: "max", False: "min"}.get(e.maximize, "unknown")
    return f"task-{slug(e.kind) or 'task'}-{d}"


def _settings(cfg: dict) -> dict:
    out = {}
    for sec in ("task", "genome", "evolution"):
        for k, v in (cfg.get(sec) or {}).items():
            out[f"{sec}.{k}"] = json.dumps(v, sort_keys=True)
    return out


def _chunks(exps: list[Exp]) -> list[list[Exp]]:
    """At most PER_COMPARISON experiments a chart; experiments with the same task settings
    (adjacent in `exps`) stay in one chart where they fit."""
    runs: list[list[Exp]] = []
    for e in exps:
        if runs and runs[-1][0].cfg.get("task") == e.cfg.get("task"):
            runs[-1].append(e)
        else:
            runs.append([e])
    out: list[list[Exp]] = []
    for same in runs:  # greedy: a block joins the current chart when it fits whole
        for k in range(0, len(same), PER_COMPARISON):
            part = same[k:k + PER_COMPARISON]
            if out and len(out[-1]) + len(part) <= PER_COMPARISON:
                out[-1].extend(part)
            else:
                out.append(list(part))
    return out


def _compare_body(exps: list[Exp], w: Writer) -> str:
    if not exps:
        return '<p class="nofig">The database holds no experiments: nothing to compare.</p>'
    parts = ['<p class="lead">Experiments of the same task overlaid: for each, the median over '
             "its runs of the best fitness by generation (line) and the interquartile range "
             "(band). Fitness values compare only where the task's settings agree: the table "
             "lists the settings in which the experiments of a task differ.</p>"]
    groups: dict[tuple, list[Exp]] = {}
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


# -- index ----------------------------------------------------------------------------------------


def _index_body(db, sections, exps: list[Exp], notes, data, w: Writer) -> str:
    runs = data["runs"]
    own = [e for e in exps if e.study is None]
    studied = [e for e in exps if e.study is not None]
    parts = []
    if not exps:
        parts.append('<p class="lead">This database holds no experiments yet. Run your own '
                     "with <code>evorobo run CONFIG.toml</code> (see <code>examples/</code>), or "
                     "the three built-in studies with <code>evorobo reproduce --quick</code>, "
                     "then write this report again.</p>")
    elif own:
        parts.append(f'<p class="lead">{len(own)} experiment{"s" if len(own) != 1 else ""} of '
                     "your own" + (f" and {len(studied)} of the built-in studies"
                                   if studied else "")
                     + ": each has its own page (fitness over generations as median and "
                     "quartiles over runs, runs, final elites, a replay of the best robot, the "
                     'config); <a href="compare.html">compare</a> overlays the experiments of '
                     "a task. Every table has a CSV beside it.</p>")
    else:
        parts.append('<p class="lead">Studies from <i>Frontiers in Evolutionary Robotics</i> '
                     "(2008) reproduced with evorobo: each study's headline table puts our "
                     "numbers (with 95 % intervals) beside the values the source reports; the "
                     "study pages add figures and replays of the best robots, every experiment "
                     'has its own page, and <a href="compare.html">compare</a> overlays the '
                     "experiments of a task.</p>")
    parts.append(f'<p class="note">Database <code>{esc(db)}</code>: {len(exps)} experiments, '
                 f'{int((runs["status"] == "done").sum())} of {len(runs)} runs done, '
                 f'{fmt(float(runs["seconds"].sum()), 3)} s of computing. Generated '
                 f'{esc(time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))}.</p>')
    gallery = [e.replay for e in own if e.replay is not None][:GALLERY]
    for _, sec, _, _ in sections:
        if sec.get("replays") and len(gallery) < GALLERY:
            gallery.append(sec["replays"][0])
    if gallery:
        players = [replay_html(f"g{k}", rep, 320, 240, autoplay=True, trial_score=False)
                   for k, rep in enumerate(gallery)]
        parts.append('<div class="gallery">' + "".join(players) + "</div>"
                     '<p class="note">The best robot of each experiment shown, with its run\'s '
                     "best fitness as stored.</p>")
    if notes:
        parts.append('<div class="problems"><b>Notes and problems:</b><ul>' + "".join(
            f"<li>{esc(n)}</li>" for n in notes) + "</ul></div>")
    if own:
        parts.append("<h2>Your experiments</h2>" + _experiments_table(own, w, "index-own"))
    present = [(s, sec, f, n) for s, sec, f, n in sections if n]
    absent = [s for s, _, _, n in sections if not n]
    if present:
        if own:
            parts.append("<h2>Built-in studies</h2>")
        if any("quick" in e.name for e in studied):
            parts.append('<p class="missing">Quick presets: a few small runs per set-up, so the '
                         "intervals are wide and the values are not yet comparable with the "
                         "source's full-size runs (run <code>evorobo reproduce</code> without "
                         "<code>--quick</code> for those).</p>")
    for study, sec, fname, names in present:
        parts.append(f'<section class="study"><h2><a href="{fname}">{esc(study.title)}</a> '
                     f'<small>({len(names)} experiment{"s" if len(names) != 1 else ""})'
                     f"</small></h2><p>{esc(study.summary)}</p>")
        parts.append(_headline(sec, w, f"index-{study.slug}")
                     or '<p class="missing">The study\'s analysis gave no table.</p>')
        parts.append("</section>")
    if absent and exps:
        parts.append('<p class="note">Built-in studies not in this database: ' + "; ".join(
            f'<a href="study-{s.slug}.html">{esc(s.title.split(":")[0])}</a> '
            f"(<code>{esc(s.command)}</code>)" for s in absent) + ".</p>")
    elif absent:
        parts.append('<p class="note">The built-in studies: ' + "; ".join(
            f'<a href="study-{s.slug}.html">{esc(s.title)}</a>' for s in absent) + ".</p>")
    if studied:
        parts.append("<h2>All experiments</h2>"
                     + _experiments_table(exps, w, "index-all", study_col=True))
    return "".join(parts)

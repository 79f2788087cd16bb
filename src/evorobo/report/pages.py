"""The report's pages, written into a staging folder by `site.build`.

Pages: index.html (what the database holds: one's own experiments first, then the built-in
studies that are there), study-<slug>.html, exp-<slug>.html (one per experiment; the slug comes
from the experiment's name, unique and safe), compare.html (experiments of the same task
overlaid). Every table has a CSV beside it (tables/), every chart its SVG and its data as CSV
(figures/). A chart without data is not drawn: a sentence says why instead.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Iterable

from evorobo.report import blocks, strategy_info
from evorobo.report.compare_page import _compare_body
from evorobo.report.curves import final_best, summarise
from evorobo.report.experiment_page import _best_run, _experiment_body
from evorobo.report.html import better_text, esc, fmt, page, plain, unique_slugs
from evorobo.report.page_parts import (  # noqa: F401  (ExperimentView: the pages' public names)
    ExperimentView,
    Writer,
    _iqr_text,
    _num,
    _table_with_csv_headers,
    replay_html,
    success_cell,
)

GALLERY = 4  # robots on the index


# -- the whole site -------------------------------------------------------------------------------


def write(db: Path, data: dict, stage: Path, notes: list[str],
          studies: Iterable[Any] = ()) -> list[str]:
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
        extra = ("archive.js",) if 'class="archive-viewer"' in body else ()
        (stage / e.page).write_text(page(f"Experiment {e.name}", body, nav, scripts=True,
                                         extra=extra))
        pages.append(e.page)
    by_name = {e.name: e for e in exps}
    shown = []  # (study, its page content, file, experiment names)
    for study in found:
        names = groups.get(study, [])
        if not names:  # no page for a study with no experiment here: the index names it
            shown.append((study, {}, None, names))
            continue
        sec = _study_content(study, db, names, data, stage / "figures")
        notes.extend(f"{study.title}: {m}" for m in sec.get("errors", []))
        fname = f"study-{study.slug}.html"
        (stage / fname).write_text(page(study.title, _study_body(
            study, sec, [by_name[n] for n in names if n in by_name], w), scripts=True))
        pages.append(fname)
        shown.append((study, sec, fname, names))
    (stage / "compare.html").write_text(page("Experiments compared", _compare_body(exps, w),
                                             [("index.html", "index")]))
    pages.append("compare.html")
    (stage / "index.html").write_text(page("evorobo report", _index_body(
        db, shown, exps, notes, data, w), scripts=True))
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


def _study_content(study, db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """The study's own page content; if its analysis fails, the generic per-experiment table and
    why (a failing study costs only its own page)."""
    try:
        return study.report_page(db, names, data, figdir)
    except Exception as exc:
        return {"tables": [blocks.generic_table(names, data, "Per experiment")],
                "errors": [f"the study's analysis failed ({type(exc).__name__}: {exc}); "
                           "showing per-experiment statistics instead"]}


def _experiments(data: dict) -> list[ExperimentView]:
    frame = data["experiments"]
    slugs = unique_slugs(list(frame["name"]))
    out = []
    for _, row in frame.iterrows():
        name, cfg = row["name"], row["config"]
        if not isinstance(cfg, dict):  # a config that is not JSON: named in the notes
            continue
        e = ExperimentView(name=name, cfg=cfg, slug=slugs[name],
                runs=data["runs"][data["runs"]["experiment"] == name],
                gens=data["generations"][data["generations"]["experiment"] == name],
                elites=data["elites"][data["elites"]["experiment"] == name])
        e.cfg_hash = row.get("config_hash")
        for key in ("metrics", "archive", "front", "layouts"):
            t = data.get(key)
            if t is not None:
                setattr(e, key, t[t["experiment"] == name])
        e.non_finite = int((data.get("non_finite") or {}).get(name) or 0)
        e.stopped = (data.get("stopped") or {}).get(name) or {}
        e.stop_reasons = (data.get("stop_reasons") or {}).get(name) or {}
        prov = data.get("provenance")
        if prov is not None and len(prov):
            e.provenance = prov[prov["experiment"] == name]
        e.maximize = blocks.task_maximizes(cfg, row.get("maximize"))
        e.curve = summarise(e.gens, e.runs, "best")
        e.so_far = summarise(e.gens, e.runs, "best", so_far=True, maximize=e.maximize)
        e.mean_curve = summarise(e.gens, e.runs, "mean")
        e.final = final_best(e.runs)
        e.best = _best_run(e.runs, e.maximize)
        e.headline = strategy_info.headline(e)
        e.success_test = blocks.has_success_test(cfg)
        if e.successes:  # a stored success proves a test, whatever the task says now
            e.success_test = True
        out.append(e)
    return out


# -- experiment pages -----------------------------------------------------------------------------


# -- study pages ----------------------------------------------------------------------------------


def _headline(sec: dict, w: Writer, base: str) -> str:
    out = []
    for t in sec.get("tables", []):
        out.append(f"<h3>{esc(t['title'])}</h3>"
                   + w.table(f"{base}-{t['title']}", t["headers"], t["rows"], cls="headline"))
        if t.get("note"):
            out.append(f'<p class="note">{esc(t["note"])}</p>')
    return "".join(out)


def _study_body(study, sec, exps: list[ExperimentView], w: Writer) -> str:
    parts = [f'<p class="lead">{esc(study.summary)}</p>']
    if sec.get("errors"):
        parts.append('<div class="problems"><b>Problems:</b><ul>' + "".join(
            f"<li>{esc(m)}</li>" for m in sec["errors"]) + "</ul></div>")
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


def _experiments_table(exps: list[ExperimentView], w: Writer, base: str,
                       study_col: bool = False, strategy_col: bool | None = None) -> str:
    """One row per experiment; `strategy_col` (None: where one is not of the default strategy,
    the GA) adds its strategy, and the result column is each strategy's headline where one is
    not a GA or CMA-ES."""
    if strategy_col is None:
        from evorobo.evolve.strategies.registry import DEFAULT

        strategy_col = any(e.strategy != DEFAULT for e in exps)
    best_only = strategy_info.names_best(exps)
    result = "final best, median [IQR]" if best_only else "final result, median [IQR]"
    headers = ["experiment"] + (["study"] if study_col else []) + [
        "task", "genome"] + (["strategy"] if strategy_col else []) + [
        "runs done", "fitness direction", "best run's fitness", result, "runs that succeeded"]
    rows, csv_rows = [], []
    for e in exps:
        study = [esc(e.study.title.split(":")[0] if e.study else "—")] if study_col else []
        strategy = [strategy_info.label(e.cfg)] if strategy_col else []
        best = None if e.best is None else e.best["best_fitness"]
        rows.append([f'<a href="{esc(e.page)}">{esc(e.name)}</a>'] + study + [
            esc(e.kind), esc(e.cfg["genome"].get("kind"))] + [esc(x) for x in strategy] + [
            f"{e.done}/{len(e.runs)}", esc(better_text(e.maximize)), esc(fmt(best)),
            esc(strategy_info.result_text(e, _iqr_text)), esc(success_cell(e))])
        csv_rows.append([e.name] + ([plain(study[0])] if study_col else []) + [
            e.kind, e.cfg["genome"].get("kind")] + strategy + [
            e.done, better_text(e.maximize), _num(best),
            e.final.get("median"), e.final.get("q25"), e.final.get("q75")]
            + ([] if best_only else [strategy_info.result_text(e, _iqr_text)])
            + [None if e.success_test is False else e.successes, len(e.runs)])
    csv_headers = [h for h in headers if h not in (result, "runs that succeeded")]
    csv_headers += ["final best median", "final best q25", "final best q75"]
    csv_headers += ([] if best_only else ["final result"]) + ["successes", "runs"]
    return _table_with_csv_headers(w, base, headers, rows, csv_headers, csv_rows)


# -- comparison -----------------------------------------------------------------------------------


# -- index ----------------------------------------------------------------------------------------


def _index_body(db, shown, exps: list[ExperimentView], notes, data, w: Writer) -> str:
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
                     + ": each has its own page (its strategy's headline numbers and figures, "
                     "fitness over generations as median and quartiles over runs beside the "
                     "best so far, runs, elites, a replay of the best robot, the config); "
                     '<a href="compare.html">compare</a> overlays the experiments of a task. '
                     "Every table has a CSV beside it.</p>")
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
    for _, sec, _, _ in shown:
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
        parts.append("<h2>Your experiments</h2>" + _experiments_table(own, w, "index-own",
                                                                       strategy_col=True))
    present = [(s, sec, f, n) for s, sec, f, n in shown if n]
    absent = [s for s, _, _, n in shown if not n]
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
            f'{esc(s.title.split(":")[0])} (<code>{esc(s.command)}</code>)' for s in absent)
            + ".</p>")
    elif absent:
        parts.append('<p class="note">The built-in studies, each with its page once its '
                     "experiments are in the database: " + "; ".join(
                         f'{esc(s.title)} (<code>{esc(s.command)}</code>)' for s in absent)
                     + ".</p>")
    if studied:
        parts.append("<h2>All experiments</h2>"
                     + _experiments_table(exps, w, "index-all", study_col=True,
                                          strategy_col=True))
    return "".join(parts)

"""The modular study's report page: each experiment's best robots (fitness with its interval,
whether they show the chapter's finding, against random genomes), their bodies and motion."""

from __future__ import annotations

import tempfile
from pathlib import Path

from evorobo.report.blocks import (
    LEVEL,
    best_replays,
    copy_figures,
    generic_table,
    interval_text,
    mean_ci,
)


def report_page(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """The study's report page for the experiments `names` of `db` (the study protocol's
    `report_page`, on `evorobo.studies.driver.study_page`): each experiment analysed, the
    findings beside random genomes, replays and the hand-built robots."""
    from evorobo.studies.driver import Found, study_page
    from evorobo_studies.modular import analysis as rep

    exps = data["experiments"].set_index("name")

    def analyse(n: str, cfg: dict):
        def run(folder: Path, errors: list[str]) -> dict:
            try:
                return rep.analyse_experiment(db, cfg, folder, media=True, progress=False)
            except Exception as exc:  # pictures need a renderer: numbers without them
                errors.append(f"{n}: no pictures ({type(exc).__name__}: {exc})")
                return rep.analyse_experiment(db, cfg, folder, media=False, progress=False)
        return run

    return study_page(
        [Found(n, [n], analyse(n, exps.loc[n, "config"]), lambda k: f"modular-{k}")
         for n in names],
        content, names, data, figdir, figures=figures, fallback=failed, table=table,
        replays=replays, more=lambda names, data, figdir: _merge(handbuilt_block(figdir),
                                                                 robust_block(figdir)))


def _merge(*secs: dict) -> dict:
    """Blocks of the page as one: their tables, errors, figures and replays in order."""
    out: dict = {}
    for sec in secs:
        for k, v in sec.items():
            out.setdefault(k, []).extend(v)
    return out


def content(res: dict, name: str) -> dict:
    """One experiment's analysis (`analysis.analyse_experiment`) as its row of the page's
    table (`table`)."""
    key = "plane_finding" if res.get("arena") == "plane" else "stairs_finding"
    runs = res.get("runs", [])
    m, lo, hi = mean_ci([e["best_fitness"] for e in runs])
    share = res.get("mean_elite_finding_share")
    base = (res.get("random_baseline") or {}).get("finding_share")
    return {"rows": [[name, f"{len(runs)}", f"{res.get('genome')} on {res.get('arena')}",
                      interval_text(m, lo, hi),
                      f"{sum(bool(e['best'][key]) for e in runs)}/{len(runs)}",
                      "–" if share is None else f"{100 * share:.0f} %",
                      "–" if base is None else f"{100 * base:.0f} %", modular_source(name)]]}


def figures(res: dict, name: str, folder: Path) -> tuple[list, dict]:
    """One experiment's figures: the bodies, and each run's best robot moving (the GIF, not
    also its still frame); the fitness curves are on the experiment's own page (median and
    quartiles over runs)."""
    from evorobo.report.html import fmt

    files = [folder / f"{name}-bodies.png"]
    captions = {f"{name}-bodies.png": f"{name}: rest pose of each run's best robot (blue: "
                                      "root module, orange: hinged, grey: rigid)"}
    for e in res.get("runs", [])[:3]:
        if e.get("gif"):
            files.append(folder / e["gif"])
            captions[e["gif"]] = (f"{name}, run {e['run']}: its best robot moving "
                                  f"(fitness {fmt(e['best_fitness'])})")
    return files, captions


def failed(found, exc: Exception, data: dict) -> dict:
    """An experiment whose analysis failed: named in the errors, its row from the generic
    per-experiment statistics."""
    n = found.label
    g = generic_table([n], data, "")["rows"][0]
    return {"errors": [f"{n}: analysis failed ({type(exc).__name__}: {exc})"],
            "rows": [g[:2] + ["–", g[3], "–", "–", "–", modular_source(n)]]}


def table(rows: list) -> dict:
    """The page's table: the experiments' best robots and the chapter's findings."""
    return {
        "title": "Best robots and the chapter's findings",
        "headers": ["experiment", "runs", "set-up", f"best fitness mean [{LEVEL:.0%} CI]",
                    "best robots showing the finding", "final elites showing it (mean)",
                    "random genomes showing it", "source"],
        "rows": rows,
        "note": "Fitness: plane, metres travelled by the centre of mass after settling; stairs, "
                "height reached (weighted) plus forward progress. The finding is measured from "
                "each body by evorobo_studies.modular.analysis.descriptors; the source gives no "
                "numbers."}


def replays(names: list[str], data: dict) -> list:
    """Replays of the best evolved robot of each task."""
    return best_replays(names, data, ("messy", "gp"), 2, lambda cfg: cfg["task"].get("arena"))


def handbuilt_block(figdir: Path) -> dict:
    """The hand-built robots (stored summary, evorobo_studies.modular.handbuilt.analysis) as a
    part of the page: their best fitness with intervals beside the evolved bests and random
    genomes, their bodies, and a replay of each task's best hand-built robot, beside the
    evolved ones above (empty without a stored summary)."""
    from evorobo.report.blocks import replay
    from evorobo.report.html import fmt
    from evorobo_studies.modular.handbuilt import analysis as mh

    stored = mh.load_stored()
    if not stored:
        return {}
    sec: dict = {"tables": [], "errors": [], "figures": [], "replays": []}
    rows = []

    def rate(r):
        return f"{r['k']}/{r['n']}" if r["n"] else "–"

    def fit(st):
        lo, hi = st["ci"]
        return interval_text(st["mean"], lo, hi)

    for arena, a in stored["arenas"].items():
        for n, b in stored["bodies"].items():
            if b["task"] == arena:
                rows.append([arena, f"hand-built: {n} ({b['role']})", str(b["runs"]),
                             fit(b["fitness"]), fmt(b["fitness"]["max"]),
                             rate(b["rates"]["finding"]), rate(b["rates"]["finding_rest"]),
                             rate(b["rates"]["finding_motion"])])
        for e in a["evolved"]:
            rows.append([arena, f"evolved: {e['experiment']}", str(e["runs"]), fit(e["fitness"]),
                         fmt(e["fitness"]["max"]), rate(e["rates"]["finding"]),
                         rate(e["rates"]["finding_rest"]), rate(e["rates"]["finding_motion"])])
        r = a["random"]
        rows.append([arena, "random genomes", str(r["genomes"]), fit(r["fitness"]),
                     fmt(r["fitness"]["max"]), rate(r["rates"]["finding"]),
                     rate(r["rates"]["finding_rest"]), rate(r["rates"]["finding_motion"])])
    sec["tables"].append({
        "title": "Hand-built robots beside the evolved ones (stored summary)",
        "headers": ["task", "robots", "runs", f"best fitness mean [{LEVEL:.0%} CI]", "highest",
                    "finding (either reading)", "at rest", "in motion"],
        "rows": rows,
        "note": f"Stored summary of {stored.get('date', '?')}: each hand-built body's controller "
                f"optimised by CMA-ES (pycma {stored.get('cma')}) with the body fixed, "
                f"{stored['runs_per_body']} runs of {stored['budget']} evaluations per body "
                "(`evorobo study modular --hand-built`); the evolved bests re-measured in the "
                "same set-up; finding counts are over runs (each run's best robot)."})
    try:
        from evorobo.tasks.modular.body import Body, ModuleSpec
        from evorobo.tasks.modular.render import bodies_figure

        with tempfile.TemporaryDirectory() as tmp:
            files, captions = [], {}
            for arena in stored["arenas"]:
                names = [n for n, b in stored["bodies"].items() if b["task"] == arena]
                path = Path(tmp) / f"handbuilt-{arena}-bodies.png"
                bodies_figure([Body.from_json(stored["bodies"][n]["best_body"]) for n in names],
                              [f"{n}: best {stored['bodies'][n]['fitness']['max']:.2f}"
                               for n in names], ModuleSpec(), path)
                files.append(path)
                captions[path.name] = (f"hand-built robots for the {arena} (rest pose; blue: "
                                       "root, orange: hinged, grey: rigid)")
            sec["figures"] += copy_figures(files, figdir, "modular-handbuilt", captions)
    except Exception as exc:
        sec["errors"].append(f"hand-built bodies: no pictures ({type(exc).__name__}: {exc})")
    for arena, a in stored["arenas"].items():
        names = [n for n, b in stored["bodies"].items() if b["task"] == arena]
        if not names:
            continue
        best = max(names, key=lambda n: stored["bodies"][n]["fitness"]["max"])
        b = stored["bodies"][best]
        try:
            rep = replay(mh.replay_config(a["task"]), b["best_genome"])
        except Exception as exc:
            sec["errors"].append(f"hand-built {best}: no replay ({type(exc).__name__}: {exc})")
            continue
        if rep is not None:
            rep["title"] = (f"hand-built {best} (CMA-ES run {b['best_run']}): fitness "
                            f"{fmt(b['fitness']['max'])} (higher is better)")
            sec["replays"].append(rep)
    return sec


def modular_source(name: str) -> str:
    """What the source says for the experiment `name` (its task's finding, without numbers)."""
    if "plane" in name:
        return "Messy GA: rotates its body with legs perpendicular to the axis (no numbers)"
    if "stairs" in name:
        return "GP: climbs with a flat or hook-shaped rear support (no numbers)"
    return "–"


ROBUST = Path(__file__).parent / "rescore" / "data" / "modular_robust.json"
# the bests of the runs made with the robust fitness (hand-built and evolved), re-scored
ROBUST_RUNS = Path(__file__).parent / "rescore" / "data" / "modular_robust_runs.json"


def load_robust(path: Path | None = None) -> dict | None:
    """The stored bests re-scored under perturbation (`--rescore`'s `rescore-stored.json`,
    kept in the package for the report), or None when there is none."""
    import json

    try:
        return json.loads(Path(path or ROBUST).read_text())
    except (OSError, ValueError):
        return None


def _grid_words(stored: dict) -> str:
    grid = stored["grid"]
    return (f"{len(stored['cells'])} episodes a robot: steps "
            f"{', '.join(f'{x * 1e3:g}' for x in grid['steps'])} ms x frictions "
            f"{', '.join(f'{x:g}' for x in grid['frictions'])} x {grid['poses']} start poses "
            f"(MuJoCo {stored.get('mujoco', '?')}, {stored.get('date', '?')})")


def _rescore_section(stored: dict, figdir: Path, tables: list, tag: str, what: str) -> dict:
    """A re-score as a part of the page: `tables` (title, Markdown lines, note) and a figure
    per task, copied into `figdir` under `tag`."""
    from evorobo_studies.modular.rescore import report as rr

    sec: dict = {"tables": [], "errors": [], "figures": [], "replays": []}
    for title, lines, note in tables:
        if len(lines) > 2:
            cut = [[c.strip() for c in ln.strip("|").split("|")] for ln in lines]
            sec["tables"].append({"title": title, "headers": cut[0], "rows": cut[2:],
                                  "note": note})
    try:
        with tempfile.TemporaryDirectory() as tmp:
            files, captions = [], {}
            for arena in sorted({g["arena"] for g in stored["groups"]}):
                path = Path(tmp) / f"rescore-{arena}.png"
                rr.figure(stored, arena, path)
                files.append(path)
                captions[path.name] = (f"{arena}: {what}: each robot's nominal fitness, its "
                                       f"mean over the grid and its worst cell, by group")
            sec["figures"] += copy_figures(files, figdir, tag, captions)
    except Exception as exc:
        sec["errors"].append(f"{what}: no figure ({type(exc).__name__}: {exc})")
    return sec


def robust_block(figdir: Path) -> dict:
    """The re-scored bests (`evorobo study modular --rescore`) as a part of the page: each
    group's fitness before and under the perturbation grid and whether its finding survives,
    the hand-built bodies against their control, the findings' existence by budget, and a
    figure per task (empty without a stored summary); then the same for the runs made with
    the robust fitness, where the package has them."""
    from evorobo_studies.modular.rescore import report as rr

    secs = []
    stored = load_robust()
    if stored:
        where = _grid_words(stored)
        secs.append(_rescore_section(stored, figdir, [
            ("Stored bests under perturbation", rr.group_table(stored),
             f"Every stored best robot re-scored in {where}. A finding survives when it reads "
             "in at least half of them; rates over robots with Clopper-Pearson intervals, "
             "means with Student-t intervals."),
            ("Hand-built bodies against their control", rr.contrast_table(stored),
             "Difference of the robots' grid means (each run's best), Welch's 95 % interval "
             "and Mann-Whitney p-values (Holm over the bodies); the same for the worst cell."),
            ("The findings: found at all, and how often", rr.existence_table(stored),
             "Over the evolved experiments by budget (evaluations a run): whether any run's "
             "best shows the finding, and the rate over runs, nominal and surviving the grid."),
            ("The finding's rate as stored, today, and under the grid", rr.reconcile_table(stored),
             "The evolved experiments' summaries recorded the finding with the detectors and "
             "the MuJoCo of their day (rest pose only before the motion reading); the same "
             "robots read today in the nominal cell and over the grid.")],
            "modular-robust", "stored bests"))
    runs = load_robust(ROBUST_RUNS)
    if runs:
        where = _grid_words(runs)
        secs.append(_rescore_section(runs, figdir, [
            ("Runs with the robust fitness, under perturbation", rr.group_table(runs),
             f"The bests of the runs evolved with the robust fitness (`task.robust = true`, "
             f"the latin design), hand-built bodies (CMA-ES) and evolved studies, with the "
             f"nominal study of the same seeds and budget beside them, re-scored in {where}."),
            ("Robust runs: hand-built bodies against their control", rr.contrast_table(runs),
             "As above, for the runs with the robust fitness.")],
            "modular-robust-runs", "bests of the robust runs"))
    return _merge(*secs) if secs else {}

"""The Jefferson study's report page: per experiment, each run's first perfect ant and its
states, the seconds a generation took, the fitness curves and a replay of the best ant."""

from __future__ import annotations

import re
from pathlib import Path

from evorobo.report.blocks import best_replays


def report_page(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """The page's contents for the experiments `names` (see `evorobo.studies.protocol`), on
    `evorobo.studies.driver.study_page`: one table of every run, findings, a figure per
    experiment, replays; an experiment whose config is not JSON is left out (the report's notes
    name it)."""
    from evorobo.studies import driver
    from evorobo_studies.jefferson import analysis

    exps = data["experiments"].set_index("name")
    found = []
    for name in names:
        cfg = exps.loc[name, "config"]
        if isinstance(cfg, dict):
            found.append(driver.Found(name, [name],
                                      lambda folder, errors, cfg=cfg: analysis.analyse(db, cfg),
                                      "jefferson"))
    return driver.study_page(
        found, content, names, data, figdir, figures=figures, table=table,
        fallback=lambda f, exc, data: driver.failed(f, exc, data, "Per run"),
        replays=lambda names, data: best_replays(names, data, ("bits",), 2))


def content(res: dict, name: str) -> dict:
    """One experiment's analysis (`analysis.analyse`): its runs as rows of the page's table
    (`table`), and a finding for each perfect ant."""
    rows, findings = [], []
    for r in res["runs"]:
        fp = r["first_perfect"]
        sec_gen = r["generation_seconds_median"]
        rows.append([name, str(r["index"]), f"{res['population']:,}", str(res["states"]),
                     "none" if fp is None else str(fp["generation"]),
                     f"{r['best']:.0f} / {res['food']}",
                     "—" if fp is None else f"{fp['reachable_states']} / "
                                            f"{fp['minimal_states']} / "
                                            f"{fp['visited_states']} / {fp['trail_states']}",
                     "—" if sec_gen is None else f"{sec_gen:.3f}"])
        if fp is not None:
            findings.append(
                f"{name}, run {r['index']}: a perfect ant in generation {fp['generation']} "
                f"({fp['steps_used']} steps); it needs no more than {fp['trail_states']} of "
                f"its {fp['states']} states on the trail.")
    return {"rows": rows, "findings": findings}


def figures(res: dict, name: str, folder: Path) -> tuple[list, dict]:
    """The experiment's fitness curves (`analysis.figure`), drawn into `folder`."""
    from evorobo_studies.jefferson import analysis

    path = folder / (re.sub(r"[^A-Za-z0-9_.-]", "_", name)[:80] + ".png")
    analysis.figure(res, str(path))
    return [path], {path.name: f"{name}: best and mean food eaten per generation."}


def table(rows: list) -> dict | None:
    """The page's table of every run (None without runs)."""
    if not rows:
        return None
    return {
        "title": "Runs to the first perfect ant",
        "headers": ["experiment", "run", "ants", "states", "first perfect generation",
                    "best food", "states: reachable / minimal / visited / shrunk",
                    "s per generation"],
        "rows": rows,
        "note": "minimal: equivalent states merged; visited: states entered on the trail; "
                "shrunk: merged greedily while still perfect on the trail (an upper bound "
                "on the states a perfect ant needs). Seconds: median wall time a "
                "generation, per stored segment."}

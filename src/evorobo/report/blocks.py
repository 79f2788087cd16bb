"""Building blocks for a study's report page (`evorobo.studies.protocol`): intervals as text,
the generic per-experiment table, figures copied into the report, replays of the best runs.

Generic: nothing here knows a task or a study by name. A study's `report_page` uses these,
and the report falls back on `generic_table` when a study's own analysis fails.
"""

from __future__ import annotations

import json
import math
import re
import shutil
from collections.abc import Callable, Container, Hashable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

LEVEL = 0.95



def task_maximizes(cfg: dict, stored: bool | None = None) -> bool | None:
    """Whether the experiment's fitness is maximised: the direction stored with it (`stored`,
    the experiments table's `maximize`) when there is one, else `evolution.maximize` where the
    config sets it, else the task's own direction (its Problem); None when none of these is
    known (the report then says so and calls no run the best, rather than guessing)."""
    if stored is not None and stored == stored:  # not None, not NaN
        return bool(stored)
    m = cfg.get("evolution", {}).get("maximize")
    if m is not None:
        return bool(m)
    try:
        from evorobo.tasks.resolve import build_problem

        return bool(build_problem(cfg).maximize)
    except Exception:
        return None


_SUCCESS_TESTS: dict[str, bool | None] = {}


def has_success_test(cfg: dict) -> bool | None:
    """Whether the experiment's task can call a run successful: its `SUCCESS` (the task
    protocol's optional member: what success means, None for no test) where it declares one,
    else whether its Problem has a `success` function; None when the task cannot be loaded."""
    key = json.dumps([cfg.get("task"), cfg.get("genome")], sort_keys=True, default=str)
    if key not in _SUCCESS_TESTS:
        _SUCCESS_TESTS[key] = _success_test(cfg)
    return _SUCCESS_TESTS[key]


def _success_test(cfg: dict) -> bool | None:
    try:
        from evorobo.tasks.registry import load_task

        # not a string: load_task refuses it with a UserError (caught below)
        task = load_task((cfg.get("task") or {}).get("kind"))  # type: ignore[arg-type]
        if hasattr(task, "SUCCESS"):
            return task.SUCCESS is not None
        from evorobo.tasks.resolve import build_problem

        return build_problem(cfg).success is not None
    except Exception:
        return None


def replay(cfg: dict[str, Any], genome: Any) -> dict[str, Any] | None:
    """The replay of `genome` under `cfg` for a page's player, or None when its task has none."""
    from evorobo.report.replays import replay_for

    return replay_for(cfg, genome)


def mean_ci(x: ArrayLike, level: float = LEVEL) -> tuple[float, float, float]:
    """Mean with a Student-t interval (`evorobo.stats.intervals.mean_t`)."""
    from evorobo.stats.intervals import mean_t

    return mean_t(x, level)


def interval_text(m: float | None, lo: float | None, hi: float | None, digits: int = 3) -> str:
    """`m [lo, hi]` to `digits` digits; a missing value as "–", a missing interval left out."""
    from evorobo.report.html import fmt

    if m is None or (isinstance(m, float) and math.isnan(m)):
        return "–"
    if lo is None or (isinstance(lo, float) and math.isnan(lo)):
        return f"{fmt(m, digits)}"
    return f"{fmt(m, digits)} [{fmt(lo, digits)}, {fmt(hi, digits)}]"


def generic_table(names: list[str], data: dict[str, Any], title: str,
                  source: Callable[[str], str] | None = None) -> dict[str, Any]:
    """Per experiment: runs done, success rate with interval, best fitness mean with interval."""
    from evorobo.report.html import fmt
    from evorobo.stats import rates

    runs = data["runs"]
    rows = []
    for n in names:
        r = runs[(runs["experiment"] == n) & (runs["status"] == "done")]
        k = int(r["first_success_generation"].notna().sum())
        lo, hi = rates.interval(k, len(r), LEVEL) if len(r) else (math.nan, math.nan)
        m, mlo, mhi = mean_ci(r["best_fitness"].tolist())
        row = [n, f"{len(r)}", f"{k}/{len(r)}" + (f" = {fmt(k / len(r), 2)} [{fmt(lo, 2)}, "
                                                   f"{fmt(hi, 2)}]" if len(r) else ""),
               interval_text(m, mlo, mhi)]
        if source is not None:
            row.append(source(n))
        rows.append(row)
    headers = ["experiment", "runs done", f"success rate [{LEVEL:.0%} CI]",
               f"best fitness mean [{LEVEL:.0%} CI]"] + (["source"] if source else [])
    return {"title": title, "headers": headers, "rows": rows,
            "note": "Intervals: Jeffreys for rates, Student t for means."}


def copy_figures(files: Iterable[str | Path], figdir: Path, prefix: str,
                 captions: dict[str, str] | None = None) -> list[dict[str, str]]:
    """Copy the study's figure files (PNG, SVG, GIF; others and missing ones are skipped) into
    the report's `figdir`, named `prefix-stem`; -> [{"file", "caption"}]."""
    out = []
    for f in files:
        f = Path(f)
        if not f.exists() or f.suffix.lower() not in (".png", ".svg", ".gif"):
            continue
        # the file name is built here from safe characters only (names may come from the db)
        name = re.sub(r"[^A-Za-z0-9_.-]", "_", f"{prefix}-{f.stem}")[:80] + f.suffix.lower()
        shutil.copyfile(f, figdir / name)
        caption = (captions or {}).get(f.name, f.stem.replace("_", " "))
        out.append({"file": name, "caption": caption})
    return out


def best_replays(names: Iterable[str], data: dict[str, Any], genome_kinds: Container[str],
                 limit: int, group: Callable[[dict[str, Any]], Hashable] | None = None
                 ) -> list[dict[str, Any]]:
    """Replays of the best run of each (genome kind, `group(config)`) among the experiments
    `names` whose genome kind is in `genome_kinds`, at most `limit`, in the order first met."""
    from evorobo.report.html import robot_title

    out = []
    exps = data["experiments"].set_index("name")
    runs = data["runs"]
    picked: dict[tuple[Any, Hashable], tuple[str, Any, dict[str, Any], bool]] = {}
    for n in names:
        cfg = exps.loc[n, "config"]
        if not isinstance(cfg, dict):  # damaged (not JSON): the report's notes say so
            continue
        kind = cfg["genome"].get("kind")
        maximize = task_maximizes(cfg, exps.loc[n].get("maximize"))
        if kind not in genome_kinds or maximize is None:
            continue
        r = runs[(runs["experiment"] == n) & runs["best_genome"].notna()
                 & runs["best_fitness"].notna()]
        if not len(r):
            continue
        best = r.loc[r["best_fitness"].idxmax() if maximize else r["best_fitness"].idxmin()]
        key = (kind, None if group is None else group(cfg))
        if key not in picked or _better(best["best_fitness"], picked[key][1]["best_fitness"],
                                        maximize):
            picked[key] = (n, best, cfg, maximize)
    for n, best, cfg, maximize in list(picked.values())[:limit]:
        try:
            rep = replay(cfg, json.loads(best["best_genome"]))
        except Exception:
            continue  # the experiment page names the failure
        if rep is not None:
            rep["title"] = robot_title(n, best["index"], best["best_fitness"], maximize)
            out.append(rep)
    return out


def _better(a: float, b: float, maximize: bool) -> bool:
    return a > b if maximize else a < b

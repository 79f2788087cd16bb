"""`evorobo report`: a static site from one results database.

Pages (written by `evorobo.report.pages`): index.html (what the database holds: one's own
experiments first, then the built-in studies present), study-<slug>.html (tables, figures,
replays, its experiments), exp-<slug>.html (config, runs, fitness over generations as median and
quartiles over runs, final elites, a replay of the best run), compare.html (the experiments of a
task overlaid). File names are slugs built from safe characters only (an experiment's from its
name, made unique). Every table has its CSV in tables/. The site is written to a staging folder
beside `out` and swapped in at the end, so a failure leaves no half-written report.
"""

from __future__ import annotations

import json
import shutil
import time
from collections.abc import Iterable
from importlib import resources
from pathlib import Path
from typing import Any

from evorobo.errors import UserError

MARKER = "pages.json"  # the page list
# Names evorobo and the database: only a folder holding it is ever replaced by a new report.
OWNER = ".evorobo-report.json"


def build(db: Path, out: Path, notes: list[str] | None = None, quiet: bool = False,
          pages: Iterable[Any] = (), skipped: Iterable[str] = ()) -> dict[str, Any]:
    """Write the report for `db` into `out`; returns {"pages": [...], "out": str, ...}.

    Args:
        notes: lines for the index page's notes.
        pages: the study pages, in the order shown: objects with `slug`, `title`, `summary`,
            `command`, `owns(experiment_name)` and `report_page(db, names, data, figdir)`
            (what `evorobo.studies.registry.report_pages` gathers; the studies floor
            hands them over, `evorobo.build_report` included). Without them the report has the
            experiments' pages only.
        skipped: notes on study pages that could not be gathered (after the database's own).
    """
    from evorobo.evolve.stops import reasons_by_experiment, reasons_by_run
    from evorobo.runs.store import Store

    db, out = Path(db), Path(out)
    check_out(out, db)
    with Store(db, readonly=True) as store:
        store.check_integrity()
        try:
            data = {"experiments": store.experiments(), "runs": store.runs(),
                    "generations": store.generations(), "elites": store.elites(),
                    "provenance": store.provenance(),
                    # what strategies other than the GA keep (evorobo.evolve.strategies)
                    "metrics": store.metrics(), "archive": store.archive(),
                    "front": store.front(), "layouts": store.layouts(),
                    # NaN or infinite scores, counted in the runs' last checkpoints
                    "non_finite": dict(store.con.execute(
                        "SELECT e.name, SUM(COALESCE(json_extract(c.meta, '$.non_finite'), 0)) "
                        "FROM checkpoints c JOIN runs r ON r.id = c.run JOIN experiments e "
                        "ON e.id = r.experiment WHERE json_valid(c.meta) GROUP BY e.name")),
                    "stopped": reasons_by_experiment(store.con),  # evorobo.evolve.stops
                    "stop_reasons": reasons_by_run(store.con)}
        except Exception as exc:  # e.g. a schema this version does not read
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise UserError(f"{db}: cannot read the database ({first[:160]})") from None
    damaged = store.damage_error()  # left out of the pages; said once the report is written
    if damaged is not None:
        notes = [*(notes or []), f"left out, damaged: {'; '.join(dict.fromkeys(store.damage))}"]
    from evorobo.files import ensure_dir, os_error_text

    ensure_dir(out.parent)
    stage = out.parent / f".{out.name}.tmp-{time.time_ns()}"
    try:
        stage.mkdir()
    except OSError as exc:
        raise UserError(f"--out: {out}: cannot write in {out.parent} "
                        f"({os_error_text(exc)})") from None
    try:
        result = _write(db, data, stage, list(notes or []), quiet, pages, skipped)
        old = out.parent / f".{out.name}.old-{time.time_ns()}"
        if out.exists():
            out.rename(old)
        stage.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    except OSError as exc:  # a full or read-only disk half-way: no half-written report
        shutil.rmtree(stage, ignore_errors=True)
        raise UserError(f"--out: {out}: {os_error_text(exc)}; no report written") from None
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    result["out"] = str(out)
    if damaged is not None:
        raise UserError(f"{damaged} (left out of the report written to {out})")
    return result


def check_out(out: Path, db: Path | None = None) -> None:
    """Refuse an `out` that could destroy something: a file, the current folder or one above it,
    a folder holding the database, or a non-empty folder that an evorobo report did not write
    (one with evorobo's owner file; a folder that merely holds a `pages.json` is not enough)."""
    from evorobo.files import check_output_dir

    out = Path(out)
    check_output_dir(out)  # a file on the way, a link loop, a name too long, unwritable
    try:
        here = Path.cwd().resolve()
    except OSError:
        here = None
    full = out.resolve()
    if here is not None and (full == here or full in here.parents):
        raise UserError(f"--out: {out} is the current folder or one above it; the report is "
                        "written as a folder of its own (e.g. --out report)")
    if out.is_symlink():
        raise UserError(f"--out: {out} is a symbolic link; give the folder itself")
    if out.exists() and not out.is_dir():
        raise UserError(f"--out: {out} exists and is not a folder")
    if db is not None:
        dbf = Path(db).resolve()
        if full == dbf or full in dbf.parents:
            raise UserError(f"--out: {out} holds the database {db}; choose another --out")
    if out.is_dir() and any(out.iterdir()):
        owner = _owner(out)
        if owner is None:
            # the old report is replaced as a whole: never do that to a folder we did not write
            raise UserError(f"--out: {out} exists and is not a report evorobo wrote (no "
                            f"{OWNER}); choose another --out or remove it")


def _owner(out: Path) -> dict | None:
    try:
        owner = json.loads((out / OWNER).read_text())
    except (OSError, ValueError):
        return None
    return owner if isinstance(owner, dict) and owner.get("app") == "evorobo" else None


def _copy_static(stage: Path, kinds: Iterable[str]) -> None:
    """The style sheet, the generic player and the players of the tasks in `kinds` (each
    task's `PLAYER`, joined into static/players.js)."""
    from evorobo.report.replays import players_js

    (stage / "static").mkdir()
    (stage / "figures").mkdir()
    src = resources.files("evorobo.report") / "static"
    for name in ("report.css", "replay.js", "archive.js"):
        (stage / "static" / name).write_bytes((src / name).read_bytes())
    (stage / "static" / "players.js").write_text(players_js(kinds), encoding="utf-8")


def _write(db: Path, data: dict[str, Any], stage: Path, notes: list[str], quiet: bool,
           studies: Iterable[Any], skipped: Iterable[str]) -> dict[str, Any]:
    from evorobo.report import pages as site_pages

    kinds = {c.get("task", {}).get("kind") for c in data["experiments"]["config"]
             if isinstance(c, dict)}
    _copy_static(stage, {k for k in kinds if isinstance(k, str)})
    notes.extend(skipped)
    pages = site_pages.write(db, data, stage, notes, studies)
    (stage / MARKER).write_text(json.dumps({"pages": pages}))
    (stage / OWNER).write_text(json.dumps({"app": "evorobo", "db": str(Path(db).resolve()),
                                           "written": time.time()}))
    return {"pages": pages, "notes": notes}

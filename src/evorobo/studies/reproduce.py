"""`evorobo reproduce`: every study into one database, then the report.

Every study of the registry (`evorobo.studies.registry`) with `REPRODUCE = True` is called
through the study protocol (`add_arguments` and `run(args)`, the same functions `evorobo study
NAME` uses), with `--db`, `--workers`, `--quick` (and `--quiet` when given and the study takes
it). The batch runner resumes what is
already in the database, so a second call only finishes what is missing. A study that is missing
or raises is reported and the rest go on.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
import traceback
from pathlib import Path

from evorobo.errors import UserError
from evorobo.options import dumps


def study_order() -> tuple[str, ...]:
    """The studies `evorobo reproduce` runs, in the registry's order."""
    from evorobo.studies.registry import studies

    return tuple(s.slug for s in studies() if s.reproduce)


def study_args(study, db: Path, quick: bool, workers: int,
               quiet: bool = False) -> argparse.Namespace:
    """The study's own argument parser (a `Study`'s), given the arguments `reproduce` passes
    down."""
    slug = study.slug
    p = argparse.ArgumentParser(prog=f"evorobo study {slug}")
    study.add_arguments(p)
    argv = ["--db", str(db), "--workers", str(workers)] + (["--quick"] if quick else [])
    known = {a.dest for a in p._actions}
    for flag in ("db", "workers", "quick"):
        if flag not in known:
            raise UserError(f"study {slug} takes no --{flag}")
    if quiet and "quiet" in known:
        argv.append("--quiet")
    return p.parse_args(argv)


def run_study(name: str, db: Path, quick: bool, workers: int,
              quiet: bool = False) -> tuple[str, str]:
    """-> (status, message); status is "done", "missing" or "failed"."""
    from evorobo.studies.registry import load_study

    try:
        study = load_study(name)
    except ModuleNotFoundError as exc:
        return "missing", f"study {name}: {exc}"
    except UserError as exc:
        return "missing", str(exc)
    except Exception as exc:
        return "failed", f"cannot load study {name}: {type(exc).__name__}: {exc}"
    try:
        args = study_args(study, db, quick, workers, quiet)
        rc = int(study.run(args) or 0)
    except SystemExit as exc:  # an argparse refusal inside the study
        return "failed", f"exited with status {exc.code}"
    except UserError as exc:
        return "failed", str(exc)
    except Exception as exc:
        traceback.print_exc()
        return "failed", f"{type(exc).__name__}: {exc}"
    if rc != 0:
        return "failed", f"returned status {rc}"
    return "done", ""


def _short(msg: str, n: int = 160) -> str:
    line = msg.strip().splitlines()[0] if msg.strip() else ""
    return line if len(line) <= n else line[: n - 1] + "…"


def reproduce(db: Path, out: Path, quick: bool = False, workers: int | None = None,
              only: list[str] | None = None, quiet: bool = False, as_json: bool = False) -> int:
    """Status lines go to stderr (none when quiet), the studies' tables to stdout; with
    `as_json` stdout carries only one JSON object (the studies' tables go to stderr)."""
    from rich.console import Console
    from rich.rule import Rule

    from evorobo import options
    from evorobo.report.site import check_out
    from evorobo.runs.store import Store
    from evorobo.studies.report_site import build_report

    workers = options.check_workers(options.WORKERS if workers is None else workers)
    order = study_order()
    names = list(order)
    if only:
        bad = [s for s in only if s not in order]
        if bad:
            raise UserError(f"--only: unknown study {bad[0]!r} (choose {', '.join(order)})")
        names = [s for s in names if s in only]
    db, out = Path(db), Path(out)
    check_out(out, db)  # before minutes of runs, not after
    if db.exists():
        Store(db).close()  # a foreign or damaged file is refused before any study starts
    con = Console(stderr=True, quiet=quiet, soft_wrap=True, emoji=False)
    preset = "quick" if quick else "full"
    con.print(f"[bold]evorobo reproduce[/bold]: {len(names)} studies ({preset} presets) into "
              f"{db}, {workers} worker{'s' if workers != 1 else ''}")
    results = []
    t_all = time.perf_counter()
    for k, name in enumerate(names, 1):
        con.print(Rule(f"study {k}/{len(names)}: {name}"))
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(sys.stderr) if as_json else contextlib.nullcontext():
            status, msg = run_study(name, db, quick, workers, quiet)
        msg = _short(msg)
        secs = time.perf_counter() - t0
        results.append((name, status, msg, secs))
        color = {"done": "green", "missing": "yellow"}.get(status, "red")
        con.print(f"[{color}]{name}: {status}[/{color}] in {secs:.0f} s"
                  + (f" — {msg}" if msg else ""), highlight=False)
    con.print(Rule("report"))
    notes = [f"study {n} {s} ({m})" for n, s, m, _ in results if s != "done"]
    report_ok = False
    result = None
    if db.exists():
        try:
            result = build_report(db, out, notes, quiet=quiet)
            report_ok = True
            con.print(f"report: {len(result['pages'])} pages in {out}/ — open "
                      f"{(out / 'index.html')}", highlight=False)
        except UserError as exc:
            con.print(f"[red]report: not written: {exc}[/red]", highlight=False)
    else:
        con.print(f"[red]no database at {db}: nothing to report[/red]")
    con.print(Rule())
    for n, s, m, secs in results:
        con.print(f"  {n:9s} {s:8s} {secs:6.0f} s  {m}", highlight=False, markup=False)
    con.print(f"  total {time.perf_counter() - t_all:.0f} s", highlight=False)
    failed = [n for n, s, _, _ in results if s != "done"]
    if as_json:
        print(dumps({
            "db": str(db), "preset": preset, "workers": workers,
            "studies": [{"study": n, "status": s, "message": m, "seconds": round(secs, 1)}
                        for n, s, m, secs in results],
            "report": None if result is None else {"out": str(out), "pages": result["pages"]},
            "seconds": round(time.perf_counter() - t_all, 1)}))
    return 1 if failed or not report_ok else 0

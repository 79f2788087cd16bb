"""`evorobo effort`: success rate, computational effort and Lee's cost per experiment."""

from __future__ import annotations

import argparse
import sqlite3
import sys
from pathlib import Path

from evorobo import options
from evorobo.errors import UserError
from evorobo.options import dumps

DEFAULT_DB = options.STANDARD_DB


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction,
             study: argparse._SubParsersAction) -> None:
    """Register the `effort` command."""
    p = commands.add_parser(
        "effort", help="success rate, Koza's computational effort and Lee's cost, with intervals")
    options.add_db(p)
    p.add_argument("--experiment", default=None, help="only this experiment (default: all)")
    p.add_argument("--z", type=float, default=0.99,
                   help="probability of success the effort is computed for (default 0.99)")
    p.add_argument("--level", type=float, default=0.95, help="interval level (default 0.95)")
    p.add_argument("--interval", default="uniform",
                   choices=("uniform", "jeffreys", "clopper-pearson"),
                   help="success-rate interval: beta posterior with a uniform or Jeffreys prior, "
                        "or exact Clopper-Pearson (default uniform)")
    options.add_json(p, "one object a line per experiment")
    p.epilog = ("An experiment without runs, without finished runs or without a success is an "
                "error (exit 2) when it is the one asked for, or when every experiment listed is "
                "like that; otherwise it is named in a note on stderr. An experiment whose task "
                "has no success test (pursuit, modular) is named in a note and left out (exit "
                "0).")
    p.set_defaults(func=_effort)


def _effort(args: argparse.Namespace) -> int:
    if not 0.0 < args.z < 1.0:
        raise UserError(f"--z: must be between 0 and 1 (exclusive), got {args.z}")
    if not 0.0 < args.level < 1.0:
        raise UserError(f"--level: must be between 0 and 1 (exclusive), got {args.level}")
    from pandas.errors import DatabaseError as PandasDatabaseError

    try:
        results = collect(args.db, args.experiment, args.z, args.level, args.interval)
    except (sqlite3.DatabaseError, PandasDatabaseError) as exc:
        raise UserError(f"{args.db}: damaged or unreadable database "
                        f"({exc.__cause__ or exc})") from None
    untestable = [r["experiment"] for r in results
                  if isinstance(r, dict) and r.get("no_success_test")]
    summaries = [r for r in results if isinstance(r, dict) and not r.get("no_success_test")]
    problems = [r for r in results if isinstance(r, str)]
    if untestable:
        print(f"evorobo: note: {_names(untestable)}: the task has no success test, so success "
              "rates and effort do not apply", file=sys.stderr)
    if not summaries and not problems:
        return 0
    if args.json:
        for s in summaries:
            print(dumps(s))
    elif summaries:
        print_table(summaries)
    failed = [s["experiment"] for s in summaries if s["successes"] == 0]
    if failed:
        problems.append(f"no run succeeded in {_names(failed)}: effort is unbounded")
    if problems and (args.experiment is not None or len(failed) == len(summaries)):
        raise UserError("; ".join(problems))
    for line in problems:
        print(f"evorobo: note: {line}", file=sys.stderr)
    return 0


def _names(names: list[str]) -> str:
    shown = ", ".join(repr(n) for n in names[:3])
    return f"experiment {shown}" if len(names) == 1 else (
        f"{len(names)} experiments ({shown}{', ...' if len(names) > 3 else ''})")


def collect(db: Path, experiment: str | None, z: float, level: float, method: str) -> list:
    """A summary dict per experiment, or a one-line problem string where there is none."""
    from evorobo.runs.store import Store
    from evorobo.stats.summary import summarise

    with Store(db, readonly=True) as store:
        exps = store.experiments()
        if experiment is not None:
            store.experiment_id(experiment)  # unknown name: UserError
            exps = exps[exps["name"] == experiment]
        if len(exps) == 0:
            raise UserError(f"{db}: no experiments in this database")
        out: list = []
        for _, row in exps.iterrows():
            runs = store.runs(int(row["id"]))
            if len(runs) == 0:
                out.append(f"experiment {row['name']!r} has no runs")
                continue
            if not _has_success_test(row["config"], runs):
                out.append({"experiment": row["name"], "no_success_test": True})
                continue
            try:
                out.append(summarise(row["name"], runs, row["config"], z, level, method))
            except UserError as exc:
                out.append(str(exc))
        return out


def _has_success_test(config: dict, runs) -> bool:
    """Whether the task can tell a success: a run succeeded, or its Problem has a success test
    or knows its best attainable fitness (the pursuit and modular tasks have neither)."""
    if runs["first_success_generation"].notna().any():
        return True
    try:
        from evorobo.tasks.resolve import build_problem

        problem = build_problem(config)
    except Exception:  # a task that cannot be loaded here: assume it has one (the old rule)
        return True
    return problem.success is not None or problem.best_fitness is not None


def fmt_effort(x: float | None) -> str:
    """A computational effort for a table ("unbounded" when no run succeeded)."""
    return "unbounded" if x is None else f"{x:,.0f}"


def print_table(summaries: list[dict]) -> None:
    """The summaries as a table that fits 80 columns (the terminal's width when there is one);
    columns that do not fit are named in the caption (`--json` has every value)."""
    from rich import box
    from rich.markup import escape
    from rich.table import Table

    level = summaries[0]["level"]
    t = Table(title=f"Computational effort (z = {summaries[0]['z']}, {level:.0%} intervals)",
              box=box.SIMPLE_HEAD)
    # most important first: fit_table drops columns from the right
    for col in ("experiment", "succ/runs", "rate [CI]", "E", "E [CI]", "at gen", "Lee",
                "E bootstrap [CI]"):
        if col == "experiment":  # a longer name folds onto more lines (never cut)
            t.add_column(col, max_width=30, overflow="fold")
        else:
            t.add_column(col, justify="right")
    for s in summaries:
        lo, hi = s["success_rate_ci"]
        t.add_row(*map(escape, [
            s["experiment"],
            f"{s['successes']}/{s['runs']}" + (f" (+{s['unfinished_runs']} unfinished)"
                                               if s["unfinished_runs"] else ""),
            f"{s['success_rate']:.2f} [{lo:.2f}, {hi:.2f}]",
            fmt_effort(s["effort"]),
            f"[{fmt_effort(s['effort_ci'][0])}, {fmt_effort(s['effort_ci'][1])}]",
            "-" if s["effort_generation"] is None else str(s["effort_generation"]),
            f"{s['lee']:,.0f}",
            f"[{fmt_effort(s['effort_ci_bootstrap'][0])}, "
            f"{fmt_effort(s['effort_ci_bootstrap'][1])}]",
        ]))
    con = options.results_console()
    con.print(options.fit_table(t, con))

"""`evorobo run`, `evorobo status` and `evorobo export`."""

from __future__ import annotations

import argparse
import json
import sqlite3
import sys
from pathlib import Path

from evorobo import options
from evorobo.errors import UserError
from evorobo.options import dumps

DEFAULT_DB = options.STANDARD_DB


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction,
             study: argparse._SubParsersAction) -> None:
    """Register the `run`, `status` and `export` commands."""
    p = commands.add_parser("run", help="run (or resume) a batch of evolutionary runs")
    p.add_argument("config", metavar="CONFIG.toml", type=Path)
    p.add_argument("--runs", type=int, default=None, help="number of runs (experiment.runs)")
    options.add_workers(p)
    options.add_eval_workers(p)
    options.add_db(p)
    options.add_set(p)
    options.add_seed(p, None, "the config's experiment.seed")
    p.add_argument("--executor", choices=("local", "dask"), default="local")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="Dask scheduler address (default: start a local cluster)")
    p.add_argument("--segment", type=int, default=None, metavar="N",
                   help="generations between checkpoints (default 10)")
    p.add_argument("--allow-changed-code", action="store_true",
                   help="resume an experiment although its task's code changed since it was "
                        "run (refused otherwise; recorded in its provenance)")
    options.add_quiet(p)
    options.add_json(p, "the experiment's runs when they are done")
    p.set_defaults(func=_run)

    p = commands.add_parser("status", help="summarise the experiments in a database")
    options.add_db(p)
    options.add_json(p, "with each experiment's provenance and config hash")
    p.set_defaults(func=_status)

    p = commands.add_parser("export", help="export a database table to CSV, JSON or Parquet")
    options.add_db(p)
    p.add_argument("--format", required=True, choices=("csv", "json", "parquet"))
    p.add_argument("--out", required=True, type=Path,
                   help="output file ('-': standard output)")
    p.add_argument("--table", default="runs",
                   choices=("runs", "generations", "elites", "experiments", "metrics",
                            "archive", "front"),
                   help="which table (default runs: one record per run; metrics, archive, "
                        "front: what CMA-ES, MAP-Elites and NSGA-II keep)")
    p.add_argument("--experiment", default=None, help="only this experiment")
    p.add_argument("--force", action="store_true",
                   help="write even when --out ends in another format's suffix (.csv, .json, "
                        ".parquet)")
    options.add_quiet(p)
    p.set_defaults(func=_export)


def _db_errors(fn):
    """A damaged database found mid-query becomes a one-line error, not a traceback."""
    def wrapped(args):
        try:
            return fn(args)
        except sqlite3.DatabaseError as exc:
            from evorobo.runs.store import describe_db_error

            raise UserError(f"{args.db}: {describe_db_error(exc)}") from None
    return wrapped


@_db_errors
def _run(args: argparse.Namespace) -> int:
    from evorobo.runs import batch
    from evorobo.tasks.resolve import load_config

    if args.runs is not None and args.runs < 1:
        raise UserError(f"--runs: must be at least 1, got {args.runs}")
    options.check_workers(args.workers)
    options.check_eval_workers(args.eval_workers)
    options.check_seed(args.seed)
    if args.scheduler is not None and args.executor != "dask":
        raise UserError("--scheduler: only used with --executor dask")
    overrides = list(args.set)
    if args.runs is not None:
        overrides.append(f"experiment.runs={args.runs}")
    if args.seed is not None:
        overrides.append(f"experiment.seed={args.seed}")
    if args.eval_workers is not None:
        overrides.append(f"experiment.eval_workers={args.eval_workers}")
    # The config is resolved (and any error reported) before the database is touched.
    config = load_config(args.config, overrides)
    exp_id = batch.run_experiment(
        config, args.db, workers=args.workers, executor=args.executor,
        scheduler=args.scheduler, quiet=args.quiet,
        segment_generations=batch.SEGMENT_GENERATIONS if args.segment is None else args.segment,
        allow_changed_code=args.allow_changed_code,
    )
    if args.json:
        print(dumps(_run_summary(args.db, exp_id)))
    return 0


def _run_summary(db: Path, exp_id: int) -> dict:
    """What `run --json` prints: the experiment and one record per run."""
    from evorobo.runs.export import status_rows
    from evorobo.runs.store import Store

    with Store(db, readonly=True) as store:
        name = store.experiment_name(exp_id)
        runs = store.runs(exp_id)
    rows, _ = status_rows(db)
    summary = next(r for r in rows if r["experiment"] == name)
    cols = ["index", "seed_entropy", "status", "best_fitness", "first_success_generation",
            "generations_run", "evaluations", "seconds", "best_text"]
    records = json.loads(runs[cols].to_json(orient="records"))
    return {"db": str(db), **summary, "runs": records}


# What resumes an experiment's runs, by who scored them (status_rows' "scored_by")
RESUMES = {
    "task": "`evorobo run` resumes them",
    "own": "evorobo.AskTell resumes them (open the experiment again in the script that "
           "scores it)",
    "mixed": "`evorobo run` or evorobo.AskTell resumes them (both scored its runs)",
    None: "`evorobo run` resumes them, or evorobo.AskTell for an experiment scored by your "
          "own evaluator",
}


@_db_errors
def _status(args: argparse.Namespace) -> int:
    from evorobo.runs.export import status_rows

    damage: list[str] = []
    rows, stale = status_rows(args.db, damage)
    if args.json:
        print(dumps({"db": str(args.db), "experiments": rows, "stale_claims": stale,
                     "damaged": list(dict.fromkeys(damage))}, indent=1))
        return _damaged(args.db, damage)
    from rich import box
    from rich.table import Table

    from evorobo.display import markup

    table = Table(box=box.SIMPLE_HEAD)
    cols = [("experiment", "experiment"), ("runs", "runs"), ("done", "done"),
            ("running", "active"), ("successes", "success"), ("best_median", "best med"),
            ("generations", "gens"), ("seconds", "wall s"), ("cpu_seconds", "cpu s")]
    width = min(30, max([len(r["experiment"]) for r in rows] + [10]))
    for key, head in cols:
        if key == "experiment":  # a longer name folds onto more lines (never cut)
            table.add_column(head, min_width=width, max_width=30, overflow="fold")
        else:
            table.add_column(head, justify="right", overflow="fold")
    for r in rows:
        table.add_row(*[f"{r[key]:.1f}" if key.endswith("seconds") else markup(_fmt(r[key]))
                        for key, _ in cols])
    console = options.results_console()
    console.print(markup(args.db), highlight=False)
    console.print(options.fit_table(table, console))
    for r in rows:
        if r.get("stale_claims"):
            console.print(f"{markup(r['experiment'])}: {r['stale_claims']} run(s) claimed by "
                          f"processes that died: {RESUMES[r.get('scored_by')]}",
                          highlight=False)
    for r in rows:
        if r.get("strategy_status"):
            said = ", ".join(f"{k} {_fmt(v)}" for k, v in r["strategy_status"].items())
            console.print(f"{markup(r['experiment'])}: {r['strategy']}, medians over runs of the "
                          f"last generation: {said}", highlight=False)
        if r.get("stopped"):  # runs ended by evolution.max_evaluations, stagnation, max_seconds
            said = ", ".join(f"{n} by {why}" for why, n in r["stopped"].items())
            timed = " (a time limit: their results depend on the machine)" if (
                "max_seconds" in r["stopped"]) else ""
            console.print(f"{markup(r['experiment'])}: runs stopped {said}{timed}",
                          highlight=False)
        if r.get("non_finite"):
            console.print(f"{markup(r['experiment'])}: {r['non_finite']:,} NaN or infinite "
                          "scores or MAP-Elites descriptors (evolution.non_finite: counted as "
                          "the worst unless 'error')", highlight=False)
    return _damaged(args.db, damage)


def _damaged(db, damage: list[str]) -> int:
    """After everything readable is shown: one line naming what is damaged, exit 2."""
    from evorobo.runs.reading import damage_error

    err = damage_error(db, damage)
    if err is not None:
        raise err
    return 0


@_db_errors
def _export(args: argparse.Namespace) -> int:
    from evorobo.runs.export import export

    n = export(args.db, args.format, args.out, args.table, args.experiment, force=args.force)
    from evorobo.display import shown

    if not args.quiet:
        print(f"wrote {n} {args.table} rows to {shown(args.out)}", file=sys.stderr)
    return 0


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)

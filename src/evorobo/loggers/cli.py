"""`evorobo log`: replay stored runs into TensorBoard, MLflow or W&B (offline)."""

from __future__ import annotations

import argparse
import sys

from evorobo import options


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction,
             study: argparse._SubParsersAction) -> None:
    """Register the `log` command."""
    p = commands.add_parser(
        "log", help="replay stored runs into a tracker (TensorBoard, MLflow, W&B offline)",
        description="Write every stored generation of the database's runs to an experiment "
                    "tracker, as a live logger (evorobo.loggers) would have: one tracker run "
                    "per evorobo run, the generation as the step; best, mean, median, worst, "
                    "evaluations and the strategy's metrics. Needs the tracker's extra "
                    "(pip install 'evorobo[tensorboard]', '[mlflow]' or '[wandb]').")
    options.add_db(p)
    p.add_argument("--to", required=True, nargs=2, metavar=("TRACKER", "DIR"),
                   help="tensorboard DIR (event files), mlflow DIR (a local file store, or a "
                        "tracking URI) or wandb DIR (offline runs under DIR/wandb)")
    p.add_argument("--experiment", action="append", default=None, metavar="NAME",
                   help="only this experiment (repeat for more; default: all)")
    options.add_quiet(p)
    options.add_json(p, "what was written: runs, generations, experiments")
    p.set_defaults(func=_log)


def _log(args: argparse.Namespace) -> int:
    from evorobo.errors import UserError
    from evorobo.loggers.base import TRACKERS
    from evorobo.loggers.replay import replay

    tracker, where = args.to
    if tracker not in TRACKERS:
        raise UserError(f"--to: unknown tracker {tracker!r} (one of {', '.join(TRACKERS)})")
    if not (tracker == "mlflow" and "://" in where):
        from evorobo.files import check_output_dir

        check_output_dir(where, "--to")
    import sqlite3

    try:
        out = replay(args.db, tracker, where, args.experiment, quiet=args.quiet)
    except sqlite3.DatabaseError as exc:  # damage met past the integrity check
        from evorobo.runs.store import describe_db_error

        raise UserError(f"{args.db}: {describe_db_error(exc)}") from None
    if args.json:
        print(options.dumps({"tracker": tracker, "dir": str(where), **out}))
    elif not args.quiet:
        print(f"wrote {out['runs']} runs ({out['generations']} generations) of "
              f"{out['experiments']} experiments to {tracker} {where}", file=sys.stderr)
    return 0

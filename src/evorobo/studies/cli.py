"""`evorobo study NAME` (each study of the registry), `evorobo reproduce` (every study that takes
part, then the report), each study's own commands (its `add_commands`, given the hooks of
`evorobo.cli_hooks`) and `evorobo bench scaling STUDY`: its timing lives in
`evorobo.bench.scaling`, the study's set-up it times is handed over from here (the bench floor
imports no study).

A study is found through `evorobo.studies.registry` (the built-in ones and the `evorobo.studies`
entry points) and called through the study base class (`evorobo.studies.protocol.Study`): `help`,
`add_arguments(parser)`, `run(args) -> int`. Nothing here knows a study by name.
"""

from __future__ import annotations

from pathlib import Path

from evorobo import options

DEFAULT_OUT = Path("report")


def register(commands, bench, study) -> None:
    """Register `evorobo study NAME` for every study found (built-in or an entry point); a study
    that fails to load is named, not fatal."""
    import sys

    from evorobo.studies.registry import studies

    broken: list = []
    found = studies(broken)
    for s in found:
        p = study.add_parser(s.slug, help=s.help, description=s.help)
        s.add_arguments(p)
        if _runs_experiments(p):
            options.add_eval_workers(p)
        p.set_defaults(func=_with_eval_workers(s.run))
    for slug, why in broken:  # an installed study that fails to load costs only itself
        print(f"evorobo: warning: study {slug} is not available: {why}", file=sys.stderr)

    p = commands.add_parser(
        "reproduce", help="run the studies (resuming what is done), then write the report",
        description="Run the memory, symmetry and modular studies (and any installed study "
                    "that takes part, evorobo.studies.protocol) into one database, resuming "
                    "whatever is already done, then write the HTML report. A study that is "
                    "missing or fails is reported and the others still run.")
    p.add_argument("--quick", action="store_true", help="the studies' quick presets (minutes)")
    options.add_db(p)
    p.add_argument("--out", type=Path, default=DEFAULT_OUT,
                   help=f"report folder (default {DEFAULT_OUT}/)")
    options.add_workers(p)
    options.add_eval_workers(p)
    p.add_argument("--only", action="append", default=None, metavar="STUDY",
                   help="run only this study (repeatable); the report still shows all")
    options.add_quiet(p)
    options.add_json(p, "each study's status and seconds, and the report's pages")
    p.set_defaults(func=_with_eval_workers(_reproduce))

    # the studies' own commands (the symmetry study's `pursuit show|...`, the modular
    # study's `bench parallel`), through the hooks the engine opens (evorobo.cli_hooks)
    from evorobo.cli_hooks import CommandHooks

    hooks = CommandHooks(commands, bench)
    for s in found:
        s.add_commands(hooks)

    from evorobo.bench import scaling

    p = bench.add_parser("scaling", help="how a study's cost grows with its work (a table)",
                         description=scaling.__doc__.splitlines()[0])
    scaling.add_arguments(p, [s.slug for s in found if s.has_scaling])
    p.set_defaults(func=_bench_scaling)


def _bench_scaling(args) -> int:
    """`evorobo bench scaling STUDY` (evorobo.bench.scaling) on the study's `scaling_base()`."""
    from evorobo.bench import scaling
    from evorobo.studies.registry import load_study

    return scaling.run(args, lambda slug: load_study(slug).scaling_base())


def _runs_experiments(p) -> bool:
    """A study that runs experiments (it takes --workers) also takes --eval-workers."""
    opts = {o for a in p._actions for o in a.option_strings}
    return "--workers" in opts and "--eval-workers" not in opts


def _with_eval_workers(run):
    """`run(args)` with `--eval-workers N` the default of every experiment it runs."""
    def wrapped(args):
        n = options.check_eval_workers(getattr(args, "eval_workers", None))
        if n is None:
            return run(args)
        from evorobo.runs.batch import eval_workers

        with eval_workers(n):
            return run(args)

    wrapped.__wrapped__ = run
    return wrapped


def _reproduce(args) -> int:
    from evorobo.studies.reproduce import reproduce

    return reproduce(args.db, args.out, quick=args.quick, workers=args.workers, only=args.only,
                     quiet=args.quiet, as_json=args.json)

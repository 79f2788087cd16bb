"""`evorobo study NAME` (each study of the registry), `evorobo reproduce` (every study that takes
part, then the report), and `evorobo bench parallel` and `evorobo bench scaling STUDY`: their
timing lives in `evorobo.bench.parallel` and `evorobo.bench.scaling`, the studies' set-ups they
time are handed over from here (the bench floor imports no study).

A study is found through `evorobo.studies.registry` (the built-in ones and the `evorobo.studies`
entry points) and called through the study protocol (`evorobo.studies.protocol`): `HELP`,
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
    for s in studies(broken):
        p = study.add_parser(s.slug, help=s.help, description=s.help)
        s.module.add_arguments(p)
        if _runs_experiments(p):
            options.add_eval_workers(p)
        p.set_defaults(func=_with_eval_workers(s.module.run))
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

    p = bench.add_parser("parallel", help="one run's generations on 1 and 2 evaluation "
                         "workers: modular and pursuit (JSON)",
                         description="One run's generations scored on 1 and on 2 evaluation "
                                     "workers, side by side: a modular-robot run and pursuit "
                                     "runs at several populations (the break-even).")
    p.add_argument("--generations", type=int, default=20, help="modular run (default 20)")
    p.add_argument("--pursuit-generations", type=int, default=5)
    p.add_argument("--populations", default="50,100,300,1000,3000",
                   help="pursuit populations (comma-separated)")
    p.add_argument("--repeats", type=int, default=2, help="timings of each (median)")
    options.add_seed(p, 2026, "2026")
    options.add_quiet(p)
    options.add_json(p, "the default and only form")
    p.set_defaults(func=_bench_parallel)

    from evorobo.bench import scaling

    p = bench.add_parser("scaling", help="how a study's cost grows with its work (a table)",
                         description=scaling.__doc__.splitlines()[0])
    scaling.add_arguments(p, [s.slug for s in studies([])
                              if getattr(s.module, "scaling_base", None)])
    p.set_defaults(func=_bench_scaling)


def _bench_scaling(args) -> int:
    """`evorobo bench scaling STUDY` (evorobo.bench.scaling) on the study's `scaling_base()`."""
    from evorobo.bench import scaling
    from evorobo.studies.registry import load_study

    return scaling.run(args, lambda slug: load_study(slug).module.scaling_base())


def _bench_parallel(args) -> int:
    import json

    from evorobo.bench.parallel import bench_parallel
    from evorobo.errors import UserError

    for name in ("generations", "pursuit_generations", "repeats"):
        if getattr(args, name) < 1:
            raise UserError(f"--{name.replace('_', '-')}: must be at least 1, got "
                            f"{getattr(args, name)}")
    try:
        pops = tuple(int(x) for x in args.populations.split(",") if x.strip())
    except ValueError:
        raise UserError(f"--populations: expected comma-separated integers, got "
                        f"{args.populations!r}") from None
    if not pops or min(pops) < 2:
        raise UserError(f"--populations: each must be at least 2, got {args.populations!r}")
    options.check_seed(args.seed)
    out = bench_parallel(args.generations, args.repeats, args.pursuit_generations, pops,
                         args.seed, args.quiet, modular_config=modular_config,
                         pursuit_config=pursuit_config)
    print(json.dumps(out, indent=2))
    return 0


def modular_config(generations: int, seed: int, cache: bool = False) -> dict:
    """The modular study's plane set-up; `cache` False: the episode cache off, so every genome
    is simulated (as a new task's would be; the study's runs keep it on, and their later
    generations then mostly repeat bodies already simulated)."""
    from evorobo.studies.modular import raw_config

    raw = raw_config("plane", False, 1, seed)
    raw["experiment"]["name"] = "bench-parallel-modular"
    raw["evolution"]["generations"] = generations
    if not cache:
        raw["task"]["cache_size"] = 0
    return raw


def pursuit_config(generations: int, population: int, seed: int) -> dict:
    """The pursuit run `bench parallel` times: the symmetry study's Case A config at `population`
    and `generations`."""
    from evorobo.studies.symmetry import FULL, raw_config

    raw = raw_config(FULL, f"bench-parallel-pursuit-p{population}", "A", 0, 1)
    raw["experiment"]["seed"] = seed
    raw["evolution"].update(generations=generations, population=population)
    return raw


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

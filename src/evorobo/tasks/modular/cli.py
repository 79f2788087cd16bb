"""`evorobo bench modular` (the study itself is `evorobo study modular`, via studies/cli.py)."""

from __future__ import annotations

from evorobo.options import dumps


def register(commands, bench, study) -> None:
    p = bench.add_parser("modular", help="cube-module robots: evorobo's episodes vs bare MuJoCo")
    from evorobo import options

    options.add_json(p, "the default is a table")
    p.add_argument("--modules", type=int, default=8)
    p.add_argument("--duration", type=float, default=10.0, help="episode length (s)")
    p.add_argument("--repeats", type=int, default=5)
    p.set_defaults(func=_bench)


def _bench(args) -> int:

    from evorobo.errors import UserError

    if not 2 <= args.modules <= 20:
        raise UserError("--modules: must be in 2..20")
    if not 0 < args.duration <= 600 or args.repeats < 1:
        raise UserError("--duration must be in (0, 600] and --repeats >= 1")
    from evorobo.tasks.modular.bench import run_bench

    res = run_bench(args.modules, args.duration, args.repeats)
    if args.json:
        print(dumps(res, indent=1))
    else:
        for k, v in res.items():
            print(f"{k:36s} {v:.4g}" if isinstance(v, float) else f"{k:36s} {v}")
    return 0

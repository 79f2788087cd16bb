"""`evorobo bench strategies`: each strategy's ask + tell against its library (JSON), on the
`external` task (scores computed outside the timed part)."""

from __future__ import annotations

import argparse
import json


def register(commands, bench, study) -> None:
    from evorobo import options
    from evorobo.tasks.external import bench as strategy_bench

    p = bench.add_parser("strategies", help="CMA-ES, MAP-Elites, NSGA-II: ask + tell against "
                                            "pycma, pyribs, DEAP (JSON)",
                         description=strategy_bench.__doc__.splitlines()[0])
    p.add_argument("--generations", type=int, default=50, help="generations a block (50)")
    p.add_argument("--blocks", type=int, default=7, help="alternating blocks a side (7)")
    p.add_argument("--quick", action="store_true", help="only the small cases")
    options.add_quiet(p)
    options.add_json(p, "the default and only form")
    p.set_defaults(func=_bench)


def _bench(args: argparse.Namespace) -> int:
    from evorobo.errors import UserError
    from evorobo.evolve.strategies.base import library
    from evorobo.options import status_console
    from evorobo.tasks.external import bench

    if args.generations < 1 or args.blocks < 1:
        raise UserError("--generations and --blocks: must be at least 1")
    library("cma", "cmaes", "CMA-ES")
    library("ribs", "qd", "MAP-Elites")
    con = None if args.quiet else status_console()
    out = bench.run(args.generations, args.blocks, quick=args.quick,
                    progress=None if con is None else (lambda s: con.print(s, markup=False)))
    print(json.dumps(out, indent=1))
    return 0

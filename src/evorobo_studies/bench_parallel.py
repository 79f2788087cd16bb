"""`evorobo bench parallel`: one run's generations scored on 1 and on 2 evaluation workers, a
modular-robot run and pursuit runs of the symmetry study's set-up. The timing lives in the
engine (`evorobo.bench.parallel`); the set-ups it times are the studies' and are handed over
from here. Registered by the modular study's `add_commands` (`evorobo.cli_hooks`).
"""

from __future__ import annotations

from evorobo import options


def add_commands(hooks) -> None:
    """Add `evorobo bench parallel` (`hooks`: an `evorobo.cli_hooks.CommandHooks`)."""
    p = hooks.bench.add_parser("parallel", help="one run's generations on 1 and 2 evaluation "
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
    from evorobo_studies.modular import raw_config

    raw = raw_config("plane", False, 1, seed)
    raw["experiment"]["name"] = "bench-parallel-modular"
    raw["evolution"]["generations"] = generations
    if not cache:
        raw["task"]["cache_size"] = 0
    return raw


def pursuit_config(generations: int, population: int, seed: int) -> dict:
    """The pursuit run `bench parallel` times: the symmetry study's Case A config at `population`
    and `generations`."""
    from evorobo_studies.symmetry import FULL, raw_config

    raw = raw_config(FULL, f"bench-parallel-pursuit-p{population}", "A", 0, 1)
    raw["experiment"]["seed"] = seed
    raw["evolution"].update(generations=generations, population=population)
    return raw

"""`evorobo study modular`: cube-module robots, a Messy GA on the plane and GP on stairs.

The chapter (Tohge, Shimada, Iba; only its conclusion is in the source) reports that the Messy
GA's plane robot rotated its body by extending legs perpendicular to the rotation axis, and that
GP's stair robot fitted the stair gap with a flat or hook-shaped support at its back. This study
runs both set-ups through the batch runner (results in the same store as the other studies),
then measures the descriptors of the best bodies (`evorobo.tasks.modular.analysis`) and reports
how often those findings appear among each run's final elites, with fitness curves, a picture
and a GIF of each run's best robot.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from evorobo.options import dumps
from evorobo.studies.modular_presets import (  # noqa: F401  (the study's presets, re-exported)
    FULL,
    QUICK,
    RUNS,
    SEED,
    raw_config,
    variant,
)

HELP = "cube-module robots in MuJoCo: Messy GA on a plane, GP on stairs"

# The study protocol (evorobo.studies.protocol): its report page and its place in `reproduce`.
TITLE = 'Modular: cube-module robots'
SUMMARY = ("Tohge, Shimada, Iba: robots of cubic modules in a 3-D physics simulator; a Messy GA "
           "evolves a robot that moves on a plane, GP a robot that climbs stairs.")
COMMAND = "evorobo study modular --quick"
PREFIXES = ('modular-',)
REPRODUCE = True


def report_section(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """Its report page (evorobo.studies.modular_section)."""
    from evorobo.studies.modular_section import section

    return section(db, names, data, figdir)


def scaling_base() -> dict:
    """A small experiment for `evorobo bench scaling modular` (enough work to be measured: a
    point takes seconds on a shared 2-core machine)."""
    # the evaluator remembers episodes of genomes it has seen; off, so that every evaluation
    # is simulated (the study runs with it on)
    return {"config": raw_config("plane", True, 2, 1),
            "set": {"experiment.runs": 2, "evolution.generations": 3, "task.duration": 3.0,
                    "task.cache_size": 0},
            "vary": "evolution.population=6,12,24"}

def add_arguments(p) -> None:
    p.add_argument("--quick", action="store_true",
                   help=f"small runs (population {QUICK['population']}, {QUICK['generations']} "
                        f"generations, {QUICK['duration']:g} s episodes)")
    p.add_argument("--task", choices=("plane", "stairs", "both"), default="both")
    from evorobo import options

    options.add_db(p)
    options.add_workers(p)
    p.add_argument("--runs", type=int, default=None,
                   help=f"runs per task (default {RUNS}; quick 1)")
    options.add_seed(p, SEED, f"the study's, {SEED}; another seed names the experiments after "
                              "it")
    p.add_argument("--out", type=Path, default=None,
                   help="figures and summary (default results/modular[-quick]/)")
    p.add_argument("--no-media", action="store_true", help="skip the pictures and GIFs")
    p.add_argument("--gifs", type=int, default=3, help="GIFs of the N best runs per task")
    p.add_argument("--analyse", action="store_true",
                   help="run nothing: analyse the finished runs in --db with the configs "
                        "stored there")
    options.add_set(p)  # the experiment name gets the overrides as a suffix (see variant)
    options.add_quiet(p)
    g = p.add_argument_group(
        "hand-built robots (evorobo.studies.modular_handbuilt)",
        "--hand-built runs CMA-ES on the controllers of the hand-built bodies (the body fixed) "
        "instead of evolving bodies; --runs is then CMA-ES runs per body (default "
        "3), --out defaults to results/modular-handbuilt/, and --analyse analyses the runs "
        "already in --out")
    g.add_argument("--hand-built", action="store_true",
                   help="optimise the hand-built robots' controllers with CMA-ES")
    g.add_argument("--budget", type=int, default=None,
                   help="evaluations per CMA-ES run (default 3600, the study's per run; "
                        "quick 96)")
    g.add_argument("--bodies", default=None, metavar="NAME,...",
                   help="only these hand-built bodies (default: all of --task)")
    g.add_argument("--evolved", type=Path, action="append", default=[], metavar="SUMMARY",
                   help="an evolved experiment's *-summary.json to compare with (repeatable; "
                        "with --step-study also a handbuilt-summary.json)")
    g.add_argument("--step-study", action="store_true",
                   help="the integration step study instead (evorobo.studies.modular_steps): "
                        "random genomes (--runs per task, default 50) and the robots of "
                        "--evolved at 1, 2, 4 and 5 ms; --out defaults to "
                        "results/modular-steps/")


def stored_config(db: Path, name: str) -> dict:
    """The resolved config an experiment was run with, from the store."""
    from evorobo.errors import UserError
    from evorobo.runs.store import Store

    if not Path(db).exists():
        raise UserError(f"--db: {db} does not exist")
    with Store(db, readonly=True) as store:
        exps = store.experiments()
    row = exps[exps["name"] == name]
    if row.empty:
        raise UserError(f"--analyse: no experiment {name!r} in {db}")
    cfg = row.iloc[0]["config"]
    return json.loads(cfg) if isinstance(cfg, str) else cfg


def run(args) -> int:
    from evorobo.errors import UserError

    if args.hand_built and args.step_study:
        raise UserError("--hand-built and --step-study: choose one")
    if args.hand_built:
        from evorobo.studies.modular_handbuilt import run_command

        return run_command(args)
    if args.step_study:
        from evorobo.studies.modular_steps import run_command as step_command

        if args.analyse:
            raise UserError("--analyse: the step study has nothing stored to analyse")
        return step_command(args)
    for flag in ("budget", "bodies"):
        if getattr(args, flag) is not None:
            raise UserError(f"--{flag}: only with --hand-built")
    if args.evolved:
        raise UserError("--evolved: only with --hand-built or --step-study")
    from evorobo.options import check_seed, check_workers
    from evorobo.runs.batch import run_experiment
    from evorobo.tasks.resolve import resolve_config

    check_workers(args.workers)
    check_seed(args.seed)
    if args.gifs < 0:
        raise UserError("--gifs: must be at least 0")
    runs = args.runs if args.runs is not None else (1 if args.quick else RUNS)
    if runs < 1:
        raise UserError("--runs: must be at least 1")
    tasks = ("plane", "stairs") if args.task == "both" else (args.task,)
    out = args.out or Path("results") / ("modular-quick" if args.quick else "modular")
    # every config is resolved before anything is run or written
    sets = list(args.set) + ([] if args.seed == SEED else [f"experiment.seed={args.seed}"])
    configs = {task: resolve_config(variant(raw_config(task, args.quick, runs, SEED), sets))
               for task in tasks}
    if args.analyse:
        configs = {task: stored_config(args.db, c["experiment"]["name"])
                   for task, c in configs.items()}
    summaries = {}
    for task, config in configs.items():
        t0 = time.perf_counter()
        if not args.analyse:
            run_experiment(config, args.db, workers=args.workers,
                           quiet=getattr(args, "quiet", False))
        wall = time.perf_counter() - t0
        from evorobo.studies.modular_report import analyse_experiment

        summaries[task] = analyse_experiment(args.db, config, out, media=not args.no_media,
                                             gifs=args.gifs,
                                             progress=not getattr(args, "quiet", False))
        summaries[task]["wall_seconds_this_command"] = wall
    from evorobo.files import ensure_dir, write_texts

    ensure_dir(out)
    write_texts({out / "summary.json": dumps(summaries, indent=1)}, inputs=[args.db])
    from evorobo.studies.modular_report import print_summary

    print_summary(summaries)  # the result: printed with --quiet too
    return 0

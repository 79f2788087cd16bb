"""The modular study as a `Study` (`evorobo.studies.protocol`): what the CLI, `evorobo
reproduce` and the report know of it (`STUDY`, the entry point), its command (the options and
`run`, on the study driver's pieces, `evorobo.studies.driver`) and its recipe for the driver
(`RECIPE`). The work is elsewhere in the package: the plan (`plan`), the analysis of the stored
runs (`analysis`, with its tables and the body measures); `--hand-built` is `handbuilt`,
`--rescore` is `rescore`, `--step-study` is `steps`. Its options are its own, not
`driver.add_options`: `--analyse`, `--seed` defaulting to the study's seed and the hand-built
and step studies' options have been its command line since before the driver."""

from __future__ import annotations

import functools
import time
from pathlib import Path

from evorobo.studies import driver
from evorobo.studies.protocol import Study
from evorobo_studies import on_call
from evorobo_studies.modular.presets import QUICK, RUNS, SEED


@functools.cache
def recipe() -> driver.Recipe:
    """The study for the driver (`RECIPE`): experiments `modular-TASK[-quick]`, runs stored in
    segments of the batch runner's default length. Its command keeps its own options
    (`--analyse`, `--seed` defaulting to the study's, the hand-built and step studies) and runs
    each task's experiment then analyses it, one task after the other. Built on first use: the
    batch runner, whose segment length it takes, is not imported where the CLI only lists the
    study."""
    from evorobo.runs.batch import SEGMENT_GENERATIONS
    from evorobo_studies.modular import analysis, plan
    from evorobo_studies.modular.presets import FULL_PARAMS, QUICK_PARAMS

    return driver.Recipe(name="modular", title="modular study",
                         presets=driver.Presets(full=FULL_PARAMS, quick=QUICK_PARAMS),
                         plan=plan.specs, analyse=analysis.analyse, files=analysis.files,
                         min_runs=1, max_segment=SEGMENT_GENERATIONS)


def __getattr__(name: str):
    if name == "RECIPE":  # `evorobo_studies.modular.study.RECIPE`: `recipe()`
        return recipe()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class ModularStudy(Study):
    """`evorobo study modular`, and `evorobo bench parallel`."""

    report_page = on_call("evorobo_studies.modular.page:report_page")
    add_commands = on_call("evorobo_studies.bench_parallel:add_commands")

    def add_arguments(self, p) -> None:
        """The options of `evorobo study modular` (with the hand-built and step studies')."""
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
                       help="figures and summary (default: modular[-quick]/ next to --db)")
        p.add_argument("--no-media", action="store_true", help="skip the pictures and GIFs")
        p.add_argument("--gifs", type=int, default=3, help="GIFs of the N best runs per task")
        p.add_argument("--analyse", action="store_true",
                       help="run nothing: analyse the finished runs in --db with the configs "
                            "stored there")
        options.add_set(p)  # the experiment name gets the overrides as a suffix (see variant)
        options.add_quiet(p)
        g = p.add_argument_group(
            "hand-built robots (evorobo_studies.modular.handbuilt)",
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
        g.add_argument("--rescore", action="store_true",
                       help="re-score stored best robots under perturbation "
                            "(evorobo_studies.modular.rescore): every finished run's best in --db "
                            "(when it exists), the robots of each --evolved summary (evolved or "
                            "hand-built) and with --stored the package's hand-built bests, each in "
                            "every cell of the grid (default 1/2/4 ms x friction 0.8/1.0/1.2 x 3 "
                            "start poses; --set task.robust_*=... changes it); --out defaults to "
                            "results/modular-rescore/")
        g.add_argument("--stored", action="store_true",
                       help="with --rescore: also the hand-built bests kept in the package")
        g.add_argument("--step-study", action="store_true",
                       help="the integration step study instead (evorobo_studies.modular.steps): "
                            "random genomes (--runs per task, default 50) and the robots of "
                            "--evolved at 1, 2, 4 and 5 ms; --out defaults to "
                            "results/modular-steps/")

    def run(self, args) -> int:
        """`evorobo study modular`: check the options, run (resuming) each task's experiment,
        analyse it, write summary.json beside the per-experiment files and print the tables; or the
        hand-built robots (`--hand-built`) or the step study (`--step-study`)."""
        from evorobo.errors import UserError

        if sum(map(bool, (args.hand_built, args.step_study, args.rescore))) > 1:
            raise UserError("--hand-built, --step-study and --rescore: choose one")
        if args.stored and not args.rescore:
            raise UserError("--stored: only with --rescore")
        which = next((f for f, on in (("--hand-built", args.hand_built),
                                      ("--step-study", args.step_study),
                                      ("--rescore", args.rescore)) if on), None)
        if getattr(args, "eval_workers", None) is not None and which is not None:
            # refused rather than ignored: none of them runs evolutionary experiments, whose
            # generations --eval-workers shares out (their jobs each take one process, --workers
            # of them at once)
            raise UserError(f"--eval-workers: not used by {which}, which runs no evolutionary "
                            "experiments" + (" (--workers N runs N of its jobs at once)"
                                             if which != "--step-study" else ""))
        if args.rescore:
            from evorobo_studies.modular.rescore.analysis import run_command as rescore_command

            if args.analyse:
                raise UserError("--analyse: --rescore re-reads its finished robots itself")
            return rescore_command(args)
        if args.hand_built:
            from evorobo_studies.modular.handbuilt.analysis import run_command

            return run_command(args)
        if args.step_study:
            from evorobo_studies.modular.steps.analysis import run_command as step_command

            if args.analyse:
                raise UserError("--analyse: the step study has nothing stored to analyse")
            return step_command(args)
        for flag in ("budget", "bodies"):
            if getattr(args, flag) is not None:
                raise UserError(f"--{flag}: only with --hand-built")
        if args.evolved:
            raise UserError("--evolved: only with --hand-built, --step-study or --rescore")
        import dataclasses

        from evorobo.options import check_seed, check_workers
        from evorobo_studies.modular.analysis.tables import print_summary
        from evorobo_studies.modular.plan import stored_config, tasks_of

        check_workers(args.workers)
        check_seed(args.seed)
        if args.gifs < 0:
            raise UserError("--gifs: must be at least 0")
        RECIPE = recipe()
        preset = RECIPE.presets.quick if args.quick else RECIPE.presets.full
        runs = args.runs if args.runs is not None else preset.runs
        if runs < RECIPE.min_runs:
            raise UserError(f"--runs: must be at least {RECIPE.min_runs}")
        out = args.out or Path(args.db).parent / ("modular-quick" if args.quick else "modular")
        params = dataclasses.replace(preset, runs=runs, seed=args.seed, tasks=tasks_of(args.task),
                                     sets=tuple(args.set))
        # every config is resolved before anything is run or written
        specs = RECIPE.plan(params, RECIPE.name)
        if args.analyse:
            specs = [{**s, "config": stored_config(args.db, s["name"])} for s in specs]
        quiet = getattr(args, "quiet", False)
        summaries = {}
        for spec in specs:  # each task run, then analysed, before the next
            t0 = time.perf_counter()
            if not args.analyse:
                driver.run_plan([spec], args.db, args.workers, quiet=quiet, title=None,
                                max_segment=RECIPE.max_segment)  # one at a time: no "1/1" line
            wall = time.perf_counter() - t0
            summaries.update(driver.analysed(
                lambda spec=spec: RECIPE.analyse(args.db, [spec], params, out,
                                                media=not args.no_media, gifs=args.gifs,
                                                progress=not quiet), args.db))
            summaries[spec["task"]]["wall_seconds_this_command"] = wall
        driver.write_files(out, RECIPE.files(summaries), args.db)
        print_summary(summaries)  # the result: printed with --quiet too
        return 0

    def scaling_base(self) -> dict:
        """A small experiment for `evorobo bench scaling modular` (enough work to be measured:
        a point takes seconds on a shared 2-core machine)."""
        from evorobo_studies.modular.presets import raw_config

        # the evaluator remembers episodes of genomes it has seen; off, so that every
        # evaluation is simulated (the study runs with it on)
        return {"config": raw_config("plane", True, 2, 1),
                "set": {"experiment.runs": 2, "evolution.generations": 3,
                        "task.duration": 3.0, "task.cache_size": 0},
                "vary": "evolution.population=6,12,24"}


STUDY = ModularStudy(
    "modular", "cube-module robots in MuJoCo: Messy GA on a plane, GP on stairs",
    title="Modular: cube-module robots",
    summary=("Tohge, Shimada, Iba: robots of cubic modules in a 3-D physics simulator; a "
             "Messy GA evolves a robot that moves on a plane, GP a robot that climbs stairs."),
    command="evorobo study modular --quick", prefixes=("modular-",), reproduce=True, order=30)
"""The modular study (the `evorobo.studies` entry point `modular`)."""

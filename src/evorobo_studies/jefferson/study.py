"""The Jefferson study as a `Study` (`evorobo.studies.protocol`): what the CLI and the report
know of it (`STUDY`, the entry point), its options (`add_arguments`: the shared ones and one per
setting of the experiment) and `run` (the experiment run or resumed, analysed from the store,
its files written together)."""

from __future__ import annotations

import argparse
from pathlib import Path

from evorobo.studies.protocol import Study
from evorobo_studies import on_call
from evorobo_studies.jefferson.plan import config
from evorobo_studies.jefferson.presets import SEED


class JeffersonStudy(Study):
    """`evorobo study jefferson`."""

    report_page = on_call("evorobo_studies.jefferson.page:report_page")

    def add_arguments(self, p: argparse.ArgumentParser) -> None:
        """The study's options: the shared ones, and one per setting of the experiment (each a
        config key of `presets.OPTIONS`)."""
        from evorobo import options

        p.add_argument("--quick", action="store_true",
                       help="a small version (1,024 ants, 15 generations)")
        options.add_db(p)
        options.add_workers(p)
        options.add_eval_workers(p)
        p.add_argument("--runs", type=int, default=None, help="independent runs (default 1)")
        p.add_argument("--population", type=int, default=None, help="ants (default 65,536)")
        p.add_argument("--states", type=int, default=None, help="FSM states (default 32)")
        p.add_argument("--generations", type=int, default=None,
                       help="generation limit, the initial one included (default 1,000)")
        p.add_argument("--trail", default=None, help="trail name or file (default johnmuir)")
        p.add_argument("--steps", type=int, default=None, help="time steps per ant (default 200)")
        options.add_seed(p, SEED, f"{SEED}; another seed names the experiment after it")
        p.add_argument("--selection", choices=("tournament", "roulette", "proportional",
                                               "truncation"),
                       default=None, help="tournament (default), roulette: fitness-proportionate "
                                          "on the food eaten (proportional: the same), or "
                                          "truncation: parents drawn uniformly from the best "
                                          "share (--truncation-ratio)")
        p.add_argument("--truncation-ratio", type=float, default=None,
                       help="with --selection truncation: the share of the population that breeds "
                            "(default 0.5)")
        p.add_argument("--tournament-size", type=int, default=None, help="default 3")
        p.add_argument("--elitism", type=int, default=None, help="default 1")
        p.add_argument("--mutation", type=float, default=None,
                       help="per-bit flip probability (default 1 / genome bits)")
        p.add_argument("--crossover", type=float, default=None,
                       help="probability of one-point crossover per pair (default 1); every child "
                            "is then mutated, crossed or not")
        p.add_argument("--no-stop", action="store_true",
                       help="run every generation, not only to the first perfect ant")
        options.add_set(p)
        p.add_argument("--analyse", action="store_true",
                       help="run nothing: analyse the experiment already in --db")
        p.add_argument("--out", type=Path, default=None,
                       help="folder for jefferson.json, jefferson.md and the figure (default: "
                            "jefferson[-quick]/ next to --db)")
        options.add_quiet(p)

    def run(self, args: argparse.Namespace) -> int:
        """Run (or resume) the experiment, analyse it from the store and write jefferson.json,
        jefferson.md and the figure together."""
        from evorobo.files import check_output_dir, ensure_dir, write_outputs
        from evorobo.options import check_eval_workers, check_seed, check_workers, dumps
        from evorobo.runs.batch import eval_workers, run_experiment
        from evorobo.studies import driver
        from evorobo_studies.jefferson import analysis

        check_workers(args.workers)
        check_seed(args.seed)
        check_eval_workers(args.eval_workers)
        cfg = config(args)
        out = args.out or Path(args.db).parent / ("jefferson-quick" if args.quick else "jefferson")
        check_output_dir(out)
        if args.analyse:
            cfg = analysis.stored_config(args.db, cfg["experiment"]["name"])
        else:
            with eval_workers(args.eval_workers):
                run_experiment(cfg, args.db, workers=args.workers, quiet=args.quiet)
        res = driver.analysed(lambda: analysis.analyse(args.db, cfg), args.db)
        fig_path = out / "jefferson_fitness.png"
        res["figure"] = str(fig_path)
        text = analysis.markdown(res)  # everything is made before anything is written
        data = dumps(res, indent=1)
        ensure_dir(out)
        # the three files together: a full disk or a bad path leaves none of them behind
        write_outputs([(out / "jefferson.json", lambda f: f.write(data), False),
                       (fig_path, lambda f: analysis.figure(res, f), True),
                       (out / "jefferson.md", lambda f: f.write(text), False)], inputs=[args.db])
        print(text)
        print(f"jefferson.json, jefferson.md and the figure in {out}")
        return 0


STUDY = JeffersonStudy(
    "jefferson",
    "Jefferson et al.'s Tracker: 65,536 FSM ants on John Muir, to the first perfect ant",
    title="Jefferson: 65,536 bit-string FSM ants on John Muir",
    summary=("Jefferson et al. (1991), Genesys/Tracker: a genetic algorithm on 453-bit strings "
             "encoding 32-state machines evolves an ant that eats all 89 pellets of the John "
             "Muir trail within 200 steps; how many states does that ant need?"),
    command="evorobo study jefferson --quick", prefixes=("jefferson",), order=40)
"""The Jefferson study (the `evorobo.studies` entry point `jefferson`)."""

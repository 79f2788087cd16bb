"""`evorobo study jefferson`: Jefferson et al. (1991) at their own scale, 65,536 bit-string FSM
ants (32 states, Genesys's 453-bit encoding) on the John Muir trail, fitness the food eaten in
200 time steps.

The study is one experiment of the normal engine: the ant task with `[genome] kind = "bits"`
(`evorobo.tasks.ant.bits`, varied by `evorobo.genomes.bits_space`), run by the batch runner into
the results store (`--db`; a killed command resumes where its last segment ended, and the
results do not depend on `--workers` or `--eval-workers`). Its analysis
(`evorobo.studies.jefferson_analysis`) reads the store: the fitness curves, the seconds a
generation took, and the first perfect ant, minimised (unreachable states removed, equivalent
states merged) and shrunk on the trail to say how many states it needs. What of the setup
comes from the public record and what is ours: docs/memory-study.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "Jefferson et al.'s Tracker: 65,536 FSM ants on John Muir, to the first perfect ant"

# The study protocol (evorobo.studies.protocol): its report page.
TITLE = "Jefferson: 65,536 bit-string FSM ants on John Muir"
SUMMARY = ("Jefferson et al. (1991), Genesys/Tracker: a genetic algorithm on 453-bit strings "
           "encoding 32-state machines evolves an ant that eats all 89 pellets of the John Muir "
           "trail within 200 steps; how many states does that ant need?")
COMMAND = "evorobo study jefferson --quick"
PREFIXES = ("jefferson",)

SEED = 1991
DEFAULT_OUT = Path("results") / "jefferson"

# Ours where the record is silent (selection, elitism, rates): docs/memory-study.md.
FULL = {
    "task": {"kind": "ant", "trail": "johnmuir", "steps": 200},
    "genome": {"kind": "bits", "states": 32},
    "evolution": {"population": 65_536, "generations": 1000, "selection": "tournament",
                  "tournament_size": 3, "crossover": 1.0, "mutation": 0.0, "elitism": 1,
                  "top_k": 10},
}
QUICK = {"population": 1024, "generations": 15}

# option -> (config key, value for the config)
_OPTIONS = {
    "population": "evolution.population",
    "states": "genome.states",
    "generations": "evolution.generations",
    "trail": "task.trail",
    "steps": "task.steps",
    "selection": "evolution.selection",
    "tournament_size": "evolution.tournament_size",
    "elitism": "evolution.elitism",
    "mutation": "genome.bit_rate",
    "crossover": "evolution.crossover",
    "runs": "experiment.runs",
}


def add_arguments(p: argparse.ArgumentParser) -> None:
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
    p.add_argument("--selection", choices=("tournament", "roulette", "proportional"),
                   default=None, help="tournament (default) or roulette: fitness-proportionate "
                                      "on the food eaten (proportional: the same)")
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
                   help=f"folder for jefferson.json, jefferson.md and the figure (default "
                        f"{DEFAULT_OUT}[-quick])")
    options.add_quiet(p)


def overrides(args: argparse.Namespace) -> list[str]:
    """The `section.key=value` overrides the options make (they also name the experiment)."""
    out = []
    for opt, key in _OPTIONS.items():
        v = getattr(args, opt, None)
        if v is None:
            continue
        if opt == "selection" and v == "proportional":
            v = "roulette"
        if opt == "crossover":  # every child not crossed is mutated (the classic GA)
            out += [f"{key}={float(v)!r}", f"evolution.mutation={round(1.0 - float(v), 12)!r}"]
            continue
        out.append(f"{key}={v}")
    if args.no_stop:
        out.append("evolution.stop_at_success=false")
    if args.seed != SEED:
        out.append(f"experiment.seed={args.seed}")
    return out + list(args.set)


def raw_config(quick: bool, sets: list[str]) -> dict:
    """The study's experiment: the preset, then `sets` (its name records them)."""
    from evorobo.config import apply_overrides

    cfg = {"experiment": {"name": "jefferson-quick" if quick else "jefferson", "seed": SEED,
                          "runs": 1,
                          "description": "Jefferson et al. (1991): bit-string FSM ants"},
           **{k: dict(v) for k, v in FULL.items()}}
    if quick:
        cfg["evolution"].update(QUICK)
    if sets:
        cfg = apply_overrides(cfg, sets)
        cfg["experiment"]["name"] += "-" + "-".join(s.replace(" ", "") for s in sets)
    return cfg


def config(args: argparse.Namespace) -> dict:
    """The resolved config of the options (a bad value: a one-line UserError)."""
    from evorobo.errors import UserError
    from evorobo.tasks.resolve import resolve_config

    try:
        sets = overrides(args)
        return resolve_config(raw_config(args.quick, sets))
    except UserError as exc:
        flags = {v: k for k, v in _OPTIONS.items()}
        key = str(exc).split(":", 1)[0]
        flag = flags.get(key)
        if flag is not None and getattr(args, flag, None) is not None:
            raise UserError(f"--{flag.replace('_', '-')}: {exc}") from None
        raise


def run(args: argparse.Namespace) -> int:
    from evorobo.files import check_output_dir, ensure_dir, write_outputs
    from evorobo.options import check_eval_workers, check_seed, check_workers, dumps
    from evorobo.runs.batch import eval_workers, run_experiment
    from evorobo.studies import jefferson_analysis as analysis

    check_workers(args.workers)
    check_seed(args.seed)
    check_eval_workers(args.eval_workers)
    cfg = config(args)
    out = args.out or (DEFAULT_OUT.with_name("jefferson-quick") if args.quick else DEFAULT_OUT)
    check_output_dir(out)
    if args.analyse:
        cfg = analysis.stored_config(args.db, cfg["experiment"]["name"])
    else:
        with eval_workers(args.eval_workers):
            run_experiment(cfg, args.db, workers=args.workers, quiet=args.quiet)
    res = analysis.analyse(args.db, cfg)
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


def report_section(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """Its report page (evorobo.studies.jefferson_section)."""
    from evorobo.studies.jefferson_section import section

    return section(db, names, data, figdir)

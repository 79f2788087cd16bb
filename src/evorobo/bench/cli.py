"""`evorobo bench ant|run|pursuit|modular|strategies`: the benchmarks against peers (`bench
parallel` and `bench scaling`, `evorobo.bench.parallel` and `evorobo.bench.scaling`, time the
studies' own set-ups and are registered with them: `bench scaling` by `evorobo.studies.cli`,
`bench parallel` by the book's modular study through `evorobo.cli_hooks`).

Each benchmark's options are declared once, with `config.param` (type, default, range, help):
`options.add_params` builds the parser's options from them and `options.checked` checks the
values before any work starts (one line naming the option, exit status 2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from evorobo import options
from evorobo.config import param
from evorobo.errors import UserError
from evorobo.options import add_params, checked, dumps
from evorobo.tasks.ant.cli import STEPS_MAX

if TYPE_CHECKING:
    import argparse
    from collections.abc import Iterable


@dataclass(frozen=True, kw_only=True)
class AntOptions:
    """`bench ant`: the ant kernel against DEAP on the same random programs."""

    programs: int = param(10_000, min=1)
    steps: int = param(600, min=1, max=STEPS_MAX)
    trail: str = param("santafe")
    deap_programs: int | None = param(None, min=1, help="time DEAP on fewer programs")
    repeats: int = param(7, min=1)


@dataclass(frozen=True, kw_only=True)
class RunOptions:
    """`bench run`: whole Santa Fe GP runs at Koza's settings against DEAP."""

    runs: int = param(20, min=1, help="evorobo runs (default 20)")
    deap_runs: int | None = param(None, min=0,
                                  help="DEAP runs to time (default: --runs; 0 skips DEAP)")


@dataclass(frozen=True, kw_only=True)
class PursuitOptions:
    """`bench pursuit`: the exact kernel against the RK4 kernel and a NumPy twin."""

    cases: str = param("A,B")
    dt: float | None = param(None, help="contact sub-interval of the new (exact) kernel, s "
                                        "(default: the chosen one, 0.05)")
    rk4_dt: str | None = param(None, help="step of the RK4 kernel, s, or A:0.05,B:0.02 "
                                          "(default: those)")
    genomes: int = param(300, min=2, max=100000, help="timing: population size")
    trials: int = param(5, min=1, max=1000, help="timing: trials per individual")
    accuracy_genomes: int = param(100, min=1, max=100000)
    accuracy_trials: int = param(4, min=1, max=1000)
    lanes: int = param(600, min=2, max=10**6, help="NumPy twin: lanes")
    seconds: float = param(20.0, min=0.1, max=3600.0, help="NumPy twin: seconds per lane")
    repeats: int = param(3, min=1, max=1000)
    seed: int = param(7, min=0, max=2**64 - 1)


@dataclass(frozen=True, kw_only=True)
class ModularOptions:
    """`bench modular`: evorobo's episodes against a bare MuJoCo loop."""

    modules: int = param(8, min=2, max=20)
    duration: float = param(10.0, min=0.0, max=600.0, min_open=True, help="episode length (s)")
    repeats: int = param(5, min=1)
    profile: bool = param(False, help="where an episode's time goes instead: contacts, solver, "
                                      "stage timers, the time step (a plane and a stairs body)")


@dataclass(frozen=True, kw_only=True)
class StrategyOptions:
    """`bench strategies`: each strategy's ask + tell against its library."""

    generations: int = param(50, min=1, help="generations a block (50)")
    blocks: int = param(7, min=1, help="alternating blocks a side (7)")
    quick: bool = param(False, help="only the small cases")


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction,
             study: argparse._SubParsersAction) -> None:
    """Add the benchmarks to the `bench` sub-commands."""
    from evorobo.tasks.pursuit.cli_options import MODEL_NAMES, Model

    b = bench.add_parser("ant", help="the ant kernel against DEAP (JSON)")
    add_params(b, AntOptions)
    options.add_seed(b, 2026, "2026; it draws the random programs")
    options.add_json(b, "the default and only form")
    b.set_defaults(func=_ant)

    b = bench.add_parser("run", help="Santa Fe GP runs at Koza's settings against DEAP (JSON)")
    add_params(b, RunOptions)
    options.add_workers(b)
    options.add_seed(b, 2024, "2024, the experiment seed")
    options.add_quiet(b)
    b.add_argument("--plot", metavar="PNG", default=None,
                   help="also draw best fitness and tree size per generation, both systems")
    options.add_json(b, "the default and only form")
    b.set_defaults(func=_run)

    b = bench.add_parser("pursuit", help="new kernel vs the RK4 kernel (robot-seconds/s, "
                                         "accuracy against 1 ms) and vs a NumPy twin")
    options.add_json(b, "the default and only form")
    add_params(b, PursuitOptions, tuple(n for n in PursuitOptions.__dataclass_fields__
                                        if n != "seed"))
    options.add_seed(b, 7, "7")
    add_params(b, Model, MODEL_NAMES)
    b.set_defaults(func=_pursuit)

    b = bench.add_parser("modular", help="cube-module robots: evorobo's episodes vs bare MuJoCo")
    options.add_json(b, "the default is a table")
    add_params(b, ModularOptions)
    b.set_defaults(func=_modular)

    from evorobo.bench import strategies

    b = bench.add_parser("strategies", help="CMA-ES, MAP-Elites, NSGA-II: ask + tell against "
                                            "pycma, pyribs, DEAP (JSON)",
                         description=strategies.__doc__.splitlines()[0])
    add_params(b, StrategyOptions)
    options.add_quiet(b)
    options.add_json(b, "the default and only form")
    b.set_defaults(func=_strategies)


def _ant(args) -> int:
    from evorobo.bench.ant import bench_ant

    o = checked(AntOptions, args)
    options.check_seed(args.seed)
    result = bench_ant(programs=o.programs, steps=o.steps, trail_name=o.trail,
                       deap_programs=o.deap_programs, repeats=o.repeats, seed=args.seed)
    print(dumps(result, indent=2))
    return 0


def _run(args) -> int:
    o = checked(RunOptions, args)
    options.check_workers(args.workers)
    options.check_seed(args.seed)
    if o.deap_runs != 0:
        try:
            import deap  # noqa: F401
        except ImportError:
            raise UserError("DEAP is not installed (pip install 'evorobo[bench]'), or use "
                            "--deap-runs 0") from None
    if args.plot is not None:  # before minutes of runs
        from pathlib import Path

        from evorobo.files import check_output

        check_output(args.plot, "--plot")
        if Path(args.plot).suffix.lower() not in ("", ".png", ".svg", ".pdf"):
            raise UserError(f"--plot: {args.plot}: give a .png, .svg or .pdf name")
    from evorobo.bench.ant_runs import bench_run

    out = bench_run(o.runs, o.deap_runs, args.workers, args.seed, args.quiet, args.plot)
    print(dumps(out, indent=2))
    return 0


def rk4_steps(text: str | None, cases: Iterable[str]) -> dict:
    """The RK4 kernel's step of each case from `--rk4-dt` (SECONDS, or A:SECONDS,B:SECONDS;
    None: the chosen steps)."""
    from evorobo.bench.pursuit import RK4_DT
    from evorobo.tasks.pursuit.cli_options import step

    if text is None:
        return {c: RK4_DT[c] for c in cases}
    out = {}
    parts = str(text).split(",")
    if len(parts) == 1 and ":" not in parts[0]:
        parts = [f"{c}:{parts[0]}" for c in cases]
    for part in parts:
        case, sep, value = part.partition(":")
        if not sep:
            raise UserError(f"--rk4-dt: expected SECONDS or A:SECONDS,B:SECONDS, got {text!r}")
        case = case.strip().upper()
        if case not in RK4_DT:
            raise UserError(f"--rk4-dt: unknown case {case!r} (choose A or B)")
        out[case] = step("--rk4-dt", value)
    return {c: out.get(c, RK4_DT[c]) for c in cases}


def _pursuit(args) -> int:
    from evorobo.bench.pursuit import run_bench
    from evorobo.tasks.pursuit.cli_options import EXACT_DT, Model, cases_of, step

    o = checked(PursuitOptions, args)
    model = checked(Model, args)
    cases = cases_of(o.cases, "--cases")
    dt = EXACT_DT if o.dt is None else step("--dt", o.dt)
    rk4_dt = rk4_steps(o.rk4_dt, cases)
    out = run_bench(cases=cases, dt=dt, rk4_dt=rk4_dt, genomes=o.genomes, trials=o.trials,
                    accuracy_genomes=o.accuracy_genomes, accuracy_trials=o.accuracy_trials,
                    lanes=o.lanes, seconds=o.seconds, repeats=o.repeats, seed=o.seed,
                    **model.arena_keys())
    print(dumps(out))
    return 0


def _modular(args) -> int:
    o = checked(ModularOptions, args)
    if o.profile:
        from evorobo.bench.modular import run_profile

        res = run_profile(o.repeats)
        print(dumps(res, indent=1) if args.json else profile_text(res))
        return 0
    from evorobo.bench.modular import run_bench

    res = run_bench(o.modules, o.duration, o.repeats)
    if args.json:
        print(dumps(res, indent=1))
    else:
        for k, v in res.items():
            print(f"{k:36s} {v:.4g}" if isinstance(v, float) else f"{k:36s} {v}")
    return 0


def profile_text(res: dict) -> str:
    """`bench modular --profile`'s result as a few lines a body."""
    out = []
    for name, r in res.items():
        if not isinstance(r, dict) or "us_per_step" not in r:
            continue
        out.append(f"{name}: {r['modules']} modules, {r['task']}, step {r['timestep'] * 1e3:g} ms")
        out.append(f"  us per step {r['us_per_step']:.2f}; without contacts "
                   f"{r['us_per_step_no_contacts']:.2f} (contacts: {100 * r['contact_share']:.0f} "
                   f"%); without the constraint solver {r['us_per_step_no_constraints']:.2f}")
        out.append(f"  contacts per step {r['contacts_per_step']:.1f}, solver iterations "
                   f"{r['solver_iterations_per_step']:.2f}")
        out.append("  stage shares: " + ", ".join(
            f"{k} {100 * v:.0f} %" for k, v in r["stage_shares"].items()))
        out.append("  by time step: " + ", ".join(
            f"{float(dt) * 1e3:g} ms: {v['episode_ms']:.0f} ms an episode"
            for dt, v in r["by_timestep"].items()))
    return "\n".join(out)


def _strategies(args) -> int:
    import json

    from evorobo.bench import strategies
    from evorobo.evolve.strategies.base import library
    from evorobo.options import status_console

    o = checked(StrategyOptions, args)
    library("cma", "cmaes", "CMA-ES")
    library("ribs", "qd", "MAP-Elites")
    con = None if args.quiet else status_console()
    out = strategies.run(o.generations, o.blocks, quick=o.quick,
                         progress=None if con is None else (lambda s: con.print(s, markup=False)))
    print(json.dumps(out, indent=1))
    return 0

"""`evorobo ant eval`, `evorobo bench ant` and `evorobo bench run` (whole Santa Fe runs against
DEAP)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from evorobo import options
from evorobo.errors import UserError
from evorobo.options import dumps


def register(commands, bench, study) -> None:
    ant = commands.add_parser("ant", help="the artificial ant: evaluate programs and FSMs")
    sub = ant.add_subparsers(dest="ant_command", metavar="ACTION")
    sub.required = True
    ev = sub.add_parser(
        "eval",
        help="evaluate Koza programs (one S-expression a line) or FSMs (one JSON a line)",
    )
    ev.add_argument("--trail", default="santafe", help="santafe, johnmuir, losaltos or a file")
    ev.add_argument("--steps", type=int, default=600, help="step limit (default 600)")
    src = ev.add_mutually_exclusive_group(required=True)
    src.add_argument("--programs", metavar="FILE", help="S-expressions, one a line ('-': stdin)")
    src.add_argument("--fsm", metavar="FILE", help="FSM JSON objects, one a line ('-': stdin)")
    ev.set_defaults(func=cmd_eval)

    b = bench.add_parser("ant", help="the ant kernel against DEAP (JSON)")
    b.add_argument("--programs", type=int, default=10_000)
    b.add_argument("--steps", type=int, default=600)
    b.add_argument("--trail", default="santafe")
    b.add_argument("--deap-programs", type=int, default=None, help="time DEAP on fewer programs")
    b.add_argument("--repeats", type=int, default=7)
    options.add_seed(b, 2026, "2026; it draws the random programs")
    options.add_json(b, "the default and only form")
    b.set_defaults(func=cmd_bench)

    b = bench.add_parser("run", help="Santa Fe GP runs at Koza's settings against DEAP (JSON)")
    b.add_argument("--runs", type=int, default=20, help="evorobo runs (default 20)")
    b.add_argument("--deap-runs", type=int, default=None,
                   help="DEAP runs to time (default: --runs; 0 skips DEAP)")
    options.add_workers(b)
    options.add_seed(b, 2024, "2024, the experiment seed")
    options.add_quiet(b)
    b.add_argument("--plot", metavar="PNG", default=None,
                   help="also draw best fitness and tree size per generation, both systems")
    options.add_json(b, "the default and only form")
    b.set_defaults(func=cmd_bench_run)


STEPS_MAX = 2**31 - 1  # the kernel counts steps in int32


def _steps(value: int, key: str = "--steps") -> int:
    if not 1 <= value <= STEPS_MAX:
        raise UserError(f"{key} must be in 1..{STEPS_MAX}, got {value}")
    return value


def _read_lines(name: str) -> list[str]:
    if name == "-":
        return sys.stdin.read().splitlines()
    path = Path(name)
    try:
        return path.read_text().splitlines()
    except FileNotFoundError:
        raise UserError(f"{name}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"{name}: cannot read it ({exc})") from None


def cmd_eval(args) -> int:
    import numpy as np

    from evorobo.tasks.ant.fsm_io import fsm_from_json, stack_fsms
    from evorobo.tasks.ant.kernel import run_programs, run_tables
    from evorobo.tasks.ant.programs import parse_program
    from evorobo.tasks.ant.trails import load_trail

    _steps(args.steps)
    trail = load_trail(args.trail)
    name = args.programs if args.programs is not None else args.fsm
    lines = _read_lines(name)
    parsed = []
    # Parse everything first: a bad line means nothing is printed.
    for n, line in enumerate(lines, start=1):
        if not line.strip():
            raise UserError(f"line {n}: empty line (expected one controller a line)")
        try:
            parsed.append(parse_program(line) if args.programs is not None else fsm_from_json(line))
        except UserError as exc:
            raise UserError(f"line {n}: {exc}") from None
    if not parsed:
        return 0
    if args.programs is not None:
        lengths = np.array([len(p) for p in parsed], dtype=np.int64)
        codes = np.zeros((len(parsed), int(lengths.max())), dtype=np.int16)
        for i, p in enumerate(parsed):
            codes[i, : len(p)] = p
        food, steps = run_programs(codes, lengths, trail, args.steps)
    else:
        tables, starts = stack_fsms(parsed)
        food, steps = run_tables(tables, trail, args.steps, starts)
    out = sys.stdout
    for f, s in zip(food.tolist(), steps.tolist()):
        out.write(json.dumps({"food": f, "steps": s}) + "\n")
    return 0


def cmd_bench(args) -> int:
    from evorobo.tasks.ant.bench import bench_ant

    for key in ("programs", "repeats"):
        if getattr(args, key) < 1:
            raise UserError(f"--{key} must be >= 1, got {getattr(args, key)}")
    if args.deap_programs is not None and args.deap_programs < 1:
        raise UserError(f"--deap-programs must be >= 1, got {args.deap_programs}")
    _steps(args.steps)
    options.check_seed(args.seed)
    result = bench_ant(
        programs=args.programs,
        steps=args.steps,
        trail_name=args.trail,
        deap_programs=args.deap_programs,
        repeats=args.repeats,
        seed=args.seed,
    )
    print(dumps(result, indent=2))
    return 0


def cmd_bench_run(args) -> int:
    if args.runs < 1:
        raise UserError(f"--runs: must be at least 1, got {args.runs}")
    if args.deap_runs is not None and args.deap_runs < 0:
        raise UserError(f"--deap-runs: must be >= 0, got {args.deap_runs}")
    if args.workers < 1:
        raise UserError(f"--workers: must be at least 1, got {args.workers}")
    if args.seed < 0:
        raise UserError(f"--seed: must be >= 0, got {args.seed}")
    if args.deap_runs != 0:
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
    from evorobo.tasks.ant.benchrun import bench_run

    out = bench_run(args.runs, args.deap_runs, args.workers, args.seed, args.quiet, args.plot)
    print(dumps(out, indent=2))
    return 0

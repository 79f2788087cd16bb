"""`evorobo ant eval` (the ant's benchmarks, `evorobo bench ant` and `evorobo bench run`, are in
`evorobo.bench.cli`)."""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.options import add_params, checked

if TYPE_CHECKING:
    import argparse

STEPS_MAX = 2**31 - 1  # the kernel counts steps in int32


@dataclass(frozen=True, kw_only=True)
class EvalOptions:
    """`ant eval`'s trail and step limit."""

    trail: str = param("santafe", help="santafe, johnmuir, losaltos or a file")
    steps: int = param(600, min=1, max=STEPS_MAX, help="step limit (default 600)")


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction,
             study: argparse._SubParsersAction) -> None:
    """Add `ant eval`."""
    ant = commands.add_parser("ant", help="the artificial ant: evaluate programs and FSMs")
    sub = ant.add_subparsers(dest="ant_command", metavar="ACTION")
    sub.required = True
    ev = sub.add_parser(
        "eval",
        help="evaluate Koza programs (one S-expression a line) or FSMs (one JSON a line)",
    )
    add_params(ev, EvalOptions)
    src = ev.add_mutually_exclusive_group(required=True)
    src.add_argument("--programs", metavar="FILE", help="S-expressions, one a line ('-': stdin)")
    src.add_argument("--fsm", metavar="FILE", help="FSM JSON objects, one a line ('-': stdin)")
    ev.set_defaults(func=cmd_eval)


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


def cmd_eval(args: argparse.Namespace) -> int:
    """`ant eval`: every line parsed first (a bad one: nothing printed), then one JSON line of
    food and steps a controller."""
    import numpy as np

    from evorobo.tasks.ant.fsm_io import fsm_from_json, stack_fsms
    from evorobo.tasks.ant.kernel import run_programs, run_tables
    from evorobo.tasks.ant.programs import parse_program
    from evorobo.tasks.ant.trails import load_trail

    o = checked(EvalOptions, args)
    trail = load_trail(o.trail)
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
        food, steps = run_programs(codes, lengths, trail, o.steps)
    else:
        tables, starts = stack_fsms(parsed)
        food, steps = run_tables(tables, trail, o.steps, starts)
    out = sys.stdout
    for f, s in zip(food.tolist(), steps.tolist()):
        out.write(json.dumps({"food": f, "steps": s}) + "\n")
    return 0

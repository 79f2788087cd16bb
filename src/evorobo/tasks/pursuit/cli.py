"""`evorobo pursuit table|eval|dt-study`: the arena's own commands (`show`, `classify` and
`landscape`, the symmetry study's analyses of the arena, are added by
the symmetry study through the command's hook, `evorobo.cli_hooks`; `evorobo bench pursuit` is
in `evorobo.bench.cli`).

Every option is declared once, in `cli_options` (`config.param`: type, default, range or
choices, help), and checked before any work starts: a bad value gets one line naming the option
and exit status 2, never a traceback, and leaves no file behind (outputs are written whole, to a
temporary name in the target folder, and renamed; on failure the temporary files are removed).
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

from evorobo import options
from evorobo.cli_hooks import open_subcommands
from evorobo.options import add_params, checked, dumps
from evorobo.tasks.pursuit import cli_options as opt

if TYPE_CHECKING:
    import argparse


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction,
             study: argparse._SubParsersAction) -> None:
    """Add `pursuit table|eval|dt-study`, its subcommands open to other packages (the symmetry
    study adds `show`, `classify`, `landscape` and `census`: `evorobo.cli_hooks`)."""
    p = commands.add_parser("pursuit", help="the symmetry study's arena: tables, evaluation")
    sub = p.add_subparsers(dest="pursuit", metavar="WHAT", parser_class=type(p))
    sub.required = True
    open_subcommands(p, sub)  # the symmetry study adds to `pursuit` (evorobo.cli_hooks)

    t = sub.add_parser("table", help="a tree's exact (L, R) -> action table as JSON")
    t.add_argument("--tree", required=True, help="S-expression, e.g. '(if (not L) TURN_L MOVE_F)'")
    t.set_defaults(func=_table)

    e = sub.add_parser("eval", help="evaluate one individual (Eq. 1 over N trials)")
    add_params(e, opt.Eval, (*opt.INDIVIDUAL_NAMES, "trials"))
    options.add_seed(e, 0, "0; it draws the trials and the sensors' errors")
    e.add_argument("--trace", help="CSV of every sensor sample of trial 0 (with the sensor "
                                   "readings and the action)")
    options.add_json(e, "fitness, table, per-trial values; the default is a short summary")
    e.set_defaults(func=_eval)


    d = sub.add_parser("dt-study", help="choose the integration step: fitness against a 1 ms "
                                        "RK4 step over random genomes")
    add_params(d, opt.DtStudy, ("case", "genomes", "trials", "integrator"))
    options.add_seed(d, 2024, "2024; it draws the genomes and the trials")
    add_params(d, opt.DtStudy, opt.MODEL_NAMES)
    d.set_defaults(func=_dt_study)


# -- commands -----------------------------------------------------------------------------------
def _table(args) -> int:
    from evorobo.tasks.pursuit.genome import parse_tree, table_json, table_of

    print(json.dumps(table_json(table_of(parse_tree(args.tree)))))
    return 0


def _eval(args) -> int:
    import numpy as np

    from evorobo.files import check_output, write_output
    from evorobo.tasks.pursuit import sim
    from evorobo.tasks.pursuit.genome import table_json

    o = checked(opt.Eval, args)
    arena, table, morph = o.robot()
    if args.trace:
        check_output(args.trace, "--trace")
    fit, ftr, dist = sim.evaluate(table[None], morph[None], arena, o.seed, o.trials)
    if args.trace:  # written whole (a temporary name, then a rename); a link written through
        _, _, rows = sim.trace(table, morph, arena, o.seed, trial=0, key=0)
        write_output(args.trace, lambda f: _write_trace(f, rows), "--trace")
    st = sim.setups(arena, o.seed, o.trials)
    out = {"case": arena.case, "fitness": float(fit[0]), "table": table_json(table),
           "trial_fitness": ftr[0].tolist(), "mean_distance": dist[0].tolist(),
           "trial_seconds": (st[:, 6] * arena.sample).tolist(), "dt": arena.dt,
           "integrator": arena.integrator, "sensor_axis": arena.sensor_axis,
           "target": arena.target, **arena.motor_reading(), "seed": o.seed}
    if args.json:
        print(dumps(out))
    else:
        trials = ", ".join(f"{f:.4g}" for f in out["trial_fitness"])
        print(f"case {arena.case}: fitness {out['fitness']:.6g} (lower is better) over "
              f"{o.trials} trial{'s' if o.trials != 1 else ''} [{trials}], mean distance "
              f"{float(np.mean(out['mean_distance'])):.3f} m, seed {o.seed}; table "
              f"{json.dumps(out['table'])}")
    return 0 if np.isfinite(fit[0]) else 1


TRACE_HEADER = ("time", "robot_x", "robot_y", "heading", "speed", "target_x", "target_y",
                "sensor_l", "sensor_r", "action")


def _write_trace(f, rows) -> None:
    from evorobo.tasks.pursuit.model import ACTIONS

    f.write(",".join(TRACE_HEADER) + "\n")
    for r in rows:
        f.write(",".join(f"{x:.9g}" for x in r[:7]) + f",{int(r[7])},{int(r[8])},"
                f"{ACTIONS[int(r[9])]}\n")


def _dt_study(args) -> int:
    from evorobo.tasks.pursuit.accuracy import step_study

    o = checked(opt.DtStudy, args)
    print(dumps(step_study(opt.case_of(o.case), o.genomes, o.trials, seed=o.seed,
                           integrator=o.integrator, **o.arena_keys())))
    return 0

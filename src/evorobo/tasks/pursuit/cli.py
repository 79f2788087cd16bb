"""`evorobo pursuit table|eval|show|classify|dt-study` and `evorobo bench pursuit`.

Every option is checked before any work starts: a bad value gets one line naming the option and
exit status 2, never a traceback, and leaves no file behind (outputs are written whole, to a
temporary name in the target folder, and renamed; on failure the temporary files are removed).
"""

from __future__ import annotations

import json
import math

from evorobo import options
from evorobo.options import dumps

SEED_MAX = 2**64 - 1
SECONDS_MAX = 3600.0
EXACT_DT = 0.05  # the exact kernel's contact sub-interval chosen by the step study (docs)


def register(commands, bench, study) -> None:
    p = commands.add_parser("pursuit", help="the symmetry study's arena: tables, evaluation")
    sub = p.add_subparsers(dest="pursuit", metavar="WHAT", parser_class=type(p))
    sub.required = True

    t = sub.add_parser("table", help="a tree's exact (L, R) -> action table as JSON")
    t.add_argument("--tree", required=True, help="S-expression, e.g. '(if (not L) TURN_L MOVE_F)'")
    t.set_defaults(func=_table)

    e = sub.add_parser("eval", help="evaluate one individual (Eq. 1 over N trials)")
    _individual_args(e)
    e.add_argument("--trials", type=int, default=4)
    options.add_seed(e, 0, "0; it draws the trials and the sensors' errors")
    e.add_argument("--trace", help="CSV of every sensor sample of trial 0 (with the sensor "
                                   "readings and the action)")
    options.add_json(e, "fitness, table, per-trial values; the default is a short summary")
    e.set_defaults(func=_eval)

    s = sub.add_parser("show", help="pictures of one individual: state-action space, "
                                    "trajectory, animation")
    _individual_args(s)
    options.add_seed(s, 0, "0; it draws the trial and the sensors' errors")
    s.add_argument("--out", default="pursuit", help="file name prefix")
    s.add_argument("--seconds", type=float, default=30.0)
    s.set_defaults(func=_show)

    c = sub.add_parser("classify", help="Type I / Type II of one robot on the sensor states it "
                                        "meets in traced trials")
    _individual_args(c)
    c.add_argument("--trials", type=int, default=5, help="traced trials (default 5)")
    options.add_seed(c, None, "the symmetry study's classification seed; it draws the trials")
    c.add_argument("--min-share", type=float, default=None,
                   help="share of the samples from which a sensor state counts as met "
                        "(default 0.01)")
    options.add_json(c, "type, sensors used, occupancy, regions, cross points, theta_cpa; the "
                        "default is a short summary")
    c.set_defaults(func=_classify)

    d = sub.add_parser("dt-study", help="choose the integration step: fitness against a 1 ms "
                                        "RK4 step over random genomes")
    d.add_argument("--case", default="A")
    d.add_argument("--genomes", type=int, default=100)
    d.add_argument("--trials", type=int, default=4)
    d.add_argument("--integrator", default="exact", help="exact (default) or rk4")
    options.add_seed(d, 2024, "2024; it draws the genomes and the trials")
    _model_args(d)
    d.set_defaults(func=_dt_study)

    ls = sub.add_parser("landscape", help="every decision table's optimum: the morphology of "
                                          "each of the 625 (L, R) -> action tables optimised "
                                          "by CMA-ES (needs pycma)")
    ls.add_argument("--case", default="A,B", help="A, B or A,B (default A,B)")
    ls.add_argument("--dt", type=float, default=None,
                    help="contact sub-interval, s (default: the symmetry study's, A 0.05, "
                         "B 0.02)")
    ls.add_argument("--budget", type=float, default=1.0,
                    help="scales the CMA-ES and sampling budgets (default 1: both cases in "
                         "about 8 minutes on a quiet 2-core machine)")
    ls.add_argument("--popsize", type=int, default=None,
                    help="CMA-ES's first population (default pycma's, 4 + 3 ln d)")
    ls.add_argument("--validate-trials", type=int, default=200,
                    help="fresh trials each optimum is re-measured on (at least 100)")
    ls.add_argument("--elites", default=None,
                    help="a symmetry study's summary.json whose final elites' fitness to draw "
                         "beside the landscape (default: the full study's stored summary)")
    ls.add_argument("--out", default=None, help="folder for landscape_A.json, landscape_B.json, "
                                                "landscape.png and landscape.md")
    options.add_seed(ls, 2020, "2020; it seeds the CMA-ES searches")
    options.add_quiet(ls)
    options.add_json(ls, "the landscape of each case; the default is a short table")
    _model_args(ls)
    ls.set_defaults(func=_landscape)

    b = bench.add_parser("pursuit", help="new kernel vs the RK4 kernel (robot-seconds/s, "
                                         "accuracy against 1 ms) and vs a NumPy twin")
    options.add_json(b, "the default and only form")
    b.add_argument("--cases", default="A,B")
    b.add_argument("--dt", type=float, default=None,
                   help="contact sub-interval of the new (exact) kernel, s (default: the "
                        "chosen one, 0.05)")
    b.add_argument("--rk4-dt", default=None,
                   help="step of the RK4 kernel, s, or A:0.05,B:0.02 (default: those)")
    b.add_argument("--genomes", type=int, default=300, help="timing: population size")
    b.add_argument("--trials", type=int, default=5, help="timing: trials per individual")
    b.add_argument("--accuracy-genomes", type=int, default=100)
    b.add_argument("--accuracy-trials", type=int, default=4)
    b.add_argument("--lanes", type=int, default=600, help="NumPy twin: lanes")
    b.add_argument("--seconds", type=float, default=20.0, help="NumPy twin: seconds per lane")
    b.add_argument("--repeats", type=int, default=3)
    options.add_seed(b, 7, "7")
    _model_args(b)
    b.set_defaults(func=_bench)


def _model_args(p) -> None:
    p.add_argument("--sensor-axis", default="radial", help="radial (default) or heading")
    p.add_argument("--target", default="two-wheeled", help="two-wheeled (default) or "
                                                           "heading-walk")
    motor_args(p)


def motor_args(p) -> None:
    """The robot's motor readings (model.py): --turn, --backward-speed, --stop."""
    p.add_argument("--turn", default="spin", help="the robot's turns: spin (in place, default) "
                                                  "or pivot (about the inner wheel)")
    p.add_argument("--backward-speed", type=float, default=1.0,
                   help="MOVE_B's speed as a fraction of MOVE_F's (default 1)")
    p.add_argument("--stop", default="coast", help="the robot's STOP: coast (default) or brake")


def _individual_args(p) -> None:
    p.add_argument("--case", default="A", help="A (robot 0.2, target 0.1 m/s) or B (reverse)")
    p.add_argument("--tree", required=True)
    p.add_argument("--morph", required=True, help="aL,bL,gL,aR,bR,gR in degrees")
    p.add_argument("--dt", type=float, default=None,
                   help="integration step, s (exact: the sub-interval while the bodies touch; "
                        "default 0.05; must divide 0.1)")
    p.add_argument("--integrator", default="exact", help="exact (default) or rk4")
    _model_args(p)


# -- checks -------------------------------------------------------------------------------------
def _case(text) -> str:
    from evorobo.errors import UserError
    from evorobo.tasks.pursuit.model import CASES

    case = str(text).upper()
    if case not in CASES:
        raise UserError(f"--case: unknown case {text!r} (choose A or B)")
    return case


def _choice(key: str, value, names) -> str:
    from evorobo.errors import UserError

    if value not in names:
        raise UserError(f"{key}: unknown value {value!r} (choose {' or '.join(names)})")
    return value


def _model(args) -> dict:
    from evorobo.tasks.pursuit.model import SENSOR_AXES, TARGETS

    return {"sensor_axis": _choice("--sensor-axis", args.sensor_axis, SENSOR_AXES),
            "target": _choice("--target", args.target, TARGETS), **motor(args)}


def motor(args) -> dict:
    """The checked motor readings of --turn, --backward-speed, --stop."""
    from evorobo.errors import UserError
    from evorobo.tasks.pursuit.model import STOPS, TURNS

    b = args.backward_speed
    if not (math.isfinite(b) and 0.0 <= b <= 1.0):
        raise UserError(f"--backward-speed must be a fraction of the forward speed in [0, 1], "
                        f"got {b:g}")
    return {"turn": _choice("--turn", args.turn, TURNS), "backward_speed": float(b),
            "stop": _choice("--stop", args.stop, STOPS)}


def _int_range(key: str, value: int, lo: int, hi: int) -> int:
    from evorobo.errors import UserError

    if not lo <= value <= hi:
        raise UserError(f"{key} must be in {lo}..{hi}, got {value}")
    return value


def _seed(value: int) -> int:
    return _int_range("--seed", value, 0, SEED_MAX)


def _seconds(key: str, value: float, lo: float = 0.1, hi: float = SECONDS_MAX) -> float:
    from evorobo.errors import UserError

    if not (math.isfinite(value) and lo <= value <= hi):
        raise UserError(f"{key} must be a number of seconds in [{lo:g}, {hi:g}], got {value:g}")
    return value


def _dt(key: str, value) -> float:
    from evorobo.tasks.pursuit.model import check_dt

    return check_dt(value, 0.1, key)


def _arena(args, **kw):
    from evorobo.tasks.pursuit.model import INTEGRATORS, Arena

    integ = _choice("--integrator", args.integrator, INTEGRATORS)
    dt = EXACT_DT if args.dt is None else _dt("--dt", args.dt)
    return Arena(_case(args.case), dt=dt, integrator=integ, **_model(args), **kw)


# -- commands -----------------------------------------------------------------------------------
def _table(args) -> int:
    from evorobo.tasks.pursuit.genome import parse_tree, table_json, table_of

    print(json.dumps(table_json(table_of(parse_tree(args.tree)))))
    return 0


def _eval(args) -> int:
    import numpy as np

    from evorobo.tasks.pursuit import sim
    from evorobo.tasks.pursuit.genome import parse_morph, parse_tree, table_json, table_of

    arena = _arena(args)
    table = table_of(parse_tree(args.tree))
    morph = parse_morph(args.morph)
    _int_range("--trials", args.trials, 1, 100000)
    _seed(args.seed)
    trace = _output_folder("--trace", args.trace) if args.trace else None
    fit, ftr, dist = sim.evaluate(table[None], morph[None], arena, args.seed, args.trials)
    if trace:
        _, _, rows = sim.trace(table, morph, arena, args.seed, trial=0, key=0)
        _write_whole("--trace", trace, lambda f: _write_trace(f, rows))
    st = sim.setups(arena, args.seed, args.trials)
    out = {"case": arena.case, "fitness": float(fit[0]), "table": table_json(table),
           "trial_fitness": ftr[0].tolist(), "mean_distance": dist[0].tolist(),
           "trial_seconds": (st[:, 6] * arena.sample).tolist(), "dt": arena.dt,
           "integrator": arena.integrator, "sensor_axis": arena.sensor_axis,
           "target": arena.target, **arena.motor_reading(), "seed": args.seed}
    if args.json:
        print(dumps(out))
    else:
        trials = ", ".join(f"{f:.4g}" for f in out["trial_fitness"])
        print(f"case {arena.case}: fitness {out['fitness']:.6g} (lower is better) over "
              f"{args.trials} trial{'s' if args.trials != 1 else ''} [{trials}], mean distance "
              f"{float(np.mean(out['mean_distance'])):.3f} m, seed {args.seed}; table "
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


def _output_folder(key: str, path):
    """The output path, after checking (`evorobo.files.check_output`) that its folder exists
    and is a folder, that the name can be looked up and that it is not a folder."""
    from pathlib import Path

    from evorobo.files import check_output

    check_output(path, key)
    return Path(path)


def _write_whole(key: str, path, write) -> None:
    """Write a text file whole (a temporary name, then a rename); a symbolic link is written
    through and a device (/dev/null, /dev/full) written into, never replaced; any OS error is
    one line naming the option, and no temporary file is left (see `evorobo.files`)."""
    from evorobo.files import write_output

    write_output(path, write, key)


def _show(args) -> int:
    import os
    import shutil
    import tempfile
    from pathlib import Path

    from evorobo.errors import UserError
    from evorobo.tasks.pursuit import pictures
    from evorobo.tasks.pursuit.genome import parse_morph, parse_tree, table_of

    seconds = _seconds("--seconds", args.seconds)
    arena = _arena(args)
    table = table_of(parse_tree(args.tree))
    morph = parse_morph(args.morph)
    _seed(args.seed)
    prefix = _output_folder("--out", args.out)
    if not prefix.name:
        raise UserError(f"--out: {args.out!r} has no file name prefix")
    # draw into a fresh folder beside the outputs, then move the files in: nothing is left
    # behind when a picture fails or the folder cannot be written
    try:
        work = Path(tempfile.mkdtemp(prefix=f".{prefix.name}.", suffix=".part",
                                     dir=prefix.parent))
    except OSError as exc:
        raise UserError(f"--out: cannot write in {str(prefix.parent)!r} "
                        f"({exc.strerror or exc})") from None
    try:
        made = pictures.show_individual(table, morph, arena, args.seed, work / prefix.name,
                                        seconds, title=args.tree)
        files = []
        for f in made:
            dest = prefix.parent / Path(f).name
            os.replace(f, dest)
            files.append(str(dest))
    except OSError as exc:
        raise UserError(f"--out: cannot write {str(prefix)!r}* ({exc.strerror or exc})") from None
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(json.dumps({"files": files}))
    return 0


def _classify(args) -> int:
    from evorobo.errors import UserError
    from evorobo.tasks.pursuit import classify as cl
    from evorobo.tasks.pursuit.genome import parse_morph, parse_tree, table_of

    arena = _arena(args)
    table = table_of(parse_tree(args.tree))
    morph = parse_morph(args.morph)
    _int_range("--trials", args.trials, 1, 10000)
    seed = cl.SEED if args.seed is None else _seed(args.seed)
    share = cl.MIN_SHARE if args.min_share is None else args.min_share
    if not (math.isfinite(share) and 0.0 < share <= 1.0):
        raise UserError(f"--min-share must be in (0, 1], got {args.min_share:g}")
    res = cl.classify(table, morph, arena, trials=args.trials, seed=seed, min_share=share)
    out = {"case": arena.case, **res.to_json(), "trials": args.trials, "seed": seed,
           "min_share": share, "sensor_axis": arena.sensor_axis, "target": arena.target,
           **arena.motor_reading()}
    if args.json:
        print(dumps(out))
    else:
        regions = "; ".join(f"{r['action']} on {','.join(r['states'])} ({100 * r['share']:.0f} %)"
                            for r in out["regions"])
        theta = "none" if res.theta_cpa is None else f"{res.theta_cpa:.1f} deg"
        print(f"case {arena.case}: Type {res.kind} (sensors used: "
              f"{','.join(res.sensors_used) or 'none'}; regions: {regions}; theta_cpa {theta}; "
              f"{res.samples} samples)")
    return 0


def _dt_study(args) -> int:
    from evorobo.tasks.pursuit.accuracy import step_study
    from evorobo.tasks.pursuit.model import INTEGRATORS

    case = _case(args.case)
    _int_range("--genomes", args.genomes, 1, 100000)
    _int_range("--trials", args.trials, 1, 1000)
    integ = _choice("--integrator", args.integrator, INTEGRATORS)
    _seed(args.seed)
    print(dumps(step_study(case, args.genomes, args.trials, seed=args.seed,
                                integrator=integ, **_model(args))))
    return 0


def _rk4_steps(text, cases) -> dict:
    from evorobo.errors import UserError
    from evorobo.tasks.pursuit.bench import RK4_DT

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
        out[case] = _dt("--rk4-dt", value)
    return {c: out.get(c, RK4_DT[c]) for c in cases}


def _bench(args) -> int:
    from evorobo.errors import UserError
    from evorobo.tasks.pursuit.bench import run_bench

    cases = [c.strip().upper() for c in str(args.cases).split(",") if c.strip()]
    if not cases or any(c not in ("A", "B") for c in cases) or len(set(cases)) != len(cases):
        raise UserError(f"--cases: expected A, B or A,B, got {args.cases!r}")
    dt = EXACT_DT if args.dt is None else _dt("--dt", args.dt)
    rk4_dt = _rk4_steps(args.rk4_dt, cases)
    _int_range("--genomes", args.genomes, 2, 100000)
    _int_range("--trials", args.trials, 1, 1000)
    _int_range("--accuracy-genomes", args.accuracy_genomes, 1, 100000)
    _int_range("--accuracy-trials", args.accuracy_trials, 1, 1000)
    _int_range("--lanes", args.lanes, 2, 10**6)
    _int_range("--repeats", args.repeats, 1, 1000)
    _seed(args.seed)
    seconds = _seconds("--seconds", args.seconds)
    out = run_bench(cases=cases, dt=dt, rk4_dt=rk4_dt, genomes=args.genomes,
                    trials=args.trials, accuracy_genomes=args.accuracy_genomes,
                    accuracy_trials=args.accuracy_trials, lanes=args.lanes, seconds=seconds,
                    repeats=args.repeats, seed=args.seed, **_model(args))
    print(dumps(out))
    return 0


STUDY_DT = {"A": 0.05, "B": 0.02}  # the symmetry study's steps (studies/symmetry.py dt_a, dt_b)
# The full study's stored summary, read as a data file for the GP elites of the landscape's
# figure (tasks/ imports nothing from studies/; the file is package data).
STORED_SUMMARY = "studies/data/symmetry_full.json"


def gp_elites(path) -> dict:
    """case -> {"elites": (mean, sd, n), "best": (mean, sd, n)} from a symmetry summary.json
    (the study's, or the stored full study's, whose tables sit under "result")."""
    from pathlib import Path

    from evorobo.errors import UserError

    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise UserError(f"--elites: cannot read {str(path)!r} ({exc})") from None
    data = data.get("result", data) if isinstance(data, dict) else {}
    cases = data.get("cases") if isinstance(data, dict) else None
    if not isinstance(cases, dict):
        raise UserError(f"--elites: {str(path)!r} is not a symmetry study summary (no cases)")
    out = {}
    for case, c in cases.items():
        if isinstance(c, dict) and "fitness_elites" in c:
            out[case] = {"elites": tuple(c["fitness_elites"]),
                         "best": tuple(c.get("fitness_best_per_run") or ())}
    return out


def _landscape(args) -> int:
    import sys
    import time
    from pathlib import Path

    import evorobo
    from evorobo.errors import UserError
    from evorobo.files import check_output_dir, ensure_dir, write_outputs
    from evorobo.tasks.pursuit import landscape as ls
    from evorobo.tasks.pursuit.model import INTEGRATORS, Arena

    cases = [c.strip().upper() for c in str(args.case).split(",") if c.strip()]
    if not cases or any(c not in ("A", "B") for c in cases) or len(set(cases)) != len(cases):
        raise UserError(f"--case: unknown case {args.case!r} (choose A, B or A,B)")
    model = _model(args)
    dt = None if args.dt is None else _dt("--dt", args.dt)
    if not math.isfinite(args.budget) or args.budget <= 0:
        raise UserError(f"--budget: the CMA-ES budget must be a positive number, got "
                        f"{args.budget:g}")
    _int_range("--validate-trials", args.validate_trials, 100, 100000)
    _seed(args.seed)
    budget = ls.Budget(validate_trials=args.validate_trials, seed=args.seed,
                       popsize=args.popsize).scaled(args.budget)
    budget.check()
    elites_path = args.elites or Path(evorobo.__file__).parent / STORED_SUMMARY
    elites = gp_elites(elites_path) if (args.elites or Path(elites_path).exists()) else {}
    out = check_output_dir(args.out) if args.out else None
    ls._cma()  # a missing pycma is one line before any work
    arenas = {c: Arena(c, dt=STUDY_DT[c] if dt is None else dt, integrator=INTEGRATORS[0],
                       **model) for c in cases}
    show = _Progress(args.quiet)
    results, seconds = {}, {}
    for case in cases:
        t0 = time.perf_counter()
        results[case] = ls.landscape(arenas[case], budget, show.callback(case))
        seconds[case] = round(time.perf_counter() - t0, 1)
        results[case]["seconds"] = seconds[case]
    show.close()
    md = ls.summary_md(results, elites)
    if out is not None:  # every file or none
        ensure_dir(out)
        chapter = {"A": 0.218, "B": 0.278}  # Table 2's elite fitness
        files = [(out / f"landscape_{case}.json",
                  lambda f, r=res: f.write(json.dumps(r, indent=1, default=float) + "\n"), False)
                 for case, res in results.items()]
        files += [(out / "landscape.md", lambda f: f.write(md), False),
                  (out / "landscape.png", lambda f: ls.figure(results, f, elites, chapter), True)]
        write_outputs(files)
    if args.json:
        print(json.dumps(results[cases[0]] if len(cases) == 1 else results, default=float))
    else:
        print(md, end="")
        print(f"seconds: {', '.join(f'{c} {s:g}' for c, s in seconds.items())}"
              + (f"; files in {out}" if out is not None else ""))
    if not args.quiet:
        print(f"landscape: {', '.join(f'case {c} {s:g} s' for c, s in seconds.items())}",
              file=sys.stderr)
    return 0


class _Progress:
    """Progress of the landscape on stderr: a bar on a terminal, a line every 15 s otherwise."""

    def __init__(self, quiet: bool):
        import sys

        self.quiet, self.tty = quiet, sys.stderr.isatty()
        self.bar = None
        self.last = 0.0
        if not quiet and self.tty:
            from rich.console import Console
            from rich.progress import Progress

            self.bar = Progress(console=Console(stderr=True), transient=True)
            self.bar.start()
            self.task = self.bar.add_task("landscape", total=1)

    def callback(self, case: str):
        import sys
        import time

        def tick(stage, done, total):
            if self.quiet:
                return
            if self.bar is not None:
                self.bar.update(self.task, description=f"case {case}: {stage}", completed=done,
                                total=max(total, 1))
            elif time.monotonic() - self.last > 15 or done == total:
                self.last = time.monotonic()
                print(f"landscape case {case}: {stage} {done}/{total}", file=sys.stderr,
                      flush=True)
        return tick

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()

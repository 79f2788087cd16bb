"""`evorobo bench scaling STUDY`: how a study's cost grows with its work (docs/scaling.md).

Takes the study's small base experiment (its `scaling_base()`, evorobo.studies.protocol),
changes one parameter at a time (`--vary evolution.population=30,60,120`), runs each variant
into a fresh temporary database through the batch runner, and prints the wall time with the
evaluations done. Early stopping is switched off so that every variant does all the work it is
given. With one worker the runs compute in this process (the kernels' own threads still use
every core).
"""

from __future__ import annotations

import json
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from evorobo.errors import UserError
from evorobo.options import dumps

if TYPE_CHECKING:
    import argparse


def add_arguments(p: argparse.ArgumentParser, studies: list[str]) -> None:
    """The options of `evorobo bench scaling`: the study (one of `studies`, the slugs of those
    with a `scaling_base()`), the parameter to vary and its values."""
    p.add_argument("study", choices=studies)
    p.add_argument("--vary", action="append", default=None, metavar="KEY=V1,V2,...",
                   help="one parameter and its values (repeatable; default: population); "
                        "KEY1+KEY2 sets both to each value")
    from evorobo import options

    options.add_set(p)  # changes the base experiment
    options.add_workers(p)
    p.add_argument("--executor", choices=("local", "dask"), default="local")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS")
    options.add_json(p, "one line per point instead of a table")


def _put(cfg: dict, key: str, value) -> None:
    """Set `section.key` (or several joined by "+", e.g. task.t_min+task.t_max) to `value`."""
    if "+" in key:
        for k in key.split("+"):
            _put(cfg, k.strip(), value)
        return
    try:
        sec, name = key.split(".", 1)
    except ValueError:
        raise UserError(f"--vary/--set: expected section.key, got {key!r}") from None
    cfg.setdefault(sec, {})[name] = value


def _values(text: str):
    from evorobo.config import parse_value

    if "=" not in text:
        raise UserError(f"--vary: expected KEY=V1,V2,..., got {text!r}")
    key, vals = text.split("=", 1)
    return key.strip(), [parse_value(v.strip()) for v in vals.split(",") if v.strip()]


def run(args: argparse.Namespace, base_of: Callable[[str], dict]) -> int:
    """`evorobo bench scaling`: the study's base experiment (`base_of(slug)`: its
    `scaling_base()`, handed over by `evorobo.studies.cli`, as this floor imports no study) at
    each value of the varied parameter, each into a fresh database; the wall time and the
    evaluations done at each value."""
    from evorobo.config import parse_value
    from evorobo.runs.batch import run_experiment
    from evorobo.tasks.resolve import resolve_config

    if args.workers < 1:
        raise UserError(f"--workers: must be at least 1, got {args.workers}")
    spec = base_of(args.study)
    base = json.loads(json.dumps(spec["config"]))
    base["evolution"]["stop_at_success"] = False
    for k, v in spec.get("set", {}).items():
        _put(base, k, v)
    for s in args.set:
        if "=" not in s:
            raise UserError(f"--set: expected KEY=VALUE, got {s!r}")
        k, v = s.split("=", 1)
        _put(base, k.strip(), parse_value(v.strip()))
    varies = [_values(v) for v in (args.vary or [spec["vary"]])]
    points = []
    for key, vals in varies:
        for v in vals:
            cfg = json.loads(json.dumps(base))
            _put(cfg, key, v)
            cfg["experiment"]["name"] = f"scaling-{args.study}"
            points.append((key, v, resolve_config(cfg)))  # every error before any run
    # Warm-up (not reported): the first run of a kernel in a fresh process loads or compiles it.
    warm = json.loads(json.dumps(points[0][2]))
    warm["experiment"]["runs"] = 1
    warm["evolution"]["generations"] = min(2, int(warm["evolution"]["generations"]))
    with tempfile.TemporaryDirectory() as tmp:
        run_experiment(warm, Path(tmp) / "warm.db", workers=args.workers, executor=args.executor,
                       scheduler=args.scheduler, quiet=True)
    rows = []
    for key, v, cfg in points:
        with tempfile.TemporaryDirectory() as tmp:
            db = Path(tmp) / "scaling.db"
            t0 = time.perf_counter()
            run_experiment(cfg, db, workers=args.workers, executor=args.executor,
                           scheduler=args.scheduler, quiet=True)
            wall = time.perf_counter() - t0
            from evorobo.runs.store import Store

            with Store(db, readonly=True) as store:
                runs = store.runs()
            row = {"study": args.study, "param": key, "value": v, "runs": int(len(runs)),
                   "evaluations": int(runs["evaluations"].sum()),
                   "compute_s": round(float(runs["seconds"].sum()), 2),
                   "cpu_s": (round(float(runs["cpu_seconds"].sum()), 2)
                             if "cpu_seconds" in runs else None),
                   "wall_s": round(wall, 2), "workers": args.workers,
                   "executor": args.executor}
            row["evals_per_s"] = round(row["evaluations"] / wall, 1) if wall > 0 else None
        rows.append(row)
        if args.json:
            print(dumps(row), flush=True)
    if not args.json:
        print("| parameter | value | runs | evaluations | wall s | compute s | CPU s | "
              "evaluations/s |")
        print("|---|---|---|---|---|---|---|---|")
        for r in rows:
            cpu = "–" if r["cpu_s"] is None else f"{r['cpu_s']:.1f}"
            print(f"| {r['param']} | {r['value']} | {r['runs']} | {r['evaluations']:,} | "
                  f"{r['wall_s']:.1f} | {r['compute_s']:.1f} | {cpu} | "
                  f"{r['evals_per_s']:,.0f} |")
    return 0

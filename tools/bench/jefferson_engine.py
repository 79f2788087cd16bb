"""Seconds per generation of Jefferson's GA: the former stand-alone GA against the engine, side
by side in one process (65,536 ants of 32 states on John Muir, 200 steps, tournaments of 3, one
elite, crossover for every pair, 1 / 453 per bit).

    .venv/bin/python tools/bench/jefferson_engine.py [--rev d39d603] [--repeats 3]
                                                     [--generations 12]

The former GA (`evorobo/tasks/ant/jefferson.py`, a GA of its own outside the loop) is no longer
in the package; it is loaded from git revision `--rev`, where it still was, into a module of its
own (it needs only `evorobo.genomes.rand`, unchanged since). Three paths are timed per repeat,
one after the other: `old` (its evaluate + vary), `loop` (`evorobo.evolve.loop.step`: select,
vary, evaluate, tell) and `store` (`evorobo.runs.batch.run_experiment` into a fresh database,
checkpoints and records included: its wall seconds over its generations, generation 0 and
compilation excluded by timing a second, longer experiment's extra generations). Each path's
figure is the median over its generations; the report gives the median over repeats.
`--first-perfect SEED ...` runs the former GA to its first perfect ant for each seed instead
(to compare the engine's runs with it in distribution: their random streams differ).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
POP, STATES, STEPS, SEED = 65_536, 32, 200, 1991


def old_module(rev: str):
    src = subprocess.run(["git", "show", f"{rev}:src/evorobo/tasks/ant/jefferson.py"],
                         cwd=ROOT, check=True, capture_output=True, text=True).stdout
    path = Path(tempfile.mkdtemp()) / "old_jefferson.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("old_jefferson", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["old_jefferson"] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def time_old(J, trail, gens: int) -> list[float]:
    p = J.GAParams(population=POP, states=STATES, generations=gens + 1, selection="tournament",
                   tournament_size=3, crossover=1.0, mutation=None, elitism=1)
    ga = J.GA(p, trail, STEPS, SEED)
    food, _ = ga.evaluate()
    ga.vary(food)  # generation 0 (and any compilation) not timed
    out = []
    for _ in range(gens):
        t0 = time.perf_counter()
        food, _ = ga.evaluate()
        ga.vary(food)
        out.append(time.perf_counter() - t0)
    return out


def raw(gens: int, name: str = "bench-jefferson") -> dict:
    return {"experiment": {"name": name, "seed": SEED},
            "task": {"kind": "ant", "trail": "johnmuir", "steps": STEPS},
            "genome": {"kind": "bits", "states": STATES},
            "evolution": {"population": POP, "generations": gens, "selection": "tournament",
                          "tournament_size": 3, "crossover": 1.0, "mutation": 0.0,
                          "elitism": 1, "stop_at_success": False}}


def time_loop(gens: int) -> list[float]:
    from evorobo.evolve import loop, run_contract
    from evorobo.tasks.resolve import build_problem, resolve_config

    cfg = resolve_config(raw(gens + 1))
    problem = build_problem(cfg)
    params = run_contract.evolution_params(cfg)
    state, _ = loop.init(problem, params, run_contract.run_rng(SEED, 0))
    out = []
    for _ in range(gens):
        t0 = time.perf_counter()
        state, _ = loop.step(problem, params, state)
        out.append(time.perf_counter() - t0)
    return out


def time_store(gens: int) -> float:
    """Seconds a generation through the batch runner: (wall of gens + 11 generations - wall of
    11) / gens, each a fresh experiment (so generation 0, the first segment's set-up and any
    compilation cancel)."""
    from evorobo.runs.batch import run_experiment
    from evorobo.tasks.resolve import resolve_config

    walls = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, n in enumerate((11, gens + 11)):
            cfg = resolve_config(raw(n, f"bench-jefferson-{k}"))
            t0 = time.perf_counter()
            run_experiment(cfg, Path(tmp) / f"b{k}.db", workers=1, quiet=True)
            walls.append(time.perf_counter() - t0)
    return (walls[1] - walls[0]) / gens


def old_first_perfect(J, trail, seed: int, limit: int = 1000) -> dict:
    """The former GA with the study's defaults and `seed`, to its first perfect ant."""
    p = J.GAParams(population=POP, states=STATES, generations=limit, selection="tournament",
                   tournament_size=3, crossover=1.0, mutation=None, elitism=1)
    ga = J.GA(p, trail, STEPS, seed)
    best = []
    for g in range(limit):
        food, _ = ga.evaluate()
        best.append(int(food.max()))
        if best[-1] >= trail.food:
            return {"seed": seed, "first_perfect": g, "best_every_50": best[::50]}
        ga.vary(food)
    return {"seed": seed, "first_perfect": None, "best_every_50": best[::50]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rev", default="d39d603", help="a git revision with the former GA")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--generations", type=int, default=12)
    ap.add_argument("--first-perfect", type=int, nargs="*", metavar="SEED",
                    help="instead: run the former GA to its first perfect ant for each seed")
    args = ap.parse_args()
    import numba

    from evorobo.tasks.ant.trails import load_trail

    J = old_module(args.rev)
    trail = load_trail("johnmuir")
    if args.first_perfect:
        for seed in args.first_perfect:
            print(json.dumps(old_first_perfect(J, trail, seed)), flush=True)
        return 0
    time_old(J, trail, 1)  # compile both before anything is timed
    time_loop(1)
    rows = {"old": [], "loop": [], "store": []}
    for _ in range(args.repeats):
        rows["old"].append(float(np.median(time_old(J, trail, args.generations))))
        rows["loop"].append(float(np.median(time_loop(args.generations))))
        rows["store"].append(time_store(args.generations))
        print(json.dumps({k: round(v[-1], 4) for k, v in rows.items()}), file=sys.stderr)
    med = {k: float(np.median(v)) for k, v in rows.items()}
    print(json.dumps({"seconds_per_generation_median": med,
                      "ratio_loop_to_old": med["loop"] / med["old"],
                      "ratio_store_to_old": med["store"] / med["old"],
                      "repeats": rows, "generations": args.generations,
                      "threads": numba.get_num_threads(), "load_average": os.getloadavg()},
                     indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

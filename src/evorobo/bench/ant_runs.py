"""`evorobo bench run`: whole Santa Fe GP runs at Koza's settings, evorobo against DEAP.

Both sides run the same experiment: population 500, 51 generations (no early stop), 400 steps,
ramped half-and-half (depths 2..6), tournaments of 7, crossover 0.9 with 90 % internal crossover
points, reproduction 0.1, depth limit 17. DEAP uses its `eaSimple` loop (which evaluates only
changed individuals), `cxOnePointLeafBiased(termpb=0.1)` under `staticLimit(height, 17)` and the
DEAP ant evaluator of `evorobo.bench.deap_ant`. Each side runs in a pool of worker processes
(one Numba thread each); a run's CPU time is measured inside its worker, after a warm-up run that
loads the Numba caches, so process start-up and compilation are reported apart (and any compilation
left, under Numba's compiler lock, is not counted in a run's seconds)."""

from __future__ import annotations

import os
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from pathlib import Path

KOZA = {
    "experiment": {"name": "bench-santafe-gp", "seed": 2024, "runs": 20},
    "task": {"kind": "ant", "trail": "santafe", "steps": 400},
    "genome": {"kind": "gp", "max_depth": 17, "max_size": 1000, "init_min_depth": 2,
               "init_max_depth": 6, "internal_prob": 0.9},
    "evolution": {"population": 500, "generations": 51, "selection": "tournament",
                  "tournament_size": 7, "crossover": 0.9, "mutation": 0.0,
                  "reproduction": 0.1, "stop_at_success": False},
}
TARGET_CPU = 0.044  # core-seconds per run: 10x ECJ (0.44 s in one warm JVM, measured)
TARGET_SPEEDUP = 50.0


def _worker_init() -> None:
    import numba

    numba.set_num_threads(1)


def _evorobo_warmup(config: dict) -> float:
    t = time.perf_counter()
    from evorobo.tasks.resolve import run_segment

    # both kernel paths: one chunk of ants (population <= 64) and several (the parallel one)
    for population in (50, 100):
        small = {**config, "evolution": {**config["evolution"], "population": population}}
        run_segment(small, 0, None, 3)
    return time.perf_counter() - t


_EVAL_CPU = [0.0]


def _timed_problem(config: dict) -> None:
    """Wrap the cached Problem's evaluator to split a run's CPU time into evaluation and the
    rest (selection, variation, statistics)."""
    from evorobo.tasks.resolve import build_problem

    prob = build_problem(config)
    if getattr(prob, "_bench_timed", False):
        return
    inner = prob.evaluate

    def evaluate(pop, generation, seed):
        t = time.process_time()
        try:
            return inner(pop, generation, seed)
        finally:
            _EVAL_CPU[0] += time.process_time() - t

    prob.evaluate = evaluate
    prob._bench_timed = True


def _evorobo_run(config: dict, index: int) -> dict:
    from evorobo.evolve.timing import numba_clock
    from evorobo.tasks.resolve import run_full

    _timed_problem(config)
    _EVAL_CPU[0] = 0.0
    c0, w0 = time.process_time(), time.perf_counter()
    with numba_clock() as clock:  # any compilation left is not the run's (reported apart)
        out = run_full(config, index)
    cpu = time.process_time() - c0 - clock.cpu
    wall = time.perf_counter() - w0 - clock.wall
    final = out["final"]
    gens = out["generations"]
    return {"cpu": cpu, "wall": wall, "best": final["best_fitness"], "eval_cpu": _EVAL_CPU[0],
            "success": final["first_success_generation"] is not None,
            "evaluations": final["evaluations"],
            "final_mean_size": gens[-1]["mean_size"],
            "curve_best": [r["best"] for r in gens], "curve_size": [r["mean_size"] for r in gens]}


def _deap_warmup(_: int) -> float:
    t = time.perf_counter()
    import deap.algorithms  # noqa: F401

    import evorobo.bench.deap_ant  # noqa: F401
    return time.perf_counter() - t


def _deap_run(config: dict, index: int) -> dict:
    import operator
    import random

    from deap import algorithms, base, creator, gp, tools

    from evorobo.bench.deap_ant import DeapAntEvaluator
    from evorobo.tasks.ant.trails import load_trail

    g, e, t = config["genome"], config["evolution"], config["task"]
    c0, w0 = time.process_time(), time.perf_counter()
    ev = DeapAntEvaluator(load_trail(t["trail"]), t["steps"])
    pset = ev.pset
    if not hasattr(creator, "BenchFitness"):
        creator.create("BenchFitness", base.Fitness, weights=(1.0,))
        creator.create("BenchTree", gp.PrimitiveTree, fitness=creator.BenchFitness)
    tb = base.Toolbox()
    tb.register("expr", gp.genHalfAndHalf, pset=pset, min_=g["init_min_depth"],
                max_=g["init_max_depth"])
    tb.register("individual", tools.initIterate, creator.BenchTree, tb.expr)
    tb.register("population", tools.initRepeat, list, tb.individual)
    tb.register("evaluate", lambda ind: (ev.evaluate(ind)[0],))
    tb.register("select", tools.selTournament, tournsize=e["tournament_size"])
    tb.register("mate", gp.cxOnePointLeafBiased, termpb=1 - g["internal_prob"])
    tb.register("expr_mut", gp.genGrow, min_=0, max_=g["mutation_depth"])
    tb.register("mutate", gp.mutUniform, expr=tb.expr_mut, pset=pset)
    limit = gp.staticLimit(key=operator.attrgetter("height"), max_value=g["max_depth"])
    tb.decorate("mate", limit)
    tb.decorate("mutate", limit)
    random.seed(config["experiment"]["seed"] * 1_000_003 + index)
    stats = tools.Statistics(lambda ind: (ind.fitness.values[0], len(ind)))
    stats.register("max", lambda xs: max(x[0] for x in xs))
    stats.register("size", lambda xs: sum(x[1] for x in xs) / len(xs))
    pop = tb.population(n=e["population"])
    pop, log = algorithms.eaSimple(pop, tb, cxpb=e["crossover"], mutpb=e["mutation"],
                                   ngen=e["generations"] - 1, stats=stats, verbose=False)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    food = config["_food"]
    best = max(rec["max"] for rec in log)
    return {"cpu": cpu, "wall": wall, "best": best, "success": best >= food,
            "evaluations": int(sum(rec["nevals"] for rec in log)),
            "final_mean_size": sum(len(ind) for ind in pop) / len(pop),
            "curve_best": [rec["max"] for rec in log], "curve_size": [rec["size"] for rec in log]}


def _batch(kind: str, config: dict, runs: int, workers: int, progress, task_id) -> dict:
    ctx = get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_worker_init) as pool:
        if kind == "evorobo":
            warm = list(pool.map(_evorobo_warmup, [config] * workers))
            fn = _evorobo_run
        else:
            warm = list(pool.map(_deap_warmup, range(workers)))
            fn = _deap_run
        w0 = time.perf_counter()
        futs = [pool.submit(fn, config, i) for i in range(runs)]
        results = []
        for f in futs:
            results.append(f.result())
            progress.advance(task_id)
        wall = time.perf_counter() - w0
    cpu = [r["cpu"] for r in results]
    return {
        "runs": runs,
        "cpu_seconds_per_run": sum(cpu) / runs,
        "median_cpu_seconds_per_run": statistics.median(cpu),
        "seconds_per_run": wall / runs,
        "success_rate": sum(r["success"] for r in results) / runs,
        "mean_best": sum(r["best"] for r in results) / runs,
        "evaluations_per_run": sum(r["evaluations"] for r in results) / runs,
        "final_mean_size": sum(r["final_mean_size"] for r in results) / runs,
        "warmup_seconds": max(warm),
        "eval_cpu": sum(r.get("eval_cpu", 0.0) for r in results) / runs,
        "curve_best": [statistics.mean(c) for c in zip(*(r["curve_best"] for r in results))],
        "curve_size": [statistics.mean(c) for c in zip(*(r["curve_size"] for r in results))],
    }


def plot(ours: dict, theirs: dict | None, path: str | Path) -> None:
    """Mean best-of-generation fitness and mean tree size per generation, both systems."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for res, label in ((ours, f"evorobo ({ours['runs']} runs)"),
                       (theirs, f"DEAP ({theirs['runs']} runs)" if theirs else "")):
        if res is None:
            continue
        a.plot(res["curve_best"], label=label)
        b.plot(res["curve_size"], label=label)
    a.set(xlabel="generation", ylabel="best food eaten (mean over runs)",
          title="Santa Fe, Koza's settings")
    b.set(xlabel="generation", ylabel="mean tree size (nodes)", title="Bloat")
    a.legend()
    b.legend()
    fig.tight_layout()
    from pathlib import Path

    from evorobo.files import write_output

    fmt = Path(path).suffix[1:].lower() or "png"
    try:
        write_output(path, lambda f: fig.savefig(f, format=fmt, dpi=120), "--plot", binary=True)
    finally:
        plt.close(fig)


def _outcome(batch: dict, prefix: str = "") -> dict:
    """What a batch of runs (`_batch`) found, as `bench_run` reports it for either side."""
    return {f"{prefix}success_rate": batch["success_rate"],
            f"{prefix}mean_best_fitness": batch["mean_best"],
            f"{prefix}evaluations_per_run": batch["evaluations_per_run"],
            f"{prefix}final_mean_size": round(batch["final_mean_size"], 1)}


def bench_run(runs: int = 20, deap_runs: int | None = None, workers: int = 2,
              seed: int = 2024, quiet: bool = False, plot_path: str | Path | None = None) -> dict:
    """`evorobo bench run`: whole Santa Fe GP runs at Koza's settings, evorobo against DEAP in
    worker pools; CPU seconds per run, success and the targets (see the module docstring)."""
    from rich.console import Console
    from rich.progress import Progress

    from evorobo.tasks.ant.trails import load_trail
    from evorobo.tasks.resolve import resolve_config

    raw = {**KOZA, "experiment": {**KOZA["experiment"], "seed": seed, "runs": runs}}
    config = resolve_config(raw)
    deap_runs = runs if deap_runs is None else deap_runs
    deap_config = {**config, "_food": load_trail(config["task"]["trail"]).food}
    with Progress(disable=quiet, transient=True, console=Console(stderr=True)) as progress:
        t1 = progress.add_task("evorobo runs", total=runs)
        ours = _batch("evorobo", config, runs, workers, progress, t1)
        theirs = None
        if deap_runs:
            t2 = progress.add_task("DEAP runs", total=deap_runs)
            theirs = _batch("deap", deap_config, deap_runs, workers, progress, t2)
    out = {
        "runs": runs,
        "workers": workers,
        "cpu_seconds_per_run": round(ours["cpu_seconds_per_run"], 4),
        "median_cpu_seconds_per_run": round(ours["median_cpu_seconds_per_run"], 4),
        "evaluation_cpu_seconds_per_run": round(ours["eval_cpu"], 4),
        "seconds_per_run": round(ours["seconds_per_run"], 4),
        **_outcome(ours),
        "warmup_seconds": round(ours["warmup_seconds"], 2),
        "deap_runs": deap_runs,
    }
    if theirs is not None:
        out.update({
            "deap_seconds_per_run": round(theirs["cpu_seconds_per_run"], 3),
            "deap_wall_seconds_per_run": round(theirs["seconds_per_run"], 3),
            **_outcome(theirs, "deap_"),
            "speedup_vs_deap": round(theirs["cpu_seconds_per_run"]
                                     / ours["cpu_seconds_per_run"], 1),
        })
        if deap_runs != runs:
            out["note"] = (f"DEAP timed on {deap_runs} of the {runs} runs; its per-run figures "
                           "are means over those runs")
    out["time_basis"] = ("*_seconds_per_run: core-seconds of one run measured in its worker "
                         "(deap_seconds_per_run too); seconds_per_run: batch wall / runs")
    out["targets"] = {"cpu_seconds_per_run": TARGET_CPU, "speedup_vs_deap": TARGET_SPEEDUP}
    out["meets_targets"] = bool(ours["cpu_seconds_per_run"] <= TARGET_CPU and (
        theirs is None or out["speedup_vs_deap"] >= TARGET_SPEEDUP))
    out["cores"] = os.cpu_count()
    if plot_path is not None:
        ours["runs"] = runs
        if theirs is not None:
            theirs["runs"] = deap_runs
        plot(ours, theirs, plot_path)
        out["figure"] = str(plot_path)
    return out

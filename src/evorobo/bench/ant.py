"""`evorobo bench ant`: the kernel against DEAP on the same random Koza programs."""

from __future__ import annotations

import os
import statistics
import time

import numpy as np

from evorobo.genomes.gp import CODE_DTYPE
from evorobo.tasks.ant.fsm_io import random_fsm, stack_fsms
from evorobo.tasks.ant.kernel import run_programs, run_tables
from evorobo.tasks.ant.programs import ANT_PSET, compile_population
from evorobo.tasks.ant.trails import load_trail

_FUNCS = [ANT_PSET.id("if-food-ahead"), ANT_PSET.id("progn2"), ANT_PSET.id("progn3")]
_TERMS = [ANT_PSET.id("move"), ANT_PSET.id("left"), ANT_PSET.id("right")]


def random_program(rng: np.random.Generator, depth: int, full: bool) -> list[int]:
    """Koza's grow or full method, to depth `depth` (a terminal has depth 0)."""
    out: list[int] = []

    def node(d: int) -> None:
        n_prims = len(_FUNCS) + len(_TERMS)
        if d == depth or (not full and d > 0 and rng.integers(n_prims) >= len(_FUNCS)):
            out.append(int(rng.choice(_TERMS)))
            return
        op = int(rng.choice(_FUNCS))
        out.append(op)
        for _ in range(int(ANT_PSET.arity[op])):
            node(d + 1)

    node(0)
    return out


def random_programs(n: int, seed: int, min_depth: int = 2,
                    max_depth: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Ramped half-and-half: a padded int16 array and the lengths."""
    rng = np.random.default_rng(seed)
    progs = []
    for i in range(n):
        depth = min_depth + i % (max_depth - min_depth + 1)
        progs.append(random_program(rng, depth, full=bool(i // (max_depth - min_depth + 1) % 2)))
    lengths = np.array([len(p) for p in progs], dtype=np.int64)
    codes = np.zeros((n, int(lengths.max())), dtype=CODE_DTYPE)
    for i, p in enumerate(progs):
        codes[i, : len(p)] = p
    return codes, lengths


def _median_time(fn, repeats: int, cpu: list | None = None) -> float:
    """Median wall time of `fn`; appends the median CPU time (all threads) to `cpu`."""
    times, cpus = [], []
    for _ in range(repeats):
        c0 = time.process_time()
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    if cpu is not None:
        cpu.append(statistics.median(cpus))
    return statistics.median(times)


def bench_ant(
    programs: int = 10_000,
    steps: int = 600,
    trail_name: str = "santafe",
    deap_programs: int | None = None,
    repeats: int = 7,
    seed: int = 2026,
) -> dict:
    """`evorobo bench ant`: ant-steps per second of the evorobo kernel against DEAP's evaluator on
    `programs` random Koza programs (medians of `repeats`, side by side), with agreement
    checked."""
    trail = load_trail(trail_name)
    codes, lengths = random_programs(programs, seed)
    # Warm-up (JIT load from cache) before timing.
    tables, _ = compile_population(codes[:8], lengths[:8])
    run_tables(tables, trail, steps)

    def ours():
        return run_programs(codes, lengths, trail, steps)

    food, used = ours()
    t_ours = _median_time(ours, repeats)
    tables, _ = compile_population(codes, lengths)
    # Raw stepping speed: loop detection off, so every step counted is simulated.
    cpu: list[float] = []
    t_kernel = _median_time(
        lambda: run_tables(tables, trail, steps, stop_cycles=False), repeats, cpu
    )
    total_steps = int(used.sum())
    work: dict = {}
    run_programs(codes, lengths, trail, steps, stats=work)

    rng = np.random.default_rng(seed + 1)
    fsms = [random_fsm(8, rng) for _ in range(programs)]
    ftables, starts = stack_fsms(fsms)
    _, fused = run_tables(ftables, trail, steps, starts)
    t_fsm = _median_time(lambda: run_tables(ftables, trail, steps, starts), repeats)
    t_fsm_raw = _median_time(
        lambda: run_tables(ftables, trail, steps, starts, stop_cycles=False), repeats
    )

    result = {
        "trail": trail.name,
        "steps_limit": steps,
        "programs": programs,
        "threads": _threads(),
        "ant_steps_per_s": total_steps / t_kernel,
        "ant_steps_per_core_s": total_steps / cpu[0],
        "evals_per_s": programs / t_ours,
        "kernel_only_evals_per_s_no_loop_stop": programs / t_kernel,
        "mean_steps_per_eval": total_steps / programs,
        "simulated_step_fraction": work["simulated_steps"] / max(total_steps, 1),
        "fsm8_evals_per_s": programs / t_fsm,
        "fsm8_ant_steps_per_s": int(fused.sum()) / t_fsm_raw,
        "timing": f"median of {repeats}; evals_per_s: compile + evaluate, loops stopped early "
        "(simulated_step_fraction of the steps are simulated); ant_steps_per_s: the kernel alone "
        "on compiled tables with loop detection off, so every step is simulated; all threads",
    }
    try:
        from evorobo.bench.deap_ant import DeapAntEvaluator
    except ImportError:
        result["deap"] = "not installed (pip install 'evorobo[bench]')"
        return result
    n_deap = programs if deap_programs is None else min(deap_programs, programs)
    ev = DeapAntEvaluator(trail, steps)
    trees = [ev.tree(codes[i, : lengths[i]]) for i in range(n_deap)]
    t0 = time.perf_counter()
    deap_out = [ev.evaluate(t) for t in trees]
    t_deap = time.perf_counter() - t0
    deap_food = np.array([f for f, _ in deap_out])
    deap_steps = np.array([s for _, s in deap_out])
    result.update(
        {
            "deap_programs": n_deap,
            "deap_evals_per_s": n_deap / t_deap,
            "deap_ant_steps_per_s": int(deap_steps.sum()) / t_deap,
            "identical_food": bool(np.array_equal(deap_food, food[:n_deap])),
            "identical_steps": bool(np.array_equal(deap_steps, used[:n_deap])),
            "speedup_vs_deap": (programs / t_ours) / (n_deap / t_deap),
        }
    )
    return result


def _threads() -> int:
    import numba

    return int(numba.get_num_threads()) if hasattr(numba, "get_num_threads") else os.cpu_count()

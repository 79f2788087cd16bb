"""Koza's (1992) Santa Fe GP run in DEAP, for the baseline study (the memory study's GP validated)
(docs/memory-study.md, "Validating the GP baseline").

The same experiment as evorobo's `selection = "koza"` runs: population 500, 51 generations
(0..50), ramped half-and-half over depths 2..6 (DEAP's `genHalfAndHalf`), fitness-proportionate
selection on Koza's adjusted fitness 1 / (1 + food left) (DEAP's `selRoulette` over that value),
crossover 0.9 with 90 % internal points (`cxOnePointLeafBiased(termpb=0.1)`) under a depth limit
of 17 (`staticLimit`: a child too deep is replaced by one of its two parents, drawn at random;
Koza, and evorobo, keep the child's own parent), reproduction 0.1 (`varAnd` copies the pairs it
does not cross), no mutation, no size limit. The loop is
`eaSimple`'s (select, `varAnd`, evaluate the changed individuals) with one change: it stops at
the first generation that holds a solution, and reports that generation (P(M, i) needs nothing
more). The ant is `evorobo.bench.deap_ant`'s, with evorobo's semantics. DEAP is a `bench` extra.

Two options serve the powered comparison (`evorobo_studies.baseline.power`): `init = "ramped"`
builds generation 0 as evorobo does (tree i gets depth 2 + i mod 5, full and grow alternating
by ramp; grow with DEAP's own rule), instead of `genHalfAndHalf`'s depth and method drawn per
tree; `evaluator = "kernel"` scores the same trees with evorobo's ant kernel (each tree
converted node for node) instead of DEAP's Python ant. The food eaten is the same number
either way, and no random number is drawn while scoring, so a run is the same run with either
evaluator (tested), about ten times cheaper with the kernel.
"""

from __future__ import annotations

import time

KOZA_DEAP = {"population": 500, "generations": 51, "init_min_depth": 2, "init_max_depth": 6,
             "crossover": 0.9, "internal_prob": 0.9, "max_depth": 17}


INITS = ("deap", "ramped")
EVALUATORS = ("deap", "kernel")


def _ramped(pset, n: int, lo: int, hi: int, make):
    """evorobo's ramped half-and-half in DEAP: tree i gets depth lo + i mod (hi - lo + 1), full
    when (i // ramp) is even, else grown by `genGrow`'s rule (a terminal at the depth, or past
    depth `lo` with probability `terminalRatio`)."""
    import random

    from deap import gp

    ramp = hi - lo + 1

    def full(height, depth):
        return depth == height

    def grow(height, depth):
        return depth == height or (depth >= lo and random.random() < pset.terminalRatio)

    return [make(gp.generate(pset, lo + i % ramp, lo + i % ramp,
                             full if (i // ramp) % 2 == 0 else grow)) for i in range(n)]


def _kernel_scorer(trail, steps: int):
    """Score a list of DEAP trees with evorobo's ant kernel: food eaten, one number a tree."""
    import numba
    import numpy as np

    from evorobo.bench.deap_ant import DEAP_NAME
    from evorobo.genomes.gp import CODE_DTYPE
    from evorobo.tasks.ant.kernel import run_programs
    from evorobo.tasks.ant.programs import ANT_PSET

    numba.set_num_threads(1)  # one run, one core: the pool gives the parallelism
    ids = {deap: ANT_PSET.id(ours) for ours, deap in DEAP_NAME.items()}

    def score(trees) -> list[int]:
        lengths = np.array([len(t) for t in trees], np.int64)
        codes = np.zeros((len(trees), int(lengths.max())), CODE_DTYPE)
        for i, t in enumerate(trees):
            codes[i, :len(t)] = [ids[node.name] for node in t]
        return run_programs(codes, lengths, trail, steps)[0].tolist()

    return score


def run(trail_name: str, steps: int, seed: int, index: int, params: dict | None = None,
        init: str = "deap", evaluator: str = "deap") -> dict:
    """One run; returns first_success (generation or -1), best food, generations run, seconds.
    `init`: "deap" (`genHalfAndHalf`) or "ramped" (evorobo's ramp); `evaluator`: "deap" (its
    Python ant) or "kernel" (evorobo's ant kernel, the same food)."""
    import operator
    import random

    from deap import algorithms, base, creator, gp, tools

    from evorobo.bench.deap_ant import DeapAntEvaluator
    from evorobo.tasks.ant.trails import load_trail

    if init not in INITS or evaluator not in EVALUATORS:
        raise ValueError(f"init must be one of {INITS} and evaluator one of {EVALUATORS}")
    p = {**KOZA_DEAP, **(params or {})}
    t0 = time.process_time()
    trail = load_trail(trail_name)
    total = trail.food
    ev = DeapAntEvaluator(trail, steps)
    pset = ev.pset
    score = (_kernel_scorer(trail, steps) if evaluator == "kernel"
             else (lambda trees: [ev.evaluate(t)[0] for t in trees]))
    if not hasattr(creator, "KozaFitness"):
        creator.create("KozaFitness", base.Fitness, weights=(1.0,))
        creator.create("KozaTree", gp.PrimitiveTree, fitness=creator.KozaFitness, food=0)
    tb = base.Toolbox()
    tb.register("expr", gp.genHalfAndHalf, pset=pset, min_=p["init_min_depth"],
                max_=p["init_max_depth"])
    tb.register("individual", tools.initIterate, creator.KozaTree, tb.expr)
    tb.register("population", tools.initRepeat, list, tb.individual)
    tb.register("select", tools.selRoulette)
    tb.register("mate", gp.cxOnePointLeafBiased, termpb=1 - p["internal_prob"])
    tb.decorate("mate", gp.staticLimit(key=operator.attrgetter("height"),
                                       max_value=p["max_depth"]))
    random.seed(int(seed) * 1_000_003 + int(index))

    def evaluate(inds) -> int:
        todo = [ind for ind in inds if not ind.fitness.valid]
        for ind, food in zip(todo, score(todo) if todo else []):
            ind.food = food
            ind.fitness.values = (1.0 / (1.0 + (total - food)),)  # Koza's adjusted fitness
        return max(ind.food for ind in inds)

    if init == "ramped":
        pop = _ramped(pset, p["population"], p["init_min_depth"], p["init_max_depth"],
                      creator.KozaTree)
    else:
        pop = tb.population(n=p["population"])
    best = evaluate(pop)
    curve = [best]
    first = 0 if best >= total else -1
    g = 0
    while first < 0 and g < p["generations"] - 1:
        g += 1
        offspring = algorithms.varAnd(tb.select(pop, len(pop)), tb, p["crossover"], 0.0)
        now = evaluate(offspring)
        curve.append(now)
        best = max(best, now)
        pop[:] = offspring
        if best >= total:
            first = g
    return {"index": int(index), "first_success": first, "best": int(best),
            "generations_run": g + 1, "cpu_seconds": time.process_time() - t0,
            "best_per_generation": curve}


def _worker(args):
    return run(*args)


def run_batch(trail_name: str, steps: int, seed: int, runs: int, workers: int = 2,
              done: dict | None = None, on_result=None, params: dict | None = None,
              init: str = "deap", evaluator: str = "deap") -> list[dict]:
    """Runs 0..runs-1 in a process pool (skipping those in `done`, {index: result}); `params`,
    `init` and `evaluator` as in `run`. `on_result` sees each run as it finishes; a stop
    (Ctrl-C, SIGTERM) cancels the queued runs and stops the running ones at once
    (`executors.run_each`), so what `on_result` kept is all that is lost or kept."""
    from evorobo.runs.executors import run_each

    done = dict(done or {})
    todo = [(i, (trail_name, steps, seed, i, params, init, evaluator))
            for i in range(runs) if i not in done]

    def report(i, r):
        done[i] = r
        if on_result is not None:
            on_result(r)

    run_each(todo, _worker, workers, report)
    return [done[i] for i in range(runs)]

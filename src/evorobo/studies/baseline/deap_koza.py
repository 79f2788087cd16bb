"""Koza's (1992) Santa Fe GP run in DEAP, for the baseline study (the memory study's GP validated)
(docs/memory-study.md, "Validating the GP baseline").

The same experiment as evorobo's `selection = "koza"` runs: population 500, 51 generations
(0..50), ramped half-and-half over depths 2..6 (DEAP's `genHalfAndHalf`), fitness-proportionate
selection on Koza's adjusted fitness 1 / (1 + food left) (DEAP's `selRoulette` over that value),
crossover 0.9 with 90 % internal points (`cxOnePointLeafBiased(termpb=0.1)`) under a depth limit
of 17 (`staticLimit`, which keeps the parent when a child is too deep: Koza's rule), reproduction
0.1 (`varAnd` copies the pairs it does not cross), no mutation, no size limit. The loop is
`eaSimple`'s (select, `varAnd`, evaluate the changed individuals) with one change: it stops at
the first generation that holds a solution, and reports that generation (P(M, i) needs nothing
more). The ant is `evorobo.bench.deap_ant`'s, with evorobo's semantics. DEAP is a `bench` extra.
"""

from __future__ import annotations

import time

KOZA_DEAP = {"population": 500, "generations": 51, "init_min_depth": 2, "init_max_depth": 6,
             "crossover": 0.9, "internal_prob": 0.9, "max_depth": 17}


def run(trail_name: str, steps: int, seed: int, index: int, params: dict | None = None) -> dict:
    """One run; returns first_success (generation or -1), best food, generations run, seconds."""
    import operator
    import random

    from deap import algorithms, base, creator, gp, tools

    from evorobo.bench.deap_ant import DeapAntEvaluator
    from evorobo.tasks.ant.trails import load_trail

    p = {**KOZA_DEAP, **(params or {})}
    t0 = time.process_time()
    trail = load_trail(trail_name)
    total = trail.food
    ev = DeapAntEvaluator(trail, steps)
    pset = ev.pset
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
        best = 0
        for ind in inds:
            if not ind.fitness.valid:
                food = ev.evaluate(ind)[0]
                ind.food = food
                ind.fitness.values = (1.0 / (1.0 + (total - food)),)  # Koza's adjusted fitness
            best = max(best, ind.food)
        return best

    pop = tb.population(n=p["population"])
    best = evaluate(pop)
    first = 0 if best >= total else -1
    g = 0
    while first < 0 and g < p["generations"] - 1:
        g += 1
        offspring = algorithms.varAnd(tb.select(pop, len(pop)), tb, p["crossover"], 0.0)
        best = max(best, evaluate(offspring))
        pop[:] = offspring
        if best >= total:
            first = g
    return {"index": int(index), "first_success": first, "best": int(best),
            "generations_run": g + 1, "cpu_seconds": time.process_time() - t0}


def _worker(args):
    return run(*args)


def run_batch(trail_name: str, steps: int, seed: int, runs: int, workers: int = 2,
              done: dict | None = None, on_result=None) -> list[dict]:
    """Runs 0..runs-1 in a process pool (skipping those in `done`, {index: result})."""
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context

    done = dict(done or {})
    todo = [(trail_name, steps, seed, i) for i in range(runs) if i not in done]
    if todo:
        with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
            for r in pool.map(_worker, todo):
                done[r["index"]] = r
                if on_result is not None:
                    on_result(r)
    return [done[i] for i in range(runs)]

"""A tiny stand-in for `evorobo.tasks.resolve.run_segment` with the same contract.

A population of reals drifts by Gaussian steps from the run's own stream
(SeedSequence([seed, run index])); the rng state travels in the checkpoint, so a run cut into
segments gives the same records as a run in one piece. `fake.sleep` slows each generation down
so that tests can kill a batch in the middle of a run.
"""

import time

import numpy as np


def _record(g, pop, rng_evals):
    best = int(np.argmax(pop))
    return {
        "generation": g, "best": float(pop.max()), "mean": float(pop.mean()),
        "median": float(np.median(pop)), "worst": float(pop.min()), "mean_size": 1.0,
        "success": bool(pop.max() >= 3.0), "evaluations": rng_evals,
        "best_genome": [float(pop[best])], "best_text": f"x={pop[best]:.17g}",
    }


def run_segment(config, run_index, checkpoint, max_generations):
    seed = config["experiment"]["seed"]
    gens = config["evolution"]["generations"]
    n = config["evolution"]["population"]
    sleep = config.get("fake", {}).get("sleep", 0.0)
    records = []
    if checkpoint is None:
        rng = np.random.default_rng(np.random.SeedSequence([seed, run_index]))
        pop = rng.normal(size=n)
        g = 0
        first = None
        records.append(_record(0, pop, n))
        if records[-1]["success"]:
            first = 0
    else:
        meta = checkpoint["meta"]
        rng = np.random.default_rng()
        rng.bit_generator.state = meta["bitgen"]
        pop = checkpoint["arrays"]["pop"].copy()
        g, first = meta["generation"], meta["first"]
    while (len(records) < max_generations and g < gens
           and not (first is not None and config["evolution"].get("stop_at_success", True))):
        time.sleep(sleep)
        g += 1
        pop = np.maximum(pop, pop + rng.normal(scale=0.3, size=n))
        records.append(_record(g, pop, n))
        if first is None and records[-1]["success"]:
            first = g
    finished = g >= gens or (first is not None and config["evolution"].get("stop_at_success",
                                                                            True))
    ckpt = {"meta": {"bitgen": rng.bit_generator.state, "generation": g, "first": first},
            "arrays": {"pop": pop}}
    final = None
    if finished:
        order = np.argsort(-pop, kind="stable")[:3]
        final = {
            "best_fitness": float(pop.max()), "first_success_generation": first,
            "generations_run": g + 1, "evaluations": n * (g + 1),
            "best_genome": [float(pop[order[0]])], "best_text": f"x={pop[order[0]]:.17g}",
            "top": [{"fitness": float(pop[i]), "genome": [float(pop[i])],
                     "text": f"x={pop[i]:.17g}"} for i in order],
        }
    return {"generations": records, "checkpoint": ckpt, "finished": finished, "final": final}


def config(name="fake", runs=4, generations=12, population=20, seed=7, sleep=0.0, stop=True):
    return {
        "experiment": {"name": name, "seed": seed, "runs": runs},
        "evolution": {"generations": generations, "population": population,
                      "stop_at_success": stop},
        "fake": {"sleep": sleep},
    }

"""The ant task: evaluation against the tree-walking reference, FSM genomes, and the examples
run (reduced) through load_config and run_segment."""

import json
from pathlib import Path

import numpy as np
import pytest

from evorobo.tasks.ant.programs import ACTIONS, KOZA_SANTAFE
from evorobo.tasks.ant.trails import load_trail
from evorobo.tasks.resolve import build_problem, load_config, resolve_config, run_full, run_segment
from tests.tasks.ant.reference import interpret, step_fsm, tree_of

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def problem(genome, steps=400, trail="santafe"):
    cfg = resolve_config({"task": {"kind": "ant", "steps": steps, "trail": trail},
                          "genome": genome})
    return build_problem(cfg)


@pytest.mark.parametrize("trail, steps", [("santafe", 400), ("johnmuir", 150)])
def test_gp_fitness_matches_the_interpreter(trail, steps):
    prob = problem({"kind": "gp", "max_size": 120, "init_max_depth": 5}, steps, trail)
    rng = np.random.default_rng(7)
    pop = prob.space.init_population(40, rng)
    pop = prob.space.vary(pop, rng, 0.9, 0.1)
    ev = prob.evaluate(pop, 0, 0)
    grid = load_trail(trail).grid.tolist()
    for i in range(len(pop)):
        eaten, _ = interpret(tree_of(prob.space.to_text(pop, i)), grid, steps)
        assert ev.fitness[i] == eaten
        assert ev.success[i] == (eaten == 89)


def test_koza_solution_scores_and_succeeds():
    prob = problem({"kind": "gp"}, 400)
    pop = prob.space.from_json({"tree": KOZA_SANTAFE})
    assert prob.evaluate(pop, 0, 0).fitness[0] == 79  # 89 needs 545 steps
    prob = problem({"kind": "gp"}, 545)
    ev = prob.evaluate(pop, 0, 0)
    assert ev.fitness[0] == 89 and ev.success[0]


def test_fsm_fitness_matches_the_stepper():
    prob = problem({"kind": "fsm", "states": 6, "max_states": 10, "grow": 0.3}, 300)
    rng = np.random.default_rng(1)
    pop = prob.space.init_population(30, rng)
    pop = prob.space.vary(pop, rng, 0.5, 0.5)
    ev = prob.evaluate(pop, 0, 0)
    grid = load_trail("santafe").grid.tolist()
    for i in range(len(pop)):
        g = prob.space.to_json(pop, i)
        action = [[ACTIONS[a] for a in row] for row in g["action"]]
        eaten, _ = step_fsm(action, g["next"], g["start"], grid, 300)
        assert ev.fitness[i] == eaten


@pytest.mark.parametrize("name", ["santafe-gp.toml", "santafe-fsm.toml"])
def test_examples_run_reduced(name):
    cfg = load_config(EXAMPLES / name, ["evolution.population=40", "evolution.generations=4",
                                        "experiment.runs=2"])
    assert cfg["experiment"]["name"] == name.removesuffix(".toml")
    out = run_segment(cfg, 1, None, 2)
    assert len(out["generations"]) == 2 and not out["finished"]
    out2 = run_segment(cfg, 1, out["checkpoint"], 10)
    assert out2["finished"] and [r["generation"] for r in out2["generations"]] == [2, 3]
    final = out2["final"]
    assert final["generations_run"] == 4
    assert 40 < final["evaluations"] == out2["generations"][-1]["evaluations"] <= 160
    assert 0 < final["best_fitness"] <= 89
    assert json.loads(json.dumps(final)) == final
    whole = run_full(cfg, 1)
    assert whole["generations"] == out["generations"] + out2["generations"]


def test_koza_settings_in_the_gp_example():
    cfg = load_config(EXAMPLES / "santafe-gp.toml", [])
    evo, genome = cfg["evolution"], cfg["genome"]
    assert (evo["population"], evo["generations"], evo["tournament_size"]) == (500, 51, 7)
    assert (evo["crossover"], evo["reproduction"], evo["mutation"]) == (0.9, 0.1, 0.0)
    assert genome["max_depth"] == 17 and cfg["task"]["steps"] == 400

"""The modular task through the run contract, the study's configs and the CLI's refusals."""

import json

import pytest

from evorobo.cli import main
from evorobo.errors import UserError
from evorobo.tasks import resolve
from evorobo_studies.modular import raw_config


def tiny(arena, genome):
    return resolve.resolve_config({
        "experiment": {"name": f"tiny-{arena}", "seed": 7},
        "task": {"kind": "modular", "arena": arena, "duration": 0.6, "settle": 0.2,
                 "max_modules": 5},
        "genome": {"kind": genome},
        "evolution": {"population": 6, "generations": 3, "crossover": 0.5, "mutation": 0.4,
                      "elitism": 1, "tournament_size": 2},
    })


@pytest.mark.parametrize("arena,genome", [("plane", "messy"), ("stairs", "gp")])
def test_runs_are_bit_for_bit_repeatable(arena, genome):
    cfg = tiny(arena, genome)
    a = resolve.run_full(cfg, 0)
    resolve._PROBLEMS.clear()  # a fresh problem: no cached episodes
    b = resolve.run_full(cfg, 0)
    assert json.dumps(a["generations"]) == json.dumps(b["generations"])
    assert a["finished"] and len(a["generations"]) == 3
    # split into segments through a checkpoint: the same records
    resolve._PROBLEMS.clear()
    s1 = resolve.run_segment(cfg, 0, None, 2)
    s2 = resolve.run_segment(cfg, 0, s1["checkpoint"], 5)
    assert json.dumps(s1["generations"] + s2["generations"]) == json.dumps(a["generations"])


def test_study_configs_resolve():
    for task in ("plane", "stairs"):
        for quick in (False, True):
            cfg = resolve.resolve_config(raw_config(task, quick, 2, 1))
            assert cfg["task"]["arena"] == task and cfg["experiment"]["runs"] == 2
    full = resolve.resolve_config(raw_config("plane", False, 1, 1))
    assert full["evolution"]["population"] == 60 and full["evolution"]["generations"] == 60
    assert full["task"]["duration"] == 10.0 and full["task"]["max_modules"] == 8


def test_bad_task_keys_are_user_errors():
    raw = raw_config("plane", True, 1, 1)
    raw["task"]["max_modules"] = 40
    with pytest.raises(UserError, match="task.max_modules"):
        resolve.resolve_config(raw)
    raw = raw_config("plane", True, 1, 1)
    raw["genome"] = {"kind": "vector"}
    with pytest.raises(UserError, match="genome.kind"):
        resolve.resolve_config(raw)
    raw = raw_config("stairs", True, 1, 1)
    raw["task"]["settle"] = 20.0
    with pytest.raises(UserError, match="task.settle"):
        resolve.resolve_config(raw)


def test_cli_refusals_exit_2(capsys):
    assert main(["study", "modular", "--workers", "0"]) == 2
    assert "error" in capsys.readouterr().err


def test_competitive_template_moves_during_a_messy_run():
    cfg = tiny("plane", "messy")
    out = resolve.run_full(cfg, 0)
    with_template = [g["best_genome"] for g in out["generations"] if "template" in
                     g["best_genome"]]
    assert with_template  # after generation 0 the template is the best solution so far
    # the stored genome decodes to the body that earned its score
    problem = resolve.build_problem(cfg)
    last = out["generations"][-1]
    pop = problem.space.from_json(last["best_genome"])
    fit, _ = problem.evaluate_batch(pop, 0, 0)
    assert fit[0] == last["best"]


@pytest.mark.parametrize("arena,genome", [("plane", "messy"), ("stairs", "gp")])
def test_develop_gives_the_body_the_evaluator_scores(arena, genome):
    """`Problem.develop` (what the study's analyses measure) is the body each genome is scored
    as: its episode gives the evaluator's fitness, and its key the problem's cache key."""
    import numpy as np

    from evorobo.tasks.modular.sim import run_episode
    from evorobo.tasks.resolve import task_config

    cfg = tiny(arena, genome)
    problem = resolve.build_problem(cfg)
    _, task = task_config(cfg)
    pop = problem.space.init_population(4, np.random.default_rng(3))
    fit, _ = problem.evaluate_batch(pop, 0, 0)
    for i in range(4):
        body = problem.develop(pop, i)
        assert run_episode(body, task.spec, task.episode).fitness == fit[i]
        assert body.key() == problem.key(pop, i)

"""GP children changed only in code their parent's ant never ran keep the parent's score (the
kernel's marks): the same records, evaluation counts and checkpoints as scoring every child,
with far fewer ants simulated; a resumed run (no marks in checkpoints) agrees too."""

import numpy as np
import pytest

from evorobo.tasks import resolve
from evorobo.tasks.resolve import resolve_config, run_segment


def koza(seed=5, population=200, generations=12):
    return resolve_config({
        "experiment": {"name": "k", "seed": seed},
        "task": {"kind": "ant", "steps": 400},
        "genome": {"kind": "gp", "max_depth": 17, "internal_prob": 0.9},
        "evolution": {"population": population, "generations": generations,
                      "crossover": 0.9, "reproduction": 0.1, "stop_at_success": False}})


def counted(config, marks: bool):
    """The run's Problem with its evaluator counting the ants it simulates (and, unless
    `marks`, dropping the marks, so every changed child is scored)."""
    resolve._PROBLEMS.clear()
    prob = resolve.build_problem(config)
    inner, calls = prob.evaluate, [0]

    def evaluate(pop, generation, seed):
        ev = inner(pop, generation, seed)
        calls[0] += len(pop)
        if not marks:
            ev.extra.pop("gp_marks")
        return ev

    prob.evaluate = evaluate
    return calls


@pytest.mark.parametrize("seed", [5, 6])
def test_reuse_by_marks_changes_nothing(seed):
    config = koza(seed)
    slow = counted(config, marks=False)
    ref = run_segment(config, 0, None, 100)
    fast = counted(config, marks=True)
    got = run_segment(config, 0, None, 100)
    resolve._PROBLEMS.clear()
    assert got["generations"] == ref["generations"] and got["final"] == ref["final"]
    for k, v in ref["checkpoint"]["arrays"].items():
        assert np.array_equal(v, got["checkpoint"]["arrays"][k])
    assert got["checkpoint"]["meta"] == ref["checkpoint"]["meta"]
    # the same evaluations counted (every new genome), far fewer ants run
    assert got["final"]["evaluations"] == ref["final"]["evaluations"] == slow[0]
    assert fast[0] < 0.9 * slow[0]  # (about half in a full 51-generation Koza run)


def test_resumed_runs_agree_without_marks_in_checkpoints():
    config = koza(7, population=150, generations=10)
    whole = run_segment(config, 1, None, 100)
    part = run_segment(config, 1, None, 3)
    assert not any("mark" in k for k in part["checkpoint"]["arrays"])
    rest = run_segment(config, 1, part["checkpoint"], 100)
    assert part["generations"] + rest["generations"] == whole["generations"]
    assert rest["final"] == whole["final"]
    resolve._PROBLEMS.clear()

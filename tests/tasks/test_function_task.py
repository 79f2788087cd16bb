"""function_task: a task from a plain fitness function, for vector, GP and FSM genomes, through
the normal loop, the store and the runner."""

import dataclasses
import sys
import types

import numpy as np
import pytest

import evorobo
from evorobo.config import param
from evorobo.errors import UserError
from evorobo.genomes.gp import Primitive, PrimitiveSet
from evorobo.runs.store import Store
from evorobo.tasks import resolve
from evorobo.tasks.resolve import resolve_config, run_full


@pytest.fixture
def module(monkeypatch):
    """Install a module `fn_task_mod` (by name, as workers would import it) holding `task`."""
    mod = types.ModuleType("fn_task_mod")
    monkeypatch.setitem(sys.modules, "fn_task_mod", mod)

    def put(task):
        mod.task = task
        return mod
    return put


def cfg(genome=None, **evolution):
    return resolve_config({"experiment": {"name": "fn", "seed": 3},
                           "task": {"kind": "fn_task_mod"}, "genome": genome or {},
                           "evolution": {"population": 30, "generations": 6, **evolution}})


def sphere(x):
    return float(np.sum(x ** 2))


def test_vector_one_genome(module):
    module(evorobo.function_task(sphere, maximize=False, length=3, low=-2.0, high=2.0))
    c = cfg()
    assert c["genome"] == {"kind": "vector", "length": 3, "low": -2.0, "high": 2.0,
                           "sigma": 0.1, "gene_rate": 1.0, "crossover": "blend", "alpha": 0.5}
    out = run_full(c, 0)
    recs = out["generations"]
    assert recs[-1]["best"] <= recs[0]["best"]  # minimised: the best never gets worse
    best = np.array(out["final"]["best_genome"]["x"] if isinstance(out["final"]["best_genome"],
                                                                   dict)
                    else out["final"]["best_genome"], dtype=float)
    assert abs(sphere(best) - out["final"]["best_fitness"]) < 1e-9
    again = run_full(c, 0)  # deterministic
    assert (again["generations"], again["final"]) == (out["generations"], out["final"])


def test_batch_gives_the_same_run(module):
    module(evorobo.function_task(lambda X: (X ** 2).sum(axis=1), maximize=False, batch=True,
                                 length=3, low=-2.0, high=2.0))
    batched = run_full(cfg(), 0)
    module(evorobo.function_task(sphere, maximize=False, length=3, low=-2.0, high=2.0))
    resolve._PROBLEMS.clear()  # the same config: the cached problem would be the batched one
    one = run_full(cfg(), 0)
    assert [r["best"] for r in batched["generations"]] == [r["best"] for r in one["generations"]]


def test_gp_with_a_function_set(module):
    pset = evorobo.function_set({"add": np.add, "mul": np.multiply}, inputs=["x"],
                                constants={"one": 1.0})
    f = pset.compile(pset.parse("(add (mul x x) one)"))
    assert np.allclose(f(x=np.array([0.0, 2.0])), [1.0, 5.0]) and f.text == "(add (mul x x) one)"
    X = np.linspace(-1, 1, 9)

    def error(prog):
        return float(np.abs(prog(x=X) - (X * X + X)).sum())

    module(evorobo.function_task(error, genome="gp", pset=pset, maximize=False,
                                 success=lambda e: e < 1e-9, max_depth=6, init_max_depth=3))
    out = run_full(cfg({"kind": "gp", "max_size": 60}, population=60, generations=10), 1)
    prog = pset.compile(pset.parse(out["final"]["best_text"]))
    assert abs(error(prog) - out["final"]["best_fitness"]) < 1e-12
    assert out["final"]["best_fitness"] < out["generations"][0]["mean"]


def test_gp_with_a_plain_primitive_set(module):
    pset = PrimitiveSet([Primitive("and", "b", ("b", "b")), Primitive("or", "b", ("b", "b")),
                         Primitive("t", "b"), Primitive("f", "b")], "b")

    def size(prog):
        assert prog.code.dtype == np.int16
        with pytest.raises(TypeError, match="function_set"):
            prog()
        return len(prog.code)

    module(evorobo.function_task(size, genome="gp", pset=pset, max_depth=5, init_max_depth=3))
    out = run_full(cfg({"kind": "gp", "init_min_depth": 1}), 0)
    assert out["final"]["best_fitness"] == len(out["final"]["best_text"].split())


def test_fsm(module):
    def ones(m):  # reward machines whose start state outputs action 1 on input 0
        assert m.action.shape == m.next.shape and m.action.shape[1] == 2
        return float(m.action[m.start, 0] == 1) + float(np.mean(m.action == 1))

    module(evorobo.function_task(ones, genome="fsm", inputs=2, actions=2, states=4))
    out = run_full(cfg({"kind": "fsm"}, mutation=0.5, crossover=0.0), 0)
    assert 1.0 <= out["final"]["best_fitness"] <= 2.0


def test_task_keys_and_rng(module):
    @dataclasses.dataclass(frozen=True)
    class Keys:
        scale: float = param(1.0, min=0.0, help="multiplies the score")

    seen = []

    def noisy(x, keys, rng):
        seen.append(type(rng).__name__)
        return keys.scale * float(x.sum() + rng.normal(0, 0.01))

    task = evorobo.function_task(noisy, config=Keys, length=2)
    module(task)
    assert task.deterministic is False and task.TaskConfig is Keys
    c = resolve_config({"experiment": {"name": "k"}, "task": {"kind": "fn_task_mod",
                                                               "scale": 2.0},
                        "evolution": {"population": 10, "generations": 2}})
    a, b = run_full(c, 0), run_full(c, 0)
    assert a["generations"] == b["generations"] and set(seen) == {"Generator"}
    with pytest.raises(UserError, match=r"^task\.scale: must be >= 0"):
        resolve_config({"task": {"kind": "fn_task_mod", "scale": -1.0}})


def test_bad_arguments():
    with pytest.raises(UserError, match=r"^genome\.length: must be >= 1"):
        evorobo.function_task(sphere, length=0)
    with pytest.raises(UserError, match=r"^genome\.nosuch: unknown key"):
        evorobo.function_task(sphere, nosuch=1)
    with pytest.raises(UserError, match=r"^genome\.kind: function_task takes"):
        evorobo.function_task(sphere, genome="tree")
    with pytest.raises(TypeError, match="pset"):
        evorobo.function_task(sphere, genome="gp")
    with pytest.raises(TypeError, match="inputs= and actions="):
        evorobo.function_task(sphere, genome="fsm")


def test_wrong_number_of_scores(module):
    from evorobo.evolve.evaluation import EvaluationError

    module(evorobo.function_task(lambda X: [1.0], batch=True))
    with pytest.raises(EvaluationError, match="returned 1 scores for 30 genomes"):
        run_full(cfg(), 0)


PSET = evorobo.function_set({"add": np.add, "mul": np.multiply}, inputs=["x"])


@pytest.mark.parametrize("kind, task", [
    ("vector", lambda: evorobo.function_task(sphere, maximize=False, length=2)),
    ("gp", lambda: evorobo.function_task(lambda f: float(np.sum(f(x=np.arange(3.0)))),
                                         genome="gp", pset=PSET, max_depth=4, init_max_depth=3)),
    ("fsm", lambda: evorobo.function_task(lambda m: float(m.action.sum()), genome="fsm",
                                          inputs=2, actions=3, states=3)),
])
def test_through_the_runner_into_the_store(module, tmp_path, kind, task):
    from evorobo.runs.batch import run_experiment

    module(task())
    resolve._PROBLEMS.clear()
    c = cfg({"kind": kind})
    c["experiment"]["runs"] = 2
    run_experiment(c, tmp_path / "r.db", quiet=True, segment_generations=2)  # 3 segments
    with Store(tmp_path / "r.db", readonly=True) as st:
        runs = st.runs("fn")
    assert list(runs["status"]) == ["done", "done"]
    one = run_full(c, 1)  # segments and checkpoints give the same run as one piece
    assert float(runs["best_fitness"].iloc[1]) == one["final"]["best_fitness"]
    assert runs["best_text"].iloc[1] == one["final"]["best_text"]

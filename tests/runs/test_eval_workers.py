"""A generation scored on several processes (`--eval-workers`): the same results for any number
of evaluation workers, on the local pool and on a Dask LocalCluster, and with run-level workers
too (the split into 1, 2 and 3 chunks of every task: tests/evolve/test_asktell.py)."""

import json
from pathlib import Path

import pytest

from evorobo.runs.batch import run_experiment
from evorobo.runs.store import Store
from evorobo.tasks.resolve import resolve_config
from tests.runs.helpers import assert_same_results

HERE = Path(__file__).parent
ANT = {"experiment": {"name": "ant-eval", "seed": 9, "runs": 2},
       "task": {"kind": "ant", "steps": 300}, "genome": {"kind": "gp"},
       "evolution": {"population": 150, "generations": 6, "stop_at_success": False}}
PURSUIT = {"experiment": {"name": "pursuit-eval", "seed": 2, "runs": 1},
           "task": {"kind": "pursuit", "trials": 1, "t_min": 3.0, "t_max": 4.0, "gp_noise": 0.5},
           "evolution": {"population": 16, "generations": 3, "selection": "truncation",
                         "selection_ratio": 0.5}}


def cfg(raw, n=None):
    raw = json.loads(json.dumps(raw))
    if n is not None:
        raw["experiment"]["eval_workers"] = n
    return resolve_config(raw)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("ref")
    run_experiment(cfg(ANT), d / "ant.db", quiet=True, segment_generations=4)
    run_experiment(cfg(PURSUIT), d / "pursuit.db", quiet=True)
    return d


@pytest.mark.timeout(240)
def test_pool_any_number_of_eval_workers_same_results(reference, tmp_path):
    for n in (2, 3):
        db = tmp_path / f"ant{n}.db"
        run_experiment(cfg(ANT, n), db, quiet=True, segment_generations=4)
        assert_same_results(reference / "ant.db", db)
    db = tmp_path / "pursuit2.db"
    run_experiment(cfg(PURSUIT, 2), db, quiet=True)
    assert_same_results(reference / "pursuit.db", db)  # noise keyed by place: the same trials
    with Store(db) as s:  # how many processes scored it is not part of the experiment
        assert "eval_workers" not in s.experiments()["config"][0]["experiment"]


@pytest.mark.timeout(240)
def test_eval_workers_with_run_workers(reference, tmp_path):
    db = tmp_path / "both.db"
    run_experiment(cfg(ANT, 2), db, workers=2, quiet=True, segment_generations=4)
    assert_same_results(reference / "ant.db", db)


@pytest.mark.timeout(300)
def test_dask_local_cluster_chunks_are_tasks(reference, tmp_path):
    pytest.importorskip("distributed")
    db = tmp_path / "dask.db"
    run_experiment(cfg(ANT, 2), db, executor="dask", quiet=True, segment_generations=4)
    assert_same_results(reference / "ant.db", db)


BUILDS = '''import os
from dataclasses import dataclass

import numpy as np

from evorobo import Evaluation, Problem, VectorSpace

LOG = os.environ["BUILD_LOG"]


@dataclass(frozen=True)
class TaskConfig:
    pass


def build(task, genome):
    with open(LOG, "a") as f:  # one line per process that builds the task
        f.write(f"{os.getpid()}\\n")

    def evaluate(pop, generation, seed):
        return Evaluation(pop.x.sum(axis=1))

    return Problem(VectorSpace(np.zeros(3), np.ones(3)), evaluate, split="genome")
'''


@pytest.mark.timeout(240)
def test_heavy_state_is_built_once_per_worker(tmp_path, monkeypatch):
    """The task's Problem (its models, kernels, caches) is built once per helper process, not
    once per chunk or generation."""
    (tmp_path / "builds.py").write_text(BUILDS)
    log = tmp_path / "builds.log"
    monkeypatch.setenv("BUILD_LOG", str(log))
    monkeypatch.syspath_prepend(str(tmp_path))
    from evorobo.tasks import resolve

    resolve._PROBLEMS.clear()
    config = resolve_config({"experiment": {"name": "b", "runs": 2, "eval_workers": 2},
                             "task": {"kind": "builds"},
                             "evolution": {"population": 40, "generations": 8}})
    run_experiment(config, tmp_path / "b.db", quiet=True, segment_generations=3)
    pids = log.read_text().split()
    resolve._PROBLEMS.clear()
    # the runner (its checks) and each of the 2 helpers, for 2 runs x 3 segments x 16 chunks
    assert len(pids) == len(set(pids)) == 3

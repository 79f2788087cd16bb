"""The runs floor as small objects: the runner's steps are short methods, the executors
implement one `Executor` protocol, one spooled pool serves the runner and the evaluation
helpers, and the runner's SQL goes through named store methods."""

from __future__ import annotations

import ast
import inspect
import re
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import pytest

from evorobo.runs import evalpool, executors, runner
from evorobo.runs.executors import Executor, InProcess, LocalPool, SpooledPool

RUNS = Path(runner.__file__).parent
MAX_LINES = 40


def test_every_method_of_the_runner_is_at_most_40_lines():
    tree = ast.parse(inspect.getsource(runner))
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Runner")
    long = {f.name: f.end_lineno - f.lineno + 1 for f in cls.body
            if isinstance(f, ast.FunctionDef) and f.end_lineno - f.lineno + 1 > MAX_LINES}
    assert not long, long


@pytest.mark.parametrize("name", ["batch.py", "runner.py", "claims.py", "progress.py",
                                  "failures.py", "cli.py", "export.py", "asktell.py"])
def test_no_raw_sql_on_the_stores_connection_outside_the_store(name):
    text = (RUNS / name).read_text()
    assert not re.search(r"\.con\.execute", text), name


def _members(proto) -> set[str]:
    return {n for n in vars(proto) if not n.startswith("_")}


@pytest.mark.parametrize("cls", [InProcess, LocalPool, executors.DaskExecutor])
def test_each_executor_has_the_protocols_methods_with_its_parameters(cls):
    for m in _members(Executor) - {"name", "slots"}:  # attributes: see the next tests
        want = list(inspect.signature(getattr(Executor, m)).parameters)
        have = list(inspect.signature(getattr(cls, m)).parameters)
        assert have == want, (cls.__name__, m, have, want)


def test_the_dask_executor_names_itself_and_counts_its_slots():
    assert executors.DaskExecutor.name == "dask"
    assert isinstance(executors.DaskExecutor.slots, property)


def test_the_in_process_and_local_executors_are_executors():
    assert isinstance(InProcess(), Executor)
    pool = LocalPool(1)
    try:
        assert isinstance(pool, Executor)
        assert isinstance(pool.pool, SpooledPool)
    finally:
        pool.close()


def test_the_evaluation_helpers_use_the_same_spooled_pool():
    pool = evalpool.local_pool(1)
    try:
        assert type(pool) is SpooledPool and pool.kill
        assert pool.submit(divmod, 7, 2).result(timeout=120) == (3, 1)
        assert not list(Path(pool.spool).iterdir())  # arguments and result read and removed
    finally:
        evalpool.close_pools()
    assert not Path(pool.spool).exists()


def _die():
    import os

    os._exit(3)


def test_a_spooled_pool_survives_a_dead_process():
    pool = SpooledPool(1, 1)
    try:
        with pytest.raises(BrokenProcessPool):
            pool.submit(_die).result(timeout=120)
        assert pool.submit(divmod, 9, 4).result(timeout=120) == (2, 1)  # rebuilt at submit
    finally:
        pool.close()
    assert not Path(pool.spool).exists()

"""The strategies' stored results are the same on a Dask LocalCluster and with evaluation
workers (a generation scored on several processes)."""

import pytest

from tests.runs.strategy_runs import assert_same, run_configs


@pytest.mark.timeout(300)
def test_dask_local_cluster(strategy_reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    db = tmp_path / "d.db"
    # One LocalCluster for the three strategies' experiments, with the worker processes that
    # `--executor dask --workers 2` starts (single-threaded, one Numba thread each), reached
    # as a scheduler: its workers start and import once instead of once per experiment, and
    # each experiment's segments land on workers that ran another strategy's before. (The
    # runner's own LocalCluster is started in test_runs_batch's dask case.)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0", env={"NUMBA_NUM_THREADS": "1"}
                                  ) as cluster:
        run_configs(db, executor="dask", scheduler=cluster.scheduler_address, workers=2,
                    segment_generations=5)
    assert_same(strategy_reference, db)


@pytest.mark.timeout(300)
def test_eval_workers(strategy_reference, tmp_path):
    db = tmp_path / "e.db"
    run_configs(db, eval_workers=2, segment_generations=7)
    assert_same(strategy_reference, db)

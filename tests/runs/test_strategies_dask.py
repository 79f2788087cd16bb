"""The strategies' stored results are the same on a Dask LocalCluster and with evaluation
workers (a generation scored on several processes)."""

import pytest

from tests.runs.strategy_runs import assert_same, run_configs


@pytest.mark.timeout(300)
def test_dask_local_cluster(strategy_reference, tmp_path):
    pytest.importorskip("distributed")
    db = tmp_path / "d.db"
    run_configs(db, executor="dask", workers=2, segment_generations=5)
    assert_same(strategy_reference, db)


@pytest.mark.timeout(300)
def test_eval_workers(strategy_reference, tmp_path):
    db = tmp_path / "e.db"
    run_configs(db, eval_workers=2, segment_generations=7)
    assert_same(strategy_reference, db)

"""The strategies' stored results are the same on a Dask LocalCluster and with evaluation
workers (a generation scored on several processes)."""

import pytest

pytest.importorskip("cma")
pytest.importorskip("ribs")

from tests.runs.strategy_runs import (  # noqa: E402
    CONFIGS,
    assert_same,
    cfg,
    run_experiment,
)


@pytest.mark.timeout(300)
def test_dask_local_cluster(strategy_reference, tmp_path):
    pytest.importorskip("distributed")
    db = tmp_path / "d.db"
    for name in CONFIGS:
        run_experiment(cfg(name), db, executor="dask", workers=2, quiet=True,
                       segment_generations=5)
    assert_same(strategy_reference, db)


@pytest.mark.timeout(300)
def test_eval_workers(strategy_reference, tmp_path):
    db = tmp_path / "e.db"
    for name in CONFIGS:
        run_experiment(cfg(name, 2), db, quiet=True, segment_generations=7)
    assert_same(strategy_reference, db)

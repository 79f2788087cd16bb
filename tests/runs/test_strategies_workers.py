"""CMA-ES, MAP-Elites and NSGA-II through the batch runner: the same stored results (runs,
generations, elites, metrics, archive, front) for any segment size and run workers."""

import pytest

pytest.importorskip("cma")
pytest.importorskip("ribs")

from tests.runs.strategy_runs import (  # noqa: E402
    CONFIGS,
    assert_each_segment_once,
    assert_same,
    cfg,
    run_experiment,
)


@pytest.mark.timeout(300)
def test_segments_run_workers_and_eval_workers(strategy_reference, tmp_path):
    db = tmp_path / "w.db"
    for name in CONFIGS:  # pool workers: segments of a run replay on other processes
        run_experiment(cfg(name), db, workers=2, quiet=True, segment_generations=3)
    assert_same(strategy_reference, db)
    assert_each_segment_once(db)



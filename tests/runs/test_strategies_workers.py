"""CMA-ES, MAP-Elites and NSGA-II through the batch runner: the same stored results (runs,
generations, elites, metrics, archive, front) for any segment size and run workers."""

import pytest

from tests.runs.strategy_runs import assert_each_segment_once, assert_same, run_configs


@pytest.mark.timeout(300)
def test_segments_run_workers_and_eval_workers(strategy_reference, tmp_path):
    db = tmp_path / "w.db"
    # pool workers: segments of a run replay on other processes
    run_configs(db, workers=2, segment_generations=3)
    assert_same(strategy_reference, db)
    assert_each_segment_once(db)



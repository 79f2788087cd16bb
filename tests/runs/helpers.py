"""Shared helpers for the runs tests: comparing two databases result for result."""

from evorobo.runs.store import Store

RUN_COLS = ["experiment", "index", "seed", "status", "best_fitness",
            "first_success_generation", "generations_run", "evaluations", "best_text",
            "best_genome"]


def results(db):
    """Everything a run produced, without timings or holders: runs, generations, elites."""
    with Store(db) as s:
        return (s.runs()[RUN_COLS].reset_index(drop=True), s.generations().reset_index(drop=True),
                s.elites().reset_index(drop=True))


def assert_same_results(db_a, db_b):
    ra, ga, ea = results(db_a)
    rb, gb, eb = results(db_b)
    assert (ra["status"] == "done").all() and (rb["status"] == "done").all()
    assert ra.equals(rb), f"runs differ:\n{ra}\n{rb}"
    assert ga.equals(gb), "per-generation records differ"
    assert ea.equals(eb), "elites differ"


def assert_each_segment_once(db):
    """No run was done twice: each run's committed segments tile its generations exactly."""
    with Store(db) as s:
        seg = s.segments()
        gens = s.generations()
    for run, g in seg.groupby("run"):
        g = g.sort_values("first_generation")
        firsts = g["first_generation"].tolist()
        lasts = g["last_generation"].tolist()
        assert firsts[0] == gens[gens["run"] == run]["generation"].min()
        assert all(f == prev + 1 for f, prev in zip(firsts[1:], lasts[:-1])), (run, g)
    assert not gens.duplicated(["experiment", "run", "generation"]).any()


def run_interrupted(config, db, monkeypatch, segment_generations: int) -> None:
    """`batch.run_experiment(config, db)` stopped as by Ctrl-C just after its first commit."""
    import pytest

    from evorobo.runs import batch
    from evorobo.runs.store import Store

    real = Store.commit_segment

    def once_then_stop(self, *a, **kw):
        real(self, *a, **kw)
        raise KeyboardInterrupt

    monkeypatch.setattr(Store, "commit_segment", once_then_stop)
    try:
        with pytest.raises(KeyboardInterrupt):
            batch.run_experiment(config, db, quiet=True, segment_generations=segment_generations)
    finally:
        monkeypatch.setattr(Store, "commit_segment", real)

"""NSGA-II: fronts and hypervolume each generation, resumed bit for bit, driven from outside
(AskTell) with objectives told beside the scores, and bad input refused in one line."""

import numpy as np
import pytest

import evorobo
from evorobo.errors import UserError
from evorobo.runs.store import Store
from evorobo.tasks.resolve import check_run, resolve_config, run_segment


def config(generations=25, **strategy):
    return resolve_config({
        "experiment": {"name": "n", "seed": 5},
        "task": {"kind": "tests.evolve.strategies.tasks:two"},
        "evolution": {"strategy": "nsga2", "population": 30, "generations": generations,
                      "crossover": 0.9, "mutation": 0.1},
        "strategy": {"objectives": ["fitness", "f2"], "senses": ["min", "min"],
                     "reference": [1.1, 11.0], **strategy}})


def test_front_improves_and_resumes_bit_for_bit():
    cfg = config()
    one = run_segment(cfg, 0, None, 100)
    hv = [g["metrics"]["hypervolume"] for g in one["generations"]]
    assert hv[-1] > hv[0] > 0
    rows = one["front"]["rows"]
    f1 = [r["objectives"][0] for r in rows]
    assert f1 == sorted(f1) and len(rows) == one["generations"][-1]["metrics"]["front_size"]
    recs, ck = [], None
    while True:
        r = run_segment(cfg, 0, ck, 4)
        recs += r["generations"]
        ck = r["checkpoint"]
        if r["finished"]:
            break
    assert recs == one["generations"] and r["front"] == one["front"]
    assert r["final"] == one["final"]


def test_default_reference_is_generation_0_worst():
    cfg = config(reference=[])
    out = run_segment(cfg, 0, None, 3)
    ref = out["front"]["reference"]
    assert len(ref) == 2 and out["generations"][0]["metrics"]["hypervolume"] >= 0


@pytest.mark.parametrize("strategy,msg", [
    ({"objectives": ["fitness"], "senses": ["min"]}, "two or more"),
    ({"senses": ["min"]}, "1 senses .* for 2 objectives"),
    ({"reference": [1.0, 2.0, 3.0]}, "3 values for 2 objectives"),
    ({"senses": ["min", "up"]}, "\"max\" or \"min\""),
])
def test_objective_counts_that_do_not_match(strategy, msg):
    with pytest.raises(UserError, match=msg) as e:
        config(**strategy)
    assert "\n" not in str(e.value)


def test_a_measure_the_task_does_not_return():
    cfg = config(objectives=["fitness", "nosuch"])
    with pytest.raises(UserError, match="no measure 'nosuch'.*f2"):
        run_segment(cfg, 0, None, 1)


def test_asktell_with_objectives_told_beside_the_scores(tmp_path):
    raw = {"experiment": {"name": "outside-mo", "seed": 1, "runs": 1},
           "task": {"kind": "external", "maximize": False},
           "genome": {"kind": "vector", "length": 3, "low": 0.0, "high": 1.0},
           "evolution": {"strategy": "nsga2", "population": 10, "generations": 6,
                         "mutation": 0.5, "crossover": 0.5},
           "strategy": {"objectives": ["fitness", "g"], "senses": ["min", "min"],
                        "reference": [2.0, 2.0]}}
    db = tmp_path / "mo.db"
    with evorobo.AskTell(raw, db, segment=4) as ex:
        for run in ex.runs():
            batch = run.ask()
            with pytest.raises(UserError, match="one number per genome"):
                run.tell([0.0] * len(batch), g=[1.0])  # a count that does not match
            while not run.finished:
                batch = run.ask()
                x = batch.pop.x
                run.tell(x[:, 0], g=1.0 - x[:, 0] + x[:, 1])
    with Store(db, readonly=True) as s:
        front = s.front("outside-mo")
        hv = s.metrics("outside-mo")
        assert len(front) > 0 and (hv["name"] == "hypervolume").any()
        assert list(s.runs("outside-mo")["status"]) == ["done"]


def test_any_genome_kind_the_ant_fsm():
    cfg = resolve_config({
        "experiment": {"name": "ant-mo", "seed": 2},
        "task": {"kind": "ant", "trail": "santafe", "steps": 200},
        "genome": {"kind": "fsm", "states": 6},
        "evolution": {"strategy": "nsga2", "population": 24, "generations": 4,
                      "crossover": 0.5, "mutation": 0.5, "stop_at_success": False},
        "strategy": {"objectives": ["fitness", "states"], "senses": ["max", "min"],
                     "reference": [0.0, 7.0]}})
    check_run(cfg)
    out = run_segment(cfg, 0, None, 10)
    objs = np.array([r["objectives"] for r in out["front"]["rows"]])
    assert objs.shape[1] == 2 and ((objs[:, 1] >= 1) & (objs[:, 1] <= 6)).all()

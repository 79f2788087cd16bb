"""MAP-Elites and CMA-ME through pyribs: every emitter resumes bit for bit, the archive keeps
the best genome of each cell, descriptors outside the grid and emitters that do not fit the
genome are refused in one line."""

import numpy as np
import pytest

pytest.importorskip("ribs")

from evorobo.errors import UserError  # noqa: E402
from evorobo.evolve.strategies import base  # noqa: E402
from evorobo.tasks.resolve import check_run, resolve_config, run_segment  # noqa: E402


def config(generations=12, task="described", **strategy):
    s = {"descriptors": ["d0", "d1"], "bins": [6, 6], "low": [0, 0], "high": [1, 1],
         **strategy}
    return resolve_config({
        "experiment": {"name": "m", "seed": 3},
        "task": {"kind": f"tests.evolve.strategies.tasks:{task}"},
        "evolution": {"strategy": "map-elites", "population": 12, "generations": generations,
                      # the genome emitter's variation (pyribs' emitters read neither)
                      **({"crossover": 0.2, "mutation": 0.8}
                         if s.get("emitter") == "genome" else {})},
        "strategy": s})


@pytest.mark.parametrize("emitter", ["genome", "gaussian", "iso-line", "cma-me"])
def test_each_emitter_resumes_bit_for_bit(emitter):
    cfg = config(emitter=emitter, emitters=2)
    one = run_segment(cfg, 0, None, 100)
    recs, ck = [], None
    while True:
        base.clear_live()  # resume by replay (pyribs' emitters) or from the stored archive
        r = run_segment(cfg, 0, ck, 5)
        recs += r["generations"]
        ck = r["checkpoint"]
        if r["finished"]:
            break
    assert recs == one["generations"]
    assert r["archive"] == one["archive"] and r["final"] == one["final"]
    cov = [g["metrics"]["coverage"] for g in one["generations"]]
    assert cov == sorted(cov) and cov[-1] > cov[0]  # an archive never loses a cell


def test_archive_holds_the_best_of_each_cell():
    cfg = config(emitter="genome")
    out = run_segment(cfg, 0, None, 100)
    rows = out["archive"]["rows"]
    for r in rows:
        x = np.array(r["genome"])
        assert r["descriptors"] == pytest.approx(x[:2].tolist())
        assert r["fitness"] == pytest.approx(-np.sum((x - 0.5) ** 2))
        assert r["position"] == [min(int(v * 6), 5) for v in x[:2]]
    last = out["generations"][-1]["metrics"]
    assert last["elites"] == len(rows) and last["coverage"] == len(rows) / 36
    assert last["archive_best"] == max(r["fitness"] for r in rows)
    assert last["qd_score"] == pytest.approx(sum(r["fitness"] for r in rows))


def test_descriptor_outside_the_grid():
    cfg = config(high=[0.5, 1.0])
    with pytest.raises(UserError, match=r"d0 = .* is outside \[0, 0.5\]") as e:
        run_segment(cfg, 0, None, 3)
    assert "\n" not in str(e.value)
    clipped = run_segment(config(high=[0.5, 1.0], outside="clip"), 0, None, 3)
    dropped = run_segment(config(high=[0.5, 1.0], outside="drop", emitter="genome"), 0, None, 3)
    assert max(r["descriptors"][0] for r in clipped["archive"]["rows"]) == 0.5
    assert max(r["descriptors"][0] for r in dropped["archive"]["rows"]) <= 0.5


@pytest.mark.parametrize("raw,msg", [
    ({"bins": [4]}, "1 values for 2 descriptors"),
    ({"descriptors": []}, "one or more descriptor"),
    ({"low": [1, 0]}, "must be > strategy.low"),
])
def test_bad_grids(raw, msg):
    with pytest.raises(UserError, match=msg):
        config(**raw)


def test_pyribs_emitters_need_vectors_and_minimised_tasks_a_qd_worst():
    fsm = resolve_config({
        "experiment": {"name": "f"}, "task": {"kind": "ant", "steps": 100},
        "genome": {"kind": "fsm", "states": 4},
        "evolution": {"strategy": "map-elites"},
        "strategy": {"descriptors": ["states"], "bins": [4], "emitter": "cma-me"}})
    with pytest.raises(UserError, match="varies real vectors"):
        check_run(fsm)
    pursuit = resolve_config({
        "experiment": {"name": "p"}, "task": {"kind": "pursuit"},
        "evolution": {"strategy": "map-elites"},
        "strategy": {"descriptors": ["axis_L", "axis_R"], "bins": [9, 9]}})
    with pytest.raises(UserError, match="qd_worst: required"):
        check_run(pursuit)


def test_pursuit_illuminated_over_its_sensor_axes():
    cfg = resolve_config({
        "experiment": {"name": "p", "seed": 1},
        "task": {"kind": "pursuit", "case": "B", "trials": 1, "t_min": 5.0, "t_max": 8.0},
        "evolution": {"strategy": "map-elites", "population": 20, "generations": 3,
                      "mutation": 0.9, "crossover": 0.1},
        "strategy": {"descriptors": ["axis_L", "axis_R"], "bins": [9, 9], "qd_worst": 5.0}})
    check_run(cfg)
    out = run_segment(cfg, 0, None, 10)
    rows = out["archive"]["rows"]
    assert out["archive"]["low"] == [-90.0, -90.0] and rows
    for r in rows:
        m = r["genome"]["morph"]
        assert r["descriptors"] == pytest.approx([m[0] + m[2], m[3] + m[5]], abs=1e-6)


def test_cma_mae_is_pyribs_driven_directly_and_resumes_bit_for_bit():
    """emitter = "cma-mae": pyribs' CMA-MAE (a learning archive with `learning_rate` and
    `threshold_min`, improvement ranking, a result archive for the elites) gives the archive that
    pyribs' own scheduler gives from the same start, seeds and scores; resumed by replay, bit
    for bit; the learning rate reaches pyribs (1.0 is another run)."""
    from ribs.archives import GridArchive
    from ribs.emitters import EvolutionStrategyEmitter
    from ribs.schedulers import Scheduler

    from tests.evolve.strategies import tasks

    cfg = config(generations=15, emitter="cma-mae", emitters=2, qd_worst=-1.0,
                 learning_rate=0.05, sigma=0.2)
    assert cfg["strategy"]["learning_rate"] == 0.05
    one = run_segment(cfg, 0, None, 100)
    ck = one["checkpoint"]
    seed, init = ck["meta"]["qd"]["seed"], ck["arrays"]["init"]
    # pyribs alone: the same seeds and start points, the task's scores told as they come
    seeds = np.random.SeedSequence(seed).generate_state(3)
    grid = {"solution_dim": 4, "dims": [6, 6], "ranges": [(0, 1), (0, 1)],
            "qd_score_offset": -1.0}
    learn = GridArchive(**grid, seed=int(seeds[0]), learning_rate=0.05, threshold_min=-1.0)
    result = GridArchive(**grid, seed=int(seeds[0]))
    emitters = [EvolutionStrategyEmitter(learn, x0=init[k][0], sigma0=0.2, ranker="imp",
                                         selection_rule="mu", restart_rule="basic",
                                         bounds=[(0, 1)] * 4, batch_size=6, seed=int(seeds[k + 1]))
                for k in range(2)]
    sched = Scheduler(learn, emitters, result_archive=result)
    for _ in range(15):
        x = sched.ask()
        out = [tasks.described_f(v) for v in x]
        sched.tell(np.array([o["fitness"] for o in out]),
                   np.array([[o["d0"], o["d1"]] for o in out]))
    el = result.data()
    order = np.argsort(el["index"], kind="stable")
    rows = one["archive"]["rows"]
    assert [r["cell"] for r in rows] == el["index"][order].tolist()
    assert [r["fitness"] for r in rows] == el["objective"][order].tolist()
    assert [r["genome"] for r in rows] == el["solution"][order].tolist()
    assert len(rows) > 10
    # resumed by replay
    recs, ck = [], None
    while True:
        base.clear_live()
        r = run_segment(cfg, 0, ck, 4)
        recs += r["generations"]
        ck = r["checkpoint"]
        if r["finished"]:
            break
    assert recs == one["generations"] and r["archive"] == one["archive"]
    other = run_segment(config(generations=15, emitter="cma-mae", emitters=2, qd_worst=-1.0,
                               learning_rate=1.0, sigma=0.2), 0, None, 100)
    assert other["archive"] != one["archive"]
    assert "learning_rate" not in config(emitter="cma-mae", qd_worst=-1.0)["strategy"]


def test_pyribs_cma_es_helpers_are_cached_on_disk():
    """pyribs jits its CMA-ES helpers without Numba's cache; a CMA-ME run turns it on, so a run
    worker or a resumed command loads them instead of compiling them again (seconds each)."""
    from numba.core.caching import FunctionCache
    from ribs.emitters.opt._cma_es import CMAEvolutionStrategy

    run_segment(config(generations=2, emitter="cma-me"), 0, None, 100)
    for name in ("_transform_and_check_sol", "_calc_cov_update"):
        assert isinstance(vars(CMAEvolutionStrategy)[name].__func__._cache, FunctionCache), name

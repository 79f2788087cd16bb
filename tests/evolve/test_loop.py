"""The generational loop: selection schemes, elitism, direction, stop at success, statistics and
checkpoints (one segment or many give identical records)."""

import io
import json

import numpy as np
import pytest

from evorobo.evolve import loop, selection
from evorobo.evolve.loop import EvolutionParams
from evorobo.evolve.problem import Evaluation, Problem
from evorobo.genomes.vector_space import VectorSpace
from evorobo.tasks.resolve import resolve_config, run_segment


def sphere(dim=5, target=0.7, tol=None):
    """Toy task: fitness = squared distance to `target` (minimised); success within `tol`."""
    space = VectorSpace(np.zeros(dim), np.ones(dim), sigma=0.1)

    def evaluate(pop, generation, seed):
        f = ((pop.x - target) ** 2).sum(axis=1)
        return Evaluation(f, None if tol is None else f < tol)

    return Problem(space, evaluate, maximize=False)


def params(**kw):
    base = dict(population=60, generations=30, crossover=0.5, mutation=0.5, elitism=0,
                stop_at_success=True)
    base.update(kw)
    return EvolutionParams(**base)


def run(problem, p, seed=0):
    state, rec = loop.init(problem, p, np.random.default_rng(seed))
    records = [rec]
    while not state.finished:
        state, rec = loop.step(problem, p, state)
        records.append(rec)
    return state, records


@pytest.mark.parametrize("sel", ["tournament", "truncation", "proportional"])
def test_every_selection_improves_the_toy_task(sel):
    prob = sphere()
    state, recs = run(prob, params(selection=sel, selection_ratio=0.3, tournament_size=3,
                                   elitism=1))
    assert len(recs) == 30 and recs[-1]["generation"] == 29
    assert recs[-1]["best"] < recs[0]["best"] / 5
    bests = [r["best"] for r in recs]
    assert all(b2 <= b1 for b1, b2 in zip(bests, bests[1:]))  # elitism: never worse
    for r in recs:
        assert r["best"] <= r["median"] <= r["worst"] and r["best"] <= r["mean"] <= r["worst"]
        assert r["mean_size"] == 5
    assert state.evaluations == 30 * 60 == recs[-1]["evaluations"]


def test_deterministic_tasks_reuse_the_scores_of_copies():
    calls = []

    def counted(prob):
        inner = prob.evaluate

        def evaluate(pop, g, seed):
            calls.append(len(pop))
            return inner(pop, g, seed)

        return Problem(prob.space, evaluate, maximize=False, deterministic=prob.deterministic)

    p = params(crossover=0.3, mutation=0.3, elitism=3)
    noisy = counted(sphere())
    _, recs = run(noisy, p)
    assert sum(calls) == 30 * 60
    calls.clear()
    det = counted(sphere())
    det.deterministic = True
    _, recs2 = run(det, p)
    assert sum(calls) == recs2[-1]["evaluations"] < 30 * 60 * 0.7
    strip = [{k: v for k, v in r.items() if k != "evaluations"} for r in recs]
    assert strip == [{k: v for k, v in r.items() if k != "evaluations"} for r in recs2]


def test_maximising_the_same_task_goes_the_other_way():
    prob = sphere()
    _, recs = run(prob, params(maximize=True, elitism=1))
    assert recs[-1]["best"] > recs[0]["best"]
    assert recs[-1]["best"] >= recs[-1]["worst"]


def test_stop_at_success_and_first_success():
    prob = sphere(tol=0.05)
    state, recs = run(prob, params(generations=200))
    assert recs[-1]["success"] and not any(r["success"] for r in recs[:-1])
    assert state.first_success == recs[-1]["generation"] < 199
    state2, recs2 = run(prob, params(generations=40, stop_at_success=False))
    assert len(recs2) == 40 and state2.first_success is not None


def test_tournament_of_the_whole_population_picks_the_best():
    rng = np.random.default_rng(0)
    fit = rng.random(50)
    idx = selection.tournament(fit, 200, 3000, True, rng)
    assert (idx == np.argmax(fit)).all()
    idx = selection.tournament(fit, 200, 3000, False, rng)
    assert (idx == np.argmin(fit)).all()
    fit[3] = np.nan  # NaN is never preferred
    assert 3 not in selection.tournament(fit, 500, 5, True, rng)


def test_truncation_keeps_only_the_top_share():
    rng = np.random.default_rng(1)
    fit = np.arange(100.0)
    idx = selection.truncation(fit, 5000, 0.2, True, rng)
    assert set(idx.tolist()) == set(range(80, 100))
    idx = selection.truncation(fit, 5000, 0.2, False, rng)
    assert set(idx.tolist()) == set(range(0, 20))


def test_proportional_frequencies_follow_the_weights():
    rng = np.random.default_rng(2)
    fit = np.array([0.0, 1.0, 3.0])  # weights f - min: 0, 1, 3
    idx = selection.proportional(fit, 40_000, True, rng)
    freq = np.bincount(idx, minlength=3) / len(idx)
    assert freq == pytest.approx([0, 0.25, 0.75], abs=0.01)
    idx = selection.proportional(fit, 40_000, False, rng)  # 1/(1+f-min): 1, 1/2, 1/4
    freq = np.bincount(idx, minlength=3) / len(idx)
    assert freq == pytest.approx(np.array([1, 0.5, 0.25]) / 1.75, abs=0.01)


def test_params_validation():
    from evorobo.config import section
    from evorobo.errors import UserError

    with pytest.raises(UserError, match="evolution.mutation"):
        section(EvolutionParams, {"crossover": 0.8, "mutation": 0.3}, "evolution")
    with pytest.raises(UserError, match="evolution.reproduction"):
        section(EvolutionParams, {"crossover": 0.8, "reproduction": 0.3}, "evolution")
    with pytest.raises(UserError, match="evolution.elitism"):
        section(EvolutionParams, {"population": 10, "elitism": 10}, "evolution")


def _through_storage(ck):
    """What a store does: JSON for meta, .npy bytes for arrays."""
    meta = json.loads(json.dumps(ck["meta"]))
    arrays = {}
    for k, a in ck["arrays"].items():
        buf = io.BytesIO()
        np.save(buf, a, allow_pickle=False)
        arrays[k] = np.load(io.BytesIO(buf.getvalue()), allow_pickle=False)
    return {"meta": meta, "arrays": arrays}


def _segments(config, run_index, size):
    records, ck, final = [], None, None
    while True:
        out = run_segment(config, run_index, ck, size)
        records += out["generations"]
        ck = _through_storage(out["checkpoint"])
        if out["finished"]:
            final = out["final"]
            break
        assert out["final"] is None
    return records, final


@pytest.mark.parametrize("genome", [{"kind": "gp"}, {"kind": "fsm", "grow": 0.1, "shrink": 0.1,
                                                     "max_states": 16}])
def test_one_segment_or_many_give_identical_records(genome):
    cfg = resolve_config({
        "experiment": {"seed": 5},
        "task": {"kind": "ant", "steps": 200},
        "genome": genome,
        "evolution": {"population": 60, "generations": 9, "stop_at_success": False,
                      "crossover": 0.6, "mutation": 0.3, "elitism": 2, "top_k": 3},
    })
    whole, final = _segments(cfg, 2, 100)
    assert len(whole) == 9
    for size in (1, 4):
        parts, final2 = _segments(cfg, 2, size)
        assert json.dumps(parts) == json.dumps(whole)
        assert json.dumps(final2) == json.dumps(final)
    other, _ = _segments(cfg, 3, 100)
    assert json.dumps(other) != json.dumps(whole)
    assert final["generations_run"] == 9 and final["evaluations"] == whole[-1]["evaluations"]
    assert 60 + 8 * 2 < final["evaluations"] < 540  # elites and copies are not re-evaluated
    assert len(final["top"]) == 3
    assert final["top"][0]["fitness"] >= final["top"][-1]["fitness"]
    assert final["best_fitness"] == max(r["best"] for r in whole)


def test_finished_checkpoint_gives_no_more_records():
    cfg = resolve_config({"task": {"kind": "ant", "steps": 50},
                          "evolution": {"population": 20, "generations": 2}})
    out = run_segment(cfg, 0, None, 10)
    assert out["finished"] and len(out["generations"]) == 2
    again = run_segment(cfg, 0, _through_storage(out["checkpoint"]), 10)
    assert again["finished"] and again["generations"] == []
    assert json.dumps(again["final"]) == json.dumps(out["final"])


def test_generation_stats_match_numpy():
    from evorobo.evolve.kernels import generation_stats

    rng = np.random.default_rng(4)
    for trial in range(50):
        n = int(rng.integers(1, 40))
        fit = rng.integers(0, 6, n).astype(float)  # many ties
        if trial % 3 == 0:
            fit[rng.random(n) < 0.3] = np.nan
        sizes = rng.integers(1, 100, n)
        for maximize in (True, False):
            b, best, mean, median, worst, msize = generation_stats(fit, maximize, sizes)
            finite = fit[~np.isnan(fit)]
            assert msize == pytest.approx(sizes.mean())
            if len(finite) == 0:
                assert b == 0 and np.isnan(best)
                continue
            key = np.where(np.isnan(fit), -np.inf, fit if maximize else -fit)
            assert b == int(np.argmax(key)) and best == fit[b]
            assert mean == pytest.approx(finite.mean())
            assert median == np.median(finite)
            assert worst == (finite.min() if maximize else finite.max())


def test_tournament_win_probabilities():
    # size 2 with replacement: the r-th worst of N wins with probability (r^2 - (r-1)^2) / N^2
    rng = np.random.default_rng(6)
    fit = rng.permutation(10).astype(float)
    idx = selection.tournament(fit, 200_000, 2, True, rng)
    freq = np.bincount(idx, minlength=10) / len(idx)
    r = fit + 1
    assert freq == pytest.approx((r**2 - (r - 1) ** 2) / 100, abs=0.005)

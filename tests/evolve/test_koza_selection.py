"""Koza's fitness-proportionate selection: adjusted fitness 1 / (1 + standardized),
drawn in proportion to it; other selections unchanged; usable from a config on the ant."""

import numpy as np
import pytest

from evorobo.evolve import selection
from evorobo.evolve.loop import EvolutionParams


def test_adjusted_fitness_is_kozas():
    # the ant: food eaten out of 89; standardized = food left; adjusted = 1 / (1 + left)
    fit = np.array([89.0, 88.0, 0.0, np.nan])
    a = selection.adjusted_fitness(fit, True, best=89.0)
    assert a[:3] == pytest.approx([1.0, 0.5, 1 / 90])
    assert a[3] == 0.0
    # minimising: the raw score is standardized (0 best) unless a best is given
    assert selection.adjusted_fitness(np.array([0.0, 3.0]), False) == pytest.approx([1, 0.25])
    assert selection.adjusted_fitness(np.array([2.0, 5.0]), False, 2.0) == pytest.approx(
        [1, 0.25])
    with pytest.raises(ValueError, match="best attainable"):
        selection.adjusted_fitness(fit, True)
    with pytest.raises(ValueError, match="beats"):
        selection.adjusted_fitness(np.array([90.0]), True, best=89.0)


def test_koza_frequencies_follow_the_normalized_fitness():
    rng = np.random.default_rng(3)
    fit = np.array([89.0, 88.0, 86.0, 0.0])  # adjusted 1, 1/2, 1/4, 1/90
    idx = selection.koza(fit, 200_000, True, rng, best=89.0)
    freq = np.bincount(idx, minlength=4) / len(idx)
    a = np.array([1, 0.5, 0.25, 1 / 90])
    assert freq == pytest.approx(a / a.sum(), abs=0.004)
    # a NaN score is never drawn while others can be; all NaN: uniform
    idx = selection.koza(np.array([np.nan, 10.0]), 1000, True, rng, best=89.0)
    assert set(idx.tolist()) == {1}
    idx = selection.koza(np.array([np.nan, np.nan]), 1000, True, rng, best=89.0)
    assert set(idx.tolist()) == {0, 1}


def test_koza_is_reproducible_and_dispatched_by_name():
    fit = np.random.default_rng(0).integers(0, 90, 500).astype(float)
    p = EvolutionParams(selection="koza")
    a = selection.select(fit, 500, p, True, np.random.default_rng(7), best=89.0)
    b = selection.koza(fit, 500, True, np.random.default_rng(7), best=89.0)
    assert np.array_equal(a, b)


def test_other_selections_ignore_best():
    fit = np.random.default_rng(1).random(300)
    for sel in ("tournament", "truncation", "proportional"):
        p = EvolutionParams(selection=sel, selection_ratio=0.3)
        a = selection.select(fit, 300, p, True, np.random.default_rng(5))
        b = selection.select(fit, 300, p, True, np.random.default_rng(5), best=1.0)
        assert np.array_equal(a, b)


def test_koza_gp_run_on_the_ant_from_a_config():
    from evorobo.tasks.resolve import resolve_config, run_full

    cfg = resolve_config({
        "experiment": {"name": "k", "seed": 3},
        "task": {"kind": "ant", "trail": "santafe", "steps": 400},
        "genome": {"kind": "gp", "max_size": 32000},
        "evolution": {"population": 60, "generations": 6, "selection": "koza",
                      "crossover": 0.9, "reproduction": 0.1, "stop_at_success": False},
    })
    out = run_full(cfg, 0)
    assert len(out["generations"]) == 6
    again = run_full(cfg, 0)
    assert [r["best"] for r in out["generations"]] == [r["best"] for r in again["generations"]]
    # the task without a known best cannot use it
    from evorobo.evolve import loop
    from tests.evolve.test_loop import sphere

    prob = sphere()
    prob.maximize = True
    state, _ = loop.init(prob, EvolutionParams(population=10, selection="koza"),
                         np.random.default_rng(0))
    with pytest.raises(ValueError, match="best attainable"):
        loop.step(prob, EvolutionParams(population=10, selection="koza"), state)

"""Roulette selection on raw scores against a plain-Python wheel, and `elite_indices` (the fast
path for a few of many) against sorting everything."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from evorobo.evolve.selection import elite_indices, roulette, select


def roulette_reference(fit, n, rng):
    """Spin by spin: the first j whose running total exceeds u * total."""
    w = [0.0 if np.isnan(f) else float(f) for f in fit]
    total = sum(w)
    out = []
    for u in rng.random(n):
        acc, x, j = w[0], u * total, 0
        while acc <= x and j + 1 < len(w):
            j += 1
            acc += w[j]
        out.append(j)
    return np.array(out)


@settings(max_examples=50, deadline=None)
@given(fit=hs.lists(hs.one_of(hs.integers(0, 89).map(float), hs.just(float("nan"))),
                    min_size=1, max_size=60),
       n=hs.integers(0, 50), seed=hs.integers(0, 2**32 - 1))
def test_roulette_matches_the_reference(fit, n, seed):
    fit = np.array(fit)
    got = roulette(fit, n, True, np.random.default_rng(seed))
    if np.nansum(fit) <= 0:  # nothing ate: a uniform choice
        assert np.array_equal(got, np.random.default_rng(seed).integers(0, len(fit), size=n))
    else:
        assert np.array_equal(got, roulette_reference(fit, n, np.random.default_rng(seed)))
        assert np.all(np.nan_to_num(fit)[got] > 0)


def test_roulette_frequencies_and_refusals():
    fit = np.array([0.0, 1.0, 3.0, 0.0])
    idx = roulette(fit, 40_000, True, np.random.default_rng(0))
    assert np.bincount(idx, minlength=4) / 40_000 == pytest.approx([0, 0.25, 0.75, 0], abs=0.01)

    class P:
        selection = "roulette"

    assert np.array_equal(select(fit, 5, P, True, np.random.default_rng(4)),
                          roulette(fit, 5, True, np.random.default_rng(4)))
    with pytest.raises(ValueError, match=">= 0"):
        roulette(np.array([1.0, -2.0]), 3, True, np.random.default_rng(0))
    with pytest.raises(ValueError, match="maximised"):
        roulette(fit, 3, False, np.random.default_rng(0))


@settings(max_examples=100, deadline=None)
@given(fit=hs.lists(hs.one_of(hs.integers(-3, 3).map(float), hs.just(float("nan")),
                              hs.just(float("inf"))), min_size=1, max_size=200),
       k=hs.integers(0, 30), maximize=hs.booleans())
def test_elite_indices_equal_a_stable_sort_of_all(fit, k, maximize):
    fit = np.array(fit)
    key = np.where(np.isnan(fit), -np.inf, fit if maximize else -fit)
    assert np.array_equal(elite_indices(fit, k, maximize),
                          np.argsort(-key, kind="stable")[:k])

"""User operators for the tests: deterministic, so each scheme's next population is computed by
hand (`evolution.selection = "tests.evolve.ops:in_order"` and so on)."""

import numpy as np


def in_order(fitness, n, maximize, rng):
    """Parents 0, 1, 2, ... (wrapping around)."""
    return np.arange(n) % len(fitness)


def plus_ten(genome, rng):
    return genome + 10.0


def swap(a, b, rng):
    return b, a


def best_only(fitness, n, maximize, rng):
    key = np.where(np.isnan(fitness), -np.inf, fitness if maximize else -fitness)
    return np.full(n, int(np.argmax(key)))


def two_args(fitness, n):  # the wrong signature for a selection
    return np.arange(n)


def bad_indices(fitness, n, maximize, rng):
    return np.full(n, len(fitness) + 3)


def one_child(a, b, rng):
    return a


NOT_A_FUNCTION = 3

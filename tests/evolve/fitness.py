"""A task of one's own for the loop's tests: maximise the first value of a vector in [0, 100]."""

import evorobo


def first(x):
    return float(x[0])


line = evorobo.function_task(first, genome="vector", length=2, low=0.0, high=100.0,
                             sigma=0.05)

"""Counter-based random numbers for Numba kernels (SplitMix64).

A kernel gets one 64-bit seed drawn from the run's numpy Generator and derives an independent
stream per lane with `stream(seed, lane)`; results never depend on threads or chunking.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S11 = np.uint64(11)
_INV53 = 1.0 / 9007199254740992.0


@njit(cache=True, inline="always")
def mix(z: np.uint64) -> np.uint64:
    """SplitMix64's finaliser: a well-mixed 64-bit value of `z`."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@njit(cache=True)
def stream(seed: int | np.uint64, lane: int) -> np.ndarray:
    """A one-element uint64 state array for lane `lane` of kernel seed `seed`."""
    st = np.empty(1, np.uint64)
    st[0] = mix(np.uint64(seed) ^ mix(np.uint64(lane) * _GOLDEN + _GOLDEN))
    return st


@njit(cache=True, inline="always")
def reseed(st: np.ndarray, seed: int | np.uint64, lane: int) -> None:
    """Point an existing state array at lane `lane` (as `stream`, without allocating)."""
    st[0] = mix(np.uint64(seed) ^ mix(np.uint64(lane) * _GOLDEN + _GOLDEN))


@njit(cache=True, inline="always")
def next_u64(st: np.ndarray) -> np.uint64:
    """The next 64-bit value of the SplitMix64 stream whose counter is `st[0]`."""
    st[0] += _GOLDEN
    return mix(st[0])


@njit(cache=True, inline="always")
def uniform(st: np.ndarray) -> float:
    """A float in [0, 1)."""
    return float(next_u64(st) >> _S11) * _INV53


@njit(cache=True, inline="always")
def below(st: np.ndarray, n: int) -> int:
    """An int in [0, n) for n >= 1."""
    k = int(uniform(st) * n)
    return k if k < n else n - 1


def draw_seed(rng: np.random.Generator) -> int:
    """A kernel seed from the run's Generator (one draw, in 0..2**63 - 2)."""
    return int(rng.integers(0, 2**63 - 1))

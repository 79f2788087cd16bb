"""The counter-based random numbers of the pursuit kernels (`kernel`, `rk4`): a splitmix64
finaliser chained over a key (seed, stream, a, b, c), and what is drawn from it: uniforms,
normals, the two-wheeled target's actions, the trials' starts and lengths, and the G-P noise of
development. The streams and keys are listed in `kernel`'s docstring; a draw's value depends
only on its key, so results never depend on threads, batch layout or worker count.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from evorobo.genomes.rand import mix as mix64  # the splitmix64 finaliser
from evorobo.tasks.pursuit.model import TARGET_ACTION_CDF

GOLD = np.uint64(0x9E3779B97F4A7C15)
_S11 = np.uint64(11)
_INV53 = 1.0 / 9007199254740992.0
TWO_PI = 2.0 * math.pi
STREAM_SENSOR, STREAM_TARGET, STREAM_INIT, STREAM_GP = 1, 2, 3, 4
_CDF = TARGET_ACTION_CDF.copy()


@njit(cache=True)
def key_hash(seed: int | np.uint64, stream: int, a: int, b: int, c: int) -> np.uint64:
    """A 64-bit key of (seed, stream, a, b, c): the counter of a random draw, the same whatever
    thread or process draws it."""
    h = mix64(np.uint64(seed) ^ GOLD)
    h = mix64((h ^ np.uint64(stream)) + GOLD)
    h = mix64((h ^ np.uint64(a)) + GOLD)
    h = mix64((h ^ np.uint64(b)) + GOLD)
    return mix64((h ^ np.uint64(c)) + GOLD)


@njit(cache=True, inline="always")
def key_prefix(seed: int | np.uint64, stream: int, a: int, b: int) -> np.uint64:
    """`key_hash(seed, stream, a, b, c) == key_last(key_prefix(seed, stream, a, b), c)`."""
    h = mix64(np.uint64(seed) ^ GOLD)
    h = mix64((h ^ np.uint64(stream)) + GOLD)
    h = mix64((h ^ np.uint64(a)) + GOLD)
    return mix64((h ^ np.uint64(b)) + GOLD)


@njit(cache=True, inline="always")
def key_last(prefix: np.uint64, c: int) -> np.uint64:
    """`key_hash` with its last field `c` added to a prefix made by `key_prefix`."""
    return mix64((prefix ^ np.uint64(c)) + GOLD)


@njit(cache=True)
def uniform(h: np.uint64) -> float:
    """A uniform float in [0, 1) from the 53 high bits of a key."""
    return float(h >> _S11) * _INV53


@njit(cache=True)
def normal(h: np.uint64) -> float:
    """Standard normal from one hash value (Box-Muller, cosine branch)."""
    u1 = (float(h >> _S11) + 0.5) * _INV53
    u2 = float(mix64(h + GOLD) >> _S11) * _INV53
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(TWO_PI * u2)


@njit(cache=True, inline="always")
def target_action(u: float) -> int:
    """The two-wheeled target's action for a uniform draw u (TARGET_ACTION_CDF)."""
    a = 0
    while a < 4 and u >= _CDF[a]:
        a += 1
    return a


@njit(cache=True)
def trial_setups(seed: int | np.uint64, n_trials: int, sample: float, t_min: float, t_max: float,
                 half: float, min_gap: float) -> np.ndarray:
    """Start state and length of each trial: (rx, ry, rtheta, tx, ty, tphi, n_samples)."""
    out = np.zeros((n_trials, 7))
    for j in range(n_trials):
        n = int(round((t_min + (t_max - t_min) * uniform(key_hash(seed, STREAM_INIT, j, 0, 0)))
                      / sample))
        attempt = 0
        while True:
            u = np.empty(6)
            for k in range(6):
                u[k] = uniform(key_hash(seed, STREAM_INIT, j, 1 + 6 * attempt + k, 0))
            rx, ry = (2 * u[0] - 1) * half, (2 * u[1] - 1) * half
            tx, ty = (2 * u[3] - 1) * half, (2 * u[4] - 1) * half
            attempt += 1
            if (rx - tx) ** 2 + (ry - ty) ** 2 >= min_gap * min_gap or attempt > 1000:
                break
        out[j, 0], out[j, 1], out[j, 2] = rx, ry, TWO_PI * u[2] - math.pi
        out[j, 3], out[j, 4], out[j, 5] = tx, ty, TWO_PI * u[5] - math.pi
        out[j, 6] = n
    return out


@njit(cache=True)
def gp_noise(morphs_deg: np.ndarray, keys: np.ndarray, seed: int | np.uint64, ratio: float,
             sd: float, clip: float, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Development with G-P noise: an individual is disturbed with probability `ratio`; then each
    of its 6 angles gets a normal disturbance (sd, clipped to +-clip degrees), kept in range."""
    out = morphs_deg.copy()
    for i in range(out.shape[0]):
        if uniform(key_hash(seed, STREAM_GP, keys[i], 6, 0)) >= ratio:
            continue
        for g in range(6):
            z = sd * normal(key_hash(seed, STREAM_GP, keys[i], g, 0))
            z = min(max(z, -clip), clip)
            out[i, g] = min(max(out[i, g] + z, low[g]), high[g])
    return out

"""Small Numba kernels of the loop: tournaments and per-generation statistics (one call each,
so a generation's bookkeeping stays far below its evaluation)."""

from __future__ import annotations

import numpy as np
from numba import njit

from evorobo.genomes.rand import below, reseed


@njit(cache=True)
def tournament(fit: np.ndarray, maximize: bool, n: int, size: int, seed: int) -> np.ndarray:
    """n tournaments of `size` entrants drawn with replacement; the better fitness wins (NaN is
    worst), ties go to the first drawn. Tournament i uses stream (seed, i)."""
    m = fit.shape[0]
    key = np.empty(m)  # larger is better (`selection.rank_key`, here without its temporaries)
    for j in range(m):
        f = fit[j]
        key[j] = -np.inf if f != f else (f if maximize else -f)
    out = np.empty(n, np.int64)
    st = np.empty(1, np.uint64)
    for i in range(n):
        reseed(st, seed, i)
        best = below(st, m)
        for _ in range(size - 1):
            c = below(st, m)
            if key[np.uint64(c)] > key[np.uint64(best)]:  # unsigned: no wraparound check
                best = c
        out[i] = best
    return out


@njit(cache=True)
def generation_stats(fit: np.ndarray, maximize: bool,
                     sizes: np.ndarray) -> tuple[int, float, float, float, float, float]:
    """(best index, best, mean, median, worst, mean size) over the non-NaN scores; the best is
    the first of the largest (maximising) or smallest; NaN everywhere: index 0, NaN stats."""
    n = fit.shape[0]
    vals = np.empty(n, np.float64)
    cnt = 0
    total = 0.0
    best = -1
    for i in range(n):
        f = fit[i]
        if np.isnan(f):
            continue
        vals[cnt] = f
        cnt += 1
        total += f
        if best < 0 or (f > fit[best] if maximize else f < fit[best]):
            best = i
    size_mean = 0.0
    for i in range(n):
        size_mean += sizes[i]
    size_mean /= max(n, 1)
    if cnt == 0:
        return 0, np.nan, np.nan, np.nan, np.nan, size_mean
    v = np.sort(vals[:cnt])
    if cnt % 2:
        median = v[cnt // 2]
    else:
        median = 0.5 * (v[cnt // 2 - 1] + v[cnt // 2])
    worst = v[0] if maximize else v[cnt - 1]
    return best, fit[best], total / cnt, median, worst, size_mean

"""Pareto fronts: non-dominated sorting, crowding distance (Deb et al. 2002) and the exact
hypervolume. Every function takes objectives to be *minimised* (negate those maximised), as a
float64[n, m] array; NaN counts as the worst value (+inf).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def _clean(f: ArrayLike) -> np.ndarray:
    f = np.asarray(f, np.float64)
    if f.ndim != 2:
        raise ValueError("objectives must be a 2-D array [points, objectives]")
    return np.where(np.isnan(f), np.inf, f)


def dominates(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """a[i] dominates b[j] (no worse in every objective, better in one): bool[len(a), len(b)]."""
    a, b = _clean(a), _clean(b)
    le = np.all(a[:, None, :] <= b[None, :, :], axis=2)
    lt = np.any(a[:, None, :] < b[None, :, :], axis=2)
    return le & lt


def non_dominated_fronts(f: ArrayLike) -> list[np.ndarray]:
    """The fronts, best first: index arrays (ascending) into the points."""
    f = _clean(f)
    n = len(f)
    if n == 0:
        return []
    dom = dominates(f, f)  # dom[i, j]: i dominates j
    count = dom.sum(axis=0)  # how many points dominate each point
    left = np.ones(n, bool)
    fronts = []
    while left.any():
        front = np.flatnonzero(left & (count == 0))
        fronts.append(front)
        left[front] = False
        count = count - dom[front].sum(axis=0)
    return fronts


def ranks(f: np.ndarray) -> np.ndarray:
    """Each point's front (0: non-dominated)."""
    out = np.zeros(len(f), np.int64)
    for r, front in enumerate(non_dominated_fronts(f)):
        out[front] = r
    return out


def crowding_distance(f: ArrayLike) -> np.ndarray:
    """Deb's crowding distance of the points of one front: per objective, the points sorted
    (ties by index), the two ends infinite, the others the gap between their neighbours over the
    objective's range; an objective with no range adds nothing."""
    f = _clean(f)
    n, m = f.shape
    dist = np.zeros(n)
    if n <= 2:
        dist[:] = np.inf
        return dist
    for k in range(m):
        order = np.lexsort((np.arange(n), f[:, k]))
        v = f[order, k]
        dist[order[0]] = dist[order[-1]] = np.inf
        with np.errstate(over="ignore", invalid="ignore"):  # NaN objectives (inf here) or
            span = v[-1] - v[0]  # ends 1e308 apart: no range, as below
        if not np.isfinite(span) or span == 0:
            continue
        dist[order[1:-1]] += (v[2:] - v[:-2]) / span
    return dist


def survivors(f: ArrayLike, n: int) -> np.ndarray:
    """NSGA-II's environmental selection: the best `n` points, whole fronts first, the last front
    cut by crowding distance (largest first; ties to the earlier). Indices ascending."""
    chosen: list[np.ndarray] = []
    left = n
    for front in non_dominated_fronts(f):
        if left <= 0:
            break
        if len(front) <= left:
            chosen.append(front)
            left -= len(front)
            continue
        d = crowding_distance(np.asarray(f, np.float64)[front])
        order = np.lexsort((np.arange(len(front)), -d))
        chosen.append(front[order[:left]])
        left = 0
    return np.sort(np.concatenate(chosen)) if chosen else np.zeros(0, np.int64)


def hypervolume(f: ArrayLike, reference: ArrayLike) -> float:
    """The exact volume dominated by the points and bounded by `reference` (points that are
    not better than the reference in every objective add nothing). Two objectives: a sweep;
    more: slicing along the last objective (exponential in m, fine for small fronts)."""
    f = _clean(f)
    ref = np.asarray(reference, np.float64)
    if f.shape[1] != len(ref):
        raise ValueError(f"the reference point has {len(ref)} values for {f.shape[1]} "
                         f"objectives")
    f = f[np.all(f < ref, axis=1)]
    if len(f) == 0:
        return 0.0
    return float(_hv(np.unique(f, axis=0), ref))


def _nd(f: np.ndarray) -> np.ndarray:
    return f[~dominates(f, f).any(axis=0)]


def _hv(f: np.ndarray, ref: np.ndarray) -> float:
    m = f.shape[1]
    if m == 1:
        return float(ref[0] - f[:, 0].min())
    if m == 2:
        p = _nd(f)
        p = p[np.argsort(p[:, 0], kind="stable")]
        xs = np.append(p[1:, 0], ref[0])
        return float(np.sum((xs - p[:, 0]) * (ref[1] - p[:, 1])))
    order = np.argsort(f[:, -1], kind="stable")
    f = f[order]
    total = 0.0
    for i in range(len(f)):
        top = f[i + 1, -1] if i + 1 < len(f) else ref[-1]
        depth = top - f[i, -1]
        if depth > 0:
            total += _hv(_nd(f[: i + 1, :-1]), ref[:-1]) * depth
    return total

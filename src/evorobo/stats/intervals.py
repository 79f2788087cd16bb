"""Intervals the studies and the report show beside a mean or a share: a mean with a Student-t or
a normal interval, a mean with its standard deviation, Clopper-Pearson through
`scipy.stats.binomtest`, and percentile bootstraps that resample whole runs (the elites of one run
are near-copies, so runs, not elites, are the independent units).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable

    from numpy.typing import ArrayLike


def mean_t(x: ArrayLike | Iterable[float | None],
           level: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high) with a Student-t interval over the finite values of `x` (None and NaN
    left out); NaN bounds for fewer than two values, all NaN for none."""
    x = np.asarray([v for v in x if v is not None and math.isfinite(v)], dtype=np.float64)
    if len(x) == 0:
        return math.nan, math.nan, math.nan
    m = float(x.mean())
    if len(x) < 2:
        return m, math.nan, math.nan
    from scipy import stats

    h = float(stats.t.ppf(0.5 + level / 2, len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x)))
    return m, m - h, m + h


def welch_difference(x: ArrayLike, y: ArrayLike,
                     level: float = 0.95) -> tuple[float, float, float]:
    """(mean(x) - mean(y), low, high): Welch's interval (Welch-Satterthwaite degrees of freedom,
    not an integer); a zero-width interval where both samples are constant."""
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    d = float(x.mean() - y.mean())
    vx, vy = x.var(ddof=1) / len(x), y.var(ddof=1) / len(y)
    se = math.sqrt(vx + vy)
    if se == 0:
        return d, d, d
    from scipy import stats

    df = (vx + vy) ** 2 / (vx ** 2 / (len(x) - 1) + vy ** 2 / (len(y) - 1))
    h = float(stats.t.ppf(0.5 + level / 2, df)) * se
    return d, d - h, d + h


def mean_normal(v: ArrayLike) -> tuple[float, float]:
    """(mean, half-width) of a normal 95 % interval, 1.96 standard errors (half-width 0 for one
    value)."""
    v = np.asarray(v, dtype=np.float64)
    h = 1.96 * v.std(ddof=1) / np.sqrt(v.size) if v.size > 1 else 0.0
    return v.mean(), h


def mean_sd(vals: Iterable[float | None]) -> tuple[float, float, int]:
    """(mean, sample standard deviation, n) of the values that are not None (sd 0 for one value,
    (NaN, NaN, 0) for none)."""
    v = np.asarray([x for x in vals if x is not None], float)
    if len(v) == 0:
        return (float("nan"), float("nan"), 0)
    return (float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0, len(v))


def median_order(x: Iterable[float | None],
                 level: float = 0.95) -> tuple[float, float, float, float]:
    """(median, low, high, coverage): the distribution-free interval of the median from order
    statistics, [x(j), x(n + 1 - j)] with the largest j whose exact coverage 1 - 2 P(B <= j - 1),
    B ~ Binomial(n, 1/2), is at least `level` (it holds for any continuous distribution; with
    ties it is conservative). With too few values for `level` (n <= 5 at 95 %) the interval is
    the whole range and `coverage` says how much less it holds. NaN for no values."""
    from scipy import stats

    v = np.sort(np.asarray([a for a in x if a is not None and math.isfinite(a)], np.float64))
    n = len(v)
    if n == 0:
        return math.nan, math.nan, math.nan, math.nan
    med = float(np.median(v))
    j = 1
    while j + 1 <= (n + 1) // 2 and 1 - 2 * stats.binom.cdf(j, n, 0.5) >= level:
        j += 1
    cover = float(1 - 2 * stats.binom.cdf(j - 1, n, 0.5))
    return med, float(v[j - 1]), float(v[n - j]), cover


def clopper_pearson_binomtest(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Exact (Clopper-Pearson) interval of k successes in n by `scipy.stats.binomtest` (root
    finding: its last digits can differ from `evorobo.stats.rates.clopper_pearson`, which uses
    beta quantiles); (NaN, NaN) for n = 0."""
    from scipy.stats import binomtest

    if n == 0:
        return (float("nan"), float("nan"))
    ci = binomtest(k, n).proportion_ci(level, method="exact")
    return (float(ci.low), float(ci.high))


def run_bootstrap_share(flags: ArrayLike, runs: ArrayLike, reps: int = 2000,
                        seed: int = 0) -> tuple[float, float]:
    """95 % percentile interval of the share of true `flags` over elites, resampling whole runs
    (`runs[i]` is the run of elite i); (NaN, NaN) for fewer than two runs."""
    flags = np.asarray(flags, float)
    runs = np.asarray(runs)
    ids = np.unique(runs)
    if len(ids) < 2:
        return (float("nan"), float("nan"))
    rng = np.random.default_rng(seed)
    sums = np.array([flags[runs == r].sum() for r in ids])
    counts = np.array([(runs == r).sum() for r in ids])
    resampled = rng.integers(0, len(ids), (reps, len(ids)))
    shares = sums[resampled].sum(1) / counts[resampled].sum(1)
    return (float(np.quantile(shares, 0.025)), float(np.quantile(shares, 0.975)))


def _by_run(rows) -> list[list]:
    by = {}
    for r in rows:
        by.setdefault(r["run"], []).append(r)
    return list(by.values())


def run_bootstrap(stat: Callable[..., float], *samples: list[dict[str, Any]], reps: int = 1000,
                  seed: int = 0) -> tuple[float, float]:
    """95 % percentile interval of stat(*samples), resampling whole runs within each sample. A
    sample is a list of rows with a "run" key; NaN values of the statistic are left out, and the
    interval is (NaN, NaN) when a sample has fewer than two runs or over half the values are
    NaN."""
    groups = [_by_run(s) for s in samples]
    if any(len(g) < 2 for g in groups):
        return (float("nan"), float("nan"))
    rng = np.random.default_rng(seed)
    vals = []
    for _ in range(reps):
        picked = [[r for i in rng.integers(0, len(g), len(g)) for r in g[i]] for g in groups]
        v = stat(*picked)
        if v == v:
            vals.append(v)
    if len(vals) < reps // 2:
        return (float("nan"), float("nan"))
    return (float(np.quantile(vals, 0.025)), float(np.quantile(vals, 0.975)))

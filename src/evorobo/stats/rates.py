"""Success rates with intervals: exact Clopper-Pearson and Bayesian beta posterior.

All functions take counts (``successes`` out of ``runs``) as ints or integer arrays and are
vectorised over them. Intervals are two-sided and equal-tailed with level ``level`` (0.95).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats

Prior = Literal["jeffreys", "uniform"]
Method = Literal["jeffreys", "uniform", "clopper-pearson"]

# Beta(a, b) prior parameters: Jeffreys, Beta(1/2, 1/2), or uniform, Beta(1, 1) (Laplace; the
# prior behind Lee's (a + b + 2) / (a + 1)).
PRIORS: dict[str, tuple[float, float]] = {"jeffreys": (0.5, 0.5), "uniform": (1.0, 1.0)}

# The interval the rest of evorobo reports by default. At n = 50 runs its exact coverage stays
# within 91.5-97.6 % for every p in [0.02, 0.98] and is 95-96 % for p in 0.15-0.3 and 0.7-0.8
# (the 2,000-batch simulations of tests/stats/test_rates.py land in 93-97 %). Jeffreys falls to
# 88.5 % at p = 0.05, where small success rates are common; Clopper-Pearson is conservative
# (>= 95 % always, ~97 % typically). Measured tables: docs/memory-study.md.
DEFAULT_METHOD: Method = "uniform"

Rate = float | NDArray[np.float64]
"""A float for scalar counts, an array for arrays of counts."""
Interval = tuple[float, float] | tuple[NDArray[np.float64], NDArray[np.float64]]
"""(lower, upper): floats for scalar counts, arrays for arrays of counts."""


def _counts(successes: ArrayLike, runs: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    k = np.asarray(successes)
    n = np.asarray(runs)
    if np.any(n < 0) or np.any(k < 0) or np.any(k > n):
        raise ValueError("need 0 <= successes <= runs")
    return k.astype(np.float64), n.astype(np.float64)


def success_rate(successes: ArrayLike, runs: ArrayLike) -> Rate:
    """The observed success rate k/n (NaN where n = 0)."""
    k, n = _counts(successes, runs)
    with np.errstate(invalid="ignore", divide="ignore"):
        rate = np.where(n > 0, k / np.where(n > 0, n, 1), np.nan)
    return rate if rate.ndim else float(rate)


def clopper_pearson(successes: ArrayLike, runs: ArrayLike, level: float = 0.95) -> Interval:
    """Exact (Clopper-Pearson) interval: lower = 0 when k = 0, upper = 1 when k = n."""
    k, n = _counts(successes, runs)
    alpha = 1.0 - level
    with np.errstate(invalid="ignore"):
        lo = np.where(k > 0, stats.beta.ppf(alpha / 2, k, n - k + 1), 0.0)
        hi = np.where(k < n, stats.beta.ppf(1 - alpha / 2, k + 1, n - k), 1.0)
    return _pair(lo, hi)


def beta_posterior(successes: ArrayLike, runs: ArrayLike, level: float = 0.95,
                   prior: Prior = "jeffreys") -> Interval:
    """Equal-tailed credible interval of the Beta(k + a, n - k + b) posterior.

    The bounds are set to 0 when k = 0 and to 1 when k = n (the boundary correction of Brown, Cai
    & DasGupta): no success cannot rule out P = 0 (so the effort stays unbounded above), and it
    keeps the Jeffreys interval's coverage near the nominal level at the edges.
    """
    if prior not in PRIORS:
        raise ValueError(f"unknown prior {prior!r}: use one of {sorted(PRIORS)}")
    k, n = _counts(successes, runs)
    a, b = PRIORS[prior]
    alpha = 1.0 - level
    lo = stats.beta.ppf(alpha / 2, k + a, n - k + b)
    hi = stats.beta.ppf(1 - alpha / 2, k + a, n - k + b)
    lo = np.where(k == 0, 0.0, lo)
    hi = np.where(k == n, 1.0, hi)
    return _pair(lo, hi)


def posterior_params(successes: ArrayLike, runs: ArrayLike, prior: Prior = "jeffreys"
                     ) -> tuple[float, float]:
    """Parameters (alpha, beta) of the beta posterior of the success probability."""
    a, b = PRIORS[prior]
    k, n = _counts(successes, runs)
    return float(k + a), float(n - k + b)


def interval(successes: ArrayLike, runs: ArrayLike, level: float = 0.95,
             method: Method = DEFAULT_METHOD) -> Interval:
    """The success-rate interval by name: "jeffreys", "uniform" or "clopper-pearson"."""
    if method == "clopper-pearson":
        return clopper_pearson(successes, runs, level)
    if method in PRIORS:
        return beta_posterior(successes, runs, level, prior=method)
    raise ValueError(f"unknown interval method {method!r}")


@dataclass(frozen=True)
class TwoProportions:
    """Test of equal success proportions k1/n1 = k2/n2: the pooled two-sample z statistic with
    its two-sided p-value (the chi-square test of the 2x2 table without continuity correction),
    Fisher's exact two-sided p-value, and the difference p1 - p2 with its Newcombe (Wilson score)
    95 % interval."""

    z: float
    p_value: float
    fisher_p: float
    difference: float
    difference_ci: tuple[float, float]


def two_proportions(k1: int, n1: int, k2: int, n2: int, level: float = 0.95) -> TwoProportions:
    """Two success rates compared: the difference with its interval, the pooled z-test and Fisher's
    exact test."""
    if n1 < 1 or n2 < 1 or not (0 <= k1 <= n1 and 0 <= k2 <= n2):
        raise ValueError("need 0 <= successes <= runs and runs >= 1")
    p1, p2 = k1 / n1, k2 / n2
    pooled = (k1 + k2) / (n1 + n2)
    se = np.sqrt(pooled * (1 - pooled) * (1 / n1 + 1 / n2))
    if se > 0:
        z = (p1 - p2) / se
        p = float(2 * stats.norm.sf(abs(z)))
    else:  # both all successes or all failures: no evidence of a difference
        z, p = 0.0, 1.0
    fisher = float(stats.fisher_exact([[k1, n1 - k1], [k2, n2 - k2]])[1])
    zq = stats.norm.ppf(0.5 + level / 2)

    def wilson(k: int, n: int) -> tuple[float, float]:
        c = (k + zq * zq / 2) / (n + zq * zq)
        h = zq * np.sqrt(k * (n - k) / n + zq * zq / 4) / (n + zq * zq)
        return c - h, c + h

    l1, u1 = wilson(k1, n1)
    l2, u2 = wilson(k2, n2)
    d = p1 - p2
    lo = d - np.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2)
    hi = d + np.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2)
    return TwoProportions(float(z), p, fisher, float(d), (float(lo), float(hi)))


def _pair(lo: np.ndarray, hi: np.ndarray) -> Interval:
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    if lo.ndim == 0:
        return float(lo), float(hi)
    return lo, hi

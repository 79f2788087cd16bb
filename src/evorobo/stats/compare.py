"""Comparing strategies: Fisher's exact test, P(p1 > p2) under beta posteriors,
Mann-Whitney on best fitness, Wilcoxon's signed-rank test of paired differences, Spearman's
rank correlation, and a pairwise matrix with Holm's
correction."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy import integrate, stats

from evorobo.stats import rates


def fisher(k1: int, n1: int, k2: int, n2: int) -> float:
    """Two-sided p-value of Fisher's exact test on successes k1/n1 against k2/n2."""
    if n1 <= 0 or n2 <= 0:
        raise ValueError("each strategy needs at least one run")
    table = [[k1, n1 - k1], [k2, n2 - k2]]
    return float(stats.fisher_exact(table, alternative="two-sided").pvalue)


def prob_greater(k1: int, n1: int, k2: int, n2: int, prior: rates.Prior = "jeffreys") -> float:
    """Posterior probability that success rate 1 exceeds success rate 2 (independent betas).

    P = E[F2(p1)] = integral over u in (0, 1) of F2(Q1(u)): a bounded integrand, unlike the
    density form, whose Jeffreys densities are infinite at 0 and 1.
    """
    a1, b1 = rates.posterior_params(k1, n1, prior)
    a2, b2 = rates.posterior_params(k2, n2, prior)

    def f(u: float) -> float:
        return float(stats.beta.cdf(stats.beta.ppf(u, a1, b1), a2, b2))

    value, _ = integrate.quad(f, 0.0, 1.0, limit=200, epsabs=1e-10, epsrel=1e-8)
    return float(min(1.0, max(0.0, value)))


def mann_whitney(x: ArrayLike, y: ArrayLike) -> float:
    """Two-sided Mann-Whitney U p-value on two samples of best fitness (1.0 when all tie)."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if x.size == 0 or y.size == 0:
        raise ValueError("each strategy needs at least one best-fitness value")
    both = np.concatenate([x, y])
    if np.all(both == both[0]):
        return 1.0
    return float(stats.mannwhitneyu(x, y, alternative="two-sided").pvalue)


def wilcoxon(d: ArrayLike) -> float:
    """Two-sided Wilcoxon signed-rank p-value of paired differences `d` (1.0 when there are
    none or all are 0)."""
    d = np.asarray(d, dtype=np.float64)
    if d.size == 0 or not np.any(d != 0):
        return 1.0
    return float(stats.wilcoxon(d).pvalue)


def spearman(x: ArrayLike, y: ArrayLike) -> float | None:
    """Spearman's rank correlation of paired values (None when either side is constant or
    fewer than three pairs)."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if x.size < 3 or np.all(x == x[0]) or np.all(y == y[0]):
        return None
    return float(stats.spearmanr(x, y).statistic)


def holm(pvalues: ArrayLike) -> np.ndarray:
    """Holm's step-down adjusted p-values (same shape as the input; NaN entries kept out)."""
    p = np.asarray(pvalues, dtype=np.float64)
    flat = p.ravel()
    out = np.full_like(flat, np.nan)
    idx = np.flatnonzero(~np.isnan(flat))
    m = idx.size
    if m:
        order = idx[np.argsort(flat[idx], kind="stable")]
        adj = np.maximum.accumulate((m - np.arange(m)) * flat[order])
        out[order] = np.minimum(adj, 1.0)
    return out.reshape(p.shape)


@dataclass
class Pairwise:
    """Matrices indexed [i, j] over strategies (diagonal NaN).

    ``fisher`` and ``mann_whitney`` are raw two-sided p-values, the ``_holm`` ones adjusted over
    the k (k - 1) / 2 pairs of each test; ``prob_greater[i, j]`` = P(rate i > rate j).
    """

    names: list[str]
    fisher: np.ndarray
    fisher_holm: np.ndarray
    mann_whitney: np.ndarray
    mann_whitney_holm: np.ndarray
    prob_greater: np.ndarray
    level: float = 0.05
    notes: list[str] = field(default_factory=list)

    def significant(self, test: str = "fisher") -> np.ndarray:
        return getattr(self, f"{test}_holm") < self.level


def pairwise(
    names: list[str],
    successes: Iterable[int],
    runs: Iterable[int],
    best_fitness: Sequence[ArrayLike] | None = None,
    prior: rates.Prior = "jeffreys",
    level: float = 0.05,
) -> Pairwise:
    """All pairwise comparisons between strategies, with Holm's correction per test."""
    k = len(names)
    successes = [int(s) for s in successes]
    runs = [int(r) for r in runs]
    if len(successes) != k or len(runs) != k:
        raise ValueError("one success count and one run count per strategy")
    fis = np.full((k, k), np.nan)
    mw = np.full((k, k), np.nan)
    pg = np.full((k, k), np.nan)
    for i in range(k):
        for j in range(k):
            if i == j:
                continue
            pg[i, j] = prob_greater(successes[i], runs[i], successes[j], runs[j], prior)
            if j > i:
                fis[i, j] = fis[j, i] = fisher(successes[i], runs[i], successes[j], runs[j])
                if best_fitness is not None:
                    mw[i, j] = mw[j, i] = mann_whitney(best_fitness[i], best_fitness[j])
    upper = np.triu_indices(k, 1)
    return Pairwise(list(names), fis, _holm_sym(fis, upper), mw, _holm_sym(mw, upper), pg, level)


def _holm_sym(m: np.ndarray, upper: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    out = np.full_like(m, np.nan)
    out[upper] = holm(m[upper])
    out.T[upper] = out[upper]
    return out

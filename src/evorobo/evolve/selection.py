"""Parent selection over a fitness array (vectorised numpy; NaN fitness counts as worst)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from evorobo.evolve.params import EvolutionParams

SELECTIONS = ("tournament", "truncation", "proportional", "koza", "roulette")


def _key(fit: np.ndarray, maximize: bool) -> np.ndarray:
    """Larger is better; NaN is worst."""
    return np.where(np.isnan(fit), -np.inf, fit if maximize else -fit)


rank_key = _key  # for the replacement schemes: larger is better, NaN is worst


def tournament(fit: ArrayLike, n: int, size: int, maximize: bool,
               rng: np.random.Generator) -> np.ndarray:
    """n tournaments of `size` drawn with replacement; ties go to the first drawn (a Numba
    kernel keyed by one seed drawn from `rng`)."""
    from evorobo.evolve.kernels import tournament as kernel
    from evorobo.genomes.rand import draw_seed

    return kernel(np.asarray(fit, np.float64), bool(maximize), n, size, draw_seed(rng))


def truncation(fit: np.ndarray, n: int, ratio: float, maximize: bool,
               rng: np.random.Generator) -> np.ndarray:
    """Uniform choice among the best ceil(ratio * N) (at least one); ties by index."""
    key = _key(fit, maximize)
    m = max(1, int(np.ceil(ratio * len(fit) - 1e-9)))
    best = np.argsort(-key, kind="stable")[:m]
    return best[rng.integers(0, m, size=n)]


def proportional(fit: np.ndarray, n: int, maximize: bool,
                 rng: np.random.Generator) -> np.ndarray:
    """Roulette wheel. Weights: maximising, f - min f; minimising, 1 / (1 + f - min f) (Koza's
    adjusted fitness). All-equal weights select uniformly."""
    f = np.where(np.isnan(fit), np.nan, fit.astype(np.float64))
    finite = f[~np.isnan(f)]
    if len(finite) == 0:
        return rng.integers(0, len(fit), size=n)
    lo = finite.min()
    w = (f - lo) if maximize else 1.0 / (1.0 + (f - lo))
    w = np.where(np.isnan(w), 0.0, w)
    total = w.sum()
    if not np.isfinite(total) or total <= 0:
        return rng.integers(0, len(fit), size=n)
    cum = np.cumsum(w)
    return np.minimum(np.searchsorted(cum, rng.random(n) * cum[-1], side="right"), len(fit) - 1)


def roulette(fit: np.ndarray, n: int, maximize: bool, rng: np.random.Generator) -> np.ndarray:
    """Fitness-proportionate selection on the raw scores, as in Holland's GA and Jefferson et
    al.'s Genesys: individual j is drawn with probability f_j / sum f (scores must be >= 0 and
    maximised; NaN weighs 0). n independent spins, one uniform each from `rng`: the first j
    whose cumulative weight exceeds u * sum f. All weights 0: a uniform choice."""
    if not maximize:
        raise ValueError("selection 'roulette' weighs raw scores: it needs a maximised task")
    w = np.where(np.isnan(fit), 0.0, np.asarray(fit, np.float64))
    if np.any(w < 0):
        raise ValueError(f"selection 'roulette' needs scores >= 0, found {float(w.min())}")
    cum = np.cumsum(w)
    if not np.isfinite(cum[-1]) or cum[-1] <= 0:
        return rng.integers(0, len(w), size=n)
    return np.minimum(np.searchsorted(cum, rng.random(n) * cum[-1], side="right"), len(w) - 1)


def adjusted_fitness(fit: ArrayLike, maximize: bool, best: float | None = None) -> np.ndarray:
    """Koza's (1992) adjusted fitness a = 1 / (1 + s), s the standardized fitness (0 is best).

    Maximising, s = best - f, where `best` is the best attainable score (the ant: all food, so
    s is the food left); minimising, s = f - best (best default 0: the raw score is already
    standardized). NaN scores get a = 0 (never chosen while anything else can be)."""
    f = np.asarray(fit, dtype=np.float64)
    if maximize:
        if best is None:
            raise ValueError("selection 'koza' on a maximised task needs the best attainable "
                             "fitness (Problem.best_fitness)")
        s = best - f
    else:
        s = f - (0.0 if best is None else best)
    if np.any(s[~np.isnan(s)] < 0):
        raise ValueError("selection 'koza': a score beats the best attainable fitness")
    return np.where(np.isnan(s), 0.0, 1.0 / (1.0 + np.where(np.isnan(s), 0.0, s)))


def koza(fit: ArrayLike, n: int, maximize: bool, rng: np.random.Generator,
         best: float | None = None) -> np.ndarray:
    """Fitness-proportionate selection as in Koza (1992): individual j is drawn with probability
    a_j / sum a (its normalized fitness), a the adjusted fitness above; n independent spins of
    the roulette wheel (one uniform each, from `rng`). Koza uses it for reproduction and for
    both crossover parents alike (no over-selection: that is for populations of 1,000 and more).
    """
    a = adjusted_fitness(fit, maximize, best)
    total = a.sum()
    if not np.isfinite(total) or total <= 0:
        return rng.integers(0, len(a), size=n)
    cum = np.cumsum(a)
    return np.minimum(np.searchsorted(cum, rng.random(n) * cum[-1], side="right"), len(a) - 1)


def select(fit: np.ndarray, n: int, params: EvolutionParams, maximize: bool,
           rng: np.random.Generator, best: float | None = None) -> np.ndarray:
    """Parents for n offspring. `best`: the task's best attainable fitness (only "koza" uses
    it; the other selections ignore it, so their draws are unchanged)."""
    if params.selection == "tournament":
        return tournament(fit, n, params.tournament_size, maximize, rng)
    if params.selection == "truncation":
        return truncation(fit, n, params.selection_ratio, maximize, rng)
    if params.selection == "proportional":
        return proportional(fit, n, maximize, rng)
    if params.selection == "koza":
        return koza(fit, n, maximize, rng, best)
    if params.selection == "roulette":
        return roulette(fit, n, maximize, rng)
    raise ValueError(f"unknown selection {params.selection!r}")


def elite_indices(fit: np.ndarray, k: int, maximize: bool) -> np.ndarray:
    """The k best (stable: ties by index). For a few of many, only the candidates at least as
    good as the k-th best are sorted (the same indices as sorting all, in less time)."""
    neg = -_key(fit, maximize)
    if k <= 0 or 8 * k >= len(neg):
        return np.argsort(neg, kind="stable")[:k]
    kth = np.partition(neg, k - 1)[k - 1]
    cand = np.flatnonzero(neg <= kth)
    return cand[np.argsort(neg[cand], kind="stable")[:k]]

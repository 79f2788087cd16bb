"""Koza's computational effort and Lee's expected cost to the first success.

Input is one integer per run: the generation at which the run first produced a success, or a
negative number when it never did. Generations are counted from 0 (the initial population), so a
run of ``n_generations`` generation indices costs ``M * n_generations`` evaluations.

- ``P(M, i)``: fraction of runs with a success at or before generation i.
- ``R(M, i, z) = ceil(ln(1 - z) / ln(1 - P))``: independent runs needed to succeed with
  probability z; R = 1 when P = 1, unbounded when P = 0.
- ``I(M, i, z) = M * (i + 1) * R``, and the effort E = min over i of I, reached at generation i*.
- Kim's Eq. 1 (memory chapter, after Koza): ``I(m, z) = m g log(1 - z) / log(1 - P(m, g))``,
  the same product without the ceiling on R (a fractional number of runs), g = i + 1 generations;
  `kim_effort` reports it at the generation that minimises it and at the last generation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from evorobo.stats import rates

# ln(1-z)/ln(1-P) is often an integer in exact arithmetic (P = 0.9, z = 0.99 gives 2); rounding
# can push it just above, and ceil would then add a whole run. Shave this relative amount first.
_CEIL_SLACK = 1e-12


@dataclass(frozen=True)
class Effort:
    """Minimum computational effort of a batch of runs. ``effort`` is None when unbounded."""

    effort: int | None
    generation: int | None
    runs_needed: int | None
    probability: float
    reason: str | None = None


def first_success_array(first_success: ArrayLike, n_generations: int) -> np.ndarray:
    """Validate and return first-success generations as int64 (-1 = never)."""
    fs = np.asarray(first_success)
    if fs.ndim != 1:
        raise ValueError("first_success must be one value per run")
    if fs.size and not np.issubdtype(fs.dtype, np.integer):
        if np.any(fs != np.floor(fs)):
            raise ValueError("first_success must hold whole generation numbers")
    fs = fs.astype(np.int64)
    if n_generations < 1:
        raise ValueError("n_generations must be >= 1")
    if np.any(fs >= n_generations):
        raise ValueError(f"a first-success generation is beyond n_generations={n_generations}")
    return np.where(fs < 0, -1, fs)


def success_curve(first_success: ArrayLike, n_generations: int) -> np.ndarray:
    """P(M, i) for i = 0 .. n_generations - 1 (all NaN when there are no runs)."""
    fs = first_success_array(first_success, n_generations)
    if fs.size == 0:
        return np.full(n_generations, np.nan)
    counts = np.bincount(fs[fs >= 0], minlength=n_generations)
    return np.cumsum(counts) / fs.size


def runs_needed(p: ArrayLike, z: float = 0.99) -> float | np.ndarray:
    """R(z) = ceil(ln(1-z)/ln(1-P)) as float (inf where P = 0, 1 where P = 1)."""
    _check_z(z)
    p = np.asarray(p, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.log1p(-z) / np.log1p(-p)
        r = np.ceil(x * (1.0 - _CEIL_SLACK))
    r = np.where(p <= 0, np.inf, np.where(p >= 1, 1.0, np.maximum(r, 1.0)))
    return r if r.ndim else float(r)


def effort_curve(p: ArrayLike, population: int, z: float = 0.99) -> np.ndarray:
    """I(M, i, z) = M (i+1) R(P(M,i), z) over a success curve (inf where P = 0)."""
    p = np.asarray(p, dtype=np.float64)
    gens = np.arange(1, p.shape[-1] + 1, dtype=np.float64)
    return population * gens * runs_needed(p, z)


def effort_from_curve(p: ArrayLike, population: int, z: float = 0.99) -> Effort:
    """The minimum of I over a success curve; the earliest generation wins ties."""
    p = np.asarray(p, dtype=np.float64)
    if p.size == 0 or np.all(np.isnan(p)):
        return Effort(None, None, None, math.nan, "no runs")
    final = float(p[-1])
    if not np.any(p > 0):
        return Effort(None, None, None, final, "no run succeeded: effort is unbounded")
    curve = effort_curve(p, population, z)
    i = int(np.argmin(curve))
    return Effort(int(curve[i]), i, int(runs_needed(p[i], z)), float(p[i]))


def minimum_effort(first_success: ArrayLike, n_generations: int, population: int,
                   z: float = 0.99) -> Effort:
    """Koza's minimum computational effort E and the generation i* where it is reached."""
    return effort_from_curve(success_curve(first_success, n_generations), population, z)


def effort_interval(
    first_success: ArrayLike,
    n_generations: int,
    population: int,
    z: float = 0.99,
    level: float = 0.95,
    method: rates.Method = "clopper-pearson",
) -> tuple[float, float]:
    """Interval of E from the pointwise interval of P(M, i) at each generation.

    The lower end is min_i I at the upper bound of P, the upper end min_i I at the lower bound
    (inf when every lower bound is 0, i.e. the data cannot rule out P = 0). Clopper-Pearson by
    default: with it the interval covers the true E in 95.5-96.5 % of simulated batches, with
    the beta-posterior intervals of P in only 92.5-94.5 % (docs/memory-study.md).
    """
    fs = first_success_array(first_success, n_generations)
    n = fs.size
    if n == 0:
        return math.nan, math.nan
    counts = np.cumsum(np.bincount(fs[fs >= 0], minlength=n_generations))
    lo, hi = rates.interval(counts, np.full_like(counts, n), level, method)
    e_lo = float(np.min(effort_curve(hi, population, z)))
    e_hi = float(np.min(effort_curve(lo, population, z)))
    return e_lo, e_hi


@dataclass(frozen=True)
class KimEffort:
    """Kim's Eq. 1 effort: ``minimum`` over generations (at ``generation``) and ``final``, the
    value at the last generation (g = all generations of a run). None when unbounded (P = 0)."""

    minimum: float | None
    generation: int | None
    final: float | None


def kim_effort_curve(p: ArrayLike, population: int, z: float = 0.99) -> np.ndarray:
    """M (i + 1) ln(1 - z) / ln(1 - P(M, i)): Koza's I without the ceiling on R (inf at P = 0;
    at P = 1 the ratio is 0 and R is taken as 1, one run, as in Koza's)."""
    _check_z(z)
    p = np.asarray(p, dtype=np.float64)
    gens = np.arange(1, p.shape[-1] + 1, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.log1p(-z) / np.log1p(-p)
    r = np.where(p <= 0, np.inf, np.where(p >= 1, 1.0, r))
    return population * gens * r


def kim_effort(first_success: ArrayLike, n_generations: int, population: int,
               z: float = 0.99) -> KimEffort:
    """Kim's Eq. 1 over the runs' first-success generations (-1 = never)."""
    p = success_curve(first_success, n_generations)
    if p.size == 0 or np.all(np.isnan(p)) or not np.any(p > 0):
        return KimEffort(None, None, None)
    curve = kim_effort_curve(p, population, z)
    i = int(np.argmin(curve))
    return KimEffort(float(curve[i]), i, float(curve[-1]))


@dataclass(frozen=True)
class Bootstrap:
    """Percentile bootstrap of E over runs; ``unbounded`` = share of resamples without success."""

    low: float
    high: float
    unbounded: float
    samples: np.ndarray


def bootstrap_effort(
    first_success: ArrayLike,
    n_generations: int,
    population: int,
    rng: np.random.Generator,
    z: float = 0.99,
    level: float = 0.95,
    resamples: int = 2000,
) -> Bootstrap:
    """Resample runs with replacement and take percentiles of the minimum effort.

    Resamples with no success have E = inf, so the upper end is inf when more than
    (1 - level) / 2 of them have none.
    """
    fs = first_success_array(first_success, n_generations)
    n = fs.size
    if n == 0:
        return Bootstrap(math.nan, math.nan, math.nan, np.empty(0))
    e = bootstrap_effort_samples(fs[rng.integers(0, n, size=(resamples, n))], n_generations,
                                 population, z)
    alpha = 1.0 - level
    lo, hi = np.quantile(e, [alpha / 2, 1 - alpha / 2], method="inverted_cdf")
    return Bootstrap(float(lo), float(hi), float(np.mean(np.isinf(e))), e)


def bootstrap_effort_samples(batches: np.ndarray, n_generations: int, population: int,
                             z: float = 0.99) -> np.ndarray:
    """Minimum effort of each row of a (batches, runs) array of first-success generations."""
    b, n = batches.shape
    p = batch_success_curves(batches, n_generations)
    return np.min(effort_curve(p, population, z), axis=1) if b else np.empty(0)


def batch_success_curves(batches: np.ndarray, n_generations: int) -> np.ndarray:
    """P(M, i) for each row of a (batches, runs) array (-1 = never): shape (batches, gens)."""
    b, n = batches.shape
    ok = batches >= 0
    flat = (np.arange(b)[:, None] * n_generations + batches)[ok]
    counts = np.bincount(flat, minlength=b * n_generations).reshape(b, n_generations)
    return np.cumsum(counts, axis=1) / n


def lee_cost(successes: int, runs: int, population: int, n_generations: int) -> float:
    """Lee's expected cost to the first success, M g (a + b + 2) / (a + 1).

    a successes and b = runs - a failures; g is the number of generation indices of a run
    (initial population included), so M g is the evaluation budget of one run. Finite even with
    no success: (a + b + 2)/(a + 1) is the inverse posterior mean of P under a uniform prior.
    """
    if runs < 0 or not 0 <= successes <= runs:
        raise ValueError("need 0 <= successes <= runs")
    a, b = successes, runs - successes
    return population * n_generations * (a + b + 2) / (a + 1)


def _check_z(z: float) -> None:
    if not 0.0 < z < 1.0:
        raise ValueError(f"z must be in (0, 1), got {z}")

"""This project's fitness-beta model of best-fitness samples: a success probability with an
interval.

The memory chapter says Kim uses "a beta distribution model over fitness samples", but its
formulas are garbled in the source text; this continuous model is our reconstruction, not Kim's
(it reads about half the observed success rate, docs/memory-study.md). The primary interval of a
success rate is the beta posterior over success counts, `evorobo.stats.rates.beta_posterior`.

Best fitness of each run is normalised to [0, 1] and modelled as Beta(a, b). The estimated
success probability is the model's mass above a success threshold t (normalised units), and its
interval comes from a bootstrap over runs with the model refitted on every resample.

Samples at exactly 0 or 1 (a run that ate all the food) have zero density under most beta laws
and make the likelihood unbounded, so by default (``squeeze="auto"``) they are pulled inside with
the transform of Smithson & Verkuilen (2006), x' = (x (n - 1) + 1/2) / n, applied to the samples
and to the threshold alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy import special, stats

Squeeze = Literal["auto", "always", "never"]


@dataclass(frozen=True)
class BetaFit:
    """A fitted Beta(a, b). ``method`` is "mle", "moments" (MLE failed) or "degenerate"."""

    a: float
    b: float
    method: str
    n: int
    squeezed: bool

    def pdf(self, x: ArrayLike) -> np.ndarray | float:
        return stats.beta.pdf(x, self.a, self.b)


@dataclass(frozen=True)
class BetaSuccess:
    """Model estimate of the success probability, with a percentile-bootstrap interval."""

    probability: float
    low: float
    high: float
    fit: BetaFit
    threshold: float
    reason: str | None = None


def normalise(fitness: ArrayLike, low: float, high: float, maximize: bool = True) -> np.ndarray:
    """Map raw fitness onto [0, 1] with 1 the best possible value (clipped)."""
    if not high > low:
        raise ValueError("need high > low to normalise fitness")
    x = (np.asarray(fitness, dtype=np.float64) - low) / (high - low)
    return np.clip(x if maximize else 1.0 - x, 0.0, 1.0)


def squeeze_values(x: ArrayLike, n: int) -> np.ndarray:
    """Smithson-Verkuilen transform into the open interval (0, 1)."""
    return (np.asarray(x, dtype=np.float64) * (n - 1) + 0.5) / n


def _prepare(x: ArrayLike, squeeze: Squeeze) -> tuple[np.ndarray, bool]:
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 1 or x.size < 2:
        raise ValueError("need at least two fitness samples")
    if np.any((x < 0) | (x > 1)) or np.any(np.isnan(x)):
        raise ValueError("fitness samples must be normalised to [0, 1]")
    edge = bool(np.any((x == 0) | (x == 1)))
    if squeeze == "never" and edge:
        raise ValueError("samples at exactly 0 or 1 need squeeze='auto' or 'always'")
    do = squeeze == "always" or (squeeze == "auto" and edge)
    return (squeeze_values(x, x.size) if do else x), do


def moments(mean: ArrayLike, var: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Method-of-moments beta parameters (NaN where var >= mean (1 - mean) or var = 0)."""
    mean = np.asarray(mean, dtype=np.float64)
    var = np.asarray(var, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        c = mean * (1 - mean) / var - 1
    ok = (var > 0) & (c > 0)
    c = np.where(ok, c, np.nan)
    return mean * c, (1 - mean) * c


def mle_from_logs(l1: ArrayLike, l2: ArrayLike, a0: ArrayLike, b0: ArrayLike,
                  iterations: int = 100, tol: float = 1e-12
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solve digamma(a) - digamma(a+b) = l1, digamma(b) - digamma(a+b) = l2 by Newton.

    Works on arrays (one problem per element), in log-parameters so a, b stay positive, with the
    step capped at 1 in log space. Returns (a, b, converged).
    """
    u = np.log(np.asarray(a0, dtype=np.float64))
    w = np.log(np.asarray(b0, dtype=np.float64))
    l1 = np.asarray(l1, dtype=np.float64)
    l2 = np.asarray(l2, dtype=np.float64)
    done = np.zeros(np.broadcast(u, w, l1).shape, dtype=bool)
    for _ in range(iterations):
        a, b = np.exp(u), np.exp(w)
        s = special.digamma(a + b)
        f1 = special.digamma(a) - s - l1
        f2 = special.digamma(b) - s - l2
        done = (np.abs(f1) < tol) & (np.abs(f2) < tol)
        if np.all(done):
            break
        t = special.polygamma(1, a + b)
        j11 = (special.polygamma(1, a) - t) * a
        j12 = -t * b
        j21 = -t * a
        j22 = (special.polygamma(1, b) - t) * b
        det = j11 * j22 - j12 * j21
        du = (j22 * f1 - j12 * f2) / det
        dw = (-j21 * f1 + j11 * f2) / det
        u = u - np.clip(du, -1.0, 1.0)
        w = w - np.clip(dw, -1.0, 1.0)
    a, b = np.exp(u), np.exp(w)
    ok = done & np.isfinite(a) & np.isfinite(b)
    return a, b, ok


def _fit_stats(l1: ArrayLike, l2: ArrayLike, mean: ArrayLike, var: ArrayLike,
               same: ArrayLike = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised fit from sufficient statistics: MLE, else moments, else NaN (``same``:
    samples all equal, no fit)."""
    ma, mb = moments(mean, var)
    start_a = np.where(np.isfinite(ma), ma, 1.0)
    start_b = np.where(np.isfinite(mb), mb, 1.0)
    a, b, ok = mle_from_logs(l1, l2, start_a, start_b)
    deg = ~(np.asarray(var) > 0) | np.asarray(same)
    a = np.where(ok & ~deg, a, ma)
    b = np.where(ok & ~deg, b, mb)
    return a, b, ok & ~deg


def fit_beta(x: ArrayLike, squeeze: Squeeze = "auto") -> BetaFit:
    """Fit Beta(a, b) on [0, 1] by maximum likelihood, falling back to the method of moments."""
    y, squeezed = _prepare(x, squeeze)
    var = float(np.var(y))
    if np.ptp(y) == 0.0:  # np.var of equal values can be a rounding crumb, not 0
        return BetaFit(math.nan, math.nan, "degenerate", y.size, squeezed)
    a, b, ok = _fit_stats(np.mean(np.log(y)), np.mean(np.log1p(-y)), np.mean(y), var)
    method = "mle" if bool(ok) else "moments"
    if not (np.isfinite(a) and np.isfinite(b)):
        return BetaFit(math.nan, math.nan, "degenerate", y.size, squeezed)
    return BetaFit(float(a), float(b), method, y.size, squeezed)


def success_probability(
    x: ArrayLike,
    threshold: float,
    rng: np.random.Generator,
    level: float = 0.95,
    resamples: int = 1000,
    squeeze: Squeeze = "auto",
) -> BetaSuccess:
    """P(X > threshold) under the fitted beta law, with a bootstrap interval over runs.

    ``x`` are normalised best fitnesses; ``threshold`` is in the same units (for the ant,
    (food - 0.5) / food: between the best failure and a full trail). When all samples are equal
    the model cannot be fitted and the estimate is the observed rate (0 or 1), reported plainly.
    """
    if not 0.0 <= threshold <= 1.0:
        raise ValueError("threshold must be in [0, 1]")
    fit = fit_beta(x, squeeze)
    n = fit.n
    t = float(squeeze_values(threshold, n)) if fit.squeezed else threshold
    if fit.method == "degenerate":
        p = float(np.mean(np.asarray(x) > threshold))
        return BetaSuccess(p, p, p, fit, t, "all samples are equal: no beta law to fit")
    p = float(stats.beta.sf(t, fit.a, fit.b))
    y, _ = _prepare(x, "always" if fit.squeezed else "never")
    boot = y[rng.integers(0, n, size=(resamples, n))]
    # A resample of identical values has no beta law; it says P is 0 or 1 there.
    same = np.ptp(boot, axis=1) == 0
    a, b, _ = _fit_stats(np.mean(np.log(boot), axis=1), np.mean(np.log1p(-boot), axis=1),
                         np.mean(boot, axis=1), np.var(boot, axis=1), same)
    ps = np.where(same, (boot[:, 0] > t).astype(np.float64), stats.beta.sf(t, a, b))
    ps = ps[np.isfinite(ps)]
    if ps.size == 0:
        return BetaSuccess(p, math.nan, math.nan, fit, t, "no bootstrap resample could be fitted")
    alpha = 1.0 - level
    lo, hi = np.quantile(ps, [alpha / 2, 1 - alpha / 2])
    return BetaSuccess(p, float(lo), float(hi), fit, t)

"""Bounded real vectors: uniform init, Gaussian mutation, blend (BLX-alpha) or uniform crossover.

Vectorised numpy over the whole population; every value is clipped to its bounds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.genomes.space import OP_CROSS, OP_MUTATE, SpaceBase


@dataclass(frozen=True)
class VectorConfig:
    """`[genome] kind = "vector"` keys. `sigma` is relative to each gene's range; a mutated
    vector changes each gene with probability `gene_rate` (at least one gene)."""

    length: int = param(6, min=1, max=1_000_000)
    low: float = param(0.0)
    high: float = param(1.0)
    sigma: float = param(0.1, min=0.0, min_open=True)
    gene_rate: float = param(1.0, min=0.0, max=1.0)
    crossover: str = param("blend", choices=("blend", "uniform"))
    alpha: float = param(0.5, min=0.0, help="BLX-alpha extension of the parents' interval")

    def validate(self) -> None:
        if self.low >= self.high:
            raise UserError(f"genome.high: must be > genome.low ({self.low}), found {self.high}")


@dataclass
class VecPop:
    """A population of real vectors (float64[n, d])."""
    x: np.ndarray  # float64[n, d]

    def __len__(self) -> int:
        return len(self.x)


class VectorSpace(SpaceBase):
    """Real vectors within [low, high]: uniform initialisation, Gaussian mutation and blend or
    uniform crossover, clipped to the bounds."""
    def __init__(self, low, high, sigma: float = 0.1, gene_rate: float = 1.0,
                 crossover: str = "blend", alpha: float = 0.5, names: tuple[str, ...] = ()):
        self.low = np.asarray(low, np.float64)
        self.high = np.asarray(high, np.float64)
        if self.low.shape != self.high.shape or self.low.ndim != 1 or np.any(self.low > self.high):
            raise ValueError("low and high must be 1-D arrays with low <= high")
        self.sigma, self.gene_rate, self.crossover, self.alpha = sigma, gene_rate, crossover, alpha
        self.names = tuple(names)

    @classmethod
    def from_config(cls, cfg: VectorConfig) -> VectorSpace:
        d = cfg.length
        return cls(np.full(d, cfg.low), np.full(d, cfg.high), cfg.sigma, cfg.gene_rate,
                   cfg.crossover, cfg.alpha)

    @property
    def dim(self) -> int:
        return len(self.low)

    def init_population(self, n: int, rng) -> VecPop:
        return VecPop(self.low + rng.random((n, self.dim)) * (self.high - self.low))

    def vary_ops(self, parents: VecPop, ops, rng) -> VecPop:
        x = parents.x.copy()
        n, d = x.shape
        ops = np.asarray(ops)
        span = self.high - self.low
        # crossover pairs (2k, 2k+1)
        first = np.arange(0, n - 1, 2)
        first = first[(ops[first] == OP_CROSS) & (ops[first + 1] == OP_CROSS)]
        a, b = x[first], x[first + 1]
        if self.crossover == "blend":
            lo, hi = np.minimum(a, b), np.maximum(a, b)
            ext = self.alpha * (hi - lo)
            u = rng.random((2, len(first), d))
            x[first] = lo - ext + u[0] * (hi - lo + 2 * ext)
            x[first + 1] = lo - ext + u[1] * (hi - lo + 2 * ext)
        else:
            swap = rng.random((len(first), d)) < 0.5
            x[first] = np.where(swap, b, a)
            x[first + 1] = np.where(swap, a, b)
        # mutation
        m = np.flatnonzero(ops == OP_MUTATE)
        genes = rng.random((len(m), d)) < self.gene_rate
        forced = rng.integers(0, d, size=len(m))
        genes[np.arange(len(m)), forced] = True
        noise = rng.normal(0.0, 1.0, size=(len(m), d)) * self.sigma * span
        x[m] = x[m] + np.where(genes, noise, 0.0)
        np.clip(x, self.low, self.high, out=x)
        return VecPop(x)

    def take(self, pop: VecPop, idx) -> VecPop:
        return VecPop(pop.x[np.asarray(idx, np.int64)])

    def size(self, pop: VecPop) -> int:
        return len(pop.x)

    def sizes(self, pop: VecPop) -> np.ndarray:
        return np.full(len(pop.x), self.dim, np.int64)

    def to_json(self, pop: VecPop, i: int) -> object:
        return [float(v) for v in pop.x[i]]

    def from_json(self, obj) -> VecPop:
        try:
            x = np.asarray(obj, np.float64).reshape(1, -1)
        except (TypeError, ValueError):
            raise UserError("a vector genome must be a list of numbers") from None
        if x.shape[1] != self.dim:
            raise UserError(f"a vector genome needs {self.dim} numbers, found {x.shape[1]}")
        return VecPop(np.clip(x, self.low, self.high))

    def to_text(self, pop: VecPop, i: int) -> str:
        vals = [f"{v:.6g}" for v in pop.x[i]]
        if self.names:
            return " ".join(f"{k}={v}" for k, v in zip(self.names, vals))
        return "[" + ", ".join(vals) + "]"

    def to_arrays(self, pop: VecPop) -> dict[str, np.ndarray]:
        return {"x": pop.x.copy()}

    def from_arrays(self, arrays) -> VecPop:
        return VecPop(np.asarray(arrays["x"], np.float64))

    def concat(self, pops: list[VecPop]) -> VecPop:
        return VecPop(np.concatenate([p.x for p in pops]))

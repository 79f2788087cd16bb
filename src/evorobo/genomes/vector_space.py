"""Bounded real vectors: uniform init; Gaussian or polynomial bounded mutation; blend (BLX-alpha),
uniform or simulated binary (SBX) crossover. Bounds are one number for every gene or one a gene.

Vectorised numpy over the whole population; every value is clipped to its bounds. SBX and the
polynomial mutation are DEAP's `cxSimulatedBinaryBounded` and `mutPolynomialBounded` (Deb's
NSGA-II code), drawn as arrays: given the same uniform numbers in DEAP's order (per gene: the
gate, then the draws the gate lets through), they give DEAP's children (tests/genomes).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.genomes.space import OP_CROSS, OP_MUTATE, SpaceBase


@dataclass(frozen=True)
class VectorConfig:
    """`[genome] kind = "vector"` keys. `sigma` is relative to each gene's range; a mutated
    vector changes each gene with probability `gene_rate` (gaussian: at least one gene;
    polynomial: DEAP's indpb, none forced)."""

    length: int = param(6, min=1, max=1_000_000)
    low: float | tuple[float, ...] = param(0.0, help="lower bound: a number, or one per gene")
    high: float | tuple[float, ...] = param(1.0, help="upper bound: a number, or one per gene")
    sigma: float = param(0.1, min=0.0, min_open=True)
    gene_rate: float = param(1.0, min=0.0, max=1.0)
    crossover: str = param("blend", choices=("blend", "uniform", "sbx"),
                           help="sbx: simulated binary crossover, DEAP's "
                                "cxSimulatedBinaryBounded")
    alpha: float = param(0.5, min=0.0, help="BLX-alpha extension of the parents' interval")
    crossover_eta: float = param(20.0, min=0.0, omit_default=True,
                                 help="sbx: crowding degree (larger: children nearer their "
                                      "parents)")
    mutation: str = param("gaussian", choices=("gaussian", "polynomial"), omit_default=True,
                          help="polynomial: DEAP's mutPolynomialBounded (gene_rate is its indpb)")
    mutation_eta: float = param(20.0, min=0.0, omit_default=True,
                                help="polynomial: crowding degree of the mutation")

    def validate(self) -> None:
        low, high = self.bounds()
        for key, v in (("low", self.low), ("high", self.high)):
            if isinstance(v, tuple) and len(v) != self.length:
                raise UserError(f"genome.{key}: {len(v)} values for genome.length = "
                                f"{self.length} genes (give one number, or one per gene)")
        bad = np.flatnonzero(low >= high)
        if len(bad):
            i = int(bad[0])
            where = f" at gene {i}" if isinstance(self.low, tuple) or isinstance(
                self.high, tuple) else ""
            raise UserError(f"genome.high: must be > genome.low{where} ({low[i]:g}), found "
                            f"{high[i]:g}")

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) as float64[length] (a number stands for every gene)."""
        def one(v: float | tuple[float, ...]) -> np.ndarray:
            a = np.asarray(v, np.float64)
            return np.full(self.length, float(a)) if a.ndim == 0 else a.copy()
        low, high = one(self.low), one(self.high)
        if low.shape != high.shape:  # a length mismatch: validate names it
            n = min(len(low), len(high))
            return low[:n], high[:n]
        return low, high


@dataclass
class VecPop:
    """A population of real vectors (float64[n, d])."""
    x: np.ndarray  # float64[n, d]

    def __len__(self) -> int:
        return len(self.x)


class VectorSpace(SpaceBase):
    """Real vectors within [low, high]: uniform initialisation, Gaussian mutation and blend or
    uniform crossover, clipped to the bounds."""
    def __init__(self, low: ArrayLike, high: ArrayLike, sigma: float = 0.1,
                 gene_rate: float = 1.0, crossover: str = "blend", alpha: float = 0.5,
                 names: tuple[str, ...] = (), mutation: str = "gaussian",
                 crossover_eta: float = 20.0, mutation_eta: float = 20.0) -> None:
        self.low = np.asarray(low, np.float64)
        self.high = np.asarray(high, np.float64)
        if self.low.shape != self.high.shape or self.low.ndim != 1 or np.any(self.low > self.high):
            raise ValueError("low and high must be 1-D arrays with low <= high")
        self.sigma, self.gene_rate, self.crossover, self.alpha = sigma, gene_rate, crossover, alpha
        self.mutation, self.crossover_eta = mutation, float(crossover_eta)
        self.mutation_eta = float(mutation_eta)
        self.names = tuple(names)

    @classmethod
    def from_config(cls, cfg: VectorConfig) -> VectorSpace:
        low, high = cfg.bounds()
        return cls(low, high, cfg.sigma, cfg.gene_rate, cfg.crossover, cfg.alpha,
                   mutation=cfg.mutation, crossover_eta=cfg.crossover_eta,
                   mutation_eta=cfg.mutation_eta)

    @property
    def dim(self) -> int:
        return len(self.low)

    def init_population(self, n: int, rng: np.random.Generator) -> VecPop:
        return VecPop(self.low + rng.random((n, self.dim)) * (self.high - self.low))

    def vary_ops(self, parents: VecPop, ops: np.ndarray, rng: np.random.Generator) -> VecPop:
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
        elif self.crossover == "sbx":
            x[first], x[first + 1] = sbx(a, b, self.low, self.high, self.crossover_eta,
                                         rng.random((3, len(first), d)))
        else:
            swap = rng.random((len(first), d)) < 0.5
            x[first] = np.where(swap, b, a)
            x[first + 1] = np.where(swap, a, b)
        # mutation
        m = np.flatnonzero(ops == OP_MUTATE)
        if self.mutation == "polynomial":
            x[m] = polynomial(x[m], self.low, self.high, self.mutation_eta, self.gene_rate,
                              rng.random((2, len(m), d)))
            np.clip(x, self.low, self.high, out=x)
            return VecPop(x)
        genes = rng.random((len(m), d)) < self.gene_rate
        forced = rng.integers(0, d, size=len(m))
        genes[np.arange(len(m)), forced] = True
        noise = rng.normal(0.0, 1.0, size=(len(m), d)) * self.sigma * span
        x[m] = x[m] + np.where(genes, noise, 0.0)
        np.clip(x, self.low, self.high, out=x)
        return VecPop(x)

    def take(self, pop: VecPop, idx: np.ndarray) -> VecPop:
        return VecPop(pop.x[np.asarray(idx, np.int64)])

    def size(self, pop: VecPop) -> int:
        return len(pop.x)

    def sizes(self, pop: VecPop) -> np.ndarray:
        return np.full(len(pop.x), self.dim, np.int64)

    def to_json(self, pop: VecPop, i: int) -> object:
        return [float(v) for v in pop.x[i]]

    def from_json(self, obj: Any) -> VecPop:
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

    def from_arrays(self, arrays: dict[str, np.ndarray]) -> VecPop:
        return VecPop(np.asarray(arrays["x"], np.float64))

    def concat(self, pops: list[VecPop]) -> VecPop:
        return VecPop(np.concatenate([p.x for p in pops]))


def sbx(a: np.ndarray, b: np.ndarray, low: np.ndarray, high: np.ndarray, eta: float,
        u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """DEAP's `cxSimulatedBinaryBounded` on the pairs (a[k], b[k]), with the uniform numbers
    u[0] (a gene crosses where <= 0.5), u[1] (the spread) and u[2] (children swapped where
    <= 0.5). Returns the two children (float64[k, d])."""
    gate, rand, swap = u
    cross = (gate <= 0.5) & (np.abs(a - b) > 1e-14)
    x1, x2 = np.minimum(a, b), np.maximum(a, b)
    gap = np.where(cross, x2 - x1, 1.0)
    e = eta + 1.0

    def spread(beta: np.ndarray) -> np.ndarray:
        alpha = 2.0 - beta ** -e
        with np.errstate(invalid="ignore", divide="ignore"):
            near = (rand * alpha) ** (1.0 / e)
            far = (1.0 / (2.0 - rand * alpha)) ** (1.0 / e)
        return np.where(rand <= 1.0 / alpha, near, far)

    c1 = 0.5 * (x1 + x2 - spread(1.0 + 2.0 * (x1 - low) / gap) * (x2 - x1))
    c2 = 0.5 * (x1 + x2 + spread(1.0 + 2.0 * (high - x2) / gap) * (x2 - x1))
    c1, c2 = np.clip(c1, low, high), np.clip(c2, low, high)
    flip = swap <= 0.5
    return (np.where(cross, np.where(flip, c2, c1), a),
            np.where(cross, np.where(flip, c1, c2), b))


def polynomial(x: np.ndarray, low: np.ndarray, high: np.ndarray, eta: float, rate: float,
               u: np.ndarray) -> np.ndarray:
    """DEAP's `mutPolynomialBounded` on each row of x, with the uniform numbers u[0] (a gene
    mutates where <= rate, DEAP's indpb) and u[1] (its step)."""
    gate, rand = u
    span = high - low
    d1, d2 = (x - low) / span, (high - x) / span
    e = eta + 1.0
    lo = 2.0 * rand + (1.0 - 2.0 * rand) * (1.0 - d1) ** e
    hi = 2.0 * (1.0 - rand) + 2.0 * (rand - 0.5) * (1.0 - d2) ** e
    with np.errstate(invalid="ignore"):
        dq = np.where(rand < 0.5, lo ** (1.0 / e) - 1.0, 1.0 - hi ** (1.0 / e))
    return np.where(gate <= rate, np.clip(x + dq * span, low, high), x)

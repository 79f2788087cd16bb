"""The genome-space protocol and the choice of variation operator per offspring.

A space makes and varies one representation; a population is whatever array form the space picks
(for GP: a padded 2-D int16 code array plus lengths) so that work is batched in Numba or numpy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

OP_COPY, OP_CROSS, OP_MUTATE = 0, 1, 2

Population = Any
"""A space's population: whatever array form the space picks (`GPPop`, `VecPop`, `FSMPop`,
`BitsPop`, ...); only its own space reads it."""


class GenomeSpace(Protocol):
    """What the loop (`evorobo.evolve.loop`) calls on a space. Every space provides these; the
    optional members it looks for are in `OptionalSpace` and `VariedPopulation` (a test checks
    that the loop uses no other member)."""

    def init_population(self, n: int, rng: np.random.Generator) -> Population:
        """`n` random genomes, as this space's population."""

    def vary(self, parents: Population, rng: np.random.Generator, crossover: float,
             mutation: float) -> Population:
        """Children of `parents` (one each, in order) by operators drawn with `draw_ops`."""

    def vary_ops(self, parents: Population, ops: np.ndarray,
                 rng: np.random.Generator) -> Population:
        """Children of `parents`, child i made by `ops[i]` (OP_COPY, OP_CROSS with its pair
        partner, OP_MUTATE); the population may carry `VariedPopulation`'s flags."""

    def take(self, pop: Population, idx: np.ndarray) -> Population:
        """The genomes `pop[idx]`, in that order (a new population)."""

    def size(self, pop: Population) -> int:
        """How many genomes `pop` holds."""

    def sizes(self, pop: Population) -> np.ndarray:
        """Each genome's size (nodes, states, genes) as int[n], for the generation records."""

    def to_json(self, pop: Population, i: int) -> Any:
        """Genome i as JSON (what the store keeps; `from_json` reads it back)."""

    def from_json(self, obj: Any) -> Population:
        """A population of the one genome `obj` (`to_json`'s form)."""

    def to_text(self, pop: Population, i: int) -> str:
        """Genome i as text for people (an S-expression, a table)."""

    def to_arrays(self, pop: Population) -> dict[str, np.ndarray]:
        """The population as named numpy arrays (a checkpoint; `from_arrays` reads it back)."""

    def from_arrays(self, arrays: dict[str, np.ndarray]) -> Population:
        """The population `to_arrays` wrote, bit for bit."""

    def concat(self, pops: list[Population]) -> Population:
        """The populations one after the other, as one."""


# The optional members the loop looks up with `getattr`: on a space, and on the population
# that `vary_ops` or `vary_selected` returns.
OPTIONAL_SPACE = ("vary_selected", "absorb")
OPTIONAL_POPULATION = ("unchanged", "inherits")


class OptionalSpace(Protocol):
    """A space's optional members (absent: the loop does without them)."""

    def vary_selected(self, pop: Population, idx: np.ndarray, ops: np.ndarray,
                      rng: np.random.Generator) -> Population:
        """`vary_ops(take(pop, idx), ops, rng)`, the same result, without copying the selected
        parents first (GPSpace)."""

    def absorb(self, pop: Population, rows: np.ndarray | None,
               extra: dict[str, np.ndarray]) -> None:
        """Keep by-products of scoring `pop` (the rows `rows` were scored, None: all) that the
        evaluator returned in `Evaluation.extra` (GPSpace: which nodes each program ran)."""


class VariedPopulation(Protocol):
    """Optional flags on the children `vary_ops` or `vary_selected` return (bool[n] or None).
    Where the task is deterministic, a flagged child is scored as its parent and still counts
    as an evaluation (it is a new genome)."""

    unchanged: np.ndarray | None
    """The child came out identical to its parent."""

    inherits: np.ndarray | None
    """The child differs from its parent only where the parent's evaluation did not go (GP
    code an ant never ran)."""


def draw_ops(n: int, rng: np.random.Generator, crossover: float, mutation: float) -> np.ndarray:
    """Operator per offspring: int8[n] of OP_COPY, OP_CROSS, OP_MUTATE.

    Offspring come in pairs (2k, 2k+1): a pair is made by crossover with probability `crossover`
    (both children); otherwise each child is mutated with probability mutation / (1 - crossover)
    and else copied (reproduction). So the expected shares are exactly crossover, mutation and
    1 - crossover - mutation. An odd last offspring cannot cross and uses the same rule.
    """
    if crossover < 0 or mutation < 0 or crossover + mutation > 1 + 1e-12:
        raise ValueError("crossover and mutation must be >= 0 with crossover + mutation <= 1")
    ops = np.zeros(n, np.int8)
    pair = rng.random(n // 2) < crossover
    ops[: 2 * (n // 2)].reshape(-1, 2)[pair] = OP_CROSS
    rest = 1.0 - crossover
    pm = 0.0 if rest <= 0 else min(1.0, mutation / rest)
    mut = rng.random(n) < pm  # drawn even when pm is 0: the stream stays the same
    if pm > 0:
        ops[(ops != OP_CROSS) & mut] = OP_MUTATE
    return ops


class SpaceBase:
    """`vary` in terms of `vary_ops`, shared by the spaces."""

    if TYPE_CHECKING:  # each space has its own
        def size(self, pop: Any) -> int: ...

        def vary_ops(self, parents: Any, ops: np.ndarray, rng: np.random.Generator) -> Any: ...

    def vary(self, parents: Any, rng: np.random.Generator, crossover: float,
             mutation: float) -> Any:
        ops = draw_ops(self.size(parents), rng, crossover, mutation)
        return self.vary_ops(parents, ops, rng)

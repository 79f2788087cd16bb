"""What the evolution loop knows about a task: a genome space and a batch evaluator."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from evorobo.genomes.space import GenomeSpace, Population


@dataclass
class Evaluation:
    """Scores of a batch: raw task fitness, success flags and optional per-individual extras."""

    fitness: np.ndarray  # float64[n]
    success: np.ndarray | None = None  # bool[n]; None: use Problem.success
    extra: dict[str, np.ndarray] = field(default_factory=dict)


# evaluate(pop, generation, rng_seed) -> Evaluation. `rng_seed` is a uint64-sized int drawn from
# the run's stream for this generation: a noisy task derives its trials from it (never from
# global state), so results do not depend on workers or resumption. A Problem with
# split="index" is also called as evaluate(pop, generation, rng_seed, index=positions): the
# positions of these genomes in the generation's whole batch (a noisy task keys each genome's
# noise by it, so a batch cut into chunks scores exactly as the whole batch).
Evaluator = Callable[..., Evaluation]
SPLITS = (None, "genome", "index")


@dataclass(frozen=True)
class Measure:
    """A number a task computes from a genome alone (no simulation), e.g. the angle of a
    sensor's axis or the states a machine uses once minimised: `fn(pop) -> float64[n]`, with the
    range it can take (`low`, `high`; None where unbounded) and a label for the report. A
    strategy asks for it by name (`strategy.descriptors`, `strategy.objectives`); numbers that
    need the simulation come from the evaluator instead, as `Evaluation.extra[name]`."""

    fn: Callable[[Population], np.ndarray]
    low: float | None = None
    high: float | None = None
    label: str = ""


@dataclass
class Problem:
    """A task as the loop sees it.

    space: a GenomeSpace (see `evorobo.genomes.space`). evaluate: the batch evaluator.
    maximize: whether larger fitness is better. success: optional `fitness -> bool[n]` used when
    the evaluator returns no success flags (None and no flags: never successful). text: optional
    `(pop, i) -> str` overriding `space.to_text` for reports. deterministic: the score of a
    genome never changes (no noise, no dependence on the generation), so the loop reuses the
    scores of unchanged copies (reproduction, elites) instead of evaluating them again.
    best_fitness: the best attainable score if known (used by Koza's fitness-proportionate
    selection). split: whether a batch may be scored in chunks on several processes
    (`--eval-workers`): None, never (one call per batch: a task that draws one random stream
    over the whole batch); "genome", each genome's score depends only on the genome, the
    generation and the seed; "index", the same given the genome's position, which the evaluator
    then receives as `index=`. observe: optional `(pop, fitness)` called once a generation's
    scores are complete (the whole population, in the loop's process): the Messy GA's
    competitive template learns from it. key: optional `(pop, i) -> hashable` for a split
    "genome" problem whose genomes with equal keys score the same (fitness, success and
    extras: the modular robot's body and controller); a generation scored in chunks then
    scores each key once, in the loop's process's cache (`evorobo.evolve.evaluation`).
    develop: optional `(pop, i) -> phenotype`, what genome i develops into where that is more
    than the genome (the modular robot's `Body`); the loop never calls it, analyses do (the
    modular study measures the bodies of stored genomes). None: the task declares none.
    """

    space: GenomeSpace
    evaluate: Evaluator
    maximize: bool = True
    success: Callable[[np.ndarray], np.ndarray] | None = None
    text: Callable[[Population, int], str] | None = None
    name: str = ""
    deterministic: bool = False
    # The best attainable score, when the task knows it (the ant: all the food); Koza's adjusted
    # fitness (selection "koza") needs it on a maximised task.
    best_fitness: float | None = None
    split: str | None = None
    observe: Callable[[Population, np.ndarray], None] | None = None
    key: Callable[[Population, int], object] | None = None
    # Named per-genome numbers a strategy may ask for by name (MAP-Elites descriptors, NSGA-II
    # objectives) beside those the evaluator returns in `Evaluation.extra`; see `Measure`.
    measures: dict[str, Measure] = field(default_factory=dict)
    develop: Callable[[Population, int], object] | None = None

    def __post_init__(self) -> None:
        if self.split not in SPLITS:
            raise ValueError(f"Problem.split must be one of {SPLITS}, found {self.split!r}")

    def evaluate_batch(self, pop: Population, generation: int, rng_seed: int,
                       index: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        fit, ok, _ = self.evaluate_full(pop, generation, rng_seed, index)
        return fit, ok

    def evaluate_full(self, pop: Population, generation: int, rng_seed: int,
                      index: np.ndarray | None = None
                      ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """(fitness float64[n], success bool[n], extra) of a batch; `index` (split "index"
        only): the genomes' positions in the whole batch (None: 0..n-1)."""
        if index is not None and self.split == "index":
            ev = self.evaluate(pop, generation, rng_seed, index=np.asarray(index, np.int64))
        else:
            ev = self.evaluate(pop, generation, rng_seed)
        fit, ok = self.outcome(ev.fitness, ev.success)
        n = self.space.size(pop)
        if fit.shape != (n,) or ok.shape != (n,):
            raise ValueError(f"evaluator returned shapes {fit.shape}, {ok.shape} for {n} genomes")
        return fit, ok, dict(ev.extra or {})

    def outcome(self, fitness: ArrayLike, success: ArrayLike | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
        """Scores as float64 and success flags: given, else from `success(fitness)`, else none."""
        fit = np.asarray(fitness, dtype=np.float64)
        if success is not None:
            ok = np.asarray(success, dtype=bool)
        elif self.success is not None:
            ok = np.asarray(self.success(fit), dtype=bool)
        else:
            ok = np.zeros(len(fit), dtype=bool)
        return fit, ok

    def genome_text(self, pop: Population, i: int) -> str:
        return self.text(pop, i) if self.text is not None else self.space.to_text(pop, i)

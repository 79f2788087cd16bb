"""The generational GA (`evolution.strategy = "ga"`, the default) as a `Strategy` like the others:
a thin class over the functions of `evorobo.evolve.loop`, which keeps the algorithm (its docstring
says what a generation does). It has no `[strategy]` table, so GA configs and their hashes stay
as they were, and its checkpoints are the loop's (`loop.CHECKPOINT_VERSION`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from evorobo.evolve import loop
from evorobo.evolve.strategies.base import Strategy

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import ArrayLike

    from evorobo.evolve.evaluation import ChunkMap, Scores
    from evorobo.evolve.loop import Asked, Record, RunState
    from evorobo.evolve.params import EvolutionParams
    from evorobo.evolve.problem import Problem


class GA(Strategy):
    """The generational loop (`evorobo.evolve.loop`) behind the strategy interface."""

    name = "ga"
    label = "GA"
    config_class = None
    VERSION = loop.CHECKPOINT_VERSION

    @classmethod
    def evolution_keys(cls, cfg: Any = None, genome_kind: str | None = None
                       ) -> tuple[str, ...]:
        """Every `[evolution]` key."""
        import dataclasses

        return tuple(f.name for f in dataclasses.fields(loop.EvolutionParams))

    def start(self, problem: Problem, params: EvolutionParams,
              rng: np.random.Generator) -> Asked:
        return loop.start(problem, params, rng)

    def ask(self, problem: Problem, params: EvolutionParams, state: RunState) -> Asked:
        return loop.ask(problem, params, state)

    def tell(self, problem: Problem, params: EvolutionParams, asked: Asked, fitness: ArrayLike,
             success: ArrayLike | None = None, extra: dict[str, np.ndarray] | None = None
             ) -> tuple[RunState, Record]:
        return loop.tell(problem, params, asked, fitness, success, extra)

    def init(self, problem: Problem, params: EvolutionParams, rng: np.random.Generator,
             chunks: ChunkMap | None = None) -> tuple[RunState, Record]:
        return loop.init(problem, params, rng, chunks)

    def step(self, problem: Problem, params: EvolutionParams, state: RunState,
             chunks: ChunkMap | None = None) -> tuple[RunState, Record]:
        return loop.step(problem, params, state, chunks)

    @staticmethod
    def evaluate_asked(problem: Problem, asked: Asked, chunks: ChunkMap | None = None
                       ) -> Scores:
        return loop.evaluate_asked(problem, asked, chunks)

    def final_summary(self, problem: Problem, params: EvolutionParams, state: RunState
                      ) -> dict[str, Any]:
        return loop.final_summary(problem, params, state)

    def to_checkpoint(self, problem: Problem, state: RunState) -> dict[str, Any]:
        return loop.to_checkpoint(problem, state, self.VERSION)

    def from_checkpoint(self, problem: Problem, checkpoint: dict[str, Any]) -> RunState:
        return loop.from_checkpoint(problem, checkpoint, self.VERSION)

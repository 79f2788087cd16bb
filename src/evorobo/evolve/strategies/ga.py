"""The generational GA (`evolution.strategy = "ga"`, the default) as a `Strategy` like the others:
a thin class over the functions of `evorobo.evolve.loop`, which keeps the algorithm (its docstring
says what a generation does). It has no `[strategy]` table, so GA configs and their hashes stay
as they were, and its checkpoints are the loop's (`loop.CHECKPOINT_VERSION`)."""

from __future__ import annotations

from evorobo.evolve import loop
from evorobo.evolve.strategies.base import Strategy


class GA(Strategy):
    """The generational loop (`evorobo.evolve.loop`) behind the strategy interface."""

    name = "ga"
    label = "GA"
    config_class = None
    VERSION = loop.CHECKPOINT_VERSION

    @classmethod
    def evolution_keys(cls, cfg=None, genome_kind: str | None = None) -> tuple[str, ...]:
        """Every `[evolution]` key."""
        import dataclasses

        return tuple(f.name for f in dataclasses.fields(loop.EvolutionParams))

    def start(self, problem, params, rng):
        return loop.start(problem, params, rng)

    def ask(self, problem, params, state):
        return loop.ask(problem, params, state)

    def tell(self, problem, params, asked, fitness, success=None, extra=None):
        return loop.tell(problem, params, asked, fitness, success, extra)

    def init(self, problem, params, rng, chunks=None):
        return loop.init(problem, params, rng, chunks)

    def step(self, problem, params, state, chunks=None):
        return loop.step(problem, params, state, chunks)

    @staticmethod
    def evaluate_asked(problem, asked, chunks=None):
        return loop.evaluate_asked(problem, asked, chunks)

    def final_summary(self, problem, params, state) -> dict:
        return loop.final_summary(problem, params, state)

    def to_checkpoint(self, problem, state) -> dict:
        return loop.to_checkpoint(problem, state, self.VERSION)

    def from_checkpoint(self, problem, checkpoint: dict):
        return loop.from_checkpoint(problem, checkpoint, self.VERSION)

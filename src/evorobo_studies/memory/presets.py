"""The memory study's parameters and its two presets. The chapter gives none of these numbers;
the defaults are ours (docs/memory-study.md)."""

from __future__ import annotations

from dataclasses import dataclass, field

from evorobo.studies.driver import Presets


@dataclass(frozen=True)
class MemoryParams:
    """Study parameters. The chapter gives none of these numbers; the defaults are ours."""

    runs: int = 50
    population: int = 500
    generations: int = 201  # evaluated, generation 0 included: <= 100,500 evaluations per run
    states: tuple[int, ...] = tuple(range(1, 11))
    gp: bool = True
    trails: tuple[tuple[str, int], ...] = (("santafe", 600), ("johnmuir", 200))
    seed: int = 2006
    # Evolution, the same for every structure: tournament selection, one elite.
    tournament_size: int = 5
    elitism: int = 1
    # FSM variation: crossover of whole state rows; mutation redraws table entries.
    fsm_crossover: float = 0.6
    fsm_mutation: float = 0.4
    # GP variation: Koza's shares (90 % crossover, the rest reproduction, no mutation); depth 17.
    gp_crossover: float = 0.9
    gp_mutation: float = 0.0
    gp_max_depth: int = 17
    z: float = 0.99
    level: float = 0.95
    bootstrap: int = 2000
    extra_genome: dict = field(default_factory=dict)  # genome keys passed to every FSM

    @property
    def budget(self) -> int:
        """Evaluations per run: population x generations (the same for every structure)."""
        return self.population * self.generations


FULL = MemoryParams()
QUICK = MemoryParams(runs=8, population=60, generations=41, states=(1, 2, 3, 4, 6, 8, 10),
                     bootstrap=500)
PRESETS = Presets(full=FULL, quick=QUICK)

"""The evolution section of a config as the loop reads it (`EvolutionParams`): sizes, rates,
selection, replacement, strategies, and the checks made when a config loads."""

from __future__ import annotations

from dataclasses import dataclass

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.evolve import operators
from evorobo.evolve.selection import SELECTIONS
from evorobo.evolve.strategies.registry import BUILTIN as STRATEGIES  # noqa: F401 (the old name)
from evorobo.evolve.strategies.registry import names as strategy_names

REPLACEMENTS = ("generational", "plus", "comma", "steady-state")
VARIATIONS = ("or", "and")
NON_FINITE = ("worst", "error")


@dataclass(frozen=True)
class EvolutionParams:
    """`[evolution]` keys. `reproduction` defaults to 1 - crossover - mutation; when given, the
    three must sum to 1. `maximize` None means the task's own direction."""

    population: int = param(500, min=2, max=10_000_000)
    generations: int = param(51, min=1, max=10_000_000,
                             help="generations evaluated, the initial one included")
    selection: str = param("tournament",
                           help=f"one of {', '.join(SELECTIONS)}, or the dotted path of a function "
                                "(fitness, n, maximize, rng) -> n parent indices")
    tournament_size: int = param(7, min=1, max=100_000)
    selection_ratio: float = param(1.0, min=0.0, max=1.0, min_open=True,
                                   help="truncation: share of the population allowed to breed")
    crossover: float = param(0.9, min=0.0, max=1.0)
    mutation: float = param(0.0, min=0.0, max=1.0)
    reproduction: float | None = param(None, min=0.0, max=1.0)
    elitism: int = param(0, min=0)
    maximize: bool | None = param(None)
    stop_at_success: bool = param(True)
    top_k: int = param(10, min=0, help="final genomes reported")
    strategy: str = param("ga", choices=strategy_names, omit_default=True,
                          help="the algorithm: ga (this loop), cmaes, map-elites or nsga2 "
                               "(their keys: [strategy]; docs/strategies.md)")
    replacement: str = param("generational", choices=REPLACEMENTS, omit_default=True,
                             help="generational; plus: (mu + lambda); comma: (mu, lambda); "
                                  "steady-state: children replace the worst (mu = population)")
    offspring: int | None = param(None, min=1, max=10_000_000, omit_default=True,
                                  help="lambda, children per generation (none: the population; "
                                       "steady-state: 1)")
    crossover_op: str = param("", omit_default=True,
                              help="dotted path of a function (a, b, rng) -> (child, child) "
                                   "used for crossover instead of the genome's own")
    mutation_op: str = param("", omit_default=True,
                             help="dotted path of a function (genome, rng) -> genome used for "
                                  "mutation instead of the genome's own")
    variation: str = param("or", choices=VARIATIONS, omit_default=True,
                           help="or: each child by crossover, mutation or copy (shares "
                                "crossover, mutation, reproduction); and: DEAP's varAnd, pairs "
                                "cross with probability crossover, then each child mutates "
                                "with probability mutation")
    max_evaluations: int | None = param(None, min=1, omit_default=True,
                                        help="stop once the run has made this many "
                                             "evaluations (after the generation that reaches "
                                             "it)")
    stagnation: int | None = param(None, min=1, omit_default=True,
                                   help="stop after this many generations in a row without "
                                        "progress: a better best-so-far (NSGA-II: a larger "
                                        "hypervolume; MAP-Elites: a new cell or a better elite)")
    max_seconds: float | None = param(None, min=0.0, min_open=True, omit_default=True,
                                      help="stop once the run has computed this many wall "
                                           "seconds (over resumes; results then depend on "
                                           "the machine's speed)")
    non_finite: str = param("worst", choices=NON_FINITE, omit_default=True,
                            help="a NaN or infinite score: worst (stored as missing, ranks last, "
                                 "counted) or error (stops the run, which stays resumable)")

    def validate(self) -> None:
        if self.variation == "and":  # two independent probabilities, each in [0, 1]
            if self.reproduction is not None:
                raise UserError("evolution.reproduction: not with variation = \"and\" (a "
                                "child is copied when it neither crosses nor mutates)")
        elif self.crossover + self.mutation > 1 + 1e-9:
            raise UserError(f"evolution.mutation: crossover + mutation must be <= 1, found "
                            f"{self.crossover} + {self.mutation} (variation = \"and\" applies "
                            f"both to a child)")
        if self.reproduction is not None and abs(
            self.crossover + self.mutation + self.reproduction - 1
        ) > 1e-9:
            raise UserError(f"evolution.reproduction: crossover + mutation + reproduction must "
                            f"be 1, found {self.crossover + self.mutation + self.reproduction:g}")
        if self.selection not in SELECTIONS:
            if not operators.is_path(self.selection):
                raise UserError(f"evolution.selection: must be one of {', '.join(SELECTIONS)} "
                                f"or a dotted path to a function; found {self.selection!r}")
            operators.check("selection", self.selection)
        for key in ("crossover_op", "mutation_op"):
            if getattr(self, key):
                operators.check(key, getattr(self, key))
        if (self.selection == "tournament" and self.tournament_size > self.population
                and self.strategy == "ga"):
            raise UserError(f"evolution.tournament_size: must be <= evolution.population "
                            f"({self.population}), found {self.tournament_size}")
        if self.elitism >= self.population:
            raise UserError(f"evolution.elitism: must be < evolution.population "
                            f"({self.population}), found {self.elitism}")
        self._check_replacement()

    def _check_replacement(self) -> None:
        mu, lam, scheme = self.population, self.offspring, self.replacement
        if scheme == "generational":
            if lam is not None and lam != mu:
                raise UserError(f"evolution.offspring: the generational scheme makes "
                                f"evolution.population ({mu}) children; found {lam} (use "
                                f"replacement = \"plus\" or \"comma\" for another number)")
            return
        if self.elitism:
            raise UserError(f"evolution.elitism: only with replacement = \"generational\" "
                            f"({scheme!r} chooses its survivors itself); found {self.elitism}")
        if scheme == "comma" and lam is not None and lam < mu:
            raise UserError(f"evolution.offspring: replacement \"comma\" keeps the best "
                            f"evolution.population ({mu}) of the children, so it needs "
                            f"offspring >= population; found {lam}")
        if scheme == "steady-state" and lam is not None and lam > mu:
            raise UserError(f"evolution.offspring: steady-state children replace as many "
                            f"parents, so offspring must be <= evolution.population ({mu}); "
                            f"found {lam}")

    @property
    def lam(self) -> int:
        """Children per generation (lambda)."""
        if self.offspring is not None:
            return self.offspring
        return 1 if self.replacement == "steady-state" else self.population

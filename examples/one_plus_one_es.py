"""A strategy of your own in one file: the (1+1)-ES with the 1/5th success rule, on a vector
genome (docs/strategies.md, "Adding a strategy").

One parent; each generation one child, the parent plus a Gaussian step of `sigma` times each
gene's range, clipped to the bounds. The child replaces the parent when it is at least as good
(a success); the step grows by exp(0.8 / d) after a success and shrinks by exp(-0.2 / d) after a
failure (d = sqrt(n + 1), n genes), so that it stays where about one child in five succeeds
(Rechenberg's 1/5th rule, in the form of Auger and Hansen). Generation 0 is the parent alone.

The class says what evorobo needs to know of it (name, label, `[strategy]` keys, checkpoint
version, the numbers the report and `evorobo status` show); the last line registers it, and
with it `evolution.strategy = "one-plus-one"` runs through the normal runner and store, with
checkpoints, bit-for-bit resume and the report:

    import examples.one_plus_one_es                       # registers "one-plus-one"
    evorobo.run_experiment(config, "results/es.db")

`register` makes it known in this process; for worker processes and the command line, name it
in an entry point instead (`[project.entry-points."evorobo.strategies"]
one-plus-one = "mypkg.one_plus_one_es:OnePlusOneES"`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.evolve.loop import clean_scores, direction
from evorobo.evolve.strategies.base import (
    OPERATOR_KEYS,
    SELECTION_KEYS,
    Measure,
    Strategy,
    StrategyAsked,
    advance,
)
from evorobo.evolve.strategies.registry import SHARED_KEYS, register
from evorobo.genomes.rand import draw_seed
from evorobo.genomes.vector_space import VecPop


@dataclass(frozen=True)
class OnePlusOneConfig:
    """`[strategy]` keys of `evolution.strategy = "one-plus-one"`."""

    sigma: float = param(0.3, min=0.0, min_open=True,
                         help="initial step, a fraction of each gene's range")
    damping: float | None = param(None, min=0.0, min_open=True,
                                  help="d of the 1/5th rule (none: sqrt(genes + 1))")


class OnePlusOneES(Strategy):
    """The (1+1)-ES with the 1/5th success rule."""

    name = "one-plus-one"
    label = "(1+1)-ES"
    config_class = OnePlusOneConfig
    VERSION = 1
    headlines = (Measure("final best fitness", "best_fitness"),
                 Measure("final step size (sigma)", "sigma", None))
    status_metrics = ("sigma", "success_rate")
    ignored_keys = ("population", *SELECTION_KEYS, *OPERATOR_KEYS)  # left out of comparisons

    @classmethod
    def evolution_keys(cls, cfg=None, genome_kind=None):
        return tuple(k for k in SHARED_KEYS if k != "population")  # one child a generation

    def check(self, problem, params) -> None:
        if not all(hasattr(problem.space, a) for a in ("low", "high", "dim")):
            raise UserError(f"evolution.strategy: \"one-plus-one\" evolves real vectors; this "
                            f"task's genome is a {type(problem.space).__name__}")

    # -- ask and tell ----------------------------------------------------------------------------
    def start(self, problem, params, rng):
        space = problem.space
        x = space.low + rng.random(space.dim) * (space.high - space.low)
        data = {"sigma": float(self.cfg.sigma), "successes": 0, "trials": 0}
        return self._asked(x, 0, rng, None, data)

    def ask(self, problem, params, state):
        if state.finished:
            raise ValueError("the run is finished")
        space, rng = problem.space, state.rng
        step = state.data["sigma"] * (space.high - space.low) * rng.standard_normal(space.dim)
        child = np.clip(state.pop.x[0] + step, space.low, space.high)
        return self._asked(child, state.generation + 1, rng, state, dict(state.data))

    @staticmethod
    def _asked(x, generation, rng, parent, data):
        pop = VecPop(np.asarray(x, np.float64).reshape(1, -1))
        return StrategyAsked(generation, pop, draw_seed(rng), offspring=pop, parent=parent,
                             rng=rng, data=data)

    def tell(self, problem, params, asked, fitness, success=None, extra=None):
        fit, ok, n_bad = clean_scores(problem, params, asked, fitness, success)
        prev, d = asked.parent, dict(asked.data)
        evaluations = (prev.evaluations if prev is not None else 0) + len(fit)
        if prev is None:  # generation 0: the parent
            pop, pfit, pok = asked.pop, fit, ok
        else:
            maximize = direction(problem, params)
            child, parent = float(fit[0]), float(prev.fitness[0])
            won = not math.isnan(child) and (
                math.isnan(parent) or (child >= parent if maximize else child <= parent))
            damping = self.cfg.damping or math.sqrt(problem.space.dim + 1)
            d["sigma"] *= math.exp((0.8 if won else -0.2) / damping)
            d["successes"] += int(won)
            d["trials"] += 1
            pop, pfit, pok = (asked.pop, fit, ok) if won else (prev.pop, prev.fitness,
                                                               prev.success)
        rate = d["successes"] / d["trials"] if d["trials"] else 0.0
        # the record is of the genome scored this generation (the child), the state the parent
        state, record = advance(problem, params, prev, pop, pfit, ok, asked.generation,
                                evaluations, asked.rng, n_bad, data=d,
                                metrics={"sigma": d["sigma"], "success_rate": rate},
                                record_pop=asked.pop, record_fit=fit)
        state.success = pok
        return state, record

    # -- checkpoints -----------------------------------------------------------------------------
    def to_checkpoint(self, problem, state) -> dict:
        meta, arrays = self._checkpoint(problem, state)  # the parent, the Generator, the best
        meta["es"] = dict(state.data)
        return {"meta": meta, "arrays": arrays}

    def from_checkpoint(self, problem, checkpoint):
        state = self._restored(problem, checkpoint)
        es = checkpoint["meta"]["es"]
        state.data = {"sigma": float(es["sigma"]), "successes": int(es["successes"]),
                      "trials": int(es["trials"])}
        return state


register(OnePlusOneES)

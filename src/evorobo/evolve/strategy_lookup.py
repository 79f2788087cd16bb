"""The algorithm behind ask/tell, by `evolution.strategy` (see `evorobo.evolve.strategies`).

Every strategy is a `evorobo.evolve.strategies.base.Strategy` subclass, the GA (the loop of
`evorobo.evolve.loop`, `evorobo.evolve.strategies.ga.GA`) like the others, found in the one
registry `evorobo.evolve.strategies.registry.STRATEGIES`. The run contract
(`evorobo.evolve.run_contract.advance`), the parallel generations (`evorobo.runs.evalpool`) and
`evorobo.AskTell` call only these methods of the object made from a resolved config, so a new
algorithm gets the results store, checkpoints, bit-for-bit resume, worker and Dask invariance
and the report by providing them:

- `start(problem, params, rng) -> asked`: the first batch to score (`asked.pop`, a population
  of `problem.space`; `asked.generation`; `asked.seed`, the evaluation seed);
- `ask(problem, params, state) -> asked`: the next batch; every random number of a generation
  is drawn here, from `state`'s Generator;
- `tell(problem, params, asked, fitness, success=None, extra=None) -> (state, record)`: the
  scores of `asked.pop`; `state.finished`, `state.generation`; the record as in
  docs/architecture.md ("The run contract");
- `to_checkpoint(problem, state) -> {"meta": JSON, "arrays": {name: ndarray}}` and
  `from_checkpoint(problem, checkpoint) -> state` (the Generator's state in the meta; the
  class's `VERSION`);
- `final_summary(problem, params, state) -> dict`;
- `init`, `step` (start or ask, evaluate, tell: the base class's) and `store_rows` (what the
  store keeps beside the generations).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from evorobo.evolve.strategies.registry import STRATEGIES  # noqa: F401  (name -> class)

if TYPE_CHECKING:
    from evorobo.evolve.strategies.base import Strategy


def get(name: str, config: dict[str, Any] | None = None) -> Strategy:
    """The strategy object `evolution.strategy = name` runs with (made from the resolved
    `config`; without one, only a strategy that has no `[strategy]` keys, such as "ga")."""
    from evorobo.evolve.strategies import registry

    if config is None:
        cls = registry.get(name)
        if cls.config_class is not None:
            raise ValueError(f"strategy {name!r} is made from its config: get({name!r}, config)")
        return cls(None, None)
    return registry.driver(config)

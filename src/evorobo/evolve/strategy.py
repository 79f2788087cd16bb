"""The algorithm behind ask/tell, by `evolution.strategy` ("ga": `evorobo.evolve.loop`).

A strategy is a module (or object) with these functions; the run contract
(`evorobo.evolve.api.advance`), the parallel generations (`evorobo.runs.evalpool`) and
`evorobo.AskTell` use nothing else, so a new algorithm gets the results store, checkpoints,
bit-for-bit resume, worker and Dask invariance and the report by providing them:

- `start(problem, params, rng) -> asked`: the first batch to score (`asked.pop`, a population
  of `problem.space`; `asked.generation`; `asked.seed`, the evaluation seed);
- `ask(problem, params, state) -> asked`: the next batch; every random number of a generation
  is drawn here, from `state`'s Generator;
- `tell(problem, params, asked, fitness, success=None, extra=None) -> (state, record)`: the
  scores of `asked.pop`; `state.finished`, `state.generation`; the record as in
  docs/architecture.md ("The run contract");
- `to_checkpoint(problem, state) -> {"meta": JSON, "arrays": {name: ndarray}}` and
  `from_checkpoint(problem, checkpoint) -> state` (the Generator's state in the meta; a
  `version` key of the strategy's own);
- `final_summary(problem, params, state) -> dict`.

"ga" is the loop module; "cmaes", "map-elites" and "nsga2" (`evorobo.evolve.strategies`) are
objects made from a resolved config (their keys are its `[strategy]` table), with `init`,
`step` and `store_rows` (what the store keeps beside the generations) besides.
"""

from __future__ import annotations

import importlib

STRATEGIES = {"ga": "evorobo.evolve.loop", "cmaes": "evorobo.evolve.strategies.cmaes",
              "map-elites": "evorobo.evolve.strategies.map_elites",
              "nsga2": "evorobo.evolve.strategies.nsga2"}


def get(name: str, config: dict | None = None):
    """The strategy `evolution.strategy` names (a strategy with `[strategy]` keys needs the
    resolved `config` it runs)."""
    if name == "ga":
        return importlib.import_module(STRATEGIES[name])
    if config is None:
        raise ValueError(f"strategy {name!r} is made from its config: get({name!r}, config)")
    from evorobo.evolve.strategies.registry import driver

    return driver(config)

"""The algorithm behind ask/tell, by `evolution.strategy` ("ga": `evorobo.evolve.loop`).

A strategy is a module (or object) with these functions; the run contract
(`evorobo.evolve.api.run_segment`), the parallel generations (`evorobo.runs.evalpool`) and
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
"""

from __future__ import annotations

import importlib

STRATEGIES = {"ga": "evorobo.evolve.loop"}


def get(name: str):
    """The strategy `evolution.strategy` names."""
    return importlib.import_module(STRATEGIES[name])

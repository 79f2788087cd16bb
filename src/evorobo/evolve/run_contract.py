"""The run contract on a `Problem`: the `[experiment]` keys, a run's random stream, and segments
of one run driven by the evolution strategy (see docs/architecture.md, "The run contract").

Nothing here knows a task: `evorobo.tasks.resolve` resolves a config against its task, builds its
`Problem` and calls `advance` and `check_problem`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from evorobo.config import param, section
from evorobo.errors import UserError
from evorobo.evolve import loop
from evorobo.evolve.problem import Problem

if TYPE_CHECKING:
    from types import ModuleType

    from evorobo.evolve.callbacks import Callback
    from evorobo.evolve.evaluation import ChunkMap
    from evorobo.evolve.strategies.base import State, Strategy


@dataclass(frozen=True)
class ExperimentConfig:
    """`[experiment]` keys: name, seed, runs, description, and the evaluation workers (which do not
    change results)."""
    name: str = param("experiment")
    seed: int = param(0, min=0, max=2**63 - 1, help="experiment seed; run i uses (seed, i)")
    runs: int = param(1, min=1, max=1_000_000)
    description: str = param("")
    eval_workers: int = param(1, min=1, max=4096, omit_default=True,
                              help="processes (or Dask tasks) that share each generation's "
                                   "evaluation (--eval-workers); results do not depend on it")

    def validate(self) -> None:
        if not self.name.strip():
            raise UserError("experiment.name: must not be empty or blank")
        bad = next((c for c in self.name if ord(c) < 32 or ord(c) == 127), None)
        if bad is not None:
            raise UserError(f"experiment.name: control character {bad!r} not allowed")


def evolution_params(config: dict) -> loop.EvolutionParams:
    """The `[evolution]` section of a resolved config as checked `EvolutionParams`."""
    return section(loop.EvolutionParams, config["evolution"], "evolution")


def check_problem(config: dict, problem: Problem, own_evaluator: bool = False) -> None:
    """Checks across a resolved config and its task's Problem, before anything runs (UserError).
    `own_evaluator`: the genomes are scored outside (ask/tell), not by the task."""
    params = evolution_params(config)
    kind = config["task"]["kind"]
    if getattr(problem.evaluate, "external", False) and not own_evaluator:
        raise UserError(f"task.kind: {kind!r} is scored outside evorobo: drive it with "
                        f"evorobo.AskTell (ask for genomes, tell their scores)")
    n = int(config["experiment"].get("eval_workers", 1))
    if n > 1 and problem.split is None:
        raise UserError(f"experiment.eval_workers: task {kind!r} scores a generation in one call "
                        f"(its Problem.split is None, e.g. a fitness drawing one random stream "
                        f"over the whole batch), so it cannot be split over {n} workers; use 1")
    if params.replacement != "generational" and problem.observe is not None:
        raise UserError(f"evolution.replacement: task {kind!r} re-expresses its population "
                        f"from each generation's scores (Problem.observe: e.g. the Messy GA's "
                        f"competitive template), which only the generational scheme supports; "
                        f"found {params.replacement!r}")
    from evorobo.evolve.strategies.registry import check as check_strategy

    check_strategy(config, problem, params)  # e.g. CMA-ES on a genome that is not a vector


def run_rng(experiment_seed: int, run_index: int) -> np.random.Generator:
    """Run `run_index`'s Generator: seeded by (experiment seed, run index) only, so runs are
    independent of workers and order."""
    return np.random.default_rng(np.random.SeedSequence([int(experiment_seed), int(run_index)]))


def advance(config: dict, problem: Problem, run_index: int, checkpoint: dict | None,
            max_generations: int, chunks: ChunkMap | None = None, *,
            callbacks: tuple[Callback, ...] = (), stop_at: int | None = None) -> dict:
    """Run up to `max_generations` (>= 1) more generations of run `run_index` of `problem` (the
    resolved `config`'s; generation 0, the initial population, counts as one), from `checkpoint`
    or from the start when it is None. Returns generations (records), checkpoint, finished,
    final (`evorobo.tasks.resolve.run_segment` builds the Problem and calls this).
    `callbacks` (`evorobo.evolve.callbacks`) are called after each generation; `stop_at`: end
    the run after that generation with the reason "callback" (how the batch runner replays a
    callback's stop in a worker)."""
    from evorobo.evolve import callbacks as cbs
    from evorobo.evolve import stops, strategy_lookup

    params = evolution_params(config)
    strategy = strategy_lookup.get(params.strategy, config)  # the loop module itself for "ga"
    records = []
    maximize = loop.direction(problem, params) if callbacks else None

    def after(state, rec):
        if stop_at is not None and int(rec["generation"]) >= stop_at:
            stops.by_callback(state)
        if callbacks:
            info = cbs.RunInfo(str(config["experiment"]["name"]), int(run_index),
                               int(rec["generation"]), int(state.evaluations),
                               cbs.better(None, state.best_fitness, maximize), maximize)
            if cbs.call(callbacks, cbs.stored_record(rec), info) is not None:
                stops.by_callback(state)
            if state.finished:
                cbs.run_ended(callbacks, info)

    if checkpoint is None:
        rng = run_rng(config["experiment"]["seed"], run_index)
        t = time.perf_counter()
        state, rec = strategy.init(problem, params, rng, chunks)
        stops.after(params, None, state, time.perf_counter() - t, rec)
        after(state, rec)
        records.append(rec)
    else:
        state = strategy.from_checkpoint(problem, checkpoint)
    while not state.finished and len(records) < max_generations:
        t = time.perf_counter()
        new, rec = strategy.step(problem, params, state, chunks)
        stops.after(params, state, new, time.perf_counter() - t, rec)
        state = new
        after(state, rec)
        records.append(rec)
    return segment_result(problem, params, state, records, strategy)


def segment_result(problem: Problem, params: loop.EvolutionParams, state: State,
                   records: list, strategy: Strategy | ModuleType = loop) -> dict:
    """What `run_segment` returns for a state reached after `records` (`strategy`: the strategy
    object; a strategy adds what the store keeps beside the generations: `archive`, `front`)."""
    out = {
        "generations": records,
        "checkpoint": strategy.to_checkpoint(problem, state),
        "finished": state.finished,
        "final": strategy.final_summary(problem, params, state) if state.finished else None,
    }
    rows = getattr(strategy, "store_rows", None)
    if rows is not None:
        out.update(rows(problem, params, state))
    return out

"""The run contract: resolve a raw config and run segments of one run (see docs/architecture.md).

A task (see `evorobo.tasks.protocol`) is found from `task.kind` by
`evorobo.tasks.registry.load_task`: a built-in name is the module `evorobo.tasks.<kind>.task`;
an entry point of the `evorobo.tasks` group or a dotted module path is a task of your own. It
exposes `TaskConfig` (frozen dataclass of the `[task]` keys), `build(task, genome: dict) ->
Problem`, and optionally `GENOME_KINDS` ({genome.kind: frozen dataclass of its keys}; the first
is the default; without it the generic kinds of `evorobo.genomes.configs` apply) and
`check_config(task, genome_kind, genome, evolution)` for checks across sections (raises
UserError naming a key).
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from evorobo.config import apply_overrides, load_toml, param, section, to_dict
from evorobo.errors import UserError
from evorobo.evolve import loop
from evorobo.evolve.problem import Problem

SECTIONS = ("experiment", "task", "genome", "evolution", "strategy")


@dataclass(frozen=True)
class ExperimentConfig:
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


def known_tasks() -> list[str]:
    from evorobo.tasks.registry import known_tasks as known

    return known()


def task_module(kind):
    """The task named by `task.kind` (a module or an object; `evorobo.tasks.registry`)."""
    from evorobo.tasks.registry import load_task

    return load_task(kind)


def genome_kinds(module) -> dict:
    kinds = getattr(module, "GENOME_KINDS", None)
    if kinds is None:
        from evorobo.genomes.configs import GENOME_KINDS as kinds
    return kinds


def resolve_config(raw: dict) -> dict:
    """Validate every key and fill in defaults; returns the resolved config (JSON-able)."""
    if not isinstance(raw, dict):
        raise UserError("the config must be a table")
    for key, value in raw.items():
        if key not in SECTIONS:
            raise UserError(f"{key}: unknown section (known: {', '.join(SECTIONS)})")
        if not isinstance(value, dict):
            raise UserError(f"{key}: expected a table, found a value")
    exp = section(ExperimentConfig, raw.get("experiment"), "experiment")
    task_raw = dict(raw.get("task") or {})
    if "kind" not in task_raw:
        raise UserError("task.kind: missing (required)")
    kind = task_raw["kind"]
    mod = task_module(kind)
    task = section(mod.TaskConfig, task_raw, "task", skip=("kind",))
    kinds = genome_kinds(mod)
    genome_raw = dict(raw.get("genome") or {})
    gkind = genome_raw.get("kind", next(iter(kinds)))
    if gkind not in kinds:
        raise UserError(f"genome.kind: task {kind!r} supports {', '.join(kinds)}; found "
                        f"{gkind!r}")
    genome = section(kinds[gkind], genome_raw, "genome", skip=("kind",))
    evo = section(loop.EvolutionParams, raw.get("evolution"), "evolution")
    from evorobo.evolve.strategies.registry import resolve as resolve_strategy

    evo, strategy = resolve_strategy(evo, raw.get("evolution"), raw.get("strategy"), gkind,
                                     genome)
    check = getattr(mod, "check_config", None)
    if callable(check):  # a task's cross-section checks (raises UserError)
        check(task, gkind, genome, evo)
    resolved = {
        "experiment": to_dict(exp),
        "task": {"kind": kind, **to_dict(task)},
        "genome": {"kind": gkind, **to_dict(genome)},
        "evolution": to_dict(evo),
    }
    if strategy is not None:  # only for a strategy other than "ga": GA configs stay as they were
        resolved["strategy"] = strategy
    json.dumps(resolved)  # must be JSON-able
    return resolved


def load_config(path: str | Path, overrides: list[str] | None = None) -> dict:
    """Parse a TOML config, apply overrides and return the resolved, validated config (JSON-able).

    When `[experiment] name` is missing it defaults to the file's stem. The file's folder is
    added to the end of `sys.path`, so `[task] kind = "mytask"` finds `mytask.py` beside it.
    """
    raw = apply_overrides(load_toml(path), overrides)
    # A task module next to its config is found (appended: it never shadows an installed
    # module); local worker processes inherit this process's sys.path.
    folder = str(Path(path).resolve().parent)
    if folder not in sys.path:
        sys.path.append(folder)
    exp = raw.get("experiment")
    if isinstance(exp, dict) and "name" not in exp:
        exp["name"] = Path(path).stem
    elif exp is None:
        raw["experiment"] = {"name": Path(path).stem}
    return resolve_config(raw)


# -- validation ---------------------------------------------------------------------------------
_TYPE_NAMES = {int: "an integer", float: "a number", bool: "true or false", str: "a string"}


def task_config(config: dict):
    mod = task_module(config["task"]["kind"])
    return mod, section(mod.TaskConfig, config["task"], "task", skip=("kind",))


def evolution_params(config: dict) -> loop.EvolutionParams:
    return section(loop.EvolutionParams, config["evolution"], "evolution")


_PROBLEMS: dict[str, Problem] = {}


def build_problem(config: dict) -> Problem:
    """The task's Problem for a resolved config (cached per process: building can be costly)."""
    key = json.dumps({k: config[k] for k in ("task", "genome")}, sort_keys=True)
    prob = _PROBLEMS.get(key)
    if prob is None:
        mod, task = task_config(config)
        prob = mod.build(task, dict(config["genome"]))
        if len(_PROBLEMS) > 16:
            _PROBLEMS.clear()
        _PROBLEMS[key] = prob
    return prob


def check_run(config: dict, problem: Problem | None = None, own_evaluator: bool = False
              ) -> Problem:
    """Checks across the config and the task's Problem, before anything runs (UserError).
    `own_evaluator`: the genomes are scored outside (ask/tell), not by the task."""
    problem = build_problem(config) if problem is None else problem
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
    return problem


def run_rng(experiment_seed: int, run_index: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(experiment_seed), int(run_index)]))


def run_segment(config: dict, run_index: int, checkpoint: dict | None,
                max_generations: int, chunks=None) -> dict:
    """Run up to `max_generations` more generations of run `run_index` (generation 0, the initial
    population, counts as one). Returns generations (records), checkpoint, finished, final.
    `chunks` (a `evorobo.evolve.evaluation.ChunkMap`): score each generation in chunks on other
    processes (the same results)."""
    if max_generations < 1:
        raise ValueError("max_generations must be >= 1")
    from evorobo.evolve import strategy

    problem = build_problem(config)
    params = evolution_params(config)
    drv = strategy.get(params.strategy, config)  # the loop module itself for "ga"
    records = []
    if checkpoint is None:
        rng = run_rng(config["experiment"]["seed"], run_index)
        state, rec = drv.init(problem, params, rng, chunks)
        records.append(rec)
    else:
        state = drv.from_checkpoint(problem, checkpoint)
    while not state.finished and len(records) < max_generations:
        state, rec = drv.step(problem, params, state, chunks)
        records.append(rec)
    return segment_result(problem, params, state, records, drv)


def segment_result(problem: Problem, params, state, records: list, drv=loop) -> dict:
    """What `run_segment` returns for a state reached after `records` (`drv`: the strategy's
    driver; a strategy adds what the store keeps beside the generations: `archive`, `front`)."""
    out = {
        "generations": records,
        "checkpoint": drv.to_checkpoint(problem, state),
        "finished": state.finished,
        "final": drv.final_summary(problem, params, state) if state.finished else None,
    }
    rows = getattr(drv, "store_rows", None)
    if rows is not None:
        out.update(rows(problem, params, state))
    return out


def evaluate_chunk(config: dict, pop, generation: int, seed: int, index):
    """A worker's part of a generation scored in chunks: (fitness, success, extra). The task's
    Problem is built once per process (`build_problem`), so its heavy state (compiled models,
    Numba kernels, caches) is made once per worker, not once per chunk."""
    from evorobo.evolve.evaluation import score

    problem = build_problem(config)
    return score(problem, pop, generation, seed, index)


def run_full(config: dict, run_index: int) -> dict:
    """A whole run in one segment (for benchmarks and tests)."""
    return run_segment(config, run_index, None, int(config["evolution"]["generations"]))

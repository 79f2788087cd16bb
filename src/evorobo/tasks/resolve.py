"""The run contract on a config: resolve a raw config against its task, build the task's
`Problem`, and run segments of one run (see docs/architecture.md, "The run contract").

A task (see `evorobo.tasks.protocol`) is found from `task.kind` by
`evorobo.tasks.registry.load_task`: a built-in name is the module `evorobo.tasks.<kind>.task`;
an entry point of the `evorobo.tasks` group or a dotted module path is a task of your own. It
exposes `TaskConfig` (frozen dataclass of the `[task]` keys), `build(task, genome: dict) ->
Problem`, and optionally `GENOME_KINDS` ({genome.kind: frozen dataclass of its keys}; the first
is the default; without it the generic kinds of `evorobo.genomes.configs` apply) and
`check_config(task, genome_kind, genome, evolution)` for checks across sections (raises
UserError naming a key).

The loop itself (`evorobo.evolve`) knows only the `Problem` built here.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from evorobo.config import apply_overrides, load_toml, section, to_dict
from evorobo.errors import UserError
from evorobo.evolve import loop, run_contract
from evorobo.evolve.problem import Problem

if TYPE_CHECKING:
    import numpy as np

    from evorobo.evolve.callbacks import Callback
    from evorobo.evolve.evaluation import ChunkMap
    from evorobo.genomes.space import Population
    from evorobo.tasks.protocol import Task

SECTIONS = ("experiment", "task", "genome", "evolution", "strategy")


def known_tasks() -> list[str]:
    """Every task name a config may use: built-in ones and those of installed plugins."""
    from evorobo.tasks.registry import known_tasks as known

    return known()


def task_module(kind: str) -> Task:
    """The task named by `task.kind` (a module or an object; `evorobo.tasks.registry`)."""
    from evorobo.tasks.registry import load_task

    return load_task(kind)


def genome_kinds(module: object) -> dict[str, type]:
    """The genome kinds a task module accepts (its `GENOME_KINDS`, else the library's)."""
    kinds: dict[str, type] | None = getattr(module, "GENOME_KINDS", None)
    if kinds is None:
        from evorobo.genomes.configs import GENOME_KINDS

        return GENOME_KINDS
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
    exp = section(run_contract.ExperimentConfig, raw.get("experiment"), "experiment")
    task_raw = dict(raw.get("task") or {})
    if "kind" not in task_raw:
        raise UserError("task.kind: missing (required)")
    kind = task_raw["kind"]
    if not isinstance(kind, str):  # a task object or a function, from Python: its path
        from evorobo.tasks.registry import task_path

        kind = task_path(kind)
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
    if strategy is not None:  # only for a strategy with [strategy] keys: GA configs unchanged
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


def task_config(config: dict[str, Any]) -> tuple[Task, Any]:
    """(the task, its typed `TaskConfig`) for a resolved config."""
    mod = task_module(config["task"]["kind"])
    return mod, section(mod.TaskConfig, config["task"], "task", skip=("kind",))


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
    run_contract.check_problem(config, problem, own_evaluator)
    return problem


def run_segment(config: dict[str, Any], run_index: int, checkpoint: dict[str, Any] | None,
                max_generations: int, chunks: ChunkMap | None = None, *,
                callbacks: Iterable[Callback] | None = None,
                stop_at: int | None = None) -> dict[str, Any]:
    """Run up to `max_generations` more generations of run `run_index` (generation 0, the initial
    population, counts as one). Returns generations (records), checkpoint, finished, final.
    `chunks` (a `evorobo.evolve.evaluation.ChunkMap`): score each generation in chunks on other
    processes (the same results). `callbacks`: called after each generation with its record
    and the run (`evorobo.evolve.callbacks`; `evorobo.Stop` ends the run there); `stop_at`: end
    the run after that generation as a callback would."""
    if max_generations < 1:
        raise ValueError("max_generations must be >= 1")
    from evorobo.evolve.callbacks import check

    return run_contract.advance(config, build_problem(config), run_index, checkpoint,
                                max_generations, chunks, callbacks=check(callbacks),
                                stop_at=stop_at)


def evaluate_chunk(config: dict[str, Any], pop: Population, generation: int, seed: int,
                   index: np.ndarray | None
                   ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """A worker's part of a generation scored in chunks: (fitness, success, extra). The task's
    Problem is built once per process (`build_problem`), so its heavy state (compiled models,
    Numba kernels, caches) is made once per worker, not once per chunk."""
    from evorobo.evolve.evaluation import score

    problem = build_problem(config)
    return score(problem, pop, generation, seed, index)


def run_full(config: dict, run_index: int) -> dict:
    """A whole run in one segment (for benchmarks and tests)."""
    return run_segment(config, run_index, None, int(config["evolution"]["generations"]))

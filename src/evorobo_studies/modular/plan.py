"""The modular study's plan: the resolved config of each task's experiment (`plan`), as the
study driver's experiments (`specs`), or the configs stored with finished runs
(`stored_configs`, for `--analyse`)."""

from __future__ import annotations

import json
from pathlib import Path

from evorobo_studies.modular.presets import SEED, ModularParams, raw_config, variant


def tasks_of(choice: str) -> tuple[str, ...]:
    """The tasks of `--task` (plane, stairs or both)."""
    return ("plane", "stairs") if choice == "both" else (choice,)


def plan(tasks: tuple[str, ...], quick: bool, runs: int, seed: int,
         sets: list[str]) -> dict[str, dict]:
    """task -> the resolved config of its experiment: the preset (`quick` or full) with `runs`,
    the `--set` overrides and a seed other than the study's (both named in the experiment)."""
    from evorobo.tasks.resolve import resolve_config

    sets = list(sets) + ([] if seed == SEED else [f"experiment.seed={seed}"])
    return {task: resolve_config(variant(raw_config(task, quick, runs, SEED), sets))
            for task in tasks}


def specs(params: ModularParams, prefix: str = "modular") -> list[dict]:
    """The experiments of `params` for the study driver: `{name, task, label, config}` per
    task, the config resolved. The names are `modular-TASK[-quick]`, the study's own since
    before the driver (the quick suffix at the end): `prefix` is not used."""
    configs = plan(params.tasks, params.quick, params.runs, params.seed, list(params.sets))
    return [{"name": c["experiment"]["name"], "task": task, "label": task, "config": c}
            for task, c in configs.items()]


def stored_configs(db: Path, configs: dict[str, dict]) -> dict[str, dict]:
    """task -> the config its experiment (named as in `configs`) was run with, from `db`."""
    return {task: stored_config(db, c["experiment"]["name"]) for task, c in configs.items()}


def stored_config(db: Path, name: str) -> dict:
    """The resolved config an experiment was run with, from the store."""
    from evorobo.errors import UserError
    from evorobo.runs.store import Store

    if not Path(db).exists():
        raise UserError(f"--db: {db} does not exist")
    with Store(db, readonly=True) as store:
        exps = store.experiments()
    row = exps[exps["name"] == name]
    if row.empty:
        raise UserError(f"--analyse: no experiment {name!r} in {db}")
    cfg = row.iloc[0]["config"]
    return json.loads(cfg) if isinstance(cfg, str) else cfg

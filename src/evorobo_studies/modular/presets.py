"""The modular study's presets: the full set-ups of both tasks, the quick one, the seed, and
the config of one experiment (`raw_config`, `variant`). Kept apart from the study's command
(`evorobo_studies.modular`) so that its helpers (hand-built robots, step study) can use them.
"""

from __future__ import annotations

from dataclasses import dataclass


def _full(arena: str, max_modules: int, kind: str, crossover: float, mutation: float) -> dict:
    """One task's full set-up: what it sets itself, the rest shared by both tasks."""
    return {
        "task": {"arena": arena, "max_modules": max_modules, "duration": 10.0, "settle": 1.0},
        "genome": {"kind": kind},
        "evolution": {"population": 60, "generations": 60, "selection": "tournament",
                      "tournament_size": 3, "crossover": crossover, "mutation": mutation,
                      "elitism": 2, "top_k": 20},
    }


# Full set-ups: 10 s episodes, <= 8 modules on the plane, 12 on the stairs (so that a rear
# support can exist). Population 60 and 60 generations (3 600 evaluations a run, against
# 10 000 in the first version of this study) so that 10 runs per task fit the shared 2-core
# machine; `--set evolution.population=100 --set evolution.generations=100` restores the old
# size. Servo speed limit, stairs and fitness: `evorobo.tasks.modular.task.TaskConfig` defaults.
FULL = {"plane": _full("plane", 8, "messy", crossover=0.6, mutation=0.3),
        "stairs": _full("stairs", 12, "gp", crossover=0.7, mutation=0.2)}
RUNS = 10
SEED = 2026
QUICK = {"population": 24, "generations": 8, "duration": 4.0}


@dataclass(frozen=True)
class ModularParams:
    """What one `evorobo study modular` runs: the tasks, the runs of each, the seed, the quick
    set-up (`QUICK`) or the full one (`FULL`), and the `--set` overrides (named in the
    experiments, `variant`)."""

    runs: int = RUNS
    seed: int = SEED
    quick: bool = False
    tasks: tuple[str, ...] = ("plane", "stairs")
    sets: tuple[str, ...] = ()


FULL_PARAMS = ModularParams()
QUICK_PARAMS = ModularParams(runs=1, quick=True)


def raw_config(task: str, quick: bool, runs: int, seed: int) -> dict:
    """The raw config of task `task`'s experiment: the full set-up (or the quick one), `runs`
    runs, seed `seed`."""
    base = FULL[task]
    cfg = {
        "experiment": {"name": f"modular-{task}{'-quick' if quick else ''}", "seed": seed,
                       "runs": runs,
                       "description": f"cube-module robots, {base['genome']['kind']} on {task}"},
        "task": {"kind": "modular", **base["task"]},
        "genome": dict(base["genome"]),
        "evolution": dict(base["evolution"]),
    }
    if quick:
        cfg["task"]["duration"] = QUICK["duration"]
        cfg["evolution"]["population"] = QUICK["population"]
        cfg["evolution"]["generations"] = QUICK["generations"]
    return cfg


def variant(raw: dict, overrides: list[str]) -> dict:
    """Apply `--set` overrides; the name records them (e.g. modular-plane-task.torque=0.25)."""
    from evorobo.config import apply_overrides

    if not overrides:
        return raw
    out = apply_overrides(raw, overrides)
    out["experiment"]["name"] += "-" + "-".join(o.replace(" ", "") for o in overrides)
    return out

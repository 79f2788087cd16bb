"""A small results database for the report tests: tiny real runs of each task that exists."""

from __future__ import annotations

import importlib.util
import types
from pathlib import Path

HOSTILE = "<script>alert(1)</script>"
PENDING = "pending-experiment"
TASKS = "tests.evolve.strategies.tasks"
# one experiment per strategy (where pycma and pyribs are installed): the report's pages of each
STRATEGIES = {"ga": "s-ga-sphere", "cmaes": "s-cmaes-sphere", "nsga2": "s-nsga2-two",
              "map-elites": "s-me-described", "map-elites-replay": "s-me-ant"}


def _evo(population: int, generations: int, top_k: int = 2) -> dict:
    return {"population": population, "generations": generations, "selection": "tournament",
            "tournament_size": 2, "crossover": 0.6, "mutation": 0.3, "elitism": 1,
            "top_k": top_k}


def configs() -> list[dict]:
    out = [
        {"experiment": {"name": HOSTILE, "seed": 5, "runs": 2,
                        "description": "<img src=x onerror=alert(2)> & friends"},
         "task": {"kind": "ant", "trail": "santafe", "steps": 400},
         "genome": {"kind": "fsm", "states": 4}, "evolution": _evo(30, 4)},
        {"experiment": {"name": "memory-quick-santafe-gp", "seed": 6, "runs": 2},
         "task": {"kind": "ant", "trail": "santafe", "steps": 600},
         "genome": {"kind": "gp"}, "evolution": {**_evo(30, 3), "mutation": 0.0,
                                                 "crossover": 0.9}},
        {"experiment": {"name": "modular-plane-tiny", "seed": 1, "runs": 2},
         "task": {"kind": "modular", "arena": "plane", "max_modules": 4, "duration": 1.5,
                  "settle": 0.5},
         "genome": {"kind": "messy"}, "evolution": _evo(6, 2)},
    ]
    if importlib.util.find_spec("evorobo.tasks.pursuit.task") is not None:
        out.append(
            {"experiment": {"name": "symmetry-tiny-a", "seed": 3, "runs": 2},
             "task": {"kind": "pursuit", "case": "A", "trials": 1, "t_min": 10.0,
                      "t_max": 10.0},
             "evolution": _evo(8, 2)})
    if all(importlib.util.find_spec(m) is not None for m in ("cma", "ribs")):
        out += strategy_configs()
    return out


def strategy_configs() -> list[dict]:
    """Tiny runs of each strategy: the GA and CMA-ES on one task (the comparison by
    evaluations), NSGA-II's fronts, a 2-D MAP-Elites map without replays and a 1-D one of ant
    machines with them."""
    n = STRATEGIES
    sphere = {"kind": f"{TASKS}:sphere"}
    return [
        {"experiment": {"name": n["ga"], "seed": 1, "runs": 2}, "task": sphere,
         "evolution": {**_evo(10, 6), "stop_at_success": False}},
        {"experiment": {"name": n["cmaes"], "seed": 1, "runs": 2}, "task": sphere,
         "evolution": {"strategy": "cmaes", "generations": 6, "stop_at_success": False},
         "strategy": {"restarts": 1}},
        {"experiment": {"name": n["nsga2"], "seed": 2, "runs": 3}, "task": {"kind": f"{TASKS}:two"},
         "evolution": {"strategy": "nsga2", "population": 16, "generations": 6},
         "strategy": {"objectives": ["fitness", "f2"], "senses": ["min", "min"],
                      "reference": [1.1, 11.0]}},
        {"experiment": {"name": n["map-elites"], "seed": 3, "runs": 2},
         "task": {"kind": f"{TASKS}:described"},
         "evolution": {"strategy": "map-elites", "population": 16, "generations": 8},
         "strategy": {"descriptors": ["d0", "d1"], "bins": [8, 8], "low": [0, 0],
                      "high": [1, 1]}},
        {"experiment": {"name": n["map-elites-replay"], "seed": 4, "runs": 2},
         "task": {"kind": "ant", "trail": "santafe", "steps": 200},
         "genome": {"kind": "fsm", "states": 4},
         "evolution": {"strategy": "map-elites", "population": 16, "generations": 4,
                       "crossover": 0.3, "mutation": 0.7},
         "strategy": {"descriptors": ["states"], "bins": [4], "low": [1], "high": [4]}},
    ]


def make(db: Path, only: int | None = None) -> list[str]:
    from evorobo.runs.batch import run_experiment
    from evorobo.tasks.resolve import resolve_config

    names = []
    for raw in configs()[:only]:
        run_experiment(resolve_config(raw), db, workers=1, quiet=True)
        names.append(raw["experiment"]["name"])
    if only is None:  # registered but never run: its page has no chart, a sentence instead
        from evorobo.runs.store import Store

        raw = {**configs()[0], "experiment": {"name": PENDING, "seed": 9, "runs": 2}}
        with Store(db) as store:
            store.ensure_experiment(resolve_config(raw))
        names.append(PENDING)
    return names


def stand_in_study(name: str, add_arguments, run, help_text: str = "stand-in") -> types.ModuleType:
    """A module `reproduce` takes for the study `name` (put it in sys.modules as
    evorobo_studies.<name>.study, the module its entry point names, `...study:STUDY`): its
    `STUDY` a study in the module form (`Study.from_module`), its options from
    `add_arguments(parser)`, its work `run(args)`."""
    from evorobo.studies.protocol import Study

    form = types.ModuleType(f"stand_in_{name}")
    form.HELP, form.add_arguments, form.run = help_text, add_arguments, run
    form.REPRODUCE = True
    mod = types.ModuleType(f"evorobo_studies.{name}.study")
    mod.STUDY = Study.from_module(form, name)
    return mod

"""The memory study's experiments: one per trail and controller structure (FSMs of each size and
Koza's GP), every one with the same population and generations, so the same budget per run."""

from __future__ import annotations

from evorobo_studies.memory.presets import QUICK, MemoryParams


def structure_label(states: int | None) -> str:
    """`GP` or `FSM-n`."""
    return "GP" if states is None else f"FSM-{states}"


def make_specs(params: MemoryParams, prefix: str = "memory") -> list[dict]:
    """One spec per (trail, structure): experiment name, labels and the raw config."""
    from evorobo.tasks.ant.trails import load_trail

    specs = []
    structures: list[int | None] = list(params.states) + ([None] if params.gp else [])
    for trail, steps in params.trails:
        food = load_trail(trail).food
        for states in structures:
            label = structure_label(states)
            name = f"{prefix}-{trail}-{'gp' if states is None else f'fsm{states:02d}'}"
            specs.append({"name": name, "trail": trail, "steps": steps, "food": food,
                          "states": states, "label": label,
                          "config": raw_config(params, name, trail, steps, states)})
    return specs


def raw_config(params: MemoryParams, name: str, trail: str, steps: int,
               states: int | None) -> dict:
    """The raw config of one experiment: an FSM of `states` states, or GP when None."""
    if states is None:
        genome = {"kind": "gp", "max_depth": params.gp_max_depth}
        cross, mut = params.gp_crossover, params.gp_mutation
    else:
        genome = {"kind": "fsm", "states": states, **params.extra_genome}
        cross, mut = params.fsm_crossover, params.fsm_mutation
    return {
        "experiment": {"name": name, "seed": params.seed, "runs": params.runs,
                       "description": f"memory study: {structure_label(states)} on {trail}"},
        "task": {"kind": "ant", "trail": trail, "steps": steps},
        "genome": genome,
        "evolution": {"population": params.population, "generations": params.generations,
                      "selection": "tournament", "tournament_size": params.tournament_size,
                      "crossover": cross, "mutation": mut, "elitism": params.elitism,
                      "stop_at_success": True, "top_k": 1},
    }


def label(spec: dict) -> str:
    """A spec's line on the progress bar: `FSM-4 on santafe`."""
    return f"{spec['label']} on {spec['trail']}"


def scaling_base() -> dict:
    """A small experiment for `evorobo bench scaling memory` (enough work to be measured: a
    point takes seconds on a shared 2-core machine)."""
    return {"config": raw_config(QUICK, "scaling-memory", "santafe", 600, 4),
            "set": {"experiment.runs": 4, "evolution.population": 1000,
                    "evolution.generations": 100},
            "vary": "evolution.population=500,1000,2000"}

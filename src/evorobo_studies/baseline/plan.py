"""The baseline study's experiments: Koza's settings at 400 and 600 steps, the memory study's GP
at both, and the memory study's FSMs of `fsm_states` states at 400 steps."""

from __future__ import annotations

import dataclasses

from evorobo_studies.baseline.presets import VALIDATION_SEED, ValidationParams
from evorobo_studies.memory.plan import raw_config
from evorobo_studies.memory.presets import FULL


def koza_config(name: str, steps: int, runs: int, seed: int = VALIDATION_SEED) -> dict:
    """Koza (1992): population 500, 51 generations, fitness-proportionate selection on adjusted
    fitness, crossover 0.9 (90 % internal points), reproduction 0.1, no mutation, depth 17,
    ramped half-and-half 2..6, no size limit (32,000 nodes, the largest evorobo allows; depth
    17 keeps trees far below it in 51 generations), no elitism."""
    return {
        "experiment": {"name": name, "seed": seed, "runs": runs,
                       "description": f"GP at Koza's settings, Santa Fe, {steps} steps"},
        "task": {"kind": "ant", "trail": "santafe", "steps": steps},
        "genome": {"kind": "gp", "max_depth": 17, "max_size": 32000, "init_min_depth": 2,
                   "init_max_depth": 6, "internal_prob": 0.9, "crossover_tries": 1},
        "evolution": {"population": 500, "generations": 51, "selection": "koza",
                      "crossover": 0.9, "mutation": 0.0, "reproduction": 0.1, "elitism": 0,
                      "stop_at_success": True, "top_k": 1},
    }


def validation_specs(vp: ValidationParams, prefix: str = "memval") -> list[dict]:
    """The experiments (`kind`: koza, study or fsm), each with its label and raw config."""
    specs = []
    for steps in vp.steps:
        name = f"{prefix}-santafe-koza-{steps}"
        specs.append({"name": name, "label": f"Koza settings, {steps} steps", "steps": steps,
                      "kind": "koza", "config": koza_config(name, steps, vp.koza_runs)})
    study = dataclasses.replace(FULL, runs=vp.study_gp_runs)
    for steps in vp.steps:
        name = f"{prefix}-santafe-studygp-{steps}"
        specs.append({"name": name, "label": f"memory study's GP, {steps} steps", "steps": steps,
                      "kind": "study",
                      "config": raw_config(study, name, "santafe", steps, None)})
    fsm = dataclasses.replace(FULL, runs=vp.fsm_runs)
    for states in vp.fsm_states:
        name = f"{prefix}-santafe-fsm{states:02d}-400"
        specs.append({"name": name, "label": f"memory study's FSM-{states}, 400 steps",
                      "steps": 400, "kind": "fsm",
                      "config": raw_config(fsm, name, "santafe", 400, states)})
    return specs


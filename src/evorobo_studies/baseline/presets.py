"""The baseline study's parameters: GP at Koza's (1992) own settings, in evorobo and in DEAP,
and the memory study's GP (and two of its FSM sizes) at Koza's 400 steps and at 600."""

from __future__ import annotations

from dataclasses import dataclass

from evorobo.studies.driver import Presets

VALIDATION_SEED = 1992
DEAP_SEED = 1992


@dataclass(frozen=True)
class ValidationParams:
    """GP at Koza's (1992) own settings, in evorobo and in DEAP, and the memory study's GP at
    400 and 600 steps. `koza_runs` evorobo runs per step limit; the first `deap_runs` of the
    400-step ones are compared with as many DEAP runs."""

    koza_runs: int = 500
    deap_runs: int = 100
    study_gp_runs: int = 100
    steps: tuple[int, ...] = (400, 600)
    z: float = 0.99
    level: float = 0.95
    checkpoints: tuple[int, ...] = (0, 5, 10, 15, 20, 25, 30, 40, 50)
    # FSM sizes of the memory study run again at Koza's 400 steps (its budget, its runs)
    fsm_states: tuple[int, ...] = (7, 9)
    fsm_runs: int = 50


VALIDATION = ValidationParams()
VALIDATION_QUICK = ValidationParams(koza_runs=6, deap_runs=0, study_gp_runs=4, fsm_states=(9,),
                                    fsm_runs=4)

PRESETS = Presets(full=VALIDATION, quick=VALIDATION_QUICK)

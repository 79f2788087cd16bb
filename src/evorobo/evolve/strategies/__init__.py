"""Search strategies beside the generational GA: CMA-ES (pycma), MAP-Elites and CMA-ME (pyribs),
NSGA-II; chosen by `evolution.strategy` (see `evorobo.evolve.strategies.registry`)."""
from evorobo._lazy import lazy  # noqa: E402

_NAMES = {
    "NAMES": "evorobo.evolve.strategies.registry",
    "driver": "evorobo.evolve.strategies.registry",
    "strategy_config": "evorobo.evolve.strategies.registry",
    "fmin_arguments": "evorobo.evolve.strategies.cmaes",
    "non_dominated_fronts": "evorobo.evolve.strategies.pareto",
    "crowding_distance": "evorobo.evolve.strategies.pareto",
    "hypervolume": "evorobo.evolve.strategies.pareto",
}
__all__ = list(_NAMES)
__getattr__, __dir__ = lazy(__name__, _NAMES)

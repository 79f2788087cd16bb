"""Search strategies: the generational GA (`ga`, over `evorobo.evolve.loop`), CMA-ES (pycma),
MAP-Elites and CMA-ME (pyribs), NSGA-II; each a `Strategy` subclass (`base`), chosen by
`evolution.strategy` from the one registry (`registry.STRATEGIES`; `register` adds one)."""
from evorobo._lazy import lazy  # noqa: E402

_NAMES = {
    "NAMES": "evorobo.evolve.strategies.registry",
    "STRATEGIES": "evorobo.evolve.strategies.registry",
    "Strategy": "evorobo.evolve.strategies.base",
    "Measure": "evorobo.evolve.strategies.base",
    "register": "evorobo.evolve.strategies.registry",
    "driver": "evorobo.evolve.strategies.registry",
    "strategy_config": "evorobo.evolve.strategies.registry",
    "fmin_arguments": "evorobo.evolve.strategies.cmaes",
    "non_dominated_fronts": "evorobo.evolve.strategies.pareto",
    "crowding_distance": "evorobo.evolve.strategies.pareto",
    "hypervolume": "evorobo.evolve.strategies.pareto",
}
__all__ = list(_NAMES)
__getattr__, __dir__ = lazy(__name__, _NAMES)

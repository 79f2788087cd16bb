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
__all__ = ["NAMES", "STRATEGIES", "Strategy", "Measure", "register", "driver", "strategy_config",
           "fmin_arguments", "non_dominated_fronts", "crowding_distance", "hypervolume"]

# Static tools (mypy, pyright, editors) read TYPE_CHECKING as true and see the names
# imported; at run time each is imported on first use (`evorobo._lazy`), so importing
# the package stays light. (A constant, so that the package does not import typing.)
TYPE_CHECKING = False
if TYPE_CHECKING:
    from evorobo.evolve.strategies.base import Measure, Strategy
    from evorobo.evolve.strategies.cmaes import fmin_arguments
    from evorobo.evolve.strategies.pareto import (
        crowding_distance,
        hypervolume,
        non_dominated_fronts,
    )
    from evorobo.evolve.strategies.registry import (
        NAMES,
        STRATEGIES,
        driver,
        register,
        strategy_config,
    )
else:
    __getattr__, __dir__ = lazy(__name__, _NAMES)

"""Loggers: callbacks that write each generation's numbers to an experiment tracker.

    import evorobo
    from evorobo.loggers import TensorBoardLogger

    with TensorBoardLogger("runs/tb") as tb:
        evorobo.run_experiment(config, "results/x.db", callbacks=[tb])

A logger (`Logger`) is a per-generation callback (`evorobo.evolve.callbacks`) that writes the
generation's scalars (best, mean, median, worst, evaluations and each of the strategy's metrics:
CMA-ES's sigma, NSGA-II's hypervolume, MAP-Elites' coverage and QD score) at the generation as
the step, one tracker run per evorobo run, keyed by the experiment's name and the run's index.
`evorobo log --db X --to tensorboard|mlflow|wandb DIR` writes the same for runs already stored
(`evorobo.loggers.replay`). Each adapter imports its library when it is made; a missing
library is a one-line error naming the extra to install (`pip install 'evorobo[tensorboard]'`).
See docs/loggers.md.
"""

from evorobo._lazy import lazy

_NAMES = {
    "Logger": "evorobo.loggers.base",
    "scalars": "evorobo.loggers.base",
    "TensorBoardLogger": "evorobo.loggers.tensorboard_logger",
    "MLflowLogger": "evorobo.loggers.mlflow_logger",
    "WandbLogger": "evorobo.loggers.wandb_logger",
    "TRACKERS": "evorobo.loggers.base",
    "make_logger": "evorobo.loggers.base",
}
__all__ = ["Logger", "scalars", "TensorBoardLogger", "MLflowLogger", "WandbLogger", "TRACKERS",
           "make_logger"]

# Static tools (mypy, pyright, editors) read TYPE_CHECKING as true and see the names
# imported; at run time each is imported on first use (`evorobo._lazy`), so importing
# the package stays light. (A constant, so that the package does not import typing.)
TYPE_CHECKING = False
if TYPE_CHECKING:
    from evorobo.loggers.base import TRACKERS, Logger, make_logger, scalars
    from evorobo.loggers.mlflow_logger import MLflowLogger
    from evorobo.loggers.tensorboard_logger import TensorBoardLogger
    from evorobo.loggers.wandb_logger import WandbLogger
else:
    __getattr__, __dir__ = lazy(__name__, _NAMES)

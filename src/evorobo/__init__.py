"""evorobo: a workbench for evolutionary robotics.

The names a user needs, importable from here (each is loaded on first use):

- a task of your own: `function_task`, `function_set`, `Task` (the protocol), `param`,
  `Problem`, `Evaluation`, `UserError`;
- configs and runs: `load_config`, `resolve_config`, `run_experiment`, `run_segment`, `Store`,
  `EvolutionParams`, `build_report`;
- your own evaluator (ask/tell): `AskTell`;
- per-generation callbacks and trackers: `Stop`, `RunInfo`, `loggers` (TensorBoard, MLflow,
  W&B; docs/loggers.md);
- genomes: `Primitive`, `PrimitiveSet`, `GPSpace`, `FSMSpace`, `VectorSpace`.

See docs/tutorial.md and docs/architecture.md.
"""

from evorobo._lazy import lazy

__version__ = "0.1.0"

_NAMES = {
    "function_task": "evorobo.tasks.function",
    "FunctionTask": "evorobo.tasks.function",
    "function_set": "evorobo.genomes.gp_functions",
    "Task": "evorobo.tasks.protocol",
    "load_task": "evorobo.tasks.registry",
    "param": "evorobo.config",
    "load_config": "evorobo.tasks.resolve",
    "resolve_config": "evorobo.tasks.resolve",
    "run_segment": "evorobo.tasks.resolve",
    "Problem": "evorobo.evolve.problem",
    "Evaluation": "evorobo.evolve.problem",
    "EvolutionParams": "evorobo.evolve.loop",
    "UserError": "evorobo.errors",
    "run_experiment": "evorobo.runs.batch",
    "AskTell": "evorobo.runs.asktell",
    "Stop": "evorobo.evolve.callbacks",
    "RunInfo": "evorobo.evolve.callbacks",
    "loggers": "evorobo.loggers",
    "Store": "evorobo.runs.store",
    "build_report": "evorobo.studies.report_site",
    "Primitive": "evorobo.genomes.gp",
    "PrimitiveSet": "evorobo.genomes.gp",
    "GPSpace": "evorobo.genomes.gp_space",
    "FSMSpace": "evorobo.genomes.fsm_space",
    "VectorSpace": "evorobo.genomes.vector_space",
}
__all__ = ["__version__", "function_task", "FunctionTask", "function_set", "Task", "load_task",
           "param", "load_config", "resolve_config", "run_segment", "Problem", "Evaluation",
           "EvolutionParams", "UserError", "run_experiment", "AskTell", "Stop", "RunInfo",
           "loggers", "Store", "build_report", "Primitive", "PrimitiveSet", "GPSpace", "FSMSpace",
           "VectorSpace"]

# Static tools (mypy, pyright, editors) read TYPE_CHECKING as true and see the names
# imported; at run time each is imported on first use (`evorobo._lazy`), so importing
# the package stays light. (A constant, so that the package does not import typing.)
TYPE_CHECKING = False
if TYPE_CHECKING:
    from evorobo import loggers
    from evorobo.config import param
    from evorobo.errors import UserError
    from evorobo.evolve.callbacks import RunInfo, Stop
    from evorobo.evolve.loop import EvolutionParams
    from evorobo.evolve.problem import Evaluation, Problem
    from evorobo.genomes.fsm_space import FSMSpace
    from evorobo.genomes.gp import Primitive, PrimitiveSet
    from evorobo.genomes.gp_functions import function_set
    from evorobo.genomes.gp_space import GPSpace
    from evorobo.genomes.vector_space import VectorSpace
    from evorobo.runs.asktell import AskTell
    from evorobo.runs.batch import run_experiment
    from evorobo.runs.store import Store
    from evorobo.studies.report_site import build_report
    from evorobo.tasks.function import FunctionTask, function_task
    from evorobo.tasks.protocol import Task
    from evorobo.tasks.registry import load_task
    from evorobo.tasks.resolve import load_config, resolve_config, run_segment
else:
    __getattr__, __dir__ = lazy(__name__, _NAMES)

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
__all__ = ["__version__", *_NAMES]
__getattr__, __dir__ = lazy(__name__, _NAMES)

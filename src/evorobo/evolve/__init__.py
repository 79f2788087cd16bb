"""Evolution: the problem a task hands the loop (`Problem`, `Evaluation`), the generational
loop with explicit state, split into ask and tell (`start`, `ask`, `tell`; `init`, `step`;
checkpoints). It knows no task: a config is resolved against its task, and its `Problem` built,
by `evorobo.tasks.resolve`."""
from evorobo._lazy import lazy  # noqa: E402

_NAMES = {
    "Problem": "evorobo.evolve.problem",
    "Evaluation": "evorobo.evolve.problem",
    "Evaluator": "evorobo.evolve.problem",
    "EvolutionParams": "evorobo.evolve.loop",
    "RunState": "evorobo.evolve.loop",
    "Asked": "evorobo.evolve.loop",
    "init": "evorobo.evolve.loop",
    "step": "evorobo.evolve.loop",
    "start": "evorobo.evolve.loop",
    "ask": "evorobo.evolve.loop",
    "tell": "evorobo.evolve.loop",
    "EvaluationError": "evorobo.evolve.evaluation",
    "STRATEGIES": "evorobo.evolve.strategy_lookup",
    "to_checkpoint": "evorobo.evolve.loop",
    "from_checkpoint": "evorobo.evolve.loop",
    "final_summary": "evorobo.evolve.loop",
}
__all__ = list(_NAMES)
__getattr__, __dir__ = lazy(__name__, _NAMES)

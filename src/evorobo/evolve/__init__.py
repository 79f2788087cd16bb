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
__all__ = ["Problem", "Evaluation", "Evaluator", "EvolutionParams", "RunState", "Asked", "init",
           "step", "start", "ask", "tell", "EvaluationError", "STRATEGIES", "to_checkpoint",
           "from_checkpoint", "final_summary"]

# Static tools (mypy, pyright, editors) read TYPE_CHECKING as true and see the names
# imported; at run time each is imported on first use (`evorobo._lazy`), so importing
# the package stays light. (A constant, so that the package does not import typing.)
TYPE_CHECKING = False
if TYPE_CHECKING:
    from evorobo.evolve.evaluation import EvaluationError
    from evorobo.evolve.loop import (
        Asked,
        EvolutionParams,
        RunState,
        ask,
        final_summary,
        from_checkpoint,
        init,
        start,
        step,
        tell,
        to_checkpoint,
    )
    from evorobo.evolve.problem import Evaluation, Evaluator, Problem
    from evorobo.evolve.strategy_lookup import STRATEGIES
else:
    __getattr__, __dir__ = lazy(__name__, _NAMES)

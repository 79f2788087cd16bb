"""Tasks: the protocol a task follows (`protocol.Task`), finding one from `task.kind`
(`registry.load_task`: built-in, entry point `evorobo.tasks`, or a dotted module path), a task
from a plain fitness function (`function_task`), a config resolved against its task and its
`Problem` built (`resolve.resolve_config`, `resolve.build_problem`, `resolve.run_segment`), and
the built-in tasks ant/, pursuit/, modular/."""
from evorobo._lazy import lazy  # noqa: E402

_NAMES = {
    "Task": "evorobo.tasks.protocol",
    "check_task": "evorobo.tasks.protocol",
    "load_task": "evorobo.tasks.registry",
    "known_tasks": "evorobo.tasks.registry",
    "ENTRY_POINT_GROUP": "evorobo.tasks.registry",
    "function_task": "evorobo.tasks.function",
    "FunctionTask": "evorobo.tasks.function",
    "Machine": "evorobo.tasks.function",
    "load_config": "evorobo.tasks.resolve",
    "resolve_config": "evorobo.tasks.resolve",
    "build_problem": "evorobo.tasks.resolve",
    "run_segment": "evorobo.tasks.resolve",
}
__all__ = ["Task", "check_task", "load_task", "known_tasks", "ENTRY_POINT_GROUP", "function_task",
           "FunctionTask", "Machine", "load_config", "resolve_config", "build_problem",
           "run_segment"]

# Static tools (mypy, pyright, editors) read TYPE_CHECKING as true and see the names
# imported; at run time each is imported on first use (`evorobo._lazy`), so importing
# the package stays light. (A constant, so that the package does not import typing.)
TYPE_CHECKING = False
if TYPE_CHECKING:
    from evorobo.tasks.function import FunctionTask, Machine, function_task
    from evorobo.tasks.protocol import Task, check_task
    from evorobo.tasks.registry import ENTRY_POINT_GROUP, known_tasks, load_task
    from evorobo.tasks.resolve import build_problem, load_config, resolve_config, run_segment
else:
    __getattr__, __dir__ = lazy(__name__, _NAMES)

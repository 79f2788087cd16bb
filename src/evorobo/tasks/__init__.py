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
__all__ = list(_NAMES)
__getattr__, __dir__ = lazy(__name__, _NAMES)

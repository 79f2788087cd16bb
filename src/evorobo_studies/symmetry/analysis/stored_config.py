"""The model an experiment ran under, read from its stored config (a module of its own so that
the census, the search and the analysis can all read it without importing each other)."""

from __future__ import annotations

# Task keys that configs stored under the first model lack, with the model they were run under (the
# only one there was then: `git log -p src/evorobo/tasks/pursuit/task.py`).
OLD_TASK_DEFAULTS = {"sensor_axis": "heading", "target": "heading-walk", "integrator": "rk4"}


def stored_task(config: dict):
    """The TaskConfig an experiment was run with, from its stored config: a key that the config
    lacks is one added after it was made, read as the model it was run under
    (OLD_TASK_DEFAULTS); keys added with their default omitted keep their default."""
    from evorobo.config import section
    from evorobo.tasks.pursuit.task import TaskConfig

    task = dict(config.get("task") or {})
    for key, old in OLD_TASK_DEFAULTS.items():
        task.setdefault(key, old)
    return section(TaskConfig, task, "task", skip=("kind",))

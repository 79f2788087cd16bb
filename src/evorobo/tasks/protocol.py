"""The task protocol: what a module (or object) must provide to be an evorobo task.

`[task] kind = "K"` in a config names a task. `evorobo.tasks.registry.load_task(K)` finds it:

- a bare name (`"ant"`) is a built-in task, the module `evorobo.tasks.K.task`; a bare name that
  is not built in is looked up in the `evorobo.tasks` entry-point group (a package declares
  `[project.entry-points."evorobo.tasks"] mytask = "mypkg.mytask"`), then imported as a
  top-level module;
- a dotted path (`"mypkg.mytask"`, or `"mypkg.mytask:obj"`) is imported: a module, or an
  attribute of a module (`"mypkg.mytask.obj"` also works).

A module that defines no `build` but holds a task object in its attribute `task` (what
`evorobo.function_task` returns) is that task. The module must be importable, by the same name,
in every process that runs segments: the runner, its local worker processes (they inherit this
process's `sys.path`), and the workers of a Dask cluster (put the module on their `PYTHONPATH` or
install it there). `evorobo.load_config(path)` (so `evorobo run CONFIG.toml`) appends the config
file's folder to `sys.path`, and a module not found otherwise is looked for in the current
folder, so a task module beside its config, or in the folder you run commands from, is found.

Nothing else about a task is known to the loop, the runner or the store: they hold the config
(JSON, with `task.kind` as written) and call `build` in each worker.
"""

from __future__ import annotations

from pathlib import PurePath
from typing import Any, Protocol, runtime_checkable

from evorobo.evolve.problem import Problem

__all__ = ["Task", "REQUIRED", "OPTIONAL", "check_task"]

REQUIRED = ("TaskConfig", "build")
OPTIONAL = ("GENOME_KINDS", "check_config", "replay", "PLAYER", "MAXIMIZE", "FITNESS_LABEL",
            "DATA_FILES", "ENVIRONMENT", "SUCCESS")


@runtime_checkable
class Task(Protocol):
    """A task: built-in tasks are modules with these names at top level; a user's task may be a
    module or any object with them (see `evorobo.function_task`).

    Required: `TaskConfig` and `build`. Optional (looked up with `getattr`, may be absent):
    `GENOME_KINDS`, `check_config`, `replay`, `PLAYER`, `MAXIMIZE`, `FITNESS_LABEL`,
    `DATA_FILES`, `ENVIRONMENT`.
    `GENOME_KINDS`, `check_config`, `replay`, `PLAYER`, `MAXIMIZE`, `FITNESS_LABEL`, `SUCCESS`.
    """

    TaskConfig: type
    """A frozen dataclass whose fields are the `[task]` keys (besides `kind`). Declare each field
    with `evorobo.config.param(default, min=, max=, choices=, help=)`: the values are validated
    against it, `evorobo config show KIND` prints it. A `validate(self)` method (raise
    `UserError` naming `task.key`) runs cross-field checks; a `resolved(self)` method may return
    a completed copy (e.g. a file path made absolute)."""

    def build(self, task: Any, genome: dict) -> Problem:
        """The `Problem` (genome space, batch evaluator, direction, success test) for a validated
        `task` (a `TaskConfig`) and the resolved `[genome]` table `genome` (a dict with `kind`).
        Called once per process per config (the result is cached); it must be deterministic:
        the same config builds the same problem in every worker. A task whose genomes develop
        into something the analyses measure (the modular robot's body) declares it as
        `Problem.develop`."""
        ...


class _Optional(Protocol):
    """The optional members of a task, documented (not checked by `isinstance`)."""

    GENOME_KINDS: dict[str, type]
    """`{genome.kind: frozen dataclass of its [genome] keys}`; the first is the default kind.
    Without it the generic kinds of `evorobo.genomes.configs.GENOME_KINDS` (gp, fsm, vector)
    are accepted."""

    MAXIMIZE: bool
    """Whether larger fitness is better, known without building the task (for labels and
    reports; `evorobo config show` prints it); it must agree with `build(...).maximize`,
    which is what the loop uses."""

    FITNESS_LABEL: str
    """What the fitness measures, for plot axes and tables (e.g. "food eaten")."""

    DATA_FILES: object
    """The files (or folders) the task reads that its results depend on: a list of paths
    (relative ones from the task module's folder), or a function of the `TaskConfig` that
    returns them (a path given by a `[task]` key). Their sha256 is recorded with the
    experiment, like the task's code, and resuming it after one changed is refused unless
    `--allow-changed-code`."""

    ENVIRONMENT: object
    """The environment variables the task's fitness reads: a list of names (or a function of
    the `TaskConfig` that returns them). Their values (unset: null) are recorded with the
    experiment, and resuming it with another value is refused unless `--allow-changed-code`."""

    SUCCESS: str | None
    """What counts as success, in words (e.g. "all the food eaten"), or None for a task with no
    success test; for reports, which otherwise go by `build(...).success` (a task whose
    evaluator returns success flags, as the ant's does, declares it so that the report does not
    say "no success test")."""

    def check_config(self, task: Any, genome_kind: str, genome: Any, evolution: Any) -> None:
        """Checks across sections, run when a config is resolved: `task` is the TaskConfig,
        `genome` the genome kind's dataclass, `evolution` the `EvolutionParams`. Raise
        `UserError` naming the key (`"genome.max_size: ..."`)."""

    def replay(self, task: Any, genome_config: dict, genome: object, seed: int) -> dict | None:
        """One stored genome (its JSON form) run again step by step, as a JSON-able dict
        `{"kind": ..., ...}` for a report's player; None when the task has no replay. `task` is
        the validated TaskConfig (as `build` gets it), `genome_config` the resolved `[genome]`
        table (a dict with `kind`), `seed` the experiment's seed. The report shows it on the
        experiment's page (the best run) and on its study's page. Rerunning must be exact: the
        same config and genome give the same trace."""

    PLAYER: object
    """The path (`str` or `pathlib.Path`) of a JavaScript file that draws what `replay`
    returns: it registers `window.evoroboPlayers[KIND] = function (data, ctx, W, H)`, where
    KIND is the `kind` of the replay's dict, `ctx` a canvas 2-D context of size W x H, and
    returns `{frames, fps, draw(i), label(i)}` (see `evorobo/tasks/ant/player.js`). Without it
    the report shows "no player for this replay"."""


def check_task(obj: Any, where: str = "task.kind") -> None:
    """Raise TypeError unless `obj` provides the required members with the right shapes."""
    import dataclasses

    missing = [n for n in REQUIRED if not hasattr(obj, n)]
    if missing:
        raise TypeError(f"{where}: {_name(obj)} is not a task (missing {', '.join(missing)}; "
                        f"see evorobo.tasks.protocol)")
    cfg = obj.TaskConfig
    if not (isinstance(cfg, type) and dataclasses.is_dataclass(cfg)):
        raise TypeError(f"{where}: {_name(obj)}.TaskConfig is not a dataclass")
    if not callable(obj.build):
        raise TypeError(f"{where}: {_name(obj)}.build is not callable")
    kinds = getattr(obj, "GENOME_KINDS", None)
    if kinds is not None:
        if not isinstance(kinds, dict) or not kinds or not all(
                isinstance(k, str) and isinstance(v, type) and dataclasses.is_dataclass(v)
                for k, v in kinds.items()):
            raise TypeError(f"{where}: {_name(obj)}.GENOME_KINDS must map genome kinds to "
                            f"dataclasses")
    for name in ("check_config", "replay"):
        f = getattr(obj, name, None)
        if f is not None and not callable(f):
            raise TypeError(f"{where}: {_name(obj)}.{name} is not callable")
    player = getattr(obj, "PLAYER", None)
    if player is not None and not isinstance(player, (str, PurePath)):
        raise TypeError(f"{where}: {_name(obj)}.PLAYER must be the path of a JavaScript file")
    m = getattr(obj, "MAXIMIZE", None)
    if m is not None and not isinstance(m, bool):
        raise TypeError(f"{where}: {_name(obj)}.MAXIMIZE must be true or false")
    label = getattr(obj, "FITNESS_LABEL", None)
    if label is not None and not isinstance(label, str):
        raise TypeError(f"{where}: {_name(obj)}.FITNESS_LABEL must be a string")
    for name in ("DATA_FILES", "ENVIRONMENT"):
        v = getattr(obj, name, None)
        if v is not None and not callable(v) and (
                isinstance(v, str | bytes) or not all(isinstance(x, str | PurePath)
                                                      for x in v)):
            raise TypeError(f"{where}: {_name(obj)}.{name} must be a list of "
                            f"{'paths' if name == 'DATA_FILES' else 'names'} or a function")
    success = getattr(obj, "SUCCESS", None)
    if success is not None and not isinstance(success, str):
        raise TypeError(f"{where}: {_name(obj)}.SUCCESS must be a string or None")


def _name(obj: object) -> str:
    return repr(getattr(obj, "__name__", None) or type(obj).__name__)

"""Finding a task from a config's `task.kind` (the rules are in `evorobo.tasks.protocol`).

`load_task(kind)` returns the task (a module, or an object such as `evorobo.function_task`'s) or
raises a one-line `UserError` naming `task.kind`. Built-in names win; then the `evorobo.tasks`
entry points; then a module of that name or dotted path anywhere on `sys.path` (the current
folder is appended to it when the module is not found otherwise, as `python -m` does). A path
that names a plain function is that function as a vector task (`evorobo.function_task(f)`).

From Python, `task.kind` may also be the task object or the function itself: `task_path` turns
it into the dotted path that names it (what the stored config keeps and workers import).
"""

from __future__ import annotations

import functools
import importlib
import importlib.metadata
import importlib.util
import inspect
import os
import pkgutil
import re
import sys
from types import ModuleType
from typing import TYPE_CHECKING, Any

from evorobo.errors import UserError

if TYPE_CHECKING:
    from evorobo.tasks.protocol import Task

__all__ = ["ENTRY_POINT_GROUP", "known_tasks", "load_task", "entry_point_tasks", "task_path",
           "task_source"]

ENTRY_POINT_GROUP = "evorobo.tasks"
_BARE = re.compile(r"[a-z_][a-z0-9_]*")
_DOTTED = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*(:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*)?")


@functools.cache
def builtin_tasks() -> tuple[str, ...]:
    """The names of the task packages that come with evorobo (those with a `task` module)."""
    import evorobo.tasks as pkg

    out = []
    for m in pkgutil.iter_modules(pkg.__path__):
        if m.ispkg and importlib.util.find_spec(f"evorobo.tasks.{m.name}.task") is not None:
            out.append(m.name)
    return tuple(sorted(out))


def _is_package_task(kind: str) -> bool:
    """A task folder added to `evorobo.tasks` after `builtin_tasks` was first read."""
    try:
        return importlib.util.find_spec(f"evorobo.tasks.{kind}.task") is not None
    except ModuleNotFoundError:
        return False


def entry_point_tasks() -> dict[str, importlib.metadata.EntryPoint]:
    """`{name: EntryPoint}` of the `evorobo.tasks` group (read each time: cheap, and a package
    installed meanwhile is seen)."""
    return {ep.name: ep for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)}


def known_tasks() -> list[str]:
    """Built-in task names and entry-point task names, sorted."""
    return sorted(set(builtin_tasks()) | set(entry_point_tasks()))


def load_task(kind: str) -> Task:
    """The task that `task.kind = kind` names (see the module docstring)."""
    if not isinstance(kind, str) or not _DOTTED.fullmatch(kind):
        raise UserError(f"task.kind: expected a task name ({', '.join(known_tasks())}) or a "
                        f"dotted module path, found {kind!r}")
    if _BARE.fullmatch(kind) and (kind in builtin_tasks() or _is_package_task(kind)):
        return importlib.import_module(f"evorobo.tasks.{kind}.task")
    if ":" not in kind and "." not in kind:
        eps = entry_point_tasks()
        if kind in eps:
            try:
                obj = eps[kind].load()
            except Exception as exc:
                raise UserError(f"task.kind: entry point {kind!r} ({eps[kind].value}) failed to "
                                f"load: {_one_line(exc)}") from None
            return _as_task(obj, kind)
    return _as_task(_import_path(kind), kind)


def task_source(kind: str, task: object = None) -> ModuleType:
    """The module whose code defines the task `kind` names (what the provenance hashes): the
    built-in task module, the entry point's module, or the module of the dotted path."""
    if task is not None and inspect.ismodule(task):
        return task
    if _BARE.fullmatch(kind) and (kind in builtin_tasks() or _is_package_task(kind)):
        return importlib.import_module(f"evorobo.tasks.{kind}.task")
    module = kind.partition(":")[0]
    if ":" not in kind and "." not in kind:
        ep = entry_point_tasks().get(kind)
        if ep is not None:
            module = ep.module
    if module not in sys.modules and "." in module and ":" not in kind:
        module = module.rpartition(".")[0]  # "pkg.mod.obj": an attribute of pkg.mod
    return sys.modules.get(module) or importlib.import_module(module)


def _import_path(kind: str) -> Any:
    module, _, attr = kind.partition(":")
    try:
        obj = _import(module, kind)
    except ModuleNotFoundError as exc:
        if attr or "." not in module or not _missing_is(exc, module):
            raise _not_found(kind, exc) from None
        parent, _, attr = module.rpartition(".")  # "pkg.mod.obj": an attribute of pkg.mod
        try:
            obj = _import(parent, kind)
        except ModuleNotFoundError as exc2:
            raise _not_found(kind, exc2) from None
        if not hasattr(obj, attr):  # neither a module nor an attribute of one
            raise _not_found(kind, exc) from None
    for part in filter(None, attr.split(".")):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise UserError(f"task.kind: {kind!r}: {getattr(obj, '__name__', obj)!s} has no "
                            f"attribute {part!r}") from None
    return obj


def _import(module: str, kind: str) -> ModuleType:
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        # Like `python -m`: a task module in the current folder is found (appended to the
        # path, so it never shadows an installed module; worker processes inherit it).
        here = os.getcwd()
        if not _missing_is(exc, module) or here in sys.path or "" in sys.path:
            raise
        sys.path.append(here)
        importlib.invalidate_caches()
        return _import(module, kind)
    except Exception as exc:  # the user's module itself failed (a syntax error, its imports)
        raise UserError(f"task.kind: importing {module!r} failed: {_one_line(exc)}") from None


def _missing_is(exc: ModuleNotFoundError, module: str) -> bool:
    return exc.name is not None and (module == exc.name or module.startswith(exc.name + "."))


def _not_found(kind: str, exc: ModuleNotFoundError) -> UserError:
    head = kind.partition(":")[0]
    if not _missing_is(exc, head):  # the module exists but one of its own imports is missing
        return UserError(f"task.kind: importing {head!r} failed: {_one_line(exc)}")
    return UserError(f"task.kind: unknown task {kind!r} (known: "
                     f"{', '.join(known_tasks())}; a task of your own is a module on the Python "
                     f"path, of this process and of its workers: see docs/tutorial.md)")


def task_path(obj: object) -> str:
    """The dotted path (`module:name`) of a task object, a task module or a fitness function
    given as `task.kind` from Python: found among the attributes of its own module (or of
    `__main__`), so that the stored config names it and worker processes import it."""
    from evorobo.tasks.protocol import REQUIRED

    if isinstance(obj, str):
        return obj
    if inspect.ismodule(obj):
        return obj.__name__
    if not callable(obj) and not all(hasattr(obj, n) for n in REQUIRED):
        raise UserError(f"task.kind: expected a task's name or path, a task object or a fitness "
                        f"function, found {type(obj).__name__}")
    fn = getattr(obj, "fitness", obj)  # a FunctionTask: look where its function was defined
    names = [getattr(fn, "__module__", None), getattr(obj, "__module__", None), "__main__"]
    for module in dict.fromkeys(n for n in names if n and n in sys.modules):
        mod = sys.modules[module]
        qual = getattr(obj, "__qualname__", "")
        found = None
        if qual and "<" not in qual and _attr(mod, qual) is obj:
            found = qual
        else:
            found = next((name for name, value in vars(mod).items()
                          if value is obj and _DOTTED.fullmatch(name)), None)
        if found is not None:
            _check_top_level(mod, found.split(".")[0])
            return f"{module}:{found}"
    raise UserError(f"task.kind: {_label(obj)} has no name at the top of a module: assign it to "
                    f"one (worker processes import it by that path) or give the path as a string")


def _check_top_level(mod: ModuleType, name: str) -> None:
    """A name of the script being run (`__main__`) must be bound at its top level, not only in
    its `if __name__ == "__main__":` block, which worker processes do not run."""
    path = getattr(mod, "__file__", None)
    if mod.__name__ != "__main__" or not path:
        return
    import ast

    try:
        tree = ast.parse(open(path, encoding="utf-8").read())
    except (OSError, SyntaxError, ValueError):
        return
    bound = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            bound.add(node.name)
        elif isinstance(node, ast.Import | ast.ImportFrom):
            bound.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, ast.Assign | ast.AnnAssign | ast.AugAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for t in targets:
                bound.update(n.id for n in ast.walk(t) if isinstance(n, ast.Name))
    if name not in bound:
        raise UserError(f"task.kind: {name!r} is not defined at the top of "
                        f"{os.path.basename(path)} (worker processes import the script "
                        f"without running its `if __name__ == \"__main__\":` block): define it "
                        f"there")


def _attr(mod: ModuleType, qual: str) -> object:
    obj: Any = mod
    for part in qual.split("."):
        obj = getattr(obj, part, None)
    return obj


def _label(obj: object) -> str:
    return repr(obj) if len(repr(obj)) <= 60 else type(obj).__name__


# function -> its FunctionTask (one object per function: stable builds)
_WRAPPED: dict[Any, Any] = {}


def _as_task(obj: Any, kind: str) -> Task:
    from evorobo.tasks.protocol import REQUIRED, check_task

    if not all(hasattr(obj, n) for n in REQUIRED):
        inner = getattr(obj, "task", None)
        if inner is not None and all(hasattr(inner, n) for n in REQUIRED):
            obj = inner
        elif inspect.isfunction(obj) or inspect.isbuiltin(obj):  # a fitness function alone
            from evorobo.tasks.function import function_task

            if obj not in _WRAPPED:
                _WRAPPED[obj] = function_task(obj)
            obj = _WRAPPED[obj]
    try:
        check_task(obj)
    except TypeError as exc:
        raise UserError(f"{exc} (task.kind = {kind!r})") from None
    return obj


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__

"""The user's own modules a run imports, found from the modules that define its code.

`user_imports(modules)` reads the source of each module (its `import` statements, those inside
functions too, and `importlib.import_module` / `__import__` calls with a constant name), finds
each imported module where this process finds it (the module already imported, else the file
the import system would load, found without running it), and goes on through those that are
the user's own: outside the standard library, site-packages, the Python installation and
evorobo. The result is the same whatever else the process imported before. A module imported
by a name computed at run time is not seen: list its file in the task's `DATA_FILES`.
"""

from __future__ import annotations

import ast
import functools
import importlib.machinery
import importlib.util
import os
import site
import sys
import sysconfig
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Iterable
    from types import ModuleType

MAX_MODULES = 500  # modules followed at most (a closure this big is hashed as far as it got)


@functools.cache
def _excluded_roots() -> tuple[str, ...]:
    roots = set()
    for key in ("stdlib", "platstdlib", "purelib", "platlib"):
        p = sysconfig.get_paths().get(key)
        if p:
            roots.add(p)
    for p in (sys.prefix, sys.base_prefix, sys.exec_prefix, sys.base_exec_prefix):
        roots.add(p)
    try:
        roots.update(site.getsitepackages())
    except AttributeError:  # some virtualenvs' site module
        pass
    user = getattr(site, "getusersitepackages", None)
    if callable(user):
        roots.add(user())
    import evorobo

    roots.add(str(Path(evorobo.__file__).parent))
    return tuple(sorted({os.path.realpath(r) for r in roots if r}))


def is_user_file(file: str | os.PathLike[str] | None) -> bool:
    """A Python source file of the user's own (see the module docstring)."""
    if not file:
        return False
    path = os.path.realpath(str(file))
    if not path.endswith(".py"):
        return False
    parts = Path(path).parts
    if "site-packages" in parts or "dist-packages" in parts:
        return False
    return not any(path == r or path.startswith(r.rstrip(os.sep) + os.sep)
                   for r in _excluded_roots())


def _is_package_file(file: Path) -> bool:
    return file.name == "__init__.py"


def _find(name: str) -> Path | None:
    """The source file of module `name` as this process imports it (without importing it)."""
    mod = sys.modules.get(name)
    if mod is not None:
        f = getattr(mod, "__file__", None)
        return Path(f) if f else None
    parent, _, last = name.rpartition(".")
    try:
        if not parent:
            spec = importlib.machinery.PathFinder.find_spec(name, sys.path)
        else:
            pfile = _find(parent)
            if pfile is None or not _is_package_file(pfile):
                return None
            spec = importlib.machinery.PathFinder.find_spec(last, [str(pfile.parent)])
    except (ImportError, ValueError, OSError):
        return None
    if spec is None or not spec.origin or spec.origin in ("built-in", "frozen"):
        return None
    return Path(spec.origin)


def _imported_names(tree: ast.AST, name: str, is_package: bool) -> list[str]:
    """The module names the source of module `name` may import."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                out += [".".join(parts[:k]) for k in range(1, len(parts) + 1)]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name if is_package else name.rpartition(".")[0]
                for _ in range(node.level - 1):
                    base = base.rpartition(".")[0]
                if not base:
                    continue
                head = f"{base}.{node.module}" if node.module else base
            else:
                head = node.module or ""
            if not head:
                continue
            parts = head.split(".")
            out += [".".join(parts[:k]) for k in range(1, len(parts) + 1)]
            out += [f"{head}.{a.name}" for a in node.names if a.name != "*"]
        elif isinstance(node, ast.Call) and node.args:
            f = node.func
            called = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", None)
            arg = node.args[0]
            if called in ("import_module", "__import__") and isinstance(arg, ast.Constant) \
                    and isinstance(arg.value, str) and not arg.value.startswith("."):
                out.append(arg.value)
    return out


def _module_name(file: Path) -> str | None:
    """The dotted name of a user file, from the packages (folders with __init__.py) above it."""
    parts = [] if _is_package_file(file) else [file.stem]
    folder = file.parent
    while (folder / "__init__.py").is_file():
        parts.insert(0, folder.name)
        folder = folder.parent
    return ".".join(parts) or None


def user_imports(modules: Iterable[ModuleType | None]) -> dict[str, Path]:
    """{module name: source file} of the user's own modules that `modules` (module objects)
    import, directly or through one another, the given modules excluded."""
    start = []
    for m in modules:
        f = getattr(m, "__file__", None)
        if m is not None and f and is_user_file(f):
            start.append((m.__name__ if m.__name__ != "__main__" else (
                _module_name(Path(f)) or "__main__"), Path(f).resolve()))
    given = {f for _, f in start}
    seen: dict[Path, str] = {}
    stack = list(start)
    while stack and len(seen) < MAX_MODULES:
        name, file = stack.pop()
        if file in seen:
            continue
        seen[file] = name
        try:
            tree = ast.parse(file.read_bytes(), str(file))
        except (OSError, SyntaxError, ValueError):
            continue
        for dep in _imported_names(tree, name, _is_package_file(file)):
            found = _find(dep)
            if found is None or not is_user_file(found):
                continue
            found = found.resolve()
            if found not in seen:
                stack.append((dep, found))
    return {name: file for file, name in sorted(seen.items(), key=lambda kv: kv[1])
            if file not in given}

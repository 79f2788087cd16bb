"""The import structure of evorobo: no cycles, each floor imports only floors below it, and
`report/` imports no module of a task's own folder and no MuJoCo (docs/architecture.md, "Layout
and floors"). No module is an exception: a package sits on one floor, whole.

The engine and the book (docs/architecture.md, "The engine and the book"): no engine module
imports the book (`evorobo_studies`), and the book imports only the engine's public names: a
public module (no part of its dotted name starts with an underscore) and, from it, a name
without a leading underscore that its `__all__` lists where it has one.

Every module's imports are read with `ast` (no import runs): `import` and `from ... import`
anywhere in the file (inside functions too) and `importlib.import_module("constant")`; a name
taken from a package's lazy names (`_NAMES` in its `__init__`) counts as an import of the module
that defines it (so a face's own `if TYPE_CHECKING:` imports of those names, for static tools,
are left out). Other modules' `if TYPE_CHECKING:` imports count for the floors but not for the
cycles (nothing runs them). Imports by a computed name (`import_module(f"...{slug}")`) are not
seen.
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"

# Floors, low to high: a module may import its own floor and the floors below it.
FLOORS = [
    ("base", ["evorobo", "evorobo._lazy", "evorobo.errors", "evorobo.config", "evorobo.display",
              "evorobo.files", "evorobo.options", "evorobo.signals", "evorobo.faces",
              "evorobo.cli_hooks"]),
    ("genomes", ["evorobo.genomes"]),
    ("evolve", ["evorobo.evolve"]),
    ("tasks", ["evorobo.tasks"]),
    ("runs", ["evorobo.runs"]),
    ("loggers", ["evorobo.loggers"]),
    ("stats", ["evorobo.stats"]),
    ("bench", ["evorobo.bench"]),
    ("report", ["evorobo.report"]),
    ("studies", ["evorobo.studies"]),
    ("cli", ["evorobo.cli", "evorobo.__main__", "evorobo.start"]),
]

# (c) `report/` imports no module of a task's own folder (`evorobo.tasks.K.*`): each task owns its
# replay and player, each study what the report shows of it; the report finds a task through the
# tasks floor's generic modules (`tasks/registry.py`, `tasks/resolve.py`). An allow-list that may
# only shrink (it is empty).
REPORT_TASK_IMPORTS: set[tuple[str, str]] = set()
# Upward imports still to remove (may only shrink; it is empty).
KNOWN_UPWARD: set[tuple[str, str]] = set()


def in_a_task_folder(name: str) -> bool:
    """Whether `name` is (in) a task's own folder: `evorobo.tasks.K` or below, K a package."""
    parts = name.split(".")
    return (len(parts) >= 3 and parts[:2] == ["evorobo", "tasks"]
            and modules().get(".".join(parts[:3]), (None, False))[1])


@cache
def modules() -> dict[str, tuple[Path, bool]]:
    out = {}
    for path in sorted((SRC / "evorobo").rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_pkg else parts)] = (path, is_pkg)
    return out


@cache
def lazy_names(package: str) -> dict[str, str]:
    """A package's lazy names (`_NAMES` in its `__init__`): name -> the module that defines it."""
    path, is_pkg = modules().get(package, (None, False))
    if not is_pkg:
        return {}
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if (isinstance(node, ast.Assign) and isinstance(node.value, ast.Dict)
                and any(isinstance(t, ast.Name) and t.id == "_NAMES" for t in node.targets)):
            return {k.value: v.value.partition(":")[0]
                    for k, v in zip(node.value.keys, node.value.values, strict=True)
                    if isinstance(k, ast.Constant) and isinstance(v, ast.Constant)}
    return {}


def is_type_checking_block(node: ast.stmt) -> bool:
    """`if TYPE_CHECKING:` at a module's top: imports for type checkers only, none runs (a
    package face's are what static tools see of its lazy names; tests/test_public_api.py checks
    they are the face's `_NAMES`, so none hides there)."""
    return (isinstance(node, ast.If) and isinstance(node.test, ast.Name)
            and node.test.id == "TYPE_CHECKING")


def raw_imports(name: str, runtime: bool = False) -> set[str]:
    """Every dotted module name `name` imports: `import a.b` gives `a.b`; `from a import b` gives
    `a.b` when that is a module, the module a lazy name `b` of package `a` comes from, else `a`.
    `runtime`: without the imports of its top-level `if TYPE_CHECKING:` blocks (for type
    checkers only, they run nothing)."""
    path, is_pkg = modules()[name]
    tree = ast.parse(path.read_text(), str(path))
    package = name if is_pkg else name.rpartition(".")[0]
    if is_pkg or runtime:  # a face's `if TYPE_CHECKING:` imports are its lazy names
        tree.body = [n for n in tree.body if not is_type_checking_block(n)]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(up + ([base] if base else []))
            for a in node.names:
                if f"{base}.{a.name}" in modules():
                    found.add(f"{base}.{a.name}")
                else:
                    found.add(lazy_names(base).get(a.name, base))
        elif (isinstance(node, ast.Call) and node.args
              and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)
              and getattr(node.func, "attr", getattr(node.func, "id", None)) == "import_module"):
            found.add(node.args[0].value)
    return found


@cache
def imports(name: str, runtime: bool = False) -> frozenset[str]:
    """The evorobo modules `name` imports, plus outside top-level packages (e.g. `mujoco`)."""
    mods = modules()
    out = set()
    for dotted in raw_imports(name, runtime):
        if dotted == "evorobo" or dotted.startswith("evorobo."):
            assert dotted in mods, f"{name} imports {dotted}, which is not a module of evorobo"
            out.add(dotted)
        elif dotted:
            out.add(dotted.split(".")[0])
    out.discard(name)
    return frozenset(out)


def floor(name: str) -> int:
    """A module's floor (FLOORS). A package `__init__` that imports nothing of evorobo but
    `_lazy` (it only lists lazy names) is on the base floor: importing it runs nothing else."""
    _, is_pkg = modules()[name]
    if is_pkg and {d for d in imports(name) if d.startswith("evorobo")} <= {"evorobo._lazy"}:
        return 0
    best, level = -1, None
    for k, (_, prefixes) in enumerate(FLOORS):
        for p in prefixes:
            if (name == p or name.startswith(p + ".")) and len(p) > best:
                best, level = len(p), k
    assert level is not None, f"{name} is on no floor: add it to FLOORS in {__file__}"
    return level


def internal_graph(runtime: bool = False) -> dict[str, set[str]]:
    return {m: {d for d in imports(m, runtime) if d in modules()} for m in modules()}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index, low, on, stack, found, counter = {}, {}, set(), [], [], [0]
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    found.append(sorted(comp))
    return found


def test_the_parser_sees_imports_inside_functions():
    # config imports only errors; sections imports the replays inside a function
    assert imports("evorobo.config") <= {"evorobo.errors", "dataclasses", "math", "tomllib",
                                         "types", "typing", "pathlib", "__future__",
                                         "collections"}
    assert "evorobo.report.replays" in imports("evorobo.report.blocks")
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_cycles():
    # a type checker's imports (`if TYPE_CHECKING:`) may go round: nothing runs them (the floors
    # below still hold for them)
    assert cycles(internal_graph(runtime=True)) == []


def test_each_floor_imports_only_floors_below():
    bad = [f"{m} ({FLOORS[floor(m)][0]}) imports {d} ({FLOORS[floor(d)][0]})"
           for m, deps in sorted(internal_graph().items()) for d in sorted(deps)
           if floor(d) > floor(m) and (m, d) not in KNOWN_UPWARD]
    assert bad == []


def test_tasks_never_import_runs():
    bad = [(m, d) for m, deps in internal_graph().items() if m.startswith("evorobo.tasks.")
           for d in deps if d.startswith(("evorobo.runs", "evorobo.stats", "evorobo.bench",
                                          "evorobo.studies"))
           and (m, d) not in KNOWN_UPWARD]
    assert bad == []


def test_report_imports_no_task_module_nor_mujoco():
    seen = set()
    for m in modules():
        if not m.startswith("evorobo.report"):
            continue
        for d in imports(m):
            if d == "mujoco" or in_a_task_folder(d):
                seen.add((m, d))
    new = sorted(seen - REPORT_TASK_IMPORTS)
    assert new == [], f"report/ imports a task module (move it to the task or the study): {new}"
    gone = sorted(REPORT_TASK_IMPORTS - seen)
    assert gone == [], f"these imports are gone: remove them from REPORT_TASK_IMPORTS: {gone}"


def test_no_special_cases_left():
    # each package is one floor, whole (no module of one package sits on another's floor), and
    # the allow-lists are empty
    packages = [(n, p) for n, p in FLOORS if modules().get(f"evorobo.{n}", (None, False))[1]]
    assert len(packages) == 9 and all(p == [f"evorobo.{n}"] for n, p in packages)
    assert KNOWN_UPWARD == set() and REPORT_TASK_IMPORTS == set()


def test_a_hidden_upward_import_is_seen(tmp_path, monkeypatch):
    # an evolve module importing the tasks floor by `importlib.import_module("constant")`, or by
    # a package's lazy name, is an upward import
    import sys

    probe = tmp_path / "probe.py"
    probe.write_text("import importlib\n\n\ndef f():\n"
                     "    importlib.import_module('evorobo.tasks.resolve')\n\n\n"
                     "def g():\n    from evorobo.tasks import build_problem\n")
    mods = {**modules(), "evorobo.evolve.probe": (probe, False)}
    monkeypatch.setattr(sys.modules[__name__], "modules", lambda: mods)
    try:
        assert raw_imports("evorobo.evolve.probe") == {"importlib", "evorobo.tasks.resolve"}
        probe.write_text("def g():\n    from evorobo.tasks import build_problem\n")
        assert raw_imports("evorobo.evolve.probe") == {"evorobo.tasks.resolve"}
        deps = imports("evorobo.evolve.probe")
        assert [d for d in deps if floor(d) > floor("evorobo.evolve.probe")] == [
            "evorobo.tasks.resolve"]
    finally:
        imports.cache_clear()
    assert in_a_task_folder("evorobo.tasks.ant.replay")
    assert not in_a_task_folder("evorobo.tasks.registry")


def test_statistics_live_in_stats():
    # intervals, tests and bootstraps are computed by evorobo.stats; nothing else uses scipy
    bad = sorted((m, d) for m in modules() if not m.startswith("evorobo.stats")
                 for d in raw_imports(m) if d == "scipy" or d.startswith("scipy."))
    assert bad == []


# -- the engine and the book ----------------------------------------------------------------
BOOK = "evorobo_studies"
# Imports from the book into the engine that are not public (module, name): may only shrink (it
# is empty).
KNOWN_PRIVATE: set[tuple[str, str]] = set()


@cache
def book_modules() -> dict[str, Path]:
    out = {}
    for path in sorted((SRC / BOOK).rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


@cache
def declared_all(module: str) -> tuple[str, ...] | None:
    """The names an engine module's `__all__` lists (a literal list or tuple, `list(_NAMES)`, or
    a list with `*_NAMES`: the lazy names), or None when it has no `__all__`."""
    path, _ = modules()[module]
    tree = ast.parse(path.read_text(), str(path))
    for node in tree.body:
        if not (isinstance(node, ast.Assign)
                and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets)):
            continue
        v = node.value
        if isinstance(v, ast.Call) and getattr(v.func, "id", None) == "list":
            return tuple(lazy_names(module))
        assert isinstance(v, (ast.List, ast.Tuple)), f"{module}: __all__ is not a literal"
        out = []
        for e in v.elts:
            if isinstance(e, ast.Starred):
                out += list(lazy_names(module))
            else:
                out.append(e.value)
        return tuple(out)
    return None


def book_imports(path: Path) -> set[tuple[str, str | None]]:
    """What a book module takes from the engine: (module, None) for a module, (module, name) for
    a name imported from a module (`from evorobo.x import name`, name not a module)."""
    tree = ast.parse(path.read_text(), str(path))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update((a.name, None) for a in node.names
                         if a.name == "evorobo" or a.name.startswith("evorobo."))
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module and (
                node.module == "evorobo" or node.module.startswith("evorobo.")):
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                found.add((sub, None) if sub in modules() else (node.module, a.name))
        elif (isinstance(node, ast.Call) and node.args
              and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)
              and node.args[0].value.startswith("evorobo.")
              and getattr(node.func, "attr", getattr(node.func, "id", None)) == "import_module"):
            found.add((node.args[0].value, None))
    return found


def not_public(module: str, name: str | None) -> str | None:
    """Why `module` (and `name` from it) is not a public name of the engine, or None."""
    if module not in modules():
        return "not a module of evorobo"
    if any(part.startswith("_") for part in module.split(".")):
        return "a private module"
    if name is None:
        return None
    if name.startswith("_"):
        return "a private name"
    listed = declared_all(module)
    if listed is not None and name not in listed:
        return f"not in {module}.__all__"
    return None


def private_book_imports() -> set[tuple[str, str]]:
    out = set()
    for book, path in book_modules().items():
        for module, name in book_imports(path):
            why = not_public(module, name)
            if why is not None:
                out.add((book, f"{module}{'' if name is None else ':' + name} ({why})"))
    return out


def test_the_engine_never_imports_the_book():
    bad = sorted((m, d) for m in modules() for d in raw_imports(m)
                 if d == BOOK or d.startswith(BOOK + "."))
    assert bad == []
    # nor names a module of it in a string it could import by (an AREAS list, an entry point)
    import re

    dotted = re.compile(rf"{BOOK}(\.\w+)*(:\w+)?")
    named = sorted((m, node.value) for m, (path, _) in modules().items()
                   for node in ast.walk(ast.parse(path.read_text()))
                   if isinstance(node, ast.Constant) and isinstance(node.value, str)
                   and dotted.fullmatch(node.value))
    assert named == []


def test_the_book_imports_only_public_names():
    assert len(book_modules()) > 50
    found = private_book_imports()
    new = sorted(found - KNOWN_PRIVATE)
    assert new == [], f"the book imports the engine's non-public names: {new}"
    gone = sorted(KNOWN_PRIVATE - found)
    assert gone == [], f"these imports are gone: remove them from KNOWN_PRIVATE: {gone}"
    assert KNOWN_PRIVATE == set()


def test_a_private_import_from_the_book_is_seen(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text("import importlib\nfrom evorobo._lazy import lazy\n"
                     "from evorobo.bench.deap_ant import _secret, DEAP_NAME\n"
                     "from evorobo.studies.driver import Recipe, not_listed\n"
                     "from evorobo.stats import rates\n\n\n"
                     "def f():\n    importlib.import_module('evorobo.tasks._hidden')\n")
    got = {(m, n): not_public(m, n) for m, n in book_imports(probe)}
    assert got == {("evorobo._lazy", "lazy"): "a private module",
                   ("evorobo.bench.deap_ant", "_secret"): "a private name",
                   ("evorobo.bench.deap_ant", "DEAP_NAME"): None,
                   ("evorobo.studies.driver", "Recipe"): None,
                   ("evorobo.studies.driver", "not_listed"):
                       "not in evorobo.studies.driver.__all__",
                   ("evorobo.stats.rates", None): None,
                   ("evorobo.tasks._hidden", None): "not a module of evorobo"}

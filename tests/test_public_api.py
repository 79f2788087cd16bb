"""The public faces: every package's `__all__` resolves and is its lazy names, which static tools
see imported under `if TYPE_CHECKING:`, `import evorobo` stays light, and every `evorobo.` name
the docs show exists, with the signature the docs give it."""

import ast
import importlib
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [*sorted((ROOT / "docs").glob("*.md")), ROOT / "README.md"]
PACKAGES = ["evorobo", "evorobo.genomes", "evorobo.evolve", "evorobo.tasks", "evorobo.runs",
            "evorobo.stats", "evorobo.report", "evorobo.studies", "evorobo.loggers",
            "evorobo.evolve.strategies"]
# The engine's faces: static tools see their names (`__all__` and `if TYPE_CHECKING:` imports).
ENGINE_FACES = [p for p in PACKAGES if p != "evorobo.studies"]
FENCE = re.compile(r"^```.*?^```", re.S | re.M)


@pytest.mark.parametrize("package", PACKAGES)
def test_every_public_name_resolves(package):
    mod = importlib.import_module(package)
    assert mod.__all__ and len(set(mod.__all__)) == len(mod.__all__)
    for name in mod.__all__:
        assert getattr(mod, name) is not None, f"{package}.{name}"
        assert name in dir(mod)
    with pytest.raises(AttributeError):
        mod.no_such_name_xyz  # noqa: B018


@pytest.mark.parametrize("package", PACKAGES)
def test_all_is_the_lazy_names(package):
    mod = importlib.import_module(package)
    extra = ["__version__"] if package == "evorobo" else []
    assert mod.__all__ == [*extra, *mod._NAMES]


def face_tree(package: str) -> ast.Module:
    return ast.parse((ROOT / "src" / package.replace(".", "/") / "__init__.py").read_text())


@pytest.mark.parametrize("package", ENGINE_FACES)
def test_static_tools_see_the_names(package):
    # `__all__` a literal list, and the names imported under `if TYPE_CHECKING:`, each from the
    # module `_NAMES` says; the lazy `__getattr__` only in its `else:` (at run time), so that a
    # type checker does not take every attribute of the package for one that exists
    mod = importlib.import_module(package)
    tree = face_tree(package)
    (alls,) = [n.value for n in tree.body if isinstance(n, ast.Assign)
               and any(getattr(t, "id", None) == "__all__" for t in n.targets)]
    assert ast.literal_eval(alls) == mod.__all__
    (block,) = [n for n in tree.body if isinstance(n, ast.If)
                and getattr(n.test, "id", None) == "TYPE_CHECKING"]
    seen = {}
    for node in block.body:
        assert isinstance(node, ast.ImportFrom) and node.level == 0, ast.unparse(node)
        for a in node.names:
            seen[a.asname or a.name] = (node.module, a.name)
    want = {}
    for name, where in mod._NAMES.items():
        module, _, attr = where.partition(":")
        if not attr and module == f"{package}.{name}":  # a submodule
            want[name] = (package, name)
        else:
            want[name] = (module, attr or name)
    assert seen == want
    lazy_line = "__getattr__, __dir__ = lazy(__name__, _NAMES)"
    assert [ast.unparse(n) for n in block.orelse] == [lazy_line]
    assert not any(isinstance(n, ast.FunctionDef) and n.name == "__getattr__" for n in tree.body)
    assert "TYPE_CHECKING" in vars(mod) and mod.TYPE_CHECKING is False


def test_the_package_is_typed():
    # PEP 561: the marker that tells type checkers to read evorobo's own annotations
    assert (ROOT / "src" / "evorobo" / "py.typed").is_file()


def test_import_evorobo_is_light():
    # typing too: the faces' `TYPE_CHECKING` is a constant, not typing's (no import at start-up)
    heavy = "('numpy', 'numba', 'evorobo.runs.batch', 'typing')"
    code = (f"import sys, evorobo; evorobo.__all__; "
            f"print(sorted(m for m in {heavy} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def resolve(dotted: str):
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ModuleNotFoundError:
            continue
        for p in parts[cut:]:
            obj = getattr(obj, p)
        return obj
    raise ImportError(dotted)


SIGNATURE_DOCS = ("architecture.md", "tutorial.md")  # their `evorobo.x.f(args)` are checked
IDENT = re.compile(r"\s*(\*{0,2}[A-Za-z_]\w*)\s*(:.*|=.*)?", re.S)


def split_args(text: str) -> list[str] | None:
    """Parameter names of a documented signature (`f(a, b: int, c=1)`); None for a call with
    example values (`f({"add": np.add}, inputs=["x"])`): then only its keywords are names."""
    out, depth, cur = [], 0, ""
    for ch in text:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    out.append(cur)
    names = []
    for a in out:
        if a.strip() in ("", "...", "*"):
            continue
        m = IDENT.fullmatch(a)
        if m is None:
            names.append(None)  # an example value
        else:
            names.append(m.group(1) + ("=" if (m.group(2) or "").startswith("=") else ""))
    return names


def doc_spans():
    """(file, dotted name, documented argument names or None) for every `evorobo.` span."""
    for f in DOCS:
        text = FENCE.sub("", f.read_text())
        for m in re.finditer(r"`([^`]+)`", text):
            span = " ".join(m.group(1).split())
            for mm in re.finditer(r"(?<![\w./-])(evorobo(?:\.\w+)+)(\((.*?)\))?", span):
                if re.search(r"\.[A-Z]\.|\.module\.name", mm.group(1)):
                    continue  # placeholders: evorobo.tasks.K.task, evorobo.module.name
                yield f.name, mm.group(1), (split_args(mm.group(3)) if mm.group(2) else None)


SPANS = sorted(set((f, n, tuple(a) if a is not None else None) for f, n, a in doc_spans()),
               key=lambda s: (s[0], s[1], s[2] or ()))


def test_the_docs_show_the_api():
    names = {n for _, n, _ in SPANS}
    assert {"evorobo.evolve.loop.init", "evorobo.function_task",
            "evorobo.tasks.registry.load_task"} <= names
    assert sum(a is not None for *_, a in SPANS) >= 10


@pytest.mark.parametrize("where, name, args", SPANS, ids=[f"{f}:{n}" for f, n, _ in SPANS])
def test_doc_name_exists_with_its_signature(where, name, args):
    obj = resolve(name)
    if args is None or not callable(obj) or where not in SIGNATURE_DOCS:
        return
    params = list(inspect.signature(obj).parameters)
    if params and params[0] == "self":
        params = params[1:]
    keywords = [a[:-1] for a in args if a and a.endswith("=")]
    assert set(keywords) <= set(params), f"{where}: `{name}` has no {set(keywords) - set(params)}"
    positional = [a for a in args if not (a and a.endswith("="))]
    if None in positional:  # a call with example values: its keywords are checked
        return
    assert params[:len(positional)] == positional, f"{where}: `{name}({', '.join(positional)})` " \
        f"vs the code's {params}"


def test_tutorial_code_imports():
    text = (ROOT / "docs" / "tutorial.md").read_text()
    lines = [ln.strip() for block in FENCE.findall(text) for ln in block.splitlines()
             if re.match(r"\s*(from evorobo[\w.]* import|import evorobo)", ln)]
    assert lines
    for ln in lines:
        exec(ln, {})


def test_a_renamed_public_module_is_a_deprecated_alias():
    # evorobo.studies.pages (shown in the API reference before it was renamed for what it holds)
    # still gives build_report, with a DeprecationWarning naming the new place
    sys.modules.pop("evorobo.studies.pages", None)
    with pytest.warns(DeprecationWarning, match="evorobo.studies.report_site"):
        old = importlib.import_module("evorobo.studies.pages")
    import evorobo

    assert old.build_report is evorobo.build_report

"""What reproduces a run: the software and machine that created or resumed an experiment.

`collect()` returns a JSON-able dict: the evorobo version and the git commit of the installed
package (or "not a git checkout"; "+dirty" when the checkout has uncommitted changes), the
versions of Python and the key libraries, the platform, the host and the command line. The store
records it once per command that creates or resumes an experiment.

A user's own code is part of what reproduces a run: `code_hashes(items)` takes (role, module or
callable) pairs and returns, per role, the module, its file and the sha256 of its source (the
whole package's .py files when the module is in a package), and the distribution name and
version when it comes from an installed package (an entry point's, say). `task_code(config)`
gives those of the config's task (`task.kind`); user operators can be added to the same list.
`code_changes(old, new)` says in words what differs; the store refuses to resume an experiment
whose code changed unless told to (`run --allow-changed-code`), and records that it was told.
Code that is part of evorobo itself is covered by its version and git commit, not hashed.

Beside the roles, a record of user code holds `imports` (every module of the user's own that
the roles' modules import, directly or not: `evorobo.runs.imports`, each hashed as a role is),
and, when the task declares them, `data_files` (sha256 and size of each file the task reads:
its `DATA_FILES`) and `environment` (the value of each environment variable its fitness reads:
its `ENVIRONMENT`). A record without `imports` (written before they were recorded) is compared
by its roles alone.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import inspect
import os
import platform
import shlex
import socket
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from evorobo import __version__

if TYPE_CHECKING:
    from collections.abc import Iterable
    from types import ModuleType

LIBRARIES = ("numpy", "numba", "scipy", "pandas", "mujoco")
_COMMAND: list[str] | None = None  # set by the CLI: the evorobo command being run


def set_command(argv: list[str]) -> None:
    """Remember the command line this process runs, for the provenance it records."""
    global _COMMAND
    _COMMAND = list(argv)


@functools.cache
def git_commit() -> str:
    """The commit of the checkout evorobo is imported from, or "not a git checkout"."""
    here = Path(__file__).resolve().parent
    try:
        top = subprocess.run(["git", "-C", str(here), "rev-parse", "--show-toplevel"],
                             capture_output=True, text=True, timeout=5)
        if top.returncode != 0 or not (Path(top.stdout.strip()) / "src" / "evorobo").is_dir():
            return "not a git checkout"
        head = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"],
                              capture_output=True, text=True, timeout=5)
        if head.returncode != 0:
            return "not a git checkout"
        root = top.stdout.strip()
        dirty = subprocess.run(["git", "-C", root, "status", "--porcelain", "--", "src"],
                               capture_output=True, text=True, timeout=10)
        return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "not a git checkout"


def _version(name: str) -> str | None:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return None


def collect(argv: list[str] | None = None) -> dict:
    """What reproduces a run: evorobo's version and git commit, Python, the libraries' versions,
    the platform and the command."""
    return {
        "evorobo": __version__,
        "git_commit": git_commit(),
        "python": platform.python_version(),
        **{lib: _version(lib) for lib in LIBRARIES},
        "platform": platform.platform(),
        "machine": platform.machine(),
        "host": socket.gethostname(),
        "command": shlex.join(argv if argv is not None else (_COMMAND or sys.argv)),
    }


def same_software(a: dict | None, b: dict | None) -> bool:
    """False only when both provenances are known and name another evorobo version or commit."""
    keys = ("evorobo", "git_commit")
    return a is None or b is None or all(a.get(k) == b.get(k) for k in keys)


def describe(p: dict) -> str:
    """A provenance as `evorobo VERSION (COMMIT)` for a message."""
    commit = p.get("git_commit", "?")
    short = commit if commit.startswith("not") else commit[:12]
    return f"evorobo {p.get('evorobo', '?')} ({short})"


# -- a user's own code -----------------------------------------------------------------------
MAX_FILES = 2000  # a package bigger than this is hashed by its module alone (and says so)
MAX_BYTES = 50 << 20


def _module_of(obj):
    if inspect.ismodule(obj):
        return obj
    mod = inspect.getmodule(obj)
    if mod is None and not callable(obj):
        mod = inspect.getmodule(type(obj))
    return mod


_DISTRIBUTIONS: dict[tuple, dict] = {}


def _packages_distributions() -> dict:
    """importlib.metadata.packages_distributions(), read once per `sys.path` (it scans every
    installed distribution's file list: seconds with a few hundred installed)."""
    key = tuple(sys.path)
    if key not in _DISTRIBUTIONS:
        _DISTRIBUTIONS.clear()
        _DISTRIBUTIONS[key] = importlib.metadata.packages_distributions()
    return _DISTRIBUTIONS[key]


def _distribution(top: str) -> tuple[str | None, str | None]:
    try:
        names = _packages_distributions().get(top) or []
    except Exception:  # a broken installed package's metadata
        names = []
    for name in names:
        try:
            return name, importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            continue
    return None, None


def _package_files(root: Path, file: Path) -> tuple[list[Path], Path, bool]:
    files = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith(".")
                             and d != "__pycache__")
        files += [Path(dirpath) / f for f in sorted(filenames) if f.endswith(".py")]
        if len(files) > MAX_FILES:
            return [file], file.parent, True
    return files, root, False


def _source_files(mod) -> tuple[list[Path], Path | None, bool]:
    """The .py files whose text defines `mod`: its package's (the top-level package holding
    it), or its own file; the root they are named from; whether the package was too big."""
    file = getattr(mod, "__file__", None)
    if not file:
        return [], None, False
    file = Path(file).resolve()
    top = mod.__name__.split(".")[0]
    top_mod = sys.modules.get(top)
    top_file = getattr(top_mod, "__file__", None)
    if top != mod.__name__ and top_file and Path(top_file).name == "__init__.py":
        return _package_files(Path(top_file).resolve().parent, file)
    return [file], file.parent, False


def _file_unit(file: Path) -> tuple[list[Path], Path, bool]:
    """`_source_files` of a module known by its file: the top-level package above it (folders
    with an __init__.py), else the file alone."""
    top, folder = None, file.parent
    while (folder / "__init__.py").is_file():
        top, folder = folder, folder.parent
    if top is not None:
        return _package_files(top, file)
    return [file], file.parent, False


def _digest(files: list[Path], root: Path) -> tuple[str, bool]:
    """sha256 of the files (each named from `root`), and whether MAX_BYTES cut it short."""
    digest = hashlib.sha256()
    size = 0
    for f in files:
        try:
            data = f.read_bytes()
        except OSError:
            continue
        size += len(data)
        if size > MAX_BYTES:
            return digest.hexdigest(), True
        digest.update(str(f.relative_to(root)).encode() + b"\0" + data + b"\0")
    return digest.hexdigest(), False


def code_hashes(items: Iterable[tuple[str, object]]) -> dict:
    """{role: what identifies the code} for (role, module or callable) pairs (see the module's
    docstring). A role whose code is part of evorobo records only its module name."""
    out = {}
    for role, obj in items:
        mod = _module_of(obj)
        if mod is None:
            out[role] = {"module": None}
            continue
        name = mod.__name__
        if name == "evorobo" or name.startswith("evorobo."):
            out[role] = {"module": name, "part_of": "evorobo"}
            continue
        rec: dict = {"module": name}
        files, root, capped = _source_files(mod)
        if files:
            sha, cut = _digest(files, root)
            capped |= cut
            rec.update({"file": str(Path(mod.__file__).resolve()), "files": len(files),
                        "sha256": sha})
            if capped:
                rec["note"] = "package too large to hash whole: its module hashed alone"
        dist, version = _distribution(name.split(".")[0])
        if dist is not None:
            rec.update({"distribution": dist, "version": version})
        out[role] = rec
    return out


EXTRA = ("imports", "data_files", "environment")  # a code record's keys that are not roles


def task_code(config: dict, scorer: ModuleType | None = None) -> dict:
    """What identifies the user's code a resolved config runs: `code_hashes` of the task's
    module, of the fitness function of a `function_task` when it lives elsewhere, of the
    `evolution.crossover_op` / `mutation_op` functions and of `scorer` (a module: the script
    that scores an AskTell experiment), then `imports`, `data_files` and `environment` (see
    the module docstring) when any of them is the user's own."""
    from evorobo.tasks.registry import load_task, task_source

    kind = config["task"]["kind"]
    task = load_task(kind)
    items = [("task", task_source(kind, task))]
    fitness = getattr(task, "fitness", None)
    if callable(fitness) and _module_of(fitness) is not _module_of(items[0][1]):
        items.append(("fitness", fitness))
    if not inspect.ismodule(task) and _module_of(type(task)) not in (
            _module_of(items[0][1]), None) and not type(task).__module__.startswith("evorobo"):
        items.append(("task_class", type(task)))
    evo = config.get("evolution") or {}
    for key in ("crossover_op", "mutation_op"):
        if evo.get(key):
            from evorobo.evolve import operators

            items.append((key, operators.check(key, evo[key])))
    from evorobo.runs.imports import is_user_file

    if scorer is not None and is_user_file(getattr(scorer, "__file__", None)):
        items.append(("scorer", scorer))
    out = code_hashes(items)
    if all(rec.get("part_of") == "evorobo" or not rec.get("sha256") for rec in out.values()):
        return out  # nothing of the user's own: named, as before
    out["imports"] = _imports([_module_of(obj) for _, obj in items], out)
    data, env = _declared(task, config, items[0][1])
    if data:
        out["data_files"] = data
    if env:
        out["environment"] = env
    return out


def _imports(modules, roles: dict) -> dict:
    from evorobo.runs.imports import user_imports

    hashed = {Path(r["file"]).resolve() for r in roles.values() if r.get("file")}
    roots = set()
    for m in modules:
        files, root, _ = _source_files(m) if m is not None else ([], None, False)
        if len(files) > 1 and root is not None:
            roots.add(root)  # a package hashed whole by its role
    out = {}
    for name, file in user_imports([m for m in modules if m is not None]).items():
        files, root, capped = _file_unit(file)
        if file in hashed or (len(files) > 1 and root in roots):
            continue
        key = root.name if len(files) > 1 else name
        if key in out:
            continue
        sha, cut = _digest(files, root)
        out[key] = {"file": str(file), "files": len(files), "sha256": sha}
        if capped or cut:
            out[key]["note"] = "package too large to hash whole: its module hashed alone"
    return out


def _declared(task, config: dict, module) -> tuple[dict, dict]:
    """The task's `DATA_FILES` (hashed) and `ENVIRONMENT` (values); either may be a function
    of the `TaskConfig`. Relative paths are taken from the task module's folder."""
    from evorobo.errors import UserError

    found = []
    for attr in ("DATA_FILES", "ENVIRONMENT"):
        value = getattr(task, attr, None) or ()
        if callable(value):
            from evorobo.tasks.resolve import task_config

            value = value(task_config(config)[1]) or ()
        if isinstance(value, str | os.PathLike):
            value = [value]
        try:
            value = [os.fspath(v) for v in value]
        except TypeError:
            raise UserError(f"task.kind: {config['task']['kind']!r}: {attr} must list "
                            f"{'paths' if attr == 'DATA_FILES' else 'names'}") from None
        found.append(value)
    base = Path(getattr(module, "__file__", "") or ".").resolve().parent
    data = {p: _data_digest(base / p) for p in found[0]}
    env = {name: os.environ.get(name) for name in found[1]}
    return data, env


MAX_DATA_BYTES = 4 << 30  # a declared file or folder hashed up to this size (and says so)


def _data_digest(path: Path) -> dict:
    """sha256 and size of a file, or of the files of a folder (named, in order)."""
    if not path.exists():
        return {"missing": True}
    files = [path] if path.is_file() else sorted(
        Path(d) / f for d, _, fs in os.walk(path) for f in fs)
    digest, size = hashlib.sha256(), 0
    for f in files:
        digest.update(str(f.relative_to(path) if f != path else f.name).encode() + b"\0")
        try:
            with open(f, "rb") as fh:
                while size <= MAX_DATA_BYTES and (block := fh.read(1 << 20)):
                    size += len(block)
                    digest.update(block)
        except OSError as exc:
            return {"unreadable": exc.strerror or str(exc)}
    rec = {"sha256": digest.hexdigest(), "bytes": size, "files": len(files)}
    if size > MAX_DATA_BYTES:
        rec["note"] = f"hashed its first {MAX_DATA_BYTES} bytes"
    return rec


def _what(role: str, rec: dict) -> str:
    where = rec.get("file") or rec.get("module") or "?"
    return f"{role} code {rec.get('module')} ({where})"


def code_changes(old: dict | None, new: dict | None) -> list[str]:
    """What differs between two `code_hashes` records, in words (empty: the same, or nothing
    recorded to compare with)."""
    if not old or not new:
        return []
    out = []
    full = "imports" in old  # an older record: its roles alone
    roles = (set(old) | set(new)) if full else set(old)
    for role in sorted(roles - set(EXTRA)):
        a, b = old.get(role), new.get(role)
        if a is None or b is None:
            out.append(f"{role} code {'added' if a is None else 'removed'}: "
                       f"{(b or a).get('module')}")
            continue
        if a.get("module") != b.get("module"):
            out.append(f"{role} module: stored {a.get('module')}, now {b.get('module')}")
        elif a.get("sha256") != b.get("sha256"):
            out.append(f"{_what(role, b)}: source sha256 {str(a.get('sha256'))[:12]} stored, "
                       f"now {str(b.get('sha256'))[:12]}")
        if (a.get("distribution"), a.get("version")) != (b.get("distribution"),
                                                         b.get("version")):
            out.append(f"{role} distribution: stored {a.get('distribution')} "
                       f"{a.get('version')}, now {b.get('distribution')} {b.get('version')}")
    if full:
        out += _extra_changes(old, new)
    return out


def _extra_changes(old: dict, new: dict) -> list[str]:
    out = []
    a, b = old.get("imports") or {}, new.get("imports") or {}
    for name in sorted(set(a) | set(b)):
        x, y = a.get(name), b.get(name)
        if x is None or y is None:
            out.append(f"imported module {name} {'added' if x is None else 'removed'} "
                       f"({(y or x).get('file')})")
        elif x.get("sha256") != y.get("sha256"):
            moved = "" if x.get("file") == y.get("file") else f", stored {x.get('file')}"
            out.append(f"imported module {name} ({y.get('file')}{moved}): source sha256 "
                       f"{str(x.get('sha256'))[:12]} stored, now {str(y.get('sha256'))[:12]}")
    a, b = old.get("data_files") or {}, new.get("data_files") or {}
    for path in sorted(set(a) | set(b)):
        if a.get(path) != b.get(path):
            x, y = a.get(path), b.get(path)
            what = ("declared" if x is None else "no longer declared" if y is None else
                    "missing now" if y.get("missing") else
                    f"sha256 {str(x.get('sha256'))[:12]} stored, now {str(y.get('sha256'))[:12]}")
            out.append(f"data file {path}: {what}")
    a, b = old.get("environment") or {}, new.get("environment") or {}
    for name in sorted(set(a) | set(b)):
        if name not in a or name not in b:
            out.append(f"environment variable {name} "
                       f"{'declared' if name not in a else 'no longer declared'}")
        elif a[name] != b[name]:
            show = [("unset" if v is None else repr(v[:40])) for v in (a[name], b[name])]
            out.append(f"environment variable {name}: stored {show[0]}, now {show[1]}")
    return out


def describe_code(code: dict | None) -> str:
    """One line for the report: each role's module, short hash and distribution."""
    if not code:
        return "not recorded"
    parts = []
    for role, rec in code.items():
        if role in EXTRA:
            if rec:
                n = len(rec)
                what = {"imports": "imported module", "data_files": "data file",
                        "environment": "environment variable"}[role]
                parts.append(f"{n} {what}{'s' if n != 1 else ''} "
                             f"({', '.join(sorted(rec)[:5])}{', ...' if n > 5 else ''})")
            continue
        if rec.get("part_of") == "evorobo":
            parts.append(f"{role}: {rec['module']} (part of evorobo)")
            continue
        text = f"{role}: {rec.get('module')}"
        if rec.get("sha256"):
            text += f" sha256 {rec['sha256'][:12]}"
        if rec.get("distribution"):
            text += f" ({rec['distribution']} {rec['version']})"
        parts.append(text)
    return "; ".join(parts)

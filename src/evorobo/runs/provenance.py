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

from evorobo import __version__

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


def _distribution(top: str) -> tuple[str | None, str | None]:
    try:
        names = importlib.metadata.packages_distributions().get(top) or []
    except Exception:  # a broken installed package's metadata
        names = []
    for name in names:
        try:
            return name, importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            continue
    return None, None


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
        root = Path(top_file).resolve().parent
        files = []
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = sorted(d for d in dirnames if not d.startswith(".")
                                 and d != "__pycache__")
            files += [Path(dirpath) / f for f in sorted(filenames) if f.endswith(".py")]
            if len(files) > MAX_FILES:
                return [file], file.parent, True
        return files, root, False
    return [file], file.parent, False


def code_hashes(items) -> dict:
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
            digest = hashlib.sha256()
            size = 0
            for f in files:
                try:
                    data = f.read_bytes()
                except OSError:
                    continue
                size += len(data)
                if size > MAX_BYTES:
                    capped = True
                    break
                digest.update(str(f.relative_to(root)).encode() + b"\0" + data + b"\0")
            rec.update({"file": str(Path(mod.__file__).resolve()), "files": len(files),
                        "sha256": digest.hexdigest()})
            if capped:
                rec["note"] = "package too large to hash whole: its module hashed alone"
        dist, version = _distribution(name.split(".")[0])
        if dist is not None:
            rec.update({"distribution": dist, "version": version})
        out[role] = rec
    return out


def task_code(config: dict) -> dict:
    """`code_hashes` of the task a resolved config names: its module, and the fitness function
    of a `function_task` when it lives elsewhere."""
    from evorobo.tasks.registry import load_task, task_source

    kind = config["task"]["kind"]
    task = load_task(kind)
    items = [("task", task_source(kind, task))]
    fitness = getattr(task, "fitness", None)
    if callable(fitness) and _module_of(fitness) is not _module_of(items[0][1]):
        items.append(("fitness", fitness))
    return code_hashes(items)


def _what(role: str, rec: dict) -> str:
    where = rec.get("file") or rec.get("module") or "?"
    return f"{role} code {rec.get('module')} ({where})"


def code_changes(old: dict | None, new: dict | None) -> list[str]:
    """What differs between two `code_hashes` records, in words (empty: the same, or nothing
    recorded to compare with)."""
    if not old or not new:
        return []
    out = []
    for role in sorted(set(old) | set(new)):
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
    return out


def describe_code(code: dict | None) -> str:
    """One line for the report: each role's module, short hash and distribution."""
    if not code:
        return "not recorded"
    parts = []
    for role, rec in code.items():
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

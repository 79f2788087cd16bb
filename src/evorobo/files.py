"""Writing a command's output file without ever destroying an input or leaving debris.

`write_output(path, write, key=...)` writes through a temporary file in the target's folder and
renames it into place, so a reader never sees half a file. What it refuses, with a one-line
`UserError` naming the option: a path that is (or links to) one of the command's inputs (the
database and its -wal/-shm/-journal files, compared as files: device and inode, through any
symbolic or hard link), a directory, a missing or non-folder parent, a name the file system
cannot hold (too long, a symbolic-link loop), an unwritable or full location, and binary data
bound for a terminal. A symbolic link is written through (its target is replaced, the link
stays); a character device or FIFO (``/dev/null``) is written directly, never replaced by a
regular file. ``-`` writes to standard output, and so do ``/dev/stdout``, ``/dev/stderr``,
``/dev/fd/N`` and ``/proc/self/fd/N``: they are written as the stream they name (appending where
the shell opened it with ``>>``), never replaced, so ``--out /dev/stdout >> log.csv`` appends.
`write_outputs` writes several files as one: all or none. `check_output_dir` checks a folder a
command will fill, `check_path` any path option, before any work starts.
"""

from __future__ import annotations

import errno
import os
import re
import stat
import sys
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

from evorobo.errors import UserError

COMPANIONS = ("-wal", "-shm", "-journal")
# Errors of the place written to, not of evorobo: one line wherever they are met.
OS_ERRORS = (errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.ELOOP,
             errno.ENAMETOOLONG)  # SQLite's files beside a database
_FD_PATHS = re.compile(r"/dev/fd/(\d+)|/proc/self/fd/(\d+)|/proc/thread-self/fd/(\d+)"
                       r"|/proc/(\d+)/fd/(\d+)")
_STD = {"/dev/stdin": 0, "/dev/stdout": 1, "/dev/stderr": 2}


def os_error_text(exc: OSError) -> str:
    """An OSError as a short reason for a one-line message (disk full, quota, read-only,
    permission, ...)."""
    if exc.errno == errno.ENOSPC:
        return "no space left on the device (disk full)"
    if exc.errno == errno.EDQUOT:
        return "disk quota exceeded"
    if exc.errno == errno.EROFS:
        return "read-only file system"
    if exc.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if exc.errno == errno.ELOOP:
        return "too many levels of symbolic links (a link loop)"
    if exc.errno == errno.ENAMETOOLONG:
        return "file name too long"
    return exc.strerror or str(exc)


def _short(path) -> str:
    from evorobo.display import shown

    s = shown(path)
    return s if len(s) <= 120 else f"{s[:60]}...{s[-40:]} ({len(s)} characters)"


def check_path(path: str | os.PathLike[str], key: str) -> None:
    """A path the file system can look up: no component too long, no symbolic-link loop on the
    way. Whether it exists is the caller's business (one line, exit 2, otherwise)."""
    try:
        os.stat(path)
    except FileNotFoundError:
        pass
    except OSError as exc:
        if exc.errno in (errno.ELOOP, errno.ENAMETOOLONG):
            raise UserError(f"{key}: {_short(path)}: {os_error_text(exc)}") from None
    except ValueError:  # an embedded NUL
        raise UserError(f"{key}: the path holds a NUL character") from None


def stream_fd(path: str | os.PathLike[str]) -> int | None:
    """The file descriptor that `path` names (``/dev/stdout`` 1, ``/dev/fd/N`` N, a link to
    one of those), or None for an ordinary path."""
    s = str(path)
    for _ in range(40):  # follow a chain of links by hand: /proc/self/fd/N must not resolve
        s = os.path.normpath(os.path.abspath(s))
        if s in _STD:
            return _STD[s]
        m = _FD_PATHS.fullmatch(s)
        if m:
            g = m.groups()
            if g[3] is not None:
                return int(g[4]) if int(g[3]) == os.getpid() else None
            return int(next(x for x in g[:3] if x is not None))
        try:
            head, tail = os.path.split(s)
            if not os.path.islink(s):
                # a link in a parent folder (e.g. a folder linked to /dev) is followed too
                real_head = os.path.realpath(head)
                if real_head == head:
                    return None
                s = os.path.join(real_head, tail)
                continue
            target = os.readlink(s)
        except (OSError, ValueError):
            return None
        s = os.path.join(os.path.dirname(s), target)
    return None


def _stat(p) -> os.stat_result | None:
    try:
        return os.stat(p)
    except (OSError, ValueError):
        return None


def same_file(a: Path, b: Path) -> bool:
    """True when `a` and `b` are the same file (through links), or resolve to the same path when
    one does not exist."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return Path(a).resolve() == Path(b).resolve()


def _identities(inputs: Iterable) -> dict[tuple[int, int], str]:
    """(device, inode) of every input file and of its SQLite companions, however named, each
    with what it is ("the database X", "the -wal file of the database X"): the companions of
    the input's own name, of its real name (SQLite names the -wal after the resolved path), and
    any `Y-wal`/`Y-shm`/`Y-journal` in the folders involved whose `Y` is the same file (a hard
    link of the database has companions of its own)."""
    found: dict[tuple[int, int], str] = {}
    for p in inputs:
        p = str(p)
        base = _stat(p)
        if base is None:
            continue
        what = f"the database {_short(p)}"
        names = {p, os.path.realpath(p)}
        for n in list(names):
            for suffix in ("", *COMPANIONS):
                st = _stat(n + suffix)
                if st is not None:
                    found.setdefault((st.st_dev, st.st_ino),
                                     f"the {suffix} file of {what}" if suffix else what)
        for folder in {os.path.dirname(os.path.abspath(n)) for n in names}:
            try:
                entries = os.listdir(folder)
            except OSError:
                continue
            for e in entries:
                for suffix in COMPANIONS:
                    if not e.endswith(suffix):
                        continue
                    st = _stat(os.path.join(folder, e[: -len(suffix)]))
                    if st is not None and (st.st_dev, st.st_ino) == (base.st_dev, base.st_ino):
                        cst = _stat(os.path.join(folder, e))
                        if cst is not None:
                            found.setdefault((cst.st_dev, cst.st_ino),
                                             f"the {suffix} file of {what}")
    return found


def _is_input(path: Path, inputs: list) -> str | None:
    """What writing `path` would destroy (an input or one of its companions), else None."""
    if not inputs:
        return None
    ids = _identities(inputs)
    keys = {}
    for inp in inputs:
        st = _stat(inp)
        if st is not None:
            keys[(st.st_dev, st.st_ino)] = str(inp)
    for cand in {str(path), os.path.realpath(path)}:
        st = _stat(cand)
        if st is not None and (st.st_dev, st.st_ino) in ids:
            return ids[(st.st_dev, st.st_ino)]
        for suffix in ("", *COMPANIONS):  # also a companion that does not exist yet
            if not cand.endswith(suffix):
                continue
            base = cand[: len(cand) - len(suffix)]
            bst = _stat(base) if suffix else None
            owner = keys.get((bst.st_dev, bst.st_ino)) if bst is not None else None
            if owner is None:
                owner = next((str(i) for i in inputs if os.path.abspath(base) in (
                    os.path.abspath(str(i)), os.path.realpath(str(i)))), None)
            if owner is not None:
                what = f"the database {_short(owner)}"
                return f"the {suffix} file of {what}" if suffix else what
    return None


def _missing_parent(key: str, path, parent: Path) -> UserError:
    return UserError(f"{key}: {_short(path)}: the folder {_short(parent)} does not exist "
                     f"(create it first, e.g. mkdir -p {_short(parent)})")


def check_db_folder(path: str | os.PathLike[str], create: bool, key: str = "--db") -> None:
    """The folder of a database must exist: a typo in --db must not make folders. The one
    exception is `results/` in the current folder, the documented home of databases (and of
    the default one), which a command that creates the database makes when missing."""
    path = Path(path)
    if path.exists() or path.parent.is_dir():
        return
    parent = path.parent
    probe = parent
    while not probe.exists() and probe.parent != probe:
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise UserError(f"{key}: {_short(path)}: {_short(probe)} is not a directory")
    try:
        standard = Path(os.path.abspath(parent)) == Path.cwd() / "results"
    except OSError:
        standard = False
    if create and standard:
        return
    hint = f" (create it first, e.g. mkdir -p {_short(parent)})" if create else ""
    raise UserError(f"{key}: {_short(path)}: no such database, and its folder {_short(parent)} "
                    f"does not exist{hint}")


def check_output(path: str | os.PathLike[str], key: str = "--out",
                 inputs: Iterable = ()) -> Path:
    """The real file to write for `path` (a link resolved), or a one-line error."""
    inputs = list(inputs)
    check_path(path, key)
    path = Path(path)
    if stream_fd(path) is not None:
        return path
    hit = _is_input(path, inputs)
    if hit is not None:
        raise UserError(f"{key}: {_short(path)} is {hit}, an input of this command; refusing "
                        "to overwrite it")
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    if target.is_dir():
        raise UserError(f"{key}: {_short(path)} is a directory")
    parent = target.parent
    try:
        parent_st = os.stat(parent)
    except FileNotFoundError:
        probe = parent
        while not probe.exists() and probe.parent != probe:
            probe = probe.parent
        if probe.exists() and not probe.is_dir():
            raise UserError(f"{key}: {_short(path)}: {_short(probe)} is not a directory") from None
        raise _missing_parent(key, path, parent) from None
    except NotADirectoryError:
        raise UserError(f"{key}: {_short(path)}: a parent is not a directory") from None
    except OSError as exc:
        raise UserError(f"{key}: {_short(path)}: {os_error_text(exc)}") from None
    if not stat.S_ISDIR(parent_st.st_mode):
        raise UserError(f"{key}: {_short(path)}: {_short(parent)} is not a directory")
    return target


def _refuse_tty(fd: int, key: str, path, binary: bool) -> None:
    if binary and os.isatty(fd):
        raise UserError(f"{key}: {_short(path)} is a terminal: refusing to write binary data to "
                        "it (redirect it to a file, e.g. > out.parquet, or give a file name)")


def check_binary_target(path: str | os.PathLike[str], key: str = "--out") -> None:
    """Refuse at once binary output bound for a terminal (``-`` or ``/dev/stdout`` on a tty);
    a terminal device named by its path is refused when it is opened."""
    fd = 1 if str(path) == "-" else stream_fd(path)
    if fd is not None:
        try:
            tty = os.isatty(fd)
        except OSError:
            return
        if tty:
            _refuse_tty(fd, key, "standard output" if str(path) == "-" else path, True)


def _write_fd(fd: int, write: Callable, key: str, path, binary: bool) -> None:
    """Write into an open descriptor (``-``, ``/dev/stdout``, ``/dev/fd/N``) at its current
    position (end of file for ``>>``), never reopening or replacing what it points to."""
    for s in (sys.stdout, sys.stderr):
        try:
            s.flush()
        except (OSError, ValueError):
            pass
    try:
        dup = os.dup(fd)
    except OSError:
        raise UserError(f"{key}: {_short(path)}: file descriptor {fd} is not open") from None
    try:
        _refuse_tty(dup, key, path, binary)
        mode = "wb" if binary else "w"
        with os.fdopen(dup, mode, **({} if binary else {"encoding": "utf-8"})) as f:
            dup = -1
            write(f)
            f.flush()
    except OSError as exc:
        if exc.errno == errno.EPIPE:
            raise BrokenPipeError from None
        raise UserError(f"{key}: {_short(path)}: {os_error_text(exc)}") from None
    finally:
        if dup >= 0:
            os.close(dup)


def write_output(path: str | os.PathLike[str], write: Callable, key: str = "--out",
                 inputs: Iterable = (),
                 binary: bool = False) -> None:
    """Call ``write(f)`` with a file object open on a temporary file beside `path`, then move
    it into place. See the module's docstring for what is refused."""
    if str(path) == "-":
        stream = sys.stdout.buffer if binary else sys.stdout
        if binary and stream.isatty():
            _refuse_tty(1, key, "standard output", binary)
        write(stream)
        stream.flush()
        return
    inputs = list(inputs)
    target = check_output(path, key, inputs)
    fd = stream_fd(target)
    if fd is not None:
        _write_fd(fd, write, key, path, binary)
        return
    mode = "wb" if binary else "w"
    try:
        st = os.stat(target)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise UserError(f"{key}: {_short(path)}: {os_error_text(exc)}") from None
    if st is not None and (stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode)):
        try:  # a device or pipe: write into it, never replace the node
            with open(target, mode) as f:
                _refuse_tty(f.fileno(), key, path, binary)
                write(f)
        except OSError as exc:
            raise UserError(f"{key}: {_short(path)}: {os_error_text(exc)}") from None
        return
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise UserError(f"{key}: {_short(path)} is not a regular file")
    tmp = _temp_beside(target, key, path)
    try:
        with os.fdopen(os.open(tmp, os.O_WRONLY), mode) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        _publish(tmp, target, st)
    except OSError as exc:
        raise UserError(f"{key}: {_short(path)}: {os_error_text(exc)}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _temp_beside(target: Path, key: str, path) -> str:
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name[:200]}.",
                                   suffix=".tmp")
    except OSError as exc:
        raise UserError(f"{key}: {_short(path)}: {os_error_text(exc)}") from None
    os.close(fd)
    return tmp


def _publish(tmp: str, target: Path, st) -> None:
    if st is not None:
        os.chmod(tmp, stat.S_IMODE(st.st_mode))
    else:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, target)


def write_outputs(items: Iterable[tuple], key: str = "--out", inputs: Iterable = ()) -> None:
    """Several files as one (`items`: (path, write, binary)): each is written to a temporary
    file beside its target first, and only when every one is complete are they moved into
    place, so a failure (a full disk, a bad path) leaves none of them behind."""
    inputs = list(inputs)
    plan = []
    for path, write, binary in items:
        target = check_output(path, key, inputs)
        if stream_fd(target) is not None or (target.exists() and not target.is_file()):
            raise UserError(f"{key}: {_short(path)} is not a regular file")
        plan.append((path, target, write, binary))
    temps: list[str] = []
    try:
        for path, target, write, binary in plan:
            tmp = _temp_beside(target, key, path)
            temps.append(tmp)
            try:
                with os.fdopen(os.open(tmp, os.O_WRONLY), "wb" if binary else "w") as f:
                    write(f)
                    f.flush()
                    os.fsync(f.fileno())
            except OSError as exc:
                raise UserError(f"{key}: {_short(path)}: {os_error_text(exc)}") from None
        for (path, target, _, _), tmp in zip(plan, temps):
            try:
                _publish(tmp, target, _stat(target))
            except OSError as exc:
                raise UserError(f"{key}: {_short(path)}: {os_error_text(exc)}") from None
    finally:
        for tmp in temps:
            if os.path.exists(tmp):
                os.unlink(tmp)


def write_texts(texts: dict, key: str = "--out", inputs: Iterable = ()) -> None:
    """`write_outputs` for text files: {path: text}."""
    write_outputs([(p, (lambda f, t=t: f.write(t)), False) for p, t in texts.items()], key,
                  inputs)


def check_output_dir(path: str | os.PathLike[str], key: str = "--out") -> Path:
    """A folder a command will write files into: refused at once (before minutes of work) when
    it is a file, sits under a file, is a stream, or cannot be looked up or written. A missing
    folder (and missing folders above it) is created when the command writes (`ensure_dir`);
    each file written into it goes through `write_output(s)`, which guards the inputs."""
    check_path(path, key)
    path = Path(path)
    if stream_fd(path) is not None:
        raise UserError(f"{key}: {_short(path)} is a stream, not a folder")
    if path.exists() and not path.is_dir():
        raise UserError(f"{key}: {_short(path)} exists and is not a folder")
    probe = path
    while not probe.exists() and not probe.is_symlink():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.is_symlink() and not probe.exists():
        raise UserError(f"{key}: {_short(path)}: {_short(probe)} is a broken symbolic link")
    if not probe.is_dir():
        raise UserError(f"{key}: {_short(path)}: {_short(probe)} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise UserError(f"{key}: {_short(path)}: {_short(probe)} is not writable (permission "
                        "denied or read-only file system)")
    return path


def ensure_dir(path: str | os.PathLike[str], key: str = "--out") -> Path:
    """Create the output folder (and the missing ones above it), one line on failure."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise UserError(f"{key}: {_short(path)} exists and is not a folder") from None
    except OSError as exc:
        raise UserError(f"{key}: {_short(path)}: cannot create the folder "
                        f"({os_error_text(exc)})") from None
    return path

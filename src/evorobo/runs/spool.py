"""The process pool's spool folder: where segment arguments and results travel between the
runner and its workers (see `evorobo.runs.executors.SpooledPool`).

Each runner makes one, `evorobo-spool-HOST-PID-START-XXXXXXXX` in the temporary folder
(`$TMPDIR`, else /tmp), and removes it when the command ends. A runner killed with SIGKILL
cannot; its folder (a few hundred KB of transient messages, never results) is removed by the
next command that starts an executor, once the process that made it is gone (the same test as
for a dead claim holder: host, pid and process start time). Folders of older evorobo versions,
without an owner in their name, are removed when untouched for a day. Only folders of the
current user are ever touched.
"""

from __future__ import annotations

import os
import shutil
import socket
import tempfile
import time

from evorobo.runs.holders import holder_dead, proc_start

PREFIX = "evorobo-spool-"
LEGACY_AGE_S = 24 * 3600


def _host() -> str:
    return socket.gethostname().replace(os.sep, "_")


def make() -> str:
    """A new private spool folder for this process (stale ones are removed first)."""
    clean_stale()
    pid = os.getpid()
    return tempfile.mkdtemp(prefix=f"{PREFIX}{_host()}-{pid}-{proc_start(pid)}-")


def owner(name: str) -> str | None:
    """The claim-holder form (host:pid:start:token) of a spool folder's name, or None."""
    if not name.startswith(PREFIX):
        return None
    try:
        host, pid, start, _ = name[len(PREFIX):].rsplit("-", 3)
        int(pid)
    except ValueError:
        return None
    return f"{host}:{pid}:{start}:x"


def clean_stale(folder: str | None = None) -> list[str]:
    """Remove the spool folders in `folder` (the temporary folder) whose process is gone;
    returns their paths."""
    folder = folder or tempfile.gettempdir()
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for e in entries:
        if not e.name.startswith(PREFIX):
            continue
        try:
            if not e.is_dir(follow_symlinks=False):
                continue
            st = e.stat(follow_symlinks=False)
        except OSError:
            continue
        if st.st_uid != os.getuid():
            continue
        holder = owner(e.name)
        if holder is not None:
            host = holder.split(":", 1)[0]
            stale = host == _host() and _dead(holder)
        else:
            stale = time.time() - st.st_mtime > LEGACY_AGE_S
        if stale:
            shutil.rmtree(e.path, ignore_errors=True)
            removed.append(e.path)
    return removed


def _dead(holder: str) -> bool:
    host, pid, start, token = holder.split(":")
    return holder_dead(f"{socket.gethostname()}:{pid}:{start}:{token}")

"""Who holds a claim on a run: host, pid, process start time and a token, and whether that
holder is a process of this host that has died."""

from __future__ import annotations

import os
import socket


def proc_start(pid: int) -> str:
    """Start time of a process (Linux /proc), so that a reused pid is not taken for the holder."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
        return fields[19].decode()
    except (OSError, IndexError):
        return "?"


def holder_id() -> str:
    """Identify this process as a claim holder: host, pid, process start time, random token."""
    pid = os.getpid()
    return f"{socket.gethostname()}:{pid}:{proc_start(pid)}:{os.urandom(4).hex()}"


def holder_dead(holder: str) -> bool:
    """True when the holder is a process on this host that no longer exists. Holders on other
    hosts are never judged dead here: their lease has to expire."""
    try:
        host, pid, start, _ = holder.rsplit(":", 3)
        pid = int(pid)
    except ValueError:
        return False
    if host != socket.gethostname():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return start != "?" and proc_start(pid) not in (start, "?")

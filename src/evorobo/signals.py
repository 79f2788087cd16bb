"""Ctrl-C (SIGINT) and SIGTERM: "interrupted", exit status 130 (143 for SIGTERM), from the
first instruction of the `evorobo` command, with everything cleaned up on the way out.

- `evorobo.start.main`, the command's entry point, sets its own handlers as its first
  instruction: until the command is ready to clean up, a signal ends it at once (nothing has
  been written yet) with "evorobo: interrupted" and status 130 (143), never a traceback.
- `exiting()`: once the command has returned, a signal while the interpreter exits (joins
  threads) stops it at once, with the stacks written as below.
- `handled()`: while a command runs, SIGINT raises `KeyboardInterrupt` and SIGTERM raises
  `Terminated` (a KeyboardInterrupt, so every cleanup that Ctrl-C gets, releasing claims,
  stopping workers, removing temporary files, SIGTERM gets too). A second signal while the
  first is being handled stops the command at once, after writing every thread's stack
  (`faulthandler`) to a file it names: what a hang is waiting on.
- `deferred()`: a signal that arrives inside is raised when the block ends. Used around calls
  into `concurrent.futures` and Dask, whose internals take several locks in a row: an exception
  raised between two of them leaves a lock held for ever, and the runner then hangs on shutdown
  (the cause of a rare hang of `run --workers 2` on Ctrl-C).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from contextlib import contextmanager

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like KeyboardInterrupt; the command exits 143."""


def interrupt_in(exc: BaseException | None) -> KeyboardInterrupt | None:
    """The Ctrl-C or SIGTERM behind an exception, if any: a signal landing while compiled code
    (a Numba kernel) calls back into Python surfaces as a `SystemError` ("returned a result
    with an exception set") whose cause is our KeyboardInterrupt. Such an error is the signal,
    not a failure of the run."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def exit_status(signum: int) -> int:
    """The exit status of a command ended by signal `signum` (128 + signum)."""
    return 128 + int(signum)


def message(signum: int) -> str:
    """The one line a command ended by `signum` prints."""
    return "evorobo: terminated" if signum == signal.SIGTERM else "evorobo: interrupted"


_state = {"count": 0}


def _dump_and_exit(signum: int, when: str = "again") -> None:
    import faulthandler
    import tempfile

    path = os.path.join(tempfile.gettempdir(), f"evorobo-stacks-{os.getpid()}.txt")
    try:
        with open(path, "w") as f:
            faulthandler.dump_traceback(f, all_threads=True)
        where = f"; every thread's stack is in {path}"
    except OSError:
        where = ""
    os.write(2, f"{message(signum)} {when}: stopping at once{where}\n".encode())
    os._exit(exit_status(signum))


def _raise(signum, frame):
    _state["count"] += 1
    if _state["count"] > 1:
        _dump_and_exit(signum)
    raise Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


@contextmanager
def handled():
    """SIGINT and SIGTERM as exceptions in the main thread while the block runs (the previous
    handlers come back after it). Outside the main thread: nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.getsignal(s) for s in SIGNALS}
    _state["count"] = 0
    for s in SIGNALS:
        signal.signal(s, _raise)
    old_hook = sys.unraisablehook

    def unraisable(u):
        """An interrupt raised where exceptions cannot propagate (a callback from C: numba's
        cache, ctypes, a weakref callback, a `__del__`) is lost, with an "Exception ignored"
        traceback: send it again, to land where it can be raised, and print nothing."""
        if isinstance(u.exc_value, KeyboardInterrupt):
            _state["count"] = max(0, _state["count"] - 1)
            again = signal.SIGTERM if isinstance(u.exc_value, Terminated) else signal.SIGINT
            threading.Timer(0.02, os.kill, (os.getpid(), again)).start()
            return
        old_hook(u)

    sys.unraisablehook = unraisable
    try:
        yield
    finally:
        sys.unraisablehook = old_hook
        for s, h in old.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)


def _late(signum, frame):
    _dump_and_exit(signum, "while exiting")


def exiting() -> None:
    """The command has finished and the interpreter is exiting (joining threads, running
    exit hooks): a signal now can only mean the exit hangs, so it stops the process at once,
    with every thread's stack in a file it names."""
    for s in SIGNALS:
        signal.signal(s, _late)


@contextmanager
def deferred():
    """Hold SIGINT and SIGTERM until the block ends, then act on the first one as the handler
    in place would have (a Python handler is called; a default SIGTERM is sent again)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[int] = []

    def hold(signum, frame):
        if got and _state["count"] >= 1:  # a second signal: do not wait for the block
            _state["count"] += 1
            _dump_and_exit(signum)
        got.append(signum)
        if old.get(signum) is _raise:
            _state["count"] += 1

    old = {}
    for s in SIGNALS:
        h = signal.getsignal(s)
        if callable(h) or (s == signal.SIGTERM and h == signal.SIG_DFL):
            old[s] = h
            signal.signal(s, hold)
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    if got:
        s = got[0]
        h = old[s]
        if h is _raise:
            raise Terminated() if s == signal.SIGTERM else KeyboardInterrupt()
        if callable(h):
            h(s, None)
        else:
            os.kill(os.getpid(), s)


@contextmanager
def blocked_in_children():
    """Processes started inside the block begin with SIGINT blocked (the mask is inherited
    through fork and exec, and Python leaves it so): Ctrl-C, sent to the whole process group,
    is the runner's to handle, even while a worker is still starting (before it could ignore
    it itself). The runner gets a signal that arrives meanwhile when the block ends."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)

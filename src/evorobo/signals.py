"""Ctrl-C (SIGINT) and SIGTERM: "interrupted", exit status 130 (143 for SIGTERM), from the
first instruction of the `evorobo` command, with everything cleaned up on the way out.

- `evorobo.start.main`, the command's entry point, sets its own handlers as its first
  instruction: until the command is ready to clean up, a signal ends it at once (nothing has
  been written yet) with "evorobo: interrupted" and status 130 (143), never a traceback.
- `exiting()`: once the command has returned, a signal while the interpreter exits (joins
  threads, runs exit hooks) ends it at once with the usual line and status; one that comes
  seconds later (a hung exit) also writes the stacks as below. `last(status)` then ends the
  process before the interpreter's teardown, where no handler of ours could run any more.
- `handled()`: while a command runs, SIGINT raises `KeyboardInterrupt` and SIGTERM raises
  `Terminated` (a KeyboardInterrupt, so every cleanup that Ctrl-C gets, releasing claims,
  stopping workers, removing temporary files, SIGTERM gets too). A second signal while the
  first is being handled stops the command at once, after writing every thread's stack
  (`faulthandler`) to a file it names: what a hang is waiting on.
- `deferred()`: a signal that arrives inside is raised when the block ends, also when the block
  ends with an exception of its own (a timeout: Dask's `wait` ends so while nothing finishes,
  and a signal used to be lost with it, so that a command waiting on a hung cluster ignored
  every signal). Used around calls into `concurrent.futures` and Dask, whose internals take
  several locks in a row: an exception raised between two of them leaves a lock held for ever,
  and the runner then hangs on shutdown (the cause of a rare hang of `run --workers 2` on
  Ctrl-C). A signal after the command was told to stop is a second signal, in a deferred block
  or not.
- `Leaving`: how a worker process leaves when the runner stops it (SIGTERM); never taken for
  an error of the task's code.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from contextlib import contextmanager
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like KeyboardInterrupt; the command exits 143."""


class Leaving(SystemExit):
    """A worker process told to stop (the runner's SIGTERM) leaves with this, from wherever it
    was: in the task's code too, which must let it through (`evorobo.runs.executors`)."""


def stops(exc: BaseException) -> bool:
    """Whether `exc` is a signal to stop (Ctrl-C, SIGTERM, a worker's `Leaving`) rather than
    something the task's code raised."""
    return isinstance(exc, KeyboardInterrupt | Leaving)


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


_state = {"count": 0, "exiting": 0.0}
LATE_HANG_SECONDS = 2.0  # a signal this long after the command returned: its exit is hung


def flush_streams() -> None:
    """Flush stdout and stderr, saying nothing when they are closed or broken."""
    for f in (sys.stdout, sys.stderr):
        try:
            f.flush()
        except Exception:  # a closed or broken stream: nothing more can be said there
            pass


def _dump_and_exit(signum: int, when: str = "again") -> None:
    import faulthandler
    import tempfile

    flush_streams()  # what the command already printed is not lost with it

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
def handled() -> Iterator[None]:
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
    import time

    if time.monotonic() - _state["exiting"] > LATE_HANG_SECONDS:
        _dump_and_exit(signum, "while exiting")
    flush_streams()
    os.write(2, f"{message(signum)}\n".encode())
    os._exit(exit_status(signum))


def exiting() -> None:
    """The command has finished and the interpreter is exiting (joining threads, running
    exit hooks): a signal now ends the process at once with the usual line and status (130 or
    143; what the command printed is flushed first). A signal more than `LATE_HANG_SECONDS`
    after the command returned can only mean the exit hangs: the line then names a file with
    every thread's stack."""
    import time

    _state["exiting"] = time.monotonic()
    for s in SIGNALS:
        signal.signal(s, _late)


def last(status: int) -> None:
    """The process's very last step once every exit hook has run: end it with `status` now
    (`os._exit`, stdout and stderr flushed), so that no signal can land while the interpreter
    tears itself down. That used to be the one moment left in which a signal killed the
    command outright (status -2 or -15, no message): the interpreter resets Python's signal
    handlers to the system's defaults before it frees its modules. A signal until this call
    ends it with the usual line and status (`exiting`)."""
    for s in SIGNALS:
        if signal.getsignal(s) is not _late:  # the command changed them: leave the exit alone
            return
    flush_streams()
    os._exit(status)


@contextmanager
def deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM until the block ends, then act on the first one as the handler
    in place would have (a Python handler is called; a default SIGTERM is sent again)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[int] = []

    def hold(signum, frame):
        # A second signal (this block's, or one after the command was told to stop, while it
        # cleans up): do not wait for the block.
        if _state["count"] >= 1 and (got or old.get(signum) is _raise):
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
    finally:  # also when the block raised: the signal then takes the place of its exception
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


TRACKER_QUIET = "ignore:resource_tracker:UserWarning"  # a -W option (see blocked_in_children)


@contextmanager
def blocked_in_children() -> Iterator[None]:
    """Processes started inside the block begin with SIGINT blocked (the mask is inherited
    through fork and exec, and Python leaves it so): Ctrl-C, sent to the whole process group,
    is the runner's to handle, even while a worker is still starting (before it could ignore
    it itself). The runner gets a signal that arrives meanwhile when the block ends."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    # multiprocessing unblocks SIGINT in this thread when it starts its resource tracker, and
    # with it every thread started after (Dask's, which spawn its workers): start it first.
    # The tracker inherits this interpreter's -W options: when a stopped or failed command's
    # workers are terminated, it still unlinks the semaphores they held, but without printing
    # "resource_tracker: There appear to be N leaked semaphore objects" after the command's
    # one-line error.
    if TRACKER_QUIET not in sys.warnoptions:
        sys.warnoptions.append(TRACKER_QUIET)
    try:
        from multiprocessing import resource_tracker

        resource_tracker.ensure_running()
    except Exception:  # no tracker on this platform: nothing to unblock
        pass
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)

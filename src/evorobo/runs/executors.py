"""Executors that run segments of runs: in-process, a local process pool, or a Dask cluster.

Each is an `Executor` (the protocol below): `InProcess`, `LocalPool`, `DaskExecutor`;
`make_executor` picks one from the command's options. The process pools here, the runner's
(`LocalPool`) and each process's evaluation helpers (`evorobo.runs.evalpool`), are one
`SpooledPool`. An executor only computes: it takes a segment function and its arguments and
hands back the segment's result. The batch runner is the only one that writes the database. A
segment whose worker died (a killed process, a lost Dask worker) raises an error for which
``retryable`` is true, and the runner submits it again; since a segment is a pure function of
its arguments, the result does not change.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import logging
import multiprocessing
import os
import pickle
import shutil
import signal
import sys
import threading
import time
import warnings
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, ProcessPoolExecutor
from concurrent.futures import wait as cf_wait
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from evorobo import signals
from evorobo.errors import UserError
from evorobo.runs import spool

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable, Iterator
    from multiprocessing.context import BaseContext


def timed_segment(fn: Callable[..., Any], config: dict[str, Any], run_index: int,
                  checkpoint: dict[str, Any] | None,
                  max_generations: int) -> tuple[Any, float, float]:
    """Run one segment in a worker; returns (result, wall seconds, cpu seconds). Numba's
    compilation is not counted in either: `result["numba_seconds"]` has it (with that of the
    segment's evaluation helpers, whose CPU seconds are added; `evorobo.runs.evalpool`)."""
    from evorobo.evolve.evaluation import contained
    from evorobo.evolve.timing import timed

    # sys.exit or a bare BaseException in the task's code: an error like any other (it would
    # end this process without a word, or leave a Dask worker's task running for ever)
    result, wall, cpu, numba_wall, _ = timed(contained, fn, config, run_index, checkpoint,
                                             max_generations)
    if isinstance(result, dict):
        cpu += float(result.pop("helper_cpu_seconds", 0.0))
        wall = max(0.0, wall - float(result.pop("wait_seconds", 0.0)))
        result["numba_seconds"] = numba_wall + float(result.get("numba_seconds", 0.0))
    return result, wall, cpu


def _threads_per_worker(workers: int) -> int:
    return max(1, (os.cpu_count() or 1) // max(1, workers))


PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    """End this worker when the runner that started it dies (even by SIGKILL), so no worker or
    resource tracker is left orphaned. Linux: the kernel's parent-death signal; elsewhere, and
    as a second line, a thread that watches the parent pid."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass

    def watch():
        while True:
            if os.getppid() != parent:
                os._exit(1)
            time.sleep(1.0)

    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)
    threading.Thread(target=watch, daemon=True, name="evorobo-parent-watch").start()


def _init_worker(threads: int, parent: int | None = None) -> None:
    # Before numba is imported in the worker: share the cores between workers instead of
    # starting cores x workers threads. A user's own NUMBA_NUM_THREADS wins.
    os.environ.setdefault("NUMBA_NUM_THREADS", str(threads))
    # Ctrl-C is the runner's to handle (it releases its claims); workers just finish.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # The runner's abort sends SIGTERM: leave through `leave_now`, which stops this worker's own
    # evaluation helpers and releases their semaphores (killed outright, the resource tracker
    # warns of "leaked semaphore objects" at the runner's exit).
    signal.signal(signal.SIGTERM, _leave)
    sys.unraisablehook = _unraisable
    atexit.register(_end_worker)
    if parent is not None:
        _die_with_parent(parent)


def _end_worker() -> None:
    """A worker's exit hook, the first to run: the other exit hooks run, stdout and stderr are
    flushed, and the process ends (`os._exit`) before the interpreter's teardown, where a
    library's `__del__` that imports something (`sys.meta_path` is None by then) printed an
    "Exception ignored ... ImportError" traceback on the command's stderr, after its last
    line. Its status (0, or 128 + the signal that stopped it) is not read: a pool watches
    whether a worker ended, not how."""
    atexit.unregister(_end_worker)
    try:
        atexit._run_exitfuncs()
    finally:
        signals.flush_streams()
        os._exit(_leaving or 0)


def worker_pool(workers: int, threads: int,
                ctx: BaseContext | None = None) -> ProcessPoolExecutor:
    """A pool of `workers` processes (spawned unless `ctx` says otherwise) with `threads` Numba
    threads each, which leave Ctrl-C to this process, leave at once when stopped (SIGTERM,
    `stop_processes`) and die with this process, even when it is killed (SIGKILL). They start
    when work is submitted: submit inside `signals.blocked_in_children()` (a Ctrl-C then stays
    this process's even while one is still starting) and `signals.deferred()`."""
    with signals.blocked_in_children():  # the resource tracker starts here
        return ProcessPoolExecutor(
            max_workers=workers, mp_context=ctx or multiprocessing.get_context("spawn"),
            initializer=_init_worker, initargs=(threads, os.getpid()),
        )


_leaving = 0
_computing = [0]  # > 0 while this worker runs a call (a segment, a chunk)
_swallowed = threading.Event()
LEAVE_GRACE_SECONDS = 5.0


@contextlib.contextmanager
def computing() -> Iterator[None]:
    """Marks a worker's call (`_spooled_segment`, the evaluation helpers' `_spooled`): a stop
    (SIGTERM) inside unwinds it with `signals.Leaving` up to the wrapper, which leaves; outside,
    between calls, the worker leaves at once."""
    _computing[0] += 1
    try:
        yield
    finally:
        _computing[0] -= 1


def _leave(signum, frame):
    global _leaving
    if not _leaving:
        _leaving = 128 + signum
        threading.Thread(target=_resend, daemon=True, name="evorobo-leave").start()
    if not _computing[0]:
        # Waiting for work (in the pool's queue): go from here. An exception raised there
        # could cut a message of the queue in two, which the next reader would choke on.
        leave_now()
    raise signals.Leaving(_leaving)


def leave_now() -> None:
    """Leave this worker now: its evaluation helpers killed, then multiprocessing's own exit
    (its finalizers release this process's semaphores). A worker stopped while it computes
    gets here when `signals.Leaving` has come up through the task's code to the call's wrapper:
    concurrent.futures would send the exit back as the call's result and wait for more work
    (the worker used to end only after the grace period, by `os._exit`, leaving its helpers'
    semaphores to the resource tracker's "leaked semaphore" warning)."""
    from multiprocessing import util

    # evalpool imports this module; a worker that never imported it has no helpers to stop
    evalpool = sys.modules.get("evorobo.runs.evalpool")
    try:
        if evalpool is not None:
            evalpool.close_pools(abort=True)
        util._exit_function()  # what multiprocessing runs when a worker's target returns
    finally:
        os._exit(_leaving or 128 + signal.SIGTERM)


def stop_processes(pool: ProcessPoolExecutor, kill: bool = False) -> None:
    """Shut `pool` down now, never waiting for what its processes compute: each terminated
    (SIGTERM: it leaves through `leave_now`) or, with `kill`, killed (processes that hold
    nothing of their own: the evaluation helpers), then killed if still there 5 s later; the
    queued calls cancelled. The processes are stopped before the pool is told to shut down,
    which sends each an end-of-work message: one stopped half-way through reading it would
    leave the rest of it to the next reader."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for p in procs:
        try:
            p.kill() if kill else p.terminate()
        except (OSError, ValueError, AttributeError):  # gone already
            pass
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        try:
            p.join(5)
            if p.is_alive():
                p.kill()
                p.join(5)
        except (OSError, ValueError, AssertionError):
            pass


def _unraisable(unraisable) -> None:
    """A SIGTERM that lands inside a C callback (llvmlite's, while Numba compiles) raises its
    SystemExit where ctypes cannot pass it on: ctypes prints "Exception ignored ..." and the
    worker goes on. Say nothing; `_resend` raises the signal again from outside."""
    if _leaving and isinstance(unraisable.exc_value, SystemExit):
        _swallowed.set()
        return
    sys.__unraisablehook__(unraisable)


def _resend() -> None:
    # Sends the signal again a moment after each swallowed exit (not from inside the hook,
    # where raising would only be reported again), until the worker is out of the callback and
    # leaves; a worker that still cannot leave ends uncleanly after a grace period.
    end = time.monotonic() + LEAVE_GRACE_SECONDS
    while time.monotonic() < end:
        if _swallowed.wait(end - time.monotonic()):
            _swallowed.clear()
            time.sleep(0.02)
            os.kill(os.getpid(), signal.SIGTERM)
    os._exit(_leaving)


def _spooled(path: str) -> str:
    """A worker's side of a spooled call: read the function and its arguments from a file,
    write the result to a file, and send back only its path."""
    try:
        with computing():
            with open(path, "rb") as f:
                fn, args = pickle.load(f)
            os.unlink(path)
            out = fn(*args)
            res_path = path[: -len(".args")] + ".result"
            tmp = res_path + ".tmp"
            with open(tmp, "wb") as f:
                pickle.dump(out, f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, res_path)
            return res_path
    except signals.Leaving:  # told to stop while it computed
        leave_now()
        raise  # not reached: leave_now ends the process


class SpooledPool:
    """A pool of `processes` spawned worker processes (`worker_pool`, `threads` Numba threads
    each), rebuilt when broken, whose calls' arguments and results travel through files.

    They travel through files in a private spool folder (`evorobo.runs.spool`); only their
    short paths go through the pool's pipes. A worker killed in the middle of a large pipe
    message (a checkpoint: megabytes) would otherwise leave the pool's manager thread blocked
    for ever on a half-read result or a half-written task (observed: the runner hung on a
    lock). A path is far shorter than PIPE_BUF, so its write is atomic. These files are
    transient (never stored) and removed once read. `kill`: an abort kills the processes
    (they hold nothing of their own: the evaluation helpers) instead of terminating them.
    Used by the runner's `LocalPool` and by each process's evaluation helpers
    (`evorobo.runs.evalpool`).
    """

    def __init__(self, processes: int, threads: int, ctx: BaseContext | None = None,
                 kill: bool = False) -> None:
        self.processes, self.threads, self.ctx, self.kill = processes, threads, ctx, kill
        self.spool = spool.make()  # named after this process: removed once it is gone
        self.count = 0
        self.pool = self._new()

    def _new(self) -> ProcessPoolExecutor:
        return worker_pool(self.processes, self.threads, self.ctx)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        """A future of fn(*args) computed by one of the processes (a module-level `fn`); a
        process that died under it gives BrokenProcessPool (the pool is rebuilt at the next
        `submit`, or by `rebuild`)."""
        self.count += 1
        path = os.path.join(self.spool, f"{self.count}.args")
        with open(path, "wb") as f:
            pickle.dump((fn, args), f, protocol=pickle.HIGHEST_PROTOCOL)
        # Deferred: Ctrl-C half-way through the pool's locks would leave one held for ever.
        # Workers start inside submit: with Ctrl-C blocked, so it stays this process's.
        with signals.deferred(), signals.blocked_in_children():
            try:
                inner = self.pool.submit(_spooled, path)
            except BrokenProcessPool:
                self.rebuild()
                inner = self.pool.submit(_spooled, path)
            outer: Future = Future()
            outer.set_running_or_notify_cancel()
            inner.add_done_callback(lambda f: self._deliver(f, outer, path))
        return outer

    @staticmethod
    def _deliver(inner: Future, outer: Future, args_path: str) -> None:
        try:
            res_path = inner.result()
            with open(res_path, "rb") as f:
                result = pickle.load(f)
            os.unlink(res_path)
        except BaseException as exc:  # the worker's error, or BrokenProcessPool
            for p in (args_path, args_path[: -len(".args")] + ".result.tmp"):
                try:
                    os.unlink(p)
                except OSError:
                    pass
            outer.set_exception(exc)
        else:
            outer.set_result(result)

    def rebuild(self) -> None:
        """A new pool in place of a broken one (its queued calls cancelled)."""
        self.pool.shutdown(wait=False, cancel_futures=True)
        self.pool = self._new()

    def close(self, abort: bool = False) -> None:
        """Shut the pool down, waiting for what its processes compute; `abort` (Ctrl-C,
        SIGTERM, an error): stop them now (`stop_processes`), whatever they compute (its result
        would be dropped). The spool folder goes with it."""
        try:
            if abort:
                stop_processes(self.pool, kill=self.kill)
            self.pool.shutdown(wait=True, cancel_futures=True)
        finally:
            shutil.rmtree(self.spool, ignore_errors=True)


@runtime_checkable
class Executor(Protocol):
    """What the batch runner asks of an executor. `slots`: segments it keeps in flight;
    `submit(fn, config, run_index, checkpoint, max_generations)`: a future of
    `timed_segment(fn, ...)`, (result, wall seconds, cpu seconds); `wait(futures, timeout)`:
    those done within `timeout` seconds; for a segment's error `exc`: `retryable` (submit it
    again: its worker died), `died` (how many times its worker died, `tries` before), `lost`
    (the executor itself is gone: the error that ends the command, else None); `close(abort)`:
    shut down, at once on an abort (Ctrl-C, SIGTERM, an error)."""

    name: str

    @property
    def slots(self) -> int: ...

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any: ...

    def wait(self, futures: Iterable[Any], timeout: float) -> set[Any]: ...

    def retryable(self, exc: BaseException) -> bool: ...

    def died(self, exc: BaseException, tries: int) -> int: ...

    def lost(self, exc: BaseException) -> UserError | None: ...

    def close(self, abort: bool = False) -> None: ...


class InProcess:
    """Runs each segment at once in this process (used for one local worker)."""

    name = "local"
    slots = 1

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(timed_segment(fn, *args))
        except Exception as exc:  # handed to the runner like a worker's error
            fut.set_exception(exc)
        return fut

    def wait(self, futures: Iterable[Future], timeout: float) -> set[Future]:
        return {f for f in futures if f.done()}

    def retryable(self, exc: BaseException) -> bool:
        return False

    def died(self, exc: BaseException, tries: int) -> int:
        """How many times the segment's worker died, when `exc` says it did (never, here)."""
        return 0

    def lost(self, exc: BaseException) -> UserError | None:
        """The executor itself is gone when a segment failed so (never, in this process)."""
        return None

    def close(self, abort: bool = False) -> None:
        pass


class LocalPool:
    """Segments on a `SpooledPool` of ``workers`` processes (spawned, so no fork after
    threads), which share the cores with their evaluation helpers (``eval_workers`` each). A
    pool broken by a dead worker is replaced and its segments are submitted again."""

    name = "local"

    def __init__(self, workers: int, start_method: str = "spawn", eval_workers: int = 1):
        self.workers = self.slots = workers
        self.eval_workers = eval_workers
        self.ctx = multiprocessing.get_context(start_method)
        self.pool = SpooledPool(workers, _threads_per_worker(workers * eval_workers), self.ctx)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        return self.pool.submit(timed_segment, fn, *args)

    def wait(self, futures: Iterable[Future], timeout: float) -> set[Future]:
        with signals.deferred():  # see SpooledPool.submit
            done, _ = cf_wait(futures, timeout=timeout, return_when=FIRST_COMPLETED)
        return done

    def retryable(self, exc: BaseException) -> bool:
        return isinstance(exc, BrokenProcessPool)

    def died(self, exc: BaseException, tries: int) -> int:
        return tries + 1 if isinstance(exc, BrokenProcessPool) else 0

    def lost(self, exc: BaseException) -> UserError | None:
        """A broken pool is retried (`retryable`), never the end of the command."""
        return None

    def close(self, abort: bool = False) -> None:
        """Shut the pool down; `abort` (Ctrl-C, SIGTERM, an error): stop the workers now
        instead of waiting for the segments they compute (their results would be dropped)."""
        with signals.deferred():
            self.pool.close(abort)


class _OneLine(logging.Handler):
    """Dask's log records in this process as evorobo's status lines: one line each
    ("evorobo: dask: ..."), no traceback; nothing at all with --quiet."""

    def __init__(self, quiet: bool):
        super().__init__(logging.CRITICAL + 1 if quiet else logging.WARNING)

    def emit(self, record):
        try:
            text = record.getMessage().strip().splitlines()
        except Exception:  # a record whose arguments do not format
            text = [str(record.msg)]
        from evorobo.display import shown

        print(f"evorobo: dask: {shown(text[0] if text else record.levelname)[:300]}",
              file=sys.stderr)


DASK_LOGGERS = ("distributed", "dask", "tornado", "asyncio", "bokeh")


def _route_dask_logging(quiet: bool) -> None:
    """Every Dask logger of this process through one `_OneLine` handler (Dask's own logging
    config gives some of them, distributed.client among them, handlers of their own)."""
    handler = _OneLine(quiet)
    for name in DASK_LOGGERS:
        lg = logging.getLogger(name)
        lg.handlers[:] = [handler]
        lg.propagate = False
        lg.setLevel(handler.level)
    for name in list(logging.root.manager.loggerDict):
        if name.split(".")[0] in DASK_LOGGERS and "." in name:
            lg = logging.getLogger(name)
            lg.handlers[:] = []
            lg.propagate = True
            lg.setLevel(logging.NOTSET)


class DaskExecutor:
    """Segments on a Dask distributed cluster: the one at ``scheduler``, or a local cluster of
    ``workers`` single-threaded worker processes started for this command. Dask's logging in
    this process goes through `_OneLine` (silent with --quiet); a scheduler that goes away
    mid-run ends the command with one line (its claims are given back, the run resumes)."""

    name = "dask"

    def __init__(self, workers: int, scheduler: str | None = None, quiet: bool = False,
                 eval_workers: int = 1):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise UserError(
                "--executor dask needs the dask extra: pip install 'evorobo[dask]'"
            ) from None
        self.cluster = None
        self.workers = workers
        self.scheduler = scheduler
        level = logging.CRITICAL if quiet else logging.WARNING
        _route_dask_logging(quiet)
        if quiet:  # Dask's warnings too (Python's warnings module, not its logging)
            for module in ("distributed", "dask", "tornado", "bokeh"):
                warnings.filterwarnings("ignore", module=rf"{module}(\.|$)")
        if scheduler is None:
            n = workers * eval_workers  # the runs' segments and their chunks share the cluster
            with signals.blocked_in_children():  # Ctrl-C is the runner's (see LocalPool)
                # The scheduler's HTTP server (health, metrics, the dashboard when bokeh is
                # installed) on a free port: the default 8787, taken by another cluster or
                # another command, gave a UserWarning and another port anyway.
                self.cluster = LocalCluster(
                    n_workers=n, threads_per_worker=1, processes=True,
                    dashboard_address=":0", silence_logs=level,
                    env={"NUMBA_NUM_THREADS": str(_threads_per_worker(n))},
                )
                self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(scheduler, timeout=10)
            except (OSError, TimeoutError, ValueError, TypeError) as exc:
                first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                raise UserError(f"--scheduler: cannot connect to {scheduler!r} ({first})") from None
        _route_dask_logging(quiet)  # again: a local cluster sets its own handlers

    def _gone(self) -> UserError:
        where = repr(self.scheduler) if self.scheduler else "of the local cluster"
        return UserError(f"--scheduler: the Dask scheduler {where} is gone (connection lost); "
                         "this command stopped and gave back its claims: `evorobo run` resumes "
                         "the experiment once a scheduler is up")

    @property
    def slots(self) -> int:
        """Segments kept in flight: two per worker thread, so no worker waits for the runner."""
        try:
            threads = sum(w.get("nthreads", 1)
                          for w in self.client.scheduler_info()["workers"].values())
        except Exception:
            threads = 0
        return 2 * max(threads, self.workers)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:  # a distributed.Future
        # pure=False: a resubmitted segment gets a new key instead of the failed one's result.
        return self.client.submit(timed_segment, fn, *args, pure=False)

    def wait(self, futures: Iterable[Any], timeout: float) -> set[Any]:
        from distributed import wait
        from distributed.client import FIRST_COMPLETED as D_FIRST
        from distributed.client import FuturesCancelledError

        try:
            with signals.deferred():
                done, _ = wait(list(futures), timeout=timeout, return_when=D_FIRST)
        except TimeoutError:
            return set()
        except (FuturesCancelledError, CancelledError, OSError):
            raise self._gone() from None
        if any(f.status == "cancelled" for f in done):  # cancelled by a lost scheduler
            raise self._gone()
        return set(done)

    def retryable(self, exc: BaseException) -> bool:
        """A lost connection is tried again; a `KilledWorker` is not: Dask has already run the
        segment on `distributed.scheduler.allowed-failures` + 1 workers, each of which died
        under it (a fitness that calls os._exit used to be retried 10 times more, about 40
        worker deaths and minutes, before the one line)."""
        from distributed.comm.core import CommClosedError

        return isinstance(exc, CommClosedError)

    def died(self, exc: BaseException, tries: int) -> int:
        from distributed.comm.core import CommClosedError
        from distributed.scheduler import KilledWorker

        if isinstance(exc, KilledWorker):
            return tries + int(exc.allowed_failures) + 1
        return tries + 1 if isinstance(exc, CommClosedError) else 0

    def lost(self, exc: BaseException) -> UserError | None:
        """A segment's future cancelled without this command cancelling it: the scheduler went
        away between `wait` and the result (distributed's FutureCancelledError)."""
        return self._gone() if isinstance(exc, CancelledError) else None

    def close(self, abort: bool = False) -> None:
        """Stop the client (and the local cluster). On `abort` (Ctrl-C, SIGTERM, an error) what
        Dask says about its own stopping is not said: the tasks it cancels ("Async instruction
        ... ended with CancelledError", from each worker), the workers it kills ("Worker process
        still alive after 4.0 seconds, killing", from their nannies here); its errors are."""
        with signals.deferred():
            if abort and self.cluster is not None:
                with contextlib.suppress(Exception):  # a worker gone already says nothing
                    self.client.run(_errors_only)
                _errors_only()
            self.client.close()
            if self.cluster is not None:
                self.cluster.close()


def _errors_only() -> None:
    """Dask's loggers in this process (a worker, or the runner) at ERROR."""
    for name in DASK_LOGGERS:
        lg = logging.getLogger(name)
        lg.setLevel(max(lg.level, logging.ERROR))
        for h in lg.handlers:
            h.setLevel(max(h.level, logging.ERROR))


def make_executor(kind: str, workers: int, scheduler: str | None = None, quiet: bool = False,
                  eval_workers: int = 1) -> Executor:
    """`workers` runs at once; with `eval_workers` > 1 each scores its generations on that many
    processes (`evorobo.runs.evalpool`), so a local Dask cluster gets workers x eval_workers
    worker processes and the cores are shared between all of them."""
    if workers < 1:
        raise UserError(f"--workers: must be at least 1, got {workers}")
    if eval_workers < 1:
        raise UserError(f"--eval-workers: must be at least 1, got {eval_workers}")
    spool.clean_stale()  # what runners killed with SIGKILL left in the temporary folder
    if kind == "local":
        if scheduler is not None:
            raise UserError("--scheduler: only used with --executor dask")
        return InProcess() if workers == 1 else LocalPool(workers, eval_workers=eval_workers)
    if kind == "dask":
        return DaskExecutor(workers, scheduler, quiet, eval_workers=eval_workers)
    raise UserError(f"--executor: unknown executor {kind!r} (choose local or dask)")


def run_each(todo: list[tuple[int, Any]], fn: Callable[[Any], Any], workers: int,
             report: Callable[[int, Any], object]) -> None:
    """`report(i, fn(a))` for each (i, a) of `todo`: here, or as each finishes on a pool of
    `workers` spawned processes (a module-level `fn`): Ctrl-C, SIGTERM or an error cancels
    the queued calls and stops the running ones at once (`_in_processes`)."""
    if workers <= 1 or len(todo) <= 1:
        for i, a in todo:
            report(i, fn(a))
        return
    _in_processes(todo, fn, workers, report)


def _in_processes(todo: list, fn, workers: int, report) -> None:
    """`fn` of each job on `workers` processes (one Numba thread each), `report`ed as
    each finishes. Ctrl-C, SIGTERM or an error: the queued jobs are cancelled and the running
    ones stopped at once (their results would be lost anyway; the finished ones are on disk).
    The workers die with this process, even when it is killed (SIGKILL): none goes on writing
    results for a command that is gone."""
    pool = worker_pool(workers, 1)
    finished = False
    try:
        with signals.deferred(), signals.blocked_in_children():  # workers start here
            futs = {pool.submit(fn, a): i for i, a in todo}
        pending = set(futs)
        while pending:
            with signals.deferred():  # never between two of the futures' locks
                done, pending = cf_wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for f in done:
                report(futs[f], f.result())
        finished = True
    finally:
        with signals.deferred():
            if not finished:
                stop_processes(pool)
            pool.shutdown(wait=True, cancel_futures=True)

"""A generation scored in parallel (`--eval-workers N`), and Numba compile time kept apart.

`segment(config, run_index, checkpoint, max_generations)` is the batch runner's segment
function. With `experiment.eval_workers` = N > 1 it scores each generation of its run in chunks
(`evorobo.evolve.evaluation`):

- on a Dask worker (`--executor dask`), as tasks of the same cluster: the segment's task
  secedes from its worker thread while the chunks run (Dask's tasks-launching-tasks pattern);
- elsewhere (the runner itself with `--workers 1`, or a process of the runner's pool), on a
  local pool of N helper processes (the segment's own process waits: it runs no task code, so
  a fitness that kills its process kills a helper, which is replaced, never the runner). The
  pool is made once per process and kept, so each helper builds the task's Problem (compiled
  models, Numba kernels, caches) once. Helpers die with the process that started them.

Run-level parallelism composes with it: `--workers W --eval-workers N` keeps W runs going at
once, each scoring its generations on N processes (W x N in all). Results do not depend on W,
N or the executor: a chunk's scores depend only on its genomes, the generation, the seed and
their positions (`Problem.split`).

Compute time. `evorobo.evolve.timing.numba_clock` measures the time spent compiling Numba kernels
or loading them from the cache (under Numba's compiler lock); the runner subtracts it from a
segment's wall and CPU seconds, so `seconds` and `cpu_seconds` compare runs (the first run in a
fresh process no longer carries the compilation), and reports it apart (`numba_seconds`). The
CPU seconds of the helpers are added to their segment's.
"""

from __future__ import annotations

import functools
import os
import time
from concurrent.futures import wait as cf_wait
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING

from evorobo import signals
from evorobo.evolve.timing import timed

if TYPE_CHECKING:
    import numpy as np

    from evorobo.evolve.evaluation import Scores
    from evorobo.genomes.space import Population
    from evorobo.runs.executors import SpooledPool

# Pieces per evaluation worker: few while a generation is quick (each piece costs a message and a
# spool file), more once one takes long enough that balancing uneven genomes (a modular body of
# 8 modules against one of 2) matters more.
CHUNKS_PER_WORKER = 2
CHUNKS_PER_WORKER_SLOW = 8
SLOW_SECONDS = 0.5  # a generation scored in longer than this: the finer split
HELPER_RETRIES = 2  # a chunk whose helper died is scored again this often, then it is an error


# -- the segment function ----------------------------------------------------------------------
def segment(config: dict, run_index: int, checkpoint: dict | None, max_generations: int,
            stop_at: int | None = None) -> dict:
    """`evorobo.tasks.resolve.run_segment`, each generation scored on `experiment.eval_workers`
    processes. The result carries `helper_cpu_seconds` (the helpers' CPU time, compilation
    excluded), `numba_seconds` (compilation in the helpers) and `wait_seconds` (wall time this
    process waited for helpers that were compiling). `stop_at`: end the run after that
    generation, as a callback's `evorobo.Stop` did (`run_segment`)."""
    from evorobo.tasks.resolve import run_segment

    n = int(config["experiment"].get("eval_workers", 1))
    if n <= 1:
        return run_segment(config, run_index, checkpoint, max_generations, stop_at=stop_at)
    chunks = DaskChunks(config, n) if _on_dask_worker() else LocalChunks(config, n)
    result = run_segment(config, run_index, checkpoint, max_generations, chunks,
                         stop_at=stop_at)
    result["helper_cpu_seconds"] = chunks.cpu
    result["numba_seconds"] = chunks.numba
    result["wait_seconds"] = chunks.wait
    return result


def _on_dask_worker() -> bool:
    try:
        from distributed import get_worker
    except ImportError:
        return False
    try:
        get_worker()
    except ValueError:
        return False
    return True


def _chunk(config: dict, pop, generation: int, seed: int, index):
    """A helper's part: the chunk's scores, its CPU seconds and compile seconds."""
    from evorobo.evolve.evaluation import contained
    from evorobo.tasks.resolve import evaluate_chunk

    out, _, cpu, numba_wall, numba_cpu = timed(contained, evaluate_chunk, config, pop,
                                               generation, seed, index)
    return out, cpu, numba_wall, numba_cpu


class _Stats:
    def __init__(self, config: dict, n: int):
        self.config = config
        self.workers = n
        self.pieces = n * CHUNKS_PER_WORKER
        self.cpu = self.numba = self.wait = 0.0

    def _timed_map(self, fn, pops, generation, seed, indices):
        t0 = time.perf_counter()
        out = fn(pops, generation, seed, indices)
        slow = time.perf_counter() - t0 > SLOW_SECONDS
        self.pieces = self.workers * (CHUNKS_PER_WORKER_SLOW if slow else CHUNKS_PER_WORKER)
        return out

    def _count(self, parts: list, own_numba: float) -> list:
        """Fold the helpers' times in; the scores in order."""
        slowest = 0.0
        for _, cpu, numba_wall, _ in parts:
            self.cpu += cpu
            self.numba += numba_wall
            slowest = max(slowest, numba_wall)
        # the caller waited for compiling helpers beyond its own compiling (already not counted)
        self.wait += max(0.0, slowest - own_numba)
        return [p[0] for p in parts]


class LocalChunks(_Stats):
    """Chunks on this process's pool of N helper processes. The process that drives the run
    (the runner itself with --workers 1, which holds the database) runs no task code: a
    fitness that kills its process (os._exit, a crash) kills a helper, which is replaced."""

    def __init__(self, config: dict, n: int):
        super().__init__(config, n)
        self.pool = local_pool(n)

    def map(self, pops: list[Population], generation: int, seed: int,
            indices: list[np.ndarray]) -> list[Scores]:
        return self._timed_map(self._map, pops, generation, seed, indices)

    def _map(self, pops, generation, seed, indices):
        jobs = [(self.config, p, generation, seed, i) for p, i in zip(pops, indices)]
        futs = [self.pool.submit(_chunk, *job) for job in jobs]
        pending = set(futs)
        while pending:  # a signal between two of the futures' locks would leave one held
            with signals.deferred():
                _, pending = cf_wait(pending, timeout=0.5)
        return self._count([self._result(f, job) for f, job in zip(futs, jobs)], 0.0)

    def _result(self, fut, job: tuple, tries: int = 0):
        """A chunk's result; one whose helper died is scored again (`HELPER_RETRIES` times,
        then it is an error)."""
        try:
            return fut.result()
        except BrokenProcessPool as exc:
            self.pool.rebuild()
            if tries >= HELPER_RETRIES:
                raise _dead_helper(exc, job[2]) from None
            return self._result(self.pool.submit(_chunk, *job), job, tries + 1)


class DaskChunks(_Stats):
    """Chunks as tasks of the Dask cluster this segment runs on."""

    def map(self, pops: list[Population], generation: int, seed: int,
            indices: list[np.ndarray]) -> list[Scores]:
        return self._timed_map(self._map, pops, generation, seed, indices)

    def _map(self, pops, generation, seed, indices):
        from distributed import worker_client

        with worker_client() as client:  # secede: the chunks may use this worker's thread
            futs = [client.submit(_chunk, self.config, p, generation, seed, i, pure=False)
                    for p, i in zip(pops, indices)]
            try:
                parts = client.gather(futs)
            except Exception as exc:
                raise _dead_helper(exc, generation) from None
        return self._count(parts, 0.0)


def _dead_helper(exc: BaseException, generation: int) -> BaseException:
    try:
        from distributed.scheduler import KilledWorker
    except ImportError:  # pragma: no cover
        KilledWorker = ()  # noqa: N806
    if isinstance(exc, KilledWorker | BrokenProcessPool):
        from evorobo.evolve.evaluation import EvaluationError

        return EvaluationError("an evaluation worker died while scoring its chunk (it ended "
                               "without a Python error: os._exit, a crash or out of memory)",
                               generation)
    return exc


def _share(n: int) -> int:
    """Numba threads for each of n processes sharing this process's threads."""
    mine = os.environ.get("NUMBA_NUM_THREADS", "")
    total = int(mine) if mine.isdigit() else (os.cpu_count() or 1)
    return max(1, total // max(1, n))


# -- the helpers' pool ---------------------------------------------------------------------------
# One `evorobo.runs.executors.SpooledPool` per process (the runner's own pool is one too): spawned
# helpers kept for the life of this process, rebuilt when one dies, chunks through spool files.
_POOLS: dict[int, SpooledPool] = {}


def local_pool(helpers: int) -> SpooledPool:
    """This process's pool of `helpers` helper processes (made on first use, then kept)."""
    from evorobo.runs.executors import SpooledPool

    pool = _POOLS.get(helpers)
    if pool is None:
        for other in list(_POOLS.values()):  # one pool per process: another size replaces it
            other.close()
        _POOLS.clear()
        # helpers own nothing (no semaphores, no files): killed on an abort
        pool = _POOLS[helpers] = SpooledPool(helpers, _share(helpers), kill=True)
        # A worker process of the runner's pool ends through multiprocessing, which joins its
        # children (these helpers) after running such finalizers, not atexit: stop them first.
        from multiprocessing import util

        util.Finalize(pool, functools.partial(_at_exit, pool), exitpriority=50)
    return pool


def _at_exit(pool: SpooledPool) -> None:
    from evorobo.runs import executors

    pool.close(abort=bool(executors._leaving))  # a worker stopped by its runner: at once


def prestart(config: dict, n: int) -> None:
    """Start this process's n helpers now, each building the task, while the runner sets
    itself up (their start, seconds for a MuJoCo task, then overlaps the runner's)."""
    pool = local_pool(n)
    for _ in range(n):
        pool.submit(_warm, config)  # its (empty) result is read and dropped


def _warm(config: dict) -> None:
    from evorobo.tasks.resolve import build_problem

    build_problem(config)


def close_pools(abort: bool = False) -> None:
    """Stop this process's helpers (the runner calls it when its command ends); `abort`
    (Ctrl-C, SIGTERM, an error): at once, not waiting for the chunks they score."""
    pools = list(_POOLS.values())
    _POOLS.clear()
    for pool in pools:
        pool.close(abort)


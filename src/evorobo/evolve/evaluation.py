"""Scoring a batch: in one call, or cut into chunks scored on several processes.

`score(problem, pop, generation, seed)` calls the task's evaluator and turns an exception in it
(`sys.exit`, `GeneratorExit` and any other `BaseException` too, but Ctrl-C and SIGTERM) into an
`EvaluationError` that names the generation and, where it can be found, the genome that
raised (as text), with the traceback as text (the error crosses process boundaries). A batch
evaluator that raises is retried genome by genome (up to `ISOLATE` genomes, when the problem
allows splitting) to find the one that fails.

`evaluate(problem, pop, generation, seed, chunks)` scores a batch; with a `ChunkMap` (see
`evorobo.runs.evalpool`) and a problem whose `split` allows it, the batch is cut into
contiguous chunks that are scored at once on other processes. Each genome's score depends only
on the genome, the generation, the seed and (split "index") its position in the whole batch,
so the result is the same bit for bit for any number of chunks.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

import numpy as np

if TYPE_CHECKING:
    from evorobo.evolve.problem import Problem
    from evorobo.genomes.space import Population

_T = TypeVar("_T")

ISOLATE = 32  # genomes tried one by one to find the one a failing batch evaluator chokes on


class EvaluationError(Exception):
    """A task's evaluator raised (or scored a genome NaN or inf under `non_finite = "error"`).

    `generation`, `genome` (its text, or None when not known), `what` (one line: the exception
    or the bad score) and `traceback` (text). The runner adds the run and the experiment, writes
    the traceback to a log file and reports one line.
    """

    def __init__(self, what: str, generation: int, genome: str | None = None,
                 traceback: str = ""):
        super().__init__(what, generation, genome, traceback)
        self.what, self.generation, self.genome, self.traceback = (what, generation, genome,
                                                                   traceback)

    def __str__(self) -> str:
        where = f"generation {self.generation}"
        if self.genome is not None:
            where += f", genome {_short(self.genome)}"
        return f"{where}: {self.what}"


def _short(text: str, limit: int = 160) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def one_line(exc: BaseException) -> str:
    """An exception as one line: its type and the first line of its message (for `sys.exit(4)`,
    `SystemExit: sys.exit(4)`)."""
    if isinstance(exc, SystemExit):
        return f"SystemExit: sys.exit({exc.code!r})"
    msg = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {msg[0]}" if msg and msg[0] else type(exc).__name__


class TaskExit(Exception):
    """The task's code (outside the fitness: building the problem, a chunk, a segment) raised
    what is not an `Exception`: `sys.exit`, `GeneratorExit`, a bare `BaseException`. Left as it
    is, it would end a worker or the command itself without a word, or hang a Dask worker; as
    this error it is one line like any other failure of the task's code."""

    def __init__(self, what: str, traceback: str = ""):
        super().__init__(what, traceback)
        self.what, self.traceback = what, traceback

    def __str__(self) -> str:
        return self.what


def _not_ours(exc: BaseException) -> bool:
    """An exception of the task's code that is not an `Exception`: to be reported, not obeyed.
    Ctrl-C, SIGTERM and a worker told to leave are obeyed."""
    from evorobo.signals import stops

    return not isinstance(exc, Exception) and not stops(exc)


Scores = tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]
"""(fitness float64[n], success bool[n], extra {name: array[n, ...]}) of a batch."""


def contained(fn: Callable[..., _T], *args: Any, **kwargs: Any) -> _T:
    """fn(*args, **kwargs), what it raises that is not an `Exception` (signals aside) raised as
    a `TaskExit` naming it."""
    try:
        return fn(*args, **kwargs)
    except BaseException as exc:
        if not _not_ours(exc):
            raise
        raise TaskExit(f"the task's code raised {one_line(exc)}",
                       traceback.format_exc()) from None


class ChunkMap(Protocol):
    """Scores chunks of a batch at once (`evorobo.runs.evalpool` makes them)."""

    pieces: int  # how many chunks to cut a batch into

    def map(self, pops: list[Population], generation: int, seed: int,
            indices: list[np.ndarray]) -> list[Scores]:
        """[(fitness, success, extra)] of each chunk, in order."""


def score(problem: Problem, pop: Population, generation: int, seed: int,
          index: np.ndarray | None = None) -> Scores:
    """(fitness, success, extra) of a batch; an exception in the evaluator becomes an
    `EvaluationError` naming the genome that raised where it can be found."""
    try:
        return problem.evaluate_full(pop, generation, seed, index)
    except BaseException as exc:  # sys.exit and GeneratorExit too: they are the fitness's
        from evorobo.signals import interrupt_in, stops

        if stops(exc):  # Ctrl-C, SIGTERM, a worker told to leave
            raise
        signal_exc = interrupt_in(exc)  # Ctrl-C inside a kernel: no genome to blame
        if signal_exc is not None:
            raise signal_exc from None
        tb = traceback.format_exc()
        bad = _culprit(problem, pop, generation, seed, index, exc)
        text = None if bad is None else problem.genome_text(pop, bad)
        raise EvaluationError(f"the fitness raised {one_line(exc)}", generation, text,
                              tb) from None


def _culprit(problem: Problem, pop: Population, generation: int, seed: int,
             index: np.ndarray | None, exc: BaseException) -> int | None:
    n = problem.space.size(pop)
    i = getattr(exc, "genome_index", None)  # set by evaluators that score one genome at a time
    if isinstance(i, int | np.integer) and 0 <= i < n:
        return int(i)
    if n == 1:
        return 0
    if problem.split is None:
        return None
    pos = np.arange(n) if index is None else np.asarray(index)
    for k in range(min(n, ISOLATE)):
        try:
            problem.evaluate_full(problem.space.take(pop, np.array([k])), generation, seed,
                                  pos[k:k + 1])
        except BaseException as exc:
            from evorobo.signals import stops

            if stops(exc):
                raise
            return k
    return None


def pieces(n: int, k: int) -> list[tuple[int, int]]:
    """k contiguous, balanced (lo, hi) ranges covering 0..n-1 (none empty)."""
    k = max(1, min(k, n))
    return [(j * n // k, (j + 1) * n // k) for j in range(k)]


CACHE = 100_000  # scores remembered per Problem by key, when chunks are scored elsewhere


def evaluate(problem: Problem, pop: Population, generation: int, seed: int,
             chunks: ChunkMap | None = None) -> Scores:
    """(fitness, success, extra) of a batch, in chunks on other processes when `chunks` is given,
    the problem allows splitting and the batch has more than one genome."""
    n = problem.space.size(pop)
    if chunks is None or problem.split is None or n < 2 or chunks.pieces < 2:
        return score(problem, pop, generation, seed)
    if problem.key is not None and problem.split == "genome":
        return _by_key(problem, pop, generation, seed, chunks)
    return _chunked(problem, pop, generation, seed, chunks)


def _by_key(problem: Problem, pop: Population, generation: int, seed: int,
            chunks: ChunkMap) -> Scores:
    """Score each key not seen before once (in chunks), the rest from the cache: the cache a
    task's evaluator keeps in its own process would otherwise be split over the workers."""
    from collections import OrderedDict

    n = problem.space.size(pop)
    key = problem.key
    assert key is not None  # (evaluate's choice)
    keys = [key(pop, i) for i in range(n)]
    cache = problem.__dict__.setdefault("_scores_by_key", OrderedDict())
    todo: list[int] = []
    first: set[object] = set()
    for i, k in enumerate(keys):
        if k not in cache and k not in first:
            first.add(k)
            todo.append(i)
    if todo:
        sub = problem.space.take(pop, np.asarray(todo))
        if len(todo) > 1:
            fit, ok, extra = _chunked(problem, sub, generation, seed, chunks)
        else:
            fit, ok, extra = chunks.map([sub], generation, seed, [np.arange(1)])[0]
        for j, i in enumerate(todo):
            cache[keys[i]] = (fit[j], ok[j], {name: v[j] for name, v in extra.items()})
            if len(cache) > CACHE:
                cache.popitem(last=False)
    rows = [cache[k] for k in keys]
    for k in keys:
        cache.move_to_end(k)
    names: set[str] = set().union(*(r[2] for r in rows))  # a name some genomes lack: NaN
    extra = {name: np.array([r[2].get(name, np.nan) for r in rows]) for name in sorted(names)}
    return (np.array([r[0] for r in rows], np.float64), np.array([r[1] for r in rows], bool),
            extra)


def _chunked(problem: Problem, pop: Population, generation: int, seed: int,
             chunks: ChunkMap) -> Scores:
    n = problem.space.size(pop)
    ranges = pieces(n, chunks.pieces)
    parts = [problem.space.take(pop, np.arange(lo, hi)) for lo, hi in ranges]
    results = chunks.map(parts, generation, seed, [np.arange(lo, hi) for lo, hi in ranges])
    fit = np.concatenate([r[0] for r in results])
    ok = np.concatenate([r[1] for r in results])
    keys: set[str] = set().union(*(r[2] for r in results))
    extra = {k: _stack(_parts(results, ranges, k)) for k in sorted(keys)}
    return fit, ok, extra


def _parts(results: list[Scores], ranges: list[tuple[int, int]], name: str
           ) -> list[np.ndarray]:
    """Each chunk's `name` values; a chunk none of whose genomes returned it gets NaN, as one
    process scoring the whole batch gives the genomes that lack it (a measure returned by only
    some genomes)."""
    have = [np.asarray(r[2][name]) for r in results if name in r[2]]
    if len(have) == len(results):
        return have
    like = have[0]
    return [np.asarray(r[2][name]) if name in r[2] else
            np.full((hi - lo, *like.shape[1:]), np.nan) for r, (lo, hi) in zip(results, ranges)]


def _stack(parts: list[np.ndarray]) -> np.ndarray:
    """Per-genome arrays of the chunks, in order; rows of different widths (per-node data of
    padded trees) zero padded to the widest."""
    if parts[0].ndim < 2 or len({p.shape[1:] for p in parts}) == 1:
        return np.concatenate(parts)
    width = tuple(max(p.shape[d] for p in parts) for d in range(1, parts[0].ndim))
    out = np.zeros((sum(len(p) for p in parts), *width), parts[0].dtype)
    k = 0
    for p in parts:
        out[(slice(k, k + len(p)), *(slice(0, d) for d in p.shape[1:]))] = p
        k += len(p)
    return out

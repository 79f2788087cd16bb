"""The ant kernel: a batch of Mealy machines on a toroidal trail, in Numba.

Semantics (Koza's artificial ant; docs/memory-study.md): the ant starts at row 0, column 0 facing
east; each action is one time step; a pellet eaten by the last allowed step counts; an ant stops as
soon as it has eaten all the food. Controllers are packed tables ``next << 2 | action`` indexed
``[state, food_ahead]`` (see `programs.py`).

Speed: one ant's step is a chain of dependent loads (cell ahead -> food bit -> table entry), so
each worker steps ``LANES`` = 4 ants interleaved in one loop, held in scalar locals, branch-free
(measured: about 2x the one-ant loop). Each lane has its own copy of the grid. An ant whose
(state, cell, heading, food eaten) repeats is in a loop that can never eat again: Brent's cycle
detection stops it early with exactly the results it would have at the step limit (measured:
1.6x on random Santa Fe programs at 600 steps, 2.2x on Los Altos at 3000). Results are per-ant
and independent of the thread count and chunking.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from evorobo.tasks.ant.programs import _compile_into, check_batch, check_compiled
from evorobo.tasks.ant.trails import Trail

LANES = 4
_U = np.uint64  # an index that cannot be negative (see `_step`)
BLOCK = 32  # steps between lane checks
CHUNK = 64  # ants per parallel task; small enough to balance two cores, big enough to amortise


@njit(cache=True)
def _ahead_table(h, w):
    # ahead[cell * 4 + d]: the cell in front; d = 0 east, 1 south, 2 west, 3 north
    ahead = np.empty(h * w * 4, np.int32)
    for r in range(h):
        for c in range(w):
            cell = r * w + c
            ahead[cell * 4 + 0] = r * w + (c + 1) % w
            ahead[cell * 4 + 1] = ((r + 1) % h) * w + c
            ahead[cell * 4 + 2] = r * w + (c - 1 + w) % w
            ahead[cell * 4 + 3] = ((r - 1 + h) % h) * w + c
    return ahead


@njit(cache=True, inline="always")
def _step(pd, s, food, used, bs, bp, cyc, g, ahead, flat, off, total, seen, soff):
    # pd = cell * 4 + heading. Branch-free: the moves of a random program are unpredictable.
    # Indices are cast to unsigned: Numba then adds no negative-index wraparound to each
    # access (measured: a quarter of the step's time).
    live = food < total  # an ant that has eaten everything steps on to its block's end
    used += live  # counts the steps taken while food was left
    cell = ahead[_U(pd)]
    bit = g[_U(cell)]
    v = flat[_U(off + s * 2 + bit)]
    s = v >> 3
    seen[_U((soff + s) * live)] = 1  # the state (a program's leaf) this step ran; off the chain
    mv = (v >> 2) & 1
    p = pd >> 2
    pd = (p + mv * (cell - p)) * 4 + ((pd + v) & 3)
    g[_U(cell)] = bit & (1 - mv)  # moving onto the cell eats its pellet
    food += bit & mv
    # the (state, cell, heading) saved earlier seen again; the food is compared once, at the
    # block's end (food only grows: equal then means equal at the match, a loop that eats
    # nothing)
    cyc |= (s == bs) & (pd == bp)
    return pd, s, food, used, cyc


@njit(cache=True, inline="always")
def _step_fast(pd, s, food, bs, bp, cyc, g, ahead, flat, off, seen, soff):
    # `_step` for a block in which no lane can eat its last pellet: every step is live
    cell = ahead[_U(pd)]
    bit = g[_U(cell)]
    v = flat[_U(off + s * 2 + bit)]
    s = v >> 3
    seen[_U(soff + s)] = 1
    mv = (v >> 2) & 1
    p = pd >> 2
    pd = (p + mv * (cell - p)) * 4 + ((pd + v) & 3)
    g[_U(cell)] = bit & (1 - mv)
    food += bit & mv
    cyc |= (s == bs) & (pd == bp)
    return pd, s, food, cyc


@njit(cache=True)
def _load(k, j, st, g, off, soff, cells, offsets, starts):
    """Put local ant j into lane k: a fresh grid, its table offset, its start state. (Element
    loops: Numba's slice copies here cost 16 % of a Koza run's ant kernel.)"""
    row = g[k]
    for c in range(cells.shape[0]):
        row[_U(c)] = cells[_U(c)]
    off[k] = offsets[j]
    soff[k] = 1 + ((offsets[j] - offsets[0]) >> 1)  # its states in `seen` (0: a dump slot)
    for c in range(st.shape[1]):
        st[k, c] = 0
    st[k, 1] = starts[j]  # state
    st[k, 4] = starts[j]  # Brent's saved state (cell 0, heading east, no food: all zeros)
    st[k, 8] = 1  # Brent's window, in blocks


@njit(cache=True)
def _run_chunk(flat, offsets, starts, lo, hi, cells, ahead, total, limit, stop_cycles, out_food,
               out_steps, out_work, seen, sink):
    """Ants lo..hi-1 through LANES lanes; ant i's table is flat[offsets[i - lo]:] (row-major
    [state, bit]) and its start state starts[i - lo]. `seen[1 + (offsets[j] - offsets[0]) / 2
    + s]` is set for every state s that ant j enters (the leaves a program runs); idle lanes
    write from `sink` on (room for one table's states), steps after an ant ate everything to
    `seen[0]`.

    The lanes step in lock-step for blocks of up to BLOCK steps, their state in scalar locals;
    between blocks a lane whose ant is done (step limit, all food, or a detected loop) takes the
    next ant. An ant that has eaten everything may step on within its block: it can eat nothing
    more and `used` has stopped counting. An idle lane replays ant 0 and its results are dropped.
    `out_work[0]` gets the number of steps actually simulated.
    """
    n = hi - lo
    g = np.empty((LANES, cells.shape[0]), np.uint8)
    # per lane: pd s food used | Brent: saved state, pd, food; blocks since saved; window | loop
    st = np.zeros((LANES, 10), np.int64)
    ant = np.full(LANES, -1, np.int64)  # local index of the lane's ant, -1: idle
    t = np.zeros(LANES, np.int64)
    off = np.zeros(LANES, np.int64)
    soff = np.zeros(LANES, np.int64)
    nxt = 0
    active = 0
    for k in range(LANES):
        _load(k, min(nxt, n - 1), st, g, off, soff, cells, offsets, starts)
        if nxt < n:
            ant[k] = nxt
            nxt += 1
            active += 1
        else:
            soff[k] = sink
    g0, g1, g2, g3 = g[0], g[1], g[2], g[3]
    a0, a1, a2, a3 = st[0], st[1], st[2], st[3]
    while active > 0:
        blk = BLOCK
        for k in range(LANES):
            if ant[k] >= 0:
                blk = min(blk, limit - t[k])
        p0, s0, f0, u0, bs0, bp0, bf0 = a0[0], a0[1], a0[2], a0[3], a0[4], a0[5], a0[6]
        p1, s1, f1, u1, bs1, bp1, bf1 = a1[0], a1[1], a1[2], a1[3], a1[4], a1[5], a1[6]
        p2, s2, f2, u2, bs2, bp2, bf2 = a2[0], a2[1], a2[2], a2[3], a2[4], a2[5], a2[6]
        p3, s3, f3, u3, bs3, bp3, bf3 = a3[0], a3[1], a3[2], a3[3], a3[4], a3[5], a3[6]
        o0, o1, o2, o3 = off[0], off[1], off[2], off[3]
        q0, q1, q2, q3 = soff[0], soff[1], soff[2], soff[3]
        c0 = c1 = c2 = c3 = False
        # no lane can eat its last pellet in this block: every step counts (the usual case)
        fast = True
        for k in range(LANES):
            if ant[k] >= 0 and total - st[k, 2] <= blk:
                fast = False
        if fast:
            for _ in range(blk):
                p0, s0, f0, c0 = _step_fast(
                    p0, s0, f0, bs0, bp0, c0, g0, ahead, flat, o0, seen, q0)
                p1, s1, f1, c1 = _step_fast(
                    p1, s1, f1, bs1, bp1, c1, g1, ahead, flat, o1, seen, q1)
                p2, s2, f2, c2 = _step_fast(
                    p2, s2, f2, bs2, bp2, c2, g2, ahead, flat, o2, seen, q2)
                p3, s3, f3, c3 = _step_fast(
                    p3, s3, f3, bs3, bp3, c3, g3, ahead, flat, o3, seen, q3)
            u0 += blk
            u1 += blk
            u2 += blk
            u3 += blk
        else:
            for _ in range(blk):
                p0, s0, f0, u0, c0 = _step(
                    p0, s0, f0, u0, bs0, bp0, c0, g0, ahead, flat, o0, total, seen, q0)
                p1, s1, f1, u1, c1 = _step(
                    p1, s1, f1, u1, bs1, bp1, c1, g1, ahead, flat, o1, total, seen, q1)
                p2, s2, f2, u2, c2 = _step(
                    p2, s2, f2, u2, bs2, bp2, c2, g2, ahead, flat, o2, total, seen, q2)
                p3, s3, f3, u3, c3 = _step(
                    p3, s3, f3, u3, bs3, bp3, c3, g3, ahead, flat, o3, total, seen, q3)
        a0[0], a0[1], a0[2], a0[3], a0[9] = p0, s0, f0, u0, c0 & (f0 == bf0)
        a1[0], a1[1], a1[2], a1[3], a1[9] = p1, s1, f1, u1, c1 & (f1 == bf1)
        a2[0], a2[1], a2[2], a2[3], a2[9] = p2, s2, f2, u2, c2 & (f2 == bf2)
        a3[0], a3[1], a3[2], a3[3], a3[9] = p3, s3, f3, u3, c3 & (f3 == bf3)
        for k in range(LANES):
            if ant[k] < 0:
                continue
            t[k] += blk
            # Brent's cycle detection, in whole blocks: save the lane's state after 1, 2, 4, ...
            # blocks; every step compares with the saved one (the food at the block's end).
            # A loop of period P is seen within about P steps once the window (BLOCK << k)
            # exceeds P.
            st[k, 7] += 1
            if st[k, 7] >= st[k, 8]:
                st[k, 4] = st[k, 1]
                st[k, 5] = st[k, 0]
                st[k, 6] = st[k, 2]
                st[k, 8] <<= 1
                st[k, 7] = 0
            f = st[k, 2]
            if t[k] >= limit or f >= total or (stop_cycles and st[k, 9]):
                out_work[0] += t[k]
                i = lo + ant[k]
                out_food[i] = f
                # a loop that eats nothing would have run to the limit
                out_steps[i] = st[k, 3] if f >= total else limit
                t[k] = 0
                if nxt < n:
                    _load(k, nxt, st, g, off, soff, cells, offsets, starts)
                    ant[k] = nxt
                    nxt += 1
                else:
                    ant[k] = -1
                    soff[k] = sink
                    active -= 1


@njit(cache=True)
def _batch_chunk(c, tables, starts, food_cells, ahead, total, limit, stop_cycles, out_food,
                 out_steps, out_work):
    n = tables.shape[0]
    width = tables.shape[1] * 2
    flat = tables.reshape(n * width)
    lo = c * CHUNK
    hi = min(n, lo + CHUNK)
    offsets = np.arange(hi - lo) * width + lo * width
    # written, never read here
    seen = np.zeros((hi - lo + 1) * tables.shape[1] + 1, np.uint8)
    _run_chunk(flat, offsets, starts[lo:hi], lo, hi, food_cells, ahead, total, limit,
               stop_cycles, out_food, out_steps, out_work[c:c + 1], seen,
               1 + (hi - lo) * tables.shape[1])


@njit(cache=True)
def _programs_chunk(c, codes, lengths, food_cells, ahead, total, limit, stop_cycles, out_food,
                    out_steps, out_work, invalid, marks):
    # Compile the chunk's programs into one small local table right before running it: the
    # tables stay in cache, and no batch-wide padded table is ever built.
    n = codes.shape[0]
    lo = c * CHUNK
    hi = min(n, lo + CHUNK)
    offsets = np.empty(hi - lo, np.int64)
    size = 0
    for i in range(lo, hi):
        offsets[i - lo] = size
        size += 2 * lengths[i]
    flat = np.empty(max(size, 1), np.int32)
    scratch = np.empty((5, codes.shape[1]), np.int32)
    # states numbered by node (a leaf's state is its position): the states an ant entered
    # (`seen`) are then the positions of the leaves it ran, its marks without another pass
    starts = np.empty(hi - lo, np.int64)
    ok = np.zeros(hi - lo, np.bool_)
    for i in range(lo, hi):
        k = _compile_into(codes[i], lengths[i], flat, offsets[i - lo], scratch, True)
        starts[i - lo] = lengths[i] - 1  # the last leaf: its program has just ended
        ok[i - lo] = k > 0
        if k < 0:
            # not a complete tree, or a bad opcode: run a harmless one-state table, report it
            flat[offsets[i - lo]] = flat[offsets[i - lo] + 1] = 4
            starts[i - lo] = 0
            invalid[i] = k
    seen = np.zeros(size // 2 + codes.shape[1] + 2, np.uint8)
    _run_chunk(flat, offsets, starts, lo, hi, food_cells, ahead, total, limit, stop_cycles,
               out_food, out_steps, out_work[c:c + 1], seen, 1 + size // 2)
    if marks.shape[0] == 0:
        return
    for i in range(lo, hi):
        if ok[i - lo]:
            base = 1 + (offsets[i - lo] >> 1)
            row = marks[i]
            for k in range(lengths[i]):
                row[_U(k)] = seen[_U(base + k)]


@njit(cache=True, parallel=True)
def _run_batch(tables, starts, food_cells, ahead, total, limit, stop_cycles, out_food, out_steps,
               out_work):
    for c in prange((tables.shape[0] + CHUNK - 1) // CHUNK):
        _batch_chunk(c, tables, starts, food_cells, ahead, total, limit, stop_cycles, out_food,
                     out_steps, out_work)


@njit(cache=True, parallel=True)
def _run_programs(codes, lengths, food_cells, ahead, total, limit, stop_cycles, out_food, out_steps,
                  out_work, invalid, marks):
    for c in prange((codes.shape[0] + CHUNK - 1) // CHUNK):
        _programs_chunk(c, codes, lengths, food_cells, ahead, total, limit, stop_cycles,
                        out_food, out_steps, out_work, invalid, marks)


# One chunk gains nothing from threads, and on a loaded machine the idle thread's wait costs a
# lot (measured 8x on 60-ant batches at load 10): a batch of one chunk runs on the calling thread.
# (Not a serial copy of the parallel driver: Numba's cache would mix the two up.)


_AHEAD_CACHE: dict[tuple[int, int], np.ndarray] = {}


def _trail_arrays(trail: Trail):
    h, w = trail.grid.shape
    ahead = _AHEAD_CACHE.get((h, w))
    if ahead is None:
        ahead = _AHEAD_CACHE.setdefault((h, w), _ahead_table(h, w))
    return np.ascontiguousarray(trail.grid.reshape(-1), dtype=np.uint8), ahead


def run_programs(
    codes: np.ndarray,
    lengths: np.ndarray,
    trail: Trail,
    steps: int,
    stop_cycles: bool = True,
    stats: dict | None = None,
    marks: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate a padded batch of Koza programs (int16[B, L] prefix codes and lengths).

    Compiles and runs in one pass. Returns (food eaten int32[B], steps used int32[B]).
    With `stop_cycles` an ant caught in a loop that eats nothing is stopped early (its results are
    what it would have reached at the step limit). `stats["simulated_steps"]`, if given, gets
    the number of steps actually simulated. `marks` (uint8[B, L], zeros, if given) gets 1 at each
    leaf the ant ran (a change below a node with no marked leaf cannot change the run).
    """
    codes, lengths = check_batch(codes, lengths)
    n = codes.shape[0]
    out_food = np.zeros(n, np.int32)
    out_steps = np.zeros(n, np.int32)
    if steps < 0:
        raise ValueError("the step limit must be >= 0")
    if n == 0 or steps == 0:
        return out_food, out_steps
    cells, ahead = _trail_arrays(trail)
    work = np.zeros((n + CHUNK - 1) // CHUNK, np.int64)
    invalid = np.zeros(n, np.int64)  # a program's compile error (`_compile_into`), 0: none
    if marks is None:
        marks = np.zeros((0, codes.shape[1]), np.uint8)
    elif marks.shape != codes.shape or marks.dtype != np.uint8:
        raise ValueError("marks must be uint8 with the shape of codes")
    args = (codes, lengths, cells, ahead, trail.food, steps, stop_cycles, out_food, out_steps,
            work, invalid, marks)
    if n > CHUNK:
        _run_programs(*args)
    else:
        _programs_chunk(0, *args)
    if invalid.any():
        check_compiled(invalid)
    if stats is not None:
        stats["simulated_steps"] = int(work.sum())
    return out_food, out_steps


def run_tables(
    tables: np.ndarray,
    trail: Trail,
    steps: int,
    starts: np.ndarray | None = None,
    stop_cycles: bool = True,
    stats: dict | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate packed tables int32[B, S, 2] (start states `starts`, default 0).

    Returns (food eaten int32[B], steps used int32[B]); `stop_cycles` and `stats` as in
    `run_programs`.
    """
    tables = np.ascontiguousarray(tables, dtype=np.int32)
    if tables.ndim != 3 or tables.shape[2] != 2:
        raise ValueError("tables must have shape [batch, states, 2]")
    if steps < 0:
        raise ValueError("the step limit must be >= 0")
    n = tables.shape[0]
    if starts is None:
        starts = np.zeros(n, np.int64)
    starts = np.ascontiguousarray(starts, dtype=np.int64)
    out_food = np.zeros(n, np.int32)
    out_steps = np.zeros(n, np.int32)
    if n == 0 or steps == 0:
        return out_food, out_steps
    cells, ahead = _trail_arrays(trail)
    work = np.zeros((n + CHUNK - 1) // CHUNK, np.int64)
    args = (tables, starts, cells, ahead, trail.food, steps, stop_cycles, out_food, out_steps, work)
    if n > CHUNK:
        _run_batch(*args)
    else:
        _batch_chunk(0, *args)
    if stats is not None:
        stats["simulated_steps"] = int(work.sum())
    return out_food, out_steps


def evaluate_tables(actions: np.ndarray, nexts: np.ndarray, starts: np.ndarray, trail: Trail,
                    steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Unpacked form: action int[B,S,2], next int[B,S,2], start int[B]."""
    from evorobo.tasks.ant.programs import pack_tables

    return run_tables(pack_tables(actions, nexts), trail, steps, starts)

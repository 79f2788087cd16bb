"""Koza's artificial-ant programs and their compilation to Mealy finite-state machines.

A program restarts from its root whenever it finishes. Between two action leaves no action runs, so
the food-ahead bit cannot change: the leaf that runs next depends only on the leaf that ran last and
the bit. The states of the machine are therefore the program's action leaves (Koza's ant: an action
leaf is one time step). State ``k`` means "leaf ``k`` has just run", leaves numbered in prefix
order; the last leaf in prefix order always ends the program, so "it has just run" is the same as
"nothing has run yet" and it is renumbered to be the start state 0.

Kernel tables are int32 entries indexed ``[state, food_bit]``, packed as ``next_state << 3 | code``
where ``code`` = ``moves << 2 | turn`` (move: 4, left: 3, right: 1; turn is added to the heading
mod 4), so the kernel steps without branches. Actions are 0 move, 1 left, 2 right; use
`pack_tables` / `unpack_tables` rather than the bits.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from evorobo.genomes.gp import CODE_DTYPE, Primitive, PrimitiveSet

ACTIONS = ("move", "left", "right")
MOVE, LEFT, RIGHT = 0, 1, 2

ANT_PSET = PrimitiveSet(
    [
        Primitive("if-food-ahead", "act", ("act", "act"), aliases=("if_food_ahead", "iffoodahead")),
        Primitive("progn2", "act", ("act", "act"), aliases=("prog2",)),
        Primitive("progn3", "act", ("act", "act", "act"), aliases=("prog3",)),
        Primitive("move", "act", aliases=("forward",)),
        Primitive("left", "act", aliases=("turn-left",)),
        Primitive("right", "act", aliases=("turn-right",)),
    ],
    root_type="act",
)
OP_IF, OP_PROGN2, OP_PROGN3, OP_MOVE = 0, 1, 2, 3  # leaves are OP_MOVE + action
_U = np.uint64  # an index that cannot be negative
_ARITY = np.array([2, 2, 3, 0, 0, 0], dtype=np.int64)
N_OPS = len(_ARITY)
BAD_OPCODE = -2  # what the compiler returns for a program with an opcode outside ANT_PSET
ENCODE = np.array([4, 3, 1], dtype=np.int32)  # action -> moves << 2 | turn
OPCODE_ERROR = "opcode out of range for the ant's primitive set"
DECODE = np.array([-1, 2, -1, 1, 0, -1, -1, -1], dtype=np.int8)  # code -> action

# The published Santa Fe solution (Koza 1992; Fig. 2 of the memory chapter).
KOZA_SANTAFE = (
    "(if-food-ahead (move) (progn3 (left) (progn2 (if-food-ahead (move) (right)) "
    "(progn2 (right) (progn2 (left) (right)))) (progn2 (if-food-ahead (move) (left)) (move))))"
)


def parse_program(text: str) -> np.ndarray:
    """An ant program's S-expression as prefix code (`ANT_PSET`); a broken one is a
    `ParseError`."""
    return ANT_PSET.parse(text)


def program_text(code: np.ndarray) -> str:
    """The S-expression of an ant program's prefix code."""
    return ANT_PSET.to_text(code)


@njit(cache=True)
def _compile_into(code, n, table, base, scratch, by_node=False):
    """Write the packed Mealy table of `code[:n]` into `table[base:]` (row-major [state, bit]).

    `scratch` is int32[5, >= n]. Two linear passes; returns the number of states (leaves), -1
    if `code[:n]` is not one complete tree, or BAD_OPCODE if it holds an opcode outside the
    primitive set (checked here, in the pass that reads every opcode anyway, so that no table
    lookup reads past its end).

    `by_node`: a leaf's state is its position in `code` instead (the table then has n rows, the
    functions' rows unwritten, and the machine starts in state n - 1, the last leaf): the
    kernel's numbering, so that the states an ant entered are the positions of the leaves it ran.
    """
    end = scratch[0]  # one past the subtree at i
    first0 = scratch[1]  # the leaf that runs first when the subtree at i starts, food bit 0
    first1 = scratch[2]  # ... food bit 1
    rank = scratch[3]  # leaves counted from the end (1 = last leaf); the reverse pass's stack
    cont = scratch[4]  # where execution goes after the subtree at i (0: back to the root)
    # Indices are cast to unsigned (`_U`): Numba then adds no negative-index wraparound to
    # each access.
    # Reverse pass: children of i are on the stack (in `cont`), first child on top.
    sp = 0
    n_leaves = 0
    for i in range(n - 1, -1, -1):
        ui = _U(i)
        op = code[ui]
        if _U(op) >= _U(N_OPS):  # negative opcodes wrap round to large unsigned ones
            return BAD_OPCODE
        a = _ARITY[_U(op)]
        if a == 0:
            end[ui] = i + 1
            first0[ui] = i
            first1[ui] = i
            n_leaves += 1
            rank[ui] = n_leaves
        else:
            if sp < a:
                return -1  # a function without all its arguments
            sp -= a
            end[ui] = end[_U(cont[_U(sp)])]
            c0 = cont[_U(sp + a - 1)]
            first1[ui] = first1[_U(c0)]
            # (if-food-ahead food-branch no-food-branch); a progn starts with its first child
            first0[ui] = first0[_U(cont[_U(sp + a - 2)])] if op == OP_IF else first0[_U(c0)]
        cont[_U(sp)] = i
        sp += 1
    if sp != 1:
        return -1  # not one complete tree
    # Forward pass: parents come before children, so cont[i] is known on reaching i. A leaf's
    # state is its prefix number, rotated so that the last leaf (it ends the program, like the
    # start) is state 0: state = n_leaves - rank + 1, and n_leaves -> 0 (no division: it was
    # the compiler's main cost).
    cont[0] = 0
    for i in range(n):
        ui = _U(i)
        op = code[ui]
        a = _ARITY[_U(op)]
        if a != 0:
            c = i + 1
            for j in range(a):
                nxt = end[_U(c)]
                cont[_U(c)] = nxt if (op != OP_IF and j < a - 1) else cont[ui]
                c = nxt
            continue
        t = _U(cont[ui])
        l0 = _U(first0[t])
        l1 = _U(first1[t])
        if by_node:
            s, s0, s1 = i, first0[t], first1[t]  # (not l0, l1: unsigned)
        else:
            s = n_leaves - rank[ui] + 1
            s = 0 if s == n_leaves else s
            s0 = n_leaves - rank[l0] + 1
            s1 = n_leaves - rank[l1] + 1
            s0 = 0 if s0 == n_leaves else s0
            s1 = 0 if s1 == n_leaves else s1
        table[_U(base + s * 2)] = (s0 << 3) | ENCODE[_U(code[l0] - OP_MOVE)]
        table[_U(base + s * 2 + 1)] = (s1 << 3) | ENCODE[_U(code[l1] - OP_MOVE)]
    return n_leaves


def compile_program(code: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(action int8[S,2], next int32[S,2]) of one program; start state 0."""
    code = np.ascontiguousarray(code, dtype=CODE_DTYPE)
    n = len(code)
    flat = np.zeros(2 * n, dtype=np.int32)
    s = _compile_into(code, n, flat, 0, np.empty((5, n), np.int32))
    if s == BAD_OPCODE:
        raise ValueError(OPCODE_ERROR)
    if s < 0:
        raise ValueError("not a complete program")
    return unpack_tables(flat[: 2 * s].reshape(s, 2))


@njit(cache=True, parallel=True)
def _compile_batch(codes, lengths, tables, n_states):
    n = codes.shape[0]
    flat = tables.reshape(n, tables.shape[1] * 2)
    for b in prange(n):
        scratch = np.empty((5, codes.shape[1]), np.int32)
        n_states[b] = _compile_into(codes[b], lengths[b], flat[b], 0, scratch)


def compile_population(codes: np.ndarray, lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kernel tables int32[B, S, 2] and state counts int32[B] of a padded batch of programs.

    S is the longest program's length, an upper bound on its number of leaves.
    """
    codes, lengths = check_batch(codes, lengths)
    width = max(int(lengths.max()) if len(lengths) else 1, 1)
    tables = np.zeros((codes.shape[0], width, 2), dtype=np.int32)
    n_states = np.zeros(codes.shape[0], dtype=np.int32)
    _compile_batch(codes, lengths, tables, n_states)
    check_compiled(n_states)
    return tables, n_states


def check_compiled(n_states: np.ndarray) -> None:
    """Raise the `ValueError` that a batch's compile results (`_compile_into`'s, per program)
    call for: an opcode out of range first, then the first program that is not one tree."""
    if (n_states == BAD_OPCODE).any():
        raise ValueError(OPCODE_ERROR)
    if (n_states < 0).any():
        raise ValueError(f"program {int(np.argmax(n_states < 0))} is not a complete tree")


def check_batch(codes: np.ndarray, lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Contiguous int16 codes and int64 lengths, checked so the Numba code cannot read past them:
    lengths in 1..width (opcodes and completeness are checked while compiling)."""
    codes = np.ascontiguousarray(codes, dtype=CODE_DTYPE)
    lengths = np.ascontiguousarray(lengths, dtype=np.int64)
    if codes.ndim != 2 or lengths.shape != (codes.shape[0],):
        raise ValueError("codes must be [batch, width] with one length per program")
    if len(lengths) and (lengths.min() < 1 or lengths.max() > codes.shape[1]):
        raise ValueError("lengths must be in 1..codes.shape[1]")
    return codes, lengths


def pack_tables(actions: np.ndarray, nexts: np.ndarray) -> np.ndarray:
    """Pack action/next arrays (any leading shape, last two dims [S, 2]) into kernel tables."""
    return (np.asarray(nexts, dtype=np.int32) << 3) | ENCODE[np.asarray(actions, dtype=np.int64)]


def unpack_tables(tables: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(action int8, next int32) arrays of packed kernel tables."""
    tables = np.asarray(tables, dtype=np.int32)
    return DECODE[tables & 7], (tables >> 3).astype(np.int32)

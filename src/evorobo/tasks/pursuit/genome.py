"""The intelligence gene (typed GP decision tree) and its exact (L, R) -> action table.

Types: `bool` (sensor nodes L, R; AND, OR, NOT) and `action` (the five motor nodes; IF takes a
bool condition and two action branches). With two one-bit sensors every tree is a function
{0,1}^2 -> action, so it compiles exactly to a 4-entry table indexed 2*L + R
(keys "00", "01", "10", "11": L then R).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from evorobo.errors import ParseError, UserError
from evorobo.genomes.gp import Primitive, PrimitiveSet
from evorobo.tasks.pursuit.model import ACTIONS

if TYPE_CHECKING:
    from collections.abc import Iterable

    from numpy.typing import ArrayLike

PSET = PrimitiveSet(
    [
        Primitive("IF", "action", ("bool", "action", "action")),
        Primitive("AND", "bool", ("bool", "bool")),
        Primitive("OR", "bool", ("bool", "bool")),
        Primitive("NOT", "bool", ("bool",)),
        Primitive("L", "bool"),
        Primitive("R", "bool"),
        *(Primitive(a, "action") for a in ACTIONS),
    ],
    root_type="action",
)
IF, AND, OR, NOT, L, R = range(6)
FIRST_ACTION = 6  # primitive id of MOVE_F; action = id - FIRST_ACTION
TABLE_KEYS = ("00", "01", "10", "11")


def parse_tree(text: str) -> np.ndarray:
    """A decision tree's S-expression as prefix code; a broken one is a `ParseError` saying so."""
    try:
        return PSET.parse(text)
    except ParseError as exc:
        raise ParseError(f"bad tree: {exc}") from None


def table_of(code: ArrayLike) -> np.ndarray:
    """Reference compiler: evaluate the tree on the four sensor states (plain recursion).
    A tree nested deeper than Python's recursion allows goes to the iterative batch compiler
    (the two agree on every tree; the tests check it)."""
    arr = np.asarray(code)
    if PSET.depth(arr) > 200:
        return compile_tables(arr[None, :].astype(np.int16), np.array([len(arr)], np.int64))[0]
    code = [int(c) for c in arr]

    def ev(i, l, r):  # -> (value, next index)
        op = code[i]
        if op == IF:
            c, j = ev(i + 1, l, r)
            a, j = ev(j, l, r)
            b, j = ev(j, l, r)
            return (a if c else b), j
        if op in (AND, OR):
            a, j = ev(i + 1, l, r)
            b, j = ev(j, l, r)
            return ((a and b) if op == AND else (a or b)), j
        if op == NOT:
            a, j = ev(i + 1, l, r)
            return (not a), j
        if op == L:
            return bool(l), i + 1
        if op == R:
            return bool(r), i + 1
        return op - FIRST_ACTION, i + 1

    return np.array([ev(0, s >> 1, s & 1)[0] for s in range(4)], dtype=np.int8)


def table_json(table: Iterable[int]) -> dict[str, str]:
    """A decision table as {"LR": action} for each sensor state."""
    return {k: ACTIONS[int(a)] for k, a in zip(TABLE_KEYS, table)}


@njit(cache=True)
def compile_tables(codes: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Batch compiler over padded prefix codes int16[n, maxlen]: a reverse-scan stack machine."""
    n = codes.shape[0]
    out = np.empty((n, 4), dtype=np.int8)
    stack = np.empty(codes.shape[1] + 1, dtype=np.int64)
    for i in range(n):
        for s in range(4):
            lv = s >> 1
            rv = s & 1
            top = 0
            for p in range(lengths[i] - 1, -1, -1):
                op = codes[i, p]
                if op == IF:
                    c = stack[top - 1]
                    a = stack[top - 2]
                    b = stack[top - 3]
                    top -= 3
                    stack[top] = a if c else b
                    top += 1
                elif op == AND or op == OR:
                    a = stack[top - 1]
                    b = stack[top - 2]
                    top -= 2
                    stack[top] = (a & b) if op == AND else (a | b)
                    top += 1
                elif op == NOT:
                    stack[top - 1] = 1 - stack[top - 1]
                elif op == L:
                    stack[top] = lv
                    top += 1
                elif op == R:
                    stack[top] = rv
                    top += 1
                else:
                    stack[top] = op - FIRST_ACTION
                    top += 1
            out[i, s] = stack[0]
    return out


def parse_morph(text: str) -> np.ndarray:
    """`--morph` text (six comma-separated numbers) as a morphology within its bounds; anything
    else is a `UserError`."""
    from evorobo.tasks.pursuit.model import check_morph

    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        raise UserError(f"bad --morph {text!r}: expected 6 comma-separated numbers") from None
    return check_morph(vals)

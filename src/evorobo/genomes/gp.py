"""Typed GP trees stored as prefix arrays.

A tree is a 1-D ``int16`` array of primitive ids in prefix (Polish) order. A `PrimitiveSet` gives
each id its name, return type and argument types, so arity and types are looked up, never stored
in the tree. This representation is what the Numba kernels and the variation operators work on.

Text form: S-expressions. Functions are written ``(name arg ...)``; terminals ``name`` or
``(name)``. Names are case-insensitive; aliases are accepted on input, the canonical name is
printed.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from evorobo.errors import ParseError

CODE_DTYPE = np.int16


@dataclass(frozen=True)
class Primitive:
    """One GP primitive: its name, return type and argument types (a terminal has none), and names
    it may also be written as."""
    name: str
    ret: str
    args: tuple[str, ...] = ()
    aliases: tuple[str, ...] = field(default=())

    @property
    def arity(self) -> int:
        return len(self.args)


class PrimitiveSet:
    """An ordered set of typed primitives; ids are positions in the list."""

    def __init__(self, primitives: list[Primitive], root_type: str):
        if not primitives:
            raise ValueError("a primitive set needs at least one primitive")
        self.primitives = tuple(primitives)
        self.root_type = root_type
        self.types = tuple(
            sorted({p.ret for p in primitives} | {a for p in primitives for a in p.args})
        )
        if root_type not in self.types:
            raise ValueError(f"root type {root_type!r} is not produced by any primitive")
        self.type_id = {t: i for i, t in enumerate(self.types)}
        self.by_name: dict[str, int] = {}
        for i, p in enumerate(primitives):
            for alias in (p.name, *p.aliases):
                key = alias.lower()
                if key in self.by_name:
                    raise ValueError(f"duplicate primitive name {alias!r}")
                self.by_name[key] = i
        n = len(primitives)
        max_arity = max(p.arity for p in primitives)
        # Arrays for Numba code: arity, return type id, argument type ids (-1 padded).
        self.arity = np.array([p.arity for p in primitives], dtype=np.int64)
        self.ret = np.array([self.type_id[p.ret] for p in primitives], dtype=np.int64)
        self.arg_types = np.full((n, max(max_arity, 1)), -1, dtype=np.int64)
        for i, p in enumerate(primitives):
            for k, a in enumerate(p.args):
                self.arg_types[i, k] = self.type_id[a]
        self.min_height = _min_heights(self)

    def __len__(self) -> int:
        return len(self.primitives)

    def id(self, name: str) -> int:
        return self.by_name[name.lower()]

    def names_of_type(self, type_name: str) -> list[str]:
        return [p.name for p in self.primitives if p.ret == type_name]

    # -- text form -----------------------------------------------------------------------
    def parse(self, text: str, root_type: str | None = None) -> np.ndarray:
        return _Parser(self, text).parse(root_type or self.root_type)

    def to_text(self, code: np.ndarray) -> str:
        out: list[str] = []
        stack: list[int] = []  # arguments still owed by each open function
        for op in np.asarray(code).tolist():
            p = self.primitives[op]
            if p.arity:
                out.append(f"({p.name}")
                stack.append(p.arity)
            else:
                out.append(p.name)
                while stack:
                    stack[-1] -= 1
                    if stack[-1]:
                        break
                    stack.pop()
                    out[-1] += ")"
        return " ".join(out)

    # -- structure -----------------------------------------------------------------------
    def subtree_end(self, code: np.ndarray, start: int) -> int:
        """Index one past the subtree that starts at `start`."""
        need = 1
        i = start
        while need:
            need += int(self.arity[code[i]]) - 1
            i += 1
        return i

    def depth(self, code: np.ndarray) -> int:
        """Depth of the tree; a single terminal has depth 0 (Koza's convention)."""
        best = 0
        stack: list[int] = []  # remaining args at each level
        for op in np.asarray(code).tolist():
            d = len(stack)
            best = max(best, d)
            a = int(self.arity[op])
            if a:
                stack.append(a)
            else:
                while stack:
                    stack[-1] -= 1
                    if stack[-1]:
                        break
                    stack.pop()
        return best

    def check(self, code: np.ndarray, root_type: str | None = None) -> None:
        """Raise ValueError unless `code` is one complete, well-typed tree."""
        code = np.asarray(code)
        want = [self.type_id[root_type or self.root_type]]
        for i, op in enumerate(code.tolist()):
            if not want:
                raise ValueError(f"trailing nodes after position {i}")
            if not 0 <= op < len(self):
                raise ValueError(f"unknown primitive id {op} at position {i}")
            t = want.pop()
            if self.ret[op] != t:
                raise ValueError(f"type mismatch at position {i}")
            a = int(self.arity[op])
            want.extend(int(x) for x in self.arg_types[op, :a][::-1])
        if want:
            raise ValueError("incomplete tree")


def _min_heights(pset: PrimitiveSet) -> np.ndarray:
    """Smallest depth of a complete tree rooted at each type (a large value if none exists)."""
    big = 1 << 20
    h = np.full(len(pset.types), big, dtype=np.int64)
    changed = True
    while changed:
        changed = False
        for i in range(len(pset)):
            a = int(pset.arity[i])
            cand = 0 if a == 0 else 1 + max(int(h[pset.arg_types[i, k]]) for k in range(a))
            t = pset.ret[i]
            if cand < h[t]:
                h[t] = cand
                changed = True
    return h


_TOKEN = re.compile(r"\s*(?:(\()|(\))|([^\s()]+))")


class _Parser:
    def __init__(self, pset: PrimitiveSet, text: str):
        self.pset = pset
        self.text = text
        self.tokens: list[tuple[str, int]] = []  # (token, 1-based column)
        pos = 0
        while pos < len(text):
            m = _TOKEN.match(text, pos)
            if m is None:  # only trailing whitespace is left
                break
            tok = m.group(1) or m.group(2) or m.group(3)
            if tok is None:
                break
            self.tokens.append((tok, m.start(m.lastindex or 0) + 1))  # (a group matched)
            pos = m.end()
        self.i = 0
        self.out: list[int] = []

    def _expected(self, type_id: int) -> str:
        t = self.pset.types[type_id]
        names = self.pset.names_of_type(t)
        return f"{t} ({', '.join(names)})" if len(self.pset.types) > 1 else ", ".join(names)

    def _fail(self, what: str) -> ParseError:
        if self.i < len(self.tokens):
            tok, col = self.tokens[self.i]
            return ParseError(f"column {col}: expected {what}, found {tok!r}")
        return ParseError(f"column {len(self.text) + 1}: expected {what}, found end of input")

    def parse(self, root_type: str) -> np.ndarray:
        if not self.tokens:
            raise ParseError("empty program")
        self._expr(self.pset.type_id[root_type])
        if self.i < len(self.tokens):
            raise self._fail("end of program")
        return np.array(self.out, dtype=CODE_DTYPE)

    def _symbol(self, type_id: int) -> int:
        if self.i >= len(self.tokens) or self.tokens[self.i][0] in "()":
            raise self._fail(self._expected(type_id))
        tok, _ = self.tokens[self.i]
        op = self.pset.by_name.get(tok.lower())
        if op is None:
            raise self._fail(self._expected(type_id))
        if self.pset.ret[op] != type_id:
            raise self._fail(self._expected(type_id))
        self.i += 1
        return op

    def _expr(self, type_id: int) -> None:
        # An explicit stack, not recursion: a program nested thousands deep is parsed (or
        # refused with its column) like any other, never a RecursionError.
        todo: list[tuple[str, int, Primitive | None, int]] = [("expr", type_id, None, 0)]
        while todo:
            kind, tid, p, k = todo.pop()
            if kind == "close":
                assert p is not None  # a "close" or an "arg" has its primitive
                if self.i >= len(self.tokens) or self.tokens[self.i][0] != ")":
                    raise self._fail(f"')' closing {p.name} (it takes {p.arity} arguments)")
                self.i += 1
                continue
            if kind == "arg" and self.i < len(self.tokens) and self.tokens[self.i][0] == ")":
                assert p is not None
                raise self._fail(f"argument {k + 1} of {p.name}: {self._expected(tid)}")
            if self.i < len(self.tokens) and self.tokens[self.i][0] == "(":
                self.i += 1
                op = self._symbol(tid)
                self.out.append(op)
                q = self.pset.primitives[op]
                todo.append(("close", -1, q, 0))
                for j in range(len(q.args) - 1, -1, -1):
                    todo.append(("arg", self.pset.type_id[q.args[j]], q, j))
            else:
                start = self.i
                op = self._symbol(tid)
                q = self.pset.primitives[op]
                if q.arity:
                    self.i = start
                    raise self._fail(f"'(' before {q.name}, which takes {q.arity} arguments")
                self.out.append(op)

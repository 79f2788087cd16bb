"""Typed GP trees as a genome space: a padded int16 population plus lengths, varied in Numba."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.genomes import gp_ops, gp_tables
from evorobo.genomes.gp import CODE_DTYPE, PrimitiveSet
from evorobo.genomes.rand import draw_seed
from evorobo.genomes.rows import put_rows, take_rows
from evorobo.genomes.space import OP_MUTATE, SpaceBase

_NO_MARKS = np.zeros((0, 1), np.uint8)
INIT_DEPTHS = ("ramped", "random")
CROSSOVER_POINTS = ("koza", "deap")


@dataclass(frozen=True)
class GPConfig:
    """`[genome] kind = "gp"` keys. Defaults are Koza's (1992): depth limit 17, ramped
    half-and-half over depths 2..6, crossover points 90 % internal nodes. Koza had no size limit;
    `max_size` is a hard limit on nodes that rarely binds at depth 17 in 51 generations."""

    max_depth: int = param(17, min=0, max=64, help="hard depth limit (terminal = 0)")
    max_size: int = param(1000, min=1, max=32000, help="hard limit on nodes")
    init_min_depth: int = param(2, min=0, max=64)
    init_max_depth: int = param(6, min=0, max=64)
    init_depths: str = param("ramped", choices=INIT_DEPTHS, omit_default=True,
                             help="ramped: tree i gets depth init_min_depth + i mod the ramp's "
                                  "length, full and grow alternating by ramp (Koza's equal "
                                  "shares); random: each tree draws its depth uniformly from "
                                  "the ramp and full or grow with probability 1/2 (DEAP's "
                                  "genHalfAndHalf)")
    internal_prob: float = param(0.9, min=0.0, max=1.0,
                                 help="probability a crossover point is an internal node")
    crossover_points: str = param("koza", choices=CROSSOVER_POINTS, omit_default=True,
                                  help="koza: each parent's point is any node, the root "
                                       "included, internal with probability internal_prob, "
                                       "the other kind where it has none of the drawn one; "
                                       "deap: DEAP's cxOnePointLeafBiased (never the root; "
                                       "each parent draws its kind and a node of it below "
                                       "its root; where either has none, or is one node, "
                                       "nothing is crossed and both children are copies)")
    mutation_depth: int = param(4, min=0, max=64, help="depth of subtrees grown by mutation")
    point_mutation: float = param(0.0, min=0.0, max=1.0,
                                  help="share of mutations that are point mutations")
    crossover_tries: int = param(1, min=1, max=100,
                                 help="draws of crossover points before a child that breaks a "
                                      "limit is replaced by its parent")

    def validate(self) -> None:
        if self.init_min_depth > self.init_max_depth:
            raise UserError(f"genome.init_min_depth: must be <= genome.init_max_depth "
                            f"({self.init_max_depth}), found {self.init_min_depth}")
        if self.max_size < self.init_min_depth + 1:
            raise UserError(f"genome.max_size: {self.max_size} is too small for "
                            f"genome.init_min_depth {self.init_min_depth} (a tree that deep has "
                            f"at least {self.init_min_depth + 1} nodes)")
        if self.init_max_depth > self.max_depth:
            raise UserError(f"genome.init_max_depth: must be <= genome.max_depth "
                            f"({self.max_depth}), found {self.init_max_depth}")


@dataclass
class GPPop:
    """A population of GP trees as prefix codes, with what variation learnt about each child."""
    code: np.ndarray  # int16[n, W], W >= the longest tree (<= max_size), zero padded
    length: np.ndarray  # int32[n]
    # Set by variation only: child i is identical to its parent (lets the loop reuse scores of
    # a deterministic task), or (`inherits`) differs only in nodes its parent's evaluation did
    # not go through (`marks`), so it scores as its parent (reused too, but counted as an
    # evaluation: it is a new genome, scored by that inference instead of a simulation).
    unchanged: np.ndarray | None = None
    inherits: np.ndarray | None = None
    # uint8[n, W] or None: the leaves each genome's score depends on, an evaluator's by-product
    # (`Evaluation.extra["gp_marks"]`: the ant marks the leaves it ran; a subtree with none of
    # them can change without changing the score). Kept with the population, never in
    # checkpoints: without it (after a resume) every changed child is evaluated, with the same
    # results.
    marks: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.length)


def _trimmed(code: np.ndarray, length: np.ndarray, marks: np.ndarray | None = None) -> GPPop:
    """Drop padding columns beyond the longest tree (contiguous, so kernels need no copy)."""
    w = int(length.max()) if len(length) else 1
    return GPPop(np.ascontiguousarray(code[:, :w]), length,
                 marks=None if marks is None else np.ascontiguousarray(marks[:, :w]))


class GPSpace(SpaceBase):
    """Strongly typed GP trees over a `PrimitiveSet`: ramped half-and-half, subtree crossover and
    mutation under Koza's limits (Numba kernels), text and JSON."""
    def __init__(self, pset: PrimitiveSet, config: GPConfig | None = None,
                 root_type: str | None = None):
        self.pset = pset
        self.cfg = config or GPConfig()
        self.root = pset.type_id[root_type or pset.root_type]
        c = self.cfg
        (self.arity, self.ret, self.argt, self.pmin, self.tmin, self.by_type, self.n_by_type,
         self.alt, self.n_alt) = gp_tables.tables(pset, c.max_depth)
        self.minh = np.asarray(pset.min_height, np.int64)
        names = [p.name.encode() for p in pset.primitives]
        self._name_bytes = np.frombuffer(b"".join(names), np.uint8).copy()
        self._name_off = np.cumsum([0] + [len(b) for b in names]).astype(np.int64)
        self._name_max = max(len(b) for b in names)
        self._text_cache: tuple[bytes, str] = (b"", "")
        if self.minh[self.root] > c.max_depth:
            raise UserError(f"genome.max_depth: {c.max_depth} is too small, the smallest tree has "
                            f"depth {self.minh[self.root]}")
        if self.tmin[self.root, c.max_depth] > c.max_size:
            raise UserError(f"genome.max_size: {c.max_size} is too small, the smallest tree has "
                            f"{self.tmin[self.root, c.max_depth]} nodes")
        # A tree of depth d has at least 1 + d * (smallest function arity) nodes.
        amin = min((q.arity for q in pset.primitives if q.arity), default=1)
        need = 1 + c.init_min_depth * amin
        if need > c.max_size:
            raise UserError(f"genome.max_size: {c.max_size} is too small for "
                            f"genome.init_min_depth {c.init_min_depth} (a tree that deep has at "
                            f"least {need} nodes)")

    # -- making and varying ---------------------------------------------------------------
    def bytes_per_genome(self) -> int:
        """The most memory one genome takes while a generation runs (`evorobo.runs.memory_check`):
        its code row as made and varied, padded to max_size, its length and unchanged flag."""
        return self.cfg.max_size * np.dtype(CODE_DTYPE).itemsize + 4 + 1

    def init_population(self, n: int, rng: np.random.Generator) -> GPPop:
        c = self.cfg
        code = np.zeros((n, c.max_size), CODE_DTYPE)
        length = np.zeros(n, np.int32)
        gp_ops.init_population(n, draw_seed(rng), self.root, c.init_min_depth, c.init_max_depth,
                               c.max_size, self.arity, self.argt, self.pmin, self.tmin,
                               self.by_type, self.n_by_type, int(self.minh[self.root]), code,
                               length, c.init_depths == "random")
        return _trimmed(code, length)

    def vary_ops(self, parents: GPPop, ops: np.ndarray, rng: np.random.Generator) -> GPPop:
        return self.vary_selected(parents, np.arange(len(parents)), ops, rng)

    def vary_selected(self, pop: GPPop, idx: np.ndarray, ops: np.ndarray,
                      rng: np.random.Generator) -> GPPop:
        """`vary_ops(take(pop, idx), ops, rng)` without copying the parents first."""
        c = self.cfg
        parents = pop
        idx = np.ascontiguousarray(idx, np.int64)
        n = len(idx)
        ops = np.asarray(ops, np.int8)
        # widest possible child: a crossover child has < both parents' nodes; a mutant <= max_size
        width = c.max_size if (ops == OP_MUTATE).any() else min(c.max_size,
                                                                  2 * parents.code.shape[1])
        # scratch rows (only their first out_len[i] entries are written), then cut to size
        out = np.empty((n, width), CODE_DTYPE)
        out_len = np.zeros(n, np.int32)
        same = np.zeros(n, np.bool_)
        inherit = np.zeros(n, np.bool_)
        marks = parents.marks
        if marks is None or marks.shape != parents.code.shape:
            marks, out_marks = _NO_MARKS, _NO_MARKS
        else:
            out_marks = np.empty((n, width), np.uint8)
        gp_ops.vary_population(parents.code, parents.length, idx, ops,
                               draw_seed(rng), c.max_depth, c.max_size, c.internal_prob,
                               c.mutation_depth, c.point_mutation, c.crossover_tries,
                               c.crossover_points == "deap", self.arity,
                               self.ret, self.argt, self.pmin, self.tmin, self.by_type,
                               self.n_by_type, self.alt, self.n_alt, self.minh, out, out_len,
                               same, marks, out_marks, inherit)
        code, kid_marks = gp_ops.compact(out, out_len, same | inherit, out_marks)
        return GPPop(code, out_len, unchanged=same,
                     inherits=None if out_marks is _NO_MARKS else inherit,
                     marks=None if out_marks is _NO_MARKS else kid_marks)

    def absorb(self, pop: GPPop, rows: np.ndarray | None, extra: dict) -> None:
        """Keep an evaluation's `extra["gp_marks"]` (uint8[m, >= W]) with `pop`: for all of it
        (rows None), or for `rows` when the others' marks are known (from variation)."""
        m = extra.get("gp_marks")
        if m is None:
            return
        m = np.asarray(m, np.uint8)
        w = pop.code.shape[1]
        if rows is None:
            marks = np.zeros(pop.code.shape, np.uint8)
            marks[:, :min(w, m.shape[1])] = m[:, :w]
            pop.marks = marks
        elif pop.marks is not None:
            rows = np.asarray(rows, np.int64)
            if m.shape[0] != len(rows):
                raise ValueError(f"absorb: {m.shape[0]} rows of marks for {len(rows)} genomes")
            put_rows(pop.marks, rows, m)

    # -- bookkeeping ----------------------------------------------------------------------
    def take(self, pop: GPPop, idx: np.ndarray) -> GPPop:
        """Genomes idx, the padding cut to the longest of them (one contiguous copy)."""
        idx = np.asarray(idx, np.int64)
        marks = pop.marks
        if marks is not None and marks.shape != pop.code.shape:  # not from this population
            length = pop.length[idx]
            w = max(int(length.max()), 1) if len(idx) else 1
            return GPPop(pop.code[idx, :w], length, marks=marks[idx, :w])
        code, length, kept = take_rows(pop.code, pop.length, _NO_MARKS if marks is None else
                                       marks, idx)
        return GPPop(code, length, marks=None if marks is None else kept)

    def size(self, pop: GPPop) -> int:
        return len(pop.length)

    def sizes(self, pop: GPPop) -> np.ndarray:
        return pop.length.astype(np.int64)

    def depths(self, pop: GPPop) -> np.ndarray:
        return gp_ops.batch_depths(pop.code, pop.length, self.arity)

    def tree(self, pop: GPPop, i: int) -> np.ndarray:
        return pop.code[i, : pop.length[i]]

    def to_text(self, pop: GPPop, i: int) -> str:
        tree = self.tree(pop, i)
        key = tree.tobytes()
        cached_key, cached_text = self._text_cache  # one read: safe if threads share the space
        if key == cached_key:  # the loop asks twice per generation (text and JSON)
            return cached_text
        buf = np.empty(len(tree) * (self._name_max + 3) + 1, np.uint8)
        k = gp_ops.render(tree, len(tree), self.arity, self._name_bytes, self._name_off, buf)
        text = buf[:k].tobytes().decode()
        self._text_cache = (key, text)
        return text

    def to_json(self, pop: GPPop, i: int) -> object:
        return {"tree": self.to_text(pop, i)}

    def from_json(self, obj: Any) -> GPPop:
        text = obj.get("tree") if isinstance(obj, dict) else obj
        if not isinstance(text, str):
            raise UserError("a GP genome must be {\"tree\": \"(s-expression)\"}")
        return self.from_trees([self.pset.parse(text)])

    def from_trees(self, trees: list[np.ndarray]) -> GPPop:
        c = self.cfg
        code = np.zeros((len(trees), c.max_size), CODE_DTYPE)
        length = np.zeros(len(trees), np.int32)
        for i, t in enumerate(trees):
            if len(t) > c.max_size:
                raise UserError(f"a tree of {len(t)} nodes exceeds genome.max_size {c.max_size}")
            if self.pset.depth(t) > c.max_depth:
                raise UserError(f"a tree of depth {self.pset.depth(t)} exceeds genome.max_depth "
                                f"{c.max_depth}")
            code[i, : len(t)] = t
            length[i] = len(t)
        return GPPop(code, length)

    def to_arrays(self, pop: GPPop) -> dict[str, np.ndarray]:
        w = int(pop.length.max()) if len(pop) else 0
        return {"code": pop.code[:, :w].copy(), "length": pop.length.copy()}

    def from_arrays(self, arrays: dict[str, np.ndarray]) -> GPPop:
        code = np.ascontiguousarray(arrays["code"], CODE_DTYPE)
        length = np.asarray(arrays["length"], np.int32)
        if code.ndim != 2 or len(code) != len(length) or (
                len(length) and (length.min() < 1 or length.max() > code.shape[1])):
            raise UserError("a GP checkpoint has inconsistent code and length arrays")
        return GPPop(code, length)

    def concat(self, pops: list[GPPop]) -> GPPop:
        w = max(p.code.shape[1] for p in pops)
        code = np.zeros((sum(len(p) for p in pops), w), CODE_DTYPE)
        marked = all(p.marks is not None for p in pops)
        marks = np.zeros(code.shape, np.uint8) if marked else None
        k = 0
        for p in pops:
            code[k:k + len(p), : p.code.shape[1]] = p.code
            if marks is not None and p.marks is not None:  # (all marked, or none kept)
                marks[k:k + len(p), : p.code.shape[1]] = p.marks
            k += len(p)
        return GPPop(code, np.concatenate([p.length for p in pops]), marks=marks)

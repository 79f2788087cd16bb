"""The Messy GA genome: a variable-length list of (locus, value) genes.

A genome names values for some of `n_loci` fixed positions, in any order, possibly more than once
or not at all (Goldberg's messy GA). Expression reads the genes left to right and keeps the
first value given for a locus (over-specification is resolved first-come); loci no gene names
take their value from a template (under-specification). Values are reals in [0, 1); the task
maps them to what each locus means.

Competitive template (Goldberg, Korb and Deb 1989; Goldberg, Deb, Kargupta and Harik 1993): the
template is the best solution found so far, so a partial genome is judged by what it changes in
the best whole solution known. It starts as the space's `template` (a random vector fixed by the
task's seed) and, with `competitive=True`, after each evaluated generation `observe(pop, fitness)`
replaces it by the expressed vector of the generation's best genome whenever that beats every
earlier one. The template travels with the population (`MessyPop.template` is the one the
population was expressed and scored with, `next_template` the one its offspring will use), so
checkpoints hold it and a resumed run goes on bit for bit; a genome's JSON form carries the
template it was scored with, so it always decodes to the body that earned its fitness. The best
genome itself expresses the same vector under the new template (its named loci are unchanged,
the others now come from its own expression), so its score never changes. No primordial phase:
see `docs/modular-study.md` (values are reals, so there is no finite set of building blocks of
order k to enumerate; initial genomes are random lists of 10-40 genes instead).

Variation (`vary`: the operator of each offspring drawn as in `evorobo.genomes.space.draw_ops`):
*cut and splice* — each parent of a pair is cut at a random point and the pieces are
spliced crosswise (head of one + tail of the other), so lengths change; offspring longer than
`max_genes` lose their tail (the genes that would lose every first-come contest anyway). Mutation
changes a gene's value (Gaussian step, reflected into [0, 1)), moves it to another locus, or
adds/removes a gene, each at its own per-gene rate.

A population is `MessyPop` (padded arrays): `loci int32[n, W]`, `values float64[n, W]`,
`lengths int32[n]`; entries past a genome's length are 0 and never read.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from evorobo.errors import UserError
from evorobo.genomes.space import OP_CROSS, OP_MUTATE, SpaceBase


@dataclass
class MessyPop:
    """A population of messy-GA genomes (variable-length lists of (locus, value) pairs) and the
    template they are expressed over."""
    loci: np.ndarray
    values: np.ndarray
    lengths: np.ndarray
    template: np.ndarray | None = None  # what this population is expressed with
    next_template: np.ndarray | None = None  # the best expressed vector so far
    next_fitness: float = -np.inf  # its fitness

    def __len__(self) -> int:
        return int(len(self.lengths))

    def genes(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        n = int(self.lengths[i])
        return self.loci[i, :n], self.values[i, :n]


Genes = tuple[np.ndarray, np.ndarray]
"""One messy genome: (loci int32[n], values float64[n])."""


def _pack(genomes: list[Genes], template: np.ndarray | None = None,
          next_template: np.ndarray | None = None, next_fitness: float = -np.inf) -> MessyPop:
    lengths = np.array([len(g[0]) for g in genomes], dtype=np.int32)
    width = max(int(lengths.max(initial=0)), 1)
    loci = np.zeros((len(genomes), width), dtype=np.int32)
    values = np.zeros((len(genomes), width), dtype=np.float64)
    for i, (lo, va) in enumerate(genomes):
        loci[i, : len(lo)] = lo
        values[i, : len(va)] = va
    if next_template is None and template is not None:
        next_template = template
    return MessyPop(loci, values, lengths, template, next_template, float(next_fitness))


def express(loci: np.ndarray, values: np.ndarray, template: np.ndarray) -> np.ndarray:
    """The full value vector: first gene naming each locus wins, the template fills the rest."""
    out = np.array(template, dtype=np.float64, copy=True)
    seen = np.zeros(len(out), dtype=bool)
    for locus, value in zip(np.asarray(loci).tolist(), np.asarray(values).tolist()):
        if not seen[locus]:
            seen[locus] = True
            out[locus] = value
    return out


def _reflect(v: np.ndarray) -> np.ndarray:
    """Fold reals into [0, 1) by reflection at 0 and 1 (a step never wraps to the far end)."""
    v = np.mod(v, 2.0)
    v = np.where(v >= 1.0, 2.0 - v, v)
    return np.minimum(v, np.nextafter(1.0, 0.0))


class MessySpace(SpaceBase):
    """GenomeSpace of messy genomes over `n_loci` loci.

    init_genes: (min, max) genome length at initialisation; max_genes: the length cap;
    value_sigma: std of a value mutation; p_value, p_locus, p_add, p_drop: per-gene rates of the
    four mutations within a genome chosen for mutation (None: 1/length for p_value);
    competitive: the template becomes the best solution so far (`observe`), else it stays fixed.
    """

    def __init__(self, n_loci: int, template: np.ndarray,
                 init_genes: tuple[int, int] = (10, 30), max_genes: int = 120,
                 value_sigma: float = 0.1, p_value: float | None = None, p_locus: float = 0.02,
                 p_add: float = 0.02, p_drop: float = 0.02, competitive: bool = True) -> None:
        if n_loci < 1:
            raise UserError("genome: a messy genome needs at least one locus")
        lo, hi = int(init_genes[0]), int(init_genes[1])
        if not 1 <= lo <= hi <= max_genes:
            raise UserError("genome.init_genes: need 1 <= min <= max <= genome.max_genes")
        self.n_loci = int(n_loci)
        self.template = np.asarray(template, dtype=np.float64)
        if self.template.shape != (self.n_loci,):
            raise ValueError("template must have one value per locus")
        self.init_genes = (lo, hi)
        self.max_genes = int(max_genes)
        self.value_sigma = float(value_sigma)
        self.p_value = p_value
        self.p_locus, self.p_add, self.p_drop = float(p_locus), float(p_add), float(p_drop)
        self.competitive = bool(competitive)

    # -- the competitive template --------------------------------------------------------------
    def _template(self, pop: MessyPop) -> np.ndarray:
        return self.template if pop.template is None else pop.template

    def observe(self, pop: MessyPop, fitness: np.ndarray, maximize: bool = True) -> None:
        """After `pop` was scored: the best expressed vector so far becomes the template of its
        offspring (competitive mode; a fixed template ignores this)."""
        if not self.competitive or len(pop) == 0:
            return
        f = np.asarray(fitness, dtype=np.float64)
        f = np.where(np.isfinite(f), f if maximize else -f, -np.inf)
        i = int(np.argmax(f))
        if f[i] > pop.next_fitness:
            pop.next_template = self.expressed(pop, i)
            pop.next_fitness = float(f[i])

    def _next(self, pop: MessyPop) -> dict[str, Any]:
        t = pop.next_template if pop.next_template is not None else self._template(pop)
        return {"template": t, "next_template": t, "next_fitness": pop.next_fitness}

    # -- making and varying ------------------------------------------------------------------
    def random_genome(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        n = int(rng.integers(self.init_genes[0], self.init_genes[1] + 1))
        loci = rng.integers(0, self.n_loci, size=n).astype(np.int32)
        values = rng.random(n)
        return loci, values

    def init_population(self, n: int, rng: np.random.Generator) -> MessyPop:
        return _pack([self.random_genome(rng) for _ in range(n)], self.template.copy())

    def cut_and_splice(self, a: Genes, b: Genes, rng: np.random.Generator) -> tuple[Genes, Genes]:
        """Cut both parents at random points (0..len) and splice crosswise."""
        ca = int(rng.integers(0, len(a[0]) + 1))
        cb = int(rng.integers(0, len(b[0]) + 1))
        c1 = (np.concatenate([a[0][:ca], b[0][cb:]]), np.concatenate([a[1][:ca], b[1][cb:]]))
        c2 = (np.concatenate([b[0][:cb], a[0][ca:]]), np.concatenate([b[1][:cb], a[1][ca:]]))
        return self._fix(c1, rng), self._fix(c2, rng)

    def _fix(self, g: Genes, rng: np.random.Generator) -> Genes:
        loci, values = g[0][: self.max_genes], g[1][: self.max_genes]
        if len(loci) == 0:  # an empty genome is legal but useless: give it one random gene
            loci = rng.integers(0, self.n_loci, size=1).astype(np.int32)
            values = rng.random(1)
        return loci.astype(np.int32), values.astype(np.float64)

    def mutate(self, g: Genes, rng: np.random.Generator) -> Genes:
        loci, values = g[0].copy(), g[1].copy()
        n = len(loci)
        p_value = self.p_value if self.p_value is not None else 1.0 / max(n, 1)
        hit = rng.random(n) < p_value
        values[hit] = _reflect(values[hit] + rng.normal(0.0, self.value_sigma, int(hit.sum())))
        move = rng.random(n) < self.p_locus
        loci[move] = rng.integers(0, self.n_loci, size=int(move.sum()))
        keep = rng.random(n) >= self.p_drop
        loci, values = loci[keep], values[keep]
        add = rng.random(len(loci) + 1) < self.p_add  # a new gene before position i (or at end)
        if add.any():
            k = int(add.sum())
            pos = np.flatnonzero(add)
            loci = np.insert(loci, pos, rng.integers(0, self.n_loci, size=k))
            values = np.insert(values, pos, rng.random(k))
        return self._fix((loci, values), rng)

    def vary_ops(self, parents: MessyPop, ops: np.ndarray, rng: np.random.Generator) -> MessyPop:
        """Offspring i from parent i by ops[i] (`evorobo.genomes.space`): pairs (2k, 2k+1)
        marked OP_CROSS are cut and spliced together, OP_MUTATE mutates, OP_COPY copies.
        The offspring are expressed with the parents' competitive template."""
        n = len(parents)
        out: list[Genes] = [(lo.copy(), va.copy()) for lo, va in map(parents.genes, range(n))]
        for i in range(n):
            if ops[i] == OP_CROSS and i % 2 == 0 and i + 1 < n:
                out[i], out[i + 1] = self.cut_and_splice(out[i], out[i + 1], rng)
            elif ops[i] == OP_MUTATE:
                out[i] = self.mutate(out[i], rng)
        return _pack(out, **self._next(parents))

    # -- bookkeeping ---------------------------------------------------------------------------
    def take(self, pop: MessyPop, idx: np.ndarray) -> MessyPop:
        """Genomes idx, for the next generation: expressed with the current best template (the
        same as `pop.template` until `observe` found a better solution)."""
        idx = np.asarray(idx, dtype=np.int64)
        return _pack([pop.genes(int(i)) for i in idx], **self._next(pop))

    def size(self, pop: MessyPop) -> int:
        return len(pop)

    def sizes(self, pop: MessyPop) -> np.ndarray:
        return pop.lengths.astype(np.int64)

    def expressed(self, pop: MessyPop, i: int) -> np.ndarray:
        return express(*pop.genes(i), self._template(pop))

    def to_json(self, pop: MessyPop, i: int) -> object:
        """Genes, and the template they were expressed with when it is not the initial one."""
        loci, values = pop.genes(i)
        out = {"loci": loci.tolist(), "values": values.tolist()}
        t = self._template(pop)
        if not np.array_equal(t, self.template):
            out["template"] = t.tolist()
        return out

    def from_json(self, obj: Any) -> MessyPop:
        try:
            loci = np.array(obj["loci"], dtype=np.int32)
            values = np.array(obj["values"], dtype=np.float64)
        except (KeyError, TypeError, ValueError):
            raise UserError("messy genome: expected {\"loci\": [...], \"values\": [...]}") from None
        if loci.shape != values.shape or loci.ndim != 1:
            raise UserError("messy genome: loci and values must be lists of the same length")
        if len(loci) and (loci.min() < 0 or loci.max() >= self.n_loci):
            raise UserError(f"messy genome: loci must be in [0, {self.n_loci})")
        template = self.template.copy()
        if isinstance(obj, dict) and "template" in obj:
            try:
                template = np.array(obj["template"], dtype=np.float64)
            except (TypeError, ValueError):
                raise UserError("messy genome: template must be a list of numbers") from None
            if template.shape != (self.n_loci,):
                raise UserError(f"messy genome: template must have {self.n_loci} values")
        return _pack([(loci, values)], template)

    def to_text(self, pop: MessyPop, i: int) -> str:
        loci, values = pop.genes(i)
        return " ".join(f"({lo} {v:.4f})" for lo, v in zip(loci.tolist(), values.tolist()))

    def to_arrays(self, pop: MessyPop) -> dict[str, np.ndarray]:
        nxt = self._next(pop)
        return {"loci": pop.loci.copy(), "values": pop.values.copy(),
                "lengths": pop.lengths.copy(), "template": self._template(pop).copy(),
                "next_template": np.array(nxt["next_template"], dtype=np.float64),
                "next_fitness": np.array([pop.next_fitness], dtype=np.float64)}

    def from_arrays(self, arrays: dict[str, np.ndarray]) -> MessyPop:
        """Also reads checkpoints written before the template travelled with the population."""
        t = arrays.get("template")
        template = self.template.copy() if t is None else np.asarray(t, dtype=np.float64)
        nt = arrays.get("next_template")
        nf = arrays.get("next_fitness")
        return MessyPop(np.asarray(arrays["loci"], dtype=np.int32),
                        np.asarray(arrays["values"], dtype=np.float64),
                        np.asarray(arrays["lengths"], dtype=np.int32), template,
                        template.copy() if nt is None else np.asarray(nt, dtype=np.float64),
                        -np.inf if nf is None else float(np.asarray(nf).ravel()[0]))

    def concat(self, pops: list[MessyPop]) -> MessyPop:
        """One population; the template is the first non-empty part's (within a run all parts
        share one)."""
        first = next((p for p in pops if len(p)), pops[0] if pops else None)
        kw: dict[str, Any] = {} if first is None else {"template": self._template(first),
                                        "next_template": first.next_template,
                                        "next_fitness": first.next_fitness}
        return _pack([p.genes(i) for p in pops for i in range(len(p))], **kw)

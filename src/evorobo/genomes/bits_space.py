"""Fixed-length bit strings, packed 64 bits a word, varied in Numba: the classic GA's genome
(Holland; Jefferson et al.'s Genesys).

A population is `BitsPop.words`, uint64[n, ceil(L / 64)]: bit q of a genome is bit q % 64 of its
word q // 64 (`pack_bits`, `unpack_bits`); the bits past L are always 0. Variation, per pair of
offspring (2k, 2k + 1) from the counter-based stream (seed, k), so results do not depend on the
thread count:

- OP_CROSS (both children of the pair): one-point crossover, the cut drawn uniformly in 1..L-1
  (child 2k takes its first parent's bits before the cut and its partner's after, child 2k+1 the
  reverse); then, with `cross_mutate` (the classic GA), each child is mutated as below;
- OP_MUTATE: each bit flipped independently with probability `bit_rate` (positions drawn by
  geometric skips: one uniform per flip, not per bit);
- OP_COPY: the parent unchanged.

A child equal to its parent (a mutation that flipped nothing, a crossover of equal parents) is
flagged `unchanged`, so a deterministic task scores it as its parent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit, prange

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.genomes.rand import below, draw_seed, reseed, uniform
from evorobo.genomes.space import OP_CROSS, OP_MUTATE, SpaceBase


def bit_rate_param(default_text: str = "1 / length") -> Any:
    """The `bit_rate` key (of `BitsConfig`, and of a task's own bit-string genome kind)."""
    return param(None, min=0.0, max=1.0,
                 help=f"per-bit flip probability of a mutation (None: {default_text})")


def cross_mutate_param() -> Any:
    """The `cross_mutate` key (of `BitsConfig`, and of a task's own bit-string genome kind)."""
    return param(True, help="children of crossover are then mutated too (the classic GA); "
                            "false: crossover alone")


@dataclass(frozen=True)
class BitsConfig:
    """`[genome] kind = "bits"` keys: the string's length, the per-bit flip probability of a
    mutated child (None: 1 / length) and whether crossover children are mutated too."""

    length: int = param(64, min=1, max=100_000_000, help="bits per genome")
    bit_rate: float | None = bit_rate_param()
    cross_mutate: bool = cross_mutate_param()


def words_per_genome(bits: int) -> int:
    """uint64 words that hold `bits` bits."""
    return (bits + 63) // 64


def pack_bits(bits: np.ndarray) -> np.ndarray:
    """uint8 bits [n, L] -> uint64 words [n, ceil(L / 64)]; bit q is bit q % 64 of word q // 64."""
    bits = np.asarray(bits, np.uint8)
    n, length = bits.shape
    out = np.zeros((n, words_per_genome(length)), np.uint64)
    for q in range(length):
        out[:, q >> 6] |= bits[:, q].astype(np.uint64) << np.uint64(q & 63)
    return out


def unpack_bits(words: np.ndarray, length: int) -> np.ndarray:
    """The inverse of `pack_bits`: uint8 bits [n, length]."""
    words = np.asarray(words, np.uint64)
    q = np.arange(length)
    return ((words[:, q >> 6] >> (q & 63).astype(np.uint64)) & np.uint64(1)).astype(np.uint8)


@njit(cache=True, parallel=True)
def random_words(n: int, length: int, seed: int, out: np.ndarray) -> None:
    """Random packed genomes into `out`: bit q of genome i is below(2) from stream (seed, i)."""
    for i in prange(n):
        st = np.empty(1, np.uint64)
        reseed(st, seed, i)
        for w in range(out.shape[1]):
            out[i, w] = 0
        for q in range(length):
            if below(st, 2):
                out[i, q >> 6] |= np.uint64(1) << np.uint64(q & 63)


@njit(cache=True)
def mutate_words(out: np.ndarray, j: int, length: int, pm: float, st: np.ndarray) -> None:
    """Flip each of the `length` bits of row j with probability pm, from stream `st`: the gap to
    the next flip is geometric, floor(log(1 - u) / log(1 - pm)), one uniform u per flip."""
    if pm <= 0.0:
        return
    if pm >= 1.0:
        for k in range(length):
            out[j, k >> 6] ^= np.uint64(1) << np.uint64(k & 63)
        return
    lq = math.log(1.0 - pm)
    pos = -1
    while True:
        u = uniform(st)
        pos += 1 + int(math.log(1.0 - u) / lq)
        if pos >= length:
            return
        out[j, pos >> 6] ^= np.uint64(1) << np.uint64(pos & 63)


@njit(cache=True, inline="always")
def _cross_word(x: np.uint64, y: np.uint64, w: int, cut: int) -> tuple[np.uint64, np.uint64]:
    """Word w of the two children of a one-point crossover at `cut` of words x and y."""
    lo = w * 64
    if lo + 64 <= cut:
        return x, y
    if lo >= cut:
        return y, x
    m = (np.uint64(1) << np.uint64(cut - lo)) - np.uint64(1)
    return (x & m) | (y & ~m), (y & m) | (x & ~m)


@njit(cache=True, parallel=True)
def vary_words(words: np.ndarray, idx: np.ndarray, ops: np.ndarray, length: int, pm: float,
               cross_mutate: bool, seed: int, out: np.ndarray, unchanged: np.ndarray) -> None:
    """Children of words[idx] by ops into `out` (see the module docstring); `unchanged[j]`:
    child j equals its parent words[idx[j]]."""
    n, nw = out.shape
    for k in prange((n + 1) // 2):
        st = np.empty(1, np.uint64)
        reseed(st, seed, k)
        j0 = 2 * k
        j1 = j0 + 1
        a = idx[j0]
        if j1 < n and ops[j0] == OP_CROSS and ops[j1] == OP_CROSS:
            b = idx[j1]
            cut = length
            if length > 1:
                cut = 1 + below(st, length - 1)
            for w in range(nw):
                x, y = _cross_word(words[a, w], words[b, w], w, cut)
                out[j0, w] = x
                out[j1, w] = y
            if cross_mutate:
                mutate_words(out, j0, length, pm, st)
                mutate_words(out, j1, length, pm, st)
        else:
            for j in (j0, j1):
                if j >= n:
                    break
                p = idx[j]
                for w in range(nw):
                    out[j, w] = words[p, w]
                if ops[j] == OP_MUTATE:
                    mutate_words(out, j, length, pm, st)
        for j in (j0, j1):
            if j < n:
                same = True
                p = idx[j]
                for w in range(nw):
                    if out[j, w] != words[p, w]:
                        same = False
                        break
                unchanged[j] = same


@dataclass
class BitsPop:
    """A population of packed bit strings (`words`, uint64[n, W]); `unchanged`: the children
    of a variation that equal their parent (None for a population not made by variation)."""

    words: np.ndarray
    unchanged: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.words)


class BitsSpace(SpaceBase):
    """Bit strings of `length` bits (see the module docstring for the variation)."""

    def __init__(self, length: int, bit_rate: float | None = None, cross_mutate: bool = True):
        if length < 1:
            raise ValueError("a bit string needs at least one bit")
        self.length = int(length)
        self.bit_rate = 1.0 / self.length if bit_rate is None else float(bit_rate)
        if not 0.0 <= self.bit_rate <= 1.0:
            raise ValueError("bit_rate must be in [0, 1]")
        self.cross_mutate = bool(cross_mutate)
        self.n_words = words_per_genome(self.length)

    @classmethod
    def from_config(cls, cfg: BitsConfig) -> BitsSpace:
        """The space of a `[genome] kind = "bits"` section."""
        return cls(cfg.length, cfg.bit_rate, cfg.cross_mutate)

    def init_population(self, n: int, rng: np.random.Generator) -> BitsPop:
        words = np.empty((n, self.n_words), np.uint64)
        random_words(n, self.length, draw_seed(rng), words)
        return BitsPop(words)

    def vary_selected(self, pop: BitsPop, idx: np.ndarray, ops: np.ndarray,
                      rng: np.random.Generator) -> BitsPop:
        """`vary_ops(take(pop, idx), ops, rng)` without copying the parents first."""
        idx = np.ascontiguousarray(idx, np.int64)
        ops = np.ascontiguousarray(ops, np.int8)
        n = len(idx)
        out = np.empty((n, self.n_words), np.uint64)
        unchanged = np.empty(n, np.bool_)
        vary_words(pop.words, idx, ops, self.length, self.bit_rate, self.cross_mutate,
                   draw_seed(rng), out, unchanged)
        return BitsPop(out, unchanged)

    def vary_ops(self, parents: BitsPop, ops: np.ndarray, rng: np.random.Generator) -> BitsPop:
        return self.vary_selected(parents, np.arange(len(parents.words)), ops, rng)

    def take(self, pop: BitsPop, idx: np.ndarray) -> BitsPop:
        return BitsPop(pop.words[np.asarray(idx, np.int64)])

    def size(self, pop: BitsPop) -> int:
        return len(pop.words)

    def sizes(self, pop: BitsPop) -> np.ndarray:
        return np.full(len(pop.words), self.length, np.int64)

    def bits(self, pop: BitsPop, i: int) -> np.ndarray:
        """Genome i as uint8 bits [length]."""
        return unpack_bits(pop.words[i:i + 1], self.length)[0]

    def to_json(self, pop: BitsPop, i: int) -> str:
        """Genome i as a string of 0 and 1, bit 0 first."""
        return "".join("1" if b else "0" for b in self.bits(pop, i).tolist())

    def from_json(self, obj: Any) -> BitsPop:
        if not isinstance(obj, str) or set(obj) - {"0", "1"}:
            raise UserError("a bit-string genome must be a string of 0 and 1")
        if len(obj) != self.length:
            raise UserError(f"a bit-string genome needs {self.length} bits, found {len(obj)}")
        bits = np.frombuffer(obj.encode(), np.uint8) - ord("0")
        return BitsPop(pack_bits(bits[None, :]))

    def to_text(self, pop: BitsPop, i: int) -> str:
        return self.to_json(pop, i)

    def to_arrays(self, pop: BitsPop) -> dict[str, np.ndarray]:
        return {"words": pop.words.copy()}

    def from_arrays(self, arrays: dict[str, np.ndarray]) -> BitsPop:
        words = np.asarray(arrays["words"], np.uint64)
        if words.ndim != 2 or words.shape[1] != self.n_words:
            raise UserError(f"a bit-string population needs {self.n_words} words a genome, "
                            f"found shape {words.shape}")
        return BitsPop(np.ascontiguousarray(words))

    def concat(self, pops: list[BitsPop]) -> BitsPop:
        return BitsPop(np.concatenate([p.words for p in pops]))

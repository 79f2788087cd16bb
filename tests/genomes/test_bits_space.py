"""The packed bit-string space against a plain-Python reference (bit lists, the same streams),
its JSON and checkpoint round trips, and its bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from evorobo.errors import UserError
from evorobo.genomes.bits_space import (
    BitsSpace,
    pack_bits,
    random_words,
    unpack_bits,
    vary_words,
)
from evorobo.genomes.rand import below, reseed, uniform
from evorobo.genomes.space import OP_COPY, OP_CROSS, OP_MUTATE


def vary_reference(bits, idx, ops, pm, cross_mutate, seed):
    """Plain Python on lists of bits: pair k draws from stream (seed, k): the cut (crossover),
    then the flips of child 2k, then those of child 2k+1."""
    n, L = len(idx), bits.shape[1]
    out = [list(bits[p]) for p in idx]
    st = np.empty(1, np.uint64)

    def mutate(j):
        if pm <= 0:
            return
        if pm >= 1:
            out[j] = [1 - b for b in out[j]]
            return
        pos = -1
        while True:
            pos += 1 + int(math.log(1 - uniform(st)) / math.log(1 - pm))
            if pos >= L:
                return
            out[j][pos] ^= 1

    for k in range((n + 1) // 2):
        reseed(st, seed, k)
        j0, j1 = 2 * k, 2 * k + 1
        if j1 < n and ops[j0] == OP_CROSS and ops[j1] == OP_CROSS:
            cut = 1 + below(st, L - 1) if L > 1 else L
            a, b = list(bits[idx[j0]]), list(bits[idx[j1]])
            out[j0], out[j1] = a[:cut] + b[cut:], b[:cut] + a[cut:]
            if cross_mutate:
                mutate(j0)
                mutate(j1)
        else:
            for j in (j0, j1):
                if j < n and ops[j] == OP_MUTATE:
                    mutate(j)
    out = np.array(out, np.uint8).reshape(n, L)
    unchanged = np.array([np.array_equal(out[j], bits[idx[j]]) for j in range(n)])
    return out, unchanged


@settings(max_examples=60, deadline=None)
@given(n=hs.integers(1, 40), parents=hs.integers(1, 12), L=hs.integers(1, 200),
       pm=hs.sampled_from([0.0, 0.004, 0.05, 0.5, 1.0]), cross_mutate=hs.booleans(),
       seed=hs.integers(0, 2**63 - 1), data=hs.data())
def test_variation_matches_the_reference(n, parents, L, pm, cross_mutate, seed, data):
    rng = np.random.default_rng(seed % 1000)
    bits = rng.integers(0, 2, (parents, L)).astype(np.uint8)
    idx = np.array(data.draw(hs.lists(hs.integers(0, parents - 1), min_size=n, max_size=n)),
                   np.int64)
    ops = np.array(data.draw(hs.lists(hs.sampled_from([OP_COPY, OP_CROSS, OP_MUTATE]),
                                      min_size=n, max_size=n)), np.int8)
    words = pack_bits(bits)
    out = np.empty((n, words.shape[1]), np.uint64)
    unchanged = np.empty(n, np.bool_)
    vary_words(words, idx, ops, L, pm, cross_mutate, seed, out, unchanged)
    ref, ref_unchanged = vary_reference(bits, idx, ops, pm, cross_mutate, seed)
    assert np.array_equal(unpack_bits(out, L), ref)
    assert np.array_equal(pack_bits(ref), out)  # the bits past L stay 0
    assert np.array_equal(unchanged, ref_unchanged)


@settings(max_examples=30, deadline=None)
@given(n=hs.integers(1, 20), L=hs.integers(1, 300), seed=hs.integers(0, 2**63 - 1))
def test_random_genomes_match_the_reference_and_pack_round_trips(n, L, seed):
    words = np.empty((n, (L + 63) // 64), np.uint64)
    random_words(n, L, seed, words)
    st = np.empty(1, np.uint64)
    ref = np.zeros((n, L), np.uint8)
    for i in range(n):
        reseed(st, seed, i)
        ref[i] = [below(st, 2) for _ in range(L)]
    assert np.array_equal(unpack_bits(words, L), ref)
    assert np.array_equal(pack_bits(ref), words)


def test_json_and_checkpoint_round_trip_and_mutation_rate():
    space = BitsSpace(453)
    rng = np.random.default_rng(1)
    pop = space.init_population(300, rng)
    assert space.size(pop) == 300 and space.sizes(pop).tolist() == [453] * 300
    for i in (0, 17, 299):
        text = space.to_json(pop, i)
        assert len(text) == 453 and set(text) <= {"0", "1"}
        assert np.array_equal(space.from_json(text).words[0], pop.words[i])
    back = space.from_arrays(space.to_arrays(pop))
    assert np.array_equal(back.words, pop.words)
    kids = space.vary_ops(pop, np.full(300, OP_MUTATE, np.int8), rng)
    flips = np.count_nonzero(unpack_bits(kids.words, 453) != unpack_bits(pop.words, 453))
    assert flips / 300 == pytest.approx(1.0, abs=0.25)  # bit_rate 1 / L: one flip a child
    assert kids.unchanged.mean() == pytest.approx((1 - 1 / 453) ** 453, abs=0.1)
    both = space.concat([pop, kids])
    assert np.array_equal(space.take(both, [300, 0]).words, np.stack([kids.words[0],
                                                                      pop.words[0]]))


def test_vary_selected_equals_vary_ops_of_the_taken_parents():
    space = BitsSpace(130, 0.02)
    pop = space.init_population(20, np.random.default_rng(0))
    idx = np.random.default_rng(1).integers(0, 20, 31)
    ops = np.random.default_rng(2).integers(0, 3, 31).astype(np.int8)
    a = space.vary_selected(pop, idx, ops, np.random.default_rng(3))
    b = space.vary_ops(space.take(pop, idx), ops, np.random.default_rng(3))
    assert np.array_equal(a.words, b.words) and np.array_equal(a.unchanged, b.unchanged)


@pytest.mark.parametrize("obj,msg", [("0102", "string of 0 and 1"), (5, "string of 0 and 1"),
                                     ("0101", "needs 8 bits, found 4")])
def test_bad_genomes_are_user_errors(obj, msg):
    with pytest.raises(UserError, match=msg):
        BitsSpace(8).from_json(obj)
    with pytest.raises(UserError, match="needs 1 words"):
        BitsSpace(8).from_arrays({"words": np.zeros((3, 2), np.uint64)})

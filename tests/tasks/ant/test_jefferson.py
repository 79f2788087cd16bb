"""The Jefferson (Genesys/Tracker) GA kernels against plain-Python references, the 4-action FSM
ant against a plain stepper, and the FSM minimiser."""

import math

import numpy as np
import pytest

from evorobo.genomes.fsm_space import minimise, reachable_states
from evorobo.genomes.rand import below, reseed, uniform
from evorobo.tasks.ant import jefferson as J
from evorobo.tasks.ant.kernel import run_tables
from evorobo.tasks.ant.trails import load_trail
from tests.tasks.ant import jefferson_bytes as B


def test_genome_length_is_genesys_453_bits():
    assert J.genome_bits(32) == 453
    assert J.state_bits(32) == 5 and J.state_bits(5) == 3 and J.state_bits(1) == 1


def decode_reference(bits, states):
    b = J.state_bits(states)

    def field(row, pos, nb):
        return int("".join(str(int(x)) for x in row[pos:pos + nb]), 2)

    tables = np.zeros((len(bits), states, 2), np.int32)
    starts = np.zeros(len(bits), np.int64)
    for i, row in enumerate(bits):
        starts[i] = field(row, 0, b) % states
        pos = b
        for s in range(states):
            for inp in range(2):
                nxt = field(row, pos, b) % states
                act = field(row, pos + b, 2)
                tables[i, s, inp] = (nxt << 3) | int(J.ENCODE[act])
                pos += b + 2
    return tables, starts


@pytest.mark.parametrize("states", [1, 3, 5, 32])
def test_decode_matches_reference(states):
    rng = np.random.default_rng(states)
    bits = rng.integers(0, 2, (50, J.genome_bits(states))).astype(np.uint8)
    tables = np.zeros((50, states, 2), np.int32)
    starts = np.zeros(50, np.int64)
    B.decode(bits, states, tables, starts)
    ref_t, ref_s = decode_reference(bits, states)
    assert np.array_equal(tables, ref_t) and np.array_equal(starts, ref_s)


def step_reference(action, nxt, start, trail, steps):
    """Plain stepper with the four Tracker actions (move, right, left, no-op)."""
    grid = trail.grid.astype(bool).copy()
    h, w = grid.shape
    dr, dc = (0, 1, 0, -1), (1, 0, -1, 0)
    r = c = d = eaten = used = 0
    s = start
    total = int(grid.sum())
    for _ in range(steps):
        if eaten >= total:
            break
        used += 1
        ar, ac = (r + dr[d]) % h, (c + dc[d]) % w
        bit = int(grid[ar, ac])
        a = int(action[s, bit])
        s = int(nxt[s, bit])
        if a == 0:
            r, c = ar, ac
            if grid[r, c]:
                grid[r, c] = False
                eaten += 1
        elif a == 1:
            d = (d + 1) % 4
        elif a == 2:
            d = (d + 3) % 4
    return eaten, used if eaten >= total else steps


def test_four_action_machines_match_a_plain_stepper():
    rng = np.random.default_rng(7)
    trail = load_trail("johnmuir")
    for states in (1, 2, 7, 32):
        n = 40
        action = rng.integers(0, 4, (n, states, 2))
        action[::3] = np.where(action[::3] == 3, 0, action[::3])  # some without no-ops
        nxt = rng.integers(0, states, (n, states, 2))
        starts = rng.integers(0, states, n)
        food, used = run_tables(J.pack(action, nxt), trail, 200, starts)
        for i in range(n):
            assert (food[i], used[i]) == step_reference(action[i], nxt[i], int(starts[i]),
                                                        trail, 200)


def breed_reference(bits, fit, cum, mode, tsize, pc, pm, seed):
    """Plain Python with the same stream discipline as `breed`."""
    n, L = bits.shape
    out = np.zeros_like(bits)
    st = np.empty(1, np.uint64)

    def roulette():
        u = uniform(st) * cum[-1]
        return int(np.searchsorted(cum, u, side="right"))

    def tourn():
        best = below(st, n)
        for _ in range(tsize - 1):
            c = below(st, n)
            if fit[c] > fit[best]:
                best = c
        return best

    def mutate(j):
        if pm <= 0:
            return
        lq = math.log(1 - pm)
        pos = -1
        while True:
            pos += 1 + int(math.log(1 - uniform(st)) / lq)
            if pos >= L:
                return
            out[j, pos] ^= 1

    for k in range((n + 1) // 2):
        reseed(st, seed, k)
        a, b = (roulette(), roulette()) if mode == 0 else (tourn(), tourn())
        cut = L
        if uniform(st) < pc:
            cut = 1 + below(st, L - 1)
        out[2 * k] = np.concatenate([bits[a, :cut], bits[b, cut:]])
        if 2 * k + 1 < n:
            out[2 * k + 1] = np.concatenate([bits[b, :cut], bits[a, cut:]])
        mutate(2 * k)
        if 2 * k + 1 < n:
            mutate(2 * k + 1)
    return out


@pytest.mark.parametrize("mode,n,pc,pm", [(0, 64, 1.0, 0.01), (1, 33, 0.7, 0.05),
                                          (0, 10, 0.0, 0.0), (1, 9, 1.0, 0.3)])
def test_breed_matches_reference(mode, n, pc, pm):
    rng = np.random.default_rng(n)
    L = J.genome_bits(5)
    bits = rng.integers(0, 2, (n, L)).astype(np.uint8)
    fit = rng.integers(0, 90, n).astype(np.float64)
    cum = np.cumsum(fit)
    out = np.zeros_like(bits)
    parents = np.zeros(n, np.int64)
    B.breed(bits, fit, cum, mode, 3, pc, pm, 12345, out, parents)
    assert np.array_equal(out, breed_reference(bits, fit, cum, mode, 3, pc, pm, 12345))


def test_breed_selection_pressure_and_mutation_rate():
    n, L = 4000, 100
    bits = np.zeros((n, L), np.uint8)
    fit = np.zeros(n)
    fit[:10] = 1.0  # only ten ants ate anything: roulette picks only them
    out = np.zeros_like(bits)
    parents = np.zeros(n, np.int64)
    B.breed(bits, fit, np.cumsum(fit), 0, 2, 1.0, 0.02, 9, out, parents)
    assert parents.max() < 10
    assert out.mean() == pytest.approx(0.02, rel=0.1)  # flips of all-zero parents


def test_ga_is_deterministic_and_improves():
    trail = load_trail("johnmuir")
    p = J.GAParams(population=512, states=8, generations=8, selection="tournament",
                   tournament_size=3, elitism=1)
    runs = []
    for _ in range(2):
        ga = J.GA(p, trail, 200, 5)
        best = []
        for _ in range(8):
            food, _ = ga.evaluate()
            best.append(int(food.max()))
            ga.vary(food)
        runs.append((best, ga.bits.copy()))
    assert runs[0][0] == runs[1][0] and np.array_equal(runs[0][1], runs[1][1])
    assert runs[0][0][-1] > runs[0][0][0]
    assert all(b2 >= b1 for b1, b2 in zip(runs[0][0], runs[0][0][1:]))  # elitism


# -- the minimiser --------------------------------------------------------------------------------


def test_minimiser_known_machine():
    # 6 states: 0 -> 1, 2 are the same state twice (same actions, same successors), 3 and 4
    # are equivalent to each other, 5 is unreachable.
    action = np.array([[0, 1], [2, 0], [2, 0], [1, 1], [1, 1], [0, 0]])
    nxt = np.array([[1, 3], [2, 0], [1, 0], [4, 0], [3, 0], [0, 5]])
    m = minimise(action, nxt, 0)
    assert m.reachable == 5 and m.states == 3
    assert m.classes[5] == -1 and m.classes[1] == m.classes[2] and m.classes[3] == m.classes[4]
    assert m.action.tolist() == [[0, 1], [2, 0], [1, 1]]
    assert m.next.tolist() == [[1, 2], [1, 0], [2, 0]]
    # a start elsewhere: only what it reaches counts
    m5 = minimise(action, nxt, 5)
    assert m5.reachable == 6 and m5.states == 4


def test_minimised_machines_behave_identically():
    rng = np.random.default_rng(11)
    trails = [load_trail("johnmuir"), load_trail("santafe")]
    sizes = []
    for _ in range(150):
        s = int(rng.integers(1, 12))
        action = rng.integers(0, int(rng.integers(1, 5)), (s, 2))
        nxt = rng.integers(0, s, (s, 2))
        start = int(rng.integers(0, s))
        m = minimise(action, nxt, start)
        assert m.states <= m.reachable == int(reachable_states(nxt, start).sum()) <= s
        assert minimise(m.action, m.next, 0).states == m.states  # minimal already
        sizes.append(m.states)
        for trail in trails:
            a = run_tables(J.pack(action[None], nxt[None]), trail, 300, np.array([start]))
            b = run_tables(J.pack(m.action[None], m.next[None]), trail, 300, np.array([0]))
            assert a[0][0] == b[0][0] and a[1][0] == b[1][0]
    assert min(sizes) < max(sizes)  # the generator exercised merging and dropping


def test_minimiser_canonical_form():
    # relabelling the states of a machine gives the same minimal arrays
    rng = np.random.default_rng(2)
    action = rng.integers(0, 3, (9, 2))
    nxt = rng.integers(0, 9, (9, 2))
    perm = rng.permutation(9)
    inv = np.argsort(perm)
    a2 = action[inv]
    n2 = perm[nxt][inv]
    m1, m2 = minimise(action, nxt, 0), minimise(a2, n2, int(perm[0]))
    assert np.array_equal(m1.action, m2.action) and np.array_equal(m1.next, m2.next)


# -- the packed (64 bits a word) kernels the GA runs agree with the byte-a-bit ones ----------------


@pytest.mark.parametrize("states", [1, 5, 32, 40])
def test_packed_decode_and_random_bits_agree(states):
    rng = np.random.default_rng(states + 100)
    L = J.genome_bits(states)
    bits = rng.integers(0, 2, (37, L)).astype(np.uint8)
    words = J.pack_bits(bits)
    assert words.shape == (37, (L + 63) // 64)
    assert np.array_equal(J.unpack_bits(words, L), bits)
    t1 = np.zeros((37, states, 2), np.int32)
    s1 = np.zeros(37, np.int64)
    t2, s2 = t1.copy(), s1.copy()
    B.decode(bits, states, t1, s1)
    J.decode_words(words, states, t2, s2)
    assert np.array_equal(t1, t2) and np.array_equal(s1, s2)
    rb = np.zeros((20, L), np.uint8)
    rw = np.zeros((20, (L + 63) // 64), np.uint64)
    B.random_bits(20, L, 77, rb)
    J.random_words(20, L, 77, rw)
    assert np.array_equal(J.unpack_bits(rw, L), rb)


@pytest.mark.parametrize("mode,n,pc,pm,states", [(0, 64, 1.0, 0.01, 32), (1, 33, 0.7, 0.05, 5),
                                                 (0, 10, 0.0, 0.0, 40), (1, 9, 1.0, 1.0, 3)])
def test_packed_breed_agrees(mode, n, pc, pm, states):
    rng = np.random.default_rng(n)
    L = J.genome_bits(states)
    bits = rng.integers(0, 2, (n, L)).astype(np.uint8)
    fit = rng.integers(0, 90, n).astype(np.float64)
    cum = np.cumsum(fit)
    out_b = np.zeros_like(bits)
    out_w = np.zeros((n, (L + 63) // 64), np.uint64)
    pb, pw = np.zeros(n, np.int64), np.zeros(n, np.int64)
    B.breed(bits, fit, cum, mode, 3, pc, pm, 4242, out_b, pb)
    J.breed_words(J.pack_bits(bits), L, fit, cum, mode, 3, pc, pm, 4242, out_w, pw)
    assert np.array_equal(J.unpack_bits(out_w, L), out_b) and np.array_equal(pb, pw)

"""The FSM minimiser (unreachable states removed, equivalent states merged) on known and random
machines with the four Tracker actions."""

import numpy as np

from evorobo.genomes.fsm_space import minimise, reachable_states
from evorobo.tasks.ant.bits import pack
from evorobo.tasks.ant.kernel import run_tables
from evorobo.tasks.ant.trails import load_trail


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
            a = run_tables(pack(action[None], nxt[None]), trail, 300, np.array([start]))
            b = run_tables(pack(m.action[None], m.next[None]), trail, 300, np.array([0]))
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


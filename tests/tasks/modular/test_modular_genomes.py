"""Both body genomes: every genome (and every offspring) develops into a valid body."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from evorobo.genomes.gp_space import GPSpace
from evorobo.tasks.modular import encode_gp, encode_messy
from evorobo.tasks.modular.body import check_body
from evorobo.tasks.modular.task import BodyGPConfig, MessyConfig, TaskConfig, messy_space
from evorobo_studies.modular.analysis.shape import symmetry_index

PSET = encode_gp.MODULAR_PSET
GP = GPSpace(PSET, BodyGPConfig(max_depth=8, max_size=200, init_max_depth=5))


def every_genome(space, seed, pc, pm):
    """(population, index) of each of 12 random genomes of `space` and of their 12 offspring
    (crossover share pc, mutation share pm), all drawn from one generator seeded with `seed`."""
    rng = np.random.default_rng(seed)
    pop = space.init_population(12, rng)
    kids = space.vary(pop, rng, pc, pm)
    return [(p, i) for p in (pop, kids) for i in range(space.size(p))]


@given(st.integers(0, 2**32 - 1), st.integers(1, 20), st.floats(0, 0.6), st.floats(0, 0.4))
@settings(max_examples=25, deadline=None)
def test_gp_offspring_are_valid_trees_and_bodies(seed, cap, pc, pm):
    for p, i in every_genome(GP, seed, pc, pm):
        tree = GP.tree(p, i)
        PSET.check(tree)
        assert PSET.depth(tree) <= 8
        body = encode_gp.decode(tree, cap)
        check_body(body)
        assert body.n_modules <= cap
        again = encode_gp.decode(tree.copy(), cap)
        assert again.key() == body.key()  # development is deterministic


def test_gp_primitives_build_the_expected_bodies():
    chain = encode_gp.decode(PSET.parse("(repeat (repeat (attach hs0 end)))"), 10)
    assert chain.cells.tolist() == [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0], [4, 0, 0]]
    assert (chain.axis[1:] == 1).all()  # side axis of a +x heading with +z up is y
    legs = encode_gp.decode(PSET.parse("(mirror (left (attach hu90 (attach hu90 end))))"), 10)
    assert sorted(legs.cells[:, 1].tolist()) == [-2, -1, 0, 1, 2]
    assert symmetry_index(legs)[0] == 1.0
    assert np.allclose(legs.phase[legs.joints], np.pi / 2)
    # an attachment into an occupied cell is skipped together with its subtree
    loop = encode_gp.decode(PSET.parse(
        "(attach rigid (left (attach rigid (left (attach rigid (left (attach rigid module)))))))"),
        10)
    assert loop.n_modules == 4
    capped = encode_gp.decode(PSET.parse("(repeat (repeat (repeat (repeat module))))"), 3)
    assert capped.n_modules == 3


@given(st.integers(0, 2**32 - 1), st.integers(2, 20), st.floats(0, 0.6), st.floats(0, 0.4))
@settings(max_examples=25, deadline=None)
def test_messy_offspring_are_valid_bodies(seed, cap, pc, pm):
    task = TaskConfig(max_modules=cap)
    space = messy_space(task, MessyConfig())
    for p, i in every_genome(space, seed, pc, pm):
        v = space.expressed(p, i)
        body = encode_messy.decode(v, cap)
        check_body(body)
        assert body.n_modules <= cap
        assert encode_messy.decode(v.copy(), cap).key() == body.key()


def test_messy_loci_mean_what_they_say():
    cap = 3
    v = np.zeros(encode_messy.n_loci(cap))
    nf = encode_messy.NF
    # slot 1: present, on the root's +y face (face 2 = floor(6 * 0.34)), hinge about z (joint 2)
    v[0:nf] = [0.9, 0.0, 0.34, 0.8, 0.5, 0.25, 0.75]
    v[-1] = 0.5  # frequency in the middle of 0.5..2.5
    body = encode_messy.decode(v, cap)
    assert body.cells.tolist() == [[0, 0, 0], [0, 1, 0]]
    assert body.axis.tolist() == [-1, 2]
    assert np.isclose(body.phase[1], np.pi / 2) and np.isclose(body.offset[1], 0.25)
    assert body.frequency == 1.5

"""The pursuit task through the run contract: config checks, space round trips, resumption."""

import numpy as np
import pytest

from evorobo.errors import UserError
from evorobo.tasks.pursuit.genome import table_of
from evorobo.tasks.pursuit.task import PursuitSpace
from evorobo.tasks.resolve import resolve_config, run_segment


def _config(**task):
    return resolve_config({
        "experiment": {"name": "t", "seed": 5, "runs": 1},
        "task": {"kind": "pursuit", "case": "B", "trials": 1, "t_min": 3.0, "t_max": 6.0,
                 **task},
        "evolution": {"population": 24, "generations": 4, "selection": "truncation",
                      "selection_ratio": 0.8, "crossover": 0.3, "mutation": 0.1,
                      "stop_at_success": False, "top_k": 3}})


def test_segments_resume_bit_for_bit_and_noise_changes_results():
    cfg = _config()
    whole = run_segment(cfg, 0, None, 4)
    first = run_segment(cfg, 0, None, 2)
    rest = run_segment(cfg, 0, first["checkpoint"], 4)
    recs = first["generations"] + rest["generations"]
    assert [r["best"] for r in recs] == [r["best"] for r in whole["generations"]]
    assert rest["final"]["top"] == whole["final"]["top"]
    noisy = run_segment(_config(gp_noise=1.0), 0, None, 4)
    assert [r["mean"] for r in noisy["generations"]] != [r["mean"] for r in whole["generations"]]


def test_space_json_round_trip_and_variation_keeps_ranges():
    space = PursuitSpace()
    rng = np.random.default_rng(0)
    pop = space.init_population(50, rng)
    for _ in range(5):
        pop = space.vary(pop, rng, 0.3, 0.1)
    assert np.all(pop.morph.x >= space.morphs.low) and np.all(pop.morph.x <= space.morphs.high)
    tables = space.tables(pop)
    for i in range(50):
        one = space.from_json(space.to_json(pop, i))
        assert space.tables(one)[0].tolist() == tables[i].tolist()
        np.testing.assert_allclose(one.morph.x[0], pop.morph.x[i], atol=1e-8)
        assert tables[i].tolist() == table_of(space.trees.tree(pop.tree, i)).tolist()
    again = space.from_arrays(space.to_arrays(pop))
    assert space.tables(again).tolist() == tables.tolist()
    with pytest.raises(UserError):
        space.from_json({"tree": "STOP", "morph": [0, 0, 0]})


@pytest.mark.parametrize("task,msg", [({"case": "C"}, "task.case"), ({"dt": 0.03}, "task.dt"),
                                      ({"t_min": 50.0, "t_max": 20.0}, "task.t_max"),
                                      ({"gp_noise": 1.5}, "task.gp_noise"),
                                      ({"trials": 0}, "task.trials")])
def test_config_errors_name_the_key(task, msg):
    with pytest.raises(UserError, match=msg):
        _config(**task)


def test_gp_noise_ratio_disturbs_that_share_within_one_degree():
    from evorobo.tasks.pursuit import sim

    morphs = np.tile([45.0, 25.0, 0.0, 45.0, 25.0, 0.0], (4000, 1))
    for ratio in (0.0, 0.25, 0.75, 1.0):
        out = sim.develop(morphs, 17, ratio)
        changed = np.any(out != morphs, axis=1).mean()
        assert changed == pytest.approx(ratio, abs=0.03)
        assert np.abs(out - morphs).max() <= 1.0 + 1e-12


def _old_vary_ops(space, parents, ops, rng):
    """PursuitSpace.vary_ops as it was before the motor readings were parameters (the default
    readings must match it)."""
    from evorobo.genomes.space import OP_MUTATE
    from evorobo.tasks.pursuit.task import PursuitPop

    ops = np.asarray(ops, np.int8)
    mut = ops == OP_MUTATE
    to_morph = mut & (rng.random(len(ops)) < space.cfg.morph_share)
    tree_ops = np.where(to_morph, 0, ops).astype(np.int8)
    morph_ops = np.where(mut & ~to_morph, 0, ops).astype(np.int8)
    return PursuitPop(space.trees.vary_ops(parents.tree, tree_ops, rng),
                      space.morphs.vary_ops(parents.morph, morph_ops, rng))


def test_default_variation_is_the_one_before_issue_20():
    from evorobo.genomes.space import draw_ops

    space = PursuitSpace()
    pop = space.init_population(60, np.random.default_rng(1))
    a, b = np.random.default_rng(7), np.random.default_rng(7)
    for _ in range(4):
        new = space.vary_ops(pop, draw_ops(60, a, 0.3, 0.1), a)
        old = _old_vary_ops(space, pop, draw_ops(60, b, 0.3, 0.1), b)
        np.testing.assert_array_equal(new.tree.code, old.tree.code)
        np.testing.assert_array_equal(new.morph.x, old.morph.x)
        pop = new
    assert a.random() == b.random()  # the same draws were made


def test_per_node_mutation_reading():
    from evorobo.genomes.space import OP_COPY
    from evorobo.tasks.pursuit.task import PursuitGenome

    space = PursuitSpace(PursuitGenome(mutation_unit="node", node_rate=0.1))
    rng = np.random.default_rng(3)
    pop = space.init_population(400, rng)
    kids = space.vary_ops(pop, np.full(400, OP_COPY, np.int8), rng)  # copies, then per node
    np.testing.assert_array_equal(kids.tree.length, pop.tree.length)
    inside = np.arange(pop.tree.code.shape[1])[None, :] < pop.tree.length[:, None]
    changed = (kids.tree.code != pop.tree.code) & inside
    arity, ret = space.trees.arity, space.trees.ret
    old, new = pop.tree.code[changed], kids.tree.code[changed]
    assert np.all(arity[old] == arity[new]) and np.all(ret[old] == ret[new])  # same signature
    # a node that has alternatives changes with probability 0.1 (NOT and IF have none)
    mutable = inside & (space.trees.n_alt[pop.tree.code] > 0)
    assert changed.sum() / mutable.sum() == pytest.approx(0.1, abs=0.015)
    genes = kids.morph.x != pop.morph.x
    assert genes.mean() == pytest.approx(0.1, abs=0.015)
    assert np.all(kids.morph.x >= space.morphs.low) and np.all(kids.morph.x <= space.morphs.high)
    trees = [space.trees.tree(kids.tree, i) for i in range(400)]
    for i in range(0, 400, 37):  # still valid trees: they print and parse back
        text = space.trees.to_text(kids.tree, i)
        np.testing.assert_array_equal(space.trees.pset.parse(text), trees[i])
    none = PursuitSpace(PursuitGenome(mutation_unit="node", node_rate=0.0))
    same = none.vary_ops(pop, np.full(400, OP_COPY, np.int8), np.random.default_rng(0))
    np.testing.assert_array_equal(same.tree.code, pop.tree.code)
    np.testing.assert_array_equal(same.morph.x, pop.morph.x)


def test_uniform_morphology_mutation_redraws_one_gene():
    from evorobo.genomes.space import OP_MUTATE
    from evorobo.tasks.pursuit.task import PursuitGenome

    space = PursuitSpace(PursuitGenome(morph_mutation="uniform", morph_share=1.0))
    rng = np.random.default_rng(4)
    pop = space.init_population(2000, rng)
    kids = space.vary_ops(pop, np.full(2000, OP_MUTATE, np.int8), rng)
    diff = kids.morph.x != pop.morph.x
    assert np.all(diff.sum(axis=1) <= 1) and diff.sum(axis=1).mean() > 0.99
    assert np.all(kids.morph.x >= space.morphs.low) and np.all(kids.morph.x <= space.morphs.high)
    u = (kids.morph.x[diff] - space.morphs.low[np.nonzero(diff)[1]]) / (
        space.morphs.high - space.morphs.low)[np.nonzero(diff)[1]]
    assert u.mean() == pytest.approx(0.5, abs=0.03)  # uniform over the range
    np.testing.assert_array_equal(kids.tree.code, pop.tree.code)  # trees untouched


def test_search_reading_keys_are_checked():
    with pytest.raises(UserError, match="genome.mutation_unit"):
        resolve_config({"experiment": {"name": "t", "seed": 1, "runs": 1},
                        "task": {"kind": "pursuit"},
                        "genome": {"kind": "pursuit", "mutation_unit": "gene"}})
    with pytest.raises(UserError, match="genome.node_rate"):
        resolve_config({"experiment": {"name": "t", "seed": 1, "runs": 1},
                        "task": {"kind": "pursuit"},
                        "genome": {"kind": "pursuit", "node_rate": 1.5}})
    with pytest.raises(UserError, match="task.turn"):
        _config(turn="wiggle")
    with pytest.raises(UserError, match="task.backward_speed"):
        _config(backward_speed=2.0)

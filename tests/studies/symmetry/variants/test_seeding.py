"""The seeded test (seeding.py, the task's seed_* genome keys): the seeded share of generation
0, the rest the baseline's generation 0, the seed morphologies' structure, the variants' names
and configs, and the seed share's bad values."""

import subprocess
import sys

import numpy as np
import pytest

from evorobo.config import section
from evorobo.errors import UserError
from evorobo.runs.encoding import config_hash
from evorobo.tasks.pursuit.task import PursuitGenome, PursuitSpace
from evorobo.tasks.resolve import resolve_config
from evorobo_studies import symmetry
from evorobo_studies.symmetry.variants import analysis as sv

TABLE4 = "(if L (if R TURN_L MOVE_F) (if (not R) TURN_R MOVE_B))"
POOL = [[60, 41, -38, 41, 14, -58], [50, 1, -53, 40, 26, -67], [43, 40, -72, 85, 39, -65]]


def space(**kw):
    return PursuitSpace(section(PursuitGenome, {"seed_tree": TABLE4, "seed_morphs": POOL, **kw},
                                "genome"))


@pytest.mark.parametrize("n, share, k", [(300, 0.1, 30), (100, 0.25, 25), (7, 0.1, 1),
                                         (20, 1.0, 20)])
def test_generation_0_holds_the_seeded_share(n, share, k):
    sp, base = space(seed_share=share), PursuitSpace()
    pop = sp.init_population(n, np.random.default_rng(7))
    ref = base.init_population(n, np.random.default_rng(7))
    seed_text = sp.trees.to_text(sp.trees.from_json({"tree": TABLE4}), 0)
    texts = [sp.trees.to_text(pop.tree, i) for i in range(n)]
    assert texts[:k] == [seed_text] * k
    assert all(list(pop.morph.x[i]) in POOL for i in range(k))
    # the rest is the baseline's generation 0, individual for individual
    assert all(sp.to_json(pop, i) == base.to_json(ref, i) for i in range(k, n))
    if k <= len(POOL):  # drawn without replacement while the pool lasts
        assert len({tuple(pop.morph.x[i]) for i in range(k)}) == k


def test_seed_keys_are_checked():
    with pytest.raises(UserError, match="seed_share"):
        section(PursuitGenome, {"seed_tree": TABLE4, "seed_morphs": POOL, "seed_share": 0.0},
                "genome")
    with pytest.raises(UserError, match="seed_share"):
        section(PursuitGenome, {"seed_tree": TABLE4, "seed_morphs": POOL, "seed_share": 1.5},
                "genome")
    with pytest.raises(UserError, match="seed_morphs"):
        section(PursuitGenome, {"seed_tree": TABLE4}, "genome")
    with pytest.raises(UserError, match=r"seed_morphs\[0\]"):
        section(PursuitGenome, {"seed_tree": TABLE4, "seed_morphs": [[0, 0, 0, 99, 0, 0]]},
                "genome")
    with pytest.raises(UserError, match="seed_tree"):
        section(PursuitGenome, {"seed_tree": "(if L", "seed_morphs": POOL}, "genome")


def test_the_seed_pool_classifies_as_its_type():
    from evorobo.tasks.pursuit.genome import parse_tree, table_of
    from evorobo.tasks.pursuit.task import TaskConfig
    from evorobo_studies.symmetry.analysis.classify import classify, structure
    from evorobo_studies.symmetry.variants.seeding import seed_pool

    task = symmetry.raw_config(symmetry.FULL, "x", "A", 0, 1)["task"]
    pool = seed_pool("I-forward", task, 5, n=6)
    assert len(pool) == 6 and pool == seed_pool("I-forward", task, 5, n=6)  # deterministic
    arena = section(TaskConfig, task, "task", skip=("kind",)).arena()
    table = table_of(parse_tree("(if (not L) TURN_L MOVE_F)"))
    assert all(structure(classify(table, m, arena)) == "I-forward" for m in pool)


def test_seeded_variants_names_and_configs_and_the_baseline_unchanged():
    base = symmetry.make_specs(symmetry.FULL, "symmetry")
    assert base[0]["name"] == "symmetry-A-noise000-p300g300n2c80e3"
    assert "seed" not in str(sorted(resolve_config(base[0]["config"])["genome"]))
    names = {}
    for v in sv.SEEDED_VARIANTS:
        specs = symmetry.make_specs(sv.variant_params(symmetry.FULL, v), "symmetry",
                                    configs=False)
        names[v] = [s["name"] for s in specs]
    assert names == {"seeded-II": ["symmetry-B-noise000-p300g300n2c80e3-seeded-II10"],
                     "seeded-I": ["symmetry-A-noise000-p300g300n2c80e3-seeded-I10"],
                     "seeded-II-walk": ["symmetry-B-noise000-p300g300n2c80e3-target-walk-"
                                        "seeded-II10"]}
    # the seeded test under the heading-walk target is walk-target's model with the seeds
    walk = sv.variant_params(symmetry.FULL, "seeded-II-walk")
    assert (walk.target, walk.seed_kind, walk.cases) == ("heading-walk", "II", ("B",))
    import dataclasses

    half = dataclasses.replace(symmetry.FULL, seed_share=0.5)
    (s,) = symmetry.make_specs(sv.variant_params(half, "seeded-I"), "symmetry", configs=False)
    assert s["name"].endswith("-seeded-I50")
    # the seeded config resolves with its seed keys, and its hash differs from the baseline's
    quick = dataclasses.replace(symmetry.QUICK, seed_share=0.5)
    (s,) = symmetry.make_specs(sv.variant_params(quick, "seeded-I"), "q")
    g = resolve_config(s["config"])["genome"]
    assert g["seed_tree"] == "(if (not L) TURN_L MOVE_F)" and len(g["seed_morphs"]) == 100
    assert g["seed_share"] == 0.5
    assert config_hash(resolve_config(s["config"])) != config_hash(
        resolve_config(symmetry.make_specs(quick, "q")[0]["config"]))


@pytest.mark.parametrize("share", ["0", "1.5", "-0.1", "nan"])
def test_seed_share_outside_0_1_is_one_line(tmp_path, share):
    r = subprocess.run([sys.executable, "-m", "evorobo", "study", "symmetry", "--quick",
                        "--variant", "seeded-II", "--seed-share", share, "--db",
                        str(tmp_path / "s.db")], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "--seed-share" in lines[0], r.stderr
    assert list(tmp_path.iterdir()) == []

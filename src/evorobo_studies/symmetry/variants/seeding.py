"""The seeded test (docs/symmetry-study.md, "The seeded test"): variants whose generation 0 holds
a share (`SymmetryParams.seed_share`, 10 % by default) of the chapter's robot of a case, Table 4's
tree in B (`seeded-II`), Table 3's in A (`seeded-I`), each copy on a random morphology that
classifies as that type on the states it meets (Type II; forward Type I), the rest the
baseline's generation 0. Kept and tuned to about 0.11-0.13 in B: our model cannot reproduce
Table 2 and Table 6 together (model); lost: model or selection; kept at about the chapter's
fitness: a discovery story is consistent (search) (`causes.seeded_outcome`).

The morphologies are drawn here (the study's floor: they need the classifier) and written into
the experiment's `[genome]` (`seed_tree`, `seed_morphs`, `seed_share`), so the stored config
alone reproduces the run; the task replaces the first round(share x population) individuals of
generation 0 by copies of the tree on morphologies drawn from that pool.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from evorobo_studies.symmetry.landscape.tables import CHAPTER_TREES

SEED_CASE = {"II": "B", "I-forward": "A"}  # the structure seeded -> its case
SEED_TREES = {k: CHAPTER_TREES[c] for k, c in SEED_CASE.items()}
NAME = {"II": "II", "I-forward": "I"}  # in experiment names: ...-seeded-II10, ...-seeded-I10
POOL = 100  # morphologies per pool (a run of population 300 seeds 30 of them)
TRIES = 200_000


def seed_pool(kind: str, task: dict, seed: int, n: int = POOL) -> tuple[tuple[float, ...], ...]:
    """`n` uniform random morphologies on which the chapter's tree of the case classifies as
    `kind` (`classify.structure`) in the experiment's arena (its `[task]`), drawn from `seed`."""
    return _pool(kind, tuple(sorted(task.items())), int(seed), int(n))


@lru_cache(maxsize=16)
def _pool(kind, task_items, seed, n):
    from evorobo.config import section
    from evorobo.errors import UserError
    from evorobo.tasks.pursuit.genome import parse_tree, table_of
    from evorobo.tasks.pursuit.model import MORPH_HIGH, MORPH_LOW
    from evorobo.tasks.pursuit.task import TaskConfig
    from evorobo_studies.symmetry.analysis.classify import classify, structure
    from evorobo_studies.symmetry.analysis.robot import analyse

    arena = section(TaskConfig, dict(task_items), "task", skip=("kind",)).arena()
    table = table_of(parse_tree(SEED_TREES[kind]))
    rng = np.random.default_rng(np.random.SeedSequence([seed, 31, ord(SEED_CASE[kind])]))
    out = []
    for _ in range(TRIES):
        m = MORPH_LOW + rng.random(6) * (MORPH_HIGH - MORPH_LOW)
        # a functionally symmetric cross point in the geometry is needed for Type II on the
        # states met (the met classification draws its cross points from the same geometry)
        if kind == "II" and analyse(table, m, sensor_axis=arena.sensor_axis).kind != "II":
            continue
        if structure(classify(table, m, arena)) == kind:
            out.append(tuple(round(float(v), 6) for v in m))
            if len(out) == n:
                return tuple(out)
    raise UserError(f"seeded test: no {n} random morphologies of {SEED_TREES[kind]} classify "
                    f"as {kind} in {TRIES:,} tries")

"""`[task] kind = "external"`: genomes whose scores come from outside evorobo, through ask/tell.

There is no evaluator here: `evorobo.AskTell` asks for each generation's genomes and you tell it
their scores (docs/tutorial.md, "Your own evaluator"). Vector genomes (the `[genome]` keys of
`kind = "vector"`: length, low, high, ...) and finite-state machines (`kind = "fsm"`, with the
task's `inputs` and `actions`) are available; for trees, or a genome space of your own, write a
task module (any task works with ask/tell: its evaluator is simply not called). `evorobo run`
refuses such a config: it has nothing to score the genomes with.
"""

from __future__ import annotations

from dataclasses import dataclass

from evorobo.config import param, section
from evorobo.errors import UserError
from evorobo.evolve.problem import Problem
from evorobo.genomes.fsm_space import FSMConfig
from evorobo.genomes.vector_space import VectorConfig

GENOME_KINDS = {"vector": VectorConfig, "fsm": FSMConfig}
FITNESS_LABEL = "score (from outside evorobo)"


@dataclass(frozen=True)
class TaskConfig:
    """`[task]` keys of a task scored outside evorobo (ask/tell): the direction, success,
    determinism and the FSM alphabet."""
    maximize: bool = param(True, help="whether larger scores are better")
    success: float | None = param(None, help="a score at least this (maximising; at most, "
                                             "minimising) solves the task (none: never)")
    deterministic: bool = param(False, help="a genome's score never changes, so copies keep "
                                            "their parent's (fewer genomes to score)")
    inputs: int = param(2, min=1, max=1024, help="fsm genomes: input symbols")
    actions: int = param(2, min=1, max=1024, help="fsm genomes: actions")


def _outside(pop, generation, rng_seed):
    raise UserError("task.kind: 'external' is scored outside evorobo: drive it with "
                    "evorobo.AskTell (ask for genomes, tell their scores), not `evorobo run`")


_outside.external = True  # `evorobo run` refuses the task before it starts


def build(task: TaskConfig, genome: dict) -> Problem:
    """The `Problem` of an external task: its genome space; its scores come from the user through
    tell."""
    kind = genome.get("kind", "vector")
    cfg = section(GENOME_KINDS[kind], {k: v for k, v in genome.items() if k != "kind"},
                  "genome")
    if kind == "vector":
        from evorobo.genomes.vector_space import VectorSpace

        space = VectorSpace.from_config(cfg)
    else:
        from evorobo.genomes.fsm_space import FSMSpace

        space = FSMSpace(task.inputs, task.actions, cfg)
    success = None
    if task.success is not None:
        goal, up = task.success, task.maximize

        def success(f):
            return f >= goal if up else f <= goal
    return Problem(space=space, evaluate=_outside, maximize=task.maximize, success=success,
                   name="external", deterministic=task.deterministic, split="genome")

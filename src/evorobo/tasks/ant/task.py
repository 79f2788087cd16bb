"""The artificial ant as an evolution task: `[task] kind = "ant"`.

Fitness is the food eaten within `steps` time steps (maximised); success is eating all of it.
GP programs are compiled to Mealy tables in Numba and run by the ant kernel; FSM genomes are
the tables themselves; bit-string genomes (`kind = "bits"`, Jefferson et al.'s Tracker encoding,
`evorobo.tasks.ant.bits`) are decoded to tables with Tracker's four actions.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from evorobo.config import param, section
from evorobo.errors import UserError
from evorobo.evolve.problem import Evaluation, Measure, Problem
from evorobo.genomes.fsm_space import FSMConfig, FSMSpace
from evorobo.genomes.gp_space import GPConfig, GPSpace
from evorobo.tasks.ant.bits import BitsFSMConfig

if TYPE_CHECKING:
    from evorobo.genomes.space import Population

GENOME_KINDS = {"gp": GPConfig, "fsm": FSMConfig, "bits": BitsFSMConfig}
MAXIMIZE = True
FITNESS_LABEL = "food eaten"
SUCCESS = "all the food eaten"  # the evaluator's flags (for reports)
PLAYER = Path(__file__).with_name("player.js")  # draws what `replay` returns


def replay(task: TaskConfig, genome_config: dict, genome: Any, seed: int) -> dict:
    """A stored genome replayed for the report's player:
    an FSM table, a GP program or a bit-string FSM run again on its trail."""
    from evorobo.tasks.ant.replay import replay as run

    if genome_config.get("kind") == "bits":
        from evorobo.tasks.ant.bits import from_text

        action, nxt, start = from_text(genome, int(genome_config["states"]))
        return run(task, {"action": action, "next": nxt, "start": start, "tracker": True})
    return run(task, genome)


@dataclass(frozen=True)
class TaskConfig:
    """`[task]` keys of the ant: the trail (built-in or a file, whose hash is recorded) and the
    steps per ant."""
    trail: str = param("santafe", help="built-in trail name (santafe, johnmuir, losaltos) or a "
                                       "path to a trail file")
    steps: int = param(400, min=1, max=100_000_000, help="time steps per ant (Koza: 400)")
    trail_sha256: str = param("", omit_default=True,
                              help="sha256 of a trail file, recorded when the config is resolved "
                                   "(empty for built-in trails)")

    def validate(self) -> None:
        from evorobo.tasks.ant.trails import load_trail

        try:
            load_trail(self.trail)
        except UserError as exc:
            raise UserError(f"task.trail: {exc}") from None

    def resolved(self) -> TaskConfig:
        """A trail file is part of the experiment's identity: its absolute path (what a relative
        path named when the config was resolved) and the hash of its contents. A file edited
        after the experiment was created is refused, not mixed in."""
        from evorobo.tasks.ant.trails import is_builtin

        if is_builtin(self.trail):
            if self.trail_sha256:
                raise UserError("task.trail_sha256: only for trail files, not built-in trails")
            return self
        path = Path(self.trail).resolve()
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
        if self.trail_sha256 and self.trail_sha256 != digest:
            raise UserError(f"task.trail: {path} has changed since the experiment was created "
                            f"(sha256 {digest[:12]}..., recorded {self.trail_sha256[:12]}...)")
        return replace(self, trail=str(path), trail_sha256=digest)


def build(task: TaskConfig, genome: dict) -> Problem:
    """The ant's `Problem` for a GP or FSM genome: food eaten (maximised), success when every piece
    is eaten."""
    from evorobo.tasks.ant.kernel import run_programs, run_tables
    from evorobo.tasks.ant.programs import ACTIONS, ANT_PSET, pack_tables
    from evorobo.tasks.ant.trails import load_trail

    trail = load_trail(task.trail)
    total = trail.food
    steps = task.steps
    kind = genome.get("kind", "gp")
    cfg = section(GENOME_KINDS[kind], genome, "genome", skip=("kind",))

    if kind == "gp":
        space = GPSpace(ANT_PSET, cfg)

        def evaluate(pop, generation, rng_seed):
            # compiles, then runs; marks: the leaves each ant ran, so that a child changed only
            # in a subtree none of them is in keeps its parent's score (GPSpace; same results)
            marks = np.zeros(pop.code.shape, np.uint8)
            food, _ = run_programs(pop.code, pop.length, trail, steps, marks=marks)
            return Evaluation(food.astype(np.float64), food >= total, {"gp_marks": marks})
    elif kind == "bits":
        return _bits_problem(trail, steps, cfg)
    else:
        space = FSMSpace(2, 3, cfg, action_names=ACTIONS)

        def evaluate(pop, generation, rng_seed):
            tables = pack_tables(pop.action, pop.next)
            food, _ = run_tables(tables, trail, steps, pop.start)
            return Evaluation(food.astype(np.float64), food >= total)

    measures = {} if kind == "gp" else {"states": Measure(
        states_used, 1.0, float(cfg.max_states or cfg.states),
        "states used (reachable and distinct: the machine minimised)")}
    return Problem(space=space, evaluate=evaluate, maximize=True, name=f"ant-{trail.name}",
                   deterministic=True, best_fitness=float(total), split="genome",
                   measures=measures)


def _bits_problem(trail, steps: int, cfg: BitsFSMConfig) -> Problem:
    """The Problem of bit-string FSM genomes: decode the packed words to kernel tables, run."""
    from evorobo.tasks.ant import bits
    from evorobo.tasks.ant.kernel import run_tables

    space = bits.space(cfg)
    total = trail.food
    states = cfg.states

    def evaluate(pop, generation, rng_seed):
        tables, starts = bits.decode(pop.words, states)
        food, _ = run_tables(tables, trail, steps, starts)
        return Evaluation(food.astype(np.float64), food >= total)

    def text(pop, i):
        tables, starts = bits.decode(pop.words[i:i + 1], states)
        return bits.table_text(*bits.machine(tables[0], int(starts[0])))

    def used(pop):
        from evorobo.genomes.fsm_space import minimise

        tables, starts = bits.decode(pop.words, states)
        return np.array([minimise(*bits.machine(t, int(s))).states
                         for t, s in zip(tables, starts)], np.float64)

    measures = {"states": Measure(used, 1.0, float(states),
                                  "states used (reachable and distinct: the machine minimised)")}
    return Problem(space=space, evaluate=evaluate, maximize=True, name=f"ant-{trail.name}",
                   deterministic=True, best_fitness=float(total), split="genome", text=text,
                   measures=measures)


def states_used(pop: Population) -> np.ndarray:
    """Each machine's states once minimised (unreachable states removed, equivalent ones merged:
    `evorobo.genomes.fsm_space.minimise`), for strategies that ask for "states"."""
    from evorobo.genomes.fsm_space import minimise

    out = np.empty(len(pop.start), np.float64)
    for i in range(len(out)):
        s = int(pop.n_states[i])
        out[i] = minimise(pop.action[i, :s], pop.next[i, :s], int(pop.start[i])).states
    return out

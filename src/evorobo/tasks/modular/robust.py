"""The robust fitness (`[task] robust = true`; off by default): each robot scored over a set of
perturbed episodes instead of one.

A cell of the set is (time step, friction, start pose). The steps and frictions are absolute
values (`robust_steps`, default 1, 2 and 4 ms; `robust_frictions`, default 0.8, 1.0, 1.2: the
task's own `timestep` and `friction` are not used while the set is on). Start pose 0 is the
task's own (front face at x = 0, centred on y, square to the stairs); poses 1..K-1 are drawn
once from `robust_seed`: a shift of the placement, uniform in +-`robust_offset` m along x and y,
and a turn about the vertical through the body's centre, uniform in +-`robust_yaw` degrees. The
draw does not depend on the robot, so every robot of an experiment meets the same set (common
random numbers: their scores compare). With pushes on (`pushes`), pose k also draws push stream
k.

Designs (`robust_design`):
- "full": every step x friction x pose (n_steps n_frictions K episodes);
- "latin": as many episodes as steps (the steps and the frictions must be equally many): step
  i with friction i and pose i mod K, so each step and each friction occurs once (a transversal
  of the step x friction grid); cheaper, for evolving, with the full grid to re-score on.

The robust score is the mean of the cells' fitness (in cell order), the worst cell's recorded
beside it (`Outcome.worst`; the evaluator's `worst` extra). Its measures (distance, progress,
height, tread, steps) are the cells' means; it is unstable if any cell is. The cells of one
robot are run as batched `rollout` calls (`sim.run_many`: the episodes of one step share a
call), each exactly as `run_episode` runs it alone (tested).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from evorobo.errors import UserError
from evorobo.tasks.modular.body import Body, ModuleSpec
from evorobo.tasks.modular.sim import Episode, Outcome, run_many

if TYPE_CHECKING:
    from collections.abc import Callable

DESIGNS = ("full", "latin")
POSE_STREAM = 0x706F7365  # "pose": the start poses' own random stream


@dataclass(frozen=True)
class Cell:
    """One episode of the set: time step (s), friction and start pose (index)."""

    step: float
    friction: float
    pose: int

    def label(self) -> str:
        return f"{self.step * 1e3:g} ms, friction {self.friction:g}, pose {self.pose}"


@dataclass(frozen=True)
class RobustSet:
    """The perturbed episodes of the robust fitness (see the module docstring)."""

    steps: tuple[float, ...] = (0.001, 0.002, 0.004)
    frictions: tuple[float, ...] = (0.8, 1.0, 1.2)
    poses: int = 3
    offset: float = 0.01
    yaw: float = 10.0
    design: str = "full"
    seed: int = 0

    def check(self, duration: float, settle: float, where: str = "task.robust") -> None:
        """A one-line `UserError` unless the set is usable for episodes of `duration` s with
        `settle` s of settling: `check_values`, and steps that divide both."""
        self.check_values(where)
        for dt in self.steps:
            for what, span in (("duration", duration), ("settle", settle)):
                n = span / dt
                if abs(n - round(n)) > 1e-9 * max(1.0, n):
                    raise UserError(f"{where}_steps: the step {dt:g} s does not divide the "
                                    f"episode's {what} ({span:g} s)")

    def check_values(self, where: str = "task.robust") -> None:
        """A one-line `UserError` unless the lists are not empty, each step is in (0, 10 ms],
        each friction > 0, K >= 1 and the design is known (latin: as many frictions as
        steps)."""
        if not self.steps:
            raise UserError(f"{where}_steps: the list is empty")
        if not self.frictions:
            raise UserError(f"{where}_frictions: the list is empty")
        for dt in self.steps:
            if not 0 < dt <= 0.01:
                raise UserError(f"{where}_steps: a step must be in (0, 0.01] s, found {dt:g}")
        for f in self.frictions:
            if not f > 0:
                raise UserError(f"{where}_frictions: a friction must be > 0, found {f:g}")
        if self.poses < 1:
            raise UserError(f"{where}_poses: must be >= 1, found {self.poses}")
        if self.design not in DESIGNS:
            raise UserError(f"{where}_design: must be one of {', '.join(DESIGNS)}, found "
                            f"{self.design!r}")
        if self.design == "latin" and len(self.steps) != len(self.frictions):
            raise UserError(f"{where}_design: latin needs as many frictions as steps (found "
                            f"{len(self.frictions)} and {len(self.steps)})")

    def pose_list(self) -> list[tuple[float, float, float]]:
        """(shift x, shift y in m, yaw in rad) of each start pose; pose 0 is the task's own."""
        rng = np.random.default_rng(np.random.SeedSequence([int(self.seed), POSE_STREAM]))
        out = [(0.0, 0.0, 0.0)]
        for _ in range(1, self.poses):
            dx, dy, u = rng.uniform(-1.0, 1.0, 3)
            out.append((float(dx * self.offset), float(dy * self.offset),
                        float(np.deg2rad(u * self.yaw))))
        return out

    def cells(self) -> list[Cell]:
        """The set's episodes, in the order the score averages them."""
        if self.design == "latin":
            return [Cell(float(s), float(f), i % self.poses)
                    for i, (s, f) in enumerate(zip(self.steps, self.frictions))]
        return [Cell(float(s), float(f), p) for s in self.steps for f in self.frictions
                for p in range(self.poses)]

    def episodes(self, spec: ModuleSpec, episode: Episode) -> list[tuple[Cell, ModuleSpec,
                                                                         Episode]]:
        """(cell, spec, episode) of every cell: `spec` with the cell's friction, `episode`
        with its step and start pose (and push stream)."""
        poses = self.pose_list()
        out = []
        for c in self.cells():
            dx, dy, yaw = poses[c.pose]
            sx, sy, sz = episode.shift
            out.append((c, dataclasses.replace(spec, friction=c.friction),
                        dataclasses.replace(episode, timestep=c.step, shift=(sx + dx, sy + dy, sz),
                                            yaw=episode.yaw + yaw, push_stream=c.pose)))
        return out


def run_cells(body: Body, spec: ModuleSpec, episode: Episode,
              rset: RobustSet) -> tuple[list[Cell], list[Outcome]]:
    """Every cell's outcome (batched rollouts, each as `run_episode` alone would give it)."""
    eps = rset.episodes(spec, episode)
    return [c for c, _, _ in eps], run_many([(body, s, e) for _, s, e in eps])


def combine(outs: list[Outcome]) -> Outcome:
    """The robust outcome of the cells' outcomes: means, the worst fitness beside them."""
    def mean(name: str) -> float:
        return float(np.mean([getattr(o, name) for o in outs]))

    fits = [o.fitness for o in outs]
    return Outcome(fitness=float(np.mean(fits)), distance=mean("distance"),
                   progress=mean("progress"), height=mean("height"), tread=mean("tread"),
                   unstable=any(o.unstable for o in outs), steps=mean("steps"),
                   worst=float(min(fits)), cells=tuple(float(f) for f in fits))


def run_robust(body: Body, spec: ModuleSpec, episode: Episode, rset: RobustSet) -> Outcome:
    """The robot's robust outcome over the set `rset` (`combine` of `run_cells`)."""
    return combine(run_cells(body, spec, episode, rset)[1])


def runner(rset: RobustSet | None) -> Callable[[Body, ModuleSpec, Episode], Outcome]:
    """An episode runner `(body, spec, episode) -> Outcome` for the evaluator: the robust one
    over `rset`, or the plain `run_episode` when it is None."""
    if rset is None:
        from evorobo.tasks.modular.sim import run_episode

        return run_episode
    from functools import partial

    return partial(run_robust, rset=rset)

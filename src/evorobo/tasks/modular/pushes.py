"""Pushes during an episode: a random horizontal impulse every few seconds (`[task] push_every`,
`push_impulse`, `push_seed`; off by default).

A reading of the chapter's "legs ... to increase stability": on a flat, still floor nothing
tests stability, so a robot that is knocked over now and then loses distance unless its body
keeps it upright or lets it recover.

The draw. After settling, the time is cut into intervals of `every` seconds; in interval j one
push lands at a uniform time inside it, on a uniform module, in a uniform horizontal direction,
of `impulse` N s (a change of the robot's linear momentum; `impulse` / mass is the change of its
centre of mass's velocity). The draw depends only on (seed, stream) and the episode's timing,
never on the body or the controller, so every robot of an experiment is pushed at the same
times in the same directions (the module is the same share of the module list: module
floor(u n) of a body of n modules). The robust fitness draws stream k for its start pose k.

The push is a force impulse/dt on the module's centre of mass during one step (MuJoCo's
`xfrc_applied`, passed to `rollout` as a control input beside the servo targets): the step at
the drawn time (`round(t / dt)`; the sensor rows after it carry the new momentum).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import mujoco


@dataclass(frozen=True)
class Push:
    """One drawn push: time (s), horizontal direction (rad, from +x), module share u in [0, 1)
    and impulse (N s)."""

    time: float
    angle: float
    share: float
    impulse: float

    def module(self, n_modules: int) -> int:
        return min(int(self.share * n_modules), n_modules - 1)

    def step(self, timestep: float) -> int:
        """The step during which the force acts."""
        return int(round(self.time / timestep))


def draw(every: float, impulse: float, seed: int, stream: int, start: float,
         end: float) -> tuple[Push, ...]:
    """The pushes of one episode: one per interval of `every` s from `start` (settling's end)
    while it begins before `end` and lands before it; none when `every` or `impulse` is 0."""
    if every <= 0 or impulse <= 0:
        return ()
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), int(stream), 0x70757368]))
    out = []
    j = 0
    while start + j * every < end:
        u_t, angle, share = rng.random(3)
        t = start + (j + u_t) * every
        if t < end:
            out.append(Push(float(t), float(2 * np.pi * angle), float(share), float(impulse)))
        j += 1
    return tuple(out)


def forces(model: mujoco.MjModel, n_modules: int, pushes: tuple[Push, ...], nstep: int,
           timestep: float) -> np.ndarray:
    """The `xfrc_applied` rows of an episode, (nstep, 6 nbody): zero but for the push steps."""
    import mujoco

    out = np.zeros((nstep, 6 * model.nbody))
    for p in pushes:
        k = p.step(timestep)
        if not 0 <= k < nstep:
            continue
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"m{p.module(n_modules)}")
        f = p.impulse / timestep
        out[k, 6 * b:6 * b + 2] += (f * np.cos(p.angle), f * np.sin(p.angle))
    return out

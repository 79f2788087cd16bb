"""The modular robot's replay: one stored body simulated again in MuJoCo, module boxes at
MODULAR_FPS frames per simulated second, as plain JSON for the report's player (`player.js`).

Rerunning is exact: the task is deterministic given config and seed.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Callable

    from evorobo.genomes.space import GenomeSpace
    from evorobo.tasks.modular.body import Body
    from evorobo.tasks.modular.task import TaskConfig

MODULAR_FPS = 25  # frames per simulated second in the modular player


def _r(a, digits: int = 4) -> list:
    return np.round(np.asarray(a, dtype=np.float64), digits).tolist()


def replay(task: TaskConfig, genome_config: dict, genome: Any,
           body_decoder: Callable[[TaskConfig, dict],
                                  tuple[GenomeSpace, Callable[[Any, int], Body]]]) -> dict:
    """Module boxes (centre, rotation, half sizes) at MODULAR_FPS, and the static stairs, for
    `genome` under `task` (the TaskConfig) and `genome_config` (the `[genome]` table);
    `body_decoder` is the task's (evorobo.tasks.modular.task), handed over by its `replay`."""
    import mujoco

    from evorobo.tasks.modular.sim import applied, prepare, step_loop

    space, decode = body_decoder(task, dict(genome_config))
    body = decode(space.from_json(genome), 0)
    episode = task.episode
    model, data, _, ctrl = prepare(body, task.spec, episode)
    xfrc = applied(model, body, episode)
    floor_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    boxes = [g for g in range(model.ngeom)
             if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX and g != floor_id]
    static = [g for g in boxes if model.geom_bodyid[g] == 0]
    moving = [g for g in boxes if model.geom_bodyid[g] != 0]
    root = [g for g in moving if model.geom_bodyid[g] == 1]
    every = max(1, round(1.0 / (MODULAR_FPS * episode.timestep)))
    frames = []
    for k in range(episode.nstep):
        if k % every == 0:
            frames.append(_r(np.hstack([data.geom_xpos[moving], data.geom_xmat[moving]])))
        step_loop(model, data, ctrl, xfrc, k)
    frames.append(_r(np.hstack([data.geom_xpos[moving], data.geom_xmat[moving]])))
    if not all(math.isfinite(v) for f in frames for row in f for v in row):
        raise ValueError("the episode went numerically unstable")
    return {"kind": "modular", "label": f"{len(moving)} modules on the {task.arena}",
            "dt": episode.timestep * every, "settle": episode.settle,
            "size": _r(model.geom_size[moving]), "root": [moving.index(g) for g in root],
            "static": [_r(np.hstack([data.geom_xpos[g], data.geom_xmat[g], model.geom_size[g]]))
                       for g in static],
            "frames": frames}

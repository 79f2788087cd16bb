"""The pursuit robot's replay: one fresh trial of a stored individual (robot, target and sensor
states every sample), as plain JSON for the report's player (`player.js` beside this file).

Rerunning is exact: the task is deterministic given config and seed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from evorobo.tasks.pursuit.task import TaskConfig

PURSUIT_MAX_SECONDS = 40.0  # the player shows at most this much of a trial


def replay(task: TaskConfig, genome: Any, seed: int,
           max_seconds: float = PURSUIT_MAX_SECONDS) -> dict:
    """One fresh trial (trial 0 of the trial set of the experiment seed `seed`) of a pursuit
    individual under `task` (the TaskConfig): robot, target and sensor states every sample, up
    to `max_seconds`."""
    from evorobo.tasks.pursuit import sim
    from evorobo.tasks.pursuit.genome import parse_tree, table_json, table_of
    from evorobo.tasks.pursuit.model import ACTIONS, check_morph

    arena = task.arena()
    table = table_of(parse_tree(genome["tree"]))
    morph = check_morph(genome["morph"])
    seed = int(seed)
    fit, dist, rows = sim.trace(table, morph, arena, seed)
    keep = rows[:, 0] <= max_seconds + 1e-9
    rows = rows[keep]
    col = {c: rows[:, k] for k, c in enumerate(("t", "rx", "ry", "th", "v", "tx", "ty", "left",
                                                 "right", "action"))}
    return {"kind": "pursuit", "label": f"case {task.case}",
            "trial": {"fitness": round(float(fit), 5), "mean_distance": round(float(dist), 4),
                      "seed": seed},
            "table": table_json(table), "morph": [round(float(v), 3) for v in morph],
            "side": arena.side, "distance": arena.distance, "radius": arena.radius,
            "sensor_radius": arena.sensor_radius, "actions": list(ACTIONS),
            "sensor_axis": getattr(arena, "sensor_axis", "heading"),
            **{k: np.round(v, 4).tolist() for k, v in col.items() if k not in
               ("left", "right", "action")},
            **{k: col[k].astype(int).tolist() for k in ("left", "right", "action")}}

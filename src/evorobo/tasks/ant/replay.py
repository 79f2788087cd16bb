"""The ant's replay: one stored genome (an FSM table or a GP program) run again on its trail
step by step, as plain JSON for the report's player (`player.js` beside this file).

Rerunning is exact: the task is deterministic given config and seed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from evorobo.tasks.ant.task import TaskConfig


def replay(task: TaskConfig, genome: Any) -> dict:
    """`genome` (an FSM table or a GP program, JSON) run again on the trail of `task` (the
    ant's TaskConfig)."""
    from evorobo.tasks.ant.programs import ANT_PSET, parse_program
    from evorobo.tasks.ant.trace import TRACKER_CODES, trace_program, trace_table
    from evorobo.tasks.ant.trails import load_trail

    trail = load_trail(task.trail)
    if isinstance(genome, dict) and "action" in genome:
        act = np.asarray(genome["action"], dtype=np.int64)
        nxt = np.asarray(genome["next"], dtype=np.int64)
        if genome.get("tracker"):  # Tracker's actions (move, right, left, noop) as trace's
            act = TRACKER_CODES[act]
        tr = trace_table(act, nxt, int(genome.get("start", 0)), trail, task.steps)
        label = f"FSM, {len(act)} states"
    else:
        text = genome.get("tree") if isinstance(genome, dict) else genome
        try:
            code = parse_program(text)
        except Exception:  # the GP space's own parser (same primitive set)
            code = ANT_PSET.parse(text)
        tr = trace_program(code, trail, task.steps)
        label = "GP program"
    return {"kind": "ant", "label": label, "trail": trail.name, "food": int(trail.food),
            "grid": ["".join("#" if v else "." for v in row) for row in trail.grid.tolist()],
            "row": tr["row"], "col": tr["col"], "heading": tr["heading"], "eaten": tr["eaten"],
            "steps": task.steps}

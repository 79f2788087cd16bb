"""One ant's path, step by step, for pictures and replays (plain Python: one ant is cheap)."""

from __future__ import annotations

import numpy as np

from evorobo.tasks.ant.programs import compile_program
from evorobo.tasks.ant.trails import Trail

_DR = (0, 1, 0, -1)  # east, south, west, north
_DC = (1, 0, -1, 0)


# TRACKER_CODES[a]: this module's code of Tracker's action a (`bits.ACTIONS`: move, right,
# left, no-op)
TRACKER_CODES = np.array([0, 2, 1, 3])


def walk(action: np.ndarray, nxt: np.ndarray, start: int, trail: Trail, steps: int) -> dict:
    """The machine's run on `trail` step by step, with the kernel's semantics (actions 0 move,
    1 left, 2 right, 3 no-op; it stops once all the food is eaten): a dict of lists, one entry a
    step: the table entry used ("state", "bit": food ahead), the "action" taken and the ant after
    the step ("next": its state, "row", "col", "heading": 0 east, 1 south, 2 west, 3 north,
    "eaten")."""
    h, w = trail.grid.shape
    food = (trail.grid != 0).astype(np.int64).tolist()  # lists: one step indexes them fast
    action, nxt = np.asarray(action, np.int64).tolist(), np.asarray(nxt, np.int64).tolist()
    r = c = d = eaten = 0
    s = int(start)
    total = int(np.count_nonzero(trail.grid))
    out = {k: [] for k in ("state", "bit", "action", "next", "row", "col", "heading", "eaten")}
    states, bits, actions, nexts, rows, cols, headings, eatens = (
        column.append for column in out.values())
    for _ in range(steps):
        if eaten >= total:
            break
        ar, ac = (r + _DR[d]) % h, (c + _DC[d]) % w
        bit = food[ar][ac]
        a = action[s][bit]
        states(s)
        s = nxt[s][bit]
        if a == 0:
            r, c = ar, ac
            if bit:
                food[r][c] = 0
                eaten += 1
        elif a == 1:
            d = (d + 3) % 4
        elif a == 2:
            d = (d + 1) % 4
        bits(bit)
        actions(a)
        nexts(s)
        rows(r)
        cols(c)
        headings(d)
        eatens(eaten)
    return out


def trace_table(action: np.ndarray, nxt: np.ndarray, start: int, trail: Trail,
                steps: int) -> dict[str, list]:
    """A dict of lists: row, col, heading (0 east, 1 south, 2 west, 3 north), eaten, action.
    Actions 0 move, 1 left, 2 right, 3 no-op (Tracker's "think": a step that does nothing;
    Tracker's own codes are `TRACKER_CODES[action]` here).

    Entry 0 is the start; entry t is the state after step t. Same semantics as the kernel.
    """
    run = walk(action, nxt, start, trail, steps)
    names = ("move", "left", "right", "noop")
    return {"row": [0, *run["row"]], "col": [0, *run["col"]], "heading": [0, *run["heading"]],
            "eaten": [0, *run["eaten"]], "action": [None, *(names[a] for a in run["action"])]}


def trace_program(code: np.ndarray, trail: Trail, steps: int) -> dict[str, list]:
    """The step-by-step path of one ant program on `trail` (compiled to its machine first)."""
    action, nxt = compile_program(code)
    return trace_table(action, nxt, 0, trail, steps)

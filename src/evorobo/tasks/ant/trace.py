"""One ant's path, step by step, for pictures and replays (plain Python: one ant is cheap)."""

from __future__ import annotations

import numpy as np

from evorobo.tasks.ant.programs import compile_program
from evorobo.tasks.ant.trails import Trail

_DR = (0, 1, 0, -1)  # east, south, west, north
_DC = (1, 0, -1, 0)


def trace_table(action: np.ndarray, nxt: np.ndarray, start: int, trail: Trail, steps: int):
    """A dict of lists: row, col, heading (0 east, 1 south, 2 west, 3 north), eaten, action.
    Actions 0 move, 1 left, 2 right, 3 no-op (Tracker's "think": a step that does nothing).

    Entry 0 is the start; entry t is the state after step t. Same semantics as the kernel.
    """
    h, w = trail.grid.shape
    food = trail.grid.astype(bool).copy()
    r = c = d = eaten = 0
    s = int(start)
    out = {"row": [0], "col": [0], "heading": [0], "eaten": [0], "action": [None]}
    total = int(food.sum())
    for _ in range(steps):
        if eaten >= total:
            break
        ar, ac = (r + _DR[d]) % h, (c + _DC[d]) % w
        bit = int(food[ar, ac])
        a = int(action[s, bit])
        s = int(nxt[s, bit])
        if a == 0:
            r, c = ar, ac
            if food[r, c]:
                food[r, c] = False
                eaten += 1
        elif a == 1:
            d = (d + 3) % 4
        elif a == 2:
            d = (d + 1) % 4
        for key, v in (("row", r), ("col", c), ("heading", d), ("eaten", eaten),
                       ("action", ("move", "left", "right", "noop")[a])):
            out[key].append(v)
    return out


def trace_program(code: np.ndarray, trail: Trail, steps: int):
    """The step-by-step path of one ant program on `trail` (compiled to its machine first)."""
    action, nxt = compile_program(code)
    return trace_table(action, nxt, 0, trail, steps)

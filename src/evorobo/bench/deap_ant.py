"""The artificial ant built on DEAP's own GP primitives and `gp.compile`, for benchmarks.

It follows DEAP's `examples/gp/ant.py` with two changes so that it has exactly evorobo's
semantics: it uses evorobo's trails, and it stops as soon as all food is eaten (DEAP's example
runs to the step limit; the food count is the same either way, the steps used are not).
DEAP is a `bench` extra: import this module only when DEAP is installed.
"""

from __future__ import annotations

from functools import partial
from typing import TYPE_CHECKING

import numpy as np
from deap import gp

from evorobo.tasks.ant.programs import ANT_PSET
from evorobo.tasks.ant.trails import Trail

if TYPE_CHECKING:
    from collections.abc import Callable


def _progn(*args):
    for arg in args:
        arg()


def prog2(out1: Callable[[], object], out2: Callable[[], object]) -> Callable[[], None]:
    """DEAP's `prog2`: run two branches in turn."""
    return partial(_progn, out1, out2)


def prog3(out1: Callable[[], object], out2: Callable[[], object],
          out3: Callable[[], object]) -> Callable[[], None]:
    """DEAP's `prog3`: run three branches in turn."""
    return partial(_progn, out1, out2, out3)


def _if_then_else(condition, out1, out2):
    out1() if condition() else out2()


class AntSimulator:
    """DEAP's artificial-ant simulator with evorobo's semantics (the move limit, the trail,
    eating), the peer of the ant kernel."""
    direction = ["north", "east", "south", "west"]
    dir_row = [-1, 0, 1, 0]
    dir_col = [0, 1, 0, -1]

    def __init__(self, trail: Trail, max_moves: int):
        self.max_moves = max_moves
        self.grid = trail.grid.astype(bool).tolist()
        self.rows, self.cols = trail.grid.shape
        self.total = trail.food
        self._reset()

    def _reset(self):
        self.row = self.col = 0
        self.dir = 1
        self.moves = 0
        self.eaten = 0
        self.food = [row[:] for row in self.grid]

    def _can_act(self):
        return self.moves < self.max_moves and self.eaten < self.total

    def turn_left(self) -> None:
        if self._can_act():
            self.moves += 1
            self.dir = (self.dir - 1) % 4

    def turn_right(self) -> None:
        if self._can_act():
            self.moves += 1
            self.dir = (self.dir + 1) % 4

    def move_forward(self) -> None:
        if self._can_act():
            self.moves += 1
            self.row = (self.row + self.dir_row[self.dir]) % self.rows
            self.col = (self.col + self.dir_col[self.dir]) % self.cols
            if self.food[self.row][self.col]:
                self.eaten += 1
                self.food[self.row][self.col] = False

    def sense_food(self) -> bool:
        r = (self.row + self.dir_row[self.dir]) % self.rows
        c = (self.col + self.dir_col[self.dir]) % self.cols
        return self.food[r][c]

    def if_food_ahead(self, out1: Callable[[], object],
                      out2: Callable[[], object]) -> Callable[[], None]:
        return partial(_if_then_else, self.sense_food, out1, out2)

    def run(self, routine: Callable[[], object]) -> None:
        self._reset()
        while self._can_act():
            routine()


def make_pset(ant: AntSimulator) -> gp.PrimitiveSet:
    """The Koza ant's primitive set in DEAP, bound to `ant`."""
    pset = gp.PrimitiveSet("MAIN", 0)
    pset.addPrimitive(ant.if_food_ahead, 2)
    pset.addPrimitive(prog2, 2)
    pset.addPrimitive(prog3, 3)
    pset.addTerminal(ant.move_forward)
    pset.addTerminal(ant.turn_left)
    pset.addTerminal(ant.turn_right)
    return pset


DEAP_NAME = {
    "if-food-ahead": "if_food_ahead",
    "progn2": "prog2",
    "progn3": "prog3",
    "move": "move_forward",
    "left": "turn_left",
    "right": "turn_right",
}


def to_deap_string(code: np.ndarray) -> str:
    """DEAP's text form, e.g. ``if_food_ahead(move_forward, turn_left)``."""
    out = []
    stack: list[int] = []
    for op in np.asarray(code).tolist():
        p = ANT_PSET.primitives[op]
        name = DEAP_NAME[p.name]
        if stack and out and not out[-1].endswith("("):
            out.append(", ")
        if p.arity:
            out.append(name + "(")
            stack.append(p.arity)
        else:
            out.append(name)
            while stack:
                stack[-1] -= 1
                if stack[-1]:
                    break
                stack.pop()
                out.append(")")
    return "".join(out)


class DeapAntEvaluator:
    """Evaluate programs with DEAP: `evaluate(tree) -> (food, steps)`."""

    def __init__(self, trail: Trail, steps: int):
        self.ant = AntSimulator(trail, steps)
        self.pset = make_pset(self.ant)

    def tree(self, code: np.ndarray) -> gp.PrimitiveTree:
        return gp.PrimitiveTree.from_string(to_deap_string(code), self.pset)

    def evaluate(self, tree: gp.PrimitiveTree) -> tuple[int, int]:
        routine = gp.compile(tree, self.pset)
        self.ant.run(routine)
        return self.ant.eaten, self.ant.moves

"""Slow, obviously-correct references for the ant kernel: a tree-walking Koza interpreter and a
plain FSM stepper. They share nothing with the kernel but the trail grid."""

from __future__ import annotations

DIRS = [(0, 1), (1, 0), (0, -1), (-1, 0)]  # east, south, west, north (row grows downwards)


class Ant:
    def __init__(self, grid, limit):
        self.food_left = {(r, c) for r, row in enumerate(grid) for c, v in enumerate(row) if v}
        self.total = len(self.food_left)
        self.h, self.w = len(grid), len(grid[0])
        self.r = self.c = 0
        self.d = 0
        self.steps = 0
        self.eaten = 0
        self.limit = limit

    def done(self):
        return self.steps >= self.limit or self.eaten >= self.total

    def ahead(self):
        dr, dc = DIRS[self.d]
        return (self.r + dr) % self.h, (self.c + dc) % self.w

    def food_ahead(self):
        return self.ahead() in self.food_left

    def act(self, name):
        self.steps += 1
        if name == "move":
            self.r, self.c = self.ahead()
            if (self.r, self.c) in self.food_left:
                self.food_left.remove((self.r, self.c))
                self.eaten += 1
        elif name == "left":
            self.d = (self.d - 1) % 4
        elif name == "right":
            self.d = (self.d + 1) % 4
        else:
            raise ValueError(name)


def tree_of(text):
    """Nested tuples from an S-expression, by a parser independent of evorobo's."""
    tokens = text.replace("(", " ( ").replace(")", " ) ").split()
    pos = 0

    def expr():
        nonlocal pos
        tok = tokens[pos]
        pos += 1
        if tok != "(":
            return (tok.lower(),)
        name = tokens[pos].lower()
        pos += 1
        kids = []
        while tokens[pos] != ")":
            kids.append(expr())
        pos += 1
        return (name, *kids)

    return expr()


def interpret(tree, grid, limit):
    ant = Ant(grid, limit)

    def run(node):
        if ant.done():
            return
        name, kids = node[0], node[1:]
        if name == "if-food-ahead":
            run(kids[0] if ant.food_ahead() else kids[1])
        elif name in ("progn2", "progn3"):
            for k in kids:
                run(k)
        else:
            ant.act(name)

    while not ant.done():
        run(tree)
    return ant.eaten, ant.steps


def step_fsm(action, nxt, start, grid, limit):
    """action[s][bit] in 'move'/'left'/'right' names, nxt[s][bit] ints."""
    ant = Ant(grid, limit)
    s = start
    while not ant.done():
        bit = int(ant.food_ahead())
        ant.act(action[s][bit])
        s = nxt[s][bit]
    return ant.eaten, ant.steps


def executed(tree, grid, limit):
    """The prefix positions of the nodes a run went through: each leaf that acted and each node
    above one (`run_programs(..., marks=)` marks the leaves among them)."""
    ant = Ant(grid, limit)
    nodes = []  # (node, position) in prefix order

    def number(node):
        nodes.append(node)
        pos = len(nodes) - 1
        kids = [number(k) for k in node[1:]]
        return (pos, kids)

    index = number(tree)
    marked = set()

    def run(node, at):
        if ant.done():
            return False
        pos, kids_at = at
        name, kids = node[0], node[1:]
        if name == "if-food-ahead":
            k = 0 if ant.food_ahead() else 1
            hit = run(kids[k], kids_at[k])
        elif name in ("progn2", "progn3"):
            hit = False
            for k, kid in enumerate(kids):
                hit |= run(kid, kids_at[k])
        else:
            ant.act(name)
            hit = True
        if hit:
            marked.add(pos)
        return hit

    while not ant.done():
        run(tree, index)
    return marked

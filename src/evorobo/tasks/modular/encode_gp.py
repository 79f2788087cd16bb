"""GP trees that build bodies: a turtle grows modules on the lattice.

The interpreter walks the tree with a cursor (current module, heading face, up face); the root
starts at module 0 heading +x with +z up. Node functions (type `node`):
- ``(attach J N)``: add a module on the heading face with joint J, continue N from it;
- ``(branch A B)``: run A and B from the same cursor (the result is A's end);
- ``(repeat N)``: run N, then N again from where the first ended;
- ``(mirror N)``: run N, then N reflected left<->right (a bilateral pair);
- ``(left N)``, ``(right N)``, ``(up N)``, ``(down N)``: turn the heading, then run N.
Terminals: ``module`` (a rigid cube on the heading face) and ``end`` (stop).
Joint terminals (type `joint`): ``rigid`` or a hinge about the side (s) or up (u) axis of the
cursor with phase 0/90/180/270 degrees: ``hs0`` ... ``hu270``. Amplitude and frequency are
shared parameters of the encoding (`gp_amplitude`, `gp_frequency`).

An attachment into an occupied cell or past the module cap is skipped with its whole subtree,
so every tree gives a valid body; a visit budget bounds the work of nested repeats.
"""

from __future__ import annotations

import numpy as np

from evorobo.genomes.gp import Primitive, PrimitiveSet
from evorobo.tasks.modular.body import FACES, RIGID, Body, BodyBuilder

_PHASES = (0, 90, 180, 270)
_JOINTS = ["rigid"] + [f"h{a}{p}" for a in "su" for p in _PHASES]

MODULAR_PSET = PrimitiveSet(
    [
        Primitive("attach", "node", ("joint", "node")),
        Primitive("branch", "node", ("node", "node")),
        Primitive("repeat", "node", ("node",)),
        Primitive("mirror", "node", ("node",)),
        Primitive("left", "node", ("node",)),
        Primitive("right", "node", ("node",)),
        Primitive("up", "node", ("node",)),
        Primitive("down", "node", ("node",)),
        Primitive("module", "node"),
        Primitive("end", "node"),
        *[Primitive(name, "joint") for name in _JOINTS],
    ],
    root_type="node",
)

_FACE_OF = {tuple(v): i for i, v in enumerate(FACES.tolist())}


def _face(v) -> int:
    return _FACE_OF[tuple(int(x) for x in v)]


class _Turtle:
    def __init__(self, pset: PrimitiveSet, code: np.ndarray, builder: BodyBuilder,
                 amplitude: float, budget: int):
        self.ops = [pset.primitives[int(c)].name for c in code]
        self.ends = [pset.subtree_end(code, i) for i in range(len(code))]
        self.b = builder
        self.amplitude = amplitude
        self.budget = budget

    def joint(self, name: str, heading: int, up: int, flip: bool):
        if name == "rigid":
            return RIGID, 0.0
        h, u = FACES[heading], FACES[up]
        side = np.cross(u, h)  # left of the heading
        axis_vec = side if name[1] == "s" else u
        axis = int(np.flatnonzero(axis_vec)[0])
        return axis, np.deg2rad(float(name[2:]))

    def run(self, i: int, mod: int, heading: int, up: int, flip: bool):
        """Execute the subtree at i; returns the end cursor (module, heading, up)."""
        self.budget -= 1
        if self.budget < 0 or self.b.full:
            return mod, heading, up
        op = self.ops[i]
        h, u = FACES[heading], FACES[up]
        if op == "end":
            return mod, heading, up
        if op == "module":
            new = self.b.attach(mod, heading, RIGID)
            return (new if new >= 0 else mod), heading, up
        if op == "attach":
            j = i + 1
            node = self.ends[j]
            axis, phase = self.joint(self.ops[j], heading, up, flip)
            new = self.b.attach(mod, heading, axis, self.amplitude if axis != RIGID else 0.0,
                                phase, 0.0)
            if new < 0:
                return mod, heading, up
            return self.run(node, new, heading, up, flip)
        a = i + 1
        if op == "branch":
            end = self.run(a, mod, heading, up, flip)
            self.run(self.ends[a], mod, heading, up, flip)
            return end
        if op == "repeat":
            m2, h2, u2 = self.run(a, mod, heading, up, flip)
            return self.run(a, m2, h2, u2, flip)
        if op == "mirror":
            end = self.run(a, mod, heading, up, flip)
            self.run(a, mod, heading, up, not flip)
            return end
        if op in ("left", "right"):
            turn_left = (op == "left") != flip
            nh = np.cross(u, h) if turn_left else np.cross(h, u)
            return self.run(a, mod, _face(nh), up, flip)
        if op == "up":
            return self.run(a, mod, up, _face(-h), flip)
        if op == "down":
            return self.run(a, mod, _face(-u), heading, flip)
        raise ValueError(f"not a node primitive: {op}")


def decode(code: np.ndarray, max_modules: int, amplitude: float = 0.7, frequency: float = 1.0,
           budget: int = 5000, pset: PrimitiveSet = MODULAR_PSET) -> Body:
    """The body a GP program builds (a turtle adding modules and joints), at most `max_modules`,
    its joints' oscillation set by the program."""
    b = BodyBuilder(max_modules)
    _Turtle(pset, np.asarray(code), b, amplitude, budget).run(0, 0, 0, 4, False)
    return b.build(frequency)

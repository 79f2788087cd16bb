"""Bodies made of identical cube modules on an integer lattice.

A body is a tree of modules. Module 0 (the root) sits at lattice cell (0, 0, 0); every other
module sits in the cell next to its parent, across one of the parent's six faces, joined to it by
a hinge (axis perpendicular to that face) or rigidly. In the rest pose all cubes keep the world
orientation, so a hinge axis is one of the lattice axes x, y, z.

Growth goes through `BodyBuilder`, which both genomes use: an attachment into an occupied cell
is skipped (repair by omission, so no body ever overlaps itself) and so is any attachment past
the module cap. Every genome therefore develops into a valid body.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from evorobo.errors import UserError

# The six faces as unit lattice steps: +x, -x, +y, -y, +z, -z.
FACES = np.array(
    [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.int64
)
RIGID = -1  # joint axis code of a rigid connection (and of the root)


def perpendicular_axes(face: int) -> tuple[int, int]:
    """The two lattice axes (0 x, 1 y, 2 z) perpendicular to a face's normal."""
    normal_axis = face // 2
    return tuple(a for a in range(3) if a != normal_axis)  # type: ignore[return-value]


@dataclass(frozen=True)
class ModuleSpec:
    """Physical constants of the cube module (the values measured to behave well by default).

    size: edge length (m); mass: kg; joint_range: hinge limit (deg, symmetric);
    kp: position-servo gain (N m / rad); kv: servo velocity gain (N m s / rad);
    torque: servo torque limit (N m); damping: joint damping; armature: rotor inertia added to
    each hinge (keeps a 2 ms step stable for light cubes); shrink: how much each collision box
    face is pulled in (m), so touching but unjoined neighbours do not collide at rest;
    friction: sliding friction with the ground; max_speed: the servo's speed limit (rad/s,
    0 = none; default 60 degrees per 0.1 s, a hobby servo's rating, see `control`).
    """

    size: float = 0.05
    mass: float = 0.1
    joint_range: float = 90.0
    kp: float = 2.0
    kv: float = 0.05
    torque: float = 1.0
    damping: float = 0.02
    armature: float = 0.001
    shrink: float = 0.0015
    friction: float = 1.0
    max_speed: float = 10.471975511965976  # deg2rad(60) / 0.1 s

    def __post_init__(self):
        for name in ("size", "mass", "joint_range", "kp", "torque"):
            if not getattr(self, name) > 0:
                raise UserError(f"task.module_{name} must be > 0")
        if not self.max_speed >= 0:
            raise UserError("task.max_speed must be >= 0")
        if not 0 <= self.shrink < self.size / 4:
            raise UserError("task.module_shrink must be in [0, size/4)")


@dataclass(frozen=True)
class Body:
    """Modules and their joints; arrays are indexed by module (module 0 is the root).

    cells int64[n,3] lattice cells; parent int64[n] (-1 for the root); face int64[n] the parent's
    face the module hangs on; axis int64[n] hinge axis (0 x, 1 y, 2 z) or RIGID;
    amplitude, phase, offset float64[n]: the periodic controller of the joint into each module
    (amplitude and offset as fractions of the joint range, phase in radians); frequency (Hz) is
    shared by all joints.
    """

    cells: np.ndarray
    parent: np.ndarray
    face: np.ndarray
    axis: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    offset: np.ndarray
    frequency: float

    @property
    def n_modules(self) -> int:
        return int(len(self.cells))

    @property
    def joints(self) -> np.ndarray:
        """Indices of the modules that hang on a hinge (one actuator each)."""
        return np.flatnonzero(self.axis >= 0)

    def structure_hash(self) -> str:
        """Hash of the shape and joint axes only (what a body looks like)."""
        h = hashlib.blake2b(digest_size=12)
        for a in (self.cells, self.parent, self.face, self.axis):
            h.update(np.ascontiguousarray(a, dtype=np.int64).tobytes())
        return h.hexdigest()

    def control_key(self) -> bytes:
        """Exact bytes of the controller parameters of the actuated joints."""
        j = self.joints
        parts = [self.amplitude[j], self.phase[j], self.offset[j], np.array([self.frequency])]
        return b"".join(np.ascontiguousarray(p, dtype=np.float64).tobytes() for p in parts)

    def key(self) -> str:
        """Cache key: identical bodies with identical controllers behave identically."""
        h = hashlib.blake2b(digest_size=16)
        h.update(self.structure_hash().encode())
        h.update(self.control_key())
        return h.hexdigest()

    def to_json(self) -> dict:
        return {
            "cells": self.cells.tolist(),
            "parent": self.parent.tolist(),
            "face": self.face.tolist(),
            "axis": self.axis.tolist(),
            "amplitude": self.amplitude.tolist(),
            "phase": self.phase.tolist(),
            "offset": self.offset.tolist(),
            "frequency": float(self.frequency),
        }

    @staticmethod
    def from_json(obj: dict) -> Body:
        ints = {k: np.array(obj[k], dtype=np.int64) for k in ("cells", "parent", "face", "axis")}
        floats = {k: np.array(obj[k], dtype=np.float64) for k in ("amplitude", "phase", "offset")}
        ints["cells"] = ints["cells"].reshape(-1, 3)
        return Body(**ints, **floats, frequency=float(obj["frequency"]))


class BodyBuilder:
    """Grows a body one module at a time; refuses overlaps and modules past the cap."""

    def __init__(self, max_modules: int):
        if max_modules < 1:
            raise UserError("task.max_modules must be >= 1")
        self.max_modules = int(max_modules)
        self.cells: list[tuple[int, int, int]] = [(0, 0, 0)]
        self.occupied = {(0, 0, 0): 0}
        self.parent = [-1]
        self.face = [-1]
        self.axis = [RIGID]
        self.amplitude = [0.0]
        self.phase = [0.0]
        self.offset = [0.0]

    @property
    def full(self) -> bool:
        return len(self.cells) >= self.max_modules

    def attach(
        self, parent: int, face: int, axis: int, amplitude: float = 0.0, phase: float = 0.0,
        offset: float = 0.0,
    ) -> int:
        """Add a module on `parent`'s `face`; returns its index, or -1 if refused."""
        if self.full:
            return -1
        if axis != RIGID and axis == face // 2:
            raise ValueError("a hinge axis must be perpendicular to the face")
        p = self.cells[parent]
        step = FACES[face]
        cell = (p[0] + int(step[0]), p[1] + int(step[1]), p[2] + int(step[2]))
        if cell in self.occupied:
            return -1
        idx = len(self.cells)
        self.cells.append(cell)
        self.occupied[cell] = idx
        self.parent.append(parent)
        self.face.append(face)
        self.axis.append(axis)
        self.amplitude.append(float(amplitude))
        self.phase.append(float(phase))
        self.offset.append(float(offset))
        return idx

    def build(self, frequency: float) -> Body:
        return Body(
            cells=np.array(self.cells, dtype=np.int64).reshape(-1, 3),
            parent=np.array(self.parent, dtype=np.int64),
            face=np.array(self.face, dtype=np.int64),
            axis=np.array(self.axis, dtype=np.int64),
            amplitude=np.array(self.amplitude, dtype=np.float64),
            phase=np.array(self.phase, dtype=np.float64),
            offset=np.array(self.offset, dtype=np.float64),
            frequency=float(frequency),
        )


def check_body(body: Body) -> None:
    """Raise ValueError unless the body is a valid tree of non-overlapping neighbouring cubes."""
    n = body.n_modules
    if n < 1 or tuple(body.cells[0]) != (0, 0, 0) or body.parent[0] != -1:
        raise ValueError("module 0 must be the root at (0, 0, 0)")
    if len({tuple(c) for c in body.cells.tolist()}) != n:
        raise ValueError("two modules share a cell")
    for i in range(1, n):
        p = int(body.parent[i])
        if not 0 <= p < i:
            raise ValueError(f"module {i} has parent {p}")
        if not np.array_equal(body.cells[i] - body.cells[p], FACES[body.face[i]]):
            raise ValueError(f"module {i} is not on face {body.face[i]} of its parent")
        a = int(body.axis[i])
        if a != RIGID and a == body.face[i] // 2:
            raise ValueError(f"module {i} has a hinge axis along its face normal")

"""Hand-built bodies: the chapter's two robots written by hand, kept as data in the package.

`data/handbuilt.json` lists each body as a module list (parent, face, joint axis) together with
the lattice cells it is meant to occupy, written out separately so that a test can check that
the list develops into the intended shape. Every body is also given in the genomes the study
evolves, so that it is known to lie inside the search space:
- a *complete Messy GA genome* (every locus named, `messy_values`), which the plane study's
  decoder turns into the same body (and the stairs task too, with `genome.kind = "messy"`);
- for the stairs bodies, a *GP tree* (`gp`), which the stairs study's turtle develops into the
  same shape and joint axes.

The controller is left open: `Controlled(body, ...)` sets every hinge's amplitude, phase and
offset and the shared frequency from a vector x in [0, 1]^(3 hinges + 1), with the meaning the
Messy GA's loci have (amplitude v, phase 2 pi v, offset offset_range (2 v - 1), frequency
f_min + v (f_max - f_min)), by writing x into those loci of the body's Messy GA genome and
decoding it with the task's own decoder; `Controlled.genome(x)` is that genome, which the
plane task (or the stairs task with a messy genome) scores exactly as the optimiser did.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from evorobo.errors import UserError
from evorobo.tasks.modular import encode_messy
from evorobo.tasks.modular.body import RIGID, Body, BodyBuilder, perpendicular_axes

if TYPE_CHECKING:
    from collections.abc import Iterable

    from numpy.typing import ArrayLike

DATA = Path(__file__).with_name("data") / "handbuilt.json"
FACE_NAMES = ("+x", "-x", "+y", "-y", "+z", "-z")
JOINT_NAMES = {"rigid": RIGID, "x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class HandBuilt:
    """One hand-built body. task: plane or stairs (the arena it is made for); role: "finding"
    (the chapter's robot) or "control" (the same body without the legs or the support);
    base: the name of its control body (itself for a control); shape: what the detectors
    should read at rest (plane: legs perpendicular to the roll axis; stairs: the rear support's
    shape); modules: (parent, face, joint) per module after the root; cells: the intended
    lattice cells; gp: the stairs bodies' GP tree (None otherwise); reading: plane, which
    rotation the body is made for, "roll" (about the axle) or "yaw" (turning on the spot)."""

    name: str
    task: str
    role: str
    base: str
    description: str
    shape: str
    legs: int
    modules: tuple[tuple[int, str, str], ...]
    cells: tuple[tuple[int, int, int], ...]
    gp: str | None = None
    reading: str = ""

    def body(self, frequency: float = 1.0) -> Body:
        """The body with a neutral controller (amplitude 0, phase 0, offset 0)."""
        b = BodyBuilder(len(self.modules) + 1)
        for k, (parent, face, joint) in enumerate(self.modules):
            f = FACE_NAMES.index(face)
            if b.attach(parent, f, JOINT_NAMES[joint]) != k + 1:
                raise ValueError(f"{self.name}: module {k + 1} does not fit")
        return b.build(frequency)


def _entry(obj: dict) -> HandBuilt:
    try:
        mods = tuple((int(p), str(f), str(j)) for p, f, j in obj["modules"])
        for _, f, j in mods:
            if f not in FACE_NAMES or j not in JOINT_NAMES:
                raise ValueError(f"face {f!r} or joint {j!r}")
        return HandBuilt(
            name=str(obj["name"]), task=str(obj["task"]), role=str(obj["role"]),
            base=str(obj["base"]), description=str(obj["description"]),
            shape=str(obj["shape"]), legs=int(obj.get("legs", 0)), modules=mods,
            cells=tuple(tuple(int(v) for v in c) for c in obj["cells"]), gp=obj.get("gp"),
            reading=str(obj.get("reading", "roll" if obj["task"] == "plane" else "")))
    except (KeyError, TypeError, ValueError) as exc:
        raise UserError(f"hand-built body {obj.get('name', '?')!r}: {exc}") from None


def load(path: Path = DATA) -> list[HandBuilt]:
    """Every hand-built body in the data file, in file order."""
    try:
        obj = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise UserError(f"hand-built bodies: cannot read {path}: {exc}") from None
    return [_entry(e) for e in obj["bodies"]]


def by_name(names: Iterable[str], path: Path = DATA) -> list[HandBuilt]:
    """The hand-built bodies called `names`; an unknown name is a one-line `UserError` listing the
    known ones."""
    known = {h.name: h for h in load(path)}
    out = []
    for n in names:
        if n not in known:
            raise UserError(f"--bodies: no hand-built body {n!r} (known: "
                            f"{', '.join(known)})")
        out.append(known[n])
    return out


def n_params(body: Body) -> int:
    """Controller parameters: amplitude, phase and offset of each hinge, one shared frequency."""
    return 3 * int(len(body.joints)) + 1


def messy_values(body: Body, max_modules: int, offset_range: float,
                 freq_range: tuple[float, float]) -> np.ndarray:
    """A full vector of Messy GA locus values that `encode_messy.decode` develops into `body`
    (shape, joints and controller; the shape's values sit mid-bin, so no rounding moves a
    choice)."""
    n = body.n_modules
    if n > max_modules:
        raise ValueError(f"{n} modules do not fit a cap of {max_modules}")
    nf = encode_messy.NF
    v = np.zeros(encode_messy.n_loci(max_modules))
    top = np.nextafter(1.0, 0.0)
    for k in range(max_modules - 1):
        f = v[nf * k:nf * (k + 1)]
        i = k + 1  # slot k builds module i (slots are built in order, none skipped)
        if i >= n:
            f[0] = 0.25  # absent
            continue
        face = int(body.face[i])
        joint = 0 if body.axis[i] == RIGID else 1 + perpendicular_axes(face).index(
            int(body.axis[i]))
        f[0] = 0.75
        f[1] = (int(body.parent[i]) + 0.5) / i
        f[2] = (face + 0.5) / 6
        f[3] = (joint + 0.5) / 3
        f[4] = min(float(body.amplitude[i]), top)
        f[5] = (float(body.phase[i]) / (2 * np.pi)) % 1.0
        f[6] = (float(body.offset[i]) / offset_range + 1) / 2 if offset_range > 0 else 0.5
    lo, hi = freq_range
    v[-1] = (body.frequency - lo) / (hi - lo) if hi > lo else 0.0
    return np.clip(v, 0.0, top)


def controller_loci(body: Body) -> np.ndarray:
    """The Messy GA loci of the controller, in the order of `with_controller`'s vector:
    (amplitude, phase, offset) of each hinge in module order, then the frequency."""
    nf = encode_messy.NF
    out = [nf * (int(i) - 1) + f for i in body.joints for f in (4, 5, 6)]
    return np.array(out + [-1], dtype=np.int64)


class Controlled:
    """A hand-built body whose controller is set from x in [0, 1]^n_params: the body is always
    developed by the Messy GA's own decoder, so the robot the optimiser scored is exactly the
    genome `genome(x)` (a complete messy genome the task decodes to the same robot)."""

    def __init__(self, body: Body, max_modules: int, offset_range: float,
                 freq_range: tuple[float, float]):
        self.shape = body
        self.max_modules = int(max_modules)
        self.offset_range = float(offset_range)
        self.freq_range = (float(freq_range[0]), float(freq_range[1]))
        self.base = messy_values(body, max_modules, offset_range, freq_range)
        self.loci = controller_loci(body)
        self.n = len(self.loci)
        check = encode_messy.decode(self.base, max_modules, offset_range, freq_range)
        if check.structure_hash() != body.structure_hash():
            raise ValueError("the Messy GA does not develop this body as written")

    def values(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        if x.shape != (self.n,):
            raise ValueError(f"expected {self.n} controller values, got {x.shape}")
        v = self.base.copy()
        v[self.loci] = np.clip(x, 0.0, np.nextafter(1.0, 0.0))
        return v

    def body(self, x: ArrayLike) -> Body:
        return encode_messy.decode(self.values(x), self.max_modules, self.offset_range,
                                   self.freq_range)

    def genome(self, x: ArrayLike) -> dict:
        """The robot as a complete Messy GA genome (JSON form: every locus named once)."""
        v = self.values(x)
        return {"loci": list(range(len(v))), "values": v.tolist()}

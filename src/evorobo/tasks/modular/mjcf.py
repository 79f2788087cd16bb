"""Development of a body into a MuJoCo model (MJCF text).

Each cube is one MuJoCo body nested under its parent, offset by one module size across the face
it hangs on. A hinge sits at the centre of the shared face; its position servo (`<position>`
actuator) has gain kp, velocity gain kv and a torque limit. Collision boxes are shrunk by
`spec.shrink` per face so neighbouring cubes that are not joined do not touch at rest (those
contacts dominated the cost). MuJoCo already ignores contacts between a parent and its child.

The arena is a floor plane plus, for the stairs task, a flight of steps along +x. The body is
placed with its front face at x = 0, centred on y = 0, its lowest collision face 1 mm above the
floor. Sensors give the centre of mass (`subtreecom` of the root), then every module's centre
(`framepos`) and orientation (`framequat`) at every step.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from evorobo.tasks.modular.body import FACES, Body, ModuleSpec

AXES = ("1 0 0", "0 1 0", "0 0 1")


@dataclass(frozen=True)
class Stairs:
    """A flight of `count` steps of height `rise` and tread `depth` (m), starting `start` m in
    front of the body; `width` across y. The last tread is `top` m long (long enough that no
    body reaches its end within an episode)."""

    rise: float = 0.05
    depth: float = 0.15
    count: int = 5
    start: float = 0.1
    width: float = 2.0
    top: float = 3.0


def _fmt(x: float) -> str:
    return repr(float(x))


def _tag(indent: str, tag: str, **attrs) -> str:
    """One empty MJCF element, `<tag key="value" .../>`, its attributes in the order given: a
    string as it is, a number by `_fmt`, a sequence of numbers by `_fmt` joined by spaces."""
    def text(v) -> str:
        if isinstance(v, str):
            return v
        if isinstance(v, (tuple, list, np.ndarray)):
            return " ".join(_fmt(x) for x in v)
        return _fmt(v)

    return f'{indent}<{tag} ' + " ".join(f'{k}="{text(v)}"' for k, v in attrs.items()) + "/>"


def placement(body: Body, spec: ModuleSpec, shift: tuple[float, float, float] = (0.0, 0.0, 0.0),
              yaw: float = 0.0) -> np.ndarray:
    """World position of the root cube's centre (plus `shift`: hand-placed test bodies and the
    robust fitness's start poses). `yaw` (rad) turns the body about the vertical line through
    the centre of its bounding box (in x and y) before the shift."""
    s = spec.size
    lo = body.cells.min(axis=0)
    hi = body.cells.max(axis=0)
    x = -hi[0] * s - s / 2
    y = -(lo[1] + hi[1]) / 2 * s
    z = -lo[2] * s + (s / 2 - spec.shrink) + 0.001
    pos = np.array([x, y, z])
    if yaw != 0.0:  # about the box's centre: the root's offset from it turns with the body
        c = pos[:2] + (lo[:2] + hi[:2]) / 2 * s
        cy, sy = np.cos(yaw), np.sin(yaw)
        d = pos[:2] - c
        pos[:2] = c + np.array([cy * d[0] - sy * d[1], sy * d[0] + cy * d[1]])
    return pos + np.asarray(shift, dtype=np.float64)


def body_xml(body: Body, spec: ModuleSpec, shift: tuple[float, float, float] = (0.0, 0.0, 0.0),
             yaw: float = 0.0) -> str:
    """The MJCF of a body's modules: nested bodies, one hinge joint where the body has one; the
    root turned by `yaw` (rad) about the vertical (`placement`), written only when not 0."""
    s = spec.size
    h = s / 2 - spec.shrink
    children: list[list[int]] = [[] for _ in range(body.n_modules)]
    for i in range(1, body.n_modules):
        children[int(body.parent[i])].append(i)
    rng = np.deg2rad(spec.joint_range)
    lines: list[str] = []

    def emit(i: int, indent: str) -> None:
        turn = ""
        if i == 0:
            pos = placement(body, spec, shift, yaw)
            if yaw != 0.0:
                turn = f' quat="{_fmt(np.cos(yaw / 2))} 0 0 {_fmt(np.sin(yaw / 2))}"'
        else:
            pos = FACES[body.face[i]] * s
        lines.append(f'{indent}<body name="m{i}" pos="{" ".join(_fmt(p) for p in pos)}"{turn}>')
        if i == 0:
            lines.append(_tag(indent + "  ", "freejoint", name="root"))
        elif body.axis[i] >= 0:
            lines.append(_tag(indent + "  ", "joint", name=f"j{i}", type="hinge",
                              axis=AXES[body.axis[i]], pos=-FACES[body.face[i]] * s / 2,
                              range=(-rng, rng)))
        lines.append(_tag(indent + "  ", "geom", name=f"g{i}", type="box", size=(h, h, h),
                          mass=spec.mass, material="root" if i == 0 else "cube"))
        for c in children[i]:
            emit(c, indent + "  ")
        lines.append(f"{indent}</body>")

    emit(0, "    ")
    return "\n".join(lines)


def actuators_xml(body: Body, spec: ModuleSpec) -> str:
    """The MJCF position servos of a body's joints (gains, ranges and torque limits of `spec`)."""
    rng = np.deg2rad(spec.joint_range)
    return "\n".join(_tag("    ", "position", name=f"a{i}", joint=f"j{i}", kp=spec.kp, kv=spec.kv,
                          ctrlrange=(-rng, rng), forcerange=(-spec.torque, spec.torque))
                     for i in body.joints.tolist())


def stairs_xml(stairs: Stairs) -> str:
    """The MJCF boxes of a flight of stairs."""
    out = []
    for k in range(1, stairs.count + 1):
        x0 = stairs.start + (k - 1) * stairs.depth
        length = stairs.top if k == stairs.count else stairs.depth
        hz = k * stairs.rise / 2
        out.append(_tag("    ", "geom", name=f"step{k}", type="box", material="step",
                        pos=f"{_fmt(x0 + length / 2)} 0 {_fmt(hz)}",
                        size=(length / 2, stairs.width / 2, hz)))
    return "\n".join(out)


def sensors_xml(body: Body) -> str:
    """The centre of mass, then each module's centre and orientation (world frame)."""
    out = [_tag("    ", "subtreecom", name="com", body="m0")]
    for i in range(body.n_modules):
        out.append(_tag("    ", "framepos", name=f"p{i}", objtype="xbody", objname=f"m{i}"))
    for i in range(body.n_modules):
        out.append(_tag("    ", "framequat", name=f"q{i}", objtype="xbody", objname=f"m{i}"))
    return "\n".join(out)


def model_xml(body: Body, spec: ModuleSpec, stairs: Stairs | None = None,
              timestep: float = 0.002, shift: tuple[float, float, float] = (0.0, 0.0, 0.0),
              yaw: float = 0.0) -> str:
    """The whole MJCF model: floor (and stairs), the body, its servos and the sensors the fitness
    reads."""
    return f"""<mujoco model="modular">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{_fmt(timestep)}" integrator="implicitfast"/>
  <default>
    <joint damping="{_fmt(spec.damping)}" armature="{_fmt(spec.armature)}"/>
    <geom friction="{_fmt(spec.friction)} 0.005 0.0001"/>
  </default>
  <visual>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
  </visual>
  <asset>
    <material name="cube" rgba="0.85 0.55 0.2 1"/>
    <material name="root" rgba="0.2 0.45 0.85 1"/>
    <material name="step" rgba="0.6 0.6 0.6 1"/>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256"
             rgb1="0.92 0.92 0.92" rgb2="0.8 0.8 0.8"/>
    <material name="floor" texture="grid" texrepeat="20 20"/>
  </asset>
  <worldbody>
    <light pos="0 -1 3" dir="0 0.3 -1" directional="true" diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor"/>
{stairs_xml(stairs) if stairs is not None else ""}
{body_xml(body, spec, shift, yaw)}
  </worldbody>
  <actuator>
{actuators_xml(body, spec)}
  </actuator>
  <sensor>
{sensors_xml(body)}
  </sensor>
</mujoco>
"""


def compile_model(body: Body, spec: ModuleSpec, stairs: Stairs | None = None,
                  timestep: float = 0.002, shift: tuple[float, float, float] = (0.0, 0.0, 0.0),
                  yaw: float = 0.0) -> mujoco.MjModel:
    """The compiled MuJoCo model of `model_xml`."""
    return mujoco.MjModel.from_xml_string(model_xml(body, spec, stairs, timestep, shift, yaw))

"""Body descriptors and the chapter's two findings, measured (`describe`); the shape measures
are in `shape`, the motion measures in `motion`.

Shape (rest pose, lattice units):
- trunk: the longest path of the module tree (ties: lowest module indices); limbs: the connected
  pieces left when the trunk is removed, each hanging on one trunk module.
- bounding box (modules along x, y, z); symmetry index: the largest share of modules that a
  reflection through the body's centre plane (normal x, y or z; not a normal along which the
  body is one layer thick, where the reflection is the identity) maps onto modules.
Motion (one episode):
- whole-body rotation (`whole_body_rotation`): the rotation of the body's mean-axis (inertia)
  frame between samples 10 ms apart, fitted to all modules (Kabsch), not the root's own spin.
  Two readings of "rotated its body": *roll*, about horizontal axes (rolling or tumbling), and
  *yaw*, about the vertical (turning on the spot). For each: net turns after settling
  (|sum of increments| / 2 pi), gross turns (back-and-forth rocking counted in full), and the
  dominant axis in the rest-pose lattice frame (top eigenvector of the increments expressed in
  the body's frame). `rotation_reading` says which of the two reach one net turn.
- limb extension: for each limb, the farthest distance of its modules from the rotation axis
  through the rest-pose centre of mass (perpendicular) and along it (axial); a limb is a
  *perpendicular leg* when the line from its attachment to its farthest module makes at least
  60 degrees with the axis.
Plane finding: for one of the readings, the body turns at least once (net) and has a limb
perpendicular to that reading's axis (`plane_finding_roll`, `plane_finding_yaw`; either:
`plane_finding`).
Rear support (stairs; bodies face +x): from the tip of a chain in the rearmost lattice column
(lowest x; the lowest such tip; a tip touches no other cell) follow the chain towards the body
while it does not branch, touches only its chain neighbours and stays behind the centre of
mass; those modules are the support. Shape over the support and the module it hangs on:
*flat* if all lie in one z layer, *hook* if they span two or more z layers and two or more x
columns (back, then down or up: an L or J), *post* if they only go up or down, else none.
Stairs finding: a flat or hook support exists and the body climbed onto the first step
(climbing level `steps` >= 1: every module over tread 1 or higher for the last second).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from evorobo.tasks.modular.body import Body, ModuleSpec
from evorobo.tasks.modular.sim import Episode
from evorobo_studies.modular.analysis.motion import (
    SUPPORT_SAMPLE,
    legs_in_motion,
    motion,
    support_in_motion,
)
from evorobo_studies.modular.analysis.shape import (
    limbs,
    perpendicular_legs,
    rear_support,
    symmetry_index,
    trunk,
)


@dataclass
class Descriptors:
    """What `describe` measures of one body's episode (shape, motion, the findings); `to_json` is
    the dict the summaries store."""
    modules: int
    joints: int
    trunk_length: int
    limbs: int
    bbox: tuple[int, int, int]
    symmetry: float
    symmetry_plane: str
    rotation_reading: str  # roll, yaw, both or none (which turns at least once, net)
    rotation_axis: tuple[float, float, float]  # rest-frame axis of the larger net rotation
    turns: float  # the larger of the two net readings
    gross_turns: float
    roll_turns: float
    roll_gross: float
    roll_axis: tuple[float, float, float]
    yaw_turns: float
    yaw_gross: float
    yaw_axis: tuple[float, float, float]
    perpendicular_legs: int  # about rotation_axis
    roll_perpendicular_legs: int
    yaw_perpendicular_legs: int
    limb_perp_extent: float
    limb_axial_extent: float
    rear_support: bool
    rear_support_modules: int
    rear_support_shape: str
    fitness: float
    distance: float
    progress: float
    tread: float
    steps: float
    plane_finding_roll: bool
    plane_finding_yaw: bool
    plane_finding: bool
    stairs_finding: bool
    # the same read on the motion (after settling) as well as the rest pose
    perpendicular_legs_motion: int = 0  # about rotation_axis
    roll_perpendicular_legs_motion: int = 0
    yaw_perpendicular_legs_motion: int = 0
    rear_support_motion_shape: str = "none"  # the most common over the measuring window
    rear_support_motion_share: float = 0.0  # share of its poses with a flat or hook support
    plane_finding_rest: bool = False
    plane_finding_motion: bool = False
    stairs_finding_rest: bool = False
    stairs_finding_motion: bool = False
    unstable: bool = False  # the episode went numerically unstable (fitness 0)

    def to_json(self) -> dict:
        return asdict(self)


def describe(body: Body, spec: ModuleSpec, episode: Episode) -> Descriptors:
    """Shape, motion and the two findings of one body's episode. The findings are read on the
    rest pose and on the motion; `plane_finding` and `stairs_finding` are either reading
    (`*_rest`, `*_motion` each alone)."""
    tr = trunk(body)
    lb = limbs(body)
    span = body.cells.max(axis=0) - body.cells.min(axis=0) + 1
    sym, plane = symmetry_index(body)
    m = motion(body, spec, episode)
    rot, out = m.rotation, m.outcome
    roll_legs, _, _ = perpendicular_legs(body, rot.roll_axis)
    yaw_legs, _, _ = perpendicular_legs(body, rot.yaw_axis)
    roll_mov, _ = legs_in_motion(body, m, rot.roll_axis, episode.settle_steps)
    yaw_mov, _ = legs_in_motion(body, m, rot.yaw_axis, episode.settle_steps)
    rolls, yaws = rot.roll_turns >= 1.0, rot.yaw_turns >= 1.0
    reading = {(True, True): "both", (True, False): "roll", (False, True): "yaw",
               (False, False): "none"}[(rolls, yaws)]
    main_roll = rot.roll_turns >= rot.yaw_turns
    axis = rot.roll_axis if main_roll else rot.yaw_axis
    legs, perp_ext, ax_ext = perpendicular_legs(body, axis)
    chain, shape = rear_support(body)
    if out.unstable:
        m_shape, m_share = "none", 0.0
    else:
        every = max(int(round(SUPPORT_SAMPLE / episode.timestep)), 1)
        m_shape, m_share, _ = support_in_motion(body, m.sens, spec.size, episode.window_start,
                                                every)
    climbed = out.steps >= 1.0
    roll_rest, yaw_rest = rolls and roll_legs >= 1, yaws and yaw_legs >= 1
    roll_motion, yaw_motion = rolls and roll_mov >= 1, yaws and yaw_mov >= 1
    stairs_rest = shape in ("flat", "hook") and climbed
    stairs_motion = m_share >= 0.5 and climbed
    return Descriptors(
        modules=body.n_modules, joints=int(len(body.joints)), trunk_length=len(tr),
        limbs=len(lb), bbox=tuple(int(x) for x in span), symmetry=sym, symmetry_plane=plane,
        rotation_reading=reading, rotation_axis=tuple(float(x) for x in axis),
        turns=max(rot.roll_turns, rot.yaw_turns),
        gross_turns=rot.roll_gross if main_roll else rot.yaw_gross,
        roll_turns=rot.roll_turns, roll_gross=rot.roll_gross,
        roll_axis=tuple(float(x) for x in rot.roll_axis), yaw_turns=rot.yaw_turns,
        yaw_gross=rot.yaw_gross, yaw_axis=tuple(float(x) for x in rot.yaw_axis),
        perpendicular_legs=legs, roll_perpendicular_legs=roll_legs,
        yaw_perpendicular_legs=yaw_legs, limb_perp_extent=perp_ext, limb_axial_extent=ax_ext,
        rear_support=bool(chain), rear_support_modules=len(chain), rear_support_shape=shape,
        fitness=out.fitness, distance=out.distance, progress=out.progress, tread=out.tread,
        steps=out.steps,
        plane_finding_roll=bool(roll_rest or roll_motion),
        plane_finding_yaw=bool(yaw_rest or yaw_motion),
        plane_finding=bool(roll_rest or roll_motion or yaw_rest or yaw_motion),
        stairs_finding=bool(stairs_rest or stairs_motion),
        perpendicular_legs_motion=roll_mov if main_roll else yaw_mov,
        roll_perpendicular_legs_motion=roll_mov, yaw_perpendicular_legs_motion=yaw_mov,
        rear_support_motion_shape=m_shape, rear_support_motion_share=float(m_share),
        plane_finding_rest=bool(roll_rest or yaw_rest),
        plane_finding_motion=bool(roll_motion or yaw_motion),
        stairs_finding_rest=bool(stairs_rest), stairs_finding_motion=bool(stairs_motion),
        unstable=bool(out.unstable),
    )

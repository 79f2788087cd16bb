"""A modular body in motion (one episode): its whole-body rotation (`whole_body_rotation`,
`motion`), its legs perpendicular to the rotation axis while it moves (`legs_in_motion`) and its
rear support over the measuring window (`support_in_motion`). What each measure means is in
`evorobo_studies.modular.analysis.descriptors`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from mujoco import rollout

from evorobo.tasks.modular.body import Body, ModuleSpec
from evorobo.tasks.modular.sim import Episode, applied, prepare, rollout_inputs, score
from evorobo_studies.modular.analysis.shape import limb_tips, neighbours, support_at


def _quat_to_mat(q: np.ndarray) -> np.ndarray:
    """(..., 4) unit quaternions (w, x, y, z) -> (..., 3, 3) rotation matrices."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def body_points(sens: np.ndarray, n: int, half: float, tips: bool = True) -> np.ndarray:
    """(rows, n or 4n, 3): each module's centre (and, with `tips`, the tips of its three
    half-axes), relative to the points' centroid, from sensor rows (COM, n centres, n
    quaternions)."""
    pos = sens[:, 3:3 + 3 * n].reshape(len(sens), n, 3)
    if not tips:
        return pos - pos.mean(axis=1, keepdims=True)
    rot = _quat_to_mat(sens[:, 3 + 3 * n:3 + 7 * n].reshape(len(sens), n, 4))
    tips = pos[:, :, None, :] + half * np.swapaxes(rot, -1, -2)  # rows of R^T = columns of R
    pts = np.concatenate([pos, tips.reshape(len(sens), 3 * n, 3)], axis=1)
    return pts - pts.mean(axis=1, keepdims=True)


def best_rotations(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(k, 3, 3) rotations R minimising sum |R a_i - b_i|^2 (Kabsch), for (k, m, 3) sets."""
    h = np.swapaxes(a, 1, 2) @ b
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.swapaxes(vt, 1, 2) @ np.swapaxes(u, 1, 2)))
    fix = np.ones((len(a), 3))
    fix[:, 2] = np.where(d == 0, 1.0, d)
    return np.swapaxes(vt, 1, 2) @ (fix[:, :, None] * np.swapaxes(u, 1, 2))


def rotation_vectors(r: np.ndarray) -> np.ndarray:
    """(k, 3, 3) rotations -> (k, 3) rotation vectors (axis * angle, angle < pi)."""
    cos = np.clip((np.trace(r, axis1=1, axis2=2) - 1) / 2, -1.0, 1.0)
    ang = np.arccos(cos)
    v = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], 1)
    sin = np.sin(ang)
    scale = np.where(sin > 1e-9, ang / (2 * np.where(sin > 1e-9, sin, 1.0)), 0.5)
    return v * scale[:, None]


@dataclass
class Rotation:
    """Whole-body rotation after settling. roll: about horizontal axes, yaw: about the vertical;
    net turns (|sum of the rotation increments| / 2 pi) and gross turns (sum of |increment|);
    *_axis: the dominant axis of that rotation in the rest-pose lattice frame."""

    roll_turns: float
    roll_gross: float
    roll_axis: np.ndarray
    yaw_turns: float
    yaw_gross: float
    yaw_axis: np.ndarray


def _dominant(v: np.ndarray) -> np.ndarray:
    if not np.any(v):
        return np.array([0.0, 1.0, 0.0])
    _, vecs = np.linalg.eigh(v.T @ v)
    a = vecs[:, -1]
    return a * np.sign(a[np.argmax(np.abs(a))])


def body_frames(sens: np.ndarray, n: int, half: float, every: int = 5):
    """(rows, world rotation increments (k, 3, 3), their rotation vectors (k, 3), frames
    (k + 1, 3, 3)): every `every` steps the rotation that best carries the previous sample's
    points onto the current ones (Kabsch; see `whole_body_rotation`), and `frames[k]`, the
    accumulated rotation from the first sample's pose (the rest pose) to sample k."""
    rows = np.arange(0, len(sens), every)
    centres = sens[0, 3:3 + 3 * n].reshape(n, 3)
    c = centres - centres.mean(axis=0)
    collinear = n < 3 or np.linalg.svd(c, compute_uv=False)[1] < 1e-6
    pts = body_points(sens[rows], n, half, tips=collinear)
    inc = best_rotations(pts[:-1], pts[1:])
    frames = np.empty((len(rows), 3, 3))
    frames[0] = np.eye(3)
    for k in range(len(inc)):
        frames[k + 1] = inc[k] @ frames[k]
    return rows, inc, rotation_vectors(inc), frames


def whole_body_rotation(sens: np.ndarray, n: int, half: float, settle_steps: int,
                        every: int = 5) -> Rotation:
    """Rotation of the whole body from sensor rows (see `body_points`).

    Every `every` steps the rotation that best carries the previous sample's module centres
    (about their centroid) onto the current ones is found (Kabsch; for a body whose centres lie
    on one line, the tips of each cube's half-axes are added, so a spin about that line shows):
    the rotation of the body's mean-axis frame, the frame of its inertia, for equal cubes the
    least-squares rigid motion (its rate is I^-1 L of the lattice's point masses), unaffected by
    how a single module (the root, say) swings relative to the rest. World-frame increments are
    split into the horizontal part (rolling, tumbling) and the vertical part (turning on the
    spot); each is also expressed in the body's rest-pose frame by undoing the accumulated
    rotation, which gives the axes the limbs are compared with.
    """
    rows, _, theta, frames = body_frames(sens, n, half, every)
    k = len(theta)
    h = np.concatenate([theta[:, :2], np.zeros((k, 1))], axis=1)
    v = np.concatenate([np.zeros((k, 2)), theta[:, 2:]], axis=1)
    body_h = np.einsum("kji,kj->ki", frames[:-1], h)  # frames^T @ increment
    body_v = np.einsum("kji,kj->ki", frames[:-1], v)
    moving = rows[1:] > settle_steps
    th, bh, bv = theta[moving], body_h[moving], body_v[moving]
    two_pi = 2 * np.pi
    return Rotation(
        roll_turns=float(np.linalg.norm(th[:, :2].sum(axis=0)) / two_pi),
        roll_gross=float(np.linalg.norm(th[:, :2], axis=1).sum() / two_pi),
        roll_axis=_dominant(bh),
        yaw_turns=float(abs(th[:, 2].sum()) / two_pi),
        yaw_gross=float(np.abs(th[:, 2]).sum() / two_pi),
        yaw_axis=_dominant(bv),
    )


@dataclass
class Motion:
    """One episode's sensor rows and the body frames fitted to them (see `body_frames`)."""

    sens: np.ndarray
    rows: np.ndarray
    frames: np.ndarray
    rotation: Rotation
    outcome: object


def motion(body: Body, spec: ModuleSpec, episode: Episode) -> Motion:
    """The episode of `body`, its whole-body rotation and frames (none if it went unstable)."""
    model, data, state, ctrl = prepare(body, spec, episode)
    inputs, cspec = rollout_inputs(ctrl, applied(model, body, episode))
    _, sens = rollout.rollout(model, data, state, inputs[None], control_spec=cspec,
                              nstep=episode.nstep)
    sens = sens[0]
    out = score(sens, episode)
    if out.unstable:
        z = np.array([0.0, 1.0, 0.0])
        return Motion(sens, np.zeros(0, dtype=np.int64), np.zeros((0, 3, 3)),
                      Rotation(0.0, 0.0, z, 0.0, 0.0, z), out)
    half = spec.size / 2 - spec.shrink
    rows, _, _, frames = body_frames(sens, body.n_modules, half)
    rot = whole_body_rotation(sens, body.n_modules, half, episode.settle_steps)
    return Motion(sens, rows, frames, rot, out)


def rotation(body: Body, spec: ModuleSpec, episode: Episode):
    """(Rotation, outcome) of one episode."""
    m = motion(body, spec, episode)
    return m.rotation, m.outcome


def legs_in_motion(body: Body, m: Motion, axis: np.ndarray, settle_steps: int,
                   share: float = 0.5) -> tuple[int, list[float]]:
    """(limbs perpendicular to `axis` in motion, each limb's share of samples): in every sample
    after settling, the line from a limb's attachment to its tip (module centres) is expressed
    in the body's frame (`body_frames`) and compared with the rest-frame `axis`; a limb is a
    perpendicular leg in motion when that line makes at least 60 degrees with the axis in at
    least `share` of the samples. So a limb folded along the axis at rest and held out
    perpendicular while the body rolls counts, and one that folds back along the axis in motion
    does not."""
    moving = m.rows > settle_steps
    tips = limb_tips(body)
    if not len(m.rows) or not moving.any() or not tips:
        return 0, []
    n = body.n_modules
    pos = m.sens[m.rows[moving], 3:3 + 3 * n].reshape(-1, n, 3)
    frames = m.frames[moving]
    axis = np.asarray(axis, dtype=np.float64)
    shares = []
    for attach, tip in tips:
        d = pos[:, tip] - pos[:, attach]
        d = np.einsum("kji,kj->ki", frames, d)  # into the body's frame
        cos = np.abs(d @ axis) / np.maximum(np.linalg.norm(d, axis=1), 1e-12)
        shares.append(float(np.mean(cos <= 0.5)))
    return int(sum(s >= share for s in shares)), shares


SUPPORT_SAMPLE = 0.1  # s between the poses read for the support in motion


def support_in_motion(body: Body, sens: np.ndarray, size: float, first: int,
                      every: int) -> tuple[str, float, dict]:
    """(most common shape, share of poses with a flat or hook support, count per shape) over
    the poses of sensor rows first, first + every, ... (the measuring window of an episode)."""
    n = body.n_modules
    adj = neighbours(body)
    counts = {"flat": 0, "hook": 0, "post": 0, "none": 0}
    for r in range(first, len(sens), every):
        _, shape = support_at(body, sens[r, 3:3 + 3 * n].reshape(n, 3), size, adj)
        counts[shape] += 1
    total = sum(counts.values())
    if not total:
        return "none", 0.0, counts
    top = max(counts, key=lambda k: (counts[k], -list(counts).index(k)))
    return top, (counts["flat"] + counts["hook"]) / total, counts

"""Body descriptors and the chapter's two findings, measured.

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

import numpy as np
from mujoco import rollout

from evorobo.tasks.modular.body import Body, ModuleSpec
from evorobo.tasks.modular.sim import Episode, prepare, score


def neighbours(body: Body) -> list[list[int]]:
    adj: list[list[int]] = [[] for _ in range(body.n_modules)]
    for i in range(1, body.n_modules):
        p = int(body.parent[i])
        adj[i].append(p)
        adj[p].append(i)
    return adj


def _farthest(adj, start: int) -> tuple[int, list[int]]:
    prev = {start: -1}
    order = [start]
    for u in order:  # BFS; neighbours in index order, so ties go to low indices
        for v in sorted(adj[u]):
            if v not in prev:
                prev[v] = u
                order.append(v)
    dist = {start: 0}
    for u in order[1:]:
        dist[u] = dist[prev[u]] + 1
    far = max(order, key=lambda u: (dist[u], -u))
    path = [far]
    while prev[path[-1]] != -1:
        path.append(prev[path[-1]])
    return far, path


def trunk(body: Body) -> list[int]:
    adj = neighbours(body)
    a, _ = _farthest(adj, 0)
    _, path = _farthest(adj, a)
    return path


def limbs(body: Body) -> list[tuple[int, list[int]]]:
    """[(trunk module it hangs on, [modules of the limb])]."""
    adj = neighbours(body)
    on_trunk = set(trunk(body))
    seen: set[int] = set()
    out = []
    for t in sorted(on_trunk):
        for v in sorted(adj[t]):
            if v in on_trunk or v in seen:
                continue
            comp, stack = [], [v]
            seen.add(v)
            while stack:
                u = stack.pop()
                comp.append(u)
                for w in adj[u]:
                    if w not in on_trunk and w not in seen:
                        seen.add(w)
                        stack.append(w)
            out.append((t, sorted(comp)))
    return out


def symmetry_index(body: Body) -> tuple[float, str]:
    cells = body.cells
    best, plane = 0.0, "x"
    occupied = {tuple(c) for c in (2 * cells).tolist()}
    if body.n_modules == 1:
        return 1.0, "x"
    for a, name in enumerate("xyz"):
        if cells[:, a].min() == cells[:, a].max():
            continue  # reflecting a flat body through its own layer is the identity
        c2 = int(cells[:, a].min() + cells[:, a].max())  # twice the centre coordinate
        refl = 2 * cells.copy()
        refl[:, a] = 2 * c2 - refl[:, a]
        share = sum(tuple(r) in occupied for r in refl.tolist()) / len(cells)
        if share > best + 1e-12:
            best, plane = share, name
    return float(best), plane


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
    _, sens = rollout.rollout(model, data, state, ctrl[None], nstep=episode.nstep)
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


def perpendicular_legs(body: Body, axis: np.ndarray) -> tuple[int, float, float]:
    """(limbs at least 60 degrees off `axis`, farthest limb module from the axis through the
    rest-pose centre, farthest along it), in lattice units."""
    centre = body.cells.mean(axis=0)
    legs, perp_ext, ax_ext = 0, 0.0, 0.0
    for attach, comp in limbs(body):
        rel = body.cells[comp] - centre
        along = rel @ axis
        perp = np.linalg.norm(rel - np.outer(along, axis), axis=1)
        perp_ext = max(perp_ext, float(perp.max()))
        ax_ext = max(ax_ext, float(np.abs(along).max()))
        d = body.cells[comp] - body.cells[attach]
        tip = d[np.argmax(np.linalg.norm(d, axis=1))].astype(float)
        cos = abs(tip @ axis) / np.linalg.norm(tip)
        legs += int(cos <= 0.5)
    return legs, perp_ext, ax_ext


def limb_tips(body: Body) -> list[tuple[int, int]]:
    """(attachment, tip) of each limb: the trunk module it hangs on and its module farthest
    from that one in the rest pose (the line `perpendicular_legs` measures)."""
    out = []
    for attach, comp in limbs(body):
        d = body.cells[comp] - body.cells[attach]
        out.append((attach, comp[int(np.argmax(np.linalg.norm(d, axis=1)))]))
    return out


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


@dataclass
class Descriptors:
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


def lattice_degree(body: Body) -> np.ndarray:
    """Occupied face-neighbour cells of each module (joined or merely touching)."""
    occupied = {tuple(c) for c in body.cells.tolist()}
    steps = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    return np.array([sum((c[0] + d[0], c[1] + d[1], c[2] + d[2]) in occupied for d in steps)
                     for c in body.cells.tolist()], dtype=np.int64)


def _straight(pos: np.ndarray, size: float) -> bool:
    """All module centres within a quarter module of one line (a straight chain)."""
    if len(pos) < 3:
        return True
    c = pos - pos.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    off = c - np.outer(c @ vt[0], vt[0])
    return bool(np.linalg.norm(off, axis=1).max() < size / 4)


def support_at(body: Body, pos: np.ndarray, size: float = 1.0,
               adj: list[list[int]] | None = None) -> tuple[list[int], str]:
    """The rear support read from module centres `pos` (n, 3), in the units of `size`: lattice
    cells with size 1 (the rest pose, `rear_support`) or world positions with the module size
    (one sample of an episode). Bodies face +x. From a free chain tip among the rearmost modules
    (its x within half a module of the lowest; the lowest such tip; free: no module but its
    chain neighbour within 1.2 modules) the chain is followed towards the body while it does
    not branch, touches only its chain neighbours and stays behind the modules' centroid. Shape
    over those modules and the one they hang on: flat (z spread under half a module), hook
    (z and x spreads both at least half a module), else post. A straight body (every centre
    within a quarter module of one line) and a body that is all chain have none."""
    adj = neighbours(body) if adj is None else adj
    n = body.n_modules
    if n < 3 or _straight(pos, size):
        return [], "none"
    x = pos[:, 0]
    com_x = x.mean()
    near = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1) < 1.2 * size
    np.fill_diagonal(near, False)

    def free(i: int) -> bool:  # touches no module but its tree neighbours
        return set(np.flatnonzero(near[i]).tolist()) <= set(adj[i])

    rear = x.min()
    tips = [i for i in range(1, n) if len(adj[i]) == 1 and free(i) and x[i] <= rear + size / 2
            and x[i] < com_x]
    if not tips:  # no free chain tip among the rearmost modules
        return [], "none"
    start = min(tips, key=lambda i: (pos[i, 2], i))
    chain = [start]
    u = adj[start][0]
    while u != 0 and len(adj[u]) == 2 and free(u) and x[u] < com_x:
        chain.append(u)
        u = next(v for v in adj[u] if v != chain[-2])
    if len(chain) >= n - 1:  # the whole body is the chain: no support
        return [], "none"
    pts = pos[chain + [u]]
    zr, xr = np.ptp(pts[:, 2]), np.ptp(pts[:, 0])
    if zr < size / 2:
        shape = "flat"
    elif xr >= size / 2:
        shape = "hook"
    else:
        shape = "post"
    return chain, shape


def rear_support(body: Body) -> tuple[list[int], str]:
    """(support modules from the tip inwards, shape) in the rest pose: `support_at` on the
    lattice cells (a tip touches no other occupied cell, chain modules only their two
    neighbours; see the module docstring)."""
    return support_at(body, body.cells.astype(np.float64), 1.0)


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

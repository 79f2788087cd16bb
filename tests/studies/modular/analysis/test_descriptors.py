"""Descriptors on hand-built bodies whose answers are known."""

import numpy as np

from evorobo.tasks.modular.body import RIGID, BodyBuilder, ModuleSpec
from evorobo.tasks.modular.sim import Episode
from evorobo_studies.modular.analysis.descriptors import describe
from evorobo_studies.modular.analysis.shape import limbs, rear_support, symmetry_index, trunk


def built(max_modules, *attachments):
    """The body a BodyBuilder(max_modules) makes from `attachments`, each (parent, face, axis)
    attached in the order given, at frequency 1."""
    b = BodyBuilder(max_modules)
    for parent, face, axis in attachments:
        b.attach(parent, face, axis)
    return b.build(1.0)


def cross_body():
    """A chain of 3 along x with one leg of 2 cubes on +y and one of 2 on -y at the middle."""
    return built(10,
                 (0, 0, 1),  # 1 at (1,0,0)
                 (0, 1, 1),  # 2 at (-1,0,0)
                 (0, 2, 0),  # 3 at (0,1,0)
                 (3, 2, 0),  # 4 at (0,2,0)
                 (0, 3, 0),  # 5 at (0,-1,0)
                 (5, 3, 0))  # 6 at (0,-2,0)


def test_trunk_limbs_symmetry():
    body = cross_body()
    tr = trunk(body)
    assert len(tr) == 5  # the longest path goes leg to leg
    assert sorted(tr) == [0, 3, 4, 5, 6]
    lb = limbs(body)
    assert [(a, c) for a, c in lb] == [(0, [1]), (0, [2])]
    sym, _ = symmetry_index(body)
    assert sym == 1.0
    b = BodyBuilder(3)
    b.attach(0, 0, RIGID)
    b.attach(1, 2, RIGID)  # an L: no mirror plane maps it onto itself
    assert symmetry_index(b.build(1.0))[0] < 1.0


def test_rear_support_shapes():
    b = BodyBuilder(10)  # trunk along +x, with a flat tail going back along -x
    b.attach(0, 0, 1)
    b.attach(1, 0, 1)
    b.attach(0, 2, 0)
    b.attach(0, 3, 0)  # a branch point at the root
    t1 = b.attach(0, 1, RIGID)
    b.attach(t1, 1, RIGID)
    chain, shape = rear_support(b.build(1.0))
    assert shape == "flat" and len(chain) == 2
    b = BodyBuilder(10)  # the same with the tail bent down: a hook
    b.attach(0, 0, 1)
    b.attach(1, 0, 1)
    b.attach(0, 2, 0)
    b.attach(0, 3, 0)
    t1 = b.attach(0, 1, RIGID)
    b.attach(t1, 5, RIGID)
    body = b.build(1.0)
    chain, shape = rear_support(body)
    assert shape == "hook"


def test_describe_a_rolling_body_runs():
    body = cross_body()
    d = describe(body, ModuleSpec(), Episode(duration=1.0, settle=0.2))
    assert d.modules == 7 and d.limbs == 2 and d.bbox == (3, 5, 1)
    assert np.isclose(np.linalg.norm(d.rotation_axis), 1.0)
    assert d.turns >= 0.0


# -- whole-body rotation ------------------------------------------------------------------------
def _rot(axis, ang):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(ang) * k + (1 - np.cos(ang)) * k @ k


def _quat(r):
    import mujoco

    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(r, dtype=np.float64).ravel())
    return q


def synthetic(angle_of_t, axis, nrow=2000, spin_root=0.0):
    """Sensor rows of the cross body turning rigidly about `axis` through its centre by
    angle_of_t(k); the root cube also spins about its own x axis by spin_root * k."""
    body = cross_body()
    rest = (body.cells - body.cells.mean(axis=0)) * 0.05
    n = body.n_modules
    sens = np.zeros((nrow, 3 + 7 * n))
    for k in range(nrow):
        r = _rot(axis, angle_of_t(k))
        sens[k, 3:3 + 3 * n] = (rest @ r.T + [0.3 * k / nrow, 0, 0.05]).ravel()
        q = np.tile(_quat(r), (n, 1))
        q[0] = _quat(r @ _rot([1, 0, 0], spin_root * k))
        sens[k, 3 + 3 * n:] = q.ravel()
    return body, sens


def test_whole_body_rotation_reads_rolling_and_turning():
    from evorobo_studies.modular.analysis.motion import whole_body_rotation

    # two full rolls about world y over the rows after settling (row 100)
    body, sens = synthetic(lambda k: max(k - 100, 0) * 4 * np.pi / 1900, [0, 1, 0],
                           spin_root=0.05)
    rot = whole_body_rotation(sens, body.n_modules, 0.0235, 100)
    assert np.isclose(rot.roll_turns, 2.0, atol=0.02) and rot.yaw_turns < 0.01
    assert abs(rot.roll_axis[1]) > 0.99  # y in the rest frame: the cross lies in the xy plane
    # the root's own spin (0.05 rad a step, 16 turns) is not whole-body rotation
    assert rot.roll_gross < 2.1
    # 1.5 turns on the spot about the vertical
    body, sens = synthetic(lambda k: k * 3 * np.pi / 2000, [0, 0, 1])
    rot = whole_body_rotation(sens, body.n_modules, 0.0235, 0)
    assert np.isclose(rot.yaw_turns, 1.5, atol=0.02) and rot.roll_turns < 0.01
    assert abs(rot.yaw_axis[2]) > 0.99
    # rocking back and forth about x: gross turns, no net turn
    body, sens = synthetic(lambda k: 0.8 * np.sin(k / 40), [1, 0, 0])
    rot = whole_body_rotation(sens, body.n_modules, 0.0235, 0)
    assert rot.roll_turns < 0.1 and rot.roll_gross > 1.0


def test_rolling_after_a_quarter_turn_is_read_in_the_rest_frame():
    from evorobo_studies.modular.analysis.motion import whole_body_rotation

    # first a quarter turn about world x (the cross stands up: its rest y now points along z),
    # then two rolls about world y; in the rest frame the roll axis stays y... and the
    # quarter turn made the rest frame's z lie along world -y
    def ang(k):
        return 0.0 if k < 200 else 4 * np.pi * (k - 200) / 1800

    body = cross_body()
    rest = (body.cells - body.cells.mean(axis=0)) * 0.05
    n = body.n_modules
    sens = np.zeros((2000, 3 + 7 * n))
    for k in range(2000):
        r = _rot([0, 1, 0], ang(k)) @ _rot([1, 0, 0], min(k, 100) * (np.pi / 2) / 100)
        sens[k, 3:3 + 3 * n] = (rest @ r.T).ravel()
        sens[k, 3 + 3 * n:] = np.tile(_quat(r), (n, 1)).ravel()
    rot = whole_body_rotation(sens, n, 0.0235, 150)
    assert np.isclose(rot.roll_turns, 2.0, atol=0.02)
    assert abs(rot.roll_axis[2]) > 0.99  # world y = rest-frame z after the quarter turn
    from evorobo_studies.modular.analysis.shape import perpendicular_legs

    legs, _, _ = perpendicular_legs(body, np.array(rot.roll_axis))
    assert legs == 2  # both 1-cube limbs (along x) are perpendicular to z


# -- rear supports on hand-made bodies -------------------------------------------------------
def _front(b):
    """Trunk along +x with a branch at the root (so the tail is a separate chain)."""
    b.attach(0, 0, 1)
    b.attach(1, 0, 1)
    b.attach(0, 2, 0)
    b.attach(0, 3, 0)


def test_rear_support_hook_up_post_and_none():
    b = BodyBuilder(10)  # back one column, then down two layers: a hook
    _front(b)
    t = b.attach(0, 1, RIGID)
    t = b.attach(t, 5, RIGID)
    b.attach(t, 5, RIGID)
    chain, shape = rear_support(b.build(1.0))
    assert shape == "hook" and len(chain) == 3
    b = BodyBuilder(10)  # back one column, then up two layers: a hook too (a J)
    _front(b)
    t = b.attach(0, 1, RIGID)
    t = b.attach(t, 4, RIGID)
    b.attach(t, 4, RIGID)
    assert rear_support(b.build(1.0)) == ([7, 6, 5], "hook")
    b = BodyBuilder(10)  # straight down from the root, behind the centre of mass: a post
    _front(b)
    t = b.attach(0, 5, RIGID)
    b.attach(t, 5, RIGID)
    assert rear_support(b.build(1.0)) == ([6, 5], "post")
    b = BodyBuilder(10)  # a straight chain along x: the rearmost module is the root, not a tip
    for k in range(4):
        b.attach(k, 0, RIGID)
    assert rear_support(b.build(1.0)) == ([], "none")
    b = BodyBuilder(10)  # a compact block: no chain tip at the back
    b.attach(0, 0, RIGID)
    b.attach(0, 4, RIGID)
    b.attach(1, 4, RIGID)
    assert rear_support(b.build(1.0)) == ([], "none")
    b = BodyBuilder(10)  # a tail behind the front that forks: the support stops at the fork
    _front(b)
    t = b.attach(0, 1, RIGID)
    b.attach(t, 2, RIGID)
    b.attach(t, 1, RIGID)
    chain, shape = rear_support(b.build(1.0))
    assert chain == [7] and shape == "flat"


def test_a_straight_chain_spinning_about_its_own_axis_is_seen():
    from evorobo_studies.modular.analysis.motion import whole_body_rotation

    b = BodyBuilder(4)
    for k in range(3):
        b.attach(k, 0, RIGID)  # four cubes along x: their centres alone cannot show the spin
    body = b.build(1.0)
    n = body.n_modules
    rest = (body.cells - body.cells.mean(axis=0)) * 0.05
    sens = np.zeros((1000, 3 + 7 * n))
    for k in range(1000):
        r = _rot([1, 0, 0], k * 2 * np.pi / 1000)  # one turn about x (horizontal): a roll
        sens[k, 3:3 + 3 * n] = (rest @ r.T).ravel()
        sens[k, 3 + 3 * n:] = np.tile(_quat(r), (n, 1)).ravel()
    rot = whole_body_rotation(sens, n, 0.0235, 0)
    assert np.isclose(rot.roll_turns, 1.0, atol=0.02) and abs(rot.roll_axis[0]) > 0.99


# -- the findings read on the motion (hand-made trajectories) ---------------------------------
def _sens_from_poses(poses):
    """Sensor rows (COM, centres, quaternions) from a list of (centres (n, 3), rotation)."""
    n = len(poses[0][0])
    sens = np.zeros((len(poses), 3 + 7 * n))
    for k, (pos, r) in enumerate(poses):
        sens[k, :3] = pos.mean(axis=0)
        sens[k, 3:3 + 3 * n] = pos.ravel()
        sens[k, 3 + 3 * n:] = np.tile(_quat(r), (n, 1)).ravel()
    return sens


def _motion(body, sens, half=0.0235):
    from evorobo_studies.modular.analysis.motion import Motion, body_frames, whole_body_rotation

    rows, _, _, frames = body_frames(sens, body.n_modules, half)
    rot = whole_body_rotation(sens, body.n_modules, half, 100)
    return Motion(sens, rows, frames, rot, None)


def _trunk_with_leg():
    """A trunk of 5 modules along y with one leg of 1 on +x at its centre."""
    return built(8, (0, 2, 0), (1, 2, 0), (0, 3, 0), (3, 3, 0), (0, 0, 1))


def _bend_then_roll(body, rest, bent):
    """The motion of `body` going from the pose `rest` to `bent` over the first 100 rows, then
    rolling twice about world y over 1900 more."""

    def pose(k):
        p = rest + min(k / 100, 1.0) * (bent - rest)
        r = _rot([0, 1, 0], 4 * np.pi * max(k - 100, 0) / 1900)
        return p @ r.T, r

    return _motion(body, _sens_from_poses([pose(k) for k in range(2000)]))


def test_a_leg_held_perpendicular_only_in_motion_is_seen():
    from evorobo_studies.modular.analysis.motion import legs_in_motion
    from evorobo_studies.modular.analysis.shape import perpendicular_legs

    body = _trunk_with_leg()
    s = 0.05
    rest = body.cells * s

    def leg_at(angle):  # the leg swung about the trunk's own axis y, by `angle`
        pos = rest.copy()
        pos[5] = rest[0] + s * np.array([np.cos(angle), 0.0, -np.sin(angle)])
        return pos

    # rolling about y (the trunk's axis) with the leg out along x, as built: perpendicular
    poses = [(leg_at(0.0) @ _rot([0, 1, 0], 4 * np.pi * max(k - 100, 0) / 1900).T,
              _rot([0, 1, 0], 4 * np.pi * max(k - 100, 0) / 1900)) for k in range(2000)]
    m = _motion(body, _sens_from_poses(poses))
    assert np.isclose(m.rotation.roll_turns, 2.0, atol=0.05)
    axis = np.asarray(m.rotation.roll_axis)
    assert abs(axis[1]) > 0.99
    assert perpendicular_legs(body, axis)[0] == 1
    assert legs_in_motion(body, m, axis, 100)[0] == 1

    # now a body whose leg A lies along the roll axis at rest (on +y of the trunk), and that
    # holds it out perpendicular (along z) while rolling: seen only in motion. Two fixed legs
    # B, C hang down (-z), so the body's frame does not simply follow A (a straight trunk
    # with one leg swinging about the trunk's line would be read as the whole body turning)
    b = BodyBuilder(8)  # a trunk of 5 along x
    for k in range(4):
        b.attach(k, 0, 1)
    b.attach(2, 2, 0)  # 5: A
    b.attach(1, 5, 1)  # 6: B
    b.attach(3, 5, 1)  # 7: C
    body = b.build(1.0)
    assert [c for _, c in limbs(body)] == [[6], [5], [7]]
    rest = body.cells * s
    bent = rest.copy()
    bent[5] = rest[2] + [0.0, 0.0, s]  # A swung up about x: out of the axis' line
    m = _bend_then_roll(body, rest, bent)
    axis = np.asarray(m.rotation.roll_axis)
    # the body's frame took a third of A's swing (A, B, C weigh alike): the rest-frame axis is
    # y turned 30 degrees about x
    assert np.isclose(abs(axis[1]), np.cos(np.pi / 6), atol=0.02)
    assert m.rotation.roll_turns > 1.9
    assert perpendicular_legs(body, axis)[0] == 2  # at rest A is 30 degrees off the axis
    n, shares = legs_in_motion(body, m, axis, 100)
    assert n == 3 and min(shares) > 0.95  # in motion A is out along z, like B and C


def test_a_leg_folded_onto_the_axis_in_motion_is_not_a_leg():
    from evorobo_studies.modular.analysis.motion import legs_in_motion
    from evorobo_studies.modular.analysis.shape import perpendicular_legs

    body = _trunk_with_leg()
    s = 0.05
    rest = body.cells * s
    folded = rest.copy()
    folded[5] = rest[0] + s * np.array([0.0, 0.9, 0.44])  # 26 degrees off the trunk's axis
    m = _bend_then_roll(body, rest, folded)
    axis = np.asarray(m.rotation.roll_axis)
    assert abs(axis[1]) > 0.98
    assert perpendicular_legs(body, axis)[0] == 1  # at rest: out along x
    n, shares = legs_in_motion(body, m, axis, 100)
    assert n == 0 and shares[0] < 0.1


def _tail_body():
    """Root at (0,0,0), a front part (1,0,0), (2,0,0), (2,0,1), and a tail up from the root:
    (0,0,1), (0,0,2); at rest the tail is a post."""
    return built(8, (0, 0, 1), (1, 0, 1), (2, 4, 1), (0, 4, 1), (4, 4, 1))


def test_a_support_formed_only_in_motion_is_seen():
    from evorobo_studies.modular.analysis.motion import support_in_motion
    from evorobo_studies.modular.analysis.shape import support_at

    body = _tail_body()
    assert rear_support(body) == ([5, 4], "post")
    s = 0.05
    rest = body.cells * s
    # the rest pose read in world units agrees with the lattice reading
    assert support_at(body, rest + [0.3, -0.1, 0.02], s) == ([5, 4], "post")
    flat = rest.copy()
    flat[4], flat[5] = [-s, 0, 0], [-2 * s, 0, 0]  # the tail swung back flat on the floor
    hook = rest.copy()
    hook[4], hook[5] = [-s, 0, 0], [-s, 0, s]  # back, then up: a hook
    assert support_at(body, flat, s) == ([5, 4], "flat")
    assert support_at(body, hook, s) == ([5, 4], "hook")
    poses = [rest] * 10 + [flat + [0.01 * k, 0, 0] for k in range(30)]
    sens = _sens_from_poses([(p, np.eye(3)) for p in poses])
    shape, share, counts = support_in_motion(body, sens, s, 0, 1)
    assert shape == "flat" and np.isclose(share, 30 / 40) and counts["post"] == 10
    shape, share, _ = support_in_motion(body, sens, s, 10, 1)  # the window after the swing
    assert shape == "flat" and share == 1.0
    # a straight chain lying flat has no support, at rest or in motion, wherever its root is
    b = BodyBuilder(6)
    for k in range(4):
        b.attach(k, 1, 1)  # root at the front, the chain going back
    line = b.build(1.0)
    assert rear_support(line) == ([], "none")
    assert support_at(line, line.cells * s, s) == ([], "none")

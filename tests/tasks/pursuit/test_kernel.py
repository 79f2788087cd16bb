"""The Numba kernels (exact and RK4) against the slow pure-Python reference, plus physical checks.

Stated tolerances: the kernels agree with the reference to 1e-9 relative on every trial (same
integrator, same model); the exact integrator at its default step agrees with RK4 at 1 ms to the
accuracy criterion of the step study (mean relative fitness error below 1 %).
"""

import math

import numba
import numpy as np
import pytest

from evorobo.tasks.pursuit import draws, kernel, lane_loops, sim
from evorobo.tasks.pursuit.genome import parse_tree, table_of
from evorobo.tasks.pursuit.model import MORPH_HIGH, MORPH_LOW, Arena

from . import reference as ref

TYPE_I = "(if (not L) TURN_L MOVE_F)"
TYPE_II = "(if L (if R TURN_L MOVE_F) (if (not R) TURN_R MOVE_B))"


def _population(n, seed=0):
    rng = np.random.default_rng(seed)
    tables = rng.integers(0, 5, (n, 4)).astype(np.int8)
    tables[0] = table_of(parse_tree(TYPE_I))
    tables[1] = table_of(parse_tree(TYPE_II))
    tables[2] = 0  # always MOVE_F: drives into the target and the walls
    morphs = rng.uniform(MORPH_LOW, MORPH_HIGH, (n, 6))
    return tables, morphs


def test_hash_and_setups_match_reference():
    for args in [(0, 1, 2, 3, 4), (2**63 + 5, 4, 299, 7, 1799), (123, 2, 0, 0, 0)]:
        assert int(draws.key_hash(np.uint64(args[0]), *args[1:])) == ref.key_hash(*args)
    h = ref.key_hash(9, 1, 2, 3, 4)
    assert draws.normal(np.uint64(h)) == ref.normal(h)
    arena = Arena("B")
    st = sim.setups(arena, 77, 5)
    for j in range(5):
        robot, target, n = ref.setup(arena, 77, j)
        assert tuple(st[j, :3]) == robot and tuple(st[j, 3:6]) == target and st[j, 6] == n


MODELS = [
    ("A", {}), ("B", {}), ("A", {"init_half": 1.85}), ("B", {"dt": 0.1, "init_half": 1.9}),
    ("A", {"dt": 0.02, "init_half": 1.9}),
    ("A", {"target": "heading-walk", "init_half": 1.85}),
    ("B", {"sensor_axis": "heading", "target": "heading-walk"}),
    ("B", {"sensor_axis": "heading", "init_half": 1.9, "target_hold": 2}),
    ("A", {"integrator": "rk4", "dt": 0.05}), ("B", {"integrator": "rk4", "dt": 0.02}),
    ("A", {"integrator": "rk4", "dt": 0.05, "target": "heading-walk", "init_half": 1.9}),
    ("B", {"integrator": "rk4", "dt": 0.1, "sensor_axis": "heading", "init_half": 1.9}),
    # the motor readings
    ("A", {"turn": "pivot", "init_half": 1.85}), ("B", {"backward_speed": 0.5}),
    ("A", {"stop": "brake", "turn": "pivot", "backward_speed": 0.25}),
    ("B", {"integrator": "rk4", "dt": 0.05, "turn": "pivot", "stop": "brake"}),
    # the readings never tried before: each against the reference, both integrators
    ("B", {"turn": "pivot", "backward_speed": 0.5}),
    ("A", {"integrator": "rk4", "dt": 0.05, "turn": "pivot", "backward_speed": 0.5}),
    ("A", {"turn": "arc", "init_half": 1.85}), ("B", {"turn": "arc", "arc_inner": 0.2}),
    ("B", {"integrator": "rk4", "dt": 0.05, "turn": "arc", "arc_inner": 0.8}),
    ("B", {"target_drive": 1.0}), ("A", {"target_drive": 0.5, "init_half": 1.85}),
    ("A", {"integrator": "rk4", "dt": 0.05, "target_drive": 1.0}),
    ("B", {"sensor_sd_deg": 3.0}), ("A", {"sensor_sd_deg": 5.0}),
    ("B", {"sensor_sd_deg": 5.0, "sensor_clip_deg": 8.0}),
    ("A", {"integrator": "rk4", "dt": 0.05, "sensor_sd_deg": 3.0}),
    ("B", {"sensor_detect": "disc"}), ("A", {"sensor_detect": "disc", "init_half": 0.3}),
    ("B", {"sensor_range": 1.0}), ("A", {"sensor_range": 0.4, "init_half": 0.6}),
    ("B", {"sensor_detect": "disc", "sensor_range": 0.5, "sensor_sd_deg": 3.0}),
    ("B", {"integrator": "rk4", "dt": 0.05, "sensor_detect": "disc"}),
    ("A", {"integrator": "rk4", "dt": 0.05, "sensor_range": 0.5, "init_half": 0.6}),
    ("A", {"sensor_axis": "heading", "target": "heading-walk", "sensor_detect": "disc",
           "sensor_range": 0.8}),
]


@pytest.mark.parametrize("case,extra", MODELS)
def test_kernel_matches_reference(case, extra):
    arena = Arena(case, t_min=4.0, t_max=8.0, **extra)
    tables, morphs = _population(6, seed=len(extra))
    seed = 4242
    fit, ftr, dist = sim.evaluate(tables, morphs, arena, seed, 2)
    for i in range(len(tables)):
        for j in range(2):
            f, d, _ = ref.simulate(tables[i], morphs[i], arena, seed, i, j)
            assert ftr[i, j] == pytest.approx(f, rel=1e-9, abs=1e-12)
            assert dist[i, j] == pytest.approx(d, rel=1e-9, abs=1e-12)
        assert fit[i] == pytest.approx(ftr[i].mean(), rel=1e-12)


@pytest.mark.parametrize("integrator,dt", [("exact", 0.1), ("rk4", 0.05)])
def test_trace_matches_reference_rows(integrator, dt):
    arena = Arena("A", t_min=6.0, t_max=6.0, init_half=1.8, integrator=integrator, dt=dt)
    tables, morphs = _population(3, seed=5)
    for i in range(3):
        f, d, rows = sim.trace(tables[i], morphs[i], arena, 11, trial=1, key=i)
        fr, dr, rrows = ref.simulate(tables[i], morphs[i], arena, 11, i, 1, record=True)
        assert f == pytest.approx(fr, rel=1e-9)
        np.testing.assert_allclose(rows, np.array(rrows), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("extra", [{}, {"integrator": "rk4", "dt": 0.05},
                                   {"target": "heading-walk"}])
def test_results_do_not_depend_on_threads_or_layout(extra):
    arena = Arena("A", t_min=5.0, t_max=10.0, **extra)
    tables, morphs = _population(16, seed=3)
    keys = np.arange(16)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = sim.evaluate(tables, morphs, arena, 9, 3, keys=keys)[1]
        numba.set_num_threads(old)
        many = sim.evaluate(tables, morphs, arena, 9, 3, keys=keys)[1]
    finally:
        numba.set_num_threads(old)
    np.testing.assert_array_equal(one, many)
    perm = np.random.default_rng(0).permutation(16)
    shuffled = sim.evaluate(tables[perm], morphs[perm], arena, 9, 3, keys=keys[perm])[1]
    np.testing.assert_array_equal(shuffled, one[perm])
    half = sim.evaluate(tables[8:], morphs[8:], arena, 9, 3, keys=keys[8:])[1]
    np.testing.assert_array_equal(half, one[8:])


def _custom(arena, table, morph, start, seconds):
    st = np.array([[*start, round(seconds / arena.sample)]], dtype=float)
    P = arena.pack()
    return lane_loops.trace_lane(lane_loops.INTEGRATORS[arena.integrator],
                              np.array(table, dtype=np.int8), np.radians(morph), P, st[0],
                              np.uint64(1), 0, 0)


BOTH = [{}, {"integrator": "rk4", "dt": 0.01}, {"target": "heading-walk"}]


@pytest.mark.parametrize("extra", BOTH)
def test_robot_held_in_contact_scores_1_63(extra):
    # A still target and a robot touching it, facing it, always MOVE_F: it pushes the target
    # straight ahead and then presses it on the wall, in contact the whole time.
    arena = Arena("A", target_speed=0.0, target_turn_sd=0.0, **extra)
    d = arena.diameter
    f, mean_d, rows = _custom(arena, [0, 0, 0, 0], [0, 0, 0, 0, 0, 0],
                              (0.0, 0.0, 0.0, d, 0.0, 0.0), 60.0)
    assert sim.contact_fitness(arena) == pytest.approx(1.6337, abs=1e-4)
    assert round(f, 2) == 1.63
    assert f == pytest.approx(sim.contact_fitness(arena), rel=2e-3)
    assert mean_d == pytest.approx(d, abs=1e-3)
    assert rows[-1, 5] == pytest.approx(arena.side / 2 - arena.radius)  # target at the wall
    assert abs(rows[-1, 6]) < 1e-9  # pushed straight


@pytest.mark.parametrize("extra", BOTH)
def test_move_f_reaches_max_speed_and_turns_spin_at_v_over_r(extra):
    for case in "AB":
        arena = Arena(case, target_speed=0.0, target_turn_sd=0.0, **extra)
        far = (-1.5, 0.0, 0.0, 1.5, 1.5, 0.0)
        _, _, rows = _custom(arena, [0, 0, 0, 0], [0] * 6, far, 2.0)
        assert rows[:, 4].max() <= arena.v_robot * (1 + 1e-9)
        assert rows[-1, 4] == pytest.approx(arena.v_robot, rel=1e-3)
        _, _, rows = _custom(arena, [1, 1, 1, 1], [0] * 6, far, 2.0)
        rate = (rows[-1, 3] - rows[-2, 3]) / arena.sample
        assert rate == pytest.approx(arena.v_robot / arena.radius, rel=1e-3)
        assert abs(rows[-1, 1] + 1.5) < 1e-9  # a turn in place does not move the centre


@pytest.mark.parametrize("extra", BOTH)
def test_motor_readings_pivot_backward_speed_and_brake(extra):
    far = (-1.5, 0.0, 0.0, 1.5, 1.5, 0.0)
    for case in "AB":
        arena = Arena(case, target_speed=0.0, target_turn_sd=0.0, turn="pivot",
                      backward_speed=0.5, stop="brake", **extra)
        vmax, r = arena.v_robot, arena.radius
        # a pivot about the inner (left) wheel: centre speed v/2, turn rate v/(2r)
        _, _, rows = _custom(arena, [1, 1, 1, 1], [0] * 6, far, 3.0)
        rate = (rows[-1, 3] - rows[-2, 3]) / arena.sample
        assert rate == pytest.approx(vmax / (2 * r), rel=1e-3)
        assert rows[-1, 4] == pytest.approx(vmax / 2, rel=1e-3)
        _, _, rows = _custom(arena, [2, 2, 2, 2], [0] * 6, far, 3.0)
        assert (rows[-1, 3] - rows[-2, 3]) / arena.sample == pytest.approx(-vmax / (2 * r),
                                                                          rel=1e-3)
        _, _, rows = _custom(arena, [3, 3, 3, 3], [0] * 6, far, 2.0)
        assert rows[-1, 4] == pytest.approx(-0.5 * vmax, rel=1e-3)
        # spin until sensor L (straight ahead, 50 deg wide) sees the still target, then STOP:
        # braked, the heading no longer changes; coasting, the turn rate decays over tau_w
        st = np.array([0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 40.0])  # target 1 m to the left
        for a, braked in ((arena, True), (arena.with_(stop="coast"), False)):
            _, _, rows = lane_loops.trace_lane(lane_loops.INTEGRATORS[a.integrator],
                                            np.array([1, 1, 4, 4], dtype=np.int8),
                                            np.radians([0, 50, 0, 0, 0, 0]), a.pack(), st,
                                            np.uint64(1), 0, 0)
            seen = int(np.flatnonzero(rows[:, 7] == 1)[0])
            assert seen > 2
            turn = rows[seen + 1, 3] - rows[seen, 3]
            assert (turn == 0.0) if braked else (turn > 1e-3)
        # the target keeps the default readings: its motion does not change with the robot's
        base = Arena(case, t_min=6.0, t_max=6.0, **extra)
        read = base.with_(turn="pivot", backward_speed=0.5, stop="brake")
        tab, mo = np.zeros(4, np.int8) + 4, np.zeros(6)  # a robot that always STOPs
        _, _, r1 = sim.trace(tab, mo, base, 3)
        _, _, r2 = sim.trace(tab, mo, read, 3)
        np.testing.assert_array_equal(r1[:, 5:7], r2[:, 5:7])


def test_default_motor_readings_pack_the_old_torques():
    from evorobo.tasks.pursuit.model import P_STOP_BRAKE, P_TORQUE, TORQUES

    P = Arena("A").pack()
    np.testing.assert_array_equal(P[P_TORQUE:P_TORQUE + 10], TORQUES.reshape(-1))
    assert P[P_STOP_BRAKE] == 0.0
    assert Arena("A", turn="pivot").torques()[1].tolist() == [0.0, 1.0]
    assert Arena("A", backward_speed=0.5).torques()[3].tolist() == [-0.5, -0.5]


@pytest.mark.parametrize("extra", BOTH)
def test_no_interpenetration_beyond_tolerance(extra):
    arena = Arena("A", t_min=40.0, t_max=40.0, init_half=1.8, **extra)
    tables, morphs = _population(4, seed=8)
    worst_pair = worst_wall = 0.0
    for j in range(4):
        for i in range(4):
            _, _, rows = sim.trace(tables[i], morphs[i], arena, 5, trial=j, key=i)
            gap = np.hypot(rows[:, 1] - rows[:, 5], rows[:, 2] - rows[:, 6])
            worst_pair = max(worst_pair, arena.diameter - gap.min())
            lim = arena.side / 2 - arena.radius
            worst_wall = max(worst_wall, np.abs(rows[:, [1, 2, 5, 6]]).max() - lim)
    assert worst_pair < (5e-3 if arena.dt > 0.05 else 1e-3)  # 5 mm at the 0.1 s step
    assert worst_wall <= 1e-12


@pytest.mark.parametrize("extra", BOTH)
def test_stop_decays_without_subnormals(extra):
    arena = Arena("A", target_speed=0.0, target_turn_sd=0.0, **extra)
    _, _, rows = _custom(arena, [4, 4, 4, 4], [0] * 6, (0, 0, 0, 1, 1, 0), 5.0)
    assert np.all(rows[:, 4] == 0.0)
    # after a push the speed decays to exactly 0, never through subnormal floats
    P = arena.pack()
    st = np.array([0.0, 0.0, 0.0, 1.5, 1.5, 0.0, 800.0])
    _, _, rows = lane_loops.trace_lane(lane_loops.INTEGRATORS[arena.integrator],
                                    np.array([0, 4, 4, 4], dtype=np.int8),
                                    np.radians([0, 50, 45, 0, 0, 0]), P, st, np.uint64(1), 0, 0)
    speeds = np.abs(rows[:, 4])
    assert not np.any((speeds > 0) & (speeds < np.finfo(float).tiny))


@pytest.mark.parametrize("extra", BOTH)
def test_sensor_cone_geometry(extra):
    # left sensor at alpha=0 (front), axis gamma=+20 deg (left), width 10 deg: a target 1 m away
    # at 20 deg left of the heading is seen; at 0 deg or -20 deg it is not.
    arena = Arena("A", sensor_sd_deg=0.0, **extra)
    morph = [0, 10, 20, 0, 0, 0]
    sr = arena.sensor_radius
    for ang, want in [(20, 1), (0, 0), (-20, 0), (24, 1), (26, 0)]:
        a = math.radians(ang)
        tx, ty = sr + math.cos(a), math.sin(a)
        _, _, rows = _custom(arena.with_(target_speed=0.0), [4] * 4, morph,
                             (0, 0, 0, tx, ty, 0), 0.1)
        assert rows[0, 7] == want, ang
        assert rows[0, 8] == 0


@pytest.mark.parametrize("axis", ["radial", "heading"])
def test_sensor_axis_from_the_mounting_point(axis):
    # left sensor at alpha = 40 deg, gamma = 20 deg, width 6 deg: radial looks at 60 deg from the
    # heading, heading-relative at 20 deg; a target 2 m from the sensor in either direction
    arena = Arena("A", sensor_sd_deg=0.0, target_speed=0.0, sensor_axis=axis)
    sr = arena.sensor_radius
    px, py = sr * math.cos(math.radians(40)), sr * math.sin(math.radians(40))
    for look in (60, 20):
        a = math.radians(look)
        start = (0, 0, 0, px + 2 * math.cos(a), py + 2 * math.sin(a), 0)
        _, _, rows = _custom(arena, [4] * 4, [40, 6, 20, 0, 0, 0], start, 0.1)
        assert rows[0, 7] == (look == (60 if axis == "radial" else 20)), look


def test_sensor_noise_only_drawn_near_an_edge_changes_nothing():
    # wide recognition errors (sd 2 deg, clipped to 3): the kernel, which draws an error only
    # when the target is within 3 deg of an edge, equals the reference that draws every error
    arena = Arena("B", t_min=5.0, t_max=5.0, sensor_sd_deg=2.0, init_half=0.3)
    tables, morphs = _population(4, seed=12)
    morphs[:, [1, 4]] = 8.0  # narrow cones: the target is often near an edge
    _, ftr, _ = sim.evaluate(tables, morphs, arena, 3, 2)
    for i in range(4):
        for j in range(2):
            f, _, _ = ref.simulate(tables[i], morphs[i], arena, 3, i, j)
            assert ftr[i, j] == pytest.approx(f, rel=1e-9)


def test_two_wheeled_target_physics():
    # the target alone (the robot parked far away): its speed never exceeds the case's target
    # speed and reaches it under a held MOVE_F; its actions follow the documented frequencies
    from evorobo.tasks.pursuit.model import ACTIONS, TARGET_ACTION_CDF

    for case in "AB":
        arena = Arena(case, target_hold=1000)
        vt = arena.v_target
        state = np.zeros(kernel.STATE_SIZE)
        state[0], state[1] = -1.8, -1.8
        P = arena.pack()
        # a seed whose first target action is MOVE_F
        seed = next(s for s in range(100) if draws.target_action(draws.uniform(
            np.uint64(draws.key_hash(np.uint64(s), 2, 0, 0, 1)))) == 0)
        speeds = []
        for k in range(30):
            kernel.advance(state, 4, P, np.uint64(seed), 0, k)
            speeds.append(state[8])
        assert max(speeds) <= vt * (1 + 1e-12)
        assert speeds[-1] == pytest.approx(vt, rel=1e-6)
        assert abs(state[9]) < 1e-12  # no turning under MOVE_F
    u = np.array([draws.uniform(np.uint64(draws.key_hash(np.uint64(9), 2, t, b, 1)))
                  for t in range(20) for b in range(500)])
    acts = np.array([draws.target_action(x) for x in u])
    freq = np.bincount(acts, minlength=5) / len(acts)
    want = np.diff(np.concatenate([[0.0], TARGET_ACTION_CDF]))
    assert freq == pytest.approx(want, abs=0.01), dict(zip(ACTIONS, freq))


def test_target_heading_turn_rate_under_eq2():
    # a turning target spins in place at v_target / r (the same Eq. 2 as the robot)
    arena = Arena("B", target_hold=100000)
    P = arena.pack()
    seed = next(s for s in range(200) if draws.target_action(draws.uniform(
        np.uint64(draws.key_hash(np.uint64(s), 2, 0, 0, 1)))) == 1)  # TURN_L
    state = np.zeros(kernel.STATE_SIZE)
    state[0], state[1], state[5], state[6] = -1.8, -1.8, 0.5, 0.5
    for k in range(20):
        kernel.advance(state, 4, P, np.uint64(seed), 0, k)
    assert state[9] == pytest.approx(arena.v_target / arena.radius, rel=1e-6)
    assert (state[5], state[6]) == pytest.approx((0.5, 0.5), abs=1e-12)


@pytest.mark.parametrize("case", ["A", "B"])
def test_exact_integrator_within_1_percent_of_rk4_1ms(case):
    # the accuracy criterion of the step study, on a small sample (the full one is the bench)
    rng = np.random.default_rng(17)
    tables = rng.integers(0, 5, (16, 4)).astype(np.int8)
    morphs = rng.uniform(MORPH_LOW, MORPH_HIGH, (16, 6))
    fine = Arena(case, t_min=10.0, t_max=20.0, integrator="rk4", dt=0.001)
    fast = Arena(case, t_min=10.0, t_max=20.0)
    f_ref = sim.evaluate(tables, morphs, fine, 5, 2)[0]
    f = sim.evaluate(tables, morphs, fast, 5, 2)[0]
    assert np.mean(np.abs(f - f_ref) / f_ref) < 0.01
    assert not np.array_equal(f, f_ref)  # a different integrator, not a copy

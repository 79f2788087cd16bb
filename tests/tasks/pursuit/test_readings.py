"""The sensor and target readings never tried before: their physics and
geometry in both kernels, the recognition error's sd, the mirror premise, the packed defaults,
the NumPy twin, the target's mean speed and bad input. Each kernel against the pure-Python
reference: `test_kernel.MODELS` (rel 1e-9 per trial, both integrators)."""

import math

import numpy as np
import pytest
from scipy.stats import norm

from evorobo.errors import UserError
from evorobo.tasks.pursuit import draws, kernel, lane_loops, sim
from evorobo.tasks.pursuit.model import (
    MORPH_HIGH,
    MORPH_LOW,
    N_PARAMS,
    P_DISC_R,
    P_RANGE2,
    P_TARGET_TORQUE,
    TORQUES,
    Arena,
)

BOTH = [{}, {"integrator": "rk4", "dt": 0.01}]
FAR = (-1.5, 0.0, 0.0, 1.5, 1.5, 0.0)


def _trace(arena, table, morph, start, seconds):
    st = np.array([*start, round(seconds / arena.sample)], dtype=float)
    return lane_loops.trace_lane(lane_loops.INTEGRATORS[arena.integrator],
                              np.array(table, dtype=np.int8), np.radians(morph), arena.pack(),
                              st, np.uint64(1), 0, 0)[2]


def test_default_readings_pack_what_the_kernels_had():
    P = Arena("B").pack()
    assert len(P) == N_PARAMS
    np.testing.assert_array_equal(P[P_TARGET_TORQUE:P_TARGET_TORQUE + 10], TORQUES.reshape(-1))
    assert P[P_DISC_R] == 0.0 and P[P_RANGE2] == math.inf
    assert Arena("A").readings() == {}
    a = Arena("A", sensor_detect="disc", sensor_range=1.0, target_drive=1.0, turn="arc",
              arc_inner=0.25, sensor_sd_deg=3.0)
    P = a.pack()
    assert P[P_DISC_R] == a.radius and P[P_RANGE2] == pytest.approx((1.0 + a.radius) ** 2)
    assert a.target_torques()[1].tolist() == [0.0, 2.0]  # TURN_L: the outer wheel drives on
    assert a.target_torques()[2].tolist() == [2.0, 0.0]
    assert a.torques()[1].tolist() == [0.25, 1.0] and a.torques()[2].tolist() == [1.0, 0.25]
    assert a.readings() == {"arc_inner": 0.25, "target_drive": 1.0, "sensor_sd_deg": 3.0,
                            "sensor_detect": "disc", "sensor_range": 1.0}


@pytest.mark.parametrize("extra", BOTH)
def test_arc_turns_drive_on_while_turning(extra):
    for case in "AB":
        for f in (0.5, 0.2):
            arena = Arena(case, target_speed=0.0, turn="arc", arc_inner=f, **extra)
            vmax, r = arena.v_robot, arena.radius
            for act, sign in ((1, 1.0), (2, -1.0)):
                rows = _trace(arena, [act] * 4, [0] * 6, FAR, 3.0)
                rate = (rows[-1, 3] - rows[-2, 3]) / arena.sample
                assert rate == pytest.approx(sign * vmax * (1 - f) / (2 * r), rel=1e-3)
                assert rows[-1, 4] == pytest.approx(vmax * (1 + f) / 2, rel=1e-3)


@pytest.mark.parametrize("drive", [1.0, 0.5])
def test_target_drive_keeps_the_turning_target_moving(drive):
    # a held TURN_L of the two-wheeled target: its centre speed drive * v_t, its turn rate that
    # of a spin in place, v_t / r
    arena = Arena("B", target_hold=100000, target_drive=drive)
    P = arena.pack()
    seed = next(s for s in range(200) if draws.target_action(draws.uniform(
        np.uint64(draws.key_hash(np.uint64(s), 2, 0, 0, 1)))) == 1)  # TURN_L
    state = np.zeros(kernel.STATE_SIZE)
    state[0], state[1], state[5], state[6] = -1.8, -1.8, 0.5, 0.5
    for k in range(20):
        kernel.advance(state, 4, P, np.uint64(seed), 0, k)
    assert state[8] == pytest.approx(drive * arena.v_target, rel=1e-6)
    assert state[9] == pytest.approx(arena.v_target / arena.radius, rel=1e-6)
    # the robot's own readings leave the target alone, and the target's leave the robot
    assert Arena("B", target_drive=drive).torques().tolist() == Arena("B").torques().tolist()


def test_target_mean_speed_under_each_target_reading():
    # the default target spends half its time spinning in place: about half its top speed;
    # the heading walk runs at its top speed (walls aside); driving through turns: about 0.9
    # (MOVE_B's reversals, STOP and the speed's time constant take the rest)
    for case in "AB":
        base = Arena(case, dt=0.05)
        shares = {name: sim.target_speed(a, trials=12)["share"] for name, a in (
            ("two-wheeled", base), ("walk", base.with_(target="heading-walk")),
            ("drive", base.with_(target_drive=1.0)))}
        assert 0.45 < shares["two-wheeled"] < 0.6, shares
        assert 0.98 < shares["walk"] <= 1.0 + 1e-9, shares
        assert 0.85 < shares["drive"] < 0.95, shares
    s = sim.target_speed(Arena("B"), trials=3)
    assert s["top_speed"] == 0.2 and s["mean_speed"] == pytest.approx(0.2 * s["share"])
    rk4 = sim.target_speed(Arena("B", integrator="rk4", dt=0.01, target_drive=1.0), trials=3)
    exact = sim.target_speed(Arena("B", target_drive=1.0), trials=3)
    assert rk4["mean_speed"] == pytest.approx(exact["mean_speed"], rel=0.01)


@pytest.mark.parametrize("extra", BOTH)
def test_disc_detection_and_the_range_limit(extra):
    # sensor L looks straight ahead (alpha 0, gamma 0), 10 deg wide: the target's centre at
    # `dist` from the sensor, `bearing` deg off the axis. Its disc (r = 0.06 m) at 1 m subtends
    # asin(0.06) = 3.44 deg: seen by the disc reading out to 5 + 3.44 deg
    base = Arena("A", sensor_sd_deg=0.0, target_speed=0.0, **extra)
    sr = base.sensor_radius

    def seen(arena, bearing, dist):
        a = math.radians(bearing)
        start = (0.0, 0.0, 0.0, sr + dist * math.cos(a), dist * math.sin(a), 0.0)
        return int(_trace(arena, [4] * 4, [0, 10, 0, 0, 0, 0], start, 0.1)[0, 7])

    disc = base.with_(sensor_detect="disc")
    half = 5 + math.degrees(math.asin(base.radius / 1.0))
    for bearing, centre, by_disc in ((4.9, 1, 1), (5.1, 0, 1), (-7.0, 0, 1),
                                     (half - 0.05, 0, 1), (half + 0.05, 0, 0), (20, 0, 0)):
        assert seen(base, bearing, 1.0) == centre, bearing
        assert seen(disc, bearing, 1.0) == by_disc, bearing
    # the range limit: the centre's distance, or the disc's nearest point's
    for reach, centre, by_disc in ((1.05, 1, 1), (0.95, 0, 1), (0.93, 0, 0)):
        assert seen(base.with_(sensor_range=reach), 0.0, 1.0) == centre, reach
        assert seen(disc.with_(sensor_range=reach), 0.0, 1.0) == by_disc, reach
    # a sensor of width 0 stays off under the disc reading too (the landscape switches R off so)
    start = (0.0, 0.0, 0.0, sr + 1.0, 0.0, 0.0)
    assert _trace(disc, [4] * 4, [0, 0, 0, 0, 0, 0], start, 0.1)[0, 7] == 0


@pytest.mark.parametrize("extra", BOTH)
@pytest.mark.parametrize("sd,clip", [(1.0, 3.0), (3.0, 3.0), (5.0, 3.0), (3.0, 1.5)])
def test_recognition_error_sd_sets_how_often_an_edge_flips(extra, sd, clip):
    # a still target 2 deg outside the edge of a still robot's 10 deg wedge: the reading is ON
    # when the error exceeds 2 deg, P(N(0, sd) > 2 deg), none when the clip is below 2 deg
    arena = Arena("A", sensor_sd_deg=sd, sensor_clip_deg=clip, target_speed=0.0, **extra)
    a = math.radians(7.0)
    start = (0.0, 0.0, 0.0, arena.sensor_radius + math.cos(a), math.sin(a), 0.0)
    rows = _trace(arena, [4] * 4, [0, 10, 0, 0, 0, 0], start, 1500.0)
    share = rows[:, 7].mean()
    want = norm.sf(2.0 / sd) if clip > 2.0 else 0.0
    assert share == pytest.approx(want, abs=0.015), (share, want)


@pytest.mark.parametrize("model", [{"sensor_detect": "disc"}, {"sensor_range": 0.7},
                                   {"sensor_detect": "disc", "sensor_range": 0.5}])
def test_a_mirrored_robot_reads_the_mirror_image(model):
    # the landscape's merge of mirror tables, for the new sensor readings: the mirrored body sees
    # the mirrored target with its sensors swapped (no recognition error, which is keyed by
    # sensor)
    rng = np.random.default_rng(4)
    arena = Arena("B", sensor_sd_deg=0.0, **model)
    P = arena.pack()
    seen = 0
    for _ in range(40):
        m = np.radians(rng.uniform(MORPH_LOW, MORPH_HIGH))
        mm = m[[3, 4, 5, 0, 1, 2]]
        for _ in range(25):
            s = np.zeros(kernel.STATE_SIZE)
            s[0], s[1], s[2] = rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-3, 3)
            s[5], s[6] = s[0] + rng.uniform(-1, 1), s[1] + rng.uniform(-1, 1)
            t = s.copy()
            t[1], t[2], t[6] = -s[1], -s[2], -s[6]
            a = kernel.sense(s, m, P, np.uint64(1), 0, 0, 0)
            b = kernel.sense(t, mm, P, np.uint64(1), 0, 0, 0)
            assert a == (b[1], b[0])
            seen += sum(a)
    assert seen > 50  # the sensors do see the target


def test_numpy_twin_agrees_under_the_new_readings():
    from evorobo.bench.pursuit import numpy_twin

    out = numpy_twin(lanes=24, seconds=3.0, dt=0.05, repeats=1, sensor_detect="disc",
                     sensor_range=0.9, target_drive=1.0, turn="arc", arc_inner=0.3,
                     sensor_sd_deg=3.0)
    assert out["agree_1e-9"], out["max_abs_diff"]


@pytest.mark.parametrize("kw,msg", [
    ({"turn": "wiggle"}, "turn: unknown value"),
    ({"turn": "arc", "arc_inner": 1.0}, "arc_inner: must be a number in [0, 1)"),
    ({"arc_inner": 0.3}, "arc_inner: applies only when turn is arc"),
    ({"target_drive": 1.5}, "target_drive: must be a number in [0, 1]"),
    ({"target": "heading-walk", "target_drive": 1.0}, "target_drive: applies to the two-wheeled"),
    ({"sensor_detect": "edge"}, "sensor_detect: unknown value"),
    ({"sensor_range": 0.0}, "sensor_range: must be a distance > 0"),
    ({"sensor_range": math.inf}, "sensor_range: must be a distance > 0"),
    ({"sensor_sd_deg": -1.0}, "sensor_sd_deg: must be a number in [0, 90]"),
    ({"sensor_clip_deg": math.nan}, "sensor_clip_deg: must be a number"),
])
def test_bad_readings_are_one_line_errors(kw, msg):
    with pytest.raises(UserError) as exc:
        Arena("A", **kw)
    assert msg in str(exc.value) and "\n" not in str(exc.value)

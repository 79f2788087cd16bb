"""Analysis definitions on hand-made individuals (the chapter's Type I and Type II among them)."""

import math

import numpy as np
import pytest

from evorobo.tasks.pursuit.genome import parse_tree, table_of
from evorobo.tasks.pursuit.model import MOVE_B, MOVE_F, TURN_L, TURN_R
from evorobo_studies.symmetry.analysis import robot as an

TYPE_I = "(if (not L) TURN_L MOVE_F)"  # chapter Table 3
TYPE_II = "(if L (if R TURN_L MOVE_F) (if (not R) TURN_R MOVE_B))"  # chapter Table 4


AXES = ("radial", "heading")


def _as(morph, sensor_axis):
    """The hand-made morphologies below are written with the axis measured from the heading;
    the same placement in the radial reading has gamma - alpha."""
    m = list(morph)
    if sensor_axis == "radial":
        m[2] -= m[0]
        m[5] -= m[3]
    return m


def _seen(morph, side, point, sensor_axis):
    """Independent wedge test: is `point` (body frame) inside sensor `side`'s field of view?"""
    a, b, g = morph[0:3] if side == "L" else morph[3:6]
    if sensor_axis == "radial":
        g = a + g
    sign = 1 if side == "L" else -1
    px, py = 0.04 * math.cos(math.radians(sign * a)), 0.04 * math.sin(math.radians(sign * a))
    ang = math.degrees(math.atan2(point[1] - py, point[0] - px)) - sign * g
    ang = (ang + 180) % 360 - 180
    return abs(ang) < b / 2


@pytest.mark.parametrize("axis", AXES)
def test_type_i_individual(axis):
    t = table_of(parse_tree(TYPE_I))
    morph = _as([30, 20, -10, 30, 20, 10], axis)
    res = an.analyse(t, morph, sensor_axis=axis)
    assert res.kind == "I" and not res.symmetric and res.actual is None
    assert res.indices == (0, 0, 20)
    # MOVE_F lies in the right front: a target 1 m ahead, 10 deg to the right
    x, y = math.cos(math.radians(-10)), math.sin(math.radians(-10))
    assert an.action_at(t, morph, [x], [y], sensor_axis=axis)[0] == MOVE_F
    assert an.action_at(t, morph, [0.0], [1.0], sensor_axis=axis)[0] == TURN_L


def test_radial_axis_is_alpha_plus_gamma():
    # alpha 30, gamma 0: the radial axis looks 30 deg to the left, the heading one straight on
    morph = [30, 10, 0, 30, 10, 0]
    (p, axis, width), (q, axis_r, _) = an.sensor_geometry(morph)
    assert math.degrees(axis) == pytest.approx(30) and math.degrees(axis_r) == pytest.approx(-30)
    assert math.degrees(an.sensor_geometry(morph, sensor_axis="heading")[0][1]) == 0
    far = 10 * np.array([math.cos(math.radians(30)), math.sin(math.radians(30))])
    assert an.sensor_states(morph, [far[0]], [far[1]])[0][0]
    assert not an.sensor_states(morph, [far[0]], [far[1]], sensor_axis="heading")[0][0]
    with pytest.raises(ValueError, match="sensor_axis"):
        an.sensor_geometry(morph, sensor_axis="sideways")


@pytest.mark.parametrize("axis", AXES)
def test_type_ii_individual_from_the_chapter(axis):
    t = table_of(parse_tree(TYPE_II))
    assert t.tolist() == [TURN_R, MOVE_B, MOVE_F, TURN_L]  # 00, 01, 10, 11
    morph = _as([25, 47, 20, 18, 7, -6], axis)  # an asymmetric placement
    res = an.analyse(t, morph, sensor_axis=axis)
    assert res.kind == "II" and res.symmetric
    c = res.actual
    assert abs(c.theta_deg) < 1 and 0.2 < math.hypot(c.x, c.y) < 0.5
    # check the four sides of C_pa with the independent wedge test
    u = np.array([c.x, c.y]) / math.hypot(c.x, c.y)
    perp = np.array([-u[1], u[0]])
    cp = np.array([c.x, c.y])
    want = {"front": (1, 0), "behind": (0, 1), "left": (1, 1), "right": (0, 0)}
    for name, p in [("front", cp + 1e-3 * u), ("behind", cp - 1e-3 * u),
                    ("left", cp + 1e-3 * perp), ("right", cp - 1e-3 * perp)]:
        assert (_seen(morph, "L", p, axis), _seen(morph, "R", p, axis)) == want[name], name
    assert res.indices == pytest.approx((7, 40, 26 if axis == "heading" else 19))


@pytest.mark.parametrize("axis", AXES)
def test_structurally_symmetric_pair_crosses_on_the_heading(axis):
    morph = _as([30, 10, -10, 30, 10, -10], axis)  # mirrored sensors looking inwards
    t = table_of(parse_tree("(if L (if R MOVE_B TURN_R) (if R TURN_L MOVE_F))"))
    cps = an.cross_points(t, morph, sensor_axis=axis)
    on_axis = [c for c in cps if abs(c.theta_deg) < 1e-9]
    assert len(on_axis) == 1
    x_expected = 0.04 * math.cos(math.radians(30)) + 0.02 / math.tan(math.radians(5))
    assert on_axis[0].x == pytest.approx(x_expected, rel=1e-9)
    thetas = sorted(round(c.theta_deg, 9) for c in cps if abs(c.theta_deg) > 1e-9)
    assert thetas == sorted(-x for x in thetas)  # mirrored pairs
    res = an.analyse(t, morph, sensor_axis=axis)
    assert res.kind == "II" and res.theta_cpa == pytest.approx(0, abs=1e-9)
    assert res.indices == (0, 0, 0)
    # with the chapter's Type II table the point on the heading is not a symmetric one
    other = an.cross_points(table_of(parse_tree(TYPE_II)), morph, sensor_axis=axis)
    assert not [c for c in other if abs(c.theta_deg) < 1e-9][0].symmetric


def test_other_and_degenerate_cases():
    four = table_of(parse_tree(TYPE_II))
    assert an.analyse(four, [30, 0, 0, 30, 0, 0]).kind == "other"  # blind: no cross points
    assert an.cross_points(four, [30, 0, 0, 30, 20, 0]) == []
    # a table using R only through a blind L sensor is effectively one-sensor
    t = np.array([TURN_L, MOVE_F, TURN_R, MOVE_B])  # depends on both
    eff = an.effective_table(t, [10, 0, 0, 10, 20, 0])
    assert an.sensors_used(eff) == (False, True)
    assert an.analyse(t, [10, 0, 0, 10, 20, 0]).kind == "I"
    assert an.analyse(np.array([MOVE_F] * 4), [30, 20, 0, 30, 20, 0]).kind == "other"
    # parallel edges never cross
    assert an._ray_cross(np.zeros(2), 0.0, np.array([0.0, 1.0]), 0.0) is None


def _directions(morph, axis):
    """Axis and edge directions (degrees from the heading) of both sensors."""
    out = []
    for _, ax, w in an.sensor_geometry(morph, sensor_axis=axis):
        out += [math.degrees(ax), math.degrees(ax - w / 2), math.degrees(ax + w / 2)]
    return np.array(out)


def test_gp_noise_bounds_of_the_chapter():
    # Section 5.1: +-1 deg of G-P noise on alpha, beta, gamma changes the sensor direction by
    # less than 2.0 deg and the edge of the field of view by less than 2.5 deg. Over random
    # genomes (every development disturbed) the radial reading reaches close to both bounds and
    # never passes them; the heading reading stays within 1.0 and 1.5 deg.
    from evorobo.tasks.pursuit import sim
    from evorobo.tasks.pursuit.model import MORPH_HIGH, MORPH_LOW

    rng = np.random.default_rng(0)
    geno = rng.uniform(MORPH_LOW, MORPH_HIGH, (6000, 6))
    pheno = sim.develop(geno, 5, 1.0)
    assert np.abs(pheno - geno).max() <= 1.0 + 1e-12
    for axis, (b_axis, b_edge), (lo_axis, lo_edge) in (("radial", (2.0, 2.5), (1.7, 1.9)),
                                                     ("heading", (1.0, 1.5), (0.9, 1.1))):
        change = np.array([np.abs(_directions(p, axis) - _directions(g, axis))
                           for g, p in zip(geno, pheno)])
        axis_change = change[:, [0, 3]].max()
        edge_change = change[:, [1, 2, 4, 5]].max()
        assert lo_axis < axis_change <= b_axis + 1e-9, (axis, axis_change)
        assert lo_edge < edge_change <= b_edge + 1e-9, (axis, edge_change)

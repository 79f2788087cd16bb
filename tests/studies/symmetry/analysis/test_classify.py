"""Type I / Type II on the sensor states a robot meets (classify.py), on hand-made individuals."""

import json
import subprocess
import sys

import numpy as np
import pytest

from evorobo.tasks.pursuit.genome import parse_tree, table_of
from evorobo.tasks.pursuit.model import MOVE_B, MOVE_F, TURN_L, TURN_R, Arena
from evorobo_studies.symmetry.analysis.classify import classify, classify_states
from evorobo_studies.symmetry.analysis.robot import analyse

TABLE3 = "(if (not L) TURN_L MOVE_F)"  # the chapter's Type I (Case A)
TABLE4 = "(if L (if R TURN_L MOVE_F) (if (not R) TURN_R MOVE_B))"  # its Type II (Case B)
# L's axis 30 deg to the right of the heading (radial: 30 - 60), MOVE_F "in the right front"
MORPH3 = [30, 20, -60, 45, 10, 0]
# crossed sensors whose edges meet 6 deg off the heading, 0.44 m ahead (a symmetric cross point)
MORPH4 = [60, 41, -38, 41, 14, -58]


def t(text):
    return table_of(parse_tree(text))


def test_table3_tree_is_type_i_with_a_30_degree_bias():
    res = classify(t(TABLE3), MORPH3, Arena("A"))
    assert res.kind == "I"
    assert res.sensors_used == ("L",)
    assert {r["action"] for r in res.regions} == {"TURN_L", "MOVE_F"}
    assert res.bias_deg == pytest.approx(-30.0)
    assert res.theta_cpa is None and not res.symmetric


def test_second_sensor_that_never_sees_the_target_makes_type_i():
    # the table uses both sensors and three actions, so the whole-table reading says "other";
    # R is a 1-deg wedge pointing backwards, which the robot never meets
    tree = "(if L MOVE_F (if R MOVE_B TURN_L))"
    morph = [30, 20, -60, 90, 1, 90]
    assert analyse(t(tree), morph).kind == "other"
    res = classify(t(tree), morph, Arena("A"))
    assert res.occupancy[1] < 0.01 and res.occupancy[3] < 0.01  # R on: under 1 % of samples
    assert res.met == [0, 2]
    assert res.kind == "I" and res.sensors_used == ("L",)


def test_table4_tree_is_type_ii_about_a_cross_point_near_the_heading():
    res = classify(t(TABLE4), MORPH4, Arena("B"))
    assert res.kind == "II" and res.symmetric
    assert res.met == [0, 1, 2, 3]
    assert res.sensors_used == ("L", "R")
    assert abs(res.theta_cpa) < 10
    assert res.actual.probes == (MOVE_F, MOVE_B, TURN_L, TURN_R)
    lo, hi = res.annulus
    assert lo <= np.hypot(res.actual.x, res.actual.y) <= hi


def test_table4_tree_stuck_behind_its_cross_point_is_not_type_ii():
    # statically Type II, but in Case B this robot backs away on R and never meets L: the met
    # states are 00 and 01, two actions, a function of R alone
    morph = [50, 1, -53, 40, 26, -67]
    assert analyse(t(TABLE4), morph).kind == "II"
    res = classify(t(TABLE4), morph, Arena("B"))
    assert res.kind == "I" and res.sensors_used == ("R",)


def test_classify_states_rules_on_hand_made_occupancy():
    table = t(TABLE4)
    far = np.linspace(0.2, 1.0, 400)  # met distances: annulus about 0.21..0.99 m
    # all four states met, symmetric cross point inside the annulus: Type II
    states = np.repeat([0, 1, 2, 3], 100)
    res = classify_states(table, MORPH4, states, far, np.zeros(400))
    assert res.kind == "II"
    # a state under min_share is not met, so no Type II (three regions, three actions: other)
    states = np.array([0] * 200 + [1] * 100 + [2] * 99 + [3])
    res = classify_states(table, MORPH4, states, far, np.zeros(400))
    assert res.met == [0, 1, 2] and res.kind == "other"
    # the target is never met as near as the cross point (annulus 1.2..2 m): no C_pa
    res = classify_states(table, MORPH4, np.repeat([0, 1, 2, 3], 100), far + 1.0, np.zeros(400))
    assert res.kind == "other" and res.actual is None
    # one action on the met states: other, not Type I
    res = classify_states(t("(if L MOVE_F TURN_L)"), MORPH4, np.zeros(50, int), far[:50],
                          np.zeros(50))
    assert res.kind == "other" and res.sensors_used == ()


def test_cli_classify_json_and_bad_input():
    base = [sys.executable, "-m", "evorobo", "pursuit", "classify"]
    out = subprocess.run(base + ["--case", "B", "--tree", TABLE4, "--morph",
                                 ",".join(map(str, MORPH4)), "--json"],
                         capture_output=True, text=True, check=True)
    res = json.loads(out.stdout)
    assert res["type"] == "II" and res["sensors_used"] == ["L", "R"]
    assert abs(res["theta_cpa"]) < 10 and len(res["regions"]) == 4
    for bad in (["--case", "C"], ["--trials", "0"], ["--min-share", "0"],
                ["--morph", "1,2,3"], ["--tree", "(if Q MOVE_F)"], ["--sensor-axis", "up"]):
        args = {"--case": "A", "--tree": TABLE3, "--morph": "30,20,-60,45,10,0"}
        extra = []
        if bad[0] in args:
            args[bad[0]] = bad[1]
        else:
            extra = bad
        cmd = base + [x for kv in args.items() for x in kv] + extra
        r = subprocess.run(cmd, capture_output=True, text=True)
        assert r.returncode == 2, (bad, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in r.stderr, (bad, r.stderr)
        assert r.stdout == ""

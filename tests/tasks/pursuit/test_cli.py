"""`evorobo pursuit ...`: outputs and bad-input paths (exit 2)."""

import csv
import json

import pytest

from evorobo.cli import main

TYPE_II = "(if L (if R TURN_L MOVE_F) (if (not R) TURN_R MOVE_B))"


def test_table(capsys):
    assert main(["pursuit", "table", "--tree", TYPE_II]) == 0
    assert json.loads(capsys.readouterr().out) == {
        "00": "TURN_R", "01": "MOVE_B", "10": "MOVE_F", "11": "TURN_L"}


def test_eval_and_trace(capsys, tmp_path):
    trace = tmp_path / "t.csv"
    argv = ["pursuit", "eval", "--case", "B", "--tree", TYPE_II, "--morph", "25,47,20,18,7,-6",
            "--trials", "3", "--seed", "4", "--trace", str(trace), "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["mean_distance"]) == 3 and len(out["trial_fitness"]) == 3
    assert out["fitness"] == pytest.approx(sum(out["trial_fitness"]) / 3)
    rows = list(csv.reader(trace.open()))
    assert rows[0] == ["time", "robot_x", "robot_y", "heading", "speed", "target_x", "target_y",
                       "sensor_l", "sensor_r", "action"]
    assert len(rows) - 1 == round(out["trial_seconds"][0] / 0.1)
    assert float(rows[2][0]) == pytest.approx(0.1)
    assert {r[7] for r in rows[1:]} <= {"0", "1"} and {r[8] for r in rows[1:]} <= {"0", "1"}
    # the action column is the table's action for the readings, by name
    for r in rows[1:]:
        assert r[9] == out["table"][r[7] + r[8]]
    assert {r[7] + r[8] for r in rows[1:]} != {"00"}  # the sensors do see the target
    assert out["sensor_axis"] == "radial" and out["target"] == "two-wheeled"
    assert not list(tmp_path.glob("*.part")) and not list(tmp_path.glob(".*"))
    assert main(argv) == 0  # same seed, same answer
    assert json.loads(capsys.readouterr().out) == out


@pytest.mark.parametrize("argv,msg", [
    (["pursuit", "table", "--tree", "(if L MOVE_F"], "bad tree"),
    (["pursuit", "table", "--tree", "(if MOVE_F L R)"], "bad tree"),
    (["pursuit", "eval", "--case", "C", "--tree", "STOP", "--morph", "0,0,0,0,0,0"],
     "unknown case"),
    (["pursuit", "eval", "--tree", "STOP", "--morph", "0,0,0,0,0"], "6 angles"),
    (["pursuit", "eval", "--tree", "STOP", "--morph", "0,60,0,0,0,0"], "beta_L"),
    (["pursuit", "eval", "--tree", "STOP", "--morph", "0,0,0,95,0,0"], "alpha_R"),
    (["pursuit", "eval", "--tree", "(not L)", "--morph", "0,0,0,0,0,0"], "bad tree"),
    (["pursuit", "eval", "--tree", "STOP", "--morph", "0,0,0,0,0,0", "--trials", "0"],
     "--trials"),
    (["pursuit", "eval", "--tree", "STOP", "--morph", "0,0,0,0,0,0", "--dt", "0.03"], "divide"),
    (["pursuit", "eval", "--tree", "STOP", "--morph", "0,0,0,0,0,0", "--trace",
      "/no/such/dir/t.csv"], "does not exist"),
    (["study", "symmetry", "--cases", "A,C", "--analyse-only"], "--cases"),
    (["study", "symmetry", "--noise", "0,30", "--analyse-only"], "--noise"),
    (["study", "symmetry", "--analyse-only", "--db", "/no/such.db"], "no such database"),
])
def test_bad_input_is_one_line_exit_2(argv, msg, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("evorobo: error:") and msg in err and "\n" not in err

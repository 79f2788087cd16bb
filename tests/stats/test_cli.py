import json
import sqlite3

import pytest

from evorobo.cli import main
from evorobo.runs.holders import holder_id
from evorobo.runs.store import Store


def make_db(path, experiments):
    """experiments: {name: (population, generations, [(first_success or None, best), ...])}."""
    with Store(path, create=True) as store:
        holder = holder_id()
        for name, (m, g, runs) in experiments.items():
            config = {"experiment": {"name": name, "seed": 1, "runs": len(runs)},
                      "evolution": {"population": m, "generations": g},
                      "task": {"kind": "fake"}}
            exp = store.ensure_experiment(config)
            for fsg, best in runs:
                idx = store.claim(exp, holder, 60.0, len(runs))
                final = {"best_fitness": best, "first_success_generation": fsg,
                         "generations_run": g, "evaluations": m * g,
                         "best_genome": [], "best_text": "x", "top": []}
                result = {"generations": [], "checkpoint": {"meta": {}, "arrays": {}},
                          "finished": True, "final": final}
                assert store.commit_segment(exp, idx, holder, result, 0.01, 60.0)


WORKED = [(1, 89), (2, 89), (2, 89), (3, 89), (None, 50), (None, 60), (4, 89),
          (None, 70), (None, 10), (None, 88)]


def test_effort_json_worked_example(tmp_path, capsys):
    db = tmp_path / "r.db"
    make_db(db, {"worked": (500, 5, WORKED)})
    assert main(["effort", "--db", str(db), "--json"]) == 0
    out = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(out) == 1
    s = out[0]
    keys = {"experiment", "runs", "successes", "success_rate", "success_rate_ci", "effort",
            "effort_ci", "effort_generation", "lee"}
    assert keys <= set(s)
    assert (s["runs"], s["successes"], s["success_rate"]) == (10, 5, 0.5)
    assert (s["effort"], s["effort_generation"]) == (17500, 4)  # see test_effort worked table
    assert s["effort_ci"][0] <= 17500 <= s["effort_ci"][1]
    assert s["lee"] == 500 * 5 * 12 / 6
    assert s["success_rate_ci"][0] < 0.5 < s["success_rate_ci"][1]


def test_effort_table_and_selection(tmp_path, capsys):
    db = tmp_path / "r.db"
    make_db(db, {"a": (500, 5, WORKED), "b": (100, 10, [(0, 1.0)] * 4)})
    assert main(["effort", "--db", str(db)]) == 0
    out = capsys.readouterr().out
    assert "17,500" in out and "a" in out and "b" in out
    assert main(["effort", "--db", str(db), "--experiment", "b", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert (s["experiment"], s["effort"], s["effort_generation"]) == ("b", 100, 0)


def test_no_successes_is_reported_and_nonzero(tmp_path, capsys):
    db = tmp_path / "r.db"
    make_db(db, {"none": (100, 10, [(None, 3.0)] * 5)})
    assert main(["effort", "--db", str(db), "--json"]) == 2
    cap = capsys.readouterr()
    s = json.loads(cap.out)
    assert s["effort"] is None and s["effort_ci"][1] is None
    assert "no run succeeded" in cap.err and "Traceback" not in cap.err


def test_some_without_success_is_a_note(tmp_path, capsys):
    db = tmp_path / "r.db"
    make_db(db, {"none": (100, 10, [(None, 3.0)] * 5), "a": (500, 5, WORKED)})
    assert main(["effort", "--db", str(db)]) == 0
    err = capsys.readouterr().err
    assert err.startswith("evorobo: note: no run succeeded in experiment 'none'")
    assert main(["effort", "--db", str(db), "--experiment", "none"]) == 2


@pytest.mark.parametrize("case", ["missing", "foreign_text", "foreign_sqlite", "unknown",
                                  "no_runs", "empty", "bad_z"])
def test_bad_input(tmp_path, capsys, case):
    db = tmp_path / "r.db"
    args = ["effort", "--db", str(db)]
    if case == "foreign_text":
        db.write_text("hello\n")
    elif case == "foreign_sqlite":
        sqlite3.connect(db).execute("CREATE TABLE t (x)").connection.close()
    elif case == "unknown":
        make_db(db, {"a": (500, 5, WORKED)})
        args += ["--experiment", "nope"]
    elif case == "no_runs":
        make_db(db, {"a": (500, 5, [])})
    elif case == "empty":
        Store(db, create=True).close()
    elif case == "bad_z":
        make_db(db, {"a": (500, 5, WORKED)})
        args += ["--z", "1.5"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("evorobo: error:") and len(err.strip().splitlines()) == 1

"""Ask/tell from Python (`evorobo.AskTell`): a run driven by the user's own evaluator is stored,
checkpointed and resumed like any other; the Gymnasium example runs through it (in CI)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import evorobo
from evorobo.errors import UserError
from evorobo.runs.batch import run_experiment
from evorobo.runs.store import Store

ROOT = Path(__file__).resolve().parents[2]
RAW = {"experiment": {"name": "ext", "runs": 3, "seed": 4},
       "task": {"kind": "external", "maximize": False, "deterministic": True},
       "genome": {"kind": "vector", "length": 3, "low": -1.0, "high": 1.0},
       "evolution": {"population": 16, "generations": 9, "mutation": 0.5, "crossover": 0.3,
                     "tournament_size": 3, "elitism": 1}}


def sphere(genomes):
    return [float(np.sum(g ** 2)) for g in genomes]


def drive(db, stop_after=None, segment=4):
    """All runs through ask/tell; stop (as if killed) after `stop_after` generations."""
    told = 0
    with evorobo.AskTell(RAW, db, segment=segment) as experiment:
        for run in experiment.runs():
            while not run.finished:
                batch = run.ask()
                run.tell(sphere(batch.genomes))
                told += 1
                if told == stop_after:
                    return told
    return told


def stored(db):
    with Store(db) as s:
        gens = s.generations().drop(columns="experiment")
        elites = s.elites().drop(columns="experiment")
        ckpt = s.con.execute("SELECT meta, arrays FROM checkpoints ORDER BY run").fetchall()
        runs = s.runs()[["index", "status", "best_fitness", "generations_run", "evaluations"]]
    return gens, elites, ckpt, runs


def test_ask_tell_is_the_loop_and_the_store(tmp_path):
    drive(tmp_path / "a.db")
    # the same experiment with the evaluator inside evorobo (a function task, the same keys)
    (tmp_path / "sq.py").write_text(
        "import numpy as np\nimport evorobo\n\ndef f(x):\n    return float(np.sum(x ** 2))\n\n"
        "task = evorobo.function_task(f, maximize=False)\n")
    sys.path.insert(0, str(tmp_path))
    try:
        raw = json.loads(json.dumps(RAW))
        raw["task"] = {"kind": "sq"}
        run_experiment(evorobo.resolve_config(raw), tmp_path / "b.db", quiet=True,
                       segment_generations=4)
    finally:
        sys.path.remove(str(tmp_path))
    a, b = stored(tmp_path / "a.db"), stored(tmp_path / "b.db")
    assert a[0].equals(b[0]) and a[1].equals(b[1]) and a[2] == b[2] and a[3].equals(b[3])
    assert (a[3]["status"] == "done").all()


def test_interrupted_and_resumed_is_bit_for_bit(tmp_path):
    drive(tmp_path / "ref.db")
    db = tmp_path / "cut.db"
    assert drive(db, stop_after=6) == 6  # in the middle of run 0's second segment
    with Store(db) as s:
        assert s.runs()["generations_run"].tolist() == [6, 0, 0]  # committed at close
        assert s.con.execute("SELECT COUNT(*) FROM runs WHERE claimed_by IS NOT NULL"
                             ).fetchone()[0] == 0
    drive(db, stop_after=13)
    drive(db)
    a, b = stored(tmp_path / "ref.db"), stored(db)
    assert a[0].equals(b[0]) and a[1].equals(b[1]) and a[2] == b[2]


def test_resume_asks_the_same_generation_again(tmp_path):
    db = tmp_path / "r.db"
    with evorobo.AskTell(RAW, db, segment=2) as ex:
        run = ex.next_run()
        for _ in range(2):
            run.tell(sphere(run.ask().genomes))
        pending = run.ask()
        assert run.ask().genomes[0] is not pending.genomes[0]  # a new Batch, same genomes
        assert all(np.array_equal(a, b) for a, b in zip(run.ask().genomes, pending.genomes))
    with evorobo.AskTell(RAW, db) as ex:
        run = ex.next_run()
        assert run.index == 0 and run.generation == 1
        again = run.ask()
        assert again.generation == pending.generation == 2 and again.seed == pending.seed
        assert all(np.array_equal(a, b) for a, b in zip(again.genomes, pending.genomes))
        assert again.texts == pending.texts


def test_misuse_is_one_line(tmp_path):
    with evorobo.AskTell(RAW, tmp_path / "m.db") as ex:
        run = ex.next_run()
        with pytest.raises(UserError, match=r"^run 0: tell\(\) before ask\(\)$"):
            run.tell([1.0])
        batch = run.ask()
        assert len(batch) == 16 and batch.pop.x.shape == (16, 3)
        with pytest.raises(UserError, match=r"^tell: expected 16 scores"):
            run.tell([1.0, 2.0])
        while not run.finished:
            run.tell(sphere(run.ask().genomes))
        with pytest.raises(UserError, match=r"^run 0 is finished \(generation 8\)$"):
            run.ask()
        other = evorobo.AskTell(RAW, tmp_path / "m.db")  # runs 1, 2 held by `ex` once claimed
        try:
            assert ex.next_run().index == 1
            assert other.next_run().index == 2
            assert other.next_run() is None and ex.next_run() is None
        finally:
            other.close()
    with pytest.raises(UserError, match="the experiment is closed"):
        run.ask()
    with pytest.raises(UserError, match=r"^task\.kind: unknown task"):
        evorobo.AskTell({**RAW, "task": {"kind": "no_such_task_xyz"}}, tmp_path / "n.db")
    assert not (tmp_path / "n.db").exists()


@pytest.mark.timeout(240)
def test_gymnasium_example_runs_through_ask_tell(tmp_path):
    pytest.importorskip("gymnasium")
    db, out = tmp_path / "cp.db", tmp_path / "site"
    cmd = [sys.executable, str(ROOT / "examples" / "gym_cartpole.py"), "--db", str(db), "--out",
           str(out), "--set", "experiment.runs=2", "--set", "evolution.generations=4",
           "--set", "evolution.population=12"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=200, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "run 0: best return" in res.stderr and "run 1: best return" in res.stderr
    with Store(db) as s:
        runs = s.runs()
    assert list(runs["status"]) == ["done", "done"] and (runs["best_fitness"] > 9).all()
    assert list(out.glob("exp-gym*cartpole.html"))
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=200, cwd=tmp_path)
    assert again.returncode == 0 and "best return" not in again.stderr  # all done: resumed

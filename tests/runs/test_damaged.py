"""Damage that SQLite's quick_check cannot see: a flipped checkpoint blob, checkpoint
meta that is not JSON or lacks its rng, an experiment config or an elite genome that is not
JSON. Each is a one-line error naming the experiment, the run and the table; `status`,
`export` and `report` still show everything else."""

from __future__ import annotations

import json
import shutil
import sqlite3

import pytest

from evorobo.cli import main
from evorobo.runs import batch
from evorobo.runs.store import Store
from evorobo.tasks.resolve import load_config
from tests.test_probes import CONFIG, one_line_error

SETS = ["experiment.runs=1", "evolution.generations=6", "evolution.population=30",
        "evolution.stop_at_success=false"]


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """Experiment 'a': run 0 interrupted after its first segment (a checkpoint to resume);
    experiment 'b': finished."""
    db = tmp_path_factory.mktemp("damaged") / "base.db"
    real = Store.commit_segment

    def once_then_stop(self, *args, **kw):
        real(self, *args, **kw)
        raise KeyboardInterrupt  # as Ctrl-C just after the first commit

    cfg_a = load_config(CONFIG, [*SETS, "experiment.name=a"])
    Store.commit_segment = once_then_stop
    try:
        with pytest.raises(KeyboardInterrupt):
            batch.run_experiment(cfg_a, db, quiet=True, segment_generations=2)
    finally:
        Store.commit_segment = real
    batch.run_experiment(load_config(CONFIG, [*SETS, "experiment.name=b"]), db, quiet=True)
    con = sqlite3.connect(db)
    assert con.execute("SELECT status FROM runs ORDER BY id").fetchall() == [("pending",),
                                                                              ("done",)]
    con.close()
    return db


@pytest.fixture
def db(base, tmp_path):
    out = tmp_path / "d.db"
    shutil.copy(base, out)
    return out


def damage(db, sql, *params):
    con = sqlite3.connect(db)
    con.execute(sql, params)
    con.commit()
    assert con.execute("PRAGMA quick_check").fetchone()[0] == "ok"  # SQLite sees nothing
    con.close()


def resume(db, capsys, *needles):
    rc = main(["run", str(CONFIG), "--db", str(db), "--quiet",
               *sum((["--set", s] for s in [*SETS, "experiment.name=a"]), [])])
    return one_line_error(capsys, rc, "experiment 'a'", "run 0", "table checkpoints", *needles)


def test_a_flipped_checkpoint_blob(db, capsys):
    con = sqlite3.connect(db)
    blob = bytearray(con.execute("SELECT arrays FROM checkpoints c JOIN runs r ON r.id = c.run "
                                 "WHERE r.status = 'pending'").fetchone()[0])
    con.close()
    for i in range(len(blob) // 3, len(blob) // 3 + 64):
        blob[i] ^= 0xFF
    damage(db, "UPDATE checkpoints SET arrays = ? WHERE run = (SELECT id FROM runs WHERE "
               "status = 'pending')", bytes(blob))
    resume(db, capsys, "damaged")
    assert main(["status", "--db", str(db)]) == 0  # status reads no checkpoint
    assert "a" in capsys.readouterr().out
    with Store(db, readonly=True) as s:  # the claim was given back: resumable once repaired
        assert s.con.execute("SELECT COUNT(*) FROM runs WHERE claimed_by IS NOT NULL"
                             ).fetchone()[0] == 0


@pytest.mark.parametrize("meta,needle", [("{not json", "not JSON"),
                                         ('["a list"]', "not a JSON object"),
                                         ("drop-rng", "rng")])
def test_checkpoint_meta_that_is_not_json_or_lacks_rng(db, capsys, meta, needle):
    if meta == "drop-rng":
        con = sqlite3.connect(db)
        text = con.execute("SELECT meta FROM checkpoints c JOIN runs r ON r.id = c.run "
                           "WHERE r.status = 'pending'").fetchone()[0]
        con.close()
        data = json.loads(text)
        del data["rng"]
        meta = json.dumps(data)
    damage(db, "UPDATE checkpoints SET meta = ? WHERE run = (SELECT id FROM runs WHERE "
               "status = 'pending')", meta)
    resume(db, capsys, needle)


def test_an_experiment_config_that_is_not_json(db, tmp_path, capsys):
    damage(db, "UPDATE experiments SET config = '{broken' WHERE name = 'b'")
    rc = main(["status", "--db", str(db)])
    captured = capsys.readouterr()
    assert "a" in captured.out  # everything else is shown
    err = [x for x in captured.err.splitlines() if x.strip()]
    assert rc == 2 and len(err) == 1 and "experiment 'b'" in err[0]
    assert "table experiments" in err[0] and "Traceback" not in captured.err
    assert main(["status", "--db", str(db), "--json"]) == 2
    out = json.loads(capsys.readouterr().out)
    assert [e["experiment"] for e in out["experiments"]] == ["a", "b"] and out["damaged"]
    assert main(["export", "--db", str(db), "--format", "csv", "--out",
                 str(tmp_path / "runs.csv")]) == 0  # runs need no config
    capsys.readouterr()
    out = tmp_path / "exps.json"
    one_line_error(capsys, main(["export", "--db", str(db), "--format", "json", "--table",
                                 "experiments", "--out", str(out)]), "experiment 'b'",
                   "table experiments")
    rows = json.loads(out.read_text())
    assert [r["config"] is None for r in rows] == [False, True]
    one_line_error(capsys, main(["report", "--db", str(db), "--out", str(tmp_path / "site")]),
                   "experiment 'b'", "left out of the report")
    assert (tmp_path / "site" / "exp-a.html").exists()
    assert not (tmp_path / "site" / "exp-b.html").exists()


def test_an_elite_genome_that_is_not_json(db, tmp_path, capsys):
    damage(db, "UPDATE elites SET genome = 'nope' WHERE rowid = (SELECT MIN(l.rowid) FROM "
               "elites l JOIN runs r ON r.id = l.run JOIN experiments e ON e.id = r.experiment "
               "WHERE e.name = 'b')")
    damage(db, "UPDATE runs SET best_genome = '{' WHERE status = 'done'")
    out = tmp_path / "elites.json"
    one_line_error(capsys, main(["export", "--db", str(db), "--format", "json", "--table",
                                 "elites", "--out", str(out)]), "experiment 'b'", "run 0",
                   "table elites")
    rows = json.loads(out.read_text())
    assert sum(r["genome"] is None for r in rows) == 1 and len(rows) > 1
    one_line_error(capsys, main(["export", "--db", str(db), "--format", "json", "--out",
                                 str(tmp_path / "runs.json")]), "table runs", "best_genome")
    assert main(["status", "--db", str(db)]) == 0
    capsys.readouterr()
    one_line_error(capsys, main(["report", "--db", str(db), "--out", str(tmp_path / "site")]),
                   "table elites")
    assert (tmp_path / "site" / "exp-b.html").exists()

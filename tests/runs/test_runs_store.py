"""The store: schema, refusal of foreign or damaged files, claims, checkpoints, exports."""

import io
import json
import sqlite3
import time

import numpy as np
import pandas as pd
import pytest

from evorobo.errors import UserError
from evorobo.runs import export as ex
from evorobo.runs.batch import run_experiment
from evorobo.runs.encoding import arrays_from_bytes, arrays_to_bytes
from evorobo.runs.holders import holder_id
from evorobo.runs.schema import SCHEMA_VERSION
from evorobo.runs.store import Store
from tests.runs.fakeseg import config, run_segment


@pytest.fixture
def db(tmp_path):
    path = tmp_path / "r.db"
    run_experiment(config(runs=3, generations=8), path, segment=run_segment, quiet=True,
                   segment_generations=3)
    return path


def test_create_reopen_and_wal(tmp_path):
    path = tmp_path / "sub" / "new.db"
    with Store(path, create=True) as s:
        assert s.con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        assert int(s.con.execute("PRAGMA busy_timeout").fetchone()[0]) > 0
        meta = dict(s.con.execute("SELECT key, value FROM meta"))
    assert meta["app"] == "evorobo" and meta["schema_version"] == str(SCHEMA_VERSION)
    with Store(path) as s:
        assert s.experiments().empty


def test_missing_file_is_an_error_not_created(tmp_path):
    path = tmp_path / "none.db"
    with pytest.raises(UserError, match="no such database"):
        Store(path)
    assert not path.exists()


@pytest.mark.parametrize("content", [b"hello, not a database\n" * 10, bytes(range(256)) * 8])
def test_random_file_refused_and_unchanged(tmp_path, content):
    path = tmp_path / "x.db"
    path.write_bytes(content)
    for create in (False, True):
        with pytest.raises(UserError, match="not an evorobo database"):
            Store(path, create=create)
    assert path.read_bytes() == content


def test_foreign_sqlite_refused_and_unchanged(tmp_path):
    path = tmp_path / "foreign.db"
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE things (a INTEGER)")
    con.execute("INSERT INTO things VALUES (1)")
    con.commit()
    con.close()
    before = path.read_bytes()
    for create in (False, True):
        with pytest.raises(UserError, match="not an evorobo database"):
            Store(path, create=create)
    assert path.read_bytes() == before


def test_unknown_schema_version_refused(db):
    con = sqlite3.connect(db)
    con.execute("UPDATE meta SET value = '99' WHERE key = 'schema_version'")
    con.commit()
    con.close()
    with pytest.raises(UserError, match="unknown schema version '99'"):
        Store(db)
    with pytest.raises(UserError, match="unknown schema version"):
        Store(db, create=True)


def test_truncated_file_refused(db, capsys):
    from evorobo.cli import main

    data = db.read_bytes()
    assert len(data) > 8192
    db.write_bytes(data[: len(data) // 2])
    for argv in (["status", "--db", str(db)],
                 ["export", "--db", str(db), "--format", "json", "--out", str(db) + ".json"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("evorobo: error:") and err.count("\n") == 1, err
    assert not (db.parent / "r.db.json").exists()


def test_checkpoint_arrays_never_pickle():
    arrays = {"a": np.arange(5, dtype=np.int16), "b": np.zeros((2, 3))}
    back = arrays_from_bytes(arrays_to_bytes(arrays))
    assert back.keys() == arrays.keys()
    for k in arrays:
        assert back[k].dtype == arrays[k].dtype and np.array_equal(back[k], arrays[k])
    with pytest.raises(ValueError, match="object"):
        arrays_to_bytes({"o": np.array([{"x": 1}], dtype=object)})
    buf = io.BytesIO()
    np.savez(buf, o=np.array([{"x": 1}], dtype=object))  # a pickled payload is not loaded
    with pytest.raises(ValueError):
        arrays_from_bytes(buf.getvalue())


def test_same_name_other_config_refused_more_runs_added(db):
    with Store(db) as s:
        with pytest.raises(UserError, match="experiment.name.*different config"):
            s.ensure_experiment(config(runs=3, generations=9))
        with pytest.raises(UserError, match="different config"):
            s.ensure_experiment(config(runs=3, generations=8, seed=8))
        exp = s.ensure_experiment(config(runs=5, generations=8))
        assert s.run_counts(exp) == {"pending": 2, "running": 0, "done": 3}


def test_claims_are_exclusive_and_expire(tmp_path):
    path = tmp_path / "c.db"
    with Store(path, create=True) as a, Store(path) as b:
        exp = a.ensure_experiment(config(runs=3))
        ha, hb = holder_id(), holder_id()
        got = [a.claim(exp, ha, 60, 3), b.claim(exp, hb, 60, 3), a.claim(exp, ha, 60, 3)]
        assert sorted(got) == [0, 1, 2]
        assert b.claim(exp, hb, 60, 3) is None
        # a holder whose lease ran out loses its run to the next claimer ...
        b.con.execute("UPDATE runs SET lease_until = ? WHERE idx = 1", (time.time() - 1,))
        assert b.claim(exp, hb, 60, 3) == 1
        # ... and cannot commit it any more
        result = run_segment(config(runs=3), 1, None, 2)
        assert not a.commit_segment(exp, 1, ha, result, 0.0, 60)
        assert b.commit_segment(exp, 1, hb, result, 0.0, 60)
        # a claim held by a process on this host that died is free at once
        dead = holder_id().split(":")
        dead[1] = "999999999"
        b.con.execute("UPDATE runs SET claimed_by = ? WHERE idx = 2", (":".join(dead),))
        assert a.claim(exp, ha, 60, 3) == 2


def test_export_formats(db, tmp_path):
    with Store(db) as s:
        runs = s.runs()
        gens = s.generations()
        elites = s.elites()
    assert len(runs) == 3 and (runs["status"] == "done").all()
    assert len(elites[elites["kind"] == "best"]) == len(gens)
    assert (elites[elites["kind"] == "top"].groupby("run").size() == 3).all()

    n = ex.export(db, "json", tmp_path / "r.json")
    recs = json.loads((tmp_path / "r.json").read_text())
    assert n == 3 and [r["index"] for r in recs] == [0, 1, 2]
    for r, (_, row) in zip(recs, runs.iterrows()):
        assert r["seed"] == 7 and r["best_fitness"] == row["best_fitness"]
        assert r["best_text"].startswith("x=") and isinstance(r["best_genome"], list)
        assert "first_success_generation" in r
        fsg = row["first_success_generation"]
        assert r["first_success_generation"] == (None if pd.isna(fsg) else int(fsg))

    ex.export(db, "csv", tmp_path / "g.csv", table="generations")
    ex.export(db, "parquet", tmp_path / "g.parquet", table="generations")
    csv = pd.read_csv(tmp_path / "g.csv")
    pq = pd.read_parquet(tmp_path / "g.parquet")
    assert len(csv) == len(pq) == len(gens)
    assert np.array_equal(pq["best"].to_numpy(), gens["best"].to_numpy())
    assert np.allclose(csv["mean"], gens["mean"], rtol=1e-15, atol=0)
    ex.export(db, "parquet", tmp_path / "e.parquet", table="elites")
    assert json.loads(pd.read_parquet(tmp_path / "e.parquet")["genome"][0]) == elites["genome"][0]

    with pytest.raises(UserError, match="--format"):
        ex.export(db, "xml", tmp_path / "r.xml")


def test_status_and_export_cli(db, tmp_path, capsys):
    from evorobo.cli import main

    assert main(["status", "--db", str(db), "--json"]) == 0
    st = json.loads(capsys.readouterr().out)
    assert st["experiments"][0]["done"] == 3 and st["stale_claims"] == 0
    out = tmp_path / "runs.csv"
    assert main(["export", "--db", str(db), "--format", "csv", "--out", str(out)]) == 0
    assert len(pd.read_csv(out)) == 3
    missing = tmp_path / "missing.db"
    assert main(["status", "--db", str(missing)]) == 2
    assert "no such database" in capsys.readouterr().err and not missing.exists()


def test_stored_checkpoint_is_the_runs_last_state(db):
    with Store(db) as s:
        for i in range(3):
            direct = run_segment(config(runs=3, generations=8), i, None, 1000)
            stored = s.load_checkpoint(1, i)
            assert stored["meta"] == json.loads(json.dumps(direct["checkpoint"]["meta"]))
            for k, a in direct["checkpoint"]["arrays"].items():
                assert np.array_equal(stored["arrays"][k], a)


def test_pre_release_file_missing_a_column_is_refused(tmp_path):
    import sqlite3

    from evorobo.errors import UserError
    from evorobo.runs.store import Store

    db = tmp_path / "old.db"
    Store(db, create=True).close()
    con = sqlite3.connect(db)
    con.execute("ALTER TABLE segments DROP COLUMN cpu_seconds")
    con.commit()
    con.close()
    before = db.read_bytes()
    with pytest.raises(UserError, match=r"column segments.cpu_seconds is missing"):
        Store(db)
    assert db.read_bytes() == before

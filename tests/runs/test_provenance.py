"""Every experiment records what reproduces it; an old (version-1) file is read and migrated."""

import json
import platform
import sqlite3

from evorobo.cli import main
from evorobo.runs.encoding import config_hash
from evorobo.runs.schema import SCHEMA_VERSION
from evorobo.runs.store import Store
from tests.runs.test_runs_kill import CONFIG

SMALL = ["--set", "experiment.runs=2", "--set", "evolution.generations=2",
         "--set", "evolution.population=20", "--quiet"]


def test_status_shows_how_to_reproduce(tmp_path, capsys):
    db = tmp_path / "p.db"
    assert main(["run", str(CONFIG), "--db", str(db), *SMALL]) == 0
    assert main(["status", "--db", str(db), "--json"]) == 0
    exp = json.loads(capsys.readouterr().out)["experiments"][0]
    made = exp["created_with"]
    assert made["python"] == platform.python_version()
    for key in ("evorobo", "git_commit", "numpy", "numba", "scipy", "mujoco", "platform",
                "command"):
        assert made[key], key
    assert "run" in made["command"] and str(CONFIG) in made["command"]
    assert exp["resumed_with_other_software"] is False
    with Store(db) as s:
        runs = s.runs()
        cfg = s.experiment_config(1)
        assert s.experiments()["config_hash"].tolist() == [config_hash(cfg)]
    assert runs["seed_entropy"].tolist() == ["[11, 0]", "[11, 1]"]  # SeedSequence([seed, idx])


def test_resuming_with_other_software_says_so(tmp_path, capsys):
    db = tmp_path / "p.db"
    assert main(["run", str(CONFIG), "--db", str(db), *SMALL]) == 0
    con = sqlite3.connect(db)
    data = json.loads(con.execute("SELECT data FROM provenance").fetchone()[0])
    data["evorobo"] = "0.0.1"
    con.execute("UPDATE provenance SET data = ?", (json.dumps(data),))
    con.commit()
    con.close()
    capsys.readouterr()
    sets = [s for s in SMALL if s != "--quiet"] + ["--set", "experiment.runs=3"]
    assert main(["run", str(CONFIG), "--db", str(db), *sets]) == 0
    assert "was created with evorobo 0.0.1" in capsys.readouterr().err
    assert main(["status", "--db", str(db), "--json"]) == 0
    exp = json.loads(capsys.readouterr().out)["experiments"][0]
    assert exp["resumed_with_other_software"] is True and exp["commands"] == 2


def test_a_version_1_file_is_read_as_is_and_migrated_on_write(tmp_path, capsys):
    db = tmp_path / "old.db"
    assert main(["run", str(CONFIG), "--db", str(db), *SMALL]) == 0
    con = sqlite3.connect(db)  # make it what a version-1 evorobo wrote
    con.execute("DROP TABLE provenance")
    con.execute("UPDATE meta SET value = '1' WHERE key = 'schema_version'")
    con.commit()
    con.close()
    capsys.readouterr()
    assert main(["status", "--db", str(db), "--json"]) == 0
    exp = json.loads(capsys.readouterr().out)["experiments"][0]
    assert exp["done"] == 2 and exp["created_with"] is None
    con = sqlite3.connect(db)
    assert con.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()[0] == "1"
    con.close()
    assert main(["run", str(CONFIG), "--db", str(db), *SMALL,
                 "--set", "experiment.name=next"]) == 0
    with Store(db, readonly=True) as s:
        assert s.schema_version == SCHEMA_VERSION
        assert s.provenance()["experiment"].tolist() == ["next"]
